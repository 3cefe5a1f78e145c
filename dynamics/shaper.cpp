#include "dynamics/shaper.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "dynamics/format.hpp"

namespace gsashape::dynamics {
namespace {

using detail::fmt;

[[noreturn]] void fail(const std::string& field, const std::string& value,
                       const std::string& expected) {
  throw std::invalid_argument("shaper " + field + " = " + value + ": expected " + expected);
}

// The constructor's checks: "shaper times[1] = ...".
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

std::string indexed(const char* field, std::size_t i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

void require_finite(const std::string& field, double v) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument(field + " = " + fmt(v) + ": expected a finite value");
  }
}

// from_keys' checks: "shaper.times[1] = ..."; no impulses at all pass.
void validate_keys(const std::vector<double>& times, const std::vector<double>& amplitudes) {
  if (times.size() != amplitudes.size()) {
    throw std::invalid_argument("shaper.amplitudes has " + std::to_string(amplitudes.size()) +
                                " entries: expected " + std::to_string(times.size()) +
                                " (one per entry of shaper.times)");
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    require_finite(indexed("shaper.times", i), times[i]);
    require_finite(indexed("shaper.amplitudes", i), amplitudes[i]);
    if (i == 0 && times[0] < 0.0) {
      throw std::invalid_argument("shaper.times[0] = " + fmt(times[0]) + ": expected >= 0");
    }
    if (i > 0 && times[i] < times[i - 1]) {
      throw std::invalid_argument(indexed("shaper.times", i) + " = " + fmt(times[i]) +
                                  ": expected >= " + indexed("shaper.times", i - 1) + " = " +
                                  fmt(times[i - 1]) + " (non-decreasing)");
    }
    sum += amplitudes[i];
  }
  if (!times.empty() && !(std::abs(sum - 1.0) <= kAmplitudeSumTolerance)) {
    throw std::invalid_argument("shaper.amplitudes sum to " + fmt(sum) + ": expected 1 within " +
                                fmt(kAmplitudeSumTolerance));
  }
}

}  // namespace

Shaper::Shaper() : times_{0.0}, amplitudes_{1.0} {}

Shaper::Shaper(std::vector<double> times, std::vector<double> amplitudes)
    : times_(std::move(times)), amplitudes_(std::move(amplitudes)) {
  validate(times_, amplitudes_);
}

Shaper Shaper::from_keys(std::vector<double> times, std::vector<double> amplitudes) {
  validate_keys(times, amplitudes);
  if (times.empty()) return Shaper();
  // The constructor accepts every non-empty shaper that passed.
  return Shaper(std::move(times), std::move(amplitudes));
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

}  // namespace gsashape::dynamics
