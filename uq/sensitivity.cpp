#include "uq/sensitivity.hpp"

#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gsashape::uq {
namespace {

constexpr std::size_t kMaxShapleyDimension = 20;  // 2^20 blocks is already far beyond any budget

double factorial(std::size_t k) {
  double f = 1.0;
  for (std::size_t i = 2; i <= k; ++i) f *= static_cast<double>(i);
  return f;
}

// mean(p) / mean(q) with its delta-method standard error.
IndexEstimate ratio_estimate(const Eigen::VectorXd& p, const Eigen::VectorXd& q, double z) {
  const auto n = static_cast<double>(p.size());
  const double pm = p.sum() / n, qm = q.sum() / n;
  IndexEstimate e;
  e.value = pm / qm;
  double ss = 0.0;
  for (Eigen::Index j = 0; j < p.size(); ++j) {
    const double r = p(j) - e.value * q(j);
    ss += r * r;
  }
  // The linearised residual p - R q has mean exactly zero at R = pm / qm.
  e.std_error = std::sqrt(ss / (n - 1.0) / n) / std::abs(qm);
  e.ci = {e.value - z * e.std_error, e.value + z * e.std_error};
  return e;
}

}  // namespace

void SensitivityOptions::validate(std::size_t dimension) const {
  if (samples < 2) {
    throw std::invalid_argument("samples = " + std::to_string(samples) +
                                ": expected a base sample size of at least 2");
  }
  if (dimension == 0) throw std::invalid_argument("dimension = 0: expected at least one input");
  if (shapley && dimension > kMaxShapleyDimension) {
    throw std::invalid_argument("shapley = true: expected at most " +
                                std::to_string(kMaxShapleyDimension) + " inputs, got " +
                                std::to_string(dimension));
  }
  normal_critical_value(confidence);  // validates "confidence"
  for (double p : quantile_levels) {
    if (!(p >= 0.0 && p <= 1.0)) {
      throw std::invalid_argument("quantile_levels = " + std::to_string(p) +
                                  ": expected a probability in [0, 1]");
    }
  }
  batch.validate();
}

std::vector<std::uint32_t> pick_freeze_subsets(std::size_t dimension, bool shapley) {
  std::vector<std::uint32_t> subsets;
  const std::uint32_t full = (std::uint32_t{1} << dimension) - 1;
  if (shapley) {
    for (std::uint32_t u = 1; u < full; ++u) subsets.push_back(u);
  }
  // Singletons: for d = 1 the singleton is the full set, whose block is B itself.
  if (!shapley || dimension == 1) {
    subsets.clear();
    for (std::size_t i = 0; i < dimension; ++i) {
      if ((std::uint32_t{1} << i) != full) subsets.push_back(std::uint32_t{1} << i);
    }
  }
  return subsets;
}

std::size_t model_runs(std::size_t n, std::size_t dimension, bool shapley) {
  return n * (2 + pick_freeze_subsets(dimension, shapley).size());
}

Eigen::MatrixXd pick_freeze_inputs(const JointDistribution& inputs,
                                   const SensitivityOptions& options) {
  const std::size_t d = inputs.dimension(), n = options.samples;
  options.validate(d);
  const Eigen::MatrixXd unit = make_design(options.design, n, 2 * d, options.seed);
  const Eigen::MatrixXd a = inputs.from_unit_design(unit.leftCols(d));
  const Eigen::MatrixXd b = inputs.from_unit_design(unit.rightCols(d));
  const auto subsets = pick_freeze_subsets(d, options.shapley);
  const auto rows = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd x(rows * static_cast<Eigen::Index>(2 + subsets.size()), d);
  x.topRows(rows) = a;
  x.middleRows(rows, rows) = b;
  for (std::size_t k = 0; k < subsets.size(); ++k) {
    auto block = x.middleRows(rows * static_cast<Eigen::Index>(2 + k), rows);
    block = a;
    for (std::size_t i = 0; i < d; ++i) {
      if (subsets[k] & (std::uint32_t{1} << i)) block.col(i) = b.col(i);
    }
  }
  return x;
}

SensitivityResult sensitivity_from_outputs(const Eigen::Ref<const Eigen::MatrixXd>& outputs,
                                           std::size_t dimension,
                                           const SensitivityOptions& options) {
  const std::size_t d = dimension, n = options.samples;
  options.validate(d);
  const auto subsets = pick_freeze_subsets(d, options.shapley);
  const std::size_t blocks = 2 + subsets.size();
  if (static_cast<std::size_t>(outputs.rows()) != n * blocks) {
    throw std::invalid_argument("outputs: expected " + std::to_string(n * blocks) + " rows, got " +
                                std::to_string(outputs.rows()));
  }
  SensitivityResult res;
  res.base_samples = n;
  res.model_runs = n * blocks;
  res.seed = options.seed;
  res.design = options.design;

  // A design row is usable only if every block's run of it succeeded.
  std::vector<Eigen::Index> rows;
  for (std::size_t j = 0; j < n; ++j) {
    bool ok = outputs.cols() > 0;
    for (std::size_t k = 0; k < blocks && ok; ++k) {
      ok = outputs.row(static_cast<Eigen::Index>(k * n + j)).allFinite();
    }
    if (ok) rows.push_back(static_cast<Eigen::Index>(j));
  }
  res.rows_used = rows.size();
  if (rows.size() < 2) return res;

  const auto m = static_cast<Eigen::Index>(rows.size());
  const double z = normal_critical_value(options.confidence);
  const std::uint32_t full = (std::uint32_t{1} << d) - 1;
  // Block of the closed set u: A_B^u; u = full is B.
  std::vector<std::size_t> block_of(std::size_t{1} << d, 0);
  block_of[full] = 1;
  for (std::size_t k = 0; k < subsets.size(); ++k) block_of[subsets[k]] = 2 + k;

  for (Eigen::Index c = 0; c < outputs.cols(); ++c) {
    auto y = [&](std::size_t block, Eigen::Index r) {
      return outputs(static_cast<Eigen::Index>(block * n) + rows[r], c);
    };
    Eigen::VectorXd pooled(2 * m);
    for (Eigen::Index r = 0; r < m; ++r) {
      pooled(r) = y(0, r);
      pooled(m + r) = y(1, r);
    }
    OutputSensitivity out;
    out.moments = estimate_moments(pooled, options.confidence);
    for (double level : options.quantile_levels) {
      out.quantiles.push_back(estimate_quantile(pooled, level, options.confidence));
    }
    const double mu = out.moments.mean;

    Eigen::VectorXd a(m), b(m), q(m);
    for (Eigen::Index r = 0; r < m; ++r) {
      a(r) = y(0, r) - mu;
      b(r) = y(1, r) - mu;
      q(r) = 0.5 * (a(r) * a(r) + b(r) * b(r));
    }
    out.variance = q.mean();
    // Per-row terms of the closed variances V_u, u a bit mask.
    auto closed = [&](std::uint32_t u) {
      Eigen::VectorXd p(m);
      if (u == 0) return Eigen::VectorXd::Zero(m).eval();
      if (u == full) return q;
      for (Eigen::Index r = 0; r < m; ++r) p(r) = b(r) * (y(block_of[u], r) - mu - a(r));
      return p;
    };
    for (std::size_t i = 0; i < d; ++i) {
      const std::uint32_t ui = std::uint32_t{1} << i;
      out.first.push_back(ratio_estimate(closed(ui), q, z));
      Eigen::VectorXd t(m);
      for (Eigen::Index r = 0; r < m; ++r) {
        const double diff = a(r) - (y(block_of[ui], r) - mu);
        t(r) = 0.5 * diff * diff;
      }
      out.total.push_back(ratio_estimate(t, q, z));
    }
    if (options.shapley) {
      std::vector<Eigen::VectorXd> v(std::size_t{1} << d);
      for (std::uint32_t u = 0; u <= full; ++u) v[u] = closed(u);
      const double dfact = factorial(d);
      for (std::size_t i = 0; i < d; ++i) {
        const std::uint32_t ui = std::uint32_t{1} << i;
        Eigen::VectorXd s = Eigen::VectorXd::Zero(m);
        for (std::uint32_t u = 0; u <= full; ++u) {
          if (u & ui) continue;
          const auto size = static_cast<std::size_t>(std::popcount(u));
          const double w = factorial(size) * factorial(d - size - 1) / dfact;
          s += w * (v[u | ui] - v[u]);
        }
        out.shapley.push_back(ratio_estimate(s, q, z));
      }
    }
    res.outputs.push_back(std::move(out));
  }
  return res;
}

SensitivityResult estimate_sensitivity(const Model& model, const JointDistribution& inputs,
                                       const SensitivityOptions& options) {
  const Eigen::MatrixXd x = pick_freeze_inputs(inputs, options);
  BatchResult batch = evaluate_batch(model, x, options.batch);
  SensitivityResult res = sensitivity_from_outputs(
      batch.outputs.cols() > 0 ? batch.outputs
                               : Eigen::MatrixXd::Constant(x.rows(), 1, std::nan("")),
      inputs.dimension(), options);
  if (batch.outputs.cols() == 0) res.outputs.clear();
  res.evaluated = batch.evaluated;
  res.cached = batch.cached;
  res.failures = std::move(batch.failures);
  return res;
}

}  // namespace gsashape::uq
