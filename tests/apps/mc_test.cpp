// gsashape mc: JSON shape, thread-count independence, cache resume, bad input.
// Tiny studies (N = 8 base samples, 2-s flights) keep this fast.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"
#include "test_support.hpp"

namespace {

using Catch::Matchers::Contains;
using gsashape::test::run_cli;
using gsashape::test::temp_dir;
using gsashape::test::write_text;

const std::string kTiny = "mc --samples 8 --horizon 2 --json";

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

TEST_CASE("mc --json has the shared outputs shape", "[mc]") {
  const auto r = run_cli(kTiny);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j.at("flights") == 32);  // N (d + 2) = 8 * 4 pick-freeze flights
  CHECK(j.at("estimator") == "mc");
  CHECK(j.at("seed") == 20251214);
  CHECK(j.at("failed") == 0);
  for (const char* out : {"range_alpha_deg", "range_beta_deg"}) {
    INFO(out);
    const auto& o = j.at("outputs").at(out);
    CHECK(o.at("mean").is_number());
    CHECK(o.at("std").get<double>() > 0.0);
    CHECK(o.at("mean_ci").size() == 2);
    CHECK(o.at("mean_ci")[0].get<double>() <= o.at("mean").get<double>());
    CHECK(o.at("std_ci").size() == 2);
    CHECK(o.at("quantiles").at("0.5").at("value").is_number());
    CHECK(o.at("quantiles").at("0.95").at("ci").size() == 2);
    for (const char* key : {"sobol_first", "sobol_total", "shapley"}) {
      CHECK(o.at(key).at("mass").is_number());
      CHECK(o.at(key).at("length").is_number());
    }
    // Efficiency of the Shapley effects, exact by construction up to rounding.
    CHECK_NEAR(
        o.at("shapley").at("mass").get<double>() + o.at("shapley").at("length").get<double>(), 1.0,
        1e-12);
  }
}

TEST_CASE("mc results are identical with 1 and 2 threads", "[mc]") {
  const auto one = run_cli(kTiny + " --threads 1");
  const auto two = run_cli(kTiny + " --threads 2 --design lhs");
  const auto two_same = run_cli(kTiny + " --threads 2");
  REQUIRE(one.exit_code == 0);
  REQUIRE(two_same.exit_code == 0);
  REQUIRE(two.exit_code == 0);
  CHECK(one.json().at("outputs") == two_same.json().at("outputs"));  // bit-identical numbers
  CHECK(one.json().at("outputs") != two.json().at("outputs"));       // the design matters
}

TEST_CASE("mc streamed in chunks equals the one-chunk run to rounding, bit for bit over threads",
          "[mc][stream]") {
  // N = 8 in chunks of 3: three batches (3, 3, 2 base samples).
  const auto whole = run_cli(kTiny + " --threads 2");
  const auto one = run_cli(kTiny + " --chunk-samples 3 --threads 1");
  const auto two = run_cli(kTiny + " --chunk-samples 3 --threads 2");
  INFO(one.err);
  REQUIRE(whole.exit_code == 0);
  REQUIRE(one.exit_code == 0);
  REQUIRE(two.exit_code == 0);
  CHECK(whole.json().at("chunks") == 1);
  CHECK(one.json().at("chunks") == 3);
  CHECK(one.json().at("chunk_samples") == 3);
  CHECK(one.json().at("quantile_samples_used") == 8);  // every row: N <= quantile rows kept
  CHECK(one.json().at("outputs") == two.json().at("outputs"));  // bit-identical numbers
  // Against the run held in memory the sums are taken in another order: the
  // library test bounds the difference by n u P / V (tests/uq/sensitivity_test);
  // here, with 8 rows and flight outputs of a few degrees, 1e-9 relative is
  // ~10^7 times that bound's eps scale and still ~10^7 below the intervals.
  const auto whole_json = whole.json(), one_json = one.json();
  const auto& a = whole_json.at("outputs");
  const auto& b = one_json.at("outputs");
  for (const char* out : {"range_alpha_deg", "range_beta_deg"}) {
    INFO(out);
    CHECK_NEAR(b.at(out).at("mean").get<double>(), a.at(out).at("mean").get<double>(),
               1e-9 * std::abs(a.at(out).at("mean").get<double>()));
    CHECK_NEAR(b.at(out).at("std").get<double>(), a.at(out).at("std").get<double>(),
               1e-9 * a.at(out).at("std").get<double>());
    for (const char* key : {"sobol_first", "sobol_total", "shapley"}) {
      for (const char* in : {"mass", "length"}) {
        INFO(key << " " << in);
        const double x = a.at(out).at(key).at(in).get<double>();
        CHECK_NEAR(b.at(out).at(key).at(in).get<double>(), x, 1e-9 * (1.0 + std::abs(x)));
      }
    }
    CHECK(b.at(out).at("quantiles") == a.at(out).at("quantiles"));  // the same values, sorted
  }
}

TEST_CASE("mc --cache resumes a run killed halfway, with identical results", "[mc]") {
  const std::string dir = temp_dir("mc-cache");
  const std::string cache = dir + "/flights.cache";
  const auto full = run_cli(kTiny + " --cache " + cache);
  REQUIRE(full.exit_code == 0);
  const auto lines = read_lines(cache);
  REQUIRE(lines.size() == 33);  // header + 32 flights

  // What a kill halfway leaves: the header, 10 finished lines and a torn one.
  {
    std::ofstream out(cache, std::ios::trunc);
    for (int i = 0; i < 11; ++i) out << lines[i] << "\n";
    out << lines[11].substr(0, lines[11].size() / 2);
  }
  const auto resumed = run_cli(kTiny + " --cache " + cache);
  INFO(resumed.err);
  REQUIRE(resumed.exit_code == 0);
  CHECK(resumed.json().at("cached") == 10);
  CHECK(resumed.json().at("evaluated") == 22);
  CHECK(resumed.json().at("outputs") == full.json().at("outputs"));
  CHECK(read_lines(cache).size() == 33);  // the torn line was cut, not kept

  const auto again = run_cli(kTiny + " --cache " + cache);
  REQUIRE(again.exit_code == 0);
  CHECK(again.json().at("cached") == 32);
  CHECK(again.json().at("outputs") == full.json().at("outputs"));

  // A cache of another flight setup is refused.
  const auto other = run_cli("mc --samples 8 --horizon 3 --json --cache " + cache);
  CHECK(other.exit_code == 2);
  CHECK_THAT(other.err, Contains("different study"));

  // A corrupt line before the last is an error, not silently skipped.
  auto l = read_lines(cache);
  l[5][3] = l[5][3] == '1' ? '2' : '1';
  {
    std::ofstream out(cache, std::ios::trunc);
    for (const auto& s : l) out << s << "\n";
  }
  const auto bad = run_cli(kTiny + " --cache " + cache);
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Contains("--cache") && Contains("line 6"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("mc --cache resumes after the process is killed with SIGKILL", "[mc]") {
  const char* bin = std::getenv("GSASHAPE_BIN");
  REQUIRE(bin != nullptr);
  const std::string dir = temp_dir("mc-kill");
  const std::string cache = dir + "/flights.cache";
  const std::string args = "mc --samples 32 --horizon 2 --json";
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string cmd =
        std::string("exec ") + bin + " " + args + " --cache " + cache + " >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill it once a third of its 128 flights are on disk (poll; bounded wait).
  bool killed = false;
  for (int i = 0; i < 600000 && !killed; ++i) {
    if (read_lines(cache).size() > 43) {
      killed = ::kill(pid, SIGKILL) == 0;
      break;
    }
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) break;  // finished before we could kill it
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  if (killed) ::waitpid(pid, nullptr, 0);
  const std::size_t kept = read_lines(cache).size();  // may end in a torn line
  INFO("killed: " << killed << ", lines on disk: " << kept);
  const auto resumed = run_cli(args + " --cache " + cache);
  INFO(resumed.err);
  REQUIRE(resumed.exit_code == 0);
  const auto clean = run_cli(args);
  REQUIRE(clean.exit_code == 0);
  CHECK(resumed.json().at("outputs") == clean.json().at("outputs"));
  CHECK(resumed.json().at("cached").get<std::size_t>() + 2 >= kept);  // header, torn line
  CHECK(read_lines(cache).size() == 129);
  std::filesystem::remove_all(dir);
}

TEST_CASE("mc bad input exits 2 and names the field", "[mc]") {
  struct Case {
    std::string args, field;
  };
  const std::vector<Case> cases{
      {"--mass 1:0.2", "--mass"},          // reversed
      {"--mass 0.5:0.5", "--mass"},        // empty
      {"--length 1.8:0.2", "--length"},    // reversed
      {"--length 0:1", "--length"},        // not positive
      {"--samples 0", "--samples"},        // zero sample count
      {"--design halton", "--design"},     // unknown design
      {"--confidence 1", "--confidence"},  // not in (0, 1)
  };
  for (const auto& c : cases) {
    INFO(c.args);
    const auto r = run_cli("mc --horizon 2 " + c.args);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(c.field));
  }
}

TEST_CASE("mc config sections are validated and name the key", "[mc]") {
  const std::string dir = temp_dir("mc-config");
  struct Case {
    std::string toml, field;
  };
  const std::vector<Case> cases{
      {"[uncertainty]\nmass = \"normal:0.6:0\"\n", "sigma"},       // non-positive std
      {"[uncertainty]\nmass = \"normal:0.6:-0.1\"\n", "sigma"},    // negative std
      {"[uncertainty]\nmass = \"normal:0.6:0.1\"\n", "positive"},  // allows m <= 0
      {"[uncertainty]\nlength = \"uniform:1.8:0.2\"\n", "uncertainty.length"},
      {"[uncertainty]\nlength = \"weibull:1:2\"\n", "uncertainty.length"},
      {"[mc]\nsamples = 0\n", "mc.samples"},
      {"[mc]\ndesign = \"grid\"\n", "mc.design"},
  };
  for (const auto& c : cases) {
    INFO(c.toml);
    const std::string path = dir + "/bad.toml";
    write_text(path, c.toml);
    const auto r = run_cli("mc --horizon 2 --samples 8 --config " + path);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains(c.field));
  }
  // A valid config drives the study: a truncated normal mass and a Sobol' design.
  write_text(dir + "/ok.toml",
             "[uncertainty]\nmass = \"truncnormal:0.6:0.2:0.2:1\"\n[mc]\nsamples = 8\n"
             "design = \"sobol\"\nseed = 7\n");
  const auto ok = run_cli("mc --horizon 2 --json --config " + dir + "/ok.toml");
  INFO(ok.err);
  REQUIRE(ok.exit_code == 0);
  CHECK(ok.json().at("seed") == 7);
  CHECK(ok.json().at("design") == "sobol");
  CHECK(ok.json().at("inputs").at("mass") == "truncnormal:0.6:0.2:0.2:1");
  std::filesystem::remove_all(dir);
}

}  // namespace
