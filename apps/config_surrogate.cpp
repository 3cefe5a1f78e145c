#include "apps/config_surrogate.hpp"

#include <cmath>
#include <cstdint>

#include "apps/cli.hpp"
#include "apps/config.hpp"
#include "apps/distribution_spec.hpp"

namespace gsashape::app {
namespace {

void read_pce(const ConfigTable& t, PceConfig& c) {
  t.get("nodes", c.nodes);
  t.get("method", c.method);
  t.get("degree", c.degree);
  t.get("qnorm", c.qnorm);
  t.get("solver", c.solver);
}

const ConfigSection<PceConfig> kPce{"pce", &read_pce};

constexpr const char* kFormat = "gsashape-pce/1";

// Bounds of a model file, far above any fit gsashape makes (degree <= 60,
// a few thousand terms) and low enough that evaluating it stays cheap.
constexpr std::uint64_t kMaxModelDegree = 200;
constexpr std::size_t kMaxModelTerms = 100000;

nlohmann::json family_json(const surrogate::OrthonormalFamily& f) {
  using K = surrogate::OrthonormalFamily::Kind;
  switch (f.kind()) {
    case K::kLegendre:
      return {{"family", "legendre"}};
    case K::kHermite:
      return {{"family", "hermite"}};
    case K::kLaguerre:
      return {{"family", "laguerre"}, {"alpha", f.alpha()}};
    case K::kJacobi:
      return {{"family", "jacobi"}, {"alpha", f.alpha()}, {"beta", f.beta()}};
    case K::kTabulated:
      return {{"family", "tabulated"}, {"a", f.tabulated_a()}, {"b", f.tabulated_b()}};
  }
  return {};
}

}  // namespace

surrogate::QrBackend parse_solver(const std::string& solver) {
  try {
    return surrogate::qr_backend_from_string(solver);
  } catch (const std::invalid_argument&) {
    throw UsageError("--solver = " + solver + ": expected auto, householder, colpiv or spqr");
  }
}

nlohmann::json model_to_json(const SavedModel& model) {
  nlohmann::json j{{"format", kFormat},
                   {"inputs", nlohmann::json::array()},
                   {"outputs", nlohmann::json::array()}};
  const auto& families = model.outputs.front().expansion.basis().families();
  for (std::size_t i = 0; i < model.inputs.size(); ++i) {
    nlohmann::json in = family_json(families[i]);
    in["name"] = model.input_names[i];
    in["distribution"] = model.inputs[i].describe();
    j["inputs"].push_back(in);
  }
  for (const auto& o : model.outputs) {
    const auto& e = o.expansion;
    nlohmann::json out{
        {"name", o.name},
        {"method", o.method},
        {"degree", o.degree},
        {"loo_error", o.loo_error},
        {"indices", e.basis().indices().indices()},
        {"coefficients", std::vector<double>(e.coefficients().data(),
                                             e.coefficients().data() + e.coefficients().size())}};
    j["outputs"].push_back(out);
  }
  return j;
}

SavedModel model_from_json(const nlohmann::json& j, const std::string& source) {
  auto fail = [&](const std::string& key, const std::string& what) -> UsageError {
    return UsageError(source + ": " + key + ": expected " + what);
  };
  // Type first: value() throws a raw type_error for a "format" that is not a
  // string (found by tests/fuzz/fuzz_model_json).
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() ||
      j["format"].get<std::string>() != kFormat) {
    throw fail("format", std::string("\"") + kFormat + "\"");
  }
  SavedModel m;
  std::vector<surrogate::OrthonormalFamily> families;
  if (!j.contains("inputs") || !j["inputs"].is_array() || j["inputs"].empty()) {
    throw fail("inputs", "a non-empty array");
  }
  for (std::size_t i = 0; i < j["inputs"].size(); ++i) {
    const auto& in = j["inputs"][i];
    const std::string key = "inputs[" + std::to_string(i) + "]";
    if (!in.is_object() || !in.contains("name") || !in["name"].is_string() ||
        !in.contains("distribution") || !in["distribution"].is_string() || !in.contains("family") ||
        !in["family"].is_string()) {
      throw fail(key, "an object with string name, distribution and family");
    }
    m.input_names.push_back(in["name"].get<std::string>());
    m.inputs.push_back(parse_distribution(source + ": " + key + ".distribution",
                                          in["distribution"].get<std::string>()));
    const std::string fam = in["family"].get<std::string>();
    auto num = [&](const char* k) {
      if (!in.contains(k) || !in[k].is_number()) throw fail(key + "." + k, "a number");
      return in[k].get<double>();
    };
    try {
      if (fam == "legendre") {
        families.push_back(surrogate::OrthonormalFamily::legendre());
      } else if (fam == "hermite") {
        families.push_back(surrogate::OrthonormalFamily::hermite());
      } else if (fam == "laguerre") {
        families.push_back(surrogate::OrthonormalFamily::laguerre(num("alpha")));
      } else if (fam == "jacobi") {
        families.push_back(surrogate::OrthonormalFamily::jacobi(num("alpha"), num("beta")));
      } else if (fam == "tabulated") {
        families.push_back(surrogate::OrthonormalFamily::tabulated(
            in.at("a").get<std::vector<double>>(), in.at("b").get<std::vector<double>>()));
      } else {
        throw fail(key + ".family", "legendre, hermite, laguerre, jacobi or tabulated");
      }
    } catch (const nlohmann::json::exception&) {
      throw fail(key, "numeric arrays a and b");
    } catch (const std::invalid_argument& e) {
      if (dynamic_cast<const UsageError*>(&e)) throw;
      throw fail(key, std::string("valid family parameters (") + e.what() + ")");
    }
  }
  if (!j.contains("outputs") || !j["outputs"].is_array() || j["outputs"].empty()) {
    throw fail("outputs", "a non-empty array");
  }
  const std::size_t d = families.size();
  for (std::size_t k = 0; k < j["outputs"].size(); ++k) {
    const auto& o = j["outputs"][k];
    const std::string key = "outputs[" + std::to_string(k) + "]";
    if (!o.is_object()) throw fail(key, "an object");
    // Checked before any conversion: nlohmann turns -1 into an unsigned 4294967295.
    if (o.contains("degree") && !(o["degree"].is_number_unsigned() &&
                                  o["degree"].get<std::uint64_t>() <= kMaxModelDegree)) {
      throw fail(key + ".degree = " + o["degree"].dump(),
                 "an integer 0 .. " + std::to_string(kMaxModelDegree));
    }
    if (o.contains("indices") && o["indices"].is_array()) {
      if (o["indices"].size() > kMaxModelTerms) {
        throw fail(key + ".indices", "at most " + std::to_string(kMaxModelTerms) + " terms");
      }
      for (std::size_t t = 0; t < o["indices"].size(); ++t) {
        const auto& alpha = o["indices"][t];
        const std::string at = key + ".indices[" + std::to_string(t) + "]";
        if (!alpha.is_array() || alpha.size() != d) {
          throw fail(at, "an array of " + std::to_string(d) + " non-negative integers");
        }
        for (std::size_t i = 0; i < d; ++i) {
          if (!alpha[i].is_number_unsigned() || alpha[i].get<std::uint64_t>() > kMaxModelDegree) {
            throw fail(at + "[" + std::to_string(i) + "] = " + alpha[i].dump(),
                       "an integer 0 .. " + std::to_string(kMaxModelDegree));
          }
        }
      }
    }
    try {
      std::vector<surrogate::MultiIndex> idx =
          o.at("indices").get<std::vector<surrogate::MultiIndex>>();
      const auto c = o.at("coefficients").get<std::vector<double>>();
      if (c.size() != idx.size()) throw fail(key + ".coefficients", "one per multi-index");
      for (double v : c) {
        if (!std::isfinite(v)) throw fail(key + ".coefficients", "finite numbers");
      }
      // The index set stores its terms in graded order: reorder the coefficients to match.
      const auto set = surrogate::MultiIndexSet::from_list(d, idx);
      Eigen::VectorXd coef(static_cast<Eigen::Index>(c.size()));
      for (std::size_t t = 0; t < idx.size(); ++t)
        coef[static_cast<Eigen::Index>(*set.find(idx[t]))] = c[t];
      SavedOutput out{
          o.at("name").get<std::string>(), o.value("method", std::string()), o.value("degree", 0u),
          o.contains("loo_error") && o["loo_error"].is_number() ? o["loo_error"].get<double>()
                                                                : std::nan(""),
          surrogate::ChaosExpansion(surrogate::PolynomialBasis(families, set), coef)};
      m.outputs.push_back(std::move(out));
    } catch (const nlohmann::json::exception&) {
      throw fail(key, "name, indices (arrays of " + std::to_string(d) +
                          " non-negative integers) and coefficients");
    } catch (const std::invalid_argument& e) {
      if (dynamic_cast<const UsageError*>(&e)) throw;
      throw fail(key, std::string("a valid expansion (") + e.what() + ")");
    }
  }
  return m;
}

}  // namespace gsashape::app
