#pragma once
// The [pce] config section, and the JSON form of fitted expansions shared by
// `gsashape fit --save` and `gsashape eval --model`.
//
//   [pce]
//   nodes = 8          # tensor Gauss grid points per input (gsashape pce)
//   method = ""        # projection | ols | lars | omp ("" = projection on a grid, lars on a
//   design) degree = -1        # total degree (-1: nodes - 1 on a grid, adaptive 1..10 on a design)
//   qnorm = 1.0        # hyperbolic truncation q in (0, 1]
//   solver = "auto"    # least-squares QR: auto | householder | colpiv | spqr
//
// Model file (format "gsashape-pce/1"):
//   {"format": "gsashape-pce/1",
//    "inputs": [{"name": "x1", "distribution": "uniform:0:1",
//                "family": "legendre" | "hermite" | "laguerre" | "jacobi", "alpha": a, "beta": b}],
//    "outputs": [{"name": "y", "method": "lars", "degree": 4, "loo_error": 1e-3,
//                 "indices": [[0, 0], [1, 0], ...], "coefficients": [...]}]}
// Coefficients are in germ space: input i enters as z_i = to_germ(x_i) of its distribution.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "surrogate/chaos.hpp"
#include "surrogate/least_squares.hpp"
#include "uq/distribution.hpp"

namespace gsashape::app {

struct PceConfig {
  long nodes = 8;
  std::string method;
  long degree = -1;
  double qnorm = 1.0;
  std::string solver = "auto";
};

/// One fitted output, as stored in a model file.
struct SavedOutput {
  std::string name;
  std::string method;
  unsigned degree = 0;
  double loo_error = 0.0;
  surrogate::ChaosExpansion expansion;
};

/// A model file's content.
struct SavedModel {
  std::vector<std::string> input_names;
  std::vector<uq::Distribution> inputs;
  std::vector<SavedOutput> outputs;
};

/// The least-squares backend named by --solver / [pce] solver.
/// @throws UsageError naming --solver for any other name.
surrogate::QrBackend parse_solver(const std::string& solver);

nlohmann::json model_to_json(const SavedModel& model);
/// @throws UsageError naming the file and the key for any malformed or missing field.
SavedModel model_from_json(const nlohmann::json& j, const std::string& source);

}  // namespace gsashape::app
