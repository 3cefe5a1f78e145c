#include "shaping/design/superposition.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <stdexcept>
#include <thread>

#include "dynamics/format.hpp"

namespace gsashape::design {

using dynamics::detail::fmt;

void SuperpositionOptions::validate() const {
  if (!(step_fraction > 0.0 && step_fraction <= 1.0)) {
    throw std::invalid_argument("superposition.step_fraction = " + fmt(step_fraction) +
                                ": expected a fraction in (0, 1]");
  }
  if (!(sample_interval > 0.0 && std::isfinite(sample_interval))) {
    throw std::invalid_argument("superposition.sample_interval = " + fmt(sample_interval) +
                                ": expected a finite interval > 0 s");
  }
}

SuperpositionModel::SuperpositionModel(const dynamics::FlightScenario& scenario,
                                       const std::vector<std::string>& inputs,
                                       const Eigen::MatrixXd& points,
                                       SuperpositionOptions options)
    : options_(std::move(options)), horizon_(scenario.options.duration) {
  options_.validate();
  dynamics::FlightScenario small = scenario;
  small.shaper = {};
  const double f = options_.step_fraction;
  small.mission.target = small.mission.start + f * (scenario.mission.target - scenario.mission.start);
  small.mission.velocity = f * scenario.mission.velocity;
  small.options.trace_interval = options_.sample_interval;
  small.validate();
  const dynamics::Reference reference = small.reference();
  const uq::Model model = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    const auto r = dynamics::fly_at(small, reference, inputs, x);
    if (r.status != dynamics::IntegrationStatus::kSuccess) throw std::runtime_error(r.message);
    const auto n = static_cast<Eigen::Index>(r.trace.size());
    Eigen::VectorXd y(2 * n);
    for (Eigen::Index k = 0; k < n; ++k) {
      y(k) = r.trace.alpha_deg[static_cast<std::size_t>(k)] / f;
      y(n + k) = r.trace.beta_deg[static_cast<std::size_t>(k)] / f;
    }
    return y;
  };
  uq::BatchOptions batch = options_.batch;
  batch.cache = nullptr;
  const auto result = uq::evaluate_batch(model, points, batch);
  if (!result.ok()) {
    failure_ = "superposition response flight " + std::to_string(result.failures.front().index) +
               ": " + result.failures.front().message;
    return;
  }
  const Eigen::Index n = result.outputs.cols() / 2;
  for (Eigen::Index j = 0; j < result.outputs.rows(); ++j) {
    alpha_.push_back(result.outputs.row(j).head(n).transpose());
    beta_.push_back(result.outputs.row(j).tail(n).transpose());
  }
}

namespace {

// Below this many points per thread a thread costs more than it saves.
constexpr Eigen::Index kPointsPerThread = 16;

// One output at one point: s(t_k) = sum_i A_i y(t_k - T_i) with y linearly
// interpolated (y = 0 before the step), the extremes over the grid, and the
// model's derivatives at them.
struct Extremes {
  double range = 0.0;
  std::size_t k_max = 0, k_min = 0;
};

Extremes superpose(const Eigen::VectorXd& y, const dynamics::Shaper& s, double dt,
                   Eigen::VectorXd& work) {
  const Eigen::Index n = y.size();
  work.setZero();  // sized n by the caller: every response has the same grid
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double u = s.times()[i] / dt;
    const auto j = static_cast<Eigen::Index>(std::floor(u));
    const double w = u - static_cast<double>(j);  // weight of y[k - j - 1]
    if (j >= n) continue;
    const double a = s.amplitudes()[i];
    // s(t_k) += a ((1 - w) y[k - j] + w y[k - j - 1]) for k >= j.
    work.segment(j, n - j) += (a * (1.0 - w)) * y.head(n - j);
    if (j + 1 < n) work.segment(j + 1, n - j - 1) += (a * w) * y.head(n - j - 1);
  }
  Extremes e;
  Eigen::Index kmax = 0, kmin = 0;
  const double hi = work.maxCoeff(&kmax), lo = work.minCoeff(&kmin);
  e.range = hi - lo;
  e.k_max = static_cast<std::size_t>(kmax);
  e.k_min = static_cast<std::size_t>(kmin);
  return e;
}

// y and its slope (of the linear interpolant) at t_k - T.
void sample(const Eigen::VectorXd& y, double dt, std::size_t k, double T, double& value,
            double& slope) {
  const double tau = static_cast<double>(k) * dt - T;
  value = slope = 0.0;
  if (tau < 0.0) return;
  const double u = tau / dt;
  const auto j = static_cast<Eigen::Index>(std::floor(u));
  if (j + 1 >= y.size()) {
    value = y(y.size() - 1);
    return;
  }
  const double w = u - static_cast<double>(j);
  value = (1.0 - w) * y(j) + w * y(j + 1);
  slope = (y(j + 1) - y(j)) / dt;
}

}  // namespace

SuperpositionEvaluation SuperpositionModel::evaluate(const dynamics::Shaper& shaper,
                                                     bool derivatives) const {
  if (!failure_.empty()) throw std::invalid_argument("superposition model: " + failure_);
  const dynamics::Shaper& s = shaper;
  const auto np = static_cast<Eigen::Index>(alpha_.size());
  const auto ni = static_cast<Eigen::Index>(s.size());
  const double dt = options_.sample_interval;
  SuperpositionEvaluation ev;
  ev.outputs.resize(np, 2);
  if (derivatives) {
    ev.d_times.assign(2, Eigen::MatrixXd::Zero(np, ni));
    ev.d_amplitudes.assign(2, Eigen::MatrixXd::Zero(np, ni));
  }
  // Points are independent: split them over the cores (results do not depend on how).
  auto run = [&](Eigen::Index begin, Eigen::Index end) {
    Eigen::VectorXd work(alpha_.front().size());
    for (Eigen::Index p = begin; p < end; ++p) {
      for (int o = 0; o < 2; ++o) {
        const Eigen::VectorXd& y = o == 0 ? alpha_[static_cast<std::size_t>(p)]
                                          : beta_[static_cast<std::size_t>(p)];
        const Extremes e = superpose(y, s, dt, work);
        ev.outputs(p, o) = e.range;
        if (!derivatives) continue;
        for (Eigen::Index i = 0; i < ni; ++i) {
          const auto iu = static_cast<std::size_t>(i);
          double v_hi, d_hi, v_lo, d_lo;
          sample(y, dt, e.k_max, s.times()[iu], v_hi, d_hi);
          sample(y, dt, e.k_min, s.times()[iu], v_lo, d_lo);
          ev.d_amplitudes[static_cast<std::size_t>(o)](p, i) = v_hi - v_lo;
          ev.d_times[static_cast<std::size_t>(o)](p, i) = -s.amplitudes()[iu] * (d_hi - d_lo);
        }
      }
    }
  };
  const unsigned threads = std::max(1u, std::min(std::thread::hardware_concurrency(),
                                                 static_cast<unsigned>(np / kPointsPerThread)));
  std::vector<std::future<void>> jobs;
  for (unsigned t = 1; t < threads; ++t) {
    jobs.push_back(std::async(std::launch::async, run, np * t / threads, np * (t + 1) / threads));
  }
  run(0, np / threads);
  for (auto& j : jobs) j.get();
  return ev;
}

}  // namespace gsashape::design
