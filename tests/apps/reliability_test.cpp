// Reliability guarantees of the program (docs/reliability.md): writes that
// never destroy what is there, a checked stdout, a report swapped in whole,
// bounded work, and the "accepted silently, but wrong" inputs of issue 14.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;
using gsashape::test::run_cli;
using gsashape::test::temp_dir;
using gsashape::test::write_text;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string bin() {
  const char* b = std::getenv("GSASHAPE_BIN");
  REQUIRE(b != nullptr);
  return b;
}

int shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

constexpr const char* kTraceHeader = "t_s,x_m,y_m,z_m,phi_deg,theta_deg,psi_deg,alpha_deg,beta_deg";

}  // namespace

TEST_CASE("a write through a symlink updates its target and keeps the link",
          "[apps][reliability][writers]") {
  const std::string d = temp_dir("symlink");
  write_text(d + "/real.csv", "old\n");
  fs::create_symlink("real.csv", d + "/link.csv");
  const auto r = run_cli("simulate --horizon 0.5 --trace-interval 0.1 --trace " + d + "/link.csv");
  REQUIRE(r.exit_code == 0);
  CHECK(fs::is_symlink(d + "/link.csv"));
  CHECK(slurp(d + "/real.csv").rfind(kTraceHeader, 0) == 0);
  // Nothing else appeared: no temporary file left beside the target.
  CHECK(std::distance(fs::directory_iterator(d), fs::directory_iterator()) == 2);

  // A dangling link is written through too: its target is created.
  fs::create_symlink("new.csv", d + "/dangling.csv");
  REQUIRE(run_cli("simulate --horizon 0.5 --trace " + d + "/dangling.csv").exit_code == 0);
  CHECK(fs::is_symlink(d + "/dangling.csv"));
  CHECK(fs::is_regular_file(d + "/new.csv"));
}

TEST_CASE("special files are written in place, never replaced", "[apps][reliability][writers]") {
  const auto r = run_cli("simulate --horizon 0.5 --trace /dev/null");
  REQUIRE(r.exit_code == 0);
  struct stat st {};
  REQUIRE(::stat("/dev/null", &st) == 0);
  CHECK(S_ISCHR(st.st_mode));

  const std::string d = temp_dir("fifo");
  const std::string fifo = d + "/pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // A reader drains the FIFO while gsashape writes the trace into it.
  const int rc = shell("cat '" + fifo + "' > '" + d + "/got.csv' & " + bin() +
                       " simulate --horizon 0.5 --trace-interval 0.1 --trace '" + fifo +
                       "' >/dev/null 2>&1; s=$?; wait; exit $s");
  CHECK(rc == 0);
  REQUIRE(::lstat(fifo.c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  CHECK(slurp(d + "/got.csv").rfind(kTraceHeader, 0) == 0);
}

TEST_CASE("a regular file is replaced atomically and keeps its permissions",
          "[apps][reliability][writers]") {
  const std::string d = temp_dir("atomic");
  const std::string f = d + "/t.csv";
  write_text(f, "old\n");
  fs::permissions(f, fs::perms::owner_read | fs::perms::owner_write);
  REQUIRE(run_cli("simulate --horizon 0.5 --trace " + f).exit_code == 0);
  CHECK(slurp(f).rfind(kTraceHeader, 0) == 0);
  CHECK((fs::status(f).permissions() & fs::perms::all) ==
        (fs::perms::owner_read | fs::perms::owner_write));
  CHECK(std::distance(fs::directory_iterator(d), fs::directory_iterator()) == 1);
}

TEST_CASE("a result that cannot be written to stdout is exit 1 with a message",
          "[apps][reliability][writers]") {
  const std::string d = temp_dir("devfull");
  const int rc = shell(bin() + " simulate --horizon 0.5 --json > /dev/full 2>'" + d + "/err'");
  CHECK(rc == 1);
  const std::string err = slurp(d + "/err");
  CHECK(err.find("stdout") != std::string::npos);
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
}

TEST_CASE("a failed report leaves the old folder untouched and passes gnuplot's words on",
          "[apps][reliability][report]") {
  const std::string d = temp_dir("report-stage");
  // A gnuplot that has pngcairo but fails on every script, as a broken one would.
  write_text(d + "/gnuplot",
             "#!/bin/sh\nif [ \"$1\" = -e ]; then exit 0; fi\n"
             "echo \"line 7: undefined variable: bogus\" >&2\nexit 1\n");
  fs::permissions(d + "/gnuplot", fs::perms::owner_all);
  fs::create_directory(d + "/out");
  write_text(d + "/out/old.txt", "the previous report\n");
  const int rc = shell("GSASHAPE_GNUPLOT='" + d + "/gnuplot' " + bin() +
                       " report --grid 2 --mc-samples 2 --pce-nodes 2 --modes 0.56:0.03 --out '" +
                       d + "/out' >/dev/null 2>'" + d + "/err'");
  CHECK(rc == 1);
  const std::string err = slurp(d + "/err");
  CHECK(err.find("undefined variable: bogus") != std::string::npos);
  // The old report is whole; nothing of the new one, no temporary folder left.
  CHECK(slurp(d + "/out/old.txt") == "the previous report\n");
  CHECK(std::distance(fs::directory_iterator(d + "/out"), fs::directory_iterator()) == 1);
  for (const auto& e : fs::directory_iterator(d)) {
    INFO(e.path());
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
  }
}

TEST_CASE("a report rerun into an existing folder replaces it whole",
          "[apps][reliability][report]") {
  const std::string d = temp_dir("report-rerun");
  fs::create_directory(d + "/out");
  write_text(d + "/out/stale.txt", "from an older run\n");
  const auto r =
      run_cli("report --grid 2 --mc-samples 2 --pce-nodes 2 --modes 0.56:0.03 --out " + d + "/out");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(fs::exists(d + "/out/index.html"));
  CHECK(!fs::exists(d + "/out/stale.txt"));
  CHECK(std::distance(fs::directory_iterator(d), fs::directory_iterator()) == 1);
}

TEST_CASE("the bounds flags take a distribution spec as the help shows it",
          "[apps][reliability][inputs]") {
  const auto r =
      run_cli("mc --samples 2 --horizon 0.5 --mass uniform:0.2:1 --length 0.5:1 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.json()["inputs"]["mass"] == "uniform:0.2:1");
  CHECK(r.json()["inputs"]["length"] == "uniform:0.5:1");
}

TEST_CASE("a shaper summing within 1e-3 of 1 is renormalised with a warning",
          "[apps][reliability][inputs]") {
  const std::string d = temp_dir("renorm");
  // A 4-decimal table: sums to 0.9998.
  write_text(d + "/s.json", R"({"times": [0, 0.9], "amplitudes": [0.4999, 0.4999]})");
  const auto r = run_cli("simulate --horizon 1 --json --shaper-file " + d + "/s.json");
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("warning") != std::string::npos);
  CHECK(r.err.find("0.9998") != std::string::npos);
  const auto a = r.json()["shaper"]["amplitudes"];
  // Renormalised: the sum is 1 to rounding (two additions and a division).
  constexpr double kSumRounding = 4 * 2.2e-16;
  CHECK(std::abs(a[0].get<double>() + a[1].get<double>() - 1.0) <= kSumRounding);
}

TEST_CASE("messages print numbers as the shortest decimal that round-trips",
          "[apps][reliability][messages]") {
  const std::string d = temp_dir("shortest");
  write_text(d + "/s.json", R"({"times": [0, 0.6], "amplitudes": [0.5, 0.5]})");
  const auto r = run_cli("simulate --horizon 0.6 --shaper-file " + d + "/s.json");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("0.6 s") != std::string::npos);
  CHECK(r.err.find("0.5999") == std::string::npos);
  const auto w = run_cli("identify --window-start 0.1 --window-end 0.1");
  CHECK(w.exit_code == 2);
  CHECK(w.err.find("--window-start = 0.1: expected 0 <= start < end = 0.1 s") != std::string::npos);
}

TEST_CASE("pce warns when a regression has more terms than flights, and names its bands",
          "[apps][reliability][pce]") {
  const auto r = run_cli("pce --design lhs --samples 20 --degree 50 --horizon 0.5 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("1326 candidate terms for 20 flights") != std::string::npos);
  const auto text = run_cli("pce --nodes 3 --horizon 0.5");
  REQUIRE(text.exit_code == 0);
  CHECK(text.out.find("LOO band") != std::string::npos);
  CHECK(text.out.find("0% CI") == std::string::npos);
}

TEST_CASE("the indices of a constant output are undefined (null), never 0",
          "[apps][reliability][nan]") {
  const std::string d = temp_dir("constant");
  write_text(d + "/r.csv", "x,y\n0.1,2\n0.4,2\n0.6,2\n0.9,2\n");
  const auto r = run_cli("fit --data " + d +
                         "/r.csv --input x=uniform:0:1 --output y --method ols "
                         "--degree 1 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  const auto& y = j["outputs"]["y"];
  CHECK(y["sobol_first"]["x"].is_null());
  CHECK(y["shapley"]["x"].is_null());
}

TEST_CASE("a large Monte Carlo run says its time and memory before it starts",
          "[apps][reliability][bounded]") {
  const std::string d = temp_dir("estimate");
  // Killed after the estimate: 100,004 flights are more than a test should fly.
  shell("timeout 5 " + bin() + " mc --samples 25001 --horizon 0.2 >/dev/null 2>'" + d + "/err'");
  const std::string err = slurp(d + "/err");
  INFO(err);
  CHECK(err.find("100004 flights, estimated") != std::string::npos);
  CHECK(err.find("of memory") != std::string::npos);
}

TEST_CASE("a Monte Carlo run of any countable N is taken, in memory bounded by one chunk",
          "[apps][reliability][bounded]") {
  const std::string d = temp_dir("stream");
  // 4 x 10^12 flights would run for years: the run is killed after its
  // estimate. It was exit 2 ("needs ~512 TB of memory") before mc streamed.
  const int rc = shell("timeout 5 " + bin() + " mc --samples 1000000000000 --horizon 0.2 " +
                       ">/dev/null 2>'" + d + "/err'");
  const std::string err = slurp(d + "/err");
  INFO(err);
  CHECK(rc == 124);  // timeout's code: still flying, not refused
  CHECK(err.find("4000000000000 flights, estimated") != std::string::npos);
  CHECK(err.find("streamed in 15258790 chunks of 65536 base samples") != std::string::npos);
  // One chunk: 65536 base samples at 512 B, the quantile rows and failure
  // records: tens of MB, whatever N.
  CHECK(err.find(" MB of memory") != std::string::npos);
}

TEST_CASE("every command that flies takes --threads, and results do not depend on it",
          "[apps][reliability][threads]") {
  // The commands that fly batches (simulate, identify and shapers fly one flight).
  for (const char* command : {"mc", "pce", "design", "report", "paper", "study"}) {
    INFO(command);
    const auto h = run_cli(std::string(command) + " --help");
    CHECK(h.out.find("--threads") != std::string::npos);
  }
  const auto one = run_cli("pce --nodes 3 --horizon 0.5 --threads 1 --json");
  const auto two = run_cli("pce --nodes 3 --horizon 0.5 --threads 2 --json");
  REQUIRE(one.exit_code == 0);
  REQUIRE(two.exit_code == 0);
  CHECK(one.json()["outputs"] == two.json()["outputs"]);
}

TEST_CASE("study counts every flight it took from the cache", "[apps][reliability][study]") {
  const std::string d = temp_dir("study-cache");
  const std::string args =
      "study --quick --json --modes 0.56:0.03 --sweep-points 0 --cache " + d + "/c";
  const auto first = run_cli(args);
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  const auto again = run_cli(args);
  REQUIRE(again.exit_code == 0);
  // Every flight of the rerun comes from the cache: the reference's as well
  // as the estimators' (the count once missed the reference's).
  const auto j = again.json();
  long reference = 0;
  for (const auto& sh : j["shapers"]) reference += sh["reference"]["total_flights"].get<long>();
  CHECK(reference > 0);
  CHECK(j["evaluated"].get<long>() == 0);
  CHECK(j["cached"].get<long>() >= reference + first.json()["evaluated"].get<long>());
}

TEST_CASE("an infeasible design exits 1 and says so on stderr", "[apps][reliability][design]") {
  const auto r = run_cli(
      "design --constraint 'std:alpha<=0.0001' --check none --max-evaluations 4 --nodes 3 "
      "--random-starts 0 --start robust --no-comparison --horizon 8 --json");
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("design infeasible") != std::string::npos);
  CHECK(r.json()["feasible"] == false);
}
