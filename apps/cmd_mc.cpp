// gsashape mc: the paper's Monte Carlo estimator. Mean and standard deviation
// of the swing ranges with confidence intervals, and the Sobol and Shapley
// indices of payload mass and cable length, from pick-freeze designs.
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <thread>

#include "apps/cli.hpp"
#include "apps/config_flight.hpp"
#include "apps/config_uq.hpp"
#include "apps/flight_cache.hpp"
#include "apps/format.hpp"
#include "apps/progress.hpp"
#include "apps/stats_json.hpp"
#include "shaping/design/flight_model.hpp"
#include "uq/sensitivity.hpp"

namespace gsashape::app::cmd_mc {
namespace {

constexpr std::size_t kShownFailures = 5;

// Runs above this many flights get a time and memory estimate on stderr
// before they start (a pilot flight times one): ~1 minute on 2 cores, above
// the default run (40,000 flights, ~25 s).
constexpr std::size_t kEstimateAboveFlights = 100000;

struct Options {
  std::optional<long long> samples, seed;
  std::optional<std::string> design;
  UncertainFlags uncertain;
  std::string cache;
  unsigned threads = 0;
  double confidence = 0.95;
  long long chunk = static_cast<long long>(uq::kDefaultChunkRows);
  bool no_shapley = false;
  FlightFlags flight;
};

// What each family of indices costs at this N: the pick-freeze design of
// first and total indices, and the closed indices of every subset Shapley needs.
nlohmann::json flight_cost_json(std::size_t n, std::size_t dimension, bool shapley) {
  nlohmann::json j{{"sobol_first_total", uq::model_runs(n, dimension, false)},
                   {"sobol_first_total_formula", "N (d + 2)"}};
  if (shapley) {
    j["shapley"] = uq::model_runs(n, dimension, true);
    j["shapley_formula"] = "N 2^d (all closed indices; first and total come with it)";
  }
  return j;
}

// The memory a run holds [bytes], refusing what cannot fit: the whole run when
// N fits in one chunk (as every in-memory study), otherwise one chunk's design,
// flights and bookkeeping, the quantile values kept and, for a Latin
// hypercube, its permutations, which grow with N.
double mc_memory(const std::string& samples_field, const uq::SensitivityOptions& so,
                 std::size_t dimension, std::size_t blocks, bool cache) {
  const double per_sample = mc_bytes_per_base_sample(dimension, blocks);
  // --cache keeps every flight it has in a hash map: a node (next pointer,
  // key string, output vector, hash: 64 B) and the key's and outputs' heap
  // blocks, each with ~16 B of allocator overhead, and a bucket pointer.
  const double cached =
      cache ? static_cast<double>(blocks) *
                  (64.0 + 16.0 + 3 * 16.0 + 8.0 * static_cast<double>(dimension) + 16.0 + 8.0)
            : 0.0;
  const double held = uq::DesignStream::held_bytes(so.design, 1, 2 * dimension) + cached;
  std::string held_note = cache ? "for --cache, which holds every flight" : "";
  if (so.design == uq::DesignKind::kLatinHypercube) {
    held_note += (held_note.empty() ? "for" : ", and") + std::string(" the lhs permutations");
  }
  const auto samples = static_cast<long long>(so.samples);
  if (so.samples <= so.chunk_rows) {
    check_mc_fits(samples_field, samples, per_sample + held, 0.0, held_note);
    return static_cast<double>(so.samples) * (per_sample + held);
  }
  constexpr double kOutputs = 2.0, kFailureRecordBytes = 128.0;
  const double chunk = static_cast<double>(so.chunk_rows) * per_sample +
                       2.0 * kOutputs * sizeof(double) * static_cast<double>(so.quantile_rows) +
                       kFailureRecordBytes * static_cast<double>(so.failure_records);
  const double have = available_memory_bytes();
  if (chunk > have) {
    throw UsageError("--chunk-samples = " + std::to_string(so.chunk_rows) + ": needs ~" +
                     human_bytes(chunk) + " of memory per chunk, " + human_bytes(have) +
                     " available: expected at most " +
                     std::to_string(static_cast<long long>(have / per_sample)) +
                     " base samples per chunk (" + fmt(per_sample) + " B each)");
  }
  if (held > 0.0) check_mc_fits(samples_field, samples, held, chunk, held_note);
  return chunk + static_cast<double>(so.samples) * held;
}

// Before a large run, what it costs: one pilot flight at the inputs' means
// times the flights over the threads, and the memory.
void announce(const Context& ctx, const dynamics::FlightScenario& flight,
              const uq::JointDistribution& inputs, const uq::SensitivityOptions& so,
              std::size_t flights, double memory, unsigned threads_flag) {
  const uq::Model pilot = design::flight_model(flight, inputs.names());
  Eigen::VectorXd centre(static_cast<Eigen::Index>(inputs.dimension()));
  for (std::size_t i = 0; i < inputs.dimension(); ++i) {
    centre[static_cast<Eigen::Index>(i)] = inputs.marginal(i).mean();
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    pilot(centre);
  } catch (const std::exception&) {
    // The run reports failed flights itself; the estimate is only advice.
  }
  const double one =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const unsigned threads =
      threads_flag != 0 ? threads_flag : std::max(1u, std::thread::hardware_concurrency());
  ctx.err << "gsashape: mc: " << flights << " flights, estimated "
          << human_seconds(one * static_cast<double>(flights) / threads) << " on " << threads
          << " threads, ~" << human_bytes(memory) << " of memory";
  if (so.samples > so.chunk_rows) {
    ctx.err << " (streamed in " << (so.samples + so.chunk_rows - 1) / so.chunk_rows
            << " chunks of " << so.chunk_rows << " base samples)";
  }
  ctx.err << "\n";
}

// The run's settings from flags and file, each checked under the name the user gave it.
struct Settings {
  long long samples;
  std::string samples_field;  // "--samples" or "mc.samples"
  long long seed;
  uq::DesignKind design;
  uq::JointDistribution inputs;
  uq::SensitivityOptions so;
};

Settings settings(const Context& ctx, const Options& o) {
  const auto& mc = ctx.config.get<McConfig>();
  const long long samples = o.samples.value_or(mc.samples);
  // A value from the file is named by its key, one from the flag by the flag.
  const std::string samples_field = o.samples ? "--samples" : "mc.samples";
  if (samples < 2) {  // the library's own check, under the right name
    throw UsageError(samples_field + " = " + std::to_string(samples) +
                     ": expected a base sample size of at least 2");
  }
  const long long seed = o.seed.value_or(mc.seed);
  if (seed < 0) {
    throw UsageError("--seed = " + std::to_string(seed) + ": expected a non-negative integer");
  }
  const std::string design_text = o.design.value_or(mc.design);
  uq::DesignKind design;
  try {
    design = uq::parse_design_kind(design_text);
  } catch (const std::invalid_argument&) {
    throw UsageError("--design = \"" + design_text + "\": expected one of mc, lhs, sobol");
  }
  const uq::JointDistribution inputs = uncertain_inputs(ctx, o.uncertain);
  uq::SensitivityOptions so;
  so.samples = static_cast<std::size_t>(samples);
  so.seed = static_cast<std::uint64_t>(seed);
  so.design = design;
  so.confidence = o.confidence;
  so.shapley = !o.no_shapley;
  so.batch.threads = o.threads;
  if (o.chunk < 1) {
    throw UsageError("--chunk-samples = " + std::to_string(o.chunk) +
                     ": expected at least 1 base sample per chunk");
  }
  so.chunk_rows = static_cast<std::size_t>(o.chunk);
  try {  // the library's field names are the flags' ("samples = 1: expected ...")
    so.validate(inputs.dimension());
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--") + e.what());
  }
  return {samples, samples_field, seed, design, inputs, so};
}

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--samples", opt->samples,
                 "Base sample size N (default 10000, as in the paper; [mc] samples). "
                 "Flights for d inputs: N 2^d with Shapley effects (4N for mass and length: "
                 "A, B, A_B^mass, A_B^length), N (d + 2) with --no-shapley. Any N whose "
                 "flights a 64-bit count holds is taken (above --chunk-samples it streams); runs "
                 "above 100,000 flights print their estimated time and memory first");
  sub.add_option("--seed", opt->seed, "Seed of the design (default 20251214; [mc] seed)");
  sub.add_option("--design", opt->design,
                 "Sampling design: mc, lhs or sobol (default mc). Every design streams; lhs "
                 "also holds its strata permutations, 16 d bytes per base sample for d inputs, "
                 "so its N is bounded by memory");
  sub.add_option("--chunk-samples", opt->chunk,
                 "Base samples per chunk (default 65536). N above it streams: one chunk's "
                 "design and flights are held at a time (~20 MB for two inputs), so memory "
                 "is bounded for any N; results equal the one-chunk run's to rounding");
  add_uncertain_flags(sub, opt->uncertain);
  sub.add_flag("--no-shapley", opt->no_shapley,
               "First and total Sobol indices only, N (d + 2) flights instead of N 2^d (the same "
               "for two inputs; 8N instead of 64N for six)");
  sub.add_option("--cache", opt->cache,
                 "Append finished flights to this file and reuse them: a killed run resumes");
  sub.add_option("--threads", opt->threads, "Worker threads (default 0 = all cores)");
  sub.add_option("--confidence", opt->confidence,
                 "Confidence level of every interval (default 0.95)");
  add_flight_flags(sub, opt->flight);

  return [opt](const Context& ctx) {
    const Settings st = settings(ctx, *opt);
    const long long samples = st.samples, seed = st.seed;
    const std::string& samples_field = st.samples_field;
    const uq::DesignKind design = st.design;
    const uq::JointDistribution& inputs = st.inputs;
    uq::SensitivityOptions so = st.so;
    const std::size_t blocks = uq::model_runs(1, inputs.dimension(), so.shapley);
    check_mc_countable(samples_field, samples, blocks);
    const double memory =
        mc_memory(samples_field, so, inputs.dimension(), blocks, !opt->cache.empty());
    const dynamics::FlightScenario flight = flight_scenario(ctx, opt->flight);
    flight.plant.validate();
    const std::size_t flights = uq::model_runs(so.samples, inputs.dimension(), so.shapley);
    std::unique_ptr<FileBatchCache> cache;
    if (!opt->cache.empty()) {
      // An empty --config is a valid cache to start: it must not become one.
      check_output_file("--cache", opt->cache,
                        {{"--config", ctx.config_path}, {"--shaper-file", opt->flight.shaper_file}});
      // The key covers the flight setup, the inputs' laws and the design, so a
      // cache is never reused for a different study.
      std::string study = flight_setup_key(flight);
      for (std::size_t i = 0; i < inputs.dimension(); ++i) {
        study += inputs.names()[i] + "=" + inputs.marginal(i).describe() + ";";
      }
      cache = std::make_unique<FileBatchCache>(opt->cache, fnv1a_hex(study), inputs.dimension(),
                                               design::flight_outputs().size());
      so.batch.cache = cache.get();
    }

    if (flights > kEstimateAboveFlights) announce(ctx, flight, inputs, so, flights, memory, opt->threads);

    Progress progress(ctx.err, ctx.progress, "flights", static_cast<long>(flights));
    so.batch.progress = [&progress](std::size_t done, std::size_t) {
      progress.update(static_cast<long>(done));
    };
    const auto start = std::chrono::steady_clock::now();
    const uq::SensitivityResult r = uq::estimate_sensitivity(design::flight_model(flight, inputs.names()), inputs, so);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    progress.finish();

    if (r.outputs.empty()) {
      std::string first = r.failures.empty() ? "" : ": " + r.failures.front().message;
      throw ComputationError(std::to_string(r.failed) + " of " + std::to_string(flights) +
                             " flights failed, too few complete samples for any estimate" + first);
    }
    const auto reports = output_reports(r, inputs.names(), design::flight_outputs());

    if (ctx.json) {
      nlohmann::json j{
          {"flights", r.model_runs},
          {"estimator", "mc"},
          {"seed", seed},
          {"design", uq::to_string(design)},
          {"base_samples", r.base_samples},
          {"samples_used", r.rows_used},
          {"confidence", so.confidence},
          {"ci_method",
           "delta method (normal); mean: Student t; std: "
           "distribution-free asymptotic"},
          {"evaluated", r.evaluated},
          {"cached", r.cached},
          {"failed", r.failed},
          {"chunk_samples", std::min(so.samples, so.chunk_rows)},
          {"chunks", r.chunks},
          {"quantile_samples_used", r.quantile_rows},
          {"wall_time_s", wall},
          {"inputs", nlohmann::json::object()},
          {"flight_cost", flight_cost_json(r.base_samples, inputs.dimension(), so.shapley)},
          {"outputs", outputs_json(reports)}};
      for (std::size_t i = 0; i < inputs.dimension(); ++i) {
        j["inputs"][inputs.names()[i]] = inputs.marginal(i).describe();
      }
      if (!r.failures.empty()) {
        j["failures"] = nlohmann::json::array();
        for (std::size_t i = 0; i < std::min(kShownFailures, r.failures.size()); ++i) {
          j["failures"].push_back(
              {{"index", r.failures[i].index}, {"message", r.failures[i].message}});
        }
      }
      ctx.out << j.dump(2) << "\n";
    } else {
      auto& o = ctx.out;
      o << "Monte Carlo: N = " << r.base_samples << " base samples (" << uq::to_string(design)
        << " design, seed " << seed << "), " << r.model_runs << " flights";
      if (cache) o << " (" << r.cached << " from the cache)";
      o << ", " << std::fixed << std::setprecision(1) << wall << " s\n";
      if (r.chunks > 1) {
        o << "streamed in " << r.chunks << " chunks of " << so.chunk_rows
          << " base samples; quantiles from the first " << r.quantile_rows
          << " complete base samples\n";
      }
      o << "inputs: ";
      for (std::size_t i = 0; i < inputs.dimension(); ++i) {
        o << (i ? ", " : "") << inputs.names()[i] << " ~ " << inputs.marginal(i).describe();
      }
      o << "\n"
        << (flight.shaper ? std::to_string(flight.shaper->size()) + "-impulse shaper"
                          : std::string("unshaped"))
        << ", " << std::setprecision(2) << flight.options.duration << " s flights\n\n";
      print_outputs(o, reports, so.confidence);
      o << "\nintervals: delta method on the pick-freeze estimators (normal quantile); mean: "
           "Student t; std: distribution-free asymptotic.\n";
    }
    if (!r.failures.empty()) {
      ctx.err << "gsashape: " << r.failed << " of " << r.model_runs
              << " flights failed; their design rows (" << (r.base_samples - r.rows_used)
              << ") were left out of every estimate:\n";
      for (std::size_t i = 0; i < std::min(kShownFailures, r.failures.size()); ++i) {
        ctx.err << "  flight " << r.failures[i].index << ": " << r.failures[i].message << "\n";
      }
      return kExitComputationFailed;
    }
    return kExitSuccess;
  };
}

const CommandRegistrar kReg{
    {"mc", "Monte Carlo statistics and Sobol/Shapley indices of the swing ranges over (m, L)",
     "Examples:\n"
     "  gsashape mc --samples 1000 --json\n"
     "  gsashape mc --shaper-file robust.json --design sobol --samples 4096\n"
     "  gsashape mc --samples 10000 --cache mc.cache      # rerun the same line to resume\n",
     40, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_mc
