// A downstream program built against the installed package: it designs the
// classic robust shaper for the paper's modes and flies it for 2 s.
#include <cstdio>

#include "dynamics/flight.hpp"
#include "shaping/classic.hpp"
#include "shaping/design/optimizer.hpp"
#include "surrogate/study/study.hpp"
#include "surrogate/polynomials.hpp"
#include "uq/distribution.hpp"

int main() {
  using namespace gsashape;
  const auto robust = shaping::cascade_modes({{0.56294, 0.033}, {0.49667, 0.0711}}, shaping::zvd);
  dynamics::FlightOptions options;
  options.duration = 2.0;
  const auto flight =
      dynamics::simulate_flight(dynamics::PlantParams{}, dynamics::ControllerParams{},
                                dynamics::Reference::paper_step(robust), options);
  const auto legendre = surrogate::OrthonormalFamily::from_germ(uq::Distribution::uniform(0.2, 1.0).germ());
  std::printf("robust shaper: %zu impulses; 2-s flight: %s, R_alpha = %.3f deg; P_1(1) = %.4f\n",
              robust.size(), dynamics::to_string(flight.status).c_str(), flight.range_alpha_deg,
              legendre.evaluate(1.0, 1)(1));
  return flight.status == dynamics::IntegrationStatus::kSuccess && robust.size() == 9 ? 0 : 1;
}
