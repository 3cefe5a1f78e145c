#include "uq/distribution_text.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "uq/format.hpp"

namespace gsashape::uq {
namespace {

struct Form {
  const char* name;
  std::size_t params;
  const char* usage;
};
constexpr Form kForms[] = {{"uniform", 2, "uniform:LO:HI"},
                           {"normal", 2, "normal:MU:SIGMA"},
                           {"truncnormal", 4, "truncnormal:MU:SIGMA:LO:HI"},
                           {"lognormal", 2, "lognormal:MU:SIGMA"},
                           {"beta", 4, "beta:A:B:LO:HI"},
                           {"gamma", 2, "gamma:SHAPE:SCALE"}};

}  // namespace

Distribution parse_distribution(const std::string& text) {
  const auto parts = split(text, ':');
  const std::string& kind = parts[0];
  const Form* form = nullptr;
  for (const auto& f : kForms) {
    if (kind == f.name) form = &f;
  }
  if (form == nullptr) {
    throw std::invalid_argument(
        "expected uniform:LO:HI, normal:MU:SIGMA, truncnormal:MU:SIGMA:LO:HI, "
        "lognormal:MU:SIGMA, beta:A:B:LO:HI or gamma:SHAPE:SCALE");
  }
  if (parts.size() != form->params + 1) {
    throw std::invalid_argument(std::string("expected ") + form->usage + " (" +
                                std::to_string(form->params) + " numbers)");
  }
  std::vector<double> p;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string& t = parts[i];
    char* end = nullptr;
    const double v = t.empty() ? NAN : std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || std::isnan(v)) {
      throw std::invalid_argument("parameter " + std::to_string(i) + " \"" + t +
                                  "\" is not a number; expected " + form->usage);
    }
    p.push_back(v);
  }
  if (kind == "uniform") return Distribution::uniform(p[0], p[1]);
  if (kind == "normal") return Distribution::normal(p[0], p[1]);
  if (kind == "truncnormal") return Distribution::truncated_normal(p[0], p[1], p[2], p[3]);
  if (kind == "lognormal") return Distribution::lognormal(p[0], p[1]);
  if (kind == "beta") return Distribution::beta(p[0], p[1], p[2], p[3]);
  return Distribution::gamma(p[0], p[1]);
}

}  // namespace gsashape::uq
