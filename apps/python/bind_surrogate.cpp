// gsashape's surrogate/ in Python: PCE fits on given runs (gsashape.fit), on
// a model evaluated on a chosen design (gsashape.pce), their analytic moments,
// Sobol indices and Shapley effects, and the model file of `gsashape fit --save`.
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "apps/config_surrogate.hpp"
#include "apps/io.hpp"
#include "apps/format.hpp"
#include "apps/python/common.hpp"
#include "surrogate/fit.hpp"
#include "surrogate/grid_match.hpp"
#include "surrogate/polynomials.hpp"
#include "surrogate/quadrature.hpp"
#include "uq/design.hpp"

namespace gsashape::python {
namespace {

/// One fitted output with what it was fitted on.
struct Pce {
  std::string name;
  uq::JointDistribution inputs;
  std::string method;
  unsigned degree = 0;
  double loo_error = 0.0;
  /// NaN for a loaded model (the file does not store it).
  double empirical_error = std::numeric_limits<double>::quiet_NaN();
  surrogate::ChaosExpansion expansion;
  long runs = -1;  ///< runs it was fitted on; -1 for a loaded model
};

py::dict by_input(const Pce& p, const Eigen::VectorXd& v) {
  py::dict d;
  for (std::size_t i = 0; i < p.inputs.dimension(); ++i) {
    d[py::str(p.inputs.names()[i])] = v[static_cast<Eigen::Index>(i)];
  }
  return d;
}

std::vector<bool> mask_of(const Pce& p, const std::vector<std::string>& names) {
  std::vector<bool> mask(p.inputs.dimension(), false);
  for (const auto& n : names) {
    try {
      mask[p.inputs.index(n)] = true;
    } catch (const std::invalid_argument&) {
      bad_argument("inputs", "= '" + n + "': expected one of the model's inputs");
    }
  }
  return mask;
}

// Physical points of `field` checked against the supports, as germ coordinates.
Eigen::MatrixXd germ_points(const uq::JointDistribution& j, const Eigen::MatrixXd& x,
                            const std::string& field) {
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    for (std::size_t i = 0; i < j.dimension(); ++i) {
      const double v = x(k, static_cast<Eigen::Index>(i));
      const auto& d = j.marginal(i);
      if (!(v >= d.lower() && v <= d.upper())) {
        std::ostringstream o;
        o << "row " << k << ", input " << j.names()[i] << " = " << app::fmt(v)
          << ": expected a value in the support of " << d.describe();
        bad_argument(field, o.str());
      }
    }
  }
  return j.to_germ_rows(x);
}

std::string repr(const Pce& p) {
  std::ostringstream o;
  o.precision(6);
  o << "PCE('" << p.name << "', method='" << p.method << "', degree=" << p.degree
    << ", terms=" << p.expansion.basis().size() << ", mean=" << p.expansion.mean()
    << ", variance=" << p.expansion.variance() << ", loo_error=" << p.loo_error << ", shapley={";
  const Eigen::VectorXd sh = p.expansion.shapley();
  for (std::size_t i = 0; i < p.inputs.dimension(); ++i) {
    o << (i ? ", '" : "'") << p.inputs.names()[i] << "': " << sh[static_cast<Eigen::Index>(i)];
  }
  return o.str() + "})";
}

app::SavedModel saved_model(const std::vector<Pce>& pces) {
  if (pces.empty()) bad_argument("models", "expected at least one PCE");
  app::SavedModel m{pces.front().inputs.names(), {}, {}};
  for (std::size_t i = 0; i < pces.front().inputs.dimension(); ++i) {
    m.inputs.push_back(pces.front().inputs.marginal(i));
  }
  for (const auto& p : pces) {
    if (p.inputs.names() != m.input_names) {
      bad_argument("models", "= '" + p.name + "': expected the same inputs as '" +
                                 pces.front().name + "' (one model file has one input list)");
    }
    m.outputs.push_back({p.name, p.method, p.degree, p.loo_error, p.expansion});
  }
  return m;
}

void save_models(const py::object& path, const std::vector<Pce>& pces) {
  // apps' writer: the same bytes as `gsashape fit --save`.
  app::write_file_atomic(path_of(path), app::model_to_json(saved_model(pces)).dump(2) + "\n");
}

std::vector<Pce> load_models(const py::object& path_arg) {
  const std::string path = path_of(path_arg);
  const app::SavedModel m = app::model_from_json(app::read_json_file("path", path), path);
  const uq::JointDistribution inputs(m.input_names, m.inputs);
  std::vector<Pce> out;
  for (const auto& o : m.outputs) {
    out.push_back(Pce{o.name, inputs, o.method, o.degree, o.loo_error,
                      std::numeric_limits<double>::quiet_NaN(), o.expansion, -1});
  }
  return out;
}

/// A result mirrors the shape of Y: one PCE for 1-D values, {name: PCE} for 2-D.
py::object shaped(std::vector<Pce> pces, bool single) {
  if (single) return py::cast(std::move(pces.front()));
  py::dict d;
  for (auto& p : pces) {
    const py::str name(p.name);  // before the move: `d[k] = v` evaluates v first
    d[name] = py::cast(std::move(p));
  }
  return d;
}

surrogate::FitOptions fit_options(const std::string& method, const std::string& solver) {
  surrogate::FitOptions fo;
  fo.method = surrogate::fit_method_from_string(method);  // names "method"
  fo.least_squares.backend = app::parse_solver(solver);   // names --solver: "solver"
  return fo;
}

int degree_of(const std::optional<long>& degree) {
  if (!degree) return -1;
  if (*degree < 0 || *degree > 60) {
    bad_argument("degree",
                 "= " + std::to_string(*degree) + ": expected 0 .. 60, or None (adaptive)");
  }
  return static_cast<int>(*degree);
}

/// Fits every column of y at germ points z; ComputationError for a refused solve.
std::vector<Pce> fit_all(const uq::JointDistribution& inputs, const Eigen::MatrixXd& z,
                         const Eigen::MatrixXd& y, const surrogate::FitRequest& request,
                         const std::string& method, const std::vector<std::string>& names) {
  const auto families = surrogate::families_of(inputs);
  surrogate::MultiFit fits;
  {
    py::gil_scoped_release release;
    fits = surrogate::fit_outputs(families, z, y, request);
  }
  std::vector<Pce> out;
  for (std::size_t j = 0; j < fits.outputs.size(); ++j) {
    const auto& f = fits.outputs[j];
    if (!f.ok()) throw app::ComputationError("output " + names[j] + ": " + f.report.message);
    out.push_back(Pce{names[j], inputs, method, fits.degree[j], f.loo_error, f.empirical_error,
                      *f.expansion, static_cast<long>(z.rows())});
  }
  return out;
}

py::object fit(const py::object& x_arg, const py::object& y_arg, const py::object& inputs_arg,
               const std::string& method, const std::optional<long>& degree_arg, double qnorm,
               const std::string& solver, const py::object& outputs_arg) {
  const uq::JointDistribution inputs = joint_of(inputs_arg);
  const Eigen::MatrixXd x = matrix_of(x_arg, inputs.dimension(), "X");
  const auto ya = py::array_t<double, py::array::forcecast>::ensure(y_arg);
  if (!ya || (ya.ndim() != 1 && ya.ndim() != 2)) {
    bad_argument("Y", "expected a 1-D array (one output) or a 2-D array (points x outputs)");
  }
  const bool single = ya.ndim() == 1;
  const Eigen::MatrixXd y = matrix_of(ya, single ? 1 : static_cast<std::size_t>(ya.shape(1)), "Y");
  if (y.rows() != x.rows()) {
    bad_argument("Y", "expected " + std::to_string(x.rows()) + " rows (one per point of X), got " +
                          std::to_string(y.rows()));
  }
  const auto names = output_names(outputs_arg, static_cast<std::size_t>(y.cols()), single);
  const Eigen::MatrixXd z = germ_points(inputs, x, "X");
  const surrogate::FitOptions fo = fit_options(method, solver);
  int degree = degree_of(degree_arg);
  surrogate::FitRequest request{nullptr, degree, qnorm, fo};
  surrogate::GridMatch grid;
  if (fo.method == surrogate::FitMethod::kProjection) {
    // Runs printed to a file carry ~1e-12 relative rounding; nodes of a rule
    // of <= 100 points are >= 1e-4 apart: 1e-7 tells them apart (as `gsashape fit`).
    constexpr double kMatch = 1e-7;
    grid = surrogate::match_tensor_gauss_grid(z, surrogate::families_of(inputs), kMatch);
    if (!grid.ok()) {
      bad_argument("X",
                   "method = projection: expected the runs on the full tensor Gauss grid "
                   "of the inputs (row " +
                       std::to_string(grid.run) +
                       " breaks it); use ols, lars or omp for other designs");
    }
    const unsigned pmax = *std::min_element(grid.points.begin(), grid.points.end()) - 1;
    if (degree < 0) degree = static_cast<int>(pmax);
    if (degree > static_cast<int>(pmax)) {
      bad_argument("degree", "= " + std::to_string(degree) + ": expected <= " +
                                 std::to_string(pmax) + " (nodes - 1) for projection on this grid");
    }
    request.rule = &grid.rule;
    request.degree = degree;
  }
  return shaped(fit_all(inputs, z, y, request, method, names), single);
}

py::object pce(const py::object& model, const py::object& inputs_arg,
               const std::optional<long>& nodes_arg, const std::optional<std::string>& design,
               const std::optional<long>& samples, const std::optional<std::string>& method_arg,
               const std::optional<long>& degree_arg, double qnorm, const std::string& solver,
               long long seed, std::size_t batch_size, unsigned threads, const py::object& progress,
               const py::object& outputs_arg) {
  const uq::JointDistribution inputs = joint_of(inputs_arg);
  const bool on_grid = !design.has_value();
  if (on_grid && samples) {
    bad_argument("samples",
                 "expected design='sobol', 'lhs' or 'mc' with it (the grid's size "
                 "is nodes)");
  }
  if (!on_grid && nodes_arg) bad_argument("nodes", "expected either nodes (grid) or design");
  const std::string method = method_arg.value_or(on_grid ? "projection" : "lars");
  const surrogate::FitOptions fo = fit_options(method, solver);
  if (!on_grid && fo.method == surrogate::FitMethod::kProjection) {
    bad_argument("method", "projection: expected the tensor grid (nodes), not a design");
  }
  if (seed < 0) bad_argument("seed", "= " + std::to_string(seed) + ": expected >= 0");
  int degree = degree_of(degree_arg);
  const auto families = surrogate::families_of(inputs);
  surrogate::QuadratureRule rule;
  Eigen::MatrixXd z, x;
  if (on_grid) {
    const long nodes = nodes_arg.value_or(8);
    if (nodes < 2 || nodes > 64)
      bad_argument("nodes", "= " + std::to_string(nodes) + ": expected 2 .. 64");
    rule = surrogate::tensor_gauss_grid(
        families, std::vector<unsigned>(inputs.dimension(), static_cast<unsigned>(nodes)));
    z = rule.nodes;
    x = inputs.from_germ_rows(z);
    if (fo.method == surrogate::FitMethod::kProjection) {
      if (degree < 0) degree = static_cast<int>(nodes - 1);
      if (degree > nodes - 1) {
        bad_argument("degree", "= " + std::to_string(degree) + ": expected <= nodes - 1 = " +
                                   std::to_string(nodes - 1) + " for projection on the grid");
      }
    }
  } else {
    if (!samples || *samples < 4) {
      bad_argument("samples", "= " + (samples ? std::to_string(*samples) : std::string("None")) +
                                  ": expected at least 4 runs with a design");
    }
    const Eigen::MatrixXd u =
        uq::make_design(uq::parse_design_kind(*design), static_cast<std::size_t>(*samples),
                        inputs.dimension(), static_cast<std::uint64_t>(seed));
    x = inputs.from_unit_design(u);
    z = inputs.to_germ_rows(x);
  }

  ProgressRelay relay(progress);
  Eigen::MatrixXd y;
  std::size_t failed = 0;
  std::string first_failure;
  bool single = false;
  std::vector<std::string> names;
  if (py::isinstance<NativeModel>(model)) {
    const auto& native = model.cast<const NativeModel&>();
    const uq::Model m = native.model(inputs.names());
    uq::BatchOptions bo;
    bo.threads = threads ? threads : native.threads;
    if (relay.active()) bo.progress = [&relay](std::size_t d, std::size_t t) { relay(d, t); };
    uq::BatchResult batch;
    {
      py::gil_scoped_release release;
      batch = uq::evaluate_batch(m, x, bo);
    }
    relay.rethrow();
    failed = batch.failures.size();
    if (failed) first_failure = batch.failures.front().message;
    y = std::move(batch.outputs);
    names = native.outputs();
  } else {
    PythonBatch batch = evaluate_python(model, x, batch_size, relay);
    failed = batch.failures.size();
    if (failed) first_failure = batch.failures.front().message;
    single = batch.single_output;
    y = std::move(batch.outputs);
    names = output_names(outputs_arg, static_cast<std::size_t>(y.cols()), single);
  }
  const bool projection = fo.method == surrogate::FitMethod::kProjection;
  if (y.cols() == 0 || (projection && failed)) {
    throw app::ComputationError(std::to_string(failed) + " of " + std::to_string(x.rows()) +
                                " runs failed" +
                                (projection ? " (projection needs every grid node)" : "") +
                                (first_failure.empty() ? "" : ": " + first_failure));
  }
  // Regression leaves failed runs out, as `gsashape pce` does.
  std::vector<Eigen::Index> keep;
  for (Eigen::Index k = 0; k < x.rows(); ++k)
    if (y.row(k).allFinite()) keep.push_back(k);
  Eigen::MatrixXd zk(static_cast<Eigen::Index>(keep.size()), z.cols());
  Eigen::MatrixXd yk(static_cast<Eigen::Index>(keep.size()), y.cols());
  for (std::size_t k = 0; k < keep.size(); ++k) {
    zk.row(static_cast<Eigen::Index>(k)) = z.row(keep[k]);
    yk.row(static_cast<Eigen::Index>(k)) = y.row(keep[k]);
  }
  surrogate::FitRequest request{projection ? &rule : nullptr, degree, qnorm, fo};
  return shaped(fit_all(inputs, zk, yk, request, method, names), single);
}

}  // namespace

void bind_surrogate(py::module_& m) {
  py::class_<Pce>(m, "PCE",
                  "A fitted polynomial chaos expansion of one output, with its analytic "
                  "moments, Sobol indices and Shapley effects (dicts by input name).")
      .def_readonly("name", &Pce::name)
      .def_readonly("inputs", &Pce::inputs)
      .def_readonly("method", &Pce::method)
      .def_readonly("degree", &Pce::degree)
      .def_readonly("loo_error", &Pce::loo_error,
                    "Leave-one-out error relative to the output's variance.")
      .def_readonly("empirical_error", &Pce::empirical_error)
      .def_readonly("runs", &Pce::runs)
      .def_property_readonly("terms", [](const Pce& p) { return p.expansion.basis().size(); })
      .def_property_readonly(
          "coefficients", [](const Pce& p) { return to_numpy(p.expansion.coefficients()); },
          "In germ space, in the order of `indices`.")
      .def_property_readonly(
          "indices",
          [](const Pce& p) {
            const auto& set = p.expansion.basis().indices();
            py::array_t<unsigned> a({set.size(), set.dimension()});
            auto w = a.mutable_unchecked<2>();
            for (std::size_t t = 0; t < set.size(); ++t)
              for (std::size_t i = 0; i < set.dimension(); ++i) w(t, i) = set[t][i];
            return a;
          },
          "Multi-indices (terms x inputs).")
      .def_property_readonly("mean", [](const Pce& p) { return p.expansion.mean(); })
      .def_property_readonly("variance", [](const Pce& p) { return p.expansion.variance(); })
      .def_property_readonly("std", [](const Pce& p) { return std::sqrt(p.expansion.variance()); })
      .def_property_readonly("sobol_first",
                             [](const Pce& p) { return by_input(p, p.expansion.sobol_first()); })
      .def_property_readonly("sobol_total",
                             [](const Pce& p) { return by_input(p, p.expansion.sobol_total()); })
      .def_property_readonly("shapley",
                             [](const Pce& p) { return by_input(p, p.expansion.shapley()); })
      .def(
          "sobol_closed",
          [](const Pce& p, const std::vector<std::string>& names) {
            return p.expansion.sobol_closed(mask_of(p, names));
          },
          py::arg("inputs"), "Closed index Var(E[Y | X_u]) / Var(Y) of a subset of inputs.")
      .def(
          "sobol_interaction",
          [](const Pce& p, const std::vector<std::string>& names) {
            return p.expansion.sobol_interaction(mask_of(p, names));
          },
          py::arg("inputs"), "Pure interaction index S_u of exactly these inputs.")
      .def(
          "__call__",
          [](const Pce& p, const py::object& x) {
            const Eigen::MatrixXd z =
                germ_points(p.inputs, matrix_of(x, p.inputs.dimension(), "X"), "X");
            return to_numpy(p.expansion.evaluate_rows(z));
          },
          py::arg("X"), "The expansion at physical points X (points x inputs).")
      .def(
          "save", [](const Pce& p, const py::object& path) { save_models(path, {p}); },
          py::arg("path"), "Writes the model file of `gsashape fit --save` (for `gsashape eval`).")
      .def("__repr__", [](const Pce& p) { return repr(p); });

  m.def(
      "save",
      [](const py::object& path, const py::object& models) {
        std::vector<Pce> pces;
        if (py::isinstance<py::dict>(models)) {
          for (const auto& item : models.cast<py::dict>()) pces.push_back(item.second.cast<Pce>());
        } else if (py::isinstance<Pce>(models)) {
          pces.push_back(models.cast<Pce>());
        } else {
          pces = models.cast<std::vector<Pce>>();
        }
        save_models(path, pces);
      },
      py::arg("path"), py::arg("models"),
      "Writes several PCEs of the same inputs (a list or {name: PCE}) to one model file.");
  m.def(
      "load",
      [](const py::object& path, const std::optional<std::string>& output) {
        std::vector<Pce> pces = load_models(path);
        if (!output) {
          if (pces.size() != 1) {
            bad_argument("output", "None: the file holds " + std::to_string(pces.size()) +
                                       " outputs; name one, or use load_all");
          }
          return pces.front();
        }
        for (auto& p : pces)
          if (p.name == *output) return p;
        bad_argument("output", "= '" + *output + "': not in the file");
      },
      py::arg("path"), py::arg("output") = py::none(),
      "The PCE of `output` (or the only one) from a model file of `gsashape fit --save`.");
  m.def(
      "load_all",
      [](const py::object& path) {
        py::dict d;
        for (auto& p : load_models(path)) {
          const py::str name(p.name);  // before the move: `d[k] = v` evaluates v first
          d[name] = py::cast(std::move(p));
        }
        return d;
      },
      py::arg("path"), "Every PCE of a model file, {name: PCE}.");

  m.def("fit", &fit, py::arg("X"), py::arg("Y"), py::arg("inputs"), py::kw_only(),
        py::arg("method") = "lars", py::arg("degree") = py::none(), py::arg("qnorm") = 1.0,
        py::arg("solver") = "auto", py::arg("outputs") = py::none(),
        R"(A PCE fitted to runs, as `gsashape fit`.

X: points (rows) x inputs, in physical units; Y: one value per point (-> one PCE) or
points x outputs (-> {name: PCE}, names from `outputs`, default y0, y1, ...).
inputs: a JointDistribution or {name: Distribution}, in the columns' order.
method: 'projection' (runs on a tensor Gauss grid), 'ols', 'lars' or 'omp'.
degree: the total degree, or None: adaptive 1..10 by corrected leave-one-out
  (regression), nodes - 1 (projection).)");
  m.def("pce", &pce, py::arg("model"), py::arg("inputs"), py::kw_only(),
        py::arg("nodes") = py::none(), py::arg("design") = py::none(),
        py::arg("samples") = py::none(), py::arg("method") = py::none(),
        py::arg("degree") = py::none(), py::arg("qnorm") = 1.0, py::arg("solver") = "auto",
        py::arg("seed") = 20251214, py::arg("batch_size") = 0, py::arg("threads") = 0,
        py::arg("progress") = py::none(), py::arg("outputs") = py::none(),
        R"(A PCE of a model evaluated on a design, as `gsashape pce`.

model: a vectorised Python function f(X) -> Y (see mc), or a gsashape.FlightModel.
Without `design`: the tensor Gauss grid of `nodes` points per input (default 8) and
projection; with design='sobol' | 'lhs' | 'mc' and `samples`: regression (default lars).
Returns one PCE when the model returns 1-D values, else {name: PCE}.)");
}

}  // namespace gsashape::python
