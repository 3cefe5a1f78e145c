#pragma once
// The [uncertainty] and [mc] config sections, and the uncertain inputs every
// study command uses: payload mass and cable length always, and any other
// numeric model parameter by its config key.
//
//   [uncertainty]
//   mass = "uniform:0.2:1"      # payload mass m [kg], a distribution spec
//   length = "uniform:0.2:1.8"  # cable length L [m]
//   "plant.uav_mass" = "uniform:2.7:3.3"   # any numeric plant.*, controller.*
//   "controller.xy.kpv" = "uniform:0.72:1.08"  # or reference.* key
//   [mc]
//   samples = 10000             # base sample size N
//   seed = 20251214
//   design = "mc"               # mc | lhs | sobol
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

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
  /// Further inputs: (parameter name as dynamics::canonical_parameter gives it, spec), in key
  /// order.
  std::vector<std::pair<std::string, std::string>> more;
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

/// Memory of a pick-freeze study per base sample [bytes] for `dimension` inputs,
/// `blocks` design blocks (uq::model_runs / N) and two outputs: the blocks' flight
/// inputs and outputs, the unit design, the estimators' working vectors, doubled for
/// the batch evaluator's bookkeeping; never below kMcBytesPerBaseSample.
double mc_bytes_per_base_sample(std::size_t dimension, std::size_t blocks);

/// Refuses a Monte Carlo base size whose estimate cannot fit in memory: one that
/// needs fixed_bytes + samples * bytes_per_sample. The in-memory studies (design,
/// report, paper) hold every base sample; a streamed `mc` holds one chunk (fixed)
/// and, with a Latin hypercube, its permutations per sample. `note` follows the
/// per-sample size in the message (e.g. "for the lhs design's permutations").
/// @throws UsageError naming `field`, the memory it needs and the largest N that fits.
void check_mc_fits(const std::string& field, long long samples,
                   double bytes_per_sample = kMcBytesPerBaseSample, double fixed_bytes = 0.0,
                   const std::string& note = "");

/// The largest base size whose flights, samples * blocks, a 64-bit count holds
/// (the run counters, stacked indices and JSON integers of `mc`).
long long mc_max_countable_samples(std::size_t blocks);

/// Refuses a base size beyond mc_max_countable_samples(blocks): the one thing a
/// streamed Monte Carlo run cannot take, however long it may run.
/// @throws UsageError naming `field`, the value and the largest N.
void check_mc_countable(const std::string& field, long long samples, std::size_t blocks);

/// The flags that choose the uncertain inputs, shared by every study command.
struct UncertainFlags {
  std::string mass, length;            ///< --mass, --length: "LO:HI" or a spec; empty: config
  std::vector<std::string> uncertain;  ///< --uncertain KEY=DIST, in the order given
};

/// Adds --mass, --length and the repeatable --uncertain KEY=DIST to `sub`.
void add_uncertain_flags(CLI::App& sub, UncertainFlags& flags);

/// The parameter's one name by the library's own rules
/// (dynamics::canonical_parameter: "length" for plant.cable_length).
/// @throws UsageError `<named> = "<key>": expected ...` for an unknown or
/// non-numeric key (`named` is the flag; with `quoted` false, a config key's
/// text that already names the key).
std::string canonical_or_throw(const std::string& named, const std::string& key,
                               bool quoted = true);

/// The joint distribution of the uncertain inputs: mass and length first (from
/// [uncertainty], overridden by --mass/--length: "LO:HI", uniform on them, or any
/// distribution spec "uniform:LO:HI", "normal:MU:SIGMA", ...), then the other
/// [uncertainty] keys in key order, then --uncertain KEY=DIST in the order given (a
/// flag for a key the config already has replaces its distribution). Inputs are
/// named by dynamics::canonical_parameter ("mass", "length", "plant.uav_mass", ...).
/// Mass and length must live on positive values; every other input's support must
/// keep its parameter valid (e.g. gains >= 0).
/// @throws UsageError naming the flag or config key, the value and what was expected:
///         an unknown or non-numeric key, the same parameter twice, a bad distribution.
uq::JointDistribution uncertain_inputs(const Context& ctx, const UncertainFlags& flags);

}  // namespace gsashape::app
