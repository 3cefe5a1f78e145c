#include "apps/config_uq.hpp"

#include "apps/config.hpp"
#include "apps/distribution_spec.hpp"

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
  if (c.samples < 1) {
    throw UsageError(t.full_key("samples") + " = " + std::to_string(c.samples) +
                     ": expected a positive integer");
  }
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

uq::JointDistribution uncertain_inputs(const Context& ctx, const std::string& mass_bounds,
                                       const std::string& length_bounds) {
  const auto& u = ctx.config.get<UncertaintyConfig>();
  auto one = [](const std::string& flag, const std::string& bounds, const std::string& key,
                const std::string& spec) {
    if (bounds.empty()) return positive_input(key, spec);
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
