// gsashape design in Python: apps' design pipeline (app::run_design, the
// library's design::run_design behind it) with the config and flags given as
// keywords; the result is the `gsashape design --json` object.
#include <pybind11/stl.h>

#include <charconv>
#include <optional>
#include <sstream>

#include "apps/design_run.hpp"
#include "apps/io.hpp"
#include "apps/python/common.hpp"
#include "dynamics/shaper.hpp"

namespace gsashape::python {
namespace {

/// A design's outcome: the result JSON as Python objects, and its main fields.
struct Design {
  py::dict json;
  design::DesignResult result;
  bool consistent = true;
  int exit_code = 0;
  std::vector<std::string> warnings;
};

// The shortest text that reads back as x (as a person would type the flag).
std::string number_text(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

// "LO:HI" text, or a (lo, hi) pair, as the flags' form.
std::string bounds_of(const py::object& b, const std::string& field) {
  if (b.is_none()) return "";
  if (py::isinstance<py::str>(b)) return b.cast<std::string>();
  const auto v = b.cast<std::vector<double>>();
  if (v.size() != 2) bad_argument(field, "expected 'LO:HI' or (lo, hi)");
  return number_text(v[0]) + ":" + number_text(v[1]);
}

// "f:zeta,..." text, or Modes / (f, zeta) pairs, as --modes.
std::string modes_text(const py::object& modes) {
  if (py::isinstance<py::str>(modes)) return modes.cast<std::string>();
  std::string s;
  for (const auto& x : modes.cast<py::sequence>()) {
    double f = 0.0, z = 0.0;
    if (py::hasattr(x, "frequency_hz")) {
      f = x.attr("frequency_hz").cast<double>();
      z = x.attr("damping_ratio").cast<double>();
    } else {
      const auto p = x.cast<std::vector<double>>();
      if (p.size() != 2) bad_argument("modes", "expected Modes or (frequency_hz, damping_ratio)");
      f = p[0];
      z = p[1];
    }
    s += (s.empty() ? "" : ",") + number_text(f) + ":" + number_text(z);
  }
  return s;
}

template <class T>
void set(T& field, const std::optional<T>& value) {
  if (value) field = *value;
}

Design run(const py::object& config, const py::object& progress, const py::object& mass,
           const py::object& length, std::optional<long> impulses, const py::object& duration,
           std::optional<double> max_duration, std::optional<std::string> objective,
           std::vector<std::string> constraints, std::vector<std::string> shapley_limits,
           std::optional<std::string> estimator, std::optional<long> nodes,
           std::optional<long> degree, std::optional<long> samples,
           std::optional<std::string> algorithm, std::optional<long> max_evaluations,
           std::optional<double> xtol_rel, const py::object& start,
           std::optional<long> random_starts, std::optional<long> seed,
           std::optional<std::string> check, std::optional<long> check_flights,
           std::optional<double> loop_tolerance, std::optional<double> stall_tolerance,
           std::optional<std::string> gradients, const py::object& modes,
           std::optional<double> horizon, std::optional<double> rtol,
           std::optional<double> atol, bool comparison) {
  const Session session(config);
  app::DesignRequest request;
  app::DesignConfig& c = request.config;
  c = session.context().config.get<app::DesignConfig>();
  // In the order and with the meaning of cmd_design's flags.
  set(c.impulses, impulses);
  set(c.nodes, nodes);
  set(c.degree, degree);
  set(c.mc_samples, samples);
  set(c.max_evaluations, max_evaluations);
  set(c.random_starts, random_starts);
  set(c.seed, seed);
  set(c.check_flights, check_flights);
  set(c.loop_tolerance, loop_tolerance);
  set(c.stall_tolerance, stall_tolerance);
  set(c.gradients, gradients);
  set(c.objective, objective);
  set(c.estimator, estimator);
  set(c.algorithm, algorithm);
  set(c.check, check);
  set(c.xtol_rel, xtol_rel);
  set(c.max_duration, max_duration);
  if (max_duration) request.max_duration_name = "max_duration";
  py::object start_file;  // a Shaper start goes through a file, as --start FILE
  if (!start.is_none()) {
    if (py::isinstance<dynamics::Shaper>(start)) {
      const auto s = start.cast<dynamics::Shaper>();
      start_file = py::module_::import("tempfile")
                       .attr("NamedTemporaryFile")("w", py::arg("suffix") = ".json",
                                                   py::arg("delete") = false);
      const std::string path = start_file.attr("name").cast<std::string>();
      start_file.attr("close")();
      app::write_file_atomic(path, app::shaper_json(s).dump(2) + "\n");
      c.start = path;
    } else {
      c.start = path_of(start);
    }
  }
  if (!modes.is_none()) c.modes = modes_text(modes);
  if (py::isinstance<py::str>(duration)) {
    if (duration.cast<std::string>() != "free") {
      bad_argument("duration",
                   "= '" + duration.cast<std::string>() + "': expected a time > 0 s or 'free'");
    }
    c.free_duration = true;
  } else if (!duration.is_none()) {
    c.duration = duration.cast<double>();
    c.free_duration = false;
    request.duration_name = "duration";
    if (!(c.duration > 0.0)) {
      bad_argument("duration",
                   "= " + number_text(c.duration) + ": expected a time > 0 s or 'free'");
    }
  }
  request.uncertain.mass = bounds_of(mass, "mass");
  request.uncertain.length = bounds_of(length, "length");
  request.constraints = std::move(constraints);
  request.shapley_limits = std::move(shapley_limits);
  request.horizon = horizon;
  request.rtol = rtol;
  request.atol = atol;
  request.comparison = comparison;
  request.print_text = false;
  ProgressRelay relay(progress);
  if (relay.active()) {
    request.on_progress = [&relay](const std::string& s, long d, long t) { relay(s, d, t); };
  }
  app::DesignOutcome outcome;
  try {
    py::gil_scoped_release release;
    outcome = app::run_design(session.context(), request);
  } catch (...) {
    if (start_file) py::module_::import("os").attr("unlink")(start_file.attr("name"));
    throw;
  }
  if (start_file) py::module_::import("os").attr("unlink")(start_file.attr("name"));
  relay.rethrow();
  Design d{to_python(outcome.result).cast<py::dict>(),
           outcome.design,
           outcome.consistent,
           outcome.exit_code,
           {}};
  std::istringstream warnings(session.warnings());
  for (std::string line; std::getline(warnings, line);) {
    if (line.empty()) continue;
    d.warnings.push_back(line);
    py::module_::import("warnings").attr("warn")(line, py::handle(PyExc_RuntimeWarning));
  }
  return d;
}

}  // namespace

void bind_design(py::module_& m) {
  py::class_<Design>(m, "DesignResult",
                     "A GSA shaper design: `json` is exactly `gsashape design --json`.")
      .def_readonly("json", &Design::json)
      .def("__getitem__",
           [](const Design& d, const std::string& key) -> py::object {
             if (!d.json.contains(key)) throw py::key_error(key);
             return d.json[py::str(key)];
           })
      .def("keys", [](const Design& d) { return d.json.attr("keys")(); })
      .def_property_readonly("shaper", [](const Design& d) { return d.result.shaper; })
      .def_property_readonly("objective", [](const Design& d) { return d.result.objective; })
      .def_property_readonly("feasible", [](const Design& d) { return d.result.feasible; })
      .def_property_readonly("converged", [](const Design& d) { return d.result.converged; })
      .def_property_readonly("status", [](const Design& d) { return d.result.status; })
      .def_property_readonly("flights", [](const Design& d) { return d.result.flights; })
      .def_property_readonly("evaluations", [](const Design& d) { return d.result.evaluations; })
      .def_readonly("consistent", &Design::consistent,
                    "The surrogate agrees with the independent check within their errors.")
      .def_property_readonly(
          "ok", [](const Design& d) { return d.exit_code == 0; },
          "The constraints hold (the program's exit code 0).")
      .def_readonly("warnings", &Design::warnings)
      .def("__repr__", [](const Design& d) {
        std::ostringstream o;
        o.precision(6);
        o << "DesignResult(objective=" << d.result.objective
          << ", feasible=" << (d.result.feasible ? "True" : "False")
          << ", converged=" << (d.result.converged ? "True" : "False") << ", status='"
          << d.result.status << "', impulses=" << d.result.shaper.size()
          << ", flights=" << d.result.flights << ")";
        return o.str();
      });

  m.def("design", &run, py::kw_only(), py::arg("config") = py::none(),
        py::arg("progress") = py::none(), py::arg("mass") = py::none(),
        py::arg("length") = py::none(), py::arg("impulses") = py::none(),
        py::arg("duration") = py::none(), py::arg("max_duration") = py::none(),
        py::arg("objective") = py::none(), py::arg("constraints") = std::vector<std::string>{},
        py::arg("shapley_limits") = std::vector<std::string>{}, py::arg("estimator") = py::none(),
        py::arg("nodes") = py::none(), py::arg("degree") = py::none(),
        py::arg("samples") = py::none(), py::arg("algorithm") = py::none(),
        py::arg("max_evaluations") = py::none(), py::arg("xtol_rel") = py::none(),
        py::arg("start") = py::none(), py::arg("random_starts") = py::none(),
        py::arg("seed") = py::none(), py::arg("check") = py::none(),
        py::arg("check_flights") = py::none(), py::arg("loop_tolerance") = py::none(),
        py::arg("stall_tolerance") = py::none(), py::arg("gradients") = py::none(),
        py::arg("modes") = py::none(),
        py::arg("horizon") = py::none(), py::arg("rtol") = py::none(), py::arg("atol") = py::none(),
        py::arg("comparison") = true,
        R"(The GSA shaper design of `gsashape design`, keywords as its flags.

config: a TOML config file ([design] and the flight), or None for the defaults.
mass, length: 'LO:HI' or (lo, hi) bounds, uniform (default: [uncertainty]).
constraints: ['std:alpha<=1.0', ...]; shapley_limits: ['length:alpha:0.85', ...].
start: 'classic' | 'robust' | 'minimax' | 'nonrobust', a Shaper, or a shaper file.
progress: optional f(stage, done, total). Flights run with the GIL released.
Returns a DesignResult whose `json` equals the program's --json output.)");
}

}  // namespace gsashape::python
