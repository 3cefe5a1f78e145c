#include "shaping/design/flight_model.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "dynamics/format.hpp"

namespace gsashape::design {
namespace {

void check_inputs(const std::vector<std::string>& inputs) {
  dynamics::FlightScenario probe;
  for (const auto& name : inputs) dynamics::scenario_parameter(probe, name);
}

dynamics::FlightResult fly(const dynamics::FlightScenario& s, const dynamics::Reference& reference,
                           const std::vector<std::string>& inputs,
                           const Eigen::Ref<const Eigen::VectorXd>& x) {
  auto r = dynamics::fly_at(s, reference, inputs, x);
  if (r.status != dynamics::IntegrationStatus::kSuccess) {
    throw std::runtime_error(r.message.empty() ? dynamics::to_string(r.status) : r.message);
  }
  return r;
}

Eigen::VectorXd ranges(const dynamics::FlightResult& r) {
  return Eigen::Vector2d(r.range_alpha_deg, r.range_beta_deg);
}

}  // namespace

const std::vector<std::string>& flight_outputs() {
  static const std::vector<std::string> names{"range_alpha_deg", "range_beta_deg"};
  return names;
}

const std::vector<std::string>& extremes_outputs() {
  static const std::vector<std::string> names{"range_alpha_deg", "range_beta_deg",
                                              "t_max_alpha_s",   "t_min_alpha_s",
                                              "t_max_beta_s",    "t_min_beta_s"};
  return names;
}

uq::Model flight_model(const dynamics::FlightScenario& scenario, std::vector<std::string> inputs) {
  check_inputs(inputs);
  auto s = std::make_shared<const dynamics::FlightScenario>(scenario);
  auto reference = std::make_shared<const dynamics::Reference>(scenario.reference());
  auto names = std::make_shared<const std::vector<std::string>>(std::move(inputs));
  return [s, reference, names](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return ranges(fly(*s, *reference, *names, x));
  };
}

ShapedModel shaped_flight_model(const dynamics::FlightScenario& scenario,
                                std::vector<std::string> inputs) {
  check_inputs(inputs);
  auto s = std::make_shared<const dynamics::FlightScenario>(scenario);
  auto names = std::make_shared<const std::vector<std::string>>(std::move(inputs));
  return [s, names](const dynamics::Shaper& shaper, const Eigen::Ref<const Eigen::VectorXd>& x) {
    const dynamics::FlightScenario shaped = s->with_shaper(shaper);
    return ranges(fly(shaped, shaped.reference(), *names, x));
  };
}

namespace {

// shaped_peaks_model()'s outputs of flight r; with its sensitivities (r is
// sens->flight) also their columns (range_ and peak_sensitivity_column).
Eigen::VectorXd encode_peaks(const dynamics::FlightResult& r,
                             const dynamics::FlightSensitivity* sens = nullptr) {
  constexpr std::size_t K = kPeakCandidates;
  constexpr auto kColumns = static_cast<Eigen::Index>(kPeakColumns);
  const Eigen::Index k = sens ? sens->range_alpha_gradient.size() : 0;
  // Pads are (t, value) = (-1, 0): the batch evaluator takes a non-finite
  // output for a failed flight.
  Eigen::VectorXd y = Eigen::VectorXd::Zero(kColumns + (sens ? (2 + 4 * K) * k : 0));
  for (Eigen::Index i = 2; i < kColumns; i += 2) y(i) = kNoPeak;
  y.head<2>() = ranges(r);
  if (sens) {
    y.segment(range_sensitivity_column(0, 0, k), k) = sens->range_alpha_gradient;
    y.segment(range_sensitivity_column(1, 0, k), k) = sens->range_beta_gradient;
  }
  Eigen::Index at = 2, slot = 0;
  const std::vector<Eigen::VectorXd>* gradients[] = {
      sens ? &sens->alpha_extremes_gradient : nullptr,
      sens ? &sens->beta_extremes_gradient : nullptr};
  int angle = 0;
  for (const auto* record : {&r.alpha_extremes, &r.beta_extremes}) {
    for (const int side : {1, -1}) {
      std::vector<std::size_t> c;  // indices into the record
      for (std::size_t e = 0; e < record->size(); ++e) {
        if ((*record)[e].kind == 0 || (*record)[e].kind == side) c.push_back(e);
      }
      const std::size_t n = std::min(K, c.size());
      std::partial_sort(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(n), c.end(),
                        [&](std::size_t a, std::size_t b) {
                          return side * (*record)[a].value_deg > side * (*record)[b].value_deg;
                        });
      for (std::size_t j = 0; j < n; ++j) {
        y(at + 2 * static_cast<Eigen::Index>(j)) = (*record)[c[j]].t;
        y(at + 2 * static_cast<Eigen::Index>(j) + 1) = (*record)[c[j]].value_deg;
        if (sens) {
          y.segment(peak_sensitivity_column(slot + static_cast<Eigen::Index>(j), 0, k), k) =
              (*gradients[angle])[c[j]];
        }
      }
      at += static_cast<Eigen::Index>(2 * K);
      slot += static_cast<Eigen::Index>(K);
    }
    ++angle;
  }
  return y;
}

}  // namespace

ShapedModel shaped_peaks_model(const dynamics::FlightScenario& scenario,
                               std::vector<std::string> inputs) {
  check_inputs(inputs);
  auto s = std::make_shared<dynamics::FlightScenario>(scenario);
  s->options.record_extremes = true;
  auto names = std::make_shared<const std::vector<std::string>>(std::move(inputs));
  return [s, names](const dynamics::Shaper& shaper,
                    const Eigen::Ref<const Eigen::VectorXd>& x) {
    const dynamics::FlightScenario shaped = s->with_shaper(shaper);
    return encode_peaks(fly(shaped, shaped.reference(), *names, x));
  };
}

ShapedModel shaped_peaks_sensitivity_model(const dynamics::FlightScenario& scenario,
                                           std::vector<std::string> inputs,
                                           Eigen::MatrixXd directions) {
  check_inputs(inputs);
  if (!dynamics::is_shaped_step(scenario.reference())) {
    throw std::invalid_argument(
        "reference: expected a shaped step for the flight sensitivities (the mission is "
        "not one piece at rest)");
  }
  auto s = std::make_shared<dynamics::FlightScenario>(scenario);
  s->options.record_extremes = true;
  auto names = std::make_shared<const std::vector<std::string>>(std::move(inputs));
  auto d = std::make_shared<const Eigen::MatrixXd>(std::move(directions));
  return [s, names, d](const dynamics::Shaper& shaper,
                       const Eigen::Ref<const Eigen::VectorXd>& x) {
    const dynamics::FlightScenario shaped = s->with_shaper(shaper);
    const dynamics::FlightSensitivity fs =
        dynamics::fly_sensitivity_at(shaped, shaped.reference(), *names, x, *d);
    if (fs.flight.status != dynamics::IntegrationStatus::kSuccess) {
      throw std::runtime_error(fs.flight.message.empty() ? dynamics::to_string(fs.flight.status)
                                                         : fs.flight.message);
    }
    return encode_peaks(fs.flight, &fs);
  };
}

uq::Model extremes_flight_model(dynamics::FlightScenario scenario, std::vector<std::string> inputs,
                                double trace_interval) {
  if (!(trace_interval > 0.0)) {
    throw std::invalid_argument("trace_interval = " + dynamics::detail::fmt(trace_interval) +
                                ": expected > 0 s");
  }
  check_inputs(inputs);
  scenario.options.trace_interval = trace_interval;
  auto s = std::make_shared<const dynamics::FlightScenario>(scenario);
  auto ref = std::make_shared<const dynamics::Reference>(scenario.reference());
  auto names = std::make_shared<const std::vector<std::string>>(std::move(inputs));
  return [s, ref, names](const Eigen::Ref<const Eigen::VectorXd>& x) {
    const auto r = fly(*s, *ref, *names, x);
    auto arg = [&](const std::vector<double>& v, bool max) {
      std::size_t k = 0;
      for (std::size_t i = 1; i < v.size(); ++i) {
        if (max ? v[i] > v[k] : v[i] < v[k]) k = i;
      }
      return r.trace.t[k];
    };
    Eigen::VectorXd y(6);
    y << r.range_alpha_deg, r.range_beta_deg, arg(r.trace.alpha_deg, true),
        arg(r.trace.alpha_deg, false), arg(r.trace.beta_deg, true), arg(r.trace.beta_deg, false);
    return y;
  };
}

}  // namespace gsashape::design
