#include "apps/config_uq.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "apps/config.hpp"
#include "apps/distribution_spec.hpp"
#include "apps/format.hpp"

namespace gsashape::app {
namespace {

void read_uncertainty(const ConfigTable& t, UncertaintyConfig& c) {
  t.get("mass", c.mass);
  t.get("length", c.length);
  // Validate while the key name is at hand; the flags may still override.
  parse_distribution(t.full_key("mass"), c.mass);
  parse_distribution(t.full_key("length"), c.length);
}

void read_mc(const ConfigTable& t, McConfig& c) {
  t.get("samples", c.samples);
  t.get("seed", c.seed);
  t.get("design", c.design);
  if (c.samples < 2) {
    throw UsageError(t.full_key("samples") + " = " + std::to_string(c.samples) +
                     ": expected a base sample size of at least 2");
  }
  check_mc_fits(t.full_key("samples"), c.samples);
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

void check_mc_fits(const std::string& field, long long samples) {
  const double need = static_cast<double>(samples) * kMcBytesPerBaseSample;
  const double have = available_memory_bytes();
  if (need > have) {
    const auto fits = static_cast<long long>(have / kMcBytesPerBaseSample);
    throw UsageError(field + " = " + std::to_string(samples) + ": needs ~" + human_bytes(need) +
                     " of memory, " + human_bytes(have) + " available: expected at most " +
                     std::to_string(fits) + " base samples (" + fmt(kMcBytesPerBaseSample) +
                     " B each)");
  }
}

uq::JointDistribution uncertain_inputs(const Context& ctx, const std::string& mass_bounds,
                                       const std::string& length_bounds) {
  const auto& u = ctx.config.get<UncertaintyConfig>();
  auto one = [](const std::string& flag, const std::string& bounds, const std::string& key,
                const std::string& spec) {
    if (bounds.empty()) return positive_input(key, spec);
    // The help shows the defaults as specs ("uniform:0.2:1"): accept that form
    // and every other spec, besides the short LO:HI.
    if (!bounds.empty() && std::isalpha(static_cast<unsigned char>(bounds[0]))) {
      return positive_input(flag, bounds);
    }
    const auto [lo, hi] = parse_bounds(flag, bounds);
    if (!(lo > 0.0)) {
      throw UsageError(flag + " = " + bounds + ": expected LO:HI with 0 < LO < HI");
    }
    return uq::Distribution::uniform(lo, hi);
  };
  return uq::JointDistribution({kMassInput, kLengthInput},
                               {one("--mass", mass_bounds, "uncertainty.mass", u.mass),
                                one("--length", length_bounds, "uncertainty.length", u.length)});
}

}  // namespace gsashape::app
