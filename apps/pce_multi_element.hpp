#pragma once
// gsashape pce --method multi-element: the adaptive multi-element PCE of the
// flight outputs (surrogate/adaptive_multi_element.hpp), its statistics and
// its elements.
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "dynamics/scenario.hpp"
#include "uq/distribution.hpp"

namespace gsashape::app {

struct MultiElementRequest {
  uq::JointDistribution inputs;
  dynamics::FlightScenario flight;
  long max_flights = 100;   ///< the adaptation's budget
  double tolerance = 1e-4;  ///< stop when the estimated relative MSE is below
  unsigned degree = 3;      ///< of the first element (children inherit it)
  unsigned threads = 0;
};

/// Runs the adaptation and prints (text or JSON). @throws UsageError for bad
/// settings, ComputationError when flights fail.
int run_multi_element_pce(const Context& ctx, const MultiElementRequest& request);

/// --method multi-element --split B1,B2,...: the split given in cable length,
/// sparse regression in each element (design::SplitRegressionEstimator).
struct SplitRequest {
  uq::JointDistribution inputs;
  dynamics::FlightScenario flight;
  std::vector<double> breaks;  ///< of split_input, in its units (cable length: m)
  /// The input the breaks cut, by its name among the uncertain inputs (a key
  /// such as reference.scale; plant.cable_length is "length").
  std::string split_input = "length";
  long samples = 0;            ///< all elements together; 0 = max(100, 50 d)
  std::string design = "sobol";
  long seed = 1;
  long max_degree = 8;  ///< of each element's degree-adaptive LARS
  /// "error": half the flights shared equally, the rest by the elements'
  /// estimated error contributions (surrogate::allocate_by_error); "equal".
  /// Empty: error, or equal for an LHS design (whose larger designs do not
  /// start with the smaller one's points).
  std::string allocate{};
  unsigned threads = 0;
};

/// Flies the elements' designs, fits, prints. @throws UsageError for bad
/// settings, ComputationError when flights fail or a fit is refused.
int run_split_pce(const Context& ctx, const SplitRequest& request);

}  // namespace gsashape::app
