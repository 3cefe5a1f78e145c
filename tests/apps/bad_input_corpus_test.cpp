// The bad-input corpus: every malformed flag, config, CSV, JSON file and path
// below must end in exit 2 with exactly one line on stderr naming the field,
// nothing on stdout, and the case's directory exactly as it was (no file
// created, replaced or truncated). Each case fails before any flight, so the
// whole corpus runs in seconds, in the sanitizer build too.
//
// A case is shell words for gsashape; "{d}" is the case's own directory (also
// the working directory), and `files` are written there first. `field` is what
// the one line must contain. Cases found by the fuzz targets (tests/fuzz/)
// belong here as regressions.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;

struct File {
  const char* name;
  std::string content;
};

struct BadInput {
  std::string args;
  std::string field;
  std::vector<File> files = {};
};

const std::string kShaper = R"({"times": [0, 0.9], "amplitudes": [0.5, 0.5]})";
const std::string kModel =
    R"({"format": "gsashape-pce/1", "inputs": [{"name": "x", "distribution": "uniform:0:1",)"
    R"( "family": "legendre"}], "outputs": [{"name": "y", "method": "ols", "degree": 1,)"
    R"( "indices": [[0], [1]], "coefficients": [1.0, 0.5]}]})";
const std::string kRuns = "x1,x2,y\n0.1,0.2,1\n0.5,0.6,2\n0.9,0.3,3\n0.4,0.8,4\n";

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) {
    s.replace(p, from.size(), to);
  }
  return s;
}

// Everything observable about a directory tree: names, types, sizes,
// modification times and contents.
std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    struct stat st {};
    ::lstat(e.path().c_str(), &st);
    std::string v = std::to_string(st.st_mode) + " " + std::to_string(st.st_size) + " " +
                    std::to_string(st.st_mtim.tv_sec) + "." + std::to_string(st.st_mtim.tv_nsec);
    if (S_ISREG(st.st_mode)) {
      std::ifstream in(e.path(), std::ios::binary);
      std::ostringstream c;
      c << in.rdbuf();
      v += ' ';
      v += c.str();
    }
    s[fs::relative(e.path(), dir).string()] = v;
  }
  return s;
}

struct Outcome {
  int code = -1;
  std::string out, err;
};

Outcome run_in(const std::string& dir, const std::string& args) {
  const char* bin = std::getenv("GSASHAPE_BIN");
  REQUIRE(bin != nullptr);
  const std::string io = gsashape::test::temp_dir("corpus-io");
  const std::string cmd =
      "cd '" + dir + "' && " + bin + " " + args + " >" + io + "/out 2>" + io + "/err </dev/null";
  const int status = std::system(cmd.c_str());
  Outcome o;
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream out(io + "/out"), err(io + "/err");
  std::ostringstream so, se;
  so << out.rdbuf();
  se << err.rdbuf();
  o.out = so.str();
  o.err = se.str();
  fs::remove_all(io);
  return o;
}

void check_corpus(const std::vector<BadInput>& cases) {
  for (const auto& c : cases) {
    const std::string dir = gsashape::test::temp_dir("corpus");
    for (const auto& f : c.files) {
      fs::create_directories(fs::path(dir + "/" + f.name).parent_path());
      gsashape::test::write_text(dir + "/" + f.name, f.content);
    }
    fs::create_directory(dir + "/sub");  // an existing directory, for "a directory given as a file"
    gsashape::test::write_text(dir + "/keep.csv", "existing content\n");  // must survive
    const auto before = snapshot(dir);
    const std::string args = replace_all(c.args, "{d}", dir);
    const Outcome o = run_in(dir, args);
    INFO("gsashape " << args);
    INFO("stderr: " << o.err);
    CHECK(o.code == 2);
    CHECK(o.out.empty());
    // Exactly one line, ending in a newline, naming the field.
    CHECK(!o.err.empty());
    CHECK(o.err.find('\n') == o.err.size() - 1);
    CHECK(o.err.find(c.field) != std::string::npos);
    CHECK(snapshot(dir) == before);
    fs::remove_all(dir);
  }
}

}  // namespace

TEST_CASE("bad flags of every command exit 2 naming the flag", "[apps][corpus]") {
  check_corpus({
      {"", "subcommand"},
      {"simulat", "did you mean 'simulate'"},
      {"desing --json", "did you mean 'design'"},
      {"montecarlo", "unknown command"},
      {"simulate --mas 0.5", "did you mean '--mass'"},
      {"simulate --trace-intervall 0.1", "--trace-interval"},
      {"simulate --mass", "--mass"},
      {"simulate --mass abc", "--mass"},
      {"simulate --mass ''", "--mass"},
      {"simulate --mass nan", "--mass"},
      {"simulate --mass inf", "--mass"},
      {"simulate --mass 1e999", "--mass"},
      // CLI11 read hexadecimal ("0x10" = 16) for number flags, where every
      // other number (LO:HI, specs, CSV cells) is decimal only.
      {"simulate --mass 0x10", "--mass: \"0x10\": expected a decimal number"},
      {"simulate --mass 0x1p-1", "--mass: \"0x1p-1\": expected a decimal number"},
      {"pce --nodes 0x3", "--nodes: \"0x3\": expected a decimal number"},
      {"mc --samples 0X10", "--samples: \"0X10\": expected a decimal number"},
      {"mc --threads 0x2", "--threads: \"0x2\": expected a decimal number"},
      {"study --split 0.5,0x1", "--split: \"0x1\": expected a decimal number"},
      // The type named is the parsed command's: --mass is a number in
      // simulate, identify and shapers (it was "a value of type TEXT", from paper).
      {"simulate --mass 1_0", "--mass = \"1_0\": expected a number"},
      {"identify --length x", "--length = \"x\": expected a number"},
      {"shapers --mass on", "--mass = \"on\": expected a number"},
      {"simulate --mass -1", "--mass (plant.payload_mass) = -1"},
      {"simulate --mass 0", "--mass (plant.payload_mass) = 0"},
      {"simulate --length 0", "--length (plant.cable_length) = 0"},
      {"simulate --length -2", "--length (plant.cable_length) = -2"},
      {"simulate --length ''", "--length"},
      {"simulate --horizon 0", "--horizon (flight.duration) = 0"},
      {"simulate --horizon -1", "--horizon (flight.duration) = -1"},
      {"simulate --horizon nan", "--horizon"},
      {"simulate --rtol 0", "--rtol (integrator.rtol) = 0"},
      {"simulate --rtol -1", "--rtol (integrator.rtol) = -1"},
      {"simulate --atol 0", "--atol (integrator.atol) = 0"},
      {"simulate --trace-interval 0", "--trace-interval"},
      {"simulate --trace-interval -1", "--trace-interval"},
      {"simulate --trace {d}/t.csv --trace-interval 1e-9", "--trace-interval"},
      {"simulate --trace {d}/keep.csv --trace-interval 1e-9", "--trace-interval"},
      {"simulate --json --extra", "--extra"},
      {"simulate stray", "stray"},
      {"identify --window-start -1", "--window-start"},
      {"identify --window-start 20", "--window-start"},
      // A bad end is named as itself (it was "--window-start = 2: expected
      // 0 <= start < end = nan s").
      {"identify --window-end nan", "--window-end = nan: expected a finite time > 0 s"},
      {"identify --window-end -1", "--window-end = -1"},
      {"identify --interpolation cubic", "--interpolation"},
      {"identify --interpolation ''", "--interpolation"},
      {"identify --zero-padding 0", "zero_padding"},
      {"identify --zero-padding x", "--zero-padding"},
      {"shapers --modes ''", "--modes"},
      {"shapers --modes abc", "--modes[0]"},
      {"shapers --modes 0.5", "--modes[0]"},
      {"shapers --modes 0.5:2", "--modes[0]"},
      {"shapers --modes -1:0.1", "--modes[0]"},
      {"shapers --modes 0.5:0.1,", "--modes[1]"},
      {"shapers --modes 0.5:0.1,x:0.1", "--modes[1]"},
      {"shapers --modes 0.5:0.1 --minimax-band 1.3:0.7", "--minimax-band"},
      {"shapers --modes 0.5:0.1 --minimax-band x", "--minimax-band"},
      {"shapers --modes 0.5:0.1 --ei-vtol 0", "--ei-vtol"},
      {"shapers --modes 0.5:0.1 --ei-vtol 50", "--ei-vtol"},
      {"shapers --modes 0.5:0.1 --ei-vtol -5", "--ei-vtol"},
      {"shapers --modes 0.5:0.1 --tolerance 0", "--tolerance"},
      {"shapers --modes 0.5:0.1 --tolerance -1", "--tolerance"},
      {"mc --samples 1", "--samples"},
      {"mc --uncertain plant.wings=uniform:1:2", "--uncertain = \"plant.wings\""},
      {"mc --uncertain plant.actuation=uniform:0:1", "--uncertain = \"plant.actuation\""},
      {"mc --uncertain plant.uav_mass", "--uncertain = \"plant.uav_mass\": expected KEY=DIST"},
      {"pce --uncertain controller.xy.kp=normal:1:0.1", "--uncertain controller.xy.kp"},
      {"mc --mass 0.3:0.9 --uncertain mass=uniform:0.3:1", "expected each parameter once"},
      {"simulate --duration 1 --horizon 2", "--duration"},
      {"mc --samples 0", "--samples"},
      {"mc --samples -5", "--samples"},
      {"mc --samples 1e4", "--samples = \"1e4\": expected an integer written in digits (10000)"},
      // mc streams, so only what cannot be counted or cannot fit is refused: N
      // whose 4 N flights overflow 64 bits; a Latin hypercube (its permutations
      // grow with N), --cache (it holds every flight), or a chunk beyond memory.
      {"mc --samples 3000000000000000000",
       "--samples = 3000000000000000000: expected at most 2305843009213693951"},
      {"mc --samples 1000000000000 --design lhs", "--samples = 1000000000000: needs"},
      {"mc --samples 1000000000000 --cache {d}/c", "--samples = 1000000000000: needs"},
      {"mc --samples 2000000000000 --chunk-samples 1000000000000",
       "--chunk-samples = 1000000000000: needs"},
      {"mc --chunk-samples 0", "--chunk-samples = 0"},
      {"mc --samples abc", "--samples"},
      {"mc --seed -1", "--seed"},
      {"mc --design foo", "--design"},
      {"mc --design ''", "--design"},
      {"mc --mass 1:0.5", "--mass"},
      {"mc --mass 0:1", "--mass"},
      {"mc --mass 1", "--mass"},
      {"mc --mass uniform:1:0.5", "--mass"},
      {"mc --mass normal:0:1", "--mass"},
      {"mc --mass foo:1:2", "--mass"},
      {"mc --length ''", "--length"},
      {"mc --confidence 0", "confidence"},
      {"mc --confidence 1.5", "confidence"},
      {"mc --threads -1", "--threads"},
      {"pce --nodes 1", "--nodes"},
      {"pce --nodes 100", "--nodes"},
      {"pce --samples 10", "--samples"},
      {"pce --design sobol", "--samples"},
      {"pce --design sobol --samples 2", "--samples"},
      {"pce --design sobol --samples 2000000", "--samples"},
      {"pce --design foo --samples 10", "--design"},
      {"pce --method foo", "--method"},
      {"pce --method projection --design sobol --samples 10", "--method"},
      {"pce --qnorm 0", "--qnorm"},
      {"pce --qnorm 2", "--qnorm"},
      {"pce --degree -1", "--degree"},
      {"pce --degree 100", "--degree"},
      {"pce --solver foo", "--solver"},
      {"pce --seed -1", "--seed"},
      {"pce --max-flights 10", "--max-flights"},
      {"pce --method multi-element --max-flights 2", "--max-flights"},
      {"pce --method multi-element --tolerance 0", "--tolerance"},
      {"pce --split 0.5", "--split: expected --method multi-element"},
      {"pce --method multi-element --split 5", "--split: breaks = 5"},
      {"pce --method multi-element --split 0.6,0.4", "--split: breaks = 0.4"},
      {"pce --method multi-element --split 0.5 --nodes 4", "--nodes = 4: expected --samples"},
      {"pce --method multi-element --split 0.5 --samples 3", "--samples = 3"},
      {"pce --method multi-element --split 0.5 --max-flights 50", "--max-flights"},
      {"pce --method multi-element --split 0.5 --seed -1", "--seed = -1: expected >= 0"},
      {"pce --method multi-element --split 0.5 --degree 0", "--degree = 0: expected 1 .. 30"},
      {"pce --method multi-element --split nan", "--split"},
      {"pce --method multi-element --split 0.5 --allocate foo", "--allocate = \"foo\": expected equal or error"},
      {"pce --method multi-element --split 0.5 --allocate error --design lhs", "--allocate = error: expected --design sobol or mc"},
      {"pce --allocate equal", "--allocate: expected --method multi-element --split"},
      {"pce --split-input mass", "--split-input: expected --method multi-element --split"},
      {"pce --method multi-element --split 0.5 --split-input bogus",
       "--split-input = \"bogus\": expected mass, length or a numeric"},
      {"pce --method multi-element --split 3 --split-input plant.uav_mass",
       "--split-input = plant.uav_mass: expected one of the uncertain inputs (mass, length)"},
      {"pce --method multi-element --mass lognormal:-0.6:0.2 --split 0.6 --split-input mass",
       "--split-input = mass: expected a uniform input"},
      {"design --impulses 1", "--impulses"},
      {"design --impulses 100000", "--impulses = 100000: expected 2 .. 64"},
      {"design --impulses x", "--impulses"},
      {"design --nodes 1", "--nodes"},
      {"design --samples 1", "--samples"},
      {"design --check-flights 3", "--check-flights"},
      {"design --check-flights 1000000000000", "--check-flights"},
      {"design --check foo", "--check"},
      {"design --estimator foo", "--estimator"},
      {"design --algorithm foo", "algorithm"},
      {"design --objective ''", "--objective"},
      {"design --objective foo:alpha", "--objective"},
      {"design --objective mean:gamma", "--objective"},
      {"design --objective x*mean:alpha", "--objective weight"},
      {"design --objective q2:alpha", "--objective"},
      {"design --shapley-limit L:alpha", "--shapley-limit"},
      {"design --shapley-limit X:alpha:0.5", "--shapley-limit"},
      {"design --constraint std:alpha", "--constraint"},
      {"design --constraint 'std:alpha<=x'", "--constraint limit"},
      {"design --shaper-duration -1", "--shaper-duration"},
      {"design --shaper-duration abc", "--shaper-duration"},
      {"design --shaper-duration free --max-duration -5", "--max-duration"},
      {"design --max-duration 5", "--max-duration = 5: expected --shaper-duration free"},
      {"design --shaper-duration 3 --max-duration 5", "--max-duration"},
      // A t_f past the flight's end, as a --start shaper's last impulse: 20 s
      // gave a shaper simulate refuses, 1e308 "values: run 0, output 0 is not finite".
      {"design --shaper-duration 20 --modes 0.5:0.1 --check none --no-comparison "
       "--max-evaluations 2",
       "--shaper-duration = 20 s: expected < the flight's 15 s"},
      {"design --shaper-duration 1e308 --modes 0.5:0.1 --check none --no-comparison "
       "--max-evaluations 2",
       "--shaper-duration = 1e+308 s: expected < the flight's 15 s"},
      {"design --shaper-duration free --max-duration 1e308 --modes 0.5:0.1 --check none "
       "--no-comparison --max-evaluations 2",
       "--max-duration = 1e+308 s: expected < the flight's 15 s"},
      {"design --modes bad", "--modes[0]"},
      {"design --max-evaluations 0", "--max-evaluations"},
      {"design --max-evaluations 1", "--max-evaluations = 1: expected 2 .."},
      {"design --stall-tolerance -1", "--stall-tolerance = -1: expected a fraction in [0, 1)"},
      {"design --stall-tolerance nan", "--stall-tolerance"},
      {"design --gradients exact",
       "--gradients = \"exact\": expected sensitivity or differences"},
      {"design --shapley-limit L:alpha:1.5", "limit = 1.5: expected a limit in (0, 1)"},
      {"design --constraint 'std:alpha<=0'", "limit = 0: expected a limit > 0"},
      {"design --random-starts -1", "--random-starts"},
      {"design --seed -1", "--seed"},
      {"design --mass 2:1", "--mass"},
      {"design --threads x", "--threads"},
      {"fit --input x1=uniform:0:1 --output y", "--data"},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --input x2=uniform:0:1 --output y "
       "--method foo",
       "--method",
       {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1 --output y", "--input", {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input =uniform:0:1 --output y", "--input", {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=foo:0:1 --output y", "--input x1", {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --input x1=uniform:0:2 --output y",
       "given twice",
       {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output y --output y",
       "--output = y",
       {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output x1",
       "--output = x1",
       {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output z", "column 'z'", {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output y --qnorm 0",
       "--qnorm",
       {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output y --degree 99",
       "--degree",
       {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output y --solver foo",
       "--solver",
       {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:0.5 --output y", "column x1", {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --input x2=uniform:0:1 --output y "
       "--method projection",
       "--method = projection",
       {{"r.csv", kRuns}}},
      {"report --grid 1", "--grid"},
      {"report --grid 100000", "--grid"},
      {"report --mc-samples 1", "--mc-samples"},
      {"report --mc-samples 1000000000000", "--mc-samples"},
      {"report --pce-nodes 1", "--pce-nodes"},
      {"report --pce-nodes 1000", "--pce-nodes"},
      {"report --seed -1", "--seed"},
      {"report --modes bad", "--modes"},
      {"paper --mc-samples 1", "--mc-samples"},
      {"paper --mc-samples 1000000000000", "--mc-samples"},
      {"paper --grid 1", "--grid"},
      {"study --max-points 1", "--max-points"},
      {"study --max-points 100", "--max-points"},
      {"study --element-points 1", "--element-points"},
      {"study --reference-level 0", "--reference-level"},
      {"study --reference-level 9", "--reference-level"},
      {"study --seed -1", "--seed"},
      {"study --sweep-points 1", "--sweep-points"},
      {"study --reference-flights 4", "--reference-flights"},
      {"study --reference-flights 100", "reference.max_runs = 100: expected at least 128 flights"},
      {"study --figures {d}/figs", "--figures"},
      {"study --reference foo", "--reference"},
      {"study --sizes -5", "--sizes"},
      {"study --split x", "--split"},
  });
}

TEST_CASE("bad config files exit 2 naming the key", "[apps][corpus]") {
  auto toml = [](const std::string& text, const std::string& key,
                 const std::string& command = "simulate") {
    return BadInput{command + " --config {d}/c.toml", key, {{"c.toml", text}}};
  };
  check_corpus({
      {"simulate --config {d}/missing.toml", "--config"},
      {"simulate --config {d}/sub", "--config"},
      toml("[plant\nuav_mass = 1\n", "c.toml:1"),
      toml("plant.uav_mass = = 1\n", "c.toml:1"),
      toml("[plant]\nuav_mass = 1\nuav_mass = 2\n", "c.toml:3"),
      toml("[plantt]\nuav_mass = 1\n", "plantt.uav_mass"),
      toml("[plant]\nuavmass = 1\n", "plant.uavmass"),
      toml("[plant]\nuav_mass = \"x\"\n", "plant.uav_mass"),
      toml("[plant]\nuav_mass = inf\n", "plant.uav_mass"),
      toml("[plant]\nuav_mass = nan\n", "plant.uav_mass"),
      toml("[plant]\nuav_mass = -1\n", "uav_mass"),
      toml("[plant]\ngravity = [1, 2]\n", "plant.gravity"),
      toml("plant = 5\n", "plant"),
      toml("[controller]\nxy = 5\n", "controller.xy"),
      toml("[controller.xy]\nkp = true\n", "controller.xy.kp"),
      toml("[controller]\nenabled = 1\n", "controller.enabled"),
      toml("[integrator]\nrtol = \"x\"\n", "integrator.rtol"),
      toml("[integrator]\nmax_steps = 1.5\n", "integrator.max_steps"),
      toml("[flight]\nduration = true\n", "flight.duration"),
      toml("[reference]\nkind = \"jump\"\n", "reference.kind"),
      toml("[reference]\nkind = \"\"\n", "reference.kind"),
      toml("[reference]\nstart = [1, 2]\n", "reference.start"),
      toml("[reference]\ntarget = [1, \"a\", 3]\n", "reference.target"),
      toml("[mc]\nsamples = 1\n", "mc.samples = 1"),
      toml("[mc]\nsamples = 3000000000000000000\n", "mc.samples = 3000000000000000000"),
      toml("[mc]\nsamples = 1000000000000\ndesign = \"lhs\"\n", "mc.samples = 1000000000000: needs",
           "mc"),
      toml("[mc]\nsamples = 99999999999999999999\n", "c.toml:2"),
      toml("[mc]\nseed = -1\n", "mc.seed"),
      toml("[mc]\ndesign = \"foo\"\n", "mc.design"),
      toml("[mc]\ndesign = \"\"\n", "mc.design"),
      toml("[uncertainty]\nmass = \"foo\"\n", "uncertainty.mass"),
      toml("[uncertainty]\nmass = \"uniform:1:0.5\"\n", "uncertainty.mass"),
      toml("[uncertainty]\nmass = \"\"\n", "uncertainty.mass"),
      toml("[uncertainty]\nlength = 3\n", "uncertainty.length"),
      toml("[uncertainty]\nmass = \"normal:0:1\"\n", "uncertainty.mass", "mc"),
      toml("[design]\nimpulses = 1\n", "design.impulses"),
      toml("[design]\nimpulses = 100000\n", "design.impulses"),
      toml("[design]\nestimator = \"foo\"\n", "design.estimator"),
      toml("[design]\ncheck_flights = 3\n", "design.check_flights"),
      toml("[design]\ncheck = \"foo\"\n", "design.check"),
      toml("[design]\nstall_tolerance = 1.5\n", "design.stall_tolerance = 1.5"),
      toml("[design]\ngradients = \"adjoint\"\n", "design.gradients = \"adjoint\""),
      toml("[design]\nmax_duration = -5\n", "design.max_duration"),
      toml("[design]\nmax_duration = 5.0\n", "design.max_duration"),
      toml("[design]\nobjective = \"\"\n", "design.objective"),
      toml("[design]\nnodes = 1\n", "design.nodes"),
      toml("[design]\nmc_samples = 1\n", "design.mc_samples"),
      toml("[design]\nseed = -3\n", "design.seed"),
      toml("[design]\nrandom_starts = -1\n", "design.random_starts"),
      toml("[design]\nconstraints = [1]\n", "design.constraints"),
      // A t_f past the flight's end, from the config: named by its key, not
      // by the flag that was not given.
      toml("[design]\nduration = 20.0\nmodes = \"0.5:0.1\"\n",
           "design.duration = 20 s: expected < the flight's 15 s", "design --check none"),
      toml("[design]\nfree_duration = true\nmax_duration = 16.0\nmodes = \"0.5:0.1\"\n",
           "design.max_duration = 16 s: expected < the flight's 15 s", "design --check none"),
      toml("[pce]\nqnorm = \"x\"\n", "pce.qnorm"),
      toml("[pce]\nnodes = \"8\"\n", "pce.nodes"),
      toml("[pce]\nsolver = \"\"\n", "pce.solver"),
  });
}

TEST_CASE("bad CSV run tables exit 2 naming the line and column", "[apps][corpus]") {
  auto csv = [](const std::string& text, const std::string& field) {
    return BadInput{
        "fit --data {d}/r.csv --input x1=uniform:0:1 --output y", field, {{"r.csv", text}}};
  };
  check_corpus({
      {"fit --data {d}/missing.csv --input x1=uniform:0:1 --output y", "--data"},
      {"fit --data {d}/sub --input x1=uniform:0:1 --output y", "got a directory"},
      csv("", "--data"),
      csv("# only a comment\n", "--data"),
      csv("x1,y,y\n0.1,1,2\n", "'y' appears twice"),
      csv("x1,,y\n0.1,1,2\n", "header column 2 is empty"),
      csv("x1,y\n0.1\n", "r.csv:2"),
      csv("x1,y\n0.1,1,2\n", "r.csv:2"),
      csv("x1,y\n0.1,abc\n", "r.csv:2 column 'y'"),
      csv("x1,y\n0.1,nan\n", "r.csv:2 column 'y'"),
      csv("x1,y\n0.1,inf\n", "r.csv:2 column 'y'"),
      csv("x1,y\n0.1,1e999\n", "r.csv:2 column 'y'"),
      csv("x1,y\n0.1,\n", "r.csv:2 column 'y'"),
      csv("x1,y\n0.1,1 2\n", "r.csv:2 column 'y'"),
      csv("x1,y\n0.1,0x10\n", "r.csv:2 column 'y'"),
      csv("x1,y\n0.2,1\n1.5,2\n", "column x1"),
      csv("x2,y\n0.2,1\n", "column 'x1'"),
      {"eval --model {d}/m.json --data {d}/p.csv",
       "column 'x'",
       {{"m.json", kModel}, {"p.csv", "z\n0.5\n"}}},
      {"eval --model {d}/m.json --data {d}/p.csv",
       "column x",
       {{"m.json", kModel}, {"p.csv", "x\n1.5\n"}}},
      // The line is the file's, comments and blank lines counted (it was the
      // run's index + 2: "line 3" here).
      {"eval --model {d}/m.json --data {d}/p.csv",
       "p.csv: line 6, column x = 1.5",
       {{"m.json", kModel}, {"p.csv", "# comment\n\nx\n0.5\n# c\n1.5\n"}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output y",
       "r.csv: line 5, column x1 = 1.5",
       {{"r.csv", "# runs\nx1,y\n0.2,1\n\n1.5,2\n"}}},
      {"eval --model {d}/m.json --data {d}/p.csv",
       "p.csv:2 column 'x'",
       {{"m.json", kModel}, {"p.csv", "x\nfoo\n"}}},
  });
}

TEST_CASE("bad JSON shaper, model and design files exit 2 naming file and field",
          "[apps][corpus]") {
  auto shaper = [](const std::string& text, const std::string& field) {
    return BadInput{"simulate --shaper-file {d}/s.json", field, {{"s.json", text}}};
  };
  auto model = [](const std::string& text, const std::string& field) {
    return BadInput{"eval --model {d}/m.json --data {d}/p.csv",
                    field,
                    {{"m.json", text}, {"p.csv", "x\n0.5\n"}}};
  };
  std::string many = R"({"times": [)";
  for (int i = 0; i < 10001; ++i) {
    if (i > 0) many += ',';
    many += std::to_string(i * 1e-4);
  }
  many += R"(], "amplitudes": [1]})";
  check_corpus({
      {"simulate --shaper-file {d}/missing.json", "--shaper-file"},
      {"simulate --shaper-file {d}/sub", "--shaper-file = \"" /* + dir */},
      shaper("", "malformed JSON"),
      shaper("{", "malformed JSON at byte"),
      shaper("[1, 2]", "expected a JSON object"),
      shaper("\"text\"", "expected a JSON object"),
      shaper(R"({"times": [0, 1]})", "'amplitudes' missing"),
      shaper(R"({"amplitudes": [1]})", "'times' missing"),
      shaper(R"({"times": [], "amplitudes": []})", "'times'"),
      shaper(R"({"times": 0, "amplitudes": 1})", "'times'"),
      shaper(R"({"times": [0, "x"], "amplitudes": [0.5, 0.5]})", "'times'[1]"),
      shaper(R"({"times": [0, null], "amplitudes": [0.5, 0.5]})", "'times'[1]"),
      shaper(R"({"times": [0, 1e999], "amplitudes": [0.5, 0.5]})", "field 'times[1]'"),
      shaper(R"({"times": [0, 1], "amplitudes": [0.5, -1e999]})", "field 'amplitudes[1]'"),
      shaper(R"({"shaper": {"times": [0, 1e999], "amplitudes": [1, 0]}})",
             "field 'shaper.times[1]'"),
      shaper(R"({"times": [0, 1], "amplitudes": [0.5]})", "equal lengths"),
      shaper(R"({"times": [0, 1], "amplitudes": [0.5, 0.4]})", "amplitudes"),
      shaper(R"({"times": [0, 1], "amplitudes": [0.6, 0.6]})", "amplitudes"),
      shaper(R"({"times": [-1, 1], "amplitudes": [0.5, 0.5]})", "times[0]"),
      shaper(R"({"times": [0, 1, 0.5], "amplitudes": [0.3, 0.3, 0.4]})", "times[2]"),
      shaper(R"({"times": [0, 1e9], "amplitudes": [0.5, 0.5]})", "times[1] = 1e+09 s"),
      shaper(R"({"times": [0, 15], "amplitudes": [0.5, 0.5]})", "expected < the flight's 15 s"),
      shaper(R"({"shaper": 5})", "'shaper'"),
      shaper(many, "at most 10000"),
      {"design --start {d}/missing.json", "--start"},
      {"design --start {d}/sub", "--start"},
      {"design --start {d}/s.json", "--start", {{"s.json", R"({"times": [0]})"}}},
      {"shapers --modes 0.5:0.1 --analyze {d}/missing.json", "--analyze"},
      {"shapers --modes 0.5:0.1 --analyze {d}/s.json", "--analyze", {{"s.json", "{"}}},
      {"study --shaper-file {d}/missing.json", "--shaper-file"},
      {"eval --model {d}/missing.json --data {d}/p.csv", "--model", {{"p.csv", "x\n0.5\n"}}},
      {"eval --model {d}/sub --data {d}/p.csv", "got a directory", {{"p.csv", "x\n0.5\n"}}},
      model("{", "malformed JSON"),
      model("{}", "format"),
      model(R"({"format": "gsashape-pce/2"})", "format"),
      // Regression (fuzz_model_json): a non-string "format" was a raw
      // nlohmann type_error, exit 1 "internal error".
      model(R"({"format": "gsashape-pce/1", "format": [{"name": "g"}]})", "format"),
      model(R"({"format": 1})", "format"),
      model(R"({"format": "gsashape-pce/1"})", "inputs"),
      model(R"({"format": "gsashape-pce/1", "inputs": []})", "inputs"),
      model(R"({"format": "gsashape-pce/1", "inputs": [{"name": "x"}]})", "inputs[0]"),
      model(replace_all(kModel, "uniform:0:1", "uniform:1:0"), "inputs[0].distribution"),
      model(replace_all(kModel, "legendre", "chebyshev"), "inputs[0].family"),
      model(replace_all(kModel, "[[0], [1]]", "[[0], [-1]]"), "outputs[0].indices[1][0] = -1"),
      model(replace_all(kModel, "[[0], [1]]", "[[0], [1.5]]"), "outputs[0].indices[1][0]"),
      model(replace_all(kModel, "[[0], [1]]", "[[0], [1, 2]]"), "outputs[0].indices[1]"),
      model(replace_all(kModel, "\"degree\": 1", "\"degree\": -1"), "outputs[0].degree = -1"),
      model(replace_all(kModel, "[1.0, 0.5]", "[1.0, 1e999]"),
            "field 'outputs[0].coefficients[1]'"),
      model(replace_all(kModel, "[1.0, 0.5]", "[1.0]"), "outputs[0].coefficients"),
      model(replace_all(kModel, "[1.0, 0.5]", "[1.0, \"a\"]"), "outputs[0]"),
      model(replace_all(kModel, "\"outputs\": [", "\"outputs\": [5, "), "outputs[0]"),
      model(replace_all(kModel, "[[0], [1]]", "[[0], [0]]"), "outputs[0]"),
      {"report --design {d}/missing.json", "--design"},
      {"report --design {d}/sub", "--design"},
      {"report --design {d}/r.json", "--design", {{"r.json", "{"}}},
      {"report --design {d}/r.json", "--design", {{"r.json", "[]"}}},
      {"report --design {d}/r.json", "\"shaper\"", {{"r.json", "{}"}}},
      {"report --design {d}/r.json",
       "field 'shaper.times[0]'",
       {{"r.json", R"({"shaper": {"times": [1e999], "amplitudes": [1]}})"}}},
      {"report --design {d}/r.json --mass 0.5:1", "--mass", {{"r.json", "{}"}}},
      {"report --design {d}/r.json", "at most 10000", {{"r.json", "{\"shaper\": " + many + "}"}}},
  });
}

TEST_CASE("bad output paths exit 2 before any work and touch nothing", "[apps][corpus]") {
  check_corpus({
      {"simulate --trace {d}/nodir/t.csv", "--trace"},
      {"simulate --trace {d}/sub", "--trace"},
      {"simulate --trace ''", "--trace"},
      {"simulate --mass -1 --trace {d}/keep.csv", "--mass"},
      {"identify --spectrum {d}/nodir/s.csv", "--spectrum"},
      {"identify --spectrum {d}/sub", "--spectrum"},
      {"shapers --modes 0.5:0.1 --out {d}/keep.csv", "--out"},
      {"shapers --modes 0.5:0.1 --out {d}/nodir/deeper", "--out"},
      {"shapers --modes 0.5:0.1 --ei-vtol 50 --out {d}/new", "--ei-vtol"},
      {"mc --cache {d}/sub", "--cache"},
      {"mc --cache {d}/nodir/c.cache", "--cache"},
      {"design --out {d}/nodir/r.json", "--out = \""},
      {"design --out {d}/sub", "expected a file, got a directory"},
      {"design --out {d}/keep.csv --impulses 1", "--impulses"},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output y --save {d}/nodir/m.json",
       "--save",
       {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output y --save {d}/sub",
       "--save",
       {{"r.csv", kRuns}}},
      {"eval --model {d}/m.json --data {d}/p.csv --out {d}/nodir/o.csv",
       "--out",
       {{"m.json", kModel}, {"p.csv", "x\n0.5\n"}}},
      {"eval --model {d}/m.json --data {d}/p.csv --out {d}/sub",
       "--out",
       {{"m.json", kModel}, {"p.csv", "x\n0.5\n"}}},
      {"report --out {d}/keep.csv", "--out"},
      {"report --out {d}/nodir/rep", "--out"},
      {"paper --out {d}/keep.csv", "--out"},
      {"study --out {d}/keep.csv", "--out"},
      {"study --out {d}/nodir/x", "--out"},
      {"study --out {d}/o --figures {d}/keep.csv", "--figures"},
      // An output path that is one of the command's own inputs: the result
      // would replace the data, model, shaper or config it was computed from.
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output y --save {d}/r.csv",
       "--save = \"" /* + dir */, {{"r.csv", kRuns}}},
      {"fit --data {d}/r.csv --input x1=uniform:0:1 --output y --save {d}/./r.csv",
       "expected a file other than --data's", {{"r.csv", kRuns}}},
      {"fit --config {d}/c.toml --data {d}/r.csv --input x1=uniform:0:1 --output y "
       "--save {d}/c.toml",
       "expected a file other than --config's", {{"r.csv", kRuns}, {"c.toml", "\n"}}},
      {"eval --model {d}/m.json --data {d}/p.csv --out {d}/p.csv",
       "expected a file other than --data's", {{"m.json", kModel}, {"p.csv", "x\n0.5\n"}}},
      {"eval --model {d}/m.json --data {d}/p.csv --out {d}/m.json",
       "expected a file other than --model's", {{"m.json", kModel}, {"p.csv", "x\n0.5\n"}}},
      {"simulate --shaper-file {d}/s.json --trace {d}/s.json",
       "--trace = \"" /* + dir */, {{"s.json", kShaper}}},
      {"mc --samples 4 --config {d}/c.toml --cache {d}/c.toml",
       "--cache = \"" /* + dir */, {{"c.toml", ""}}},
      {"simulate --config {d}/c.toml --trace {d}/c.toml",
       "expected a file other than --config's", {{"c.toml", "\n"}}},
      {"identify --config {d}/c.toml --spectrum {d}/c.toml",
       "expected a file other than --config's", {{"c.toml", "\n"}}},
      {"design --start {d}/s.json --out {d}/s.json --check none --no-comparison --max-evaluations 2",
       "expected a file other than --start's", {{"s.json", kShaper}}},
      // report and paper replace --out whole: an input inside it was deleted.
      {"report --out {d}/rep --config {d}/rep/c.toml --grid 2 --mc-samples 2 --pce-nodes 2",
       "expected a directory that does not hold --config's", {{"rep/c.toml", "\n"}}},
      {"report --out {d}/rep/ --design {d}/rep/../rep/r.json",
       "expected a directory that does not hold --design's", {{"rep/r.json", "{}"}}},
      {"paper --out {d}/rep --config {d}/rep/c.toml --quick",
       "expected a directory that does not hold --config's", {{"rep/c.toml", "\n"}}},
  });
}
