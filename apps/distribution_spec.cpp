#include "apps/distribution_spec.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "apps/cli.hpp"
#include "apps/format.hpp"

namespace gsashape::app {

uq::Distribution parse_distribution(const std::string& field, const std::string& text) {
  const std::string prefix = field + " = \"" + text + "\": ";
  const auto parts = split(text, ':');
  const std::string& kind = parts[0];
  struct Form {
    const char* name;
    std::size_t params;
    const char* usage;
  };
  static const Form kForms[] = {{"uniform", 2, "uniform:LO:HI"},
                                {"normal", 2, "normal:MU:SIGMA"},
                                {"truncnormal", 4, "truncnormal:MU:SIGMA:LO:HI"},
                                {"lognormal", 2, "lognormal:MU:SIGMA"},
                                {"beta", 4, "beta:A:B:LO:HI"},
                                {"gamma", 2, "gamma:SHAPE:SCALE"}};
  const Form* form = nullptr;
  for (const auto& f : kForms) {
    if (kind == f.name) form = &f;
  }
  if (form == nullptr) {
    throw UsageError(prefix +
                     "expected uniform:LO:HI, normal:MU:SIGMA, truncnormal:MU:SIGMA:LO:HI, "
                     "lognormal:MU:SIGMA, beta:A:B:LO:HI or gamma:SHAPE:SCALE");
  }
  if (parts.size() != form->params + 1) {
    throw UsageError(prefix + "expected " + form->usage + " (" + std::to_string(form->params) +
                     " numbers)");
  }
  std::vector<double> p;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string& t = parts[i];
    char* end = nullptr;
    const double v = t.empty() ? NAN : std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || std::isnan(v)) {
      throw UsageError(prefix + "parameter " + std::to_string(i) + " \"" + t +
                       "\" is not a number; expected " + form->usage);
    }
    p.push_back(v);
  }
  try {
    if (kind == "uniform") return uq::Distribution::uniform(p[0], p[1]);
    if (kind == "normal") return uq::Distribution::normal(p[0], p[1]);
    if (kind == "truncnormal") return uq::Distribution::truncated_normal(p[0], p[1], p[2], p[3]);
    if (kind == "lognormal") return uq::Distribution::lognormal(p[0], p[1]);
    if (kind == "beta") return uq::Distribution::beta(p[0], p[1], p[2], p[3]);
    return uq::Distribution::gamma(p[0], p[1]);
  } catch (const std::invalid_argument& e) {
    throw UsageError(prefix + e.what());
  }
}

}  // namespace gsashape::app
