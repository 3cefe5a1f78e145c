// gsashape paper: a --quick run completes, its tables hold numbers beside the
// paper's, Table II reproduces from the paper's modes, files are written, and
// bad input exits 2.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cli_support.hpp"

using gsashape::test::run_cli;
namespace fs = std::filesystem;

namespace {

bool non_empty_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && fs::file_size(p, ec) > 0;
}

// Column index of `name` in a table's JSON.
std::size_t column(const nlohmann::json& table, const std::string& name) {
  const auto& cols = table.at("columns");
  for (std::size_t j = 0; j < cols.size(); ++j) {
    if (cols[j] == name) return j;
  }
  FAIL("no column " << name);
  return 0;
}

// Checks the Table II rows of a paper --json result.
void check_table_ii(const nlohmann::json& t) {
  // The paper prints 4 decimals: a correctly rounded value is within half a
  // unit of the 4th decimal of ours (plus a hair for binary representation).
  constexpr double kRounding = 0.5e-4 + 1e-9;
  // The minimax 0.1234 entries are 0.1233499 rounded twice (to 0.12335, then
  // 0.1234, docs/results.md): one unit of the 4th decimal.
  constexpr double kDoubleRounding = 1e-4 + 1e-9;
  int compared = 0;
  for (const auto& row : t["rows"]) {
    const std::string entry = row[0];
    for (std::size_t c = 1; c + 1 < row.size(); c += 2) {
      if (!row[c].is_number() || !row[c + 1].is_number()) {
        CHECK(row[c].is_number() == row[c + 1].is_number());  // same impulse count
        continue;
      }
      const double ours = row[c], paper = row[c + 1];
      INFO(entry << " column " << t["columns"][c]);
      if (entry == "A_4" && c == 5) {
        // The paper's minimax A_4 is a misprint (spec §5): 0.1956 for 0.1959.
        CHECK(std::abs(ours - 0.1959) <= kRounding);
        CHECK(std::abs(ours - paper) > 2e-4);
        continue;
      }
      const bool twice = c == 5 && entry.rfind("A_", 0) == 0 && std::abs(paper - 0.1234) < 1e-12;
      CHECK(std::abs(ours - paper) <= (twice ? kDoubleRounding : kRounding));
      ++compared;
    }
  }
  // non-robust: 4 times + 4 amplitudes; robust: 9 + 9; minimax: 9 + 9 less A_4.
  CHECK(compared == 8 + 18 + 17);
}

}  // namespace

TEST_CASE("paper --quick writes every table, file and figure", "[apps][paper]") {
  const std::string dir = gsashape::test::temp_dir("paper") + "/out";
  const auto r = run_cli("paper --quick --json --out " + dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  REQUIRE(j.contains("paper_tables"));
  const auto& tables = j["paper_tables"];
  for (const char* id : {"table_II", "table_III", "table_IV", "table_V", "table_VI"}) {
    INFO(id);
    REQUIRE(tables.contains(id));
    const auto& t = tables[id];
    REQUIRE(!t["rows"].empty());
    // Each row has a paper number and at least one number of ours.
    const std::size_t paper_col =
        std::string(id) == "table_II" || std::string(id) == "table_IV" ? 2 : column(t, "paper");
    int ours = 0;
    for (const auto& row : t["rows"]) {
      if (row[paper_col].is_number()) ++ours;
    }
    CHECK(ours > 0);
    CHECK(non_empty_file(fs::path(dir) / "data" / (std::string(id) + ".csv")));
  }
  // Tables III and V: every statistic of ours is a finite number. Table V's
  // column is the designs' check, named as such (it is a quadrature by default).
  for (const char* id : {"table_III", "table_V"}) {
    const auto& t = tables[id];
    const std::size_t mc =
        column(t, std::string(id) == "table_V" ? "check (this project)" : "MC (this project)");
    const std::size_t pce = column(
        t, std::string(id) == "table_V" ? "estimator (this project)" : "PCE (this project)");
    for (const auto& row : t["rows"]) {
      CHECK(row[mc].is_number());
      CHECK(row[pce].is_number());
    }
  }
  // The GSA columns say which check ran (quadrature by default), never "MC" for it.
  for (const char* id : {"table_V", "table_VI"}) {
    INFO(id);
    const std::string note = tables[id]["note"];
    CHECK(note.find("composite Gauss quadrature") != std::string::npos);
    CHECK(note.find("MC:") == std::string::npos);
  }
  CHECK(tables["table_III"]["rows"].size() == 16);  // 4 shapers x 4 statistics
  CHECK(tables["table_VI"]["rows"].size() == 8);    // 2 designs x 4 effects
  for (const char* key : {"timings", "designs", "statistics", "modes", "paper_reported"}) {
    INFO(key);
    CHECK(j.contains(key));
  }
  CHECK(j["designs"]["shapley"]["constraints"].size() == 1);
  for (const char* f :
       {"results.json", "index.html", "report.json", "figures/flight_path.png", "figures/swing.png",
        "figures/spectrum.png", "figures/impulses.png", "figures/sensitivity.png",
        "figures/heatmap_none.png", "figures/heatmap_gsa.png", "figures/heatmap_gsa_shapley.png",
        "figures/indices.png", "figures/pce_vs_mc.png"}) {
    INFO(f);
    CHECK(non_empty_file(fs::path(dir) / f));
  }
  // results.json is the same object as the --json output.
  const auto written = nlohmann::json::parse(std::ifstream(fs::path(dir) / "results.json"));
  CHECK(written["paper_tables"] == tables);
  check_table_ii(tables["table_II"]);
}

TEST_CASE("paper rejects bad input with exit 2 and a missing gnuplot with exit 1",
          "[apps][paper]") {
  const auto bad = run_cli("paper --mc-samples 1 --out /tmp/unused-gsashape-paper");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--mc-samples") != std::string::npos);
  const std::string bin = std::getenv("GSASHAPE_BIN");
  // With gnuplot unavailable the run stops before any flight, exit 1.
  const std::string dir = gsashape::test::temp_dir("paper3");
  const int rc = std::system(("GSASHAPE_GNUPLOT=/nonexistent/gnuplot " + bin +
                              " paper --quick --out " + dir + "/o >/dev/null 2>" + dir + "/err")
                                 .c_str());
  CHECK(WEXITSTATUS(rc) == 1);
  std::ifstream err(dir + "/err");
  const std::string msg((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  CHECK(msg.find("gnuplot") != std::string::npos);
  CHECK(!fs::exists(fs::path(dir) / "o" / "index.html"));
}
