#include "surrogate/polynomials.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "uq/format.hpp"

namespace gsashape::surrogate {
namespace {

void check_exponent(const char* name, double v) {
  if (!std::isfinite(v) || v <= -1.0) {
    throw std::invalid_argument(std::string(name) + " = " + std::to_string(v) +
                                ": expected a finite number > -1");
  }
}

}  // namespace

OrthonormalFamily OrthonormalFamily::legendre() { return {Kind::kLegendre, 0.0, 0.0}; }
OrthonormalFamily OrthonormalFamily::hermite() { return {Kind::kHermite, 0.0, 0.0}; }

OrthonormalFamily OrthonormalFamily::laguerre(double alpha) {
  check_exponent("alpha", alpha);
  return {Kind::kLaguerre, alpha, 0.0};
}

OrthonormalFamily OrthonormalFamily::jacobi(double alpha, double beta) {
  check_exponent("alpha", alpha);
  check_exponent("beta", beta);
  return {Kind::kJacobi, alpha, beta};
}

OrthonormalFamily OrthonormalFamily::from_germ(const uq::Germ& germ) {
  switch (germ.family) {
    case uq::GermFamily::kLegendre:
      return legendre();
    case uq::GermFamily::kHermite:
      return hermite();
    case uq::GermFamily::kLaguerre:
      return laguerre(germ.alpha);
    case uq::GermFamily::kJacobi:
      return jacobi(germ.alpha, germ.beta);
  }
  throw std::invalid_argument("germ: unknown family");
}

OrthonormalFamily OrthonormalFamily::tabulated(std::vector<double> a, std::vector<double> b) {
  if (a.empty() || a.size() != b.size()) {
    throw std::invalid_argument("a: size " + std::to_string(a.size()) +
                                ": expected the size of b (" + std::to_string(b.size()) +
                                ") and > 0");
  }
  for (std::size_t n = 0; n < a.size(); ++n) {
    if (!std::isfinite(a[n])) {
      throw std::invalid_argument("a[" + std::to_string(n) + "]: expected a finite number");
    }
    if (n > 0 && !(std::isfinite(b[n]) && b[n] > 0.0)) {
      throw std::invalid_argument("b[" + std::to_string(n) + "] = " + std::to_string(b[n]) +
                                  ": expected a finite number > 0");
    }
  }
  b[0] = 1.0;
  OrthonormalFamily f{Kind::kTabulated, 0.0, 0.0};
  f.a_ = std::move(a);
  f.b_ = std::move(b);
  return f;
}

OrthonormalFamily OrthonormalFamily::stieltjes(const Eigen::Ref<const Eigen::VectorXd>& nodes,
                                               const Eigen::Ref<const Eigen::VectorXd>& weights,
                                               unsigned max_degree) {
  const Eigen::Index m = nodes.size();
  if (weights.size() != m || m == 0) {
    throw std::invalid_argument("weights: size " + std::to_string(weights.size()) +
                                ": expected the number of nodes (" + std::to_string(m) + ") > 0");
  }
  for (Eigen::Index k = 0; k < m; ++k) {
    if (!std::isfinite(nodes[k]) || !std::isfinite(weights[k]) || weights[k] < 0.0) {
      throw std::invalid_argument("weights[" + std::to_string(k) +
                                  "]: expected finite nodes and weights >= 0");
    }
  }
  const double mass = weights.sum();
  if (!(mass > 0.0)) throw std::invalid_argument("weights: expected a positive total mass");
  std::vector<double> support(nodes.data(), nodes.data() + m);
  std::sort(support.begin(), support.end());
  const auto distinct =
      static_cast<unsigned>(std::unique(support.begin(), support.end()) - support.begin());
  if (max_degree >= distinct) {
    throw std::invalid_argument("max_degree = " + std::to_string(max_degree) +
                                ": expected < the number of distinct nodes (" +
                                std::to_string(distinct) + ")");
  }
  const Eigen::VectorXd w = weights / mass;
  // Orthonormal vectors p_n(x_k): a_n = <x p_n, p_n>, sqrt(b_{n+1}) = ||(x - a_n) p_n - sqrt(b_n)
  // p_{n-1}||. A second Gram-Schmidt pass against the two previous vectors keeps them orthogonal in
  // floating point for high degrees (as in Gautschi's ORTHPOL).
  std::vector<double> a(max_degree + 1), b(max_degree + 1);
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(m), cur = Eigen::VectorXd::Ones(m);
  b[0] = 1.0;
  for (unsigned n = 0; n <= max_degree; ++n) {
    a[n] = (w.array() * nodes.array() * cur.array().square()).sum();
    if (n == max_degree) break;
    Eigen::VectorXd next = ((nodes.array() - a[n]) * cur.array()).matrix() - std::sqrt(b[n]) * prev;
    for (const Eigen::VectorXd* q : {&cur, &prev}) {
      const double proj = (w.array() * next.array() * q->array()).sum();
      next -= proj * *q;
    }
    const double bn = (w.array() * next.array().square()).sum();
    b[n + 1] = bn;
    prev = cur;
    cur = next / std::sqrt(bn);
  }
  return tabulated(std::move(a), std::move(b));
}

unsigned OrthonormalFamily::max_degree() const {
  if (kind_ == Kind::kTabulated) return static_cast<unsigned>(a_.size() - 1);
  return std::numeric_limits<unsigned>::max() - 1;
}

double OrthonormalFamily::a(unsigned n) const {
  switch (kind_) {
    case Kind::kLegendre:
    case Kind::kHermite:
      return 0.0;
    case Kind::kLaguerre:
      return 2.0 * n + alpha_ + 1.0;
    case Kind::kJacobi: {
      const double s = alpha_ + beta_;
      if (n == 0) return (beta_ - alpha_) / (s + 2.0);
      const double t = 2.0 * n + s;
      return (beta_ * beta_ - alpha_ * alpha_) / (t * (t + 2.0));
    }
    case Kind::kTabulated:
      if (n >= a_.size()) {
        throw std::invalid_argument("degree = " + std::to_string(n) + ": expected <= " +
                                    std::to_string(a_.size() - 1) + " for this tabulated family");
      }
      return a_[n];
  }
  return 0.0;
}

double OrthonormalFamily::b(unsigned n) const {
  if (n == 0) return 1.0;
  const double dn = n;
  switch (kind_) {
    case Kind::kLegendre:
      return dn * dn / (4.0 * dn * dn - 1.0);
    case Kind::kHermite:
      return dn;
    case Kind::kLaguerre:
      return dn * (dn + alpha_);
    case Kind::kJacobi: {
      const double s = alpha_ + beta_;
      const double t = 2.0 * dn + s;
      // n = 1 written with the factor (n + alpha + beta) cancelled, which is 0/0 at alpha + beta =
      // -1.
      if (n == 1) return 4.0 * (1.0 + alpha_) * (1.0 + beta_) / ((2.0 + s) * (2.0 + s) * (3.0 + s));
      return 4.0 * dn * (dn + alpha_) * (dn + beta_) * (dn + s) / (t * t * (t + 1.0) * (t - 1.0));
    }
    case Kind::kTabulated:
      if (n >= b_.size()) {
        throw std::invalid_argument("degree = " + std::to_string(n) + ": expected <= " +
                                    std::to_string(b_.size() - 1) + " for this tabulated family");
      }
      return b_[n];
  }
  return 1.0;
}

void OrthonormalFamily::evaluate(double x, unsigned degree, std::span<double> out) const {
  if (degree > max_degree()) {
    throw std::invalid_argument("degree = " + std::to_string(degree) +
                                ": expected <= " + std::to_string(max_degree()));
  }
  out[0] = 1.0;
  if (degree == 0) return;
  double sb_prev = 0.0;  // sqrt(b_n)
  for (unsigned n = 0; n < degree; ++n) {
    const double sb_next = std::sqrt(b(n + 1));
    const double pm1 = n > 0 ? out[n - 1] : 0.0;
    out[n + 1] = ((x - a(n)) * out[n] - sb_prev * pm1) / sb_next;
    sb_prev = sb_next;
  }
}

Eigen::VectorXd OrthonormalFamily::evaluate(double x, unsigned degree) const {
  Eigen::VectorXd v(degree + 1);
  evaluate(x, degree, std::span<double>(v.data(), v.size()));
  return v;
}

void OrthonormalFamily::evaluate_with_derivative(double x, unsigned degree, std::span<double> value,
                                                 std::span<double> derivative) const {
  evaluate(x, degree, value);
  derivative[0] = 0.0;
  double sb_prev = 0.0;
  for (unsigned n = 0; n < degree; ++n) {
    const double sb_next = std::sqrt(b(n + 1));
    const double dm1 = n > 0 ? derivative[n - 1] : 0.0;
    derivative[n + 1] = (value[n] + (x - a(n)) * derivative[n] - sb_prev * dm1) / sb_next;
    sb_prev = sb_next;
  }
}

double OrthonormalFamily::monic_norm_squared(unsigned n) const {
  double p = 1.0;
  for (unsigned k = 1; k <= n; ++k) p *= b(k);
  return p;
}

double OrthonormalFamily::leading_coefficient(unsigned n) const {
  // Product of 1/sqrt(b_k) accumulated in logs: b_k grows like k for Hermite, so
  // the direct product overflows beyond n ~ 170.
  double log_c = 0.0;
  for (unsigned k = 1; k <= n; ++k) log_c -= 0.5 * std::log(b(k));
  return std::exp(log_c);
}

Rule1D OrthonormalFamily::gauss(unsigned n) const {
  if (n == 0 || (kind_ == Kind::kTabulated && n > a_.size())) {
    throw std::invalid_argument("points = " + std::to_string(n) + ": expected 1 .. " +
                                std::to_string(kind_ == Kind::kTabulated ? a_.size() : 100000));
  }
  Eigen::MatrixXd jacobi = Eigen::MatrixXd::Zero(n, n);
  for (unsigned k = 0; k < n; ++k) {
    jacobi(k, k) = a(k);
    if (k + 1 < n) jacobi(k, k + 1) = jacobi(k + 1, k) = std::sqrt(b(k + 1));
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jacobi, Eigen::EigenvaluesOnly);
  Rule1D rule;
  rule.nodes = eig.eigenvalues();
  rule.weights.resize(n);
  // Golub-Welsch weights b_0 v_0^2 are accurate only in absolute terms, so the
  // tiny weights far in a Hermite or Laguerre tail come out as rounding noise
  // (then p_25^2 w is garbage). Instead: polish each eigenvalue by Newton on
  // p_n, and take the Christoffel weight w = 1 / sum_{j<n} p_j(x)^2, which is
  // accurate relative to itself.
  std::vector<double> v(n + 1), d(n + 1);
  for (unsigned k = 0; k < n; ++k) {
    double x = rule.nodes[k];
    for (int it = 0; it < 2; ++it) {
      evaluate_with_derivative(x, n, v, d);
      if (d[n] != 0.0 && std::isfinite(v[n] / d[n])) x -= v[n] / d[n];
    }
    evaluate(x, n - 1, std::span<double>(v.data(), n));
    double s = 0.0;
    for (unsigned j = 0; j < n; ++j) s += v[j] * v[j];
    rule.nodes[k] = x;
    rule.weights[k] = 1.0 / s;
  }
  return rule;
}

std::string OrthonormalFamily::describe() const {
  const auto num = uq::format_number;
  switch (kind_) {
    case Kind::kLegendre:
      return "legendre";
    case Kind::kHermite:
      return "hermite";
    case Kind::kLaguerre:
      return "laguerre(" + num(alpha_) + ")";
    case Kind::kJacobi:
      return "jacobi(" + num(alpha_) + "," + num(beta_) + ")";
    case Kind::kTabulated:
      return "tabulated(" + std::to_string(a_.size()) + ")";
  }
  return "";
}

std::vector<OrthonormalFamily> families_of(const uq::JointDistribution& inputs) {
  std::vector<OrthonormalFamily> f;
  for (std::size_t i = 0; i < inputs.dimension(); ++i) {
    f.push_back(OrthonormalFamily::from_germ(inputs.marginal(i).germ()));
  }
  return f;
}

}  // namespace gsashape::surrogate
