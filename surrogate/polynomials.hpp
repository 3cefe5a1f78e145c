#pragma once
// Univariate orthonormal polynomial families, each defined by its three-term
// recurrence (OpenTURNS OrthogonalUniVariatePolynomialFactory style): the
// monic polynomials obey
//   pi_{n+1}(x) = (x - a_n) pi_n(x) - b_n pi_{n-1}(x),   b_0 = 1 (probability measure),
// and the orthonormal ones p_n = pi_n / sqrt(b_0 b_1 ... b_n) obey
//   sqrt(b_{n+1}) p_{n+1}(x) = (x - a_n) p_n(x) - sqrt(b_n) p_{n-1}(x).
// Evaluation runs that recurrence directly on p_n (no monomial coefficients),
// which is stable to high degree; Gauss rules come from the Jacobi matrix by
// Golub-Welsch. A family is an immutable value, safe to share between threads.
#include <Eigen/Core>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "uq/distribution.hpp"

namespace gsashape::surrogate {

/// A one-dimensional quadrature rule for a probability measure: sum(weights) = 1.
struct Rule1D {
  Eigen::VectorXd nodes;
  Eigen::VectorXd weights;
};

class OrthonormalFamily {
 public:
  enum class Kind { kLegendre, kHermite, kLaguerre, kJacobi, kTabulated };

  /// Legendre, orthonormal for the uniform probability measure on [-1, 1].
  static OrthonormalFamily legendre();
  /// Probabilists' Hermite, orthonormal for N(0, 1).
  static OrthonormalFamily hermite();
  /// Generalised Laguerre for the weight x^alpha e^-x / Gamma(alpha+1) on [0, inf).
  /// @throws std::invalid_argument naming "alpha" unless finite and > -1.
  static OrthonormalFamily laguerre(double alpha);
  /// Jacobi for the normalised weight (1-z)^alpha (1+z)^beta on [-1, 1].
  /// @throws std::invalid_argument naming "alpha"/"beta" unless finite and > -1.
  static OrthonormalFamily jacobi(double alpha, double beta);
  /// The family of a uq germ (Legendre, Hermite, Laguerre(alpha), Jacobi(alpha, beta)).
  static OrthonormalFamily from_germ(const uq::Germ& germ);
  /// A family given by its monic recurrence coefficients a_0..a_{K-1}, b_0..b_{K-1}
  /// (b_0 is the total mass and is taken as 1); valid up to degree K - 1.
  /// @throws std::invalid_argument naming "a"/"b" on size mismatch, b_n <= 0 or non-finite.
  static OrthonormalFamily tabulated(std::vector<double> a, std::vector<double> b);
  /// Discretised Stieltjes procedure: the orthonormal family of the discrete
  /// measure sum_k weights_k delta(nodes_k) (normalised to mass 1), up to
  /// `max_degree`. Given a fine quadrature of a continuous measure this yields
  /// that measure's family. Uses the orthonormal (Lanczos-normalised) form of
  /// the recurrence, which does not overflow.
  /// @throws std::invalid_argument naming "nodes"/"weights"/"max_degree" when
  /// sizes differ, a weight is negative or not finite, or max_degree >= the
  /// number of distinct support points.
  static OrthonormalFamily stieltjes(const Eigen::Ref<const Eigen::VectorXd>& nodes,
                                     const Eigen::Ref<const Eigen::VectorXd>& weights,
                                     unsigned max_degree);

  Kind kind() const { return kind_; }
  double alpha() const { return alpha_; }
  double beta() const { return beta_; }
  /// Highest degree this family can evaluate (unbounded for closed-form families).
  unsigned max_degree() const;
  /// Monic recurrence coefficients a_n and b_n (b_0 = 1).
  /// @throws std::invalid_argument naming "degree" beyond max_degree() for tabulated families.
  double a(unsigned n) const;
  double b(unsigned n) const;

  /// p_0(x) .. p_degree(x) into out (size >= degree + 1).
  /// @throws std::invalid_argument naming "degree" if degree > max_degree().
  void evaluate(double x, unsigned degree, std::span<double> out) const;
  Eigen::VectorXd evaluate(double x, unsigned degree) const;
  /// Values and first derivatives p'_0(x) .. p'_degree(x), from the
  /// differentiated recurrence (same cost order as evaluate).
  void evaluate_with_derivative(double x, unsigned degree, std::span<double> value,
                                std::span<double> derivative) const;
  /// Leading coefficient of p_n: 1 / sqrt(b_1 ... b_n). p_n is orthonormal so
  /// its norm is 1; the monic pi_n has squared norm b_1 ... b_n (returned by
  /// monic_norm_squared).
  double leading_coefficient(unsigned n) const;
  double monic_norm_squared(unsigned n) const;
  /// The n-point Gauss rule (exact to degree 2n-1) by Golub-Welsch: nodes are
  /// the eigenvalues of the n x n Jacobi matrix, weights b_0 v_0^2.
  /// @throws std::invalid_argument naming "points" if n == 0 or n > max_degree() + 1.
  Rule1D gauss(unsigned n) const;
  /// "legendre", "hermite", "laguerre(alpha)", "jacobi(alpha,beta)" or "tabulated(K)".
  std::string describe() const;
  /// Tabulated coefficients (empty for closed-form families), for serialisation.
  const std::vector<double>& tabulated_a() const { return a_; }
  const std::vector<double>& tabulated_b() const { return b_; }

 private:
  OrthonormalFamily(Kind kind, double alpha, double beta)
      : kind_(kind), alpha_(alpha), beta_(beta) {}
  Kind kind_;
  double alpha_ = 0.0, beta_ = 0.0;
  std::vector<double> a_, b_;  // tabulated only
};

/// The family orthonormal for each input's germ, in input order.
std::vector<OrthonormalFamily> families_of(const uq::JointDistribution& inputs);

}  // namespace gsashape::surrogate
