// Fuzz target: saved PCE model files (`eval --model`): the JSON parser, the
// model reader, and one evaluation of what it accepted.
#include <stdexcept>

#include "apps/config_surrogate.hpp"
#include "apps/io.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto j = gsashape::app::parse_json_text("--model", gsashape::fuzz::text_of(data, size));
    const auto m = gsashape::app::model_from_json(j, "m.json");
    // An accepted model evaluates at its inputs' means without throwing.
    Eigen::VectorXd z(static_cast<Eigen::Index>(m.inputs.size()));
    for (std::size_t i = 0; i < m.inputs.size(); ++i) {
      z[static_cast<Eigen::Index>(i)] = m.inputs[i].to_germ(m.inputs[i].mean());
    }
    for (const auto& o : m.outputs) o.expansion.evaluate(z);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
