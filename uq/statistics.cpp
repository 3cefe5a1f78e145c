#include "uq/statistics.hpp"

#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace gsashape::uq {
namespace {

void check_confidence(double c) {
  if (!(c > 0.0 && c < 1.0)) {
    throw std::invalid_argument("confidence = " + std::to_string(c) +
                                ": expected a number in (0, 1)");
  }
}

void check_samples(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Index min_n) {
  if (y.size() < min_n) {
    throw std::invalid_argument("samples = " + std::to_string(y.size()) + ": expected at least " +
                                std::to_string(min_n));
  }
  if (!y.allFinite()) throw std::invalid_argument("samples: expected finite values only");
}

}  // namespace

double normal_critical_value(double confidence) {
  check_confidence(confidence);
  return boost::math::quantile(boost::math::normal_distribution<>(), 0.5 * (1.0 + confidence));
}

CentralMoments CentralMoments::of(const Eigen::Ref<const Eigen::VectorXd>& y) {
  CentralMoments c;
  c.n = static_cast<std::size_t>(y.size());
  if (c.n == 0) return c;
  // Two passes in sample order: deterministic and accurate.
  double sum = 0.0;
  for (Eigen::Index i = 0; i < y.size(); ++i) sum += y(i);
  c.mean = sum / static_cast<double>(c.n);
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    const double d = y(i) - c.mean, d2 = d * d;
    c.m2 += d2;
    c.m3 += d2 * d;
    c.m4 += d2 * d2;
  }
  return c;
}

void CentralMoments::merge(const CentralMoments& later) {
  if (later.n == 0) return;
  if (n == 0) {
    *this = later;
    return;
  }
  const double na = static_cast<double>(n), nb = static_cast<double>(later.n), nn = na + nb;
  const double d = later.mean - mean, d2 = d * d;
  // Pébay (2008), eqs. 2.1-2.3; m4 and m3 first, they use the old m2, m3.
  m4 += later.m4 + d2 * d2 * na * nb * (na * na - na * nb + nb * nb) / (nn * nn * nn) +
        6.0 * d2 * (na * na * later.m2 + nb * nb * m2) / (nn * nn) +
        4.0 * d * (na * later.m3 - nb * m3) / nn;
  m3 += later.m3 + d2 * d * na * nb * (na - nb) / (nn * nn) +
        3.0 * d * (na * later.m2 - nb * m2) / nn;
  m2 += later.m2 + d2 * na * nb / nn;
  mean += d * nb / nn;
  n += later.n;
}

MomentEstimate estimate_moments(const Eigen::Ref<const Eigen::VectorXd>& y, double confidence) {
  check_confidence(confidence);
  check_samples(y, 2);
  return estimate_moments(CentralMoments::of(y), confidence);
}

MomentEstimate estimate_moments(const CentralMoments& c, double confidence) {
  check_confidence(confidence);
  if (c.n < 2) {
    throw std::invalid_argument("samples = " + std::to_string(c.n) + ": expected at least 2");
  }
  if (!std::isfinite(c.mean) || !std::isfinite(c.m2) || !std::isfinite(c.m4)) {
    throw std::invalid_argument("samples: expected finite values only");
  }
  const auto n = static_cast<double>(c.n);
  MomentEstimate m;
  m.n = c.n;
  m.confidence = confidence;
  m.mean = c.mean;
  const double var = c.m2 / (n - 1.0);
  const double m4 = c.m4 / n;
  m.std = std::sqrt(var);
  const double t = boost::math::quantile(boost::math::students_t_distribution<>(n - 1.0),
                                         0.5 * (1.0 + confidence));
  const double se_mean = m.std / std::sqrt(n);
  m.mean_ci = {m.mean - t * se_mean, m.mean + t * se_mean};
  const double var_s2 = std::max(0.0, (m4 - var * var * (n - 3.0) / (n - 1.0)) / n);
  const double se_std = m.std > 0.0 ? std::sqrt(var_s2) / (2.0 * m.std) : 0.0;
  m.std_ci = {std::max(0.0, m.std - t * se_std), m.std + t * se_std};
  return m;
}

QuantileEstimate estimate_quantile(const Eigen::Ref<const Eigen::VectorXd>& y, double p,
                                   double confidence) {
  check_confidence(confidence);
  check_samples(y, 1);
  if (!(p >= 0.0 && p <= 1.0)) {
    throw std::invalid_argument("p = " + std::to_string(p) + ": expected a number in [0, 1]");
  }
  std::vector<double> s(y.data(), y.data() + y.size());
  std::sort(s.begin(), s.end());
  const std::size_t n = s.size();
  QuantileEstimate q;
  q.p = p;
  q.confidence = confidence;
  const double h = (static_cast<double>(n) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, n - 1);
  q.value = s[lo] + (h - static_cast<double>(lo)) * (s[hi] - s[lo]);
  // B = #{y_i <= q_p} ~ Binomial(n, p); P(y_(l) <= q_p <= y_(u)) = P(l <= B <= u - 1).
  const double alpha = 1.0 - confidence;
  std::size_t l = 1, u = n;
  if (p > 0.0 && p < 1.0) {
    const boost::math::binomial_distribution<> bin(static_cast<double>(n), p);
    // The default policy rounds the lower quantile down and the upper one up
    // (outwards), so the interval is conservative.
    const double k_lo = boost::math::quantile(bin, 0.5 * alpha);
    const double k_hi = boost::math::quantile(boost::math::complement(bin, 0.5 * alpha));
    l = static_cast<std::size_t>(std::max(1.0, k_lo));
    u = static_cast<std::size_t>(std::min(static_cast<double>(n), k_hi + 1.0));
  } else if (p == 0.0) {
    u = 1;
  } else {
    l = n;
  }
  q.ci = {s[l - 1], s[u - 1]};
  return q;
}

}  // namespace gsashape::uq
