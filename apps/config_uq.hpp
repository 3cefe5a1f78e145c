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

/// Memory a Monte Carlo pick-freeze study holds per base sample [bytes], for
/// two inputs and two outputs: the unit design (4 doubles), the physical A and
/// B (4), the 4N x 2 flight inputs (8) and outputs (8), and the estimators'
/// working vectors (~10), 34 doubles = 272 B, rounded up to 512 B for the
/// batch evaluator's bookkeeping and allocator slack.
inline constexpr double kMcBytesPerBaseSample = 512.0;

/// Memory this process may use [bytes]: MemAvailable of /proc/meminfo (the
/// kernel's estimate of what can be allocated without swapping), or 4 GiB
/// where that is unknown.
double available_memory_bytes();

/// "1.5 GB", "320 MB", "12 kB": a size a person reads.
std::string human_bytes(double bytes);
/// "3.2 s", "4.1 min", "2.3 h", "9.1 days".
std::string human_seconds(double seconds);

/// Refuses a Monte Carlo base size whose estimate cannot fit in memory.
/// @throws UsageError naming `field`, the memory it needs and the largest N that fits.
void check_mc_fits(const std::string& field, long long samples);

/// The joint distribution of (mass, length) from [uncertainty], overridden by
/// bounds flags when non-empty: "LO:HI" (uniform on them) or any distribution
/// spec ("uniform:LO:HI", "normal:MU:SIGMA", ...). Both distributions
/// must live on positive values (a flight needs m > 0 and L > 0).
/// @throws UsageError naming the config key or the flag.
uq::JointDistribution uncertain_inputs(const Context& ctx, const std::string& mass_bounds,
                                       const std::string& length_bounds);

}  // namespace gsashape::app
