#include "shaping/shaper.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "dynamics/format.hpp"

namespace gsashape::shaping {
namespace {

using dynamics::detail::fmt;

[[noreturn]] void fail(const std::string& field, const std::string& value,
                       const std::string& expected) {
  throw std::invalid_argument("shaper " + field + " = " + value + ": expected " + expected);
}

void validate(const std::vector<double>& times, const std::vector<double>& amplitudes) {
  if (times.empty()) fail("times", "[]", "at least one impulse");
  if (times.size() != amplitudes.size()) {
    fail("amplitudes", std::to_string(amplitudes.size()) + " values",
         std::to_string(times.size()) + " values, one per time");
  }
  for (std::size_t i = 0; i < times.size(); ++i) {
    const std::string ti = "times[" + std::to_string(i) + "]";
    if (!std::isfinite(times[i])) fail(ti, fmt(times[i]), "a finite time [s]");
    if (times[i] < 0.0) fail(ti, fmt(times[i]), "a time >= 0 s");
    if (i > 0 && times[i] < times[i - 1]) {
      fail(ti, fmt(times[i]),
           "times non-decreasing (times[" + std::to_string(i - 1) + "] = " + fmt(times[i - 1]) +
               ")");
    }
    if (!std::isfinite(amplitudes[i])) {
      fail("amplitudes[" + std::to_string(i) + "]", fmt(amplitudes[i]), "a finite amplitude");
    }
  }
  const double sum = std::accumulate(amplitudes.begin(), amplitudes.end(), 0.0);
  if (!(std::abs(sum - 1.0) <= kAmplitudeSumTolerance)) {
    fail("sum of amplitudes", fmt(sum), "1 within " + fmt(kAmplitudeSumTolerance));
  }
}

}  // namespace

Shaper::Shaper() : times_{0.0}, amplitudes_{1.0} {}

Shaper::Shaper(std::vector<double> times, std::vector<double> amplitudes)
    : times_(std::move(times)), amplitudes_(std::move(amplitudes)) {
  validate(times_, amplitudes_);
}

Shaper Shaper::merged(double tolerance) const {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    throw std::invalid_argument("merge tolerance = " + fmt(tolerance) +
                                ": expected a finite time >= 0 s");
  }
  std::vector<double> t, a;
  for (std::size_t i = 0; i < times_.size(); ++i) {
    // Compare with the group's first time so groups cannot chain beyond tolerance.
    if (!t.empty() && times_[i] - t.back() <= tolerance) {
      a.back() += amplitudes_[i];
    } else {
      t.push_back(times_[i]);
      a.push_back(amplitudes_[i]);
    }
  }
  return Shaper(std::move(t), std::move(a));
}

dynamics::ImpulseSequence to_impulse_sequence(const Shaper& shaper) {
  return dynamics::ImpulseSequence{shaper.times(), shaper.amplitudes()};
}

Shaper from_impulse_sequence(const dynamics::ImpulseSequence& sequence) {
  if (sequence.times.empty() && sequence.amplitudes.empty()) return Shaper();
  return Shaper(sequence.times, sequence.amplitudes);
}

Shaper cascade(const Shaper& a, const Shaper& b, double merge_tolerance) {
  struct Impulse {
    double t, a;
  };
  std::vector<Impulse> all;
  all.reserve(a.size() * b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) {
      all.push_back({a.times()[i] + b.times()[j], a.amplitudes()[i] * b.amplitudes()[j]});
    }
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const Impulse& x, const Impulse& y) { return x.t < y.t; });
  std::vector<double> t(all.size()), amp(all.size());
  for (std::size_t k = 0; k < all.size(); ++k) {
    t[k] = all[k].t;
    amp[k] = all[k].a;
  }
  return Shaper(std::move(t), std::move(amp)).merged(merge_tolerance);
}

Shaper cascade(const std::vector<Shaper>& shapers, double merge_tolerance) {
  Shaper result;
  for (const Shaper& s : shapers) result = cascade(result, s, merge_tolerance);
  return result;
}

}  // namespace gsashape::shaping
