#include "apps/flight_model.hpp"

#include <memory>
#include <stdexcept>

namespace gsashape::app {
namespace {
Eigen::VectorXd fly(const FlightSetup& s, const dynamics::Reference& reference,
                    const Eigen::Ref<const Eigen::VectorXd>& x) {
  dynamics::PlantParams plant = s.plant;
  plant.payload_mass = x(0);
  plant.cable_length = x(1);
  const auto r = dynamics::simulate_flight(plant, s.controller, reference, s.options);
  if (r.status != dynamics::IntegrationStatus::kSuccess) {
    throw std::runtime_error(r.message.empty() ? dynamics::to_string(r.status) : r.message);
  }
  return Eigen::Vector2d(r.range_alpha_deg, r.range_beta_deg);
}
}  // namespace

uq::Model flight_model(const FlightSetup& setup) {
  auto s = std::make_shared<const FlightSetup>(setup);
  auto reference = std::make_shared<const dynamics::Reference>(setup.reference());
  return [s, reference](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return fly(*s, *reference, x);
  };
}

shaping::ShapedModel shaped_flight_model(const FlightSetup& setup) {
  auto s = std::make_shared<const FlightSetup>(setup);
  return [s](const dynamics::ImpulseSequence& shaper, const Eigen::Ref<const Eigen::VectorXd>& x) {
    FlightSetup shaped = *s;
    shaped.shaper = shaper;
    return fly(shaped, shaped.reference(), x);
  };
}

}  // namespace gsashape::app
