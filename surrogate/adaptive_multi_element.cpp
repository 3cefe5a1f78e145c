#include "surrogate/adaptive_multi_element.hpp"

#include "uq/format.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "surrogate/index_set.hpp"

namespace gsashape::surrogate {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Germ coordinates are O(1) and every face comes from bisections (exact in
// binary) or from user boxes; a node within this of a face is on it.
constexpr double kFaceTolerance = 1e-12;
// Element probabilities are products of O(1) widths: their sum is 1 to a few eps per
// element; user-given boxes are accepted to this relative slack.
constexpr double kTilingTolerance = 1e-10;
// A leverage this close to 1 makes the LOO residual r / (1 - h) meaningless.
constexpr double kMaxLeverage = 1.0 - 1e-10;
// Greedy design, rank phase: a candidate adds a direction only if its residual after
// projection on the current span keeps this fraction of its norm (squared: 1e-16).
constexpr double kRankFraction = 1e-8;

bool is_legendre(const OrthonormalFamily& f) { return f.kind() == OrthonormalFamily::Kind::kLegendre; }

double width_probability(const GermBox& b, const std::vector<OrthonormalFamily>& f, std::size_t i) {
  const auto ii = static_cast<Eigen::Index>(i);
  return is_legendre(f[i]) ? (b.upper(ii) - b.lower(ii)) / 2.0 : 1.0;
}

double box_probability(const GermBox& b, const std::vector<OrthonormalFamily>& f) {
  double p = 1.0;
  for (std::size_t i = 0; i < f.size(); ++i) p *= width_probability(b, f, i);
  return p;
}

bool contains(const GermBox& b, const std::vector<OrthonormalFamily>& f,
              const Eigen::Ref<const Eigen::VectorXd>& z, double tol) {
  for (std::size_t i = 0; i < f.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    if (!is_legendre(f[i])) continue;
    if (z(ii) < b.lower(ii) - tol || z(ii) > b.upper(ii) + tol) return false;
  }
  return true;
}

void check_boxes(const std::vector<GermBox>& boxes, const std::vector<OrthonormalFamily>& f) {
  const auto d = static_cast<Eigen::Index>(f.size());
  double total = 0.0;
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const GermBox& b = boxes[k];
    if (b.lower.size() != d || b.upper.size() != d) {
      throw std::invalid_argument("boxes[" + std::to_string(k) + "]: expected " +
                                  std::to_string(d) + " bounds per side");
    }
    for (Eigen::Index i = 0; i < d; ++i) {
      const auto& fam = f[static_cast<std::size_t>(i)];
      const auto [lo, hi] = germ_support(fam);
      const std::string where = "boxes[" + std::to_string(k) + "] input " + std::to_string(i);
      if (is_legendre(fam)) {
        if (!(b.lower(i) >= -1.0 && b.upper(i) <= 1.0 && b.lower(i) < b.upper(i))) {
          throw std::invalid_argument(where + " = [" + uq::format_number(b.lower(i)) + ", " + uq::format_number(b.upper(i)) +
                                      "]: expected -1 <= lower < upper <= 1");
        }
      } else if (b.lower(i) != lo || b.upper(i) != hi) {
        throw std::invalid_argument(where + " = [" + uq::format_number(b.lower(i)) + ", " + uq::format_number(b.upper(i)) +
                                    "]: expected the whole support [" + uq::format_number(lo) + ", " + uq::format_number(hi) +
                                    "] of " + fam.describe() + " (only Legendre inputs are split)");
      }
    }
    total += box_probability(b, f);
  }
  if (!(std::abs(total - 1.0) <= kTilingTolerance)) {
    throw std::invalid_argument("boxes: probabilities sum to " + uq::format_number(total) +
                                ": expected 1 (the boxes must tile the germ space)");
  }
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    for (std::size_t l = k + 1; l < boxes.size(); ++l) {
      bool overlap = true;
      for (Eigen::Index i = 0; i < d && overlap; ++i) {
        if (!is_legendre(f[static_cast<std::size_t>(i)])) continue;
        const double lo = std::max(boxes[k].lower(i), boxes[l].lower(i));
        const double hi = std::min(boxes[k].upper(i), boxes[l].upper(i));
        overlap = hi - lo > kFaceTolerance;
      }
      if (overlap) {
        throw std::invalid_argument("boxes[" + std::to_string(k) + "] and boxes[" +
                                    std::to_string(l) + "]: expected disjoint interiors");
      }
    }
  }
}

bool support_within(const MultiIndex& alpha, std::uint32_t mask) {
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    if (alpha[i] != 0 && !(mask & (1u << i))) return false;
  }
  return true;
}

unsigned total(const MultiIndex& a) {
  unsigned s = 0;
  for (unsigned v : a) s += v;
  return s;
}

// Sorted edges of every box along input i, coincident ones (to the face tolerance) merged.
std::vector<double> refinement_edges(const std::vector<GermBox>& boxes, std::size_t i) {
  std::vector<double> e;
  const auto ii = static_cast<Eigen::Index>(i);
  for (const auto& b : boxes) {
    e.push_back(b.lower(ii));
    e.push_back(b.upper(ii));
  }
  std::sort(e.begin(), e.end());
  std::vector<double> out;
  for (double x : e) {
    if (out.empty() || x - out.back() > kFaceTolerance) out.push_back(x);
  }
  return out;
}

}  // namespace

std::pair<double, double> germ_support(const OrthonormalFamily& family) {
  switch (family.kind()) {
    case OrthonormalFamily::Kind::kLegendre:
    case OrthonormalFamily::Kind::kJacobi:
      return {-1.0, 1.0};
    case OrthonormalFamily::Kind::kLaguerre:
      return {0.0, kInf};
    default:
      return {-kInf, kInf};
  }
}

GermBox full_box(const std::vector<OrthonormalFamily>& families) {
  GermBox b;
  const auto d = static_cast<Eigen::Index>(families.size());
  b.lower.resize(d);
  b.upper.resize(d);
  for (Eigen::Index i = 0; i < d; ++i) {
    const auto [lo, hi] = germ_support(families[static_cast<std::size_t>(i)]);
    b.lower(i) = lo;
    b.upper(i) = hi;
  }
  return b;
}

Eigen::VectorXd to_local(const GermBox& box, const std::vector<OrthonormalFamily>& families,
                         const Eigen::Ref<const Eigen::VectorXd>& z) {
  Eigen::VectorXd local = z;
  for (std::size_t i = 0; i < families.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    if (is_legendre(families[i])) local(ii) = to_local_germ(z(ii), box.lower(ii), box.upper(ii));
  }
  return local;
}

// ---------------------------------------------------------------- PiecewiseExpansion

PiecewiseExpansion::PiecewiseExpansion(std::vector<GermBox> boxes,
                                       std::vector<ChaosExpansion> elements)
    : boxes_(std::move(boxes)), elements_(std::move(elements)) {
  if (elements_.empty()) throw std::invalid_argument("elements = []: expected at least one");
  if (boxes_.size() != elements_.size()) {
    throw std::invalid_argument("boxes = [" + std::to_string(boxes_.size()) +
                                " boxes]: expected one per element (" +
                                std::to_string(elements_.size()) + ")");
  }
  families_ = elements_.front().basis().families();
  for (std::size_t k = 1; k < elements_.size(); ++k) {
    const auto& fk = elements_[k].basis().families();
    bool same = fk.size() == families_.size();
    for (std::size_t i = 0; same && i < fk.size(); ++i) {
      same = fk[i].describe() == families_[i].describe();
    }
    if (!same) {
      throw std::invalid_argument("elements[" + std::to_string(k) +
                                  "]: expected the families of element 0");
    }
  }
  check_boxes(boxes_, families_);
  for (const auto& b : boxes_) probability_.push_back(box_probability(b, families_));
}

double PiecewiseExpansion::probability(std::size_t element) const {
  return probability_.at(element);
}

std::size_t PiecewiseExpansion::element_of(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  if (static_cast<std::size_t>(z.size()) != dimension()) {
    throw std::invalid_argument("z = [" + std::to_string(z.size()) + " values]: expected " +
                                std::to_string(dimension()));
  }
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    if (contains(boxes_[k], families_, z, 0.0)) return k;
  }
  throw std::invalid_argument("z: expected a point inside the germ space (Legendre inputs in "
                              "[-1, 1])");
}

double PiecewiseExpansion::evaluate(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  const std::size_t k = element_of(z);
  return elements_[k].evaluate(to_local(boxes_[k], families_, z));
}

Eigen::VectorXd PiecewiseExpansion::evaluate_rows(
    const Eigen::Ref<const Eigen::MatrixXd>& points) const {
  Eigen::VectorXd y(points.rows());
  for (Eigen::Index r = 0; r < points.rows(); ++r) y(r) = evaluate(points.row(r).transpose());
  return y;
}

double PiecewiseExpansion::mean() const {
  double mu = 0.0;
  for (std::size_t k = 0; k < elements_.size(); ++k) mu += probability_[k] * elements_[k].mean();
  return mu;
}

double PiecewiseExpansion::variance() const {
  const double mu = mean();
  double second = 0.0;
  for (std::size_t k = 0; k < elements_.size(); ++k) {
    second += probability_[k] * elements_[k].coefficients().squaredNorm();
  }
  return std::max(0.0, second - mu * mu);
}

double PiecewiseExpansion::closed_variance(std::uint32_t mask) const {
  const std::size_t d = dimension();
  if (d > 20 || mask >= (1u << d)) {
    throw std::invalid_argument("mask = " + std::to_string(mask) + ": expected < 2^" +
                                std::to_string(d) + " (d <= 20)");
  }
  if (mask == 0) return 0.0;
  const std::uint32_t full = (1u << d) - 1;
  if (mask == full) return variance();
  const double mu = mean();

  // Per element: the probability of its extent outside u and its terms within u.
  const std::size_t K = elements_.size();
  std::vector<double> outside(K, 1.0);
  std::vector<std::vector<std::size_t>> terms(K);
  std::vector<unsigned> max_degree(d, 0);
  for (std::size_t k = 0; k < K; ++k) {
    for (std::size_t i = 0; i < d; ++i) {
      if (!(mask & (1u << i))) outside[k] *= width_probability(boxes_[k], families_, i);
    }
    const auto& idx = elements_[k].basis().indices();
    for (std::size_t j = 0; j < idx.size(); ++j) {
      if (!support_within(idx[j], mask)) continue;
      terms[k].push_back(j);
      for (std::size_t i = 0; i < d; ++i) max_degree[i] = std::max(max_degree[i], idx[j][i]);
    }
  }
  // The inputs of u, their refinement edges (Legendre) and Gauss rules with enough
  // points for g_u^2 (degree 2 max_degree <= 2 points - 1).
  std::vector<std::size_t> in_u;
  std::vector<std::vector<double>> edges;
  std::vector<Rule1D> rules;
  for (std::size_t i = 0; i < d; ++i) {
    if (!(mask & (1u << i))) continue;
    in_u.push_back(i);
    rules.push_back(families_[i].gauss(max_degree[i] + 1));
    edges.push_back(is_legendre(families_[i]) ? refinement_edges(boxes_, i)
                                              : std::vector<double>{});
  }
  const std::size_t nu = in_u.size();
  std::vector<std::size_t> cells_per(nu), points_per(nu);
  std::size_t cells = 1, points = 1;
  for (std::size_t a = 0; a < nu; ++a) {
    cells_per[a] = edges[a].empty() ? 1 : edges[a].size() - 1;
    points_per[a] = static_cast<std::size_t>(rules[a].nodes.size());
    cells *= cells_per[a];
    points *= points_per[a];
  }

  double second = 0.0;
  std::vector<std::size_t> cell_idx(nu), pt_idx(nu);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d));
  std::vector<std::size_t> members;
  for (std::size_t c = 0; c < cells; ++c) {
    std::size_t rest = c;
    for (std::size_t a = nu; a-- > 0;) {
      cell_idx[a] = rest % cells_per[a];
      rest /= cells_per[a];
    }
    // Elements whose u-projection holds this cell (tested at its centre).
    members.clear();
    for (std::size_t k = 0; k < K; ++k) {
      bool in = true;
      for (std::size_t a = 0; a < nu && in; ++a) {
        if (edges[a].empty()) continue;
        const auto ii = static_cast<Eigen::Index>(in_u[a]);
        const double mid = (edges[a][cell_idx[a]] + edges[a][cell_idx[a] + 1]) / 2.0;
        in = mid > boxes_[k].lower(ii) && mid < boxes_[k].upper(ii);
      }
      if (in) members.push_back(k);
    }
    for (std::size_t p = 0; p < points; ++p) {
      rest = p;
      for (std::size_t a = nu; a-- > 0;) {
        pt_idx[a] = rest % points_per[a];
        rest /= points_per[a];
      }
      double w = 1.0;
      for (std::size_t a = 0; a < nu; ++a) {
        const auto ii = static_cast<Eigen::Index>(in_u[a]);
        const double gz = rules[a].nodes(static_cast<Eigen::Index>(pt_idx[a]));
        const double gw = rules[a].weights(static_cast<Eigen::Index>(pt_idx[a]));
        if (edges[a].empty()) {
          x(ii) = gz;
          w *= gw;
        } else {
          const double lo = edges[a][cell_idx[a]], hi = edges[a][cell_idx[a] + 1];
          x(ii) = from_local_germ(gz, lo, hi);
          w *= gw * (hi - lo) / 2.0;
        }
      }
      double g = 0.0;
      for (std::size_t k : members) {
        const Eigen::VectorXd psi = elements_[k].basis().evaluate(to_local(boxes_[k], families_, x));
        const Eigen::VectorXd& coef = elements_[k].coefficients();
        double gk = 0.0;
        for (std::size_t j : terms[k]) {
          gk += coef(static_cast<Eigen::Index>(j)) * psi(static_cast<Eigen::Index>(j));
        }
        g += outside[k] * gk;
      }
      second += w * g * g;
    }
  }
  return std::max(0.0, second - mu * mu);
}

std::vector<double> PiecewiseExpansion::closed_variances() const {
  const std::size_t d = dimension();
  if (d > 20) throw std::invalid_argument("dimension = " + std::to_string(d) + ": expected <= 20");
  std::vector<double> closed(std::size_t{1} << d, 0.0);
  for (std::uint32_t u = 1; u < (1u << d); ++u) closed[u] = closed_variance(u);
  return closed;
}

SensitivitySummary PiecewiseExpansion::sensitivity() const {
  return sensitivity_from_closed_variances(mean(), closed_variances());
}

// ---------------------------------------------------------------- indicators

ErrorIndicator error_indicator_from_string(const std::string& name) {
  if (name == "loo") return ErrorIndicator::kLoo;
  if (name == "decay") return ErrorIndicator::kDecay;
  if (name == "max") return ErrorIndicator::kMax;
  throw std::invalid_argument("indicator = \"" + name + "\": expected loo, decay or max");
}

std::string to_string(ErrorIndicator indicator) {
  switch (indicator) {
    case ErrorIndicator::kLoo:
      return "loo";
    case ErrorIndicator::kDecay:
      return "decay";
    default:
      return "max";
  }
}

// ---------------------------------------------------------------- PartitionDesign

PartitionDesign::PartitionDesign(std::vector<OrthonormalFamily> families,
                                 std::vector<GermBox> boxes, Eigen::MatrixXd nodes,
                                 unsigned degree, const ElementFitOptions& fit)
    : PartitionDesign(std::move(families), boxes, std::move(nodes),
                      std::vector<unsigned>(boxes.size(), degree), fit) {}

PartitionDesign::PartitionDesign(std::vector<OrthonormalFamily> families,
                                 std::vector<GermBox> boxes, Eigen::MatrixXd nodes,
                                 std::vector<unsigned> degrees, const ElementFitOptions& fit)
    : families_(std::move(families)),
      boxes_(std::move(boxes)),
      nodes_(std::move(nodes)),
      degrees_(std::move(degrees)),
      options_(fit) {
  if (degrees_.size() != boxes_.size()) {
    throw std::invalid_argument("degrees = [" + std::to_string(degrees_.size()) +
                                " values]: expected one per box (" +
                                std::to_string(boxes_.size()) + ")");
  }
  if (families_.empty()) throw std::invalid_argument("families = []: expected at least one");
  for (unsigned q : degrees_) {
    bases_.emplace_back(families_, MultiIndexSet::total_degree(families_.size(), q));
  }
  const auto d = static_cast<Eigen::Index>(families_.size());
  if (boxes_.empty()) throw std::invalid_argument("boxes = []: expected at least one");
  check_boxes(boxes_, families_);
  if (nodes_.cols() != d || !nodes_.allFinite()) {
    throw std::invalid_argument("nodes: expected " + std::to_string(d) +
                                " columns of finite germ coordinates, got " +
                                std::to_string(nodes_.cols()) + " columns");
  }
  element_nodes_.resize(boxes_.size());
  std::vector<bool> used(static_cast<std::size_t>(nodes_.rows()), false);
  mean_weights_ = Eigen::VectorXd::Zero(nodes_.rows());
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    const auto P = static_cast<Eigen::Index>(bases_[k].size());
    probability_.push_back(box_probability(boxes_[k], families_));
    for (Eigen::Index r = 0; r < nodes_.rows(); ++r) {
      if (contains(boxes_[k], families_, nodes_.row(r).transpose(), kFaceTolerance)) {
        element_nodes_[k].push_back(r);
        used[static_cast<std::size_t>(r)] = true;
      }
    }
    const auto n = static_cast<Eigen::Index>(element_nodes_[k].size());
    if (n <= P) {
      throw std::invalid_argument("runs = " + std::to_string(n) + " in element " +
                                  std::to_string(k) + ": expected more than the " +
                                  std::to_string(P) + " terms of degree " +
                                  std::to_string(degrees_[k]) + " (the LOO needs runs > terms)");
    }
    Eigen::MatrixXd local(n, d);
    for (Eigen::Index r = 0; r < n; ++r) {
      local.row(r) = to_local(boxes_[k], families_,
                              nodes_.row(element_nodes_[k][static_cast<std::size_t>(r)]).transpose())
                         .transpose();
    }
    Eigen::MatrixXd psi = bases_[k].design_matrix(local);
    Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
    if (options_.christoffel_weighting) {
      for (Eigen::Index r = 0; r < n; ++r) w(r) = static_cast<double>(P) / psi.row(r).squaredNorm();
      w *= static_cast<double>(n) / w.sum();  // mean 1: the Chapelle factor keeps its scale
    }
    const Eigen::VectorXd sw = w.cwiseSqrt();
    const LeastSquaresFactorization ls(sw.asDiagonal() * psi, options_.least_squares);
    if (!ls.ok()) {
      throw std::invalid_argument("runs: element " + std::to_string(k) + ": " +
                                  ls.report().message);
    }
    // c = (W^1/2 Psi)^+ W^1/2 y: one P x N matrix, linear in y.
    pinv_.push_back(ls.solve(Eigen::MatrixXd(sw.asDiagonal())));
    weights_.push_back(w);
    leverage_.push_back(ls.leverage());
    chapelle_.push_back(static_cast<double>(n) / static_cast<double>(n - P) *
                        (1.0 + ls.trace_inverse_gram()));
    reports_.push_back(ls.report());
    psi_.push_back(std::move(psi));
    // The constant term is position 0 of a graded set.
    for (Eigen::Index r = 0; r < n; ++r) {
      mean_weights_(element_nodes_[k][static_cast<std::size_t>(r)]) +=
          probability_[k] * pinv_.back()(0, r);
    }
  }
  for (std::size_t r = 0; r < used.size(); ++r) {
    if (!used[r]) {
      throw std::invalid_argument("nodes row " + std::to_string(r) + ": expected a node inside "
                                  "some box");
    }
  }
}

const LeastSquaresReport& PartitionDesign::report(std::size_t element) const {
  return reports_.at(element);
}

PartitionFit PartitionDesign::fit(const Eigen::Ref<const Eigen::MatrixXd>& values) const {
  if (values.rows() != nodes_.rows() || values.cols() == 0) {
    throw std::invalid_argument("values = " + std::to_string(values.rows()) + " x " +
                                std::to_string(values.cols()) + ": expected " +
                                std::to_string(nodes_.rows()) + " rows (nodes) and >= 1 column");
  }
  if (!values.allFinite()) throw std::invalid_argument("values: expected finite values");
  const std::size_t K = boxes_.size();
  const Eigen::Index m = values.cols();
  PartitionFit out;
  out.element_error.resize(static_cast<Eigen::Index>(K), m);
  out.element_loo.resize(static_cast<Eigen::Index>(K), m);
  out.element_decay.resize(static_cast<Eigen::Index>(K), m);
  std::vector<std::vector<ChaosExpansion>> local(static_cast<std::size_t>(m));
  for (std::size_t k = 0; k < K; ++k) {
    const auto& idx = bases_[k].indices();
    const unsigned degree = degrees_[k];
    const auto kk = static_cast<Eigen::Index>(k);
    const auto& rows = element_nodes_[k];
    const auto n = static_cast<Eigen::Index>(rows.size());
    Eigen::MatrixXd y(n, m);
    for (Eigen::Index r = 0; r < n; ++r) y.row(r) = values.row(rows[static_cast<std::size_t>(r)]);
    const Eigen::MatrixXd c = pinv_[k] * y;
    const Eigen::MatrixXd res = y - psi_[k] * c;
    const bool interpolates = (leverage_[k].array() > kMaxLeverage).any();
    for (Eigen::Index j = 0; j < m; ++j) {
      double loo = 0.0;
      for (Eigen::Index r = 0; r < n; ++r) {
        // Deletion residual of (weighted) least squares; weights have mean 1.
        const double e = res(r, j) / (1.0 - leverage_[k](r));
        loo += weights_[k](r) * e * e;
      }
      loo = interpolates ? kInf : loo / static_cast<double>(n) * chapelle_[k];
      double decay = 0.0;
      for (std::size_t t = 0; t < idx.size(); ++t) {
        if (total(idx[t]) == degree && degree > 0) {
          decay += c(static_cast<Eigen::Index>(t), j) * c(static_cast<Eigen::Index>(t), j);
        }
      }
      out.element_loo(kk, j) = loo;
      out.element_decay(kk, j) = decay;
      out.element_error(kk, j) = options_.indicator == ErrorIndicator::kLoo     ? loo
                                 : options_.indicator == ErrorIndicator::kDecay ? decay
                                                                        : std::max(loo, decay);
      local[static_cast<std::size_t>(j)].emplace_back(bases_[k], c.col(j));
    }
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    out.expansions.emplace_back(boxes_, std::move(local[static_cast<std::size_t>(j)]));
    PartitionOutput o;
    o.statistics = out.expansions.back().sensitivity();
    double e = 0.0;
    for (std::size_t k = 0; k < K; ++k) {
      e += probability_[k] * out.element_error(static_cast<Eigen::Index>(k), j);
    }
    const double v = o.statistics.variance;
    o.error_estimate = v > 0.0 ? e / v : (e > 0.0 ? kNaN : 0.0);
    out.outputs.push_back(o);
  }
  return out;
}

// ---------------------------------------------------------------- options, status

void AdaptiveMultiElementOptions::validate(const std::vector<OrthonormalFamily>& families) const {
  if (families.empty()) throw std::invalid_argument("families = []: expected at least one input");
  if (families.size() > 20) {
    throw std::invalid_argument("families = " + std::to_string(families.size()) +
                                " inputs: expected <= 20 (2^d closed variances)");
  }
  if (max_flights == 0) throw std::invalid_argument("max_flights = 0: expected >= 1");
  if (!(tolerance >= 0.0)) {
    throw std::invalid_argument("tolerance = " + uq::format_number(tolerance) + ": expected >= 0");
  }
  if (!(oversampling > 1.0) || !std::isfinite(oversampling)) {
    throw std::invalid_argument("oversampling = " + uq::format_number(oversampling) +
                                ": expected a finite value > 1 (runs > terms for the LOO)");
  }
  if (max_elements == 0) throw std::invalid_argument("max_elements = 0: expected >= 1");
  if (!(min_width > 0.0 && min_width <= 2.0)) {
    throw std::invalid_argument("min_width = " + uq::format_number(min_width) +
                                ": expected 0 < min_width <= 2 (germ units)");
  }
  if (!splittable.empty() && splittable.size() != families.size()) {
    throw std::invalid_argument("splittable = [" + std::to_string(splittable.size()) +
                                " values]: expected none or one per input (" +
                                std::to_string(families.size()) + ")");
  }
  for (std::size_t i = 0; i < splittable.size(); ++i) {
    if (splittable[i] && !is_legendre(families[i])) {
      throw std::invalid_argument("splittable[" + std::to_string(i) + "] = true: expected a " +
                                  "Legendre (uniform) germ, input " + std::to_string(i) + " is " +
                                  families[i].describe());
    }
  }
  if (candidates_per_input != 0 && candidates_per_input < degree + 1) {
    throw std::invalid_argument("candidates_per_input = " + std::to_string(candidates_per_input) +
                                ": expected 0 (automatic) or >= degree + 1 = " +
                                std::to_string(degree + 1));
  }
  if (max_candidates == 0) throw std::invalid_argument("max_candidates = 0: expected >= 1");
  if (max_degree != 0 && max_degree < degree) {
    throw std::invalid_argument("max_degree = " + std::to_string(max_degree) +
                                ": expected 0 (no p-refinement) or >= degree = " +
                                std::to_string(degree));
  }
  if (!(p_gain > 0.0 && p_gain <= 1.0)) {
    throw std::invalid_argument("p_gain = " + uq::format_number(p_gain) + ": expected 0 < p_gain <= 1");
  }
  for (const auto& f : families) {
    if (std::max(degree, max_degree) > f.max_degree()) {
      throw std::invalid_argument("degree = " + std::to_string(std::max(degree, max_degree)) + ": expected <= " +
                                  std::to_string(f.max_degree()) + " for " + f.describe());
    }
  }
}

CandidateRule candidate_rule_from_string(const std::string& name) {
  if (name == "chebyshev_lobatto") return CandidateRule::kChebyshevLobatto;
  if (name == "gauss") return CandidateRule::kGaussLegendre;
  throw std::invalid_argument("candidates = \"" + name + "\": expected chebyshev_lobatto or gauss");
}

std::string to_string(CandidateRule rule) {
  return rule == CandidateRule::kGaussLegendre ? "gauss" : "chebyshev_lobatto";
}

std::string to_string(AdaptiveStatus status) {
  switch (status) {
    case AdaptiveStatus::kToleranceMet:
      return "tolerance_met";
    case AdaptiveStatus::kBudgetReached:
      return "budget_reached";
    case AdaptiveStatus::kMaxElements:
      return "max_elements";
    case AdaptiveStatus::kNoSplittableElement:
      return "no_splittable_element";
    default:
      return "model_failed";
  }
}

// ---------------------------------------------------------------- adaptation

namespace {

// Candidate nodes of a box: Chebyshev-Lobatto points on each Legendre extent (ends
// included, so faces and corners are candidates), the family's Gauss nodes otherwise.
Eigen::MatrixXd candidates(const GermBox& box, const std::vector<OrthonormalFamily>& families,
                           unsigned per_input, CandidateRule rule) {
  const std::size_t d = families.size();
  std::vector<Eigen::VectorXd> axes;
  const Rule1D gauss = OrthonormalFamily::legendre().gauss(per_input);
  for (std::size_t i = 0; i < d; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    if (is_legendre(families[i]) && rule == CandidateRule::kGaussLegendre) {
      Eigen::VectorXd a(per_input);
      for (unsigned j = 0; j < per_input; ++j) {
        a(j) = from_local_germ(gauss.nodes(j), box.lower(ii), box.upper(ii));
      }
      axes.push_back(a);
    } else if (is_legendre(families[i])) {
      Eigen::VectorXd a(per_input);
      for (unsigned j = 0; j < per_input; ++j) {
        const double t = per_input == 1 ? 0.0
                                        : -std::cos(std::numbers::pi * j / (per_input - 1.0));
        a(j) = from_local_germ(t, box.lower(ii), box.upper(ii));
      }
      axes.push_back(a);
    } else {
      axes.push_back(families[i].gauss(per_input).nodes);
    }
  }
  std::size_t n = 1;
  for (const auto& a : axes) n *= static_cast<std::size_t>(a.size());
  Eigen::MatrixXd c(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(d));
  for (std::size_t r = 0; r < n; ++r) {
    std::size_t rest = r;
    for (std::size_t i = d; i-- > 0;) {
      const auto m = static_cast<std::size_t>(axes[i].size());
      c(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(i)) =
          axes[i](static_cast<Eigen::Index>(rest % m));
      rest /= m;
    }
  }
  return c;
}

unsigned candidates_per_input(const AdaptiveMultiElementOptions& o, std::size_t d,
                              unsigned degree) {
  unsigned n = o.candidates_per_input != 0                         ? std::max(o.candidates_per_input, degree + 1)
               : o.candidates == CandidateRule::kChebyshevLobatto ? 2 * degree + 1
                                                                  : degree + 2;
  auto count = [d](unsigned m) {
    double c = 1.0;
    for (std::size_t i = 0; i < d; ++i) c *= m;
    return c;
  };
  while (n > degree + 1 && count(n) > static_cast<double>(o.max_candidates)) --n;
  return std::max(n, 1u);
}

// Greedy D-optimal top-up: `count` new nodes from the box's candidates, given the
// nodes it already holds (global germ rows). First a pivoted Gram-Schmidt on the
// basis rows until the design has full rank (the candidate with the largest part
// outside the current span), then Fedorov's sequential rule (the candidate of
// largest leverage psi^T (Psi^T Psi)^-1 psi, which raises det(Psi^T Psi) most).
Eigen::MatrixXd select_nodes(const GermBox& box, const std::vector<OrthonormalFamily>& families,
                             const PolynomialBasis& basis, const Eigen::MatrixXd& existing,
                             std::size_t count, unsigned per_input, CandidateRule rule) {
  const auto d = static_cast<Eigen::Index>(families.size());
  if (count == 0) return Eigen::MatrixXd(0, d);
  const Eigen::MatrixXd cand = candidates(box, families, per_input, rule);
  const auto P = static_cast<Eigen::Index>(basis.size());
  std::vector<bool> available(static_cast<std::size_t>(cand.rows()), true);
  for (Eigen::Index c = 0; c < cand.rows(); ++c) {
    for (Eigen::Index e = 0; e < existing.rows(); ++e) {
      if ((cand.row(c) - existing.row(e)).cwiseAbs().maxCoeff() <= kFaceTolerance) {
        available[static_cast<std::size_t>(c)] = false;
        break;
      }
    }
  }
  auto local_rows = [&](const Eigen::MatrixXd& g) {
    Eigen::MatrixXd l(g.rows(), d);
    for (Eigen::Index r = 0; r < g.rows(); ++r) {
      l.row(r) = to_local(box, families, g.row(r).transpose()).transpose();
    }
    return basis.design_matrix(l);
  };
  const Eigen::MatrixXd psi_c = local_rows(cand);
  const Eigen::MatrixXd psi_e = local_rows(existing);
  Eigen::MatrixXd gram = psi_e.transpose() * psi_e;

  // Orthonormal basis of the span of the rows so far (columns of q).
  Eigen::MatrixXd q(P, 0);
  auto add_direction = [&](Eigen::VectorXd v) {
    const double n0 = v.norm();
    for (int pass = 0; pass < 2; ++pass) v -= q * (q.transpose() * v);
    if (!(v.norm() > kRankFraction * n0) || q.cols() == P) return;
    q.conservativeResize(Eigen::NoChange, q.cols() + 1);
    q.col(q.cols() - 1) = v / v.norm();
  };
  for (Eigen::Index r = 0; r < psi_e.rows(); ++r) add_direction(psi_e.row(r).transpose());

  std::vector<Eigen::Index> chosen;
  while (chosen.size() < count) {
    Eigen::Index best = -1;
    double best_score = 0.0;
    if (q.cols() < P) {
      for (Eigen::Index c = 0; c < cand.rows(); ++c) {
        if (!available[static_cast<std::size_t>(c)]) continue;
        const Eigen::VectorXd v = psi_c.row(c).transpose();
        const double norm2 = v.squaredNorm();
        const double res = (v - q * (q.transpose() * v)).squaredNorm();
        if (res > best_score && res > kRankFraction * kRankFraction * norm2) {
          best_score = res;
          best = c;
        }
      }
    }
    if (best < 0) {
      const Eigen::LLT<Eigen::MatrixXd> llt(gram);
      if (llt.info() == Eigen::Success) {
        for (Eigen::Index c = 0; c < cand.rows(); ++c) {
          if (!available[static_cast<std::size_t>(c)]) continue;
          const double lev = llt.matrixL().solve(psi_c.row(c).transpose()).squaredNorm();
          if (lev > best_score) {
            best_score = lev;
            best = c;
          }
        }
      }
    }
    if (best < 0) break;  // no candidate left (or none adds anything)
    available[static_cast<std::size_t>(best)] = false;
    chosen.push_back(best);
    gram += psi_c.row(best).transpose() * psi_c.row(best);
    if (q.cols() < P) add_direction(psi_c.row(best).transpose());
  }
  Eigen::MatrixXd out(static_cast<Eigen::Index>(chosen.size()), d);
  for (std::size_t r = 0; r < chosen.size(); ++r) {
    out.row(static_cast<Eigen::Index>(r)) = cand.row(chosen[r]);
  }
  return out;
}

Eigen::MatrixXd rows_in(const GermBox& box, const std::vector<OrthonormalFamily>& families,
                        const Eigen::MatrixXd& nodes) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index r = 0; r < nodes.rows(); ++r) {
    if (contains(box, families, nodes.row(r).transpose(), kFaceTolerance)) keep.push_back(r);
  }
  Eigen::MatrixXd out(static_cast<Eigen::Index>(keep.size()), nodes.cols());
  for (std::size_t r = 0; r < keep.size(); ++r) {
    out.row(static_cast<Eigen::Index>(r)) = nodes.row(keep[r]);
  }
  return out;
}

Eigen::MatrixXd stack(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd s(a.rows() + b.rows(), std::max(a.cols(), b.cols()));
  if (a.rows() > 0) s.topRows(a.rows()) = a;
  if (b.rows() > 0) s.bottomRows(b.rows()) = b;
  return s;
}

// Runs the model on new nodes; an empty optional and a message on any failure.
std::optional<Eigen::MatrixXd> run(const GermBatchModel& model, const Eigen::MatrixXd& points,
                                   Eigen::Index outputs, std::string& message) {
  Eigen::MatrixXd y;
  try {
    y = model(points);
  } catch (const std::exception& e) {
    message = std::string("model failed: ") + e.what();
    return std::nullopt;
  }
  if (y.rows() != points.rows() || y.cols() == 0 || (outputs > 0 && y.cols() != outputs)) {
    message = "model returned " + std::to_string(y.rows()) + " x " + std::to_string(y.cols()) +
              ": expected " + std::to_string(points.rows()) + " rows and " +
              (outputs > 0 ? std::to_string(outputs) : std::string(">= 1")) + " columns";
    return std::nullopt;
  }
  if (!y.allFinite()) {
    message = "model returned a non-finite value";
    return std::nullopt;
  }
  return y;
}

struct Cell {
  GermBox box;
  unsigned depth = 0;
  unsigned degree = 0;
};

// Corrected LOO of a degree-q least squares on the box's nodes, worst output relative to
// `scale`; infinite when it cannot be fitted (too few nodes, rank, leverage 1).
double loo_score(const std::vector<OrthonormalFamily>& families, const GermBox& box,
                 const Eigen::MatrixXd& nodes, const Eigen::MatrixXd& values,
                 const Eigen::VectorXd& scale, unsigned q, const LeastSquaresOptions& least_squares) {
  std::vector<Eigen::Index> rows;
  for (Eigen::Index r = 0; r < nodes.rows(); ++r) {
    if (contains(box, families, nodes.row(r).transpose(), kFaceTolerance)) rows.push_back(r);
  }
  const auto n = static_cast<Eigen::Index>(rows.size());
  const PolynomialBasis basis(families, MultiIndexSet::total_degree(families.size(), q));
  const auto P = static_cast<Eigen::Index>(basis.size());
  if (n <= P) return kInf;
  Eigen::MatrixXd local(n, nodes.cols()), y(n, values.cols());
  for (Eigen::Index r = 0; r < n; ++r) {
    local.row(r) = to_local(box, families, nodes.row(rows[static_cast<std::size_t>(r)]).transpose())
                       .transpose();
    y.row(r) = values.row(rows[static_cast<std::size_t>(r)]);
  }
  const Eigen::MatrixXd psi = basis.design_matrix(local);
  const LeastSquaresFactorization ls(psi, least_squares);
  if (!ls.ok() || (ls.leverage().array() > kMaxLeverage).any()) return kInf;
  const Eigen::MatrixXd res = y - psi * ls.solve(y);
  const double chapelle =
      static_cast<double>(n) / static_cast<double>(n - P) * (1.0 + ls.trace_inverse_gram());
  double score = 0.0;
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    const double loo =
        (res.col(j).array() / (1.0 - ls.leverage().array())).square().mean() * chapelle;
    score = std::max(score, loo / scale(j));
  }
  return score;
}

}  // namespace

// Relative indicators P_k eta_k / V_j of each element, worst output per
// element, and the fit's estimated error (the worst output's).
struct Indicators {
  std::vector<double> rel;
  std::vector<Eigen::Index> worst_output;
  double estimate = 0.0;
};

Indicators element_indicators(const PartitionFit& fit, const PartitionDesign& design,
                              std::size_t K, Eigen::Index m) {
  Indicators out{std::vector<double>(K, 0.0), std::vector<Eigen::Index>(K, 0), 0.0};
  for (Eigen::Index j = 0; j < m; ++j) {
    const double v = fit.outputs[static_cast<std::size_t>(j)].statistics.variance;
    const double e = fit.outputs[static_cast<std::size_t>(j)].error_estimate;
    out.estimate = std::isnan(e) || std::isnan(out.estimate) ? kNaN : std::max(out.estimate, e);
    for (std::size_t k = 0; k < K; ++k) {
      const double eta = fit.element_error(static_cast<Eigen::Index>(k), j);
      const double r = v > 0.0 ? design.probability(k) * eta / v : (eta > 0.0 ? kInf : 0.0);
      if (r > out.rel[k] || std::isnan(r)) {
        out.rel[k] = std::isnan(r) ? kInf : r;
        out.worst_output[k] = j;
      }
    }
  }
  return out;
}

// The nodes that top `have` up to `target` in the box (none when it has them).
Eigen::MatrixXd top_up(const GermBox& box, const std::vector<OrthonormalFamily>& families,
                       const PolynomialBasis& basis, const Eigen::MatrixXd& have,
                       std::size_t target, unsigned candidates, CandidateRule rule) {
  const auto h = static_cast<std::size_t>(have.rows());
  return select_nodes(box, families, basis, have, target > h ? target - h : 0, candidates, rule);
}

// The nodes the two children of a split have and get: each topped up to
// `target` from its candidates, the lower child first, whose new nodes on the
// cut face count for the upper one.
struct ChildNodes {
  Eigen::MatrixXd have_lo, new_lo, have_up, new_up;
};

ChildNodes child_nodes(const GermBox& lower, const GermBox& upper,
                       const std::vector<OrthonormalFamily>& families, const PolynomialBasis& basis,
                       const Eigen::MatrixXd& nodes, std::size_t target, unsigned candidates,
                       CandidateRule kind) {
  ChildNodes c;
  c.have_lo = rows_in(lower, families, nodes);
  c.new_lo = top_up(lower, families, basis, c.have_lo, target, candidates, kind);
  c.have_up = stack(rows_in(upper, families, nodes), rows_in(upper, families, c.new_lo));
  c.new_up = top_up(upper, families, basis, c.have_up, target, candidates, kind);
  return c;
}

// The result of an adaptation that stops here: its status and message, the
// elements with their indicators, and the final fit and design.
void finish_result(AdaptiveMultiElementResult& result, AdaptiveStatus status, std::string message,
                   double estimate, const std::vector<Cell>& cells, const std::vector<double>& rel,
                   const Eigen::MatrixXd& values, PartitionDesign&& design, PartitionFit&& fit) {
  result.status = status;
  if (!message.empty()) result.message = std::move(message);
  result.error_estimate = estimate;
  result.elements.clear();
  for (std::size_t k = 0; k < cells.size(); ++k) {
    ElementRecord e;
    e.germ = cells[k].box;
    e.probability = design.probability(k);
    e.nodes = design.element_nodes(k).size();
    e.degree = design.degree(k);
    e.terms = design.terms(k);
    e.depth = cells[k].depth;
    e.error = rel[k];
    result.elements.push_back(e);
  }
  result.values = values;
  result.fit = std::move(fit);
  result.design.emplace(std::move(design));
}

// Each output's variance over the nodes (1 where it is 0): the scale of its LOO.
Eigen::VectorXd output_scales(const Eigen::MatrixXd& values) {
  Eigen::VectorXd scale(values.cols());
  for (Eigen::Index j = 0; j < values.cols(); ++j) {
    const double v = (values.col(j).array() - values.col(j).mean()).square().mean();
    scale(j) = v > 0.0 ? v : 1.0;
  }
  return scale;
}

// Flies `fresh` (counted in `flights`) and adds it to the nodes and values;
// the failure's message, none on success.
std::optional<std::string> add_nodes(const GermBatchModel& model, const Eigen::MatrixXd& fresh,
                                     std::size_t& flights, Eigen::MatrixXd& nodes,
                                     Eigen::MatrixXd& values) {
  if (fresh.rows() == 0) return std::nullopt;
  flights += static_cast<std::size_t>(fresh.rows());
  std::string msg;
  std::optional<Eigen::MatrixXd> yn = run(model, fresh, values.cols(), msg);
  if (!yn) return msg;
  nodes = stack(nodes, fresh);
  values = stack(values, *yn);
  return std::nullopt;
}

// Which inputs may be cut: the options' list, or every Legendre input.
std::vector<bool> splittable_inputs(const std::vector<OrthonormalFamily>& families,
                                    const AdaptiveMultiElementOptions& options) {
  std::vector<bool> ok(families.size());
  for (std::size_t i = 0; i < families.size(); ++i) {
    ok[i] = options.splittable.empty() ? is_legendre(families[i]) : options.splittable[i];
  }
  return ok;
}

// The root element's nodes. @throws std::invalid_argument naming max_flights
// (fewer than they) or candidates_per_input (too few distinct candidates).
Eigen::MatrixXd first_element_nodes(const GermBox& box,
                                    const std::vector<OrthonormalFamily>& families,
                                    const PolynomialBasis& basis, std::size_t target,
                                    unsigned per_input, const AdaptiveMultiElementOptions& options) {
  const Eigen::MatrixXd none(0, static_cast<Eigen::Index>(families.size()));
  Eigen::MatrixXd first =
      select_nodes(box, families, basis, none, target, per_input, options.candidates);
  if (static_cast<std::size_t>(first.rows()) > options.max_flights) {
    throw std::invalid_argument("max_flights = " + std::to_string(options.max_flights) +
                                ": expected at least " + std::to_string(first.rows()) +
                                " (the first element's nodes, ceil(oversampling * terms))");
  }
  if (static_cast<std::size_t>(first.rows()) <= basis.size()) {
    throw std::invalid_argument("candidates_per_input = " + std::to_string(per_input) +
                                ": the candidate grid has too few distinct points for " +
                                std::to_string(target) + " nodes");
  }
  return first;
}

// What adapt_multi_element's loop looks at to choose its next refinement.
struct RefinementInputs {
  const std::vector<Cell>& cells;
  const PartitionFit& fit;
  const PartitionDesign& design;
  const std::vector<double>& rel;                 // indicators P_k eta_k / V, worst output
  const std::vector<Eigen::Index>& worst_output;  // per element
  const std::vector<bool>& split_ok;              // per input
  const AdaptiveMultiElementOptions& options;
  const std::vector<OrthonormalFamily>& families;
  const Eigen::MatrixXd& nodes;
  const Eigen::MatrixXd& values;
  const Eigen::VectorXd& scale;
  unsigned max_degree;
};

// The next refinement: the element (cells.size() if none can be refined), the
// input to split it along (d for none), and whether its degree is raised (a
// p-refinement) instead.
struct RefinementChoice {
  std::size_t element, input;
  bool raise;
};

RefinementChoice choose_refinement(const RefinementInputs& in) {
  // Plain references, not a structured binding: clang 14 does not let lambdas capture those.
  const auto& cells = in.cells;
  const auto& fit = in.fit;
  const auto& design = in.design;
  const auto& rel = in.rel;
  const auto& worst_output = in.worst_output;
  const auto& split_ok = in.split_ok;
  const auto& options = in.options;
  const auto& families = in.families;
  const auto& nodes = in.nodes;
  const auto& values = in.values;
  const auto& scale = in.scale;
  const unsigned max_degree = in.max_degree;
  const std::size_t K = cells.size(), d = families.size();
  // The worst element that can still be split, and the input carrying its error:
  // the highest-degree variance (degrees >= degree - 1) shared among the inputs
  // in proportion to their part of each term's degree.
  std::vector<std::size_t> order(K);
  for (std::size_t k = 0; k < K; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return rel[a] > rel[b]; });
  std::size_t chosen = K, input = d;
  bool raise = false;
  for (std::size_t k : order) {
    const ChaosExpansion& local_fit =
        fit.expansions[static_cast<std::size_t>(worst_output[k])].elements()[k];
    const auto& coef = local_fit.coefficients();
    const auto& idx = local_fit.basis().indices();
    const unsigned top = design.degree(k);
    // Variance of degree >= from attributed to input i.
    auto carried = [&](std::size_t i, unsigned from) {
      double t = 0.0;
      for (std::size_t j = 0; j < idx.size(); ++j) {
        const unsigned tot = total(idx[j]);
        if (tot >= from && tot > 0 && idx[j][i] > 0) {
          const double c = coef(static_cast<Eigen::Index>(j));
          t += c * c * idx[j][i] / tot;
        }
      }
      return t;
    };
    // The highest degree first; one degree lower when it is empty (e.g. by symmetry).
    for (unsigned from : {std::max(top, 1u), std::max(top, 2u) - 1}) {
      double best = -1.0, best_width = 0.0;
      input = d;
      for (std::size_t i = 0; i < d; ++i) {
        const auto ii = static_cast<Eigen::Index>(i);
        const double width = cells[k].box.upper(ii) - cells[k].box.lower(ii);
        if (!split_ok[i] || width / 2.0 < options.min_width * (1.0 - 1e-12)) continue;
        const double t = carried(i, from);
        if (t > best || (t == best && width > best_width)) {
          best = t;
          best_width = width;
          input = i;
        }
      }
      if (input == d || best > 0.0) break;
    }
    // p or h: raise the degree when the last two degrees cut the LOO by the factor
    // p_gain on the element's own nodes (smooth there; two, not one, so that a model
    // even or odd in an input does not look unconverged), or when it cannot be split.
    if (top < max_degree && top >= 1) {
      const double now = loo_score(families, cells[k].box, nodes, values, scale, top,
                                   options.element.least_squares);
      const double before = loo_score(families, cells[k].box, nodes, values, scale,
                                      top >= 2 ? top - 2 : 0, options.element.least_squares);
      raise = input == d || now <= options.p_gain * before;
    }
    if (input < d || raise) {
      chosen = k;
      break;
    }
  }
  return {chosen, input, raise};
}

AdaptiveMultiElementResult adapt_multi_element(const std::vector<OrthonormalFamily>& families,
                                               const GermBatchModel& model,
                                               const AdaptiveMultiElementOptions& options) {
  options.validate(families);
  const std::size_t d = families.size();
  const std::vector<bool> split_ok = splittable_inputs(families, options);
  const unsigned max_degree = std::max(options.degree, options.max_degree);
  std::vector<PolynomialBasis> bases;  // by degree
  for (unsigned q = 0; q <= max_degree; ++q) {
    bases.emplace_back(families, MultiIndexSet::total_degree(d, q));
  }
  auto nodes_for = [&](unsigned q) {
    const auto t = static_cast<std::size_t>(
        std::ceil(options.oversampling * static_cast<double>(bases[q].size())));
    return std::max(t, bases[q].size() + 1);
  };
  const PolynomialBasis& basis = bases[options.degree];
  const std::size_t per_target = nodes_for(options.degree);
  const unsigned per_input = candidates_per_input(options, d, options.degree);

  AdaptiveMultiElementResult result;
  std::vector<Cell> cells{{full_box(families), 0, options.degree}};
  Eigen::MatrixXd nodes(0, static_cast<Eigen::Index>(d));
  const Eigen::MatrixXd first =
      first_element_nodes(cells[0].box, families, basis, per_target, per_input, options);
  result.flights = static_cast<std::size_t>(first.rows());
  std::optional<Eigen::MatrixXd> y = run(model, first, 0, result.message);
  if (!y) {
    result.status = AdaptiveStatus::kModelFailed;
    return result;
  }
  nodes = first;
  Eigen::MatrixXd values = *y;
  RefinementStep pending;  // the split that produced the current partition

  for (;;) {
    const Eigen::VectorXd scale = output_scales(values);
    std::vector<GermBox> boxes;
    std::vector<unsigned> degrees;
    for (const auto& c : cells) {
      boxes.push_back(c.box);
      degrees.push_back(c.degree);
    }
    PartitionDesign design(families, boxes, nodes, degrees, options.element);
    PartitionFit fit = design.fit(values);
    const std::size_t K = cells.size();
    const Eigen::Index m = values.cols();
    const Indicators ind = element_indicators(fit, design, K, m);
    const std::vector<double>& rel = ind.rel;
    const std::vector<Eigen::Index>& worst_output = ind.worst_output;
    const double estimate = ind.estimate;
    pending.elements = K;
    pending.flights = result.flights;
    pending.error_estimate = estimate;
    result.history.push_back(pending);

    auto finish = [&](AdaptiveStatus status, std::string message) {
      finish_result(result, status, std::move(message), estimate, cells, rel, values,
                    std::move(design), std::move(fit));
    };

    if (estimate <= options.tolerance) {
      finish(AdaptiveStatus::kToleranceMet, "error estimate " + uq::format_number(estimate) + " <= tolerance " +
                                                uq::format_number(options.tolerance));
      break;
    }
    if (K >= options.max_elements) {
      finish(AdaptiveStatus::kMaxElements,
             "max_elements = " + std::to_string(options.max_elements) + " reached");
      break;
    }
    const RefinementChoice next = choose_refinement(
        {cells, fit, design, rel, worst_output, split_ok, options, families, nodes, values, scale,
         max_degree});
    const std::size_t chosen = next.element, input = next.input;
    const bool raise = next.raise;  // p-refinement of `chosen` instead of a split
    if (chosen == K) {
      finish(AdaptiveStatus::kNoSplittableElement,
             "every element is at min_width = " + uq::format_number(options.min_width) +
                 " in every split-able input");
      break;
    }
    if (raise) {
      const unsigned q = cells[chosen].degree + 1;
      const Eigen::MatrixXd have = rows_in(cells[chosen].box, families, nodes);
      const Eigen::MatrixXd fresh =
          top_up(cells[chosen].box, families, bases[q], have, nodes_for(q),
                 candidates_per_input(options, d, q), options.candidates);
      if (result.flights + static_cast<std::size_t>(fresh.rows()) > options.max_flights) {
        finish(AdaptiveStatus::kBudgetReached,
               "the next refinement (element " + std::to_string(chosen) + ", degree " +
                   std::to_string(q) + ") needs " + std::to_string(fresh.rows()) + " flights, " +
                   std::to_string(options.max_flights - result.flights) +
                   " remain of max_flights = " + std::to_string(options.max_flights));
        break;
      }
      if (have.rows() + fresh.rows() <= static_cast<Eigen::Index>(bases[q].size())) {
        finish(AdaptiveStatus::kNoSplittableElement,
               "the candidate grid has too few points for degree " + std::to_string(q));
        break;
      }
      if (const auto failure = add_nodes(model, fresh, result.flights, nodes, values)) {
        finish(AdaptiveStatus::kModelFailed,
               *failure + " (the partition before this refinement is kept)");
        break;
      }
      cells[chosen].degree = q;
      pending = RefinementStep{0, 0, 0.0, chosen, d, kNaN, true};  // counts set at the next fit
      continue;
    }
    const auto ii = static_cast<Eigen::Index>(input);
    const GermBox& parent = cells[chosen].box;
    const unsigned q = cells[chosen].degree;
    const double cut = (parent.lower(ii) + parent.upper(ii)) / 2.0;
    Cell lower{parent, cells[chosen].depth + 1, q}, upper{parent, cells[chosen].depth + 1, q};
    lower.box.upper(ii) = cut;
    upper.box.lower(ii) = cut;
    const ChildNodes cn = child_nodes(lower.box, upper.box, families, bases[q], nodes,
                                      nodes_for(q), candidates_per_input(options, d, q),
                                      options.candidates);
    const Eigen::MatrixXd& have_lo = cn.have_lo;
    const Eigen::MatrixXd& new_lo = cn.new_lo;
    const Eigen::MatrixXd& have_up = cn.have_up;
    const Eigen::MatrixXd& new_up = cn.new_up;
    const Eigen::MatrixXd fresh = stack(new_lo, new_up);
    if (result.flights + static_cast<std::size_t>(fresh.rows()) > options.max_flights) {
      finish(AdaptiveStatus::kBudgetReached,
             "the next split (element " + std::to_string(chosen) + ", input " +
                 std::to_string(input) + ") needs " + std::to_string(fresh.rows()) +
                 " flights, " + std::to_string(options.max_flights - result.flights) +
                 " remain of max_flights = " + std::to_string(options.max_flights));
      break;
    }
    if (have_lo.rows() + new_lo.rows() <= static_cast<Eigen::Index>(bases[q].size()) ||
        have_up.rows() + new_up.rows() <= static_cast<Eigen::Index>(bases[q].size())) {
      finish(AdaptiveStatus::kNoSplittableElement,
             "the candidate grid of a child has too few points for its nodes");
      break;
    }
    if (const auto failure = add_nodes(model, fresh, result.flights, nodes, values)) {
      finish(AdaptiveStatus::kModelFailed, *failure + " (the partition before this split is kept)");
      break;
    }
    cells[chosen] = lower;
    cells.insert(cells.begin() + static_cast<std::ptrdiff_t>(chosen) + 1, upper);
    pending = RefinementStep{0, 0, 0.0, chosen, input, cut, false};
  }
  return result;
}

AdaptiveMultiElementResult adapt_multi_element(const uq::Model& model,
                                               const uq::JointDistribution& inputs,
                                               const AdaptiveMultiElementOptions& options,
                                               const uq::BatchOptions& batch) {
  std::vector<OrthonormalFamily> families;
  for (std::size_t i = 0; i < inputs.dimension(); ++i) {
    families.push_back(OrthonormalFamily::from_germ(inputs.marginal(i).germ()));
  }
  const GermBatchModel germ_model = [&](const Eigen::MatrixXd& z) {
    Eigen::MatrixXd x(z.rows(), z.cols());
    for (Eigen::Index r = 0; r < z.rows(); ++r) {
      x.row(r) = inputs.from_germ(z.row(r).transpose()).transpose();
    }
    const uq::BatchResult b = uq::evaluate_batch(model, x, batch);
    if (!b.ok()) {
      const auto& f = b.failures.front();
      throw std::runtime_error("run " + std::to_string(f.index) + " of " +
                               std::to_string(z.rows()) + ": " + f.message);
    }
    return b.outputs;
  };
  AdaptiveMultiElementResult r = adapt_multi_element(families, germ_model, options);
  for (auto& e : r.elements) {
    const auto d = static_cast<Eigen::Index>(inputs.dimension());
    e.physical_lower.resize(d);
    e.physical_upper.resize(d);
    for (Eigen::Index i = 0; i < d; ++i) {
      const auto& m = inputs.marginal(static_cast<std::size_t>(i));
      e.physical_lower(i) = std::isfinite(e.germ.lower(i)) ? m.from_germ(e.germ.lower(i)) : m.lower();
      e.physical_upper(i) = std::isfinite(e.germ.upper(i)) ? m.from_germ(e.germ.upper(i)) : m.upper();
    }
  }
  return r;
}

}  // namespace gsashape::surrogate
