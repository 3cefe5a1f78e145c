#pragma once
// Adaptive multi-element polynomial chaos on box partitions of germ space.
//
// The germ space is cut by recursive bisections into hyper-rectangles
// ("elements", boxes). Only inputs whose germ is Legendre (uniform on [-1, 1],
// which includes every uniform input and every input mapped to Legendre by its
// isoprobabilistic transform, e.g. a truncated normal) are ever cut: a uniform
// measure restricted to a sub-interval is again uniform, so each element maps
// affinely onto [-1, 1] in those inputs and carries its own orthonormal
// expansion f_k in the local germ (Wan and Karniadakis, SIAM J. Sci. Comput. 28,
// 2006). Every other input keeps its whole support and its global family in
// every element; it is never split (a restricted Hermite measure is not a
// Hermite measure), and asking to split it throws.
//
// Statistics are exact for the piecewise expansion. With P_k the probability
// of box B_k and P_k^{~u} the probability of its extent in the inputs outside u:
//   mean              mu = sum_k P_k c^k_0,
//   variance          V  = sum_k P_k sum_alpha (c^k_alpha)^2 - mu^2,
//   E[Y | X_u = x_u]  g_u(x_u) = sum_{k : x_u in proj_u B_k} P_k^{~u} E_k[f_k | X_u = x_u],
// where E_k[f_k | X_u] is the part of f_k with supp alpha within u. g_u is a
// polynomial on every cell of the common refinement of the elements' u-edges,
// so V_u = E[g_u^2] - mu^2 is integrated exactly by a Gauss rule of
// (max degree + 1) points per input on each cell. Sobol indices and Shapley
// effects then follow from sensitivity_from_closed_variances: Shapley effects
// sum to one, and S_i <= Sh_i <= S_Ti, up to rounding.
//
// Adaptation (adapt_multi_element): start from one element; each element is
// fitted by least squares at its total degree from every node in its closed
// box; the element with the largest error indicator (its share of the
// estimated mean-square error, worst output) is bisected along the split-able
// input that carries most of its highest-degree variance (or, optionally, its
// degree is raised when it looks smooth: hp-refinement); refinement stops at
// an error tolerance or when the next step would exceed the flight budget.
//
// Reuse of runs: every node ever evaluated is used by every element whose
// CLOSED box contains it. So the children of a split inherit all of the
// parent's nodes on their side, nodes on the split face serve both children,
// and nodes on any shared face serve all neighbours. New nodes are added only
// to top an element up to its target count, chosen greedily (D-optimal,
// Fedorov's sequential rule) from Chebyshev-Lobatto candidates of the element
// (which include its faces and corners, hence shareable) given the nodes it
// already has.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "surrogate/chaos.hpp"
#include "surrogate/least_squares.hpp"
#include "surrogate/multi_element.hpp"
#include "surrogate/polynomials.hpp"
#include "uq/batch.hpp"
#include "uq/distribution.hpp"

namespace gsashape::surrogate {

/// A hyper-rectangle in germ space: per input [lower, upper]. For a Legendre
/// input a sub-interval of [-1, 1]; for any other input its whole support
/// (germ_support()).
struct GermBox {
  Eigen::VectorXd lower, upper;
};

/// Support of a family's measure in germ coordinates: [-1, 1] (Legendre,
/// Jacobi), (-inf, inf) (Hermite, tabulated), [0, inf) (Laguerre).
std::pair<double, double> germ_support(const OrthonormalFamily& family);
/// The whole germ space of the families (the root element).
GermBox full_box(const std::vector<OrthonormalFamily>& families);

/// A piecewise expansion on a box partition (see the file comment).
class PiecewiseExpansion {
 public:
  /// `elements[k]` lives on box k's local germ (Legendre inputs mapped onto [-1, 1]).
  /// @throws std::invalid_argument naming "elements" (empty, sizes or families differ),
  /// "boxes" (count differs from elements, a box is empty, a non-Legendre input is not
  /// at its whole support, or the boxes do not tile the germ space: probabilities must
  /// sum to 1 and interiors must be disjoint).
  PiecewiseExpansion(std::vector<GermBox> boxes, std::vector<ChaosExpansion> elements);

  std::size_t dimension() const { return families_.size(); }
  std::size_t size() const { return elements_.size(); }
  const std::vector<OrthonormalFamily>& families() const { return families_; }
  const std::vector<GermBox>& boxes() const { return boxes_; }
  const std::vector<ChaosExpansion>& elements() const { return elements_; }
  /// Probability P_k of element k (product of the Legendre widths / 2).
  double probability(std::size_t element) const;
  /// The element holding germ point z: the first box containing it, boxes closed,
  /// so a point on a face goes to the lower-numbered neighbour.
  /// @throws std::invalid_argument naming "z" on a wrong length or a point outside.
  std::size_t element_of(const Eigen::Ref<const Eigen::VectorXd>& z) const;

  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& z) const;
  /// At every row of `points` (global germ coordinates).
  Eigen::VectorXd evaluate_rows(const Eigen::Ref<const Eigen::MatrixXd>& points) const;

  double mean() const;
  /// Parseval over the elements (exact).
  double variance() const;
  /// Var(E[Y | X_u]) for the bit mask u (< 2^d), exact (file comment); clipped at 0.
  /// @throws std::invalid_argument naming "mask" if out of range or d > 20.
  double closed_variance(std::uint32_t mask) const;
  /// Every closed variance, indexed by mask (size 2^d, [0] = 0).
  std::vector<double> closed_variances() const;
  /// Mean, variance, Sobol first/total and Shapley from the closed variances.
  SensitivitySummary sensitivity() const;

 private:
  std::vector<GermBox> boxes_;
  std::vector<ChaosExpansion> elements_;
  std::vector<OrthonormalFamily> families_;
  std::vector<double> probability_;
};

/// Global germ point -> box k's local germ (Legendre inputs mapped affinely onto
/// [-1, 1], other inputs unchanged).
Eigen::VectorXd to_local(const GermBox& box, const std::vector<OrthonormalFamily>& families,
                         const Eigen::Ref<const Eigen::VectorXd>& z);

/// Statistics of one fitted output.
struct PartitionOutput {
  SensitivitySummary statistics;
  /// Estimated relative mean-square error of the surrogate, sum_k P_k eta_k / V
  /// (eta_k: the element indicator, see ErrorIndicator); NaN if V = 0 and some eta_k > 0.
  double error_estimate = 0.0;
};

/// How an element's error is estimated (absolute mean-square error on the element).
enum class ErrorIndicator {
  kLoo,    ///< corrected leave-one-out error of the element's least squares
  kDecay,  ///< variance in the highest total degree (Wan-Karniadakis decay criterion)
  kMax     ///< the larger of the two
};
/// "loo", "decay", "max". @throws std::invalid_argument naming "indicator" otherwise.
ErrorIndicator error_indicator_from_string(const std::string& name);
std::string to_string(ErrorIndicator indicator);

/// How every element is fitted from its nodes.
struct ElementFitOptions {
  ErrorIndicator indicator = ErrorIndicator::kMax;
  /// Weighted least squares with w_i = P / sum_alpha psi_alpha(zeta_i)^2 (the inverse
  /// Christoffel function of the element's basis, mean ~1): rows where the basis is
  /// large, i.e. nodes crowded at faces and corners, count less, so the discrete
  /// inner product is closer to the element's measure (Cohen and Migliorati, 2017).
  /// The LOO is then the w-weighted mean of the deletion residuals.
  bool christoffel_weighting = false;
  LeastSquaresOptions least_squares;
};

/// The fit of all outputs on a fixed partition and node set.
struct PartitionFit {
  std::vector<PiecewiseExpansion> expansions;  ///< per output
  std::vector<PartitionOutput> outputs;        ///< per output
  /// Absolute element indicators, elements x outputs (ErrorIndicator of the design).
  Eigen::MatrixXd element_error;
  /// Corrected LOO (absolute mean-square) and highest-degree variance, elements x outputs.
  Eigen::MatrixXd element_loo, element_decay;
};

/// A fixed partition and node set, with every element's least-squares
/// factorisation done once: fit() is a matrix product per element plus the
/// exact statistics, and is linear in the values. Immutable; fit() is const
/// and thread-safe. This is what a design loop keeps after adapting once.
class PartitionDesign {
 public:
  /// Every node (global germ coordinates, rows) is assigned to every element whose
  /// closed box contains it (to 1e-12); each element fits the total-degree basis
  /// of `degree` in its local germ.
  /// @throws std::invalid_argument naming "boxes" (as PiecewiseExpansion), "nodes" (wrong
  /// column count, non-finite, or a node in no element), "degree", or "runs" when an
  /// element has fewer nodes than terms or its design is rank deficient / ill conditioned
  /// (the message names the element and the least-squares report).
  PartitionDesign(std::vector<OrthonormalFamily> families, std::vector<GermBox> boxes,
                  Eigen::MatrixXd nodes, unsigned degree, const ElementFitOptions& fit = {});
  /// The same with one total degree per element.
  /// @throws std::invalid_argument naming "degrees" unless there is one per box.
  PartitionDesign(std::vector<OrthonormalFamily> families, std::vector<GermBox> boxes,
                  Eigen::MatrixXd nodes, std::vector<unsigned> degrees,
                  const ElementFitOptions& fit = {});

  std::size_t dimension() const { return families_.size(); }
  std::size_t elements() const { return boxes_.size(); }
  /// Total degree and number of terms of element k's expansion.
  unsigned degree(std::size_t element) const { return degrees_.at(element); }
  std::size_t terms(std::size_t element) const { return bases_.at(element).size(); }
  const std::vector<OrthonormalFamily>& families() const { return families_; }
  const std::vector<GermBox>& boxes() const { return boxes_; }
  /// The nodes, global germ coordinates, rows = runs (values are given in this order).
  const Eigen::MatrixXd& nodes() const { return nodes_; }
  /// Rows of nodes() used by element k (those in its closed box).
  const std::vector<Eigen::Index>& element_nodes(std::size_t element) const {
    return element_nodes_.at(element);
  }
  double probability(std::size_t element) const { return probability_.at(element); }
  /// The least-squares report of element k (rows, rank, condition).
  const LeastSquaresReport& report(std::size_t element) const;

  /// Fits every column of `values` (rows = nodes(), columns = outputs).
  /// @throws std::invalid_argument naming "values" on a wrong row count or a non-finite value.
  PartitionFit fit(const Eigen::Ref<const Eigen::MatrixXd>& values) const;
  /// Weights w with mean = w . values(:, j) exactly, for every output (the fit is linear).
  const Eigen::VectorXd& mean_weights() const { return mean_weights_; }

 private:
  std::vector<OrthonormalFamily> families_;
  std::vector<GermBox> boxes_;
  Eigen::MatrixXd nodes_;
  std::vector<unsigned> degrees_;
  ElementFitOptions options_;
  std::vector<PolynomialBasis> bases_;
  std::vector<Eigen::VectorXd> weights_;  // least-squares row weights (1 unweighted)
  std::vector<std::vector<Eigen::Index>> element_nodes_;
  std::vector<double> probability_;
  std::vector<Eigen::MatrixXd> pinv_;  // terms x element nodes: coefficients = pinv y
  std::vector<Eigen::MatrixXd> psi_;   // element nodes x terms (local germ)
  std::vector<Eigen::VectorXd> leverage_;
  std::vector<double> chapelle_;  // N/(N-P) (1 + tr((Psi^T Psi)^-1))
  std::vector<LeastSquaresReport> reports_;
  Eigen::VectorXd mean_weights_;
};

/// Where a split element is cut along the chosen input.
enum class SplitRule {
  kMidpoint  ///< bisection; faces stay dyadic, so neighbours share faces and face nodes
};

/// Candidate nodes of an element along a Legendre input.
enum class CandidateRule {
  /// Chebyshev-Lobatto points, ends included: faces and corners are candidates, so
  /// nodes chosen there are shared with the neighbours across the face.
  kChebyshevLobatto,
  /// Gauss-Legendre points of the element (interior, never on a face): a design close
  /// to the element's tensor Gauss grid, whose least squares is close to projection.
  kGaussLegendre
};
/// "chebyshev_lobatto" or "gauss". @throws std::invalid_argument naming "candidates".
CandidateRule candidate_rule_from_string(const std::string& name);
std::string to_string(CandidateRule rule);

struct AdaptiveMultiElementOptions {
  /// Flight budget: model runs, never exceeded. A split whose new nodes would
  /// exceed it is not made (status kBudgetReached).
  std::size_t max_flights = 100;
  /// Stop when the estimated relative mean-square error (sum of the element
  /// indicators over the variance, worst output) is at most this. 1e-4 relative
  /// MSE is an L2 error of 1% of sigma.
  double tolerance = 1e-4;
  /// Total degree of the first element's expansion (children inherit their parent's).
  /// The nodes per element are sized for it: 3 with oversampling 2 gives 20 runs per
  /// element in 2-D (10 terms), so a split costs ~14-16 new runs and a 100-run budget
  /// affords 6 elements. (On the flight model 3 / 2 met the target on all three
  /// cases and had the smallest worst-case own error estimate of the degrees and
  /// oversamplings swept, docs/surrogate-accuracy.md.)
  unsigned degree = 3;
  /// hp-refinement: the worst element's degree is raised by one (instead of a split)
  /// when, on its own nodes, degree q cut the corrected LOO to at most p_gain times that
  /// of degree q - 2 (the element is smooth, more degree pays; two degrees so that parity
  /// does not hide convergence), or when it cannot be split any more, up to max_degree;
  /// new nodes top it up to ceil(oversampling * terms(q + 1)). 0 = degree: h only.
  unsigned max_degree = 0;
  double p_gain = 0.25;
  /// Nodes per element: ceil(oversampling * terms); > 1 so the LOO is defined,
  /// ~1.5-2 for a well-conditioned greedy design.
  double oversampling = 2.0;
  /// Indicator, weighting and solver of the element fits.
  ElementFitOptions element;
  SplitRule split_rule = SplitRule::kMidpoint;
  std::size_t max_elements = 64;
  /// Smallest element width along a split input, in germ units (the germ range is 2):
  /// an element at this width is not split further along that input.
  double min_width = 2.0 / 64;
  /// Per input, whether it may be split; empty = every Legendre input.
  /// @throws (validate) if a non-Legendre input is marked.
  std::vector<bool> splittable;
  /// The tensor grid new nodes are chosen from, per element.
  CandidateRule candidates = CandidateRule::kChebyshevLobatto;
  /// Candidates per input (the family's Gauss nodes for non-Legendre inputs); 0 =
  /// 2 degree + 1 (Chebyshev-Lobatto) or degree + 2 (Gauss), reduced so the candidate
  /// grid has at most max_candidates points (never below degree + 1).
  unsigned candidates_per_input = 0;
  std::size_t max_candidates = 20000;
  /// @throws std::invalid_argument naming the field, its value and the expectation
  /// (families are needed for `splittable`).
  void validate(const std::vector<OrthonormalFamily>& families) const;
};

enum class AdaptiveStatus {
  kToleranceMet,         ///< error estimate <= tolerance
  kBudgetReached,        ///< the next split (or degree raise) would exceed max_flights
  kMaxElements,          ///< max_elements reached
  kNoSplittableElement,  ///< every element is at min_width in every split-able input
  kModelFailed           ///< the model threw or returned non-finite values (see message)
};
/// "tolerance_met", "budget_reached", "max_elements", "no_splittable_element", "model_failed".
std::string to_string(AdaptiveStatus status);

/// One element of the final partition.
struct ElementRecord {
  GermBox germ;
  /// Physical bounds (through the marginals' from_germ); empty without a distribution.
  Eigen::VectorXd physical_lower, physical_upper;
  double probability = 0.0;
  std::size_t nodes = 0;       ///< nodes in its closed box (shared nodes count in each)
  unsigned degree = 0;          ///< its chosen total degree
  std::size_t terms = 0;
  unsigned depth = 0;          ///< number of splits from the root
  /// Indicator relative to the output's variance, P_k eta_k / V, worst output.
  double error = 0.0;
};

/// One step of the refinement history.
struct RefinementStep {
  std::size_t elements = 0, flights = 0;
  double error_estimate = 0.0;  ///< worst output, after this step
  std::size_t split_element = 0, split_input = 0;  ///< the split made (not for step 0)
  double split_at = 0.0;                           ///< germ coordinate of the cut
  bool degree_raised = false;  ///< p-refinement of split_element (split_input = d, split_at NaN)
};

struct AdaptiveMultiElementResult {
  AdaptiveStatus status = AdaptiveStatus::kBudgetReached;
  std::string message;  ///< human-readable termination reason
  /// The final fixed partition + nodes (refit with design.fit(new_values)).
  std::optional<PartitionDesign> design;
  /// Node values of design->nodes(), rows = nodes, columns = outputs.
  Eigen::MatrixXd values;
  PartitionFit fit;  ///< design->fit(values)
  std::vector<ElementRecord> elements;
  std::vector<RefinementStep> history;
  std::size_t flights = 0;          ///< model runs made (== design->nodes().rows() unless failed)
  double error_estimate = 0.0;      ///< worst output's relative MSE estimate
  bool ok() const { return design.has_value() && status != AdaptiveStatus::kModelFailed; }
};

/// The model as a batch: germ points (rows) in, outputs (rows = points, columns = outputs)
/// out. It may throw; a throw, a wrong shape or a non-finite value ends the
/// adaptation with kModelFailed. Called with the new nodes of each step only.
using GermBatchModel = std::function<Eigen::MatrixXd(const Eigen::MatrixXd& germ_points)>;

/// Adapts from one element (file comment). Deterministic: the nodes depend only on
/// the families, the options and the model's values.
/// @throws std::invalid_argument as options.validate, or naming "max_flights" if the
/// first element's nodes (ceil(oversampling * terms)) exceed it.
AdaptiveMultiElementResult adapt_multi_element(const std::vector<OrthonormalFamily>& families,
                                               const GermBatchModel& model,
                                               const AdaptiveMultiElementOptions& options = {});

/// The same in physical coordinates: the inputs' germs give the families, each new
/// node is mapped by from_germ and run through uq::evaluate_batch (threads and cache from
/// `batch`; results do not depend on the thread count). Element records carry physical bounds.
/// @throws as above.
AdaptiveMultiElementResult adapt_multi_element(const uq::Model& model,
                                               const uq::JointDistribution& inputs,
                                               const AdaptiveMultiElementOptions& options = {},
                                               const uq::BatchOptions& batch = {});

}  // namespace gsashape::surrogate
