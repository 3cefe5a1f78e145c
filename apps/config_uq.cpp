#include "apps/config_uq.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "apps/config.hpp"
#include "apps/distribution_spec.hpp"
#include "apps/format.hpp"
#include "dynamics/scenario.hpp"

namespace gsashape::app {

std::string canonical_or_throw(const std::string& named, const std::string& key, bool quoted) {
  try {
    return dynamics::canonical_parameter(key);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();  // "input = \"x\": expected ..."
    const auto expected = what.find(": expected");
    throw UsageError(named + (quoted ? " = \"" + key + "\"" : "") +
                     (expected == std::string::npos ? ": " + what : what.substr(expected)));
  }
}

namespace {

void read_uncertainty(const ConfigTable& t, UncertaintyConfig& c) {
  t.get("mass", c.mass);
  t.get("length", c.length);
  // Validate while the key name is at hand; the flags may still override.
  parse_distribution(t.full_key("mass"), c.mass);
  parse_distribution(t.full_key("length"), c.length);
  std::vector<std::string> seen{kMassInput, kLengthInput};
  for (const auto& [key, spec] : t.string_leaves()) {
    if (key == kMassInput || key == kLengthInput) continue;
    const std::string field = t.full_key(key);
    const std::string name = canonical_or_throw("config: key '" + field + "'", key, false);
    if (std::find(seen.begin(), seen.end(), name) != seen.end()) {
      throw UsageError("config: key '" + field + "': expected each parameter once (" + name +
                       " is already uncertain)");
    }
    parse_distribution(field, spec);
    seen.push_back(name);
    c.more.emplace_back(name, spec);
  }
}

void read_mc(const ConfigTable& t, McConfig& c) {
  t.get("samples", c.samples);
  t.get("seed", c.seed);
  t.get("design", c.design);
  if (c.samples < 2) {
    throw UsageError(t.full_key("samples") + " = " + std::to_string(c.samples) +
                     ": expected a base sample size of at least 2");
  }
  // `mc` streams, so only a count it cannot represent is refused here (two
  // inputs at least: 4 blocks); the memory it needs depends on the design and
  // the inputs and is checked when `mc` runs, naming this key.
  check_mc_countable(t.full_key("samples"), c.samples, 4);
  if (c.seed < 0) {
    throw UsageError(t.full_key("seed") + " = " + std::to_string(c.seed) +
                     ": expected a non-negative integer");
  }
  try {
    uq::parse_design_kind(c.design);
  } catch (const std::invalid_argument&) {
    throw UsageError(t.full_key("design") + " = \"" + c.design +
                     "\": expected one of mc, lhs, sobol");
  }
}

const ConfigSection<UncertaintyConfig> kUncertainty{"uncertainty", &read_uncertainty};
const ConfigSection<McConfig> kMc{"mc", &read_mc};

uq::Distribution positive_input(const std::string& field, const std::string& spec) {
  uq::Distribution d = parse_distribution(field, spec);
  if (!(d.lower() >= 0.0)) {
    throw UsageError(field + " = \"" + spec +
                     "\": expected a distribution on positive values (e.g. uniform, "
                     "truncnormal with LO > 0, lognormal)");
  }
  return d;
}

}  // namespace

double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0.0;
  std::string unit;
  while (in >> key >> kb >> unit) {
    if (key == "MemAvailable:") return kb * 1024.0;
  }
  constexpr double kUnknownMemory = 4.0 * 1024 * 1024 * 1024;
  return kUnknownMemory;
}

std::string human_bytes(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  int u = 0;
  while (bytes >= 1000.0 && u < 5) {
    bytes /= 1000.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
  return buf;
}

std::string human_seconds(double s) {
  char buf[32];
  if (s < 60.0) {
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  } else if (s < 3600.0) {
    std::snprintf(buf, sizeof buf, "%.1f min", s / 60.0);
  } else if (s < 86400.0) {
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f days", s / 86400.0);
  }
  return buf;
}

double mc_bytes_per_base_sample(std::size_t dimension, std::size_t blocks) {
  constexpr double kOutputs = 2.0, kWorkVectors = 10.0, kSlack = 2.0;
  const double d = static_cast<double>(dimension);
  const double doubles = static_cast<double>(blocks) * (d + kOutputs) + 2.0 * d + kWorkVectors;
  return std::max(kMcBytesPerBaseSample, kSlack * sizeof(double) * doubles);
}

void check_mc_fits(const std::string& field, long long samples, double bytes_per_sample,
                   double fixed_bytes, const std::string& note) {
  const double need = fixed_bytes + static_cast<double>(samples) * bytes_per_sample;
  const double have = available_memory_bytes();
  if (need > have) {
    const auto fits = static_cast<long long>(std::max(0.0, have - fixed_bytes) / bytes_per_sample);
    throw UsageError(field + " = " + std::to_string(samples) + ": needs ~" + human_bytes(need) +
                     " of memory, " + human_bytes(have) + " available: expected at most " +
                     std::to_string(fits) + " base samples (" + fmt(bytes_per_sample) + " B each" +
                     (note.empty() ? "" : " " + note) + ")");
  }
}

long long mc_max_countable_samples(std::size_t blocks) {
  return std::numeric_limits<long long>::max() / static_cast<long long>(blocks);
}

void check_mc_countable(const std::string& field, long long samples, std::size_t blocks) {
  const long long most = mc_max_countable_samples(blocks);
  if (samples > most) {
    throw UsageError(field + " = " + std::to_string(samples) + ": expected at most " +
                     std::to_string(most) + " base samples (N x " + std::to_string(blocks) +
                     " flights must fit a 64-bit count)");
  }
}

void add_uncertain_flags(CLI::App& sub, UncertainFlags& flags) {
  sub.add_option("--mass", flags.mass,
                 "Payload mass bounds LO:HI [kg], uniform, or a spec such as lognormal:MU:SIGMA "
                 "(default [uncertainty] mass, uniform:0.2:1)");
  sub.add_option("--length", flags.length,
                 "Cable length bounds LO:HI [m], uniform, or a spec (default [uncertainty] "
                 "length, uniform:0.2:1.8)");
  sub.add_option("--uncertain", flags.uncertain,
                 "Another uncertain input, KEY=DIST (repeatable): any numeric model setting that "
                 "`gsashape config` prints (plant.uav_mass, controller.xy.kpv, "
                 "reference.target.x, ...) with a distribution spec, e.g. "
                 "plant.uav_mass=uniform:2.7:3.3 (3 kg +- 10 %)")
      ->take_all();
}

namespace {

// The support of `d` must keep the parameter valid: set it to each end (or to a
// huge value of that sign for an unbounded end) in the default scenario and validate.
void check_support(const std::string& field, const std::string& spec, const std::string& name,
                   const uq::Distribution& d) {
  constexpr double kFarAway = 1e300;
  for (double end : {d.lower(), d.upper()}) {
    if (!std::isfinite(end)) end = end < 0.0 ? -kFarAway : kFarAway;
    dynamics::FlightScenario probe;
    dynamics::scenario_parameter(probe, name) = end;
    try {
      probe.validate();
      probe.reference();
    } catch (const std::invalid_argument& e) {
      throw UsageError(field + " = \"" + spec + "\": expected a distribution whose support keeps " +
                       name + " valid (at " + fmt(end) + ": " + e.what() + ")");
    }
  }
}

struct InputSpec {
  std::string name, field, spec;
  bool from_flag = false;
};

}  // namespace

uq::JointDistribution uncertain_inputs(const Context& ctx, const UncertainFlags& flags) {
  const auto& u = ctx.config.get<UncertaintyConfig>();
  std::vector<InputSpec> specs{{kMassInput, "uncertainty.mass", u.mass},
                               {kLengthInput, "uncertainty.length", u.length}};
  for (const auto& [name, spec] : u.more) specs.push_back({name, "uncertainty." + name, spec});
  auto set = [&specs](const std::string& name, const std::string& field, const std::string& spec) {
    for (auto& s : specs) {
      if (s.name != name) continue;
      if (s.from_flag) {
        throw UsageError(field + " = \"" + spec + "\": expected each parameter once (" + name +
                         " is already set by " + s.field + ")");
      }
      s = {name, field, spec, true};
      return;
    }
    specs.push_back({name, field, spec, true});
  };
  auto bounds_or_spec = [](const std::string& flag, const std::string& text) -> std::string {
    // The help shows the defaults as specs ("uniform:0.2:1"): accept that form
    // and every other spec, besides the short LO:HI.
    if (std::isalpha(static_cast<unsigned char>(text[0]))) return text;
    const auto [lo, hi] = parse_bounds(flag, text);
    if (!(lo > 0.0)) throw UsageError(flag + " = " + text + ": expected LO:HI with 0 < LO < HI");
    return uq::Distribution::uniform(lo, hi).describe();
  };
  if (!flags.mass.empty()) set(kMassInput, "--mass", bounds_or_spec("--mass", flags.mass));
  if (!flags.length.empty()) set(kLengthInput, "--length", bounds_or_spec("--length", flags.length));
  for (const auto& text : flags.uncertain) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
      throw UsageError("--uncertain = \"" + text +
                       "\": expected KEY=DIST, e.g. plant.uav_mass=uniform:2.7:3.3");
    }
    const std::string key = text.substr(0, eq);
    set(canonical_or_throw("--uncertain", key), "--uncertain " + key, text.substr(eq + 1));
  }
  std::vector<std::string> names;
  std::vector<uq::Distribution> marginals;
  for (const auto& s : specs) {
    const bool classic = s.name == kMassInput || s.name == kLengthInput;
    uq::Distribution d = classic ? positive_input(s.field, s.spec) : parse_distribution(s.field, s.spec);
    if (!classic) check_support(s.field, s.spec, s.name, d);
    names.push_back(s.name);
    marginals.push_back(std::move(d));
  }
  return uq::JointDistribution(std::move(names), std::move(marginals));
}

}  // namespace gsashape::app
