// gsashape report: the files of a report, a report of a design result, bad
// input (exit 2), a missing gnuplot (exit 1), and the report opened in
// headless Chromium (skipped with a warning when Chromium is not installed).
#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "cli_support.hpp"

using gsashape::test::run_cli;
namespace fs = std::filesystem;

namespace {

// A small report: 3x3 heat maps, 8 MC base samples (32 flights), 3x3 PCE.
const std::string kSmall = "report --grid 3 --mc-samples 8 --pce-nodes 3 ";

const std::vector<std::string> kFigures = {
    "figures/flight_path.png",    "figures/swing.png",          "figures/spectrum.png",
    "figures/impulses.png",       "figures/sensitivity.png",    "figures/indices.png",
    "figures/pce_vs_mc.png",      "figures/heatmap_none.png",   "figures/heatmap_nonrobust.png",
    "figures/heatmap_robust.png", "figures/heatmap_minimax.png"};

bool non_empty_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && fs::file_size(p, ec) > 0;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every value of attribute `attr` of tag `tag` in an HTML document.
std::vector<std::string> attributes(const std::string& html, const std::string& tag,
                                    const std::string& attr) {
  std::vector<std::string> out;
  const std::regex re("<" + tag + "\\b[^>]*\\b" + attr + "=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator();
       ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

// The text of every <td class="num"> cell.
std::vector<std::string> numeric_cells(const std::string& html) {
  std::vector<std::string> out;
  const std::regex re("<td class=\"num\">([^<]*)</td>");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator();
       ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

// Checks the links and images of a report's HTML (the file as written, or
// the DOM a browser built from it) against the report directory.
void check_targets(const std::string& html, const fs::path& dir) {
  const auto images = attributes(html, "img", "src");
  CHECK(images.size() >= kFigures.size());
  for (const auto& src : images) {
    INFO("img src " << src);
    CHECK(src.find("://") == std::string::npos);  // relative: no network
    CHECK(non_empty_file(dir / src));
  }
  const auto links = attributes(html, "a", "href");
  CHECK(!links.empty());
  std::set<std::string> anchors;
  for (const auto& id : attributes(html, "h2", "id")) anchors.insert(id);
  for (const auto& href : links) {
    INFO("a href " << href);
    if (href.rfind("#", 0) == 0) {
      CHECK(anchors.count(href.substr(1)) == 1);
      continue;
    }
    CHECK(href.find("://") == std::string::npos);
    CHECK(non_empty_file(dir / href));
  }
  const auto cells = numeric_cells(html);
  CHECK(cells.size() > 50);
  for (const auto& c : cells) {
    INFO("numeric cell '" << c << "'");
    char* end = nullptr;
    const double v = std::strtod(c.c_str(), &end);
    CHECK(end != c.c_str());
    CHECK(*end == '\0');
    CHECK(std::isfinite(v));
  }
}

int run_shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("report writes index.html, report.json, every figure and CSV", "[apps][report]") {
  const std::string dir = gsashape::test::temp_dir("report") + "/out";
  const auto r = run_cli(kSmall + "--json --out " + dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  for (const char* key : {"statistics", "tables", "grid", "shapers", "modes", "index"}) {
    INFO(key);
    CHECK(j.contains(key));
  }
  for (const char* s : {"none", "nonrobust", "robust", "minimax"}) {
    INFO(s);
    CHECK(j["statistics"][s]["mc"]["range_alpha_deg"]["mean"].is_number());
    CHECK(j["statistics"][s]["pce"]["range_beta_deg"]["shapley"]["length"].is_number());
    CHECK(j["statistics"][s]["mc"]["flights"] == 32);
    CHECK(j["grid"][s]["range_alpha_deg"].size() == 9);
  }
  for (const auto& f : kFigures) {
    INFO(f);
    CHECK(non_empty_file(fs::path(dir) / f));
  }
  for (const auto& t : j["tables"]) {
    INFO(t["id"]);
    CHECK(non_empty_file(fs::path(dir) / "data" / (t["id"].get<std::string>() + ".csv")));
  }
  const std::string html = slurp(fs::path(dir) / "index.html");
  CHECK(html.find("<style>") != std::string::npos);  // inline CSS
  CHECK(html.find("<link") == std::string::npos);    // nothing fetched
  CHECK(html.find("<script") == std::string::npos);
  check_targets(html, dir);
  CHECK(nlohmann::json::parse(slurp(fs::path(dir) / "report.json"))["tables"] == j["tables"]);
}

TEST_CASE("report over three inputs: a column per input, the heat-map axes chosen and stated",
          "[apps][report]") {
  const std::string dir = gsashape::test::temp_dir("report-three") + "/out";
  const auto r = run_cli(
      "report --grid 3 --mc-samples 4 --pce-nodes 3 --uncertain plant.uav_mass=uniform:2.7:3.3 "
      "--json --out " +
      dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  const std::vector<std::string> names{"mass", "length", "plant.uav_mass"};
  CHECK(j["input_order"] == names);
  REQUIRE(j["inputs"].size() == 3);
  CHECK(j["inputs"]["plant.uav_mass"] == "uniform:2.7:3.3");
  // The index table: S, ST and Sh for each of the three inputs.
  const nlohmann::json* indices = nullptr;
  for (const auto& t : j["tables"])
    if (t["id"] == "indices") indices = &t;
  REQUIRE(indices != nullptr);
  const std::vector<std::string> columns{"shaper", "estimator", "output",
                                         "S_m",    "S_L",       "S_plant.uav_mass",
                                         "ST_m",   "ST_L",      "ST_plant.uav_mass",
                                         "Sh_m",   "Sh_L",      "Sh_plant.uav_mass"};
  CHECK((*indices)["columns"] == columns);
  CHECK((*indices)["rows"].size() == 4 * 2 * 2);  // shapers x (MC, PCE) x outputs
  // Flights: MC N 2^3 per shaper (Shapley needs every subset), PCE 3^3 on its grid.
  CHECK(j["flights_per_shaper"]["monte_carlo"] == 32);
  CHECK(j["flights_per_shaper"]["pce"] == 27);
  CHECK(j["flights_per_shaper"]["pce_source"] == "3x3x3 Gauss grid");
  for (const char* s : {"none", "nonrobust", "robust", "minimax"}) {
    INFO(s);
    CHECK(j["statistics"][s]["mc"]["flights"] == 32);
    // PCE Shapley effects of each output share out its variance: they sum to 1.
    for (const char* o : {"range_alpha_deg", "range_beta_deg"}) {
      INFO(o);
      const auto& sh = j["statistics"][s]["pce"][o]["shapley"];
      REQUIRE(sh.size() == 3);
      double sum = 0.0;
      for (const auto& name : names) sum += sh[name].get<double>();
      CHECK(std::abs(sum - 1.0) <= 1e-12);
    }
  }
  // The heat-map axes: two distinct inputs in input order, the two largest
  // summed Shapley effects of the unshaped flight by PCE; the third held.
  const auto& h = j["heatmaps"];
  REQUIRE(h["axes"].size() == 2);
  const std::string ax = h["axes"][0], ay = h["axes"][1];
  const auto pos = [&names](const std::string& n) {
    return std::find(names.begin(), names.end(), n) - names.begin();
  };
  CHECK(pos(ax) < pos(ay));
  CHECK(pos(ay) < 3);
  std::string held;
  for (const auto& n : names)
    if (n != ax && n != ay) held = n;
  REQUIRE(!held.empty());
  double influence_sum = 0.0;
  for (const auto& n : names) {
    INFO(n);
    const double v = h["shapley_sum_pce"][n].get<double>();
    double expected = 0.0;
    for (const char* o : {"range_alpha_deg", "range_beta_deg"})
      expected += j["statistics"]["none"]["pce"][o]["shapley"][n].get<double>();
    CHECK(v == expected);
    influence_sum += v;
  }
  CHECK(std::abs(influence_sum - 2.0) <= 2e-12);
  CHECK(h["shapley_sum_pce"][ax].get<double>() >= h["shapley_sum_pce"][held].get<double>());
  CHECK(h["shapley_sum_pce"][ay].get<double>() >= h["shapley_sum_pce"][held].get<double>());
  const std::string choice = h["choice"];
  CHECK(choice.find(ax + " and " + ay) == 0);
  CHECK(choice.find("Shapley") != std::string::npos);
  CHECK(h["nominal"][held]["axis"] == false);
  CHECK(h["nominal"][ax]["axis"] == true);
  // The held values: the scenario's own (inside every support here).
  CHECK(h["nominal"]["plant.uav_mass"]["value"] == 3.0);
  CHECK(h["nominal"]["plant.uav_mass"]["source"] == "flight scenario");
  // The grid spans the axes' supports, n x n flights per shaper.
  const auto& g = j["grid"]["none"];
  const std::string cx = ax == "mass" ? "mass_kg" : ax == "length" ? "length_m" : ax;
  REQUIRE(g[cx].size() == 9);
  CHECK(g["range_alpha_deg"].size() == 9);
  // The page says it all: every input, the axes and why, the flights.
  const std::string html = slurp(fs::path(dir) / "index.html");
  CHECK(html.find("<code>plant.uav_mass</code> ~ uniform:2.7:3.3 (nominal 3.0000") !=
        std::string::npos);
  CHECK(html.find("Heat maps over (" + ax + ", " + ay + ")") != std::string::npos);
  CHECK(html.find("Axes: " + ax + " and " + ay) != std::string::npos);
  CHECK(html.find("N 2^3 = 32 flights per shaper") != std::string::npos);
  CHECK(html.find("Sh_plant.uav_mass") != std::string::npos);
  check_targets(html, dir);
  const std::string csv = slurp(fs::path(dir) / "data/indices_alpha.csv");
  CHECK(csv.rfind("shaper_index,S_m,ST_m,Sh_m,Sh_m_pce,S_L,ST_L,Sh_L,Sh_L_pce,S_plant.uav_mass,"
                  "ST_plant.uav_mass,Sh_plant.uav_mass,Sh_plant.uav_mass_pce\n",
                  0) == 0);
}

TEST_CASE("report --design summarises a design result on its own bounds", "[apps][report]") {
  const std::string tmp = gsashape::test::temp_dir("report-design");
  // The fields report reads from a `gsashape design --out` result.
  gsashape::test::write_text(tmp + "/r.json", R"({
    "shaper": {"times": [0, 0.9, 1.8], "amplitudes": [0.25, 0.5, 0.25]},
    "inputs": {"mass": "uniform:0.4:0.8", "length": "uniform:0.8:1.2"},
    "modes": [{"frequency_hz": 0.5615, "damping_ratio": 0.0318}],
    "status": "converged: xtol_rel reached", "iterations": 12, "flights": 1300,
    "estimator": "pce",
    "constraints": [{"name": "shapley(length, range_alpha_deg) <= 0.85", "limit": 0.85,
                     "surrogate": 0.84, "check": 0.86, "satisfied": true}]})");
  const std::string dir = tmp + "/out";
  const auto r = run_cli(kSmall + "--json --design " + tmp + "/r.json --out " + dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j["inputs"]["mass"] == "uniform:0.4:0.8");
  CHECK(j["inputs"]["length"] == "uniform:0.8:1.2");
  CHECK(j["statistics"]["design"]["mc"]["range_alpha_deg"]["mean"].is_number());
  CHECK(j["shapers"].size() == 5);  // none, three classic, the design
  // The classic shapers come from the design's single mode: ZV has 2 impulses.
  CHECK(j["shapers"][1]["shaper"]["times"].size() == 2);
  // The heat map spans the design's bounds.
  const auto& m = j["grid"]["design"]["mass_kg"];
  CHECK(m.front().get<double>() == Approx(0.4));
  CHECK(m.back().get<double>() == Approx(0.8));
  bool has_constraints = false;
  for (const auto& t : j["tables"]) has_constraints |= t["id"] == "design_constraints";
  CHECK(has_constraints);
  CHECK(non_empty_file(fs::path(dir) / "figures/heatmap_design.png"));
}

TEST_CASE("report --design of three inputs: the design's Shapley column for each",
          "[apps][report]") {
  const std::string tmp = gsashape::test::temp_dir("report-design-three");
  gsashape::test::write_text(tmp + "/r.json", R"({
    "shaper": {"times": [0, 0.9, 1.8], "amplitudes": [0.25, 0.5, 0.25]},
    "inputs": {"mass": "uniform:0.4:0.8", "length": "uniform:0.8:1.2",
               "plant.uav_mass": "uniform:2.5:2.9"},
    "modes": [{"frequency_hz": 0.5615, "damping_ratio": 0.0318}],
    "estimator": "pce",
    "comparison": {"none": {"range_alpha_deg": {"mean": 1, "std": 0.5, "shapley":
                   {"mass": 0.25, "length": 0.5, "plant.uav_mass": 0.125}}}}})");
  const auto r = run_cli("report --grid 3 --mc-samples 4 --pce-nodes 3 --json --design " + tmp +
                         "/r.json --out " + tmp + "/out");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = r.json();
  CHECK(j["input_order"] == std::vector<std::string>{"mass", "length", "plant.uav_mass"});
  const nlohmann::json* stats = nullptr;
  for (const auto& t : j["tables"])
    if (t["id"] == "design_statistics") stats = &t;
  REQUIRE(stats != nullptr);
  const auto& cols = (*stats)["columns"];
  REQUIRE(cols.size() == 2 + 2 * (2 + 3));
  CHECK(cols[4] == "Sh_m(R_α)");
  CHECK(cols[6] == "Sh_plant.uav_mass(R_α)");
  CHECK(cols[11] == "Sh_plant.uav_mass(R_β)");
  CHECK((*stats)["rows"][0][6] == 0.125);
  // 2.9 kg < the scenario's 3 kg: held at the mean.
  CHECK(j["heatmaps"]["nominal"]["plant.uav_mass"]["value"] == 2.7);
}

TEST_CASE("report rejects bad input with exit 2 naming the file or field", "[apps][report]") {
  const std::string tmp = gsashape::test::temp_dir("report-bad");
  gsashape::test::write_text(tmp + "/malformed.json", "{\"shaper\": [1, 2");
  gsashape::test::write_text(tmp + "/noshaper.json", "{\"status\": \"converged\"}");
  gsashape::test::write_text(tmp + "/badtimes.json",
                             R"({"shaper": {"times": [0, "x"], "amplitudes": [0.5, 0.5]},
                                 "inputs": {"mass": "uniform:0.2:1", "length": "uniform:0.2:1.8"}})");
  gsashape::test::write_text(tmp + "/noinputs.json",
                             R"({"shaper": {"times": [0], "amplitudes": [1]}})");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--design " + tmp + "/missing.json", "missing.json"},
      {"--design " + tmp + "/malformed.json", "malformed.json"},
      {"--design " + tmp + "/noshaper.json", "\"shaper\""},
      {"--design " + tmp + "/badtimes.json", "shaper.times"},
      {"--design " + tmp + "/noinputs.json", "\"inputs\""},
      {"--grid 1", "--grid"},
      {"--mc-samples 1", "--mc-samples"},
      {"--modes 0.5", "--modes"},
  };
  for (const auto& [args, field] : cases) {
    INFO(args);
    const auto r = run_cli("report --out " + tmp + "/o " + args);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(field) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);  // one line
  }
}

TEST_CASE("report exits 1 with a clear message when gnuplot is missing", "[apps][report]") {
  const std::string tmp = gsashape::test::temp_dir("report-nognuplot");
  const std::string bin = std::getenv("GSASHAPE_BIN");
  const int rc = run_shell("GSASHAPE_GNUPLOT=/nonexistent/gnuplot " + bin + " " + kSmall +
                           "--out " + tmp + "/o >/dev/null 2>" + tmp + "/err");
  CHECK(rc == 1);
  const std::string err = slurp(tmp + "/err");
  CHECK(err.find("gnuplot") != std::string::npos);
  CHECK(err.find("gnuplot-nox") != std::string::npos);
  CHECK(!fs::exists(fs::path(tmp) / "o" / "index.html"));
}

TEST_CASE("the report loads in headless Chromium with every image and table",
          "[apps][report][browser]") {
  std::string chromium;
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (fs::exists(c)) {
      chromium = c;
      break;
    }
  }
  if (chromium.empty()) {
    WARN(
        "SKIPPED: Chromium is not installed (Debian: apt-get install chromium); the report "
        "was not opened in a browser");
    return;
  }
  const std::string tmp = gsashape::test::temp_dir("report-browser");
  const std::string dir = tmp + "/out";
  const auto r = run_cli(kSmall + "--out " + dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  // A probe copy of the page that records, after the load event, how many
  // images the browser decoded: a missing or corrupt PNG has naturalWidth 0.
  std::string html = slurp(fs::path(dir) / "index.html");
  const std::string probe =
      "<script>window.addEventListener('load',function(){var im=document.images,ok=0,bad=[];"
      "for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)ok++;else "
      "bad.push(im[i].getAttribute('src'));}var d=document.createElement('div');d.id='probe';"
      "d.setAttribute('data-images',im.length);d.setAttribute('data-loaded',ok);"
      "d.setAttribute('data-broken',bad.join(' '));document.body.appendChild(d);});</script>";
  const auto at = html.rfind("</body>");
  REQUIRE(at != std::string::npos);
  html.insert(at, probe);
  gsashape::test::write_text(dir + "/probe.html", html);
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--virtual-time-budget=10000 --user-data-dir=" +
      tmp + "/profile ";
  const int rc = run_shell(chromium + flags + "--dump-dom file://" + dir + "/probe.html > " + tmp +
                           "/dom.html 2> " + tmp + "/chromium.err");
  INFO(slurp(tmp + "/chromium.err"));
  REQUIRE(rc == 0);
  const std::string dom = slurp(tmp + "/dom.html");
  REQUIRE(dom.find("</html>") != std::string::npos);
  CHECK(dom.find("<h1>") != std::string::npos);
  check_targets(dom, dir);
  const std::regex probe_re(
      "id=\"probe\" data-images=\"(\\d+)\" data-loaded=\"(\\d+)\" data-broken=\"([^\"]*)\"");
  std::smatch m;
  REQUIRE(std::regex_search(dom, m, probe_re));
  INFO("broken images: " << m[3]);
  CHECK(std::stoi(m[1]) >= static_cast<int>(kFigures.size()));
  CHECK(m[1] == m[2]);  // every image decoded
  // A screenshot renders the page as a reader sees it.
  const int shot = run_shell(chromium + flags + "--window-size=1280,2000 --screenshot=" + tmp +
                             "/shot.png file://" + dir + "/index.html > /dev/null 2>&1");
  CHECK(shot == 0);
  CHECK(non_empty_file(tmp + "/shot.png"));
}
