// The Python module gsashape (docs/python.md): the libraries' distributions,
// PCE fits with exact Sobol indices and Shapley effects, Monte Carlo
// sensitivity of any Python model, flights, shapers and the GSA shaper design.
#include <pybind11/pybind11.h>

#include <stdexcept>

#include "apps/cli.hpp"
#include "apps/python/common.hpp"

#ifndef GSASHAPE_VERSION
#define GSASHAPE_VERSION "unknown"
#endif

PYBIND11_MODULE(gsashape, m) {
  namespace py = pybind11;
  using namespace gsashape;
  m.doc() =
      "gsashape: polynomial chaos surrogates with exact Sobol indices and Shapley effects, "
      "Monte Carlo sensitivity of any model, and uncertainty-aware input shaping for a UAV "
      "with a suspended payload.";
  m.attr("__version__") = GSASHAPE_VERSION;

  // Bad input is ValueError with the library's message (std::invalid_argument
  // already is, in pybind11); apps' messages name command-line flags, which
  // become the keyword arguments. A computation that could not complete (the
  // program's exit code 1) is ComputationError, a RuntimeError.
  static py::exception<app::ComputationError> computation_error(m, "ComputationError",
                                                                PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const app::UsageError& e) {
      PyErr_SetString(PyExc_ValueError, python::keyword_message(e.what()).c_str());
    } catch (const app::ComputationError& e) {
      PyErr_SetString(computation_error.ptr(), e.what());
    }
  });

  python::bind_uq(m);
  python::bind_surrogate(m);
  python::bind_flight(m);
  python::bind_design(m);
}
