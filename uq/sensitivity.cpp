#include "uq/sensitivity.hpp"

#include <algorithm>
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

// [A; B; A_B^u for u in subsets] from the unit rows [A | B] (rows x 2d).
Eigen::MatrixXd stack_blocks(const JointDistribution& inputs, const Eigen::MatrixXd& unit,
                             const std::vector<std::uint32_t>& subsets) {
  const std::size_t d = inputs.dimension();
  const auto dim = static_cast<Eigen::Index>(d);
  const Eigen::MatrixXd a = inputs.from_unit_design(unit.leftCols(dim));
  const Eigen::MatrixXd b = inputs.from_unit_design(unit.rightCols(dim));
  const auto rows = unit.rows();
  Eigen::MatrixXd x(rows * static_cast<Eigen::Index>(2 + subsets.size()), dim);
  x.topRows(rows) = a;
  x.middleRows(rows, rows) = b;
  for (std::size_t k = 0; k < subsets.size(); ++k) {
    auto block = x.middleRows(rows * static_cast<Eigen::Index>(2 + k), rows);
    block = a;
    for (std::size_t i = 0; i < d; ++i) {
      if (subsets[k] & (std::uint32_t{1} << i)) {
        block.col(static_cast<Eigen::Index>(i)) = b.col(static_cast<Eigen::Index>(i));
      }
    }
  }
  return x;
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
  if (chunk_rows == 0) {
    throw std::invalid_argument("chunk_rows = 0: expected at least one base row per chunk");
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
  return stack_blocks(inputs, unit, pick_freeze_subsets(d, options.shapley));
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
  res.quantile_rows = rows.size();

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

namespace {

// Neumaier's compensated sum: the rounding of every addition is kept and
// added back, so a sum of many terms of either sign is accurate to a few eps
// of its largest partial sums instead of growing with the count.
struct CompensatedSum {
  double hi = 0.0, lo = 0.0;
  void add(double x) {
    const double t = hi + x;
    lo += std::abs(hi) >= std::abs(x) ? (hi - t) + x : (x - t) + hi;
    hi = t;
  }
  double value() const { return hi + lo; }
};

// One estimate's numerator p as a combination of the row features (see the
// header): p = (y_B - mu) E + q_coef q with E = sum_v coef[v] (y_{block v} -
// y_A) over the pick-freeze blocks v, or, for a total index, the feature
// (y_A - y_{block})^2 / 2 itself.
struct Numerator {
  std::vector<double> coef;  // per subset block; empty for a total index
  double q_coef = 0.0;
  std::size_t block = 0;  // total index: the block of A_B^{i} (1 = B when d = 1)
};

// The streamed estimators: the running summaries of one run.
class Streamed {
 public:
  Streamed(std::size_t dimension, const SensitivityOptions& options)
      : d_(dimension), options_(options) {
    subsets_ = pick_freeze_subsets(d_, options.shapley);
    full_ = (std::uint32_t{1} << d_) - 1;
    block_of_.assign(std::size_t{1} << d_, 0);
    block_of_[full_] = 1;
    for (std::size_t k = 0; k < subsets_.size(); ++k) block_of_[subsets_[k]] = 2 + k;
    // Numerators in output order: first per input, Shapley per input, total per input.
    auto linear = [&](std::uint32_t v, double w, Numerator& num) {
      if (v == 0) return;  // V_{} = 0
      if (v == full_) {
        num.q_coef += w;  // V_all = V: the denominator's own terms
        return;
      }
      num.coef[block_of_[v] - 2] += w;
    };
    for (std::size_t i = 0; i < d_; ++i) {
      Numerator num{std::vector<double>(subsets_.size(), 0.0), 0.0, 0};
      linear(std::uint32_t{1} << i, 1.0, num);
      numerators_.push_back(std::move(num));
    }
    if (options.shapley) {
      const double dfact = factorial(d_);
      for (std::size_t i = 0; i < d_; ++i) {
        const std::uint32_t ui = std::uint32_t{1} << i;
        Numerator num{std::vector<double>(subsets_.size(), 0.0), 0.0, 0};
        for (std::uint32_t u = 0; u <= full_; ++u) {
          if (u & ui) continue;
          const auto size = static_cast<std::size_t>(std::popcount(u));
          const double w = factorial(size) * factorial(d_ - size - 1) / dfact;
          linear(u | ui, w, num);
          linear(u, -w, num);
        }
        numerators_.push_back(std::move(num));
      }
    }
    linear_ = numerators_.size();
    for (std::size_t i = 0; i < d_; ++i) {
      numerators_.push_back({{}, 0.0, block_of_[std::uint32_t{1} << i]});
    }
    features_ = 3 + 2 * linear_ + d_;
  }

  // Adds a chunk: `y` holds its stacked outputs (blocks x m rows, NaN = failed).
  void add(const Eigen::MatrixXd& y, std::size_t m) {
    if (outputs_.empty()) {
      outputs_.resize(static_cast<std::size_t>(y.cols()));
      for (auto& o : outputs_) {
        o.sum.assign(features_, {});
        o.comoment = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(features_),
                                           static_cast<Eigen::Index>(features_));
      }
    }
    const std::size_t blocks = 2 + subsets_.size();
    const auto mi = static_cast<Eigen::Index>(m);
    std::vector<Eigen::Index> rows;  // complete design rows of the chunk
    for (Eigen::Index j = 0; j < mi; ++j) {
      bool ok = true;
      for (std::size_t k = 0; k < blocks && ok; ++k) {
        ok = y.row(static_cast<Eigen::Index>(k) * mi + j).allFinite();
      }
      if (ok) rows.push_back(j);
    }
    if (rows.empty()) return;
    const auto mc = static_cast<Eigen::Index>(rows.size());
    for (Eigen::Index c = 0; c < y.cols(); ++c) {
      Output& o = outputs_[static_cast<std::size_t>(c)];
      auto at = [&](std::size_t block, Eigen::Index r) {
        return y(static_cast<Eigen::Index>(block) * mi + rows[static_cast<std::size_t>(r)], c);
      };
      Eigen::VectorXd pooled(2 * mc);
      for (Eigen::Index r = 0; r < mc; ++r) {
        pooled(r) = at(0, r);
        pooled(mc + r) = at(1, r);
      }
      if (o.rows == 0) o.shift = pooled.mean();
      o.moments.merge(CentralMoments::of(pooled));
      for (Eigen::Index r = 0;
           r < mc && (options_.quantile_rows == 0 || o.kept_a.size() < options_.quantile_rows);
           ++r) {
        o.kept_a.push_back(at(0, r));
        o.kept_b.push_back(at(1, r));
      }
      // The chunk's features, one row per complete design row.
      Eigen::MatrixXd f(mc, static_cast<Eigen::Index>(features_));
      std::vector<double> diff(subsets_.size());
      for (Eigen::Index r = 0; r < mc; ++r) {
        const double ya = at(0, r), alpha = ya - o.shift, beta = at(1, r) - o.shift;
        f(r, 0) = alpha;
        f(r, 1) = beta;
        f(r, 2) = 0.5 * (alpha * alpha + beta * beta);
        for (std::size_t k = 0; k < subsets_.size(); ++k) diff[k] = at(2 + k, r) - ya;
        for (std::size_t k = 0; k < linear_; ++k) {
          double e = 0.0;
          for (std::size_t v = 0; v < subsets_.size(); ++v) {
            if (numerators_[k].coef[v] != 0.0) e += numerators_[k].coef[v] * diff[v];
          }
          f(r, static_cast<Eigen::Index>(3 + 2 * k)) = beta * e;
          f(r, static_cast<Eigen::Index>(4 + 2 * k)) = e;
        }
        for (std::size_t i = 0; i < d_; ++i) {
          const double t = ya - at(numerators_[linear_ + i].block, r);
          f(r, static_cast<Eigen::Index>(3 + 2 * linear_ + i)) = 0.5 * t * t;
        }
      }
      // Two passes over the chunk (its mean, then its centred co-moments),
      // then the pairwise merge into the running summary.
      Eigen::VectorXd chunk_mean(f.cols()), before(f.cols());
      const double na = static_cast<double>(o.rows), nb = static_cast<double>(mc);
      for (Eigen::Index k = 0; k < f.cols(); ++k) {
        CompensatedSum chunk;
        for (Eigen::Index r = 0; r < mc; ++r) chunk.add(f(r, k));
        chunk_mean(k) = chunk.value() / nb;
        before(k) = o.rows > 0 ? o.sum[static_cast<std::size_t>(k)].value() / na : 0.0;
        for (Eigen::Index r = 0; r < mc; ++r) o.sum[static_cast<std::size_t>(k)].add(f(r, k));
      }
      f.rowwise() -= chunk_mean.transpose();
      Eigen::MatrixXd cm = Eigen::MatrixXd::Zero(f.cols(), f.cols());
      for (Eigen::Index r = 0; r < mc; ++r) {  // in sample order, lower triangle
        for (Eigen::Index a = 0; a < f.cols(); ++a) {
          for (Eigen::Index b = 0; b <= a; ++b) cm(a, b) += f(r, a) * f(r, b);
        }
      }
      const Eigen::VectorXd delta = chunk_mean - before;
      for (Eigen::Index a = 0; a < f.cols(); ++a) {
        for (Eigen::Index b = 0; b <= a; ++b) {
          o.comoment(a, b) += cm(a, b) + delta(a) * delta(b) * na * nb / (na + nb);
          o.comoment(b, a) = o.comoment(a, b);
        }
      }
      o.rows += rows.size();
    }
    rows_ += rows.size();
  }

  std::size_t rows() const { return rows_; }

  // The estimates, as sensitivity_from_outputs gives them.
  void finish(SensitivityResult& res) const {
    res.rows_used = rows_;
    if (rows_ < 2 || outputs_.empty()) return;
    const double z = normal_critical_value(options_.confidence);
    const auto nf = static_cast<Eigen::Index>(features_);
    for (const Output& o : outputs_) {
      const auto n = static_cast<double>(o.rows);
      Eigen::VectorXd mean(nf);
      for (Eigen::Index k = 0; k < nf; ++k)
        mean(k) = o.sum[static_cast<std::size_t>(k)].value() / n;
      OutputSensitivity out;
      out.moments = estimate_moments(o.moments, options_.confidence);
      Eigen::VectorXd kept(static_cast<Eigen::Index>(2 * o.kept_a.size()));
      for (std::size_t r = 0; r < o.kept_a.size(); ++r) {
        kept(static_cast<Eigen::Index>(r)) = o.kept_a[r];
        kept(static_cast<Eigen::Index>(o.kept_a.size() + r)) = o.kept_b[r];
      }
      for (double level : options_.quantile_levels) {
        out.quantiles.push_back(estimate_quantile(kept, level, options_.confidence));
      }
      res.quantile_rows = o.kept_a.size();
      // q = (a^2 + b^2) / 2 with a = alpha - delta, b = beta - delta, delta = mu - s.
      const double delta = 0.5 * (mean(0) + mean(1));
      Eigen::VectorXd cq = Eigen::VectorXd::Zero(nf);
      cq(0) = -delta;
      cq(1) = -delta;
      cq(2) = 1.0;
      const double qm = cq.dot(mean) + delta * delta;
      out.variance = qm;
      auto estimate = [&](const Eigen::VectorXd& cp, double constant) {
        const double pm = cp.dot(mean) + constant;
        IndexEstimate e;
        e.value = pm / qm;
        // Var(p - R q) from the co-moments: sum (p - R q)^2 = w' C w, the
        // residual having mean exactly zero at R = mean(p) / mean(q).
        const Eigen::VectorXd w = cp - e.value * cq;
        const double ss = std::max(0.0, w.dot(o.comoment * w));
        e.std_error = std::sqrt(ss / (n - 1.0) / n) / std::abs(qm);
        e.ci = {e.value - z * e.std_error, e.value + z * e.std_error};
        return e;
      };
      for (std::size_t k = 0; k < numerators_.size(); ++k) {
        Eigen::VectorXd cp = Eigen::VectorXd::Zero(nf);
        double constant = 0.0;
        if (k < linear_) {  // (beta - delta) E + q_coef q
          cp(static_cast<Eigen::Index>(3 + 2 * k)) = 1.0;
          cp(static_cast<Eigen::Index>(4 + 2 * k)) = -delta;
          cp += numerators_[k].q_coef * cq;
          constant = numerators_[k].q_coef * delta * delta;
        } else {
          cp(static_cast<Eigen::Index>(3 + 2 * linear_ + (k - linear_))) = 1.0;
        }
        const IndexEstimate e = estimate(cp, constant);
        if (k < d_) {
          out.first.push_back(e);
        } else if (k < linear_) {
          out.shapley.push_back(e);
        } else {
          out.total.push_back(e);
        }
      }
      res.outputs.push_back(std::move(out));
    }
  }

 private:
  struct Output {
    double shift = 0.0;  // the provisional centre s
    std::size_t rows = 0;
    CentralMoments moments;              // of the pooled A and B outputs
    std::vector<CompensatedSum> sum;     // per feature
    Eigen::MatrixXd comoment;            // sum of centred feature products
    std::vector<double> kept_a, kept_b;  // for the quantiles
  };
  std::size_t d_;
  const SensitivityOptions& options_;
  std::vector<std::uint32_t> subsets_;
  std::uint32_t full_ = 0;
  std::vector<std::size_t> block_of_;
  std::vector<Numerator> numerators_;
  std::size_t linear_ = 0, features_ = 0, rows_ = 0;
  std::vector<Output> outputs_;
};

SensitivityResult estimate_streamed(const Model& model, const JointDistribution& inputs,
                                    const SensitivityOptions& options) {
  const std::size_t d = inputs.dimension(), n = options.samples;
  const auto subsets = pick_freeze_subsets(d, options.shapley);
  const std::size_t blocks = 2 + subsets.size(), total = n * blocks;
  SensitivityResult res;
  res.base_samples = n;
  res.model_runs = total;
  res.seed = options.seed;
  res.design = options.design;
  res.chunks = 0;

  DesignStream unit(options.design, n, 2 * d, options.seed);
  Streamed estimators(d, options);
  BatchOptions batch = options.batch;
  std::size_t done = 0;  // runs of the chunks before this one
  if (options.batch.progress) {
    batch.progress = [&done, &options, total](std::size_t k, std::size_t) {
      options.batch.progress(done + k, total);
    };
  }
  for (std::size_t r0 = 0; r0 < n; r0 += options.chunk_rows) {
    const std::size_t m = std::min(options.chunk_rows, n - r0);
    const Eigen::MatrixXd x = stack_blocks(inputs, unit.next(m), subsets);
    BatchResult b = evaluate_batch(model, x, batch);
    ++res.chunks;
    done += x.rows();
    res.evaluated += b.evaluated;
    res.cached += b.cached;
    res.failed += b.failures.size();
    for (auto& f : b.failures) {  // chunk run (block, row) -> block * N + r0 + row
      if (res.failures.size() >= options.failure_records) break;
      res.failures.push_back({f.index / m * n + r0 + f.index % m, std::move(f.message)});
    }
    if (b.outputs.cols() == 0) continue;  // every run failed; the width is still open
    batch.outputs = b.outputs.cols();     // later chunks are judged by this one's width
    estimators.add(b.outputs, m);
  }
  std::sort(res.failures.begin(), res.failures.end(),
            [](const SampleFailure& a, const SampleFailure& b) { return a.index < b.index; });
  estimators.finish(res);
  return res;
}

}  // namespace

SensitivityResult estimate_sensitivity(const Model& model, const JointDistribution& inputs,
                                       const SensitivityOptions& options) {
  options.validate(inputs.dimension());
  if (options.samples > options.chunk_rows) return estimate_streamed(model, inputs, options);
  const Eigen::MatrixXd x = pick_freeze_inputs(inputs, options);
  BatchResult batch = evaluate_batch(model, x, options.batch);
  SensitivityResult res = sensitivity_from_outputs(
      batch.outputs.cols() > 0 ? batch.outputs
                               : Eigen::MatrixXd::Constant(x.rows(), 1, std::nan("")),
      inputs.dimension(), options);
  if (batch.outputs.cols() == 0) res.outputs.clear();
  res.evaluated = batch.evaluated;
  res.cached = batch.cached;
  res.failed = batch.failures.size();
  res.failures = std::move(batch.failures);
  return res;
}

}  // namespace gsashape::uq
