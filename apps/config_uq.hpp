#pragma once
// The [uncertainty] and [mc] config sections, and the uncertain inputs
// (payload mass, cable length) every study command uses.
//
//   [uncertainty]
//   mass = "uniform:0.2:1"      # payload mass m [kg], a distribution spec
//   length = "uniform:0.2:1.8"  # cable length L [m]
//   [mc]
//   samples = 10000             # base sample size N
//   seed = 20251214
//   design = "mc"               # mc | lhs | sobol
#include <cstdint>
#include <string>

#include "apps/cli.hpp"
#include "uq/design.hpp"
#include "uq/distribution.hpp"

namespace gsashape::app {

/// Input names, in this order, of every study: "mass" [kg] and "length" [m].
inline constexpr const char* kMassInput = "mass";
inline constexpr const char* kLengthInput = "length";

/// [uncertainty]: distribution specs (see parse_distribution); defaults are the paper's.
struct UncertaintyConfig {
  std::string mass = "uniform:0.2:1";
  std::string length = "uniform:0.2:1.8";
};

/// The default Monte Carlo seed: the date this estimator was written, fixed so
/// that runs are reproducible without a flag.
inline constexpr std::uint64_t kDefaultMcSeed = 20251214;

/// [mc]
struct McConfig {
  long samples = 10000;  ///< base sample size N (the paper's 10,000)
  long seed = static_cast<long>(kDefaultMcSeed);
  std::string design = "mc";
};

/// The joint distribution of (mass, length) from [uncertainty], overridden by
/// "LO:HI" bounds flags (uniform on them) when non-empty. Both distributions
/// must live on positive values (a flight needs m > 0 and L > 0).
/// @throws UsageError naming the config key or the flag.
uq::JointDistribution uncertain_inputs(const Context& ctx, const std::string& mass_bounds,
                                       const std::string& length_bounds);

}  // namespace gsashape::app
