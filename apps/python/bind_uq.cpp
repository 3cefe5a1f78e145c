// gsashape's uq/ in Python: distributions, joint distributions, sampling
// designs and the Monte Carlo (pick-freeze) Sobol and Shapley estimators of
// any model, Python or C++.
#include <pybind11/operators.h>
#include <pybind11/stl.h>

#include <limits>
#include <sstream>

#include "apps/format.hpp"
#include "apps/python/common.hpp"
#include "uq/design.hpp"
#include "uq/distribution_text.hpp"
#include "uq/sensitivity.hpp"

namespace gsashape::python {
namespace {

std::string repr(const uq::Distribution& d) {
  static const char* const kNames[] = {"Uniform",   "Normal", "TruncatedNormal",
                                       "Lognormal", "Beta",   "Gamma"};
  std::ostringstream o;
  o << kNames[static_cast<int>(d.kind())] << "(";
  for (std::size_t i = 0; i < d.parameters().size(); ++i) {
    o << (i ? ", " : "") << app::fmt(d.parameters()[i]);
  }
  o << ")";
  return o.str();
}

std::string repr(const uq::JointDistribution& j) {
  std::string s = "JointDistribution({";
  for (std::size_t i = 0; i < j.dimension(); ++i) {
    s += (i ? ", '" : "'") + j.names()[i] + "': " + repr(j.marginal(i));
  }
  return s + "})";
}

py::tuple interval(const uq::Interval& i) { return py::make_tuple(i.lo, i.hi); }

/// One output's Monte Carlo estimates, with its input names.
struct McOutput {
  std::string name;
  std::vector<std::string> inputs;
  uq::OutputSensitivity s;
};

py::dict values(const McOutput& o, const std::vector<uq::IndexEstimate>& v) {
  py::dict d;
  for (std::size_t i = 0; i < v.size(); ++i) d[py::str(o.inputs[i])] = v[i].value;
  return d;
}
py::dict intervals(const McOutput& o, const std::vector<uq::IndexEstimate>& v) {
  py::dict d;
  for (std::size_t i = 0; i < v.size(); ++i) d[py::str(o.inputs[i])] = interval(v[i].ci);
  return d;
}
py::dict errors(const McOutput& o, const std::vector<uq::IndexEstimate>& v) {
  py::dict d;
  for (std::size_t i = 0; i < v.size(); ++i) d[py::str(o.inputs[i])] = v[i].std_error;
  return d;
}

/// The whole Monte Carlo study.
struct McResult {
  uq::SensitivityResult r;
  std::vector<McOutput> outputs;
  double confidence = 0.95;
};

McResult make_result(uq::SensitivityResult r, const std::vector<std::string>& inputs,
                     const std::vector<std::string>& outputs, double confidence) {
  McResult m;
  m.confidence = confidence;
  for (std::size_t k = 0; k < r.outputs.size(); ++k) {
    m.outputs.push_back({outputs.at(k), inputs, r.outputs[k]});
  }
  m.r = std::move(r);
  return m;
}

McResult run_mc(const py::object& model, const py::object& inputs_arg, long long samples,
                long long seed, const std::string& design, double confidence, bool shapley,
                std::vector<double> quantiles, std::size_t batch_size, unsigned threads,
                const py::object& progress, const py::object& outputs_arg) {
  const uq::JointDistribution inputs = joint_of(inputs_arg);
  // Python ints may be negative, the library's counts may not.
  if (samples < 0) bad_argument("samples", "= " + std::to_string(samples) + ": expected >= 2");
  if (seed < 0) bad_argument("seed", "= " + std::to_string(seed) + ": expected >= 0");
  uq::SensitivityOptions so;
  so.samples = static_cast<std::size_t>(samples);
  so.seed = static_cast<std::uint64_t>(seed);
  so.design = uq::parse_design_kind(design);
  so.confidence = confidence;
  so.shapley = shapley;
  so.quantile_levels = std::move(quantiles);
  so.validate(inputs.dimension());  // its field names are the keywords
  ProgressRelay relay(progress);
  if (py::isinstance<NativeModel>(model)) {
    const auto& native = model.cast<const NativeModel&>();
    const uq::Model m = native.model(inputs.names());
    so.batch.threads = threads ? threads : native.threads;
    if (relay.active()) so.batch.progress = [&relay](std::size_t d, std::size_t t) { relay(d, t); };
    uq::SensitivityResult r;
    {
      py::gil_scoped_release release;
      r = uq::estimate_sensitivity(m, inputs, so);
    }
    relay.rethrow();
    return make_result(std::move(r), inputs.names(), native.outputs(), confidence);
  }
  // A Python model: the same stacked design and estimators as
  // uq::estimate_sensitivity, with the model called in batches on the
  // interpreter's thread instead of uq::evaluate_batch's workers.
  const Eigen::MatrixXd x = uq::pick_freeze_inputs(inputs, so);
  PythonBatch batch = evaluate_python(model, x, batch_size, relay);
  uq::SensitivityResult r = uq::sensitivity_from_outputs(batch.outputs, inputs.dimension(), so);
  r.evaluated = static_cast<std::size_t>(x.rows());
  r.failed = batch.failures.size();
  r.failures = std::move(batch.failures);
  const auto names = output_names(outputs_arg, static_cast<std::size_t>(batch.outputs.cols()),
                                  batch.single_output);
  return make_result(std::move(r), inputs.names(), names, confidence);
}

std::string repr(const McOutput& o) {
  std::ostringstream s;
  s.precision(6);
  s << "McOutput('" << o.name << "', mean=" << o.s.moments.mean << ", std=" << o.s.moments.std;
  for (const auto* part : {&o.s.first, &o.s.total, &o.s.shapley}) {
    if (part->empty()) continue;
    s << (part == &o.s.first   ? ", sobol_first={"
          : part == &o.s.total ? ", sobol_total={"
                               : ", shapley={");
    for (std::size_t i = 0; i < part->size(); ++i) {
      s << (i ? ", '" : "'") << o.inputs[i] << "': " << (*part)[i].value;
    }
    s << "}";
  }
  return s.str() + ")";
}

// Distributions and joint distributions.
void bind_distributions(py::module_& m) {
  using D = uq::Distribution;
  py::class_<D>(m, "Distribution",
                "One input distribution (a value). Make one with Uniform, Normal, "
                "TruncatedNormal, Lognormal, Beta or Gamma, or Distribution.parse(text).")
      .def_static("parse", &uq::parse_distribution, py::arg("text"),
                  "The distribution a spec text names (the --input form), e.g. 'uniform:0.2:1'.")
      .def_property_readonly("kind",
                             [](const D& d) {
                               static const char* const k[] = {"uniform",   "normal", "truncnormal",
                                                               "lognormal", "beta",   "gamma"};
                               return std::string(k[static_cast<int>(d.kind())]);
                             })
      .def_property_readonly("parameters", &D::parameters)
      .def("pdf", py::vectorize([](const D* d, double x) { return d->pdf(x); }), py::arg("x"))
      .def("cdf", py::vectorize([](const D* d, double x) { return d->cdf(x); }), py::arg("x"))
      .def("quantile", py::vectorize([](const D* d, double p) { return d->quantile(p); }),
           py::arg("p"))
      .def_property_readonly("mean", &D::mean)
      .def_property_readonly("std", &D::stddev)
      .def_property_readonly("lower", &D::lower)
      .def_property_readonly("upper", &D::upper)
      .def("describe", &D::describe, "The spec text, e.g. 'uniform:0.2:1' (round-trips).")
      .def("__str__", &D::describe)
      .def("__repr__", [](const D& d) { return repr(d); })
      .def(py::self == py::self)
      .def(py::pickle([](const D& d) { return d.describe(); },
                      [](const std::string& s) { return uq::parse_distribution(s); }));
  m.def("Uniform", &D::uniform, py::arg("lo"), py::arg("hi"), "Uniform on [lo, hi].");
  m.def("Normal", &D::normal, py::arg("mu"), py::arg("sigma"),
        "Normal with mean mu and standard deviation sigma.");
  m.def("TruncatedNormal", &D::truncated_normal, py::arg("mu"), py::arg("sigma"),
        py::arg("lo") = -std::numeric_limits<double>::infinity(),
        py::arg("hi") = std::numeric_limits<double>::infinity(),
        "Normal(mu, sigma) conditioned on [lo, hi].");
  m.def("Lognormal", &D::lognormal, py::arg("mu"), py::arg("sigma"),
        "exp(Y) with Y ~ Normal(mu, sigma).");
  m.def("Beta", &D::beta, py::arg("a"), py::arg("b"), py::arg("lo") = 0.0, py::arg("hi") = 1.0,
        "lo + (hi - lo) B, B ~ Beta(a, b) on [0, 1].");
  m.def("Gamma", &D::gamma, py::arg("shape"), py::arg("scale") = 1.0,
        "Gamma with shape k and scale theta.");

  using J = uq::JointDistribution;
  py::class_<J>(m, "JointDistribution",
                "Independent named inputs: JointDistribution({'x1': Uniform(0, 1), ...}).")
      .def(py::init([](const py::dict& inputs) { return joint_of(inputs); }), py::arg("inputs"))
      .def(py::init<std::vector<std::string>, std::vector<D>>(), py::arg("names"),
           py::arg("marginals"))
      .def_property_readonly("names", &J::names)
      .def_property_readonly("dimension", &J::dimension)
      .def("__len__", &J::dimension)
      .def("__getitem__",
           [](const J& j, const std::string& name) { return j.marginal(j.index(name)); })
      .def("marginal", &J::marginal, py::arg("i"))
      .def(
          "sample",
          [](const J& j, std::size_t n, std::uint64_t seed, const std::string& design) {
            return to_numpy(j.from_unit_design(
                uq::make_design(uq::parse_design_kind(design), n, j.dimension(), seed)));
          },
          py::arg("n"), py::arg("seed"), py::arg("design") = "mc",
          "n points (rows) of a seeded design: 'mc', 'lhs' or 'sobol' (uq::make_design).")
      .def(
          "to_germ",
          [](const J& j, const py::object& x) {
            return to_numpy(j.to_germ_rows(matrix_of(x, j.dimension(), "x")));
          },
          py::arg("x"), "Physical points (rows) -> germ coordinates of the polynomial families.")
      .def(
          "from_germ",
          [](const J& j, const py::object& z) {
            return to_numpy(j.from_germ_rows(matrix_of(z, j.dimension(), "z")));
          },
          py::arg("z"))
      .def("__repr__", [](const J& j) { return repr(j); });
}

// Monte Carlo sensitivity studies of any model.
void bind_mc(py::module_& m) {
  py::class_<McOutput>(m, "McOutput", "Monte Carlo estimates of one output.")
      .def_readonly("name", &McOutput::name)
      .def_property_readonly("mean", [](const McOutput& o) { return o.s.moments.mean; })
      .def_property_readonly("std", [](const McOutput& o) { return o.s.moments.std; })
      .def_property_readonly("mean_ci",
                             [](const McOutput& o) { return interval(o.s.moments.mean_ci); })
      .def_property_readonly("std_ci",
                             [](const McOutput& o) { return interval(o.s.moments.std_ci); })
      .def_property_readonly(
          "variance", [](const McOutput& o) { return o.s.variance; },
          "The pooled variance every index is divided by.")
      .def_property_readonly(
          "quantiles",
          [](const McOutput& o) {
            py::dict d;
            for (const auto& q : o.s.quantiles)
              d[py::float_(q.p)] = py::make_tuple(q.value, interval(q.ci));
            return d;
          },
          "{level: (value, (lo, hi))}")
      .def_property_readonly("sobol_first", [](const McOutput& o) { return values(o, o.s.first); })
      .def_property_readonly("sobol_total", [](const McOutput& o) { return values(o, o.s.total); })
      .def_property_readonly("shapley", [](const McOutput& o) { return values(o, o.s.shapley); })
      .def_property_readonly("sobol_first_ci",
                             [](const McOutput& o) { return intervals(o, o.s.first); })
      .def_property_readonly("sobol_total_ci",
                             [](const McOutput& o) { return intervals(o, o.s.total); })
      .def_property_readonly("shapley_ci",
                             [](const McOutput& o) { return intervals(o, o.s.shapley); })
      .def_property_readonly("sobol_first_std_error",
                             [](const McOutput& o) { return errors(o, o.s.first); })
      .def_property_readonly("sobol_total_std_error",
                             [](const McOutput& o) { return errors(o, o.s.total); })
      .def_property_readonly("shapley_std_error",
                             [](const McOutput& o) { return errors(o, o.s.shapley); })
      .def("__repr__", [](const McOutput& o) { return repr(o); });

  py::class_<McResult>(m, "McResult", "A Monte Carlo sensitivity study (gsashape.mc).")
      .def_property_readonly("outputs",
                             [](const McResult& r) {
                               py::dict d;
                               for (const auto& o : r.outputs) d[py::str(o.name)] = py::cast(o);
                               return d;
                             })
      .def("__getitem__",
           [](const McResult& r, const std::string& name) {
             for (const auto& o : r.outputs)
               if (o.name == name) return o;
             throw py::key_error(name);
           })
      .def_property_readonly("base_samples", [](const McResult& r) { return r.r.base_samples; })
      .def_property_readonly("model_runs", [](const McResult& r) { return r.r.model_runs; })
      .def_property_readonly("rows_used", [](const McResult& r) { return r.r.rows_used; })
      .def_property_readonly("evaluated", [](const McResult& r) { return r.r.evaluated; })
      .def_property_readonly("seed", [](const McResult& r) { return r.r.seed; })
      .def_property_readonly("design", [](const McResult& r) { return uq::to_string(r.r.design); })
      .def_readonly("confidence", &McResult::confidence)
      .def_property_readonly(
          "failures",
          [](const McResult& r) {
            py::list l;
            for (const auto& f : r.r.failures) l.append(py::make_tuple(f.index, f.message));
            return l;
          },
          "[(run index, message)]")
      .def_property_readonly("ok", [](const McResult& r) { return r.r.ok(); })
      .def("__repr__", [](const McResult& r) {
        std::string s = "McResult(base_samples=" + std::to_string(r.r.base_samples) +
                        ", model_runs=" + std::to_string(r.r.model_runs) +
                        ", seed=" + std::to_string(r.r.seed) + ", design='" +
                        uq::to_string(r.r.design) +
                        "', failures=" + std::to_string(r.r.failures.size()) + ", outputs=[";
        for (std::size_t k = 0; k < r.outputs.size(); ++k) {
          s += (k ? ", " : "") + repr(r.outputs[k]);
        }
        return s + "])";
      });

  m.def("mc", &run_mc, py::arg("model"), py::arg("inputs"), py::kw_only(),
        py::arg("samples") = 10000, py::arg("seed") = 20251214, py::arg("design") = "mc",
        py::arg("confidence") = 0.95, py::arg("shapley") = true,
        py::arg("quantiles") = std::vector<double>{0.05, 0.5, 0.95}, py::arg("batch_size") = 0,
        py::arg("threads") = 0, py::arg("progress") = py::none(), py::arg("outputs") = py::none(),
        R"(Monte Carlo mean, std, quantiles, Sobol indices and Shapley effects of a model.

model: a vectorised Python function f(X) -> Y (X: points x inputs; Y: one value per
  point, or one row of outputs per point), called in batches of batch_size points
  (0: all at once); or a gsashape.FlightModel (C++, on every core, GIL released).
inputs: a JointDistribution or {name: Distribution}.
samples: the base size N; the model runs N (d + 2) times, N 2^d with shapley=True.
progress: optional f(done, total).)");
}

}  // namespace

void bind_uq(py::module_& m) {
  bind_distributions(m);
  bind_mc(m);
}

}  // namespace gsashape::python
