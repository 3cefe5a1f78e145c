#include "dynamics/reference.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dynamics/format.hpp"

namespace gsashape::dynamics {
namespace {

using detail::fmt;

std::string indexed(const char* field, std::size_t i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

void require_finite(const std::string& field, double v) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument(field + " = " + fmt(v) + ": expected a finite value");
  }
}

void require_finite(const std::string& field, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) require_finite(field + "[" + std::to_string(i) + "]", v[i]);
}

}  // namespace

Reference Reference::from_pieces(const Eigen::Vector3d& initial, std::vector<Piece> pieces,
                                 const Shaper& shaper) {
  require_finite("reference.initial_position", initial);
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    require_finite(indexed("reference.pieces", k) + ".start", pieces[k].start);
    require_finite(indexed("reference.pieces", k) + ".position", pieces[k].position);
    require_finite(indexed("reference.pieces", k) + ".velocity", pieces[k].velocity);
    if (k > 0 && !(pieces[k].start > pieces[k - 1].start)) {
      throw std::invalid_argument(indexed("reference.pieces", k) +
                                  ".start = " + fmt(pieces[k].start) + ": expected > " +
                                  fmt(pieces[k - 1].start) + " (strictly increasing)");
    }
  }
  Reference r;
  r.initial_ = initial;
  r.pieces_ = std::move(pieces);
  r.shaper_ = shaper;
  return r;
}

Reference Reference::step(const Eigen::Vector3d& p0, const Eigen::Vector3d& pf, double t_step,
                          const Shaper& shaper) {
  require_finite("reference.step_time", t_step);
  require_finite("reference.final_position", pf);
  return from_pieces(p0, {Piece{t_step, pf, Eigen::Vector3d::Zero()}}, shaper);
}

Reference Reference::paper_step(const Shaper& shaper) {
  return step(Eigen::Vector3d::Zero(), Eigen::Vector3d(2.0, 4.0, 10.0), 0.0, shaper);
}

Reference Reference::velocity_pulse(const Eigen::Vector3d& velocity, double duration,
                                    const Eigen::Vector3d& p0, double t_start,
                                    const Shaper& shaper) {
  if (!(std::isfinite(duration) && duration > 0.0)) {
    throw std::invalid_argument("reference.pulse_duration = " + fmt(duration) +
                                ": expected a finite value > 0");
  }
  require_finite("reference.pulse_velocity", velocity);
  require_finite("reference.pulse_start", t_start);
  return from_pieces(p0,
                     {Piece{t_start, p0, velocity},
                      Piece{t_start + duration, p0 + velocity * duration, Eigen::Vector3d::Zero()}},
                     shaper);
}

namespace {
void check_knots(const std::vector<double>& times, const std::vector<Eigen::Vector3d>& positions) {
  if (times.empty()) {
    throw std::invalid_argument("reference.knot_times has 0 entries: expected at least 1");
  }
  if (times.size() != positions.size()) {
    throw std::invalid_argument("reference.knot_positions has " + std::to_string(positions.size()) +
                                " entries: expected " + std::to_string(times.size()) +
                                " (one per knot time)");
  }
  for (std::size_t k = 0; k < times.size(); ++k) {
    require_finite(indexed("reference.knot_times", k), times[k]);
    require_finite(indexed("reference.knot_positions", k), positions[k]);
    if (k > 0 && !(times[k] > times[k - 1])) {
      throw std::invalid_argument(indexed("reference.knot_times", k) + " = " + fmt(times[k]) +
                                  ": expected > " + indexed("reference.knot_times", k - 1) + " = " +
                                  fmt(times[k - 1]) + " (strictly increasing)");
    }
  }
}
}  // namespace

Reference Reference::piecewise_linear(const std::vector<double>& times,
                                      const std::vector<Eigen::Vector3d>& positions,
                                      const Shaper& shaper) {
  check_knots(times, positions);
  std::vector<Piece> pieces;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const Eigen::Vector3d v =
        k + 1 < times.size()
            ? Eigen::Vector3d((positions[k + 1] - positions[k]) / (times[k + 1] - times[k]))
            : Eigen::Vector3d::Zero();
    pieces.push_back(Piece{times[k], positions[k], v});
  }
  return from_pieces(positions.front(), std::move(pieces), shaper);
}

Reference Reference::piecewise_constant(const std::vector<double>& times,
                                        const std::vector<Eigen::Vector3d>& positions,
                                        const Shaper& shaper) {
  check_knots(times, positions);
  std::vector<Piece> pieces;
  for (std::size_t k = 0; k < times.size(); ++k) {
    pieces.push_back(Piece{times[k], positions[k], Eigen::Vector3d::Zero()});
  }
  return from_pieces(positions.front(), std::move(pieces), shaper);
}

Reference::Command Reference::evaluate_base(double t) const {
  // Last piece with start <= t (pieces are few, a linear scan is fastest).
  const Piece* active = nullptr;
  for (const Piece& piece : pieces_) {
    if (piece.start <= t)
      active = &piece;
    else
      break;
  }
  if (active == nullptr) return Command{initial_, Eigen::Vector3d::Zero()};
  return Command{active->position + active->velocity * (t - active->start), active->velocity};
}

Reference::Command Reference::evaluate(double t) const {
  Command c{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const std::vector<double>& times = shaper_.times();
  const std::vector<double>& amplitudes = shaper_.amplitudes();
  for (std::size_t i = 0; i < times.size(); ++i) {
    const Command b = evaluate_base(t - times[i]);
    c.position += amplitudes[i] * b.position;
    c.velocity += amplitudes[i] * b.velocity;
  }
  return c;
}

Reference::AffineCommand Reference::affine_on(double t_begin, double t_end) const {
  const double t_mid = 0.5 * (t_begin + t_end);
  const Command c = evaluate(t_mid);
  return AffineCommand{t_mid, c.position, c.velocity};
}

std::vector<double> Reference::discontinuities(double t_end) const {
  std::vector<double> out;
  for (double ti : shaper_.times()) {
    for (const Piece& piece : pieces_) {
      const double t = piece.start + ti;
      if (t >= 0.0 && t <= t_end) out.push_back(t);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

double Reference::last_discontinuity() const {
  if (pieces_.empty()) return 0.0;
  const std::vector<double>& times = shaper_.times();
  return pieces_.back().start + *std::max_element(times.begin(), times.end());
}

}  // namespace gsashape::dynamics
