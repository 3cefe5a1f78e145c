#pragma once
// Input distributions of the uncertain parameters and their maps to the
// standard ("germ") space of a polynomial family. All values here are plain,
// immutable value types: safe to share between threads.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace gsashape::uq {

/// The standard ("germ") space of a polynomial family, for surrogate/.
enum class GermFamily {
  kLegendre,  ///< uniform on [-1, 1]
  kHermite,   ///< standard normal
  kLaguerre,  ///< gamma(shape alpha+1, scale 1) on [0, inf): weight x^alpha e^-x
  kJacobi     ///< beta on [-1, 1] with weight (1-z)^alpha (1+z)^beta
};

/// A germ: the family and, for Laguerre and Jacobi, its exponents.
struct Germ {
  GermFamily family = GermFamily::kLegendre;
  double alpha = 0.0, beta = 0.0;
};

/// One scalar input distribution (a value type). Densities, distribution
/// functions and quantiles come from Boost.Math.
///
/// Each distribution has a natural germ (germ()) and an exact, monotone map
/// to it (to_germ / from_germ):
///   uniform(lo, hi)          -> Legendre, z = 2 (x - lo) / (hi - lo) - 1
///   normal(mu, sigma)        -> Hermite,  z = (x - mu) / sigma
///   lognormal(mu, sigma)     -> Hermite,  z = (log x - mu) / sigma
///   beta(a, b, lo, hi)       -> Jacobi(alpha = b - 1, beta = a - 1), z = 2 (x - lo) / (hi - lo) -
///   1 gamma(k, theta)          -> Laguerre(alpha = k - 1), z = x / theta truncated normal ->
///   Legendre through the isoprobabilistic map z = 2 F(x) - 1
class Distribution {
 public:
  enum class Kind { kUniform, kNormal, kTruncatedNormal, kLognormal, kBeta, kGamma };

  /// Uniform on [lo, hi]. @throws std::invalid_argument naming "lo"/"hi" unless finite, lo < hi.
  static Distribution uniform(double lo, double hi);
  /// Normal with mean mu and standard deviation sigma.
  /// @throws std::invalid_argument naming "mu" (not finite) or "sigma" (not finite and > 0).
  static Distribution normal(double mu, double sigma);
  /// The normal(mu, sigma) conditioned on [lo, hi]; lo may be -inf, hi +inf.
  /// @throws std::invalid_argument naming "mu", "sigma", "lo" or "hi" (lo < hi required, and
  /// the interval must carry probability mass > 1e-300).
  static Distribution truncated_normal(double mu, double sigma, double lo, double hi);
  /// X = exp(Y), Y ~ normal(mu, sigma): mu and sigma are those of log X.
  /// @throws std::invalid_argument naming "mu" or "sigma".
  static Distribution lognormal(double mu, double sigma);
  /// lo + (hi - lo) B with B ~ Beta(a, b) on [0, 1] (density ~ t^(a-1) (1-t)^(b-1)).
  /// @throws std::invalid_argument naming "a", "b" (finite, > 0), "lo" or "hi".
  static Distribution beta(double a, double b, double lo, double hi);
  /// Gamma with shape k and scale theta on [0, inf) (density ~ x^(k-1) e^(-x/theta)).
  /// @throws std::invalid_argument naming "shape" or "scale" (finite, > 0).
  static Distribution gamma(double shape, double scale);

  Kind kind() const { return kind_; }
  double pdf(double x) const;
  double cdf(double x) const;
  /// The p-quantile. @throws std::invalid_argument naming "p" unless 0 <= p <= 1.
  double quantile(double p) const;
  double mean() const;
  double stddev() const;
  /// Support [lower(), upper()]; may be -inf / +inf.
  double lower() const;
  double upper() const;
  /// Round-trippable spec (shortest exact decimal numbers), e.g. "uniform:0.2:1", "beta:2:3:0:1".
  std::string describe() const;

  /// The natural germ of this distribution (see the class comment).
  Germ germ() const;
  /// Physical value -> germ coordinate.
  double to_germ(double x) const;
  /// Germ coordinate -> physical value; the inverse of to_germ.
  double from_germ(double z) const;

  /// The parameters in the order of the factory's arguments.
  const std::vector<double>& parameters() const { return params_; }

  friend bool operator==(const Distribution&, const Distribution&) = default;

 private:
  Distribution(Kind kind, std::vector<double> params);
  Kind kind_;
  std::vector<double> params_;
  // Truncated normal only: Phi at the standardised bounds, cached at
  // construction (immutable, so sharing between threads is safe).
  double phi_lo_ = 0.0, phi_hi_ = 1.0;
  // When the interval lies in the upper tail the mirror image -X is used, so
  // the tail probabilities keep full relative precision.
  bool mirrored_ = false;
};

/// The distribution of the germ itself: uniform(-1, 1), normal(0, 1),
/// gamma(alpha + 1, 1) or, for Jacobi, beta(beta + 1, alpha + 1, -1, 1).
/// @throws std::invalid_argument naming "alpha"/"beta" unless > -1.
Distribution germ_distribution(const Germ& germ);

/// Independent marginals with names. Correlation would enter as a dependence
/// model (e.g. a copula member) that from_unit applies between the unit cube
/// and the quantile maps; today the marginals are independent.
class JointDistribution {
 public:
  /// @throws std::invalid_argument naming "names" if sizes differ, a name is
  /// empty or repeated, or there are no inputs.
  JointDistribution(std::vector<std::string> names, std::vector<Distribution> marginals);

  std::size_t dimension() const { return marginals_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  /// @throws std::out_of_range for i >= dimension().
  const Distribution& marginal(std::size_t i) const { return marginals_.at(i); }
  /// Index of input `name`. @throws std::invalid_argument naming "name".
  std::size_t index(const std::string& name) const;

  /// u in (0,1)^d -> x by the marginal quantiles.
  /// @throws std::invalid_argument naming "u" on a wrong size.
  Eigen::VectorXd from_unit(const Eigen::Ref<const Eigen::VectorXd>& u) const;
  /// Maps every row of a unit-cube design (rows = samples) to physical space.
  /// @throws std::invalid_argument naming "design" on a wrong column count.
  Eigen::MatrixXd from_unit_design(const Eigen::Ref<const Eigen::MatrixXd>& unit) const;
  /// Physical point -> germ coordinates, input by input.
  Eigen::VectorXd to_germ(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Germ coordinates -> physical point.
  Eigen::VectorXd from_germ(const Eigen::Ref<const Eigen::VectorXd>& z) const;
  /// Every row of a matrix of physical points (rows = points) to germ coordinates.
  /// @throws std::invalid_argument naming "points" on a wrong column count.
  Eigen::MatrixXd to_germ_rows(const Eigen::Ref<const Eigen::MatrixXd>& physical) const;
  /// Every row of a matrix of germ points to physical units.
  /// @throws std::invalid_argument naming "points" on a wrong column count.
  Eigen::MatrixXd from_germ_rows(const Eigen::Ref<const Eigen::MatrixXd>& germ) const;

 private:
  std::vector<std::string> names_;
  std::vector<Distribution> marginals_;
};

}  // namespace gsashape::uq
