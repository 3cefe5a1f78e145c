#include "shaping/design/problem_text.hpp"

#include <stdexcept>

#include "shaping/design/flight_model.hpp"
#include "uq/format.hpp"

namespace gsashape::design {
namespace {

std::size_t output_index(const std::string& field, const std::string& s) {
  if (s == "alpha" || s == "range_alpha_deg" || s == "a") return 0;
  if (s == "beta" || s == "range_beta_deg" || s == "b") return 1;
  throw std::invalid_argument(field + " output = \"" + s + "\": expected alpha or beta");
}

// An input by its name among `inputs`; m and L are the paper's symbols.
std::size_t input_index(const std::string& field, const std::string& s,
                        const std::vector<std::string>& inputs) {
  const std::string name = s == "m" ? "mass" : (s == "L" || s == "l") ? "length" : s;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (inputs[i] == name) return i;
  }
  std::string choices;
  for (const auto& n : inputs) choices += (choices.empty() ? "" : ", ") + n;
  throw std::invalid_argument(field + " input = \"" + s +
                              "\": expected one of the uncertain inputs (" + choices +
                              "; m and L for mass and length)");
}

}  // namespace

StatisticRef parse_statistic(const std::string& field, const std::string& text,
                             const std::vector<std::string>& inputs) {
  using K = StatisticRef::Kind;
  const auto parts = uq::split(text, ':');
  StatisticRef r;
  const std::string& kind = parts[0];
  const bool indexed = kind == "sobol_first" || kind == "sobol_total" || kind == "shapley";
  if (parts.size() != (indexed ? 3u : 2u)) {
    throw std::invalid_argument(field + " = \"" + text +
                                "\": expected KIND:OUTPUT (mean, std, variance, qP) "
                                "or KIND:INPUT:OUTPUT (sobol_first, sobol_total, shapley)");
  }
  if (kind == "mean") {
    r.kind = K::kMean;
  } else if (kind == "std") {
    r.kind = K::kStd;
  } else if (kind == "variance") {
    r.kind = K::kVariance;
  } else if (kind == "sobol_first") {
    r.kind = K::kSobolFirst;
  } else if (kind == "sobol_total") {
    r.kind = K::kSobolTotal;
  } else if (kind == "shapley") {
    r.kind = K::kShapley;
  } else if (kind.size() > 1 && kind[0] == 'q') {
    r.kind = K::kQuantile;
    r.p = uq::parse_number(field + " quantile level", kind.substr(1));
    if (!(r.p > 0.0 && r.p < 1.0)) {
      throw std::invalid_argument(field + " = \"" + text +
                                  "\": expected a quantile level 0 < P < 1");
    }
  } else {
    throw std::invalid_argument(
        field + " kind = \"" + kind +
        "\": expected mean, std, variance, qP, sobol_first, sobol_total or shapley");
  }
  if (indexed) r.input = input_index(field, parts[1], inputs);
  r.output = output_index(field, parts.back());
  return r;
}

std::vector<ObjectiveTerm> parse_objective(const std::string& field, const std::string& text,
                                           const std::vector<std::string>& inputs) {
  std::vector<ObjectiveTerm> terms;
  for (const auto& item : uq::split(text, ',')) {
    ObjectiveTerm t;
    std::string stat = item;
    if (const auto star = item.find('*'); star != std::string::npos) {
      t.weight = uq::parse_number(field + " weight", item.substr(0, star));
      stat = item.substr(star + 1);
    }
    t.statistic = parse_statistic(field, stat, inputs);
    terms.push_back(t);
  }
  return terms;
}

DesignConstraint parse_constraint(const std::string& field, const std::string& text,
                                  const std::vector<std::string>& inputs) {
  const auto le = text.find("<="), ge = text.find(">=");
  if ((le == std::string::npos) == (ge == std::string::npos)) {
    throw std::invalid_argument(field + " = \"" + text +
                                "\": expected STATISTIC<=LIMIT or STATISTIC>=LIMIT");
  }
  const auto pos = le != std::string::npos ? le : ge;
  DesignConstraint c;
  c.statistic = parse_statistic(field, text.substr(0, pos), inputs);
  c.upper = le != std::string::npos;
  c.limit = uq::parse_number(field + " limit", text.substr(pos + 2));
  c.name = describe(c.statistic, inputs, flight_outputs()) + (c.upper ? " <= " : " >= ") +
           text.substr(pos + 2);
  return c;
}

DesignConstraint parse_shapley_limit(const std::string& field, const std::string& text,
                                     const std::vector<std::string>& inputs) {
  const auto parts = uq::split(text, ':');
  if (parts.size() != 3) {
    throw std::invalid_argument(field + " = \"" + text +
                                "\": expected INPUT:OUTPUT:MAX, e.g. L:alpha:0.85");
  }
  return parse_constraint(field, "shapley:" + parts[0] + ":" + parts[1] + "<=" + parts[2], inputs);
}

}  // namespace gsashape::design
