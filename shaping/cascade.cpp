#include "shaping/cascade.hpp"

#include <algorithm>
#include <utility>

namespace gsashape::shaping {

dynamics::Shaper cascade(const dynamics::Shaper& a, const dynamics::Shaper& b,
                         double merge_tolerance) {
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
  return dynamics::Shaper(std::move(t), std::move(amp)).merged(merge_tolerance);
}

dynamics::Shaper cascade(const std::vector<dynamics::Shaper>& shapers, double merge_tolerance) {
  dynamics::Shaper result;
  for (const dynamics::Shaper& s : shapers) result = cascade(result, s, merge_tolerance);
  return result;
}

}  // namespace gsashape::shaping
