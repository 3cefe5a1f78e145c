// gsashape's dynamics/ and shaping/ in Python: one flight (simulate), the
// flight as a model of named inputs (FlightModel, for mc and pce), mode
// identification and the classic shapers. Flights run with the GIL released.
#include <pybind11/operators.h>
#include <pybind11/stl.h>

#include <cmath>
#include <functional>
#include <optional>
#include <sstream>

#include "apps/config_flight.hpp"
#include "apps/io.hpp"
#include "apps/format.hpp"
#include "apps/python/common.hpp"
#include "dynamics/scenario.hpp"
#include "shaping/analysis.hpp"
#include "shaping/cascade.hpp"
#include "shaping/classic.hpp"
#include "shaping/design/flight_model.hpp"
#include "shaping/identify.hpp"

namespace gsashape::python {
namespace {

std::string numbers(const std::vector<double>& v) {
  std::ostringstream o;
  o << "[";
  for (std::size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << app::fmt(v[i]);
  return o.str() + "]";
}

dynamics::Shaper shaper_of(const py::handle& h, const std::string& field) {
  if (py::isinstance<dynamics::Shaper>(h)) return h.cast<dynamics::Shaper>();
  if (py::isinstance<py::dict>(h)) {
    const auto d = h.cast<py::dict>();
    if (!d.contains("times") || !d.contains("amplitudes")) {
      bad_argument(field, "expected a dict with 'times' and 'amplitudes'");
    }
    return dynamics::Shaper(d["times"].cast<std::vector<double>>(),
                            d["amplitudes"].cast<std::vector<double>>());
  }
  return app::read_shaper_file(path_of(h), "--shaper-file", app::ShaperMessages::kShaper);
}

/// The flight of a command: config (file or defaults), then keywords, as apps' flags.
dynamics::FlightScenario scenario_of(const py::object& config, const py::object& shaper,
                                     std::optional<double> duration, std::optional<double> rtol,
                                     std::optional<double> atol) {
  const Session session(config);
  app::FlightFlags flags;
  flags.duration = duration;
  flags.rtol = rtol;
  flags.atol = atol;
  dynamics::FlightScenario s = app::flight_scenario(session.context(), flags);
  if (!shaper.is_none()) s.shaper = shaper_of(shaper, "shaper");
  return s;
}

// The plant's message names its field; the keyword is mass or length.
void set_plant(dynamics::FlightScenario& s, std::optional<double> mass,
               std::optional<double> length) {
  if (mass) s.plant.payload_mass = *mass;
  if (length) s.plant.cable_length = *length;
  try {
    s.plant.validate();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    if (msg.find("payload_mass") != std::string::npos) bad_argument("mass", msg);
    if (msg.find("cable_length") != std::string::npos) bad_argument("length", msg);
    bad_argument("config", msg);
  }
}

/// One flight with what it was flown with.
struct Flight {
  dynamics::FlightResult r;
  double mass = 0.0, length = 0.0;
  dynamics::Shaper shaper;
};

class FlightModel : public NativeModel {
 public:
  FlightModel(dynamics::FlightScenario scenario, std::vector<std::string> inputs)
      : scenario_(std::move(scenario)), inputs_(std::move(inputs)) {
    design::flight_model(scenario_, inputs_);  // names checked now, not at the first flight
  }
  uq::Model model(const std::vector<std::string>& names) const override {
    return design::flight_model(scenario_, names);
  }
  const std::vector<std::string>& outputs() const override { return design::flight_outputs(); }
  const std::vector<std::string>& inputs() const { return inputs_; }
  const dynamics::FlightScenario& scenario() const { return scenario_; }

 private:
  dynamics::FlightScenario scenario_;
  std::vector<std::string> inputs_;
};

std::vector<shaping::Mode> modes_of(const py::handle& h, const std::string& field) {
  auto one = [&](const py::handle& x) {
    shaping::Mode m;
    if (py::isinstance<shaping::Mode>(x)) {
      m = x.cast<shaping::Mode>();
    } else {
      const auto t = x.cast<std::vector<double>>();
      if (t.size() != 2) bad_argument(field, "expected a Mode or (frequency_hz, damping_ratio)");
      m = shaping::Mode{t[0], t[1]};
    }
    m.validate();
    return m;
  };
  if (py::isinstance<shaping::Mode>(h)) return {one(h)};
  const auto seq = h.cast<py::sequence>();
  if (seq.size() == 0) bad_argument(field, "expected at least one mode");
  if (py::isinstance<py::float_>(seq[0]) || py::isinstance<py::int_>(seq[0])) return {one(h)};
  std::vector<shaping::Mode> out;
  for (const auto& x : seq) out.push_back(one(x));
  return out;
}

dynamics::Shaper per_modes(const py::handle& modes,
                           const std::function<dynamics::Shaper(const shaping::Mode&)>& f) {
  return shaping::cascade_modes(modes_of(modes, "mode"), f);
}

std::string repr(const dynamics::Shaper& s) {
  return "Shaper(times=" + numbers(s.times()) + ", amplitudes=" + numbers(s.amplitudes()) + ")";
}

std::string repr(const shaping::ModeEstimate& e) {
  std::ostringstream o;
  o.precision(6);
  o << "ModeEstimate(frequency_hz=" << e.mode.frequency_hz
    << ", damping_ratio=" << e.mode.damping_ratio << ", swings_used=" << e.decrement.extrema;
  if (!e.ok) o << ", message='" << e.message << "'";
  return o.str() + ")";
}

struct Identification {
  shaping::ModeEstimate alpha, beta;
  double mass = 0.0, length = 0.0;
  shaping::FlightWindow window;
};

py::array_t<double> trace_array(const std::vector<double>& v) { return to_numpy(v); }

// Modes, shapers and the classic shaper formulas.
void bind_shapers(py::module_& m) {
  py::class_<shaping::Mode>(m, "Mode", "A lightly damped mode: damped frequency [Hz], ratio.")
      .def(py::init([](double f, double zeta) {
             shaping::Mode mode{f, zeta};
             mode.validate();
             return mode;
           }),
           py::arg("frequency_hz"), py::arg("damping_ratio") = 0.0)
      .def_readonly("frequency_hz", &shaping::Mode::frequency_hz)
      .def_readonly("damping_ratio", &shaping::Mode::damping_ratio)
      .def("__repr__", [](const shaping::Mode& md) {
        std::ostringstream o;
        o << "Mode(frequency_hz=" << app::fmt(md.frequency_hz)
          << ", damping_ratio=" << app::fmt(md.damping_ratio) << ")";
        return o.str();
      });

  py::class_<dynamics::Shaper>(m, "Shaper",
                               "An impulse sequence: times [s] and amplitudes summing to 1.")
      .def(py::init<>())
      .def(py::init<std::vector<double>, std::vector<double>>(), py::arg("times"),
           py::arg("amplitudes"))
      .def_static(
          "load", [](const py::object& path) { return shaper_of(path, "path"); }, py::arg("path"),
          "Reads a shaper file {\"times\": [...], \"amplitudes\": [...]}.")
      .def_property_readonly("times", [](const dynamics::Shaper& s) { return to_numpy(s.times()); })
      .def_property_readonly("amplitudes",
                             [](const dynamics::Shaper& s) { return to_numpy(s.amplitudes()); })
      .def_property_readonly("duration", &dynamics::Shaper::duration)
      .def("__len__", &dynamics::Shaper::size)
      .def("merged", &dynamics::Shaper::merged, py::arg("tolerance") = dynamics::kMergeTolerance)
      .def("residual_vibration",
           py::vectorize([](const dynamics::Shaper* s, double f, double zeta) {
             // A pointer: pybind11 2.10's vectorize cannot pass a const reference.
             return shaping::residual_vibration(*s, f, zeta);
           }),
           py::arg("frequency_hz"), py::arg("damping_ratio") = 0.0,
           "Residual vibration [%] of a mode after the last impulse (vectorised over f).")
      .def(
          "insensitivity",
          [](const dynamics::Shaper& s, double f, double zeta, double tolerance) {
            shaping::InsensitivityOptions o;
            o.tolerance = tolerance;
            const auto b = shaping::insensitivity(s, f, zeta, o);
            py::dict d;
            d["meets_tolerance"] = b.meets_tolerance;
            d["f_low"] = b.f_low;
            d["f_high"] = b.f_high;
            d["width"] = b.width;
            return d;
          },
          py::arg("frequency_hz"), py::arg("damping_ratio") = 0.0, py::arg("tolerance") = 5.0,
          "The band around f where the residual vibration stays <= tolerance [%].")
      .def(
          "to_dict", [](const dynamics::Shaper& s) { return to_python(app::shaper_json(s)); },
          "{'times': [...], 'amplitudes': [...]}, the shaper file's content.")
      .def(
          "save",
          [](const dynamics::Shaper& s, const py::object& path) {
            app::write_file_atomic(path_of(path), app::shaper_json(s).dump(2) + "\n");
          },
          py::arg("path"), "Writes the shaper file (for --shaper-file or design's start).")
      .def(py::self == py::self)
      .def("__repr__", [](const dynamics::Shaper& s) { return repr(s); });

  m.def(
      "zv", [](const py::object& mode) { return per_modes(mode, &shaping::zv); }, py::arg("mode"),
      "ZV shaper of a Mode, (f, zeta), or the cascade over a list of modes.");
  m.def(
      "zvd", [](const py::object& mode) { return per_modes(mode, &shaping::zvd); }, py::arg("mode"),
      "ZVD (the paper's robust shaper), cascaded over a list of modes.");
  m.def(
      "zvdd", [](const py::object& mode) { return per_modes(mode, &shaping::zvdd); },
      py::arg("mode"));
  m.def(
      "zv_power",
      [](const py::object& mode, int n) {
        return per_modes(mode, [n](const shaping::Mode& md) { return shaping::zv_power(md, n); });
      },
      py::arg("mode"), py::arg("n"), "n ZV shapers convolved (n = 2: ZVD).");
  m.def(
      "ei",
      [](const py::object& mode, double v_tol) {
        return per_modes(mode, [v_tol](const shaping::Mode& md) { return shaping::ei(md, v_tol); });
      },
      py::arg("mode"), py::arg("v_tol") = 0.05, "Extra-insensitive shaper for vibration v_tol.");
  m.def(
      "minimax",
      [](const py::object& mode, double lower, double upper) {
        const shaping::MinimaxBand band{lower, upper};
        band.validate();
        return per_modes(mode,
                         [band](const shaping::Mode& md) { return shaping::minimax(md, band); });
      },
      py::arg("mode"), py::arg("lower_ratio") = 0.7, py::arg("upper_ratio") = 1.3,
      "Minimax three-impulse shaper over the band [lower, upper] x omega_d.");
  m.def(
      "classic_set",
      [](const py::object& modes, double lower, double upper) {
        py::dict d;
        for (auto& ns : shaping::classic_set(modes_of(modes, "modes"), {lower, upper})) {
          d[py::str(ns.name)] = py::cast(ns.shaper);
        }
        return d;
      },
      py::arg("modes"), py::arg("lower_ratio") = 0.7, py::arg("upper_ratio") = 1.3,
      "{'nonrobust': ZV, 'robust': ZVD, 'minimax': ...}, each cascaded over the modes.");
  m.def(
      "cascade", [](const std::vector<dynamics::Shaper>& s) { return shaping::cascade(s); },
      py::arg("shapers"), "The convolution of shapers.");
}

// One flight, its trace, and the flight as a model of named inputs.
void bind_flights(py::module_& m) {
  py::class_<dynamics::Trace>(m, "Trace", "A flight sampled uniformly (NumPy arrays).")
      .def_property_readonly("t", [](const dynamics::Trace& t) { return trace_array(t.t); })
      .def_property_readonly("x", [](const dynamics::Trace& t) { return trace_array(t.x); })
      .def_property_readonly("y", [](const dynamics::Trace& t) { return trace_array(t.y); })
      .def_property_readonly("z", [](const dynamics::Trace& t) { return trace_array(t.z); })
      .def_property_readonly("phi", [](const dynamics::Trace& t) { return trace_array(t.phi); })
      .def_property_readonly("theta", [](const dynamics::Trace& t) { return trace_array(t.theta); })
      .def_property_readonly("psi", [](const dynamics::Trace& t) { return trace_array(t.psi); })
      .def_property_readonly("alpha_deg",
                             [](const dynamics::Trace& t) { return trace_array(t.alpha_deg); })
      .def_property_readonly("beta_deg",
                             [](const dynamics::Trace& t) { return trace_array(t.beta_deg); })
      .def("__len__", &dynamics::Trace::size)
      .def("__repr__", [](const dynamics::Trace& t) {
        return "Trace(" + std::to_string(t.size()) + " samples)";
      });

  py::class_<Flight>(m, "Flight", "One closed-loop flight and its observables (simulate).")
      .def_property_readonly("status",
                             [](const Flight& f) { return dynamics::to_string(f.r.status); })
      .def_property_readonly(
          "ok", [](const Flight& f) { return f.r.status == dynamics::IntegrationStatus::kSuccess; })
      .def_property_readonly("message", [](const Flight& f) { return f.r.message; })
      .def_property_readonly("t_reached_s", [](const Flight& f) { return f.r.t_reached; })
      .def_readonly("payload_mass_kg", &Flight::mass)
      .def_readonly("cable_length_m", &Flight::length)
      .def_readonly("shaper", &Flight::shaper)
      .def_property_readonly("range_alpha_deg", [](const Flight& f) { return f.r.range_alpha_deg; })
      .def_property_readonly("range_beta_deg", [](const Flight& f) { return f.r.range_beta_deg; })
      .def_property_readonly(
          "alpha_extremes_deg",
          [](const Flight& f) { return py::make_tuple(f.r.alpha_min_deg, f.r.alpha_max_deg); })
      .def_property_readonly(
          "beta_extremes_deg",
          [](const Flight& f) { return py::make_tuple(f.r.beta_min_deg, f.r.beta_max_deg); })
      .def_property_readonly("final_position",
                             [](const Flight& f) {
                               return to_numpy(std::vector<double>(f.r.final_position.begin(),
                                                                   f.r.final_position.end()));
                             })
      .def_property_readonly("final_position_error_m",
                             [](const Flight& f) { return f.r.final_position_error; })
      .def_property_readonly("max_tilt_deg", [](const Flight& f) { return f.r.max_tilt_deg; })
      .def_property_readonly("residual_alpha_deg",
                             [](const Flight& f) { return f.r.residual_alpha_deg; })
      .def_property_readonly("residual_beta_deg",
                             [](const Flight& f) { return f.r.residual_beta_deg; })
      .def_property_readonly("steps", [](const Flight& f) { return f.r.steps; })
      .def_property_readonly("rejected_steps", [](const Flight& f) { return f.r.rejected_steps; })
      .def_property_readonly("rhs_evaluations", [](const Flight& f) { return f.r.rhs_evaluations; })
      .def_property_readonly("trace", [](const Flight& f) { return f.r.trace; })
      .def("__repr__", [](const Flight& f) {
        std::ostringstream o;
        o.precision(6);
        o << "Flight(status='" << dynamics::to_string(f.r.status) << "', mass=" << f.mass
          << ", length=" << f.length << ", range_alpha_deg=" << f.r.range_alpha_deg
          << ", range_beta_deg=" << f.r.range_beta_deg << ", impulses=" << f.shaper.size()
          << ", trace=" << f.r.trace.size() << " samples)";
        return o.str();
      });

  m.def(
      "simulate",
      [](std::optional<double> mass, std::optional<double> length, const py::object& shaper,
         const py::object& config, std::optional<double> duration, std::optional<double> rtol,
         std::optional<double> atol, double trace_interval) {
        dynamics::FlightScenario s = scenario_of(config, shaper, duration, rtol, atol);
        set_plant(s, mass, length);
        if (!(trace_interval >= 0.0) || !std::isfinite(trace_interval)) {
          bad_argument("trace_interval", "= " + std::to_string(trace_interval) +
                                             ": expected a finite value >= 0 (0: no trace)");
        }
        s.options.trace_interval = trace_interval;
        const dynamics::Reference reference = s.reference();
        Flight f{
            {}, s.plant.payload_mass, s.plant.cable_length, s.shaper.value_or(dynamics::Shaper())};
        {
          py::gil_scoped_release release;
          f.r = dynamics::simulate_flight(s.plant, s.controller, reference, s.options);
        }
        return f;
      },
      py::arg("mass") = py::none(), py::arg("length") = py::none(), py::kw_only(),
      py::arg("shaper") = py::none(), py::arg("config") = py::none(),
      py::arg("duration") = py::none(), py::arg("rtol") = py::none(), py::arg("atol") = py::none(),
      py::arg("trace_interval") = 0.01,
      R"(One closed-loop flight, as `gsashape simulate`.

mass [kg], length [m]: the payload (default: the config's, 0.6 and 1).
shaper: a Shaper, {'times', 'amplitudes'}, a shaper file path, or None (unshaped).
config: a TOML config file (the program's --config), or None for the defaults.
trace_interval [s]: sampling of the returned trace (0: none).
A failed integration is a status ('ok' False), not an exception.)");

  py::class_<NativeModel>(m, "NativeModel", "A model implemented in C++ (see FlightModel).")
      .def_property_readonly("outputs", &NativeModel::outputs);
  py::class_<FlightModel, NativeModel>(
      m, "FlightModel",
      "The flight as a model of named inputs (outputs range_alpha_deg, range_beta_deg), for "
      "mc() and pce(): flown by C++ on every core with the GIL released.")
      .def(py::init([](const std::vector<std::string>& inputs, const py::object& shaper,
                       const py::object& config, std::optional<double> duration,
                       std::optional<double> rtol, std::optional<double> atol, unsigned threads) {
             FlightModel fm(scenario_of(config, shaper, duration, rtol, atol), inputs);
             fm.threads = threads;
             return fm;
           }),
           py::kw_only(), py::arg("inputs") = std::vector<std::string>{"mass", "length"},
           py::arg("shaper") = py::none(), py::arg("config") = py::none(),
           py::arg("duration") = py::none(), py::arg("rtol") = py::none(),
           py::arg("atol") = py::none(), py::arg("threads") = 0)
      .def_property_readonly("inputs", &FlightModel::inputs)
      .def_property_readonly(
          "shaper",
          [](const FlightModel& fm) { return fm.scenario().shaper.value_or(dynamics::Shaper()); })
      .def(
          "__call__",
          [](const FlightModel& fm, const py::object& x_arg, const py::object& progress) {
            const Eigen::MatrixXd x = matrix_of(x_arg, fm.inputs().size(), "X");
            const uq::Model model = fm.model(fm.inputs());
            ProgressRelay relay(progress);
            uq::BatchOptions bo;
            bo.threads = fm.threads;
            if (relay.active())
              bo.progress = [&relay](std::size_t d, std::size_t t) { relay(d, t); };
            uq::BatchResult r;
            {
              py::gil_scoped_release release;
              r = uq::evaluate_batch(model, x, bo);
            }
            relay.rethrow();
            if (r.outputs.cols() == 0) {
              throw app::ComputationError("every flight failed: " + r.failures.front().message);
            }
            return to_numpy(r.outputs);
          },
          py::arg("X"), py::arg("progress") = py::none(),
          "The outputs at points X (points x inputs); a failed flight's row is NaN.")
      .def("__repr__", [](const FlightModel& fm) {
        std::string s = "FlightModel(inputs=[";
        for (std::size_t i = 0; i < fm.inputs().size(); ++i)
          s += (i ? ", '" : "'") + fm.inputs()[i] + "'";
        const auto& shaper = fm.scenario().shaper;
        return s + "], impulses=" + std::to_string(shaper ? shaper->size() : 0) + ")";
      });
}

// Identification of the swing modes from signals and flights.
void bind_identification(py::module_& m) {
  py::class_<shaping::ModeEstimate>(m, "ModeEstimate", "A mode identified from a signal.")
      .def_readonly("ok", &shaping::ModeEstimate::ok)
      .def_readonly("message", &shaping::ModeEstimate::message)
      .def_readonly("mode", &shaping::ModeEstimate::mode)
      .def_property_readonly("frequency_hz",
                             [](const shaping::ModeEstimate& e) { return e.mode.frequency_hz; })
      .def_property_readonly("damping_ratio",
                             [](const shaping::ModeEstimate& e) { return e.mode.damping_ratio; })
      .def_property_readonly(
          "log_decrement", [](const shaping::ModeEstimate& e) { return e.decrement.log_decrement; })
      .def_property_readonly(
          "frequency_from_extrema_hz",
          [](const shaping::ModeEstimate& e) { return e.decrement.frequency_hz; })
      .def_property_readonly("swings_used",
                             [](const shaping::ModeEstimate& e) { return e.decrement.extrema; })
      .def("__repr__", [](const shaping::ModeEstimate& e) { return repr(e); });

  py::class_<Identification>(m, "Identification", "The swing modes of one flight (identify).")
      .def_readonly("alpha", &Identification::alpha)
      .def_readonly("beta", &Identification::beta)
      .def_readonly("payload_mass_kg", &Identification::mass)
      .def_readonly("cable_length_m", &Identification::length)
      .def_property_readonly(
          "window_s",
          [](const Identification& i) { return py::make_tuple(i.window.t_start, i.window.t_end); })
      .def_property_readonly(
          "modes",
          [](const Identification& i) {
            return std::vector<shaping::Mode>{i.alpha.mode, i.beta.mode};
          },
          "[alpha, beta], for the classic shapers.")
      .def("__repr__", [](const Identification& i) {
        return "Identification(alpha=" + repr(i.alpha) + ", beta=" + repr(i.beta) + ")";
      });

  m.def(
      "identify",
      [](std::optional<double> mass, std::optional<double> length, const py::object& shaper,
         const py::object& config, std::optional<double> duration, std::optional<double> rtol,
         std::optional<double> atol, double window_start, std::optional<double> window_end,
         const std::string& interpolation, int zero_padding) {
        dynamics::FlightScenario s = scenario_of(config, shaper, duration, rtol, atol);
        set_plant(s, mass, length);
        shaping::IdentifyOptions id;
        if (interpolation == "log-parabolic") {
          id.peak.interpolation = shaping::PeakInterpolation::kLogParabolic;
        } else if (interpolation == "dtft") {
          id.peak.interpolation = shaping::PeakInterpolation::kDtftGoldenSection;
        } else {
          bad_argument("interpolation",
                       "= '" + interpolation + "': expected 'log-parabolic' or 'dtft'");
        }
        id.peak.spectrum.zero_padding = zero_padding;
        try {
          id.peak.spectrum.validate();
        } catch (const std::invalid_argument& e) {
          bad_argument("zero_padding", e.what());
        }
        const shaping::FlightWindow window{window_start, window_end.value_or(s.options.duration)};
        if (!std::isfinite(window.t_start) || window.t_start < 0.0 ||
            !(window.t_end > window.t_start)) {
          bad_argument("window_start",
                       "= " + std::to_string(window.t_start) +
                           ": expected 0 <= start < end = " + std::to_string(window.t_end) + " s");
        }
        s.options.trace_interval = 0.01;  // as `gsashape identify`
        const dynamics::Reference reference = s.reference();
        shaping::FlightIdentification r;
        {
          py::gil_scoped_release release;
          r = shaping::identify_flight(s.plant, s.controller, reference, s.options, window, id);
        }
        if (r.flight.status != dynamics::IntegrationStatus::kSuccess) {
          throw app::ComputationError("integration failed: " + r.flight.message);
        }
        for (const auto* e : {&r.modes.alpha, &r.modes.beta}) {
          if (!e->ok) throw app::ComputationError("identification failed: " + e->message);
        }
        return Identification{r.modes.alpha, r.modes.beta, s.plant.payload_mass,
                              s.plant.cable_length, r.used};
      },
      py::arg("mass") = py::none(), py::arg("length") = py::none(), py::kw_only(),
      py::arg("shaper") = py::none(), py::arg("config") = py::none(),
      py::arg("duration") = py::none(), py::arg("rtol") = py::none(), py::arg("atol") = py::none(),
      py::arg("window_start") = shaping::FlightWindow{}.t_start, py::arg("window_end") = py::none(),
      py::arg("interpolation") = "log-parabolic",
      py::arg("zero_padding") = shaping::SpectrumOptions{}.zero_padding,
      "The alpha and beta swing modes of one flight, as `gsashape identify`.");
  m.def(
      "identify_signal",
      [](const std::vector<double>& signal, double dt) {
        return shaping::identify_mode(signal, dt);
      },
      py::arg("signal"), py::arg("dt"),
      "A mode from a uniformly sampled signal (interval dt [s]): spectral peak and "
      "logarithmic decrement.");
}

}  // namespace

void bind_flight(py::module_& m) {
  bind_shapers(m);
  bind_flights(m);
  bind_identification(m);
}

}  // namespace gsashape::python
