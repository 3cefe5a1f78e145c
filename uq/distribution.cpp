#include "uq/distribution.hpp"

#include "uq/format.hpp"

#include <algorithm>
#include <array>
#include <boost/math/distributions/beta.hpp>
#include <boost/math/distributions/gamma.hpp>
#include <boost/math/distributions/lognormal.hpp>
#include <boost/math/distributions/normal.hpp>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string_view>

namespace gsashape::uq {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void bad(std::string_view field, double value, std::string_view expected) {
  throw std::invalid_argument(std::string(field) + " = " + format_number(value) + ": expected " +
                              std::string(expected));
}

void require_finite(std::string_view field, double v) {
  if (!std::isfinite(v)) bad(field, v, "a finite number");
}
void require_positive(std::string_view field, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) bad(field, v, "a finite number > 0");
}
void require_interval(double lo, double hi) {
  require_finite("lo", lo);
  require_finite("hi", hi);
  if (!(lo < hi)) bad("hi", hi, "a number > lo = " + format_number(lo));
}

// Standard normal cdf that accepts +-inf.
double phi(double t) {
  if (t == -kInf) return 0.0;
  if (t == kInf) return 1.0;
  return boost::math::cdf(boost::math::normal_distribution<>(), t);
}
double phi_density(double t) {
  if (std::isinf(t)) return 0.0;
  return boost::math::pdf(boost::math::normal_distribution<>(), t);
}
double phi_inv(double p) {
  if (p <= 0.0) return -kInf;
  if (p >= 1.0) return kInf;
  return boost::math::quantile(boost::math::normal_distribution<>(), p);
}
// t * phi(t), zero at +-inf.
double t_phi(double t) { return std::isinf(t) ? 0.0 : t * phi_density(t); }

}  // namespace

Distribution::Distribution(Kind kind, std::vector<double> params)
    : kind_(kind), params_(std::move(params)) {}

Distribution Distribution::uniform(double lo, double hi) {
  require_interval(lo, hi);
  return Distribution(Kind::kUniform, {lo, hi});
}

Distribution Distribution::normal(double mu, double sigma) {
  require_finite("mu", mu);
  require_positive("sigma", sigma);
  return Distribution(Kind::kNormal, {mu, sigma});
}

Distribution Distribution::truncated_normal(double mu, double sigma, double lo, double hi) {
  require_finite("mu", mu);
  require_positive("sigma", sigma);
  if (std::isnan(lo) || lo == kInf) bad("lo", lo, "a number < +inf");
  if (std::isnan(hi) || hi == -kInf) bad("hi", hi, "a number > -inf");
  if (!(lo < hi)) bad("hi", hi, "a number > lo = " + format_number(lo));
  Distribution d(Kind::kTruncatedNormal, {mu, sigma, lo, hi});
  const double a = (lo - mu) / sigma, b = (hi - mu) / sigma;
  d.mirrored_ = a > 0.0;
  d.phi_lo_ = d.mirrored_ ? phi(-b) : phi(a);
  d.phi_hi_ = d.mirrored_ ? phi(-a) : phi(b);
  if (!(d.phi_hi_ - d.phi_lo_ > 1e-300)) {
    bad("lo", lo, "an interval [lo, hi] with non-negligible probability under the normal");
  }
  return d;
}

Distribution Distribution::lognormal(double mu, double sigma) {
  require_finite("mu", mu);
  require_positive("sigma", sigma);
  return Distribution(Kind::kLognormal, {mu, sigma});
}

Distribution Distribution::beta(double a, double b, double lo, double hi) {
  require_positive("a", a);
  require_positive("b", b);
  require_interval(lo, hi);
  return Distribution(Kind::kBeta, {a, b, lo, hi});
}

Distribution Distribution::gamma(double shape, double scale) {
  require_positive("shape", shape);
  require_positive("scale", scale);
  return Distribution(Kind::kGamma, {shape, scale});
}

double Distribution::lower() const {
  switch (kind_) {
    case Kind::kUniform:
      return params_[0];
    case Kind::kNormal:
      return -kInf;
    case Kind::kTruncatedNormal:
      return params_[2];
    case Kind::kLognormal:
      return 0.0;
    case Kind::kBeta:
      return params_[2];
    case Kind::kGamma:
      return 0.0;
  }
  return 0.0;
}

double Distribution::upper() const {
  switch (kind_) {
    case Kind::kUniform:
      return params_[1];
    case Kind::kNormal:
      return kInf;
    case Kind::kTruncatedNormal:
      return params_[3];
    case Kind::kLognormal:
      return kInf;
    case Kind::kBeta:
      return params_[3];
    case Kind::kGamma:
      return kInf;
  }
  return 0.0;
}

double Distribution::pdf(double x) const {
  if (std::isnan(x)) return x;
  if (x < lower() || x > upper()) return 0.0;
  const auto& p = params_;
  switch (kind_) {
    case Kind::kUniform:
      return 1.0 / (p[1] - p[0]);
    case Kind::kNormal:
      return std::isinf(x) ? 0.0 : phi_density((x - p[0]) / p[1]) / p[1];
    case Kind::kTruncatedNormal:
      return std::isinf(x) ? 0.0 : phi_density((x - p[0]) / p[1]) / (p[1] * (phi_hi_ - phi_lo_));
    case Kind::kLognormal:
      if (x <= 0.0 || std::isinf(x)) return 0.0;
      return boost::math::pdf(boost::math::lognormal_distribution<>(p[0], p[1]), x);
    case Kind::kBeta: {
      const double w = p[3] - p[2];
      const double t = std::clamp((x - p[2]) / w, 0.0, 1.0);
      // Boost returns +inf (or throws) at an end where the density is unbounded.
      if ((t == 0.0 && p[0] < 1.0) || (t == 1.0 && p[1] < 1.0)) return kInf;
      return boost::math::pdf(boost::math::beta_distribution<>(p[0], p[1]), t) / w;
    }
    case Kind::kGamma:
      if (std::isinf(x)) return 0.0;
      if (x == 0.0 && p[0] < 1.0) return kInf;
      return boost::math::pdf(boost::math::gamma_distribution<>(p[0], p[1]), x);
  }
  return 0.0;
}

double Distribution::cdf(double x) const {
  if (std::isnan(x)) return x;
  if (x <= lower()) return 0.0;
  if (x >= upper()) return 1.0;
  const auto& p = params_;
  switch (kind_) {
    case Kind::kUniform:
      return (x - p[0]) / (p[1] - p[0]);
    case Kind::kNormal:
      return phi((x - p[0]) / p[1]);
    case Kind::kTruncatedNormal: {
      const double t = (x - p[0]) / p[1];
      const double z = phi_hi_ - phi_lo_;
      const double f = mirrored_ ? (phi_hi_ - phi(-t)) / z : (phi(t) - phi_lo_) / z;
      return std::clamp(f, 0.0, 1.0);
    }
    case Kind::kLognormal:
      return boost::math::cdf(boost::math::lognormal_distribution<>(p[0], p[1]), x);
    case Kind::kBeta:
      return boost::math::cdf(boost::math::beta_distribution<>(p[0], p[1]),
                              std::clamp((x - p[2]) / (p[3] - p[2]), 0.0, 1.0));
    case Kind::kGamma:
      return boost::math::cdf(boost::math::gamma_distribution<>(p[0], p[1]), x);
  }
  return 0.0;
}

double Distribution::quantile(double prob) const {
  if (!(prob >= 0.0 && prob <= 1.0)) bad("p", prob, "a probability in [0, 1]");
  if (prob == 0.0) return lower();
  if (prob == 1.0) return upper();
  const auto& p = params_;
  switch (kind_) {
    case Kind::kUniform:
      return p[0] + prob * (p[1] - p[0]);
    case Kind::kNormal:
      return p[0] + p[1] * phi_inv(prob);
    case Kind::kTruncatedNormal: {
      const double z = phi_hi_ - phi_lo_;
      const double t = mirrored_ ? -phi_inv(phi_hi_ - prob * z) : phi_inv(phi_lo_ + prob * z);
      return std::clamp(p[0] + p[1] * t, p[2], p[3]);
    }
    case Kind::kLognormal:
      return boost::math::quantile(boost::math::lognormal_distribution<>(p[0], p[1]), prob);
    case Kind::kBeta:
      return p[2] + (p[3] - p[2]) *
                        boost::math::quantile(boost::math::beta_distribution<>(p[0], p[1]), prob);
    case Kind::kGamma:
      return boost::math::quantile(boost::math::gamma_distribution<>(p[0], p[1]), prob);
  }
  return 0.0;
}

double Distribution::mean() const {
  const auto& p = params_;
  switch (kind_) {
    case Kind::kUniform:
      return 0.5 * (p[0] + p[1]);
    case Kind::kNormal:
      return p[0];
    case Kind::kTruncatedNormal: {
      const double a = (p[2] - p[0]) / p[1], b = (p[3] - p[0]) / p[1];
      return p[0] + p[1] * (phi_density(a) - phi_density(b)) / (phi_hi_ - phi_lo_);
    }
    case Kind::kLognormal:
      return std::exp(p[0] + 0.5 * p[1] * p[1]);
    case Kind::kBeta:
      return p[2] + (p[3] - p[2]) * p[0] / (p[0] + p[1]);
    case Kind::kGamma:
      return p[0] * p[1];
  }
  return 0.0;
}

double Distribution::stddev() const {
  const auto& p = params_;
  switch (kind_) {
    case Kind::kUniform:
      return (p[1] - p[0]) / std::sqrt(12.0);
    case Kind::kNormal:
      return p[1];
    case Kind::kTruncatedNormal: {
      const double a = (p[2] - p[0]) / p[1], b = (p[3] - p[0]) / p[1];
      const double z = phi_hi_ - phi_lo_;
      const double m = (phi_density(a) - phi_density(b)) / z;
      const double v = 1.0 + (t_phi(a) - t_phi(b)) / z - m * m;
      return p[1] * std::sqrt(std::max(v, 0.0));
    }
    case Kind::kLognormal: {
      const double s2 = p[1] * p[1];
      return std::sqrt(std::expm1(s2)) * std::exp(p[0] + 0.5 * s2);
    }
    case Kind::kBeta: {
      const double s = p[0] + p[1];
      return (p[3] - p[2]) * std::sqrt(p[0] * p[1] / (s * s * (s + 1.0)));
    }
    case Kind::kGamma:
      return std::sqrt(p[0]) * p[1];
  }
  return 0.0;
}

std::string Distribution::describe() const {
  std::string s;
  switch (kind_) {
    case Kind::kUniform:
      s = "uniform";
      break;
    case Kind::kNormal:
      s = "normal";
      break;
    case Kind::kTruncatedNormal:
      s = "truncnormal";
      break;
    case Kind::kLognormal:
      s = "lognormal";
      break;
    case Kind::kBeta:
      s = "beta";
      break;
    case Kind::kGamma:
      s = "gamma";
      break;
  }
  for (double v : params_) {
    s += ':';
    s += format_number(v);
  }
  return s;
}

Germ Distribution::germ() const {
  switch (kind_) {
    case Kind::kUniform:
      return {GermFamily::kLegendre};
    case Kind::kNormal:
      return {GermFamily::kHermite};
    case Kind::kTruncatedNormal:
      return {GermFamily::kLegendre};
    case Kind::kLognormal:
      return {GermFamily::kHermite};
    // Beta(a, b) density (1+z)^(a-1) (1-z)^(b-1) on [-1, 1].
    case Kind::kBeta:
      return {GermFamily::kJacobi, params_[1] - 1.0, params_[0] - 1.0};
    case Kind::kGamma:
      return {GermFamily::kLaguerre, params_[0] - 1.0};
  }
  return {};
}

double Distribution::to_germ(double x) const {
  const auto& p = params_;
  switch (kind_) {
    case Kind::kUniform:
      return 2.0 * (x - p[0]) / (p[1] - p[0]) - 1.0;
    case Kind::kNormal:
      return (x - p[0]) / p[1];
    case Kind::kTruncatedNormal:
      return 2.0 * cdf(x) - 1.0;
    case Kind::kLognormal:
      return (std::log(x) - p[0]) / p[1];
    case Kind::kBeta:
      return 2.0 * (x - p[2]) / (p[3] - p[2]) - 1.0;
    case Kind::kGamma:
      return x / p[1];
  }
  return 0.0;
}

double Distribution::from_germ(double z) const {
  const auto& p = params_;
  switch (kind_) {
    case Kind::kUniform:
      return p[0] + 0.5 * (z + 1.0) * (p[1] - p[0]);
    case Kind::kNormal:
      return p[0] + p[1] * z;
    case Kind::kTruncatedNormal:
      return quantile(std::clamp(0.5 * (z + 1.0), 0.0, 1.0));
    case Kind::kLognormal:
      return std::exp(p[0] + p[1] * z);
    case Kind::kBeta:
      return p[2] + 0.5 * (z + 1.0) * (p[3] - p[2]);
    case Kind::kGamma:
      return z * p[1];
  }
  return 0.0;
}

Distribution germ_distribution(const Germ& germ) {
  switch (germ.family) {
    case GermFamily::kLegendre:
      return Distribution::uniform(-1.0, 1.0);
    case GermFamily::kHermite:
      return Distribution::normal(0.0, 1.0);
    case GermFamily::kLaguerre:
      if (!(germ.alpha > -1.0)) bad("alpha", germ.alpha, "a number > -1");
      return Distribution::gamma(germ.alpha + 1.0, 1.0);
    case GermFamily::kJacobi:
      if (!(germ.alpha > -1.0)) bad("alpha", germ.alpha, "a number > -1");
      if (!(germ.beta > -1.0)) bad("beta", germ.beta, "a number > -1");
      return Distribution::beta(germ.beta + 1.0, germ.alpha + 1.0, -1.0, 1.0);
  }
  return Distribution::uniform(-1.0, 1.0);
}

JointDistribution::JointDistribution(std::vector<std::string> names,
                                     std::vector<Distribution> marginals)
    : names_(std::move(names)), marginals_(std::move(marginals)) {
  if (names_.empty()) throw std::invalid_argument("names = []: expected at least one input");
  if (names_.size() != marginals_.size()) {
    throw std::invalid_argument("names: expected one name per marginal, got " +
                                std::to_string(names_.size()) + " names and " +
                                std::to_string(marginals_.size()) + " marginals");
  }
  std::set<std::string> seen;
  for (const auto& n : names_) {
    if (n.empty()) throw std::invalid_argument("names = \"\": expected a non-empty name");
    if (!seen.insert(n).second) {
      throw std::invalid_argument("names = \"" + n + "\": expected unique names");
    }
  }
}

std::size_t JointDistribution::index(const std::string& name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) throw std::invalid_argument("name = \"" + name + "\": expected an input");
  return static_cast<std::size_t>(it - names_.begin());
}

namespace {
void check_size(std::string_view field, Eigen::Index got, std::size_t want) {
  if (static_cast<std::size_t>(got) != want) {
    throw std::invalid_argument(std::string(field) + ": expected " + std::to_string(want) +
                                " entries, got " + std::to_string(got));
  }
}
}  // namespace

Eigen::VectorXd JointDistribution::from_unit(const Eigen::Ref<const Eigen::VectorXd>& u) const {
  check_size("u", u.size(), dimension());
  Eigen::VectorXd x(u.size());
  for (Eigen::Index i = 0; i < u.size(); ++i) x(i) = marginals_[i].quantile(u(i));
  return x;
}

Eigen::MatrixXd JointDistribution::from_unit_design(
    const Eigen::Ref<const Eigen::MatrixXd>& unit) const {
  check_size("design", unit.cols(), dimension());
  Eigen::MatrixXd x(unit.rows(), unit.cols());
  for (Eigen::Index j = 0; j < unit.cols(); ++j) {
    for (Eigen::Index i = 0; i < unit.rows(); ++i) x(i, j) = marginals_[j].quantile(unit(i, j));
  }
  return x;
}

Eigen::VectorXd JointDistribution::to_germ(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size("x", x.size(), dimension());
  Eigen::VectorXd z(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) z(i) = marginals_[i].to_germ(x(i));
  return z;
}

Eigen::VectorXd JointDistribution::from_germ(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  check_size("z", z.size(), dimension());
  Eigen::VectorXd x(z.size());
  for (Eigen::Index i = 0; i < z.size(); ++i) x(i) = marginals_[i].from_germ(z(i));
  return x;
}

namespace {
void check_columns(Eigen::Index cols, std::size_t d) {
  if (cols != static_cast<Eigen::Index>(d)) {
    throw std::invalid_argument("points: " + std::to_string(cols) + " columns, expected " +
                                std::to_string(d) + " (one per input)");
  }
}
}  // namespace

Eigen::MatrixXd JointDistribution::to_germ_rows(
    const Eigen::Ref<const Eigen::MatrixXd>& physical) const {
  check_columns(physical.cols(), dimension());
  Eigen::MatrixXd z(physical.rows(), physical.cols());
  for (Eigen::Index i = 0; i < physical.rows(); ++i) {
    for (Eigen::Index j = 0; j < physical.cols(); ++j) {
      z(i, j) = marginals_[static_cast<std::size_t>(j)].to_germ(physical(i, j));
    }
  }
  return z;
}

Eigen::MatrixXd JointDistribution::from_germ_rows(
    const Eigen::Ref<const Eigen::MatrixXd>& germ) const {
  check_columns(germ.cols(), dimension());
  Eigen::MatrixXd x(germ.rows(), germ.cols());
  for (Eigen::Index i = 0; i < germ.rows(); ++i) {
    for (Eigen::Index j = 0; j < germ.cols(); ++j) {
      x(i, j) = marginals_[static_cast<std::size_t>(j)].from_germ(germ(i, j));
    }
  }
  return x;
}

}  // namespace gsashape::uq
