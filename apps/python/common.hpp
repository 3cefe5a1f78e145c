#pragma once
// What every part of the Python module shares: the conversion of Python
// arguments (inputs, point arrays, config paths) into library values, the
// evaluation of a user's vectorised Python model, progress callbacks that may
// be called from worker threads, and JSON as Python objects. The module only
// converts and calls: every number comes from the libraries or apps' shared code.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <cstddef>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "apps/config.hpp"
#include "uq/batch.hpp"
#include "uq/distribution.hpp"

namespace gsashape::python {

namespace py = pybind11;

/// The parts of the module, each adding its classes and functions.
void bind_uq(py::module_& m);
void bind_surrogate(py::module_& m);
void bind_flight(py::module_& m);
void bind_design(py::module_& m);

/// A value error naming a Python argument: "field = value: expected ..." for a
/// message "= value: expected ...", else "field: message".
/// @throws std::invalid_argument always (pybind11 raises it as ValueError).
[[noreturn]] void bad_argument(const std::string& field, const std::string& message);

/// The inputs of a study: a JointDistribution, or a dict {name: Distribution
/// or spec text such as "uniform:0:1"} in its order.
/// @throws std::invalid_argument naming `field` for anything else.
uq::JointDistribution joint_of(const py::handle& inputs, const std::string& field = "inputs");

/// A points array (rows = points, one column per input) as a matrix. A 1-D
/// array is one column when dim == 1.
/// @throws std::invalid_argument naming `field` on a wrong shape or a non-finite entry.
Eigen::MatrixXd matrix_of(const py::handle& array, std::size_t dim, const std::string& field);

/// The rows of a matrix as a new C-ordered NumPy array (n, d), owned by Python.
py::array_t<double> to_numpy(const Eigen::MatrixXd& m);
py::array_t<double> to_numpy(const Eigen::VectorXd& v);
py::array_t<double> to_numpy(const std::vector<double>& v);

/// The config of apps (TOML file, strictly checked, or the defaults when
/// `path` is None) and a Context whose streams collect what apps would print.
class Session {
 public:
  explicit Session(const py::object& path);
  const app::Context& context() const { return context_; }
  /// What apps wrote to its error stream (warnings), for Python's warnings.
  std::string warnings() const { return err_.str(); }

 private:
  app::AppConfig config_;
  std::ostringstream out_, err_;
  app::Context context_;
};

/// A Python progress callback `f(done, total)` (or `f(stage, done, total)`)
/// callable from any thread: each call takes the GIL. The first exception it
/// raises is kept, later calls are skipped, and rethrow() raises it once the
/// library call has returned (the library's threads never see it).
class ProgressRelay {
 public:
  explicit ProgressRelay(py::object callback) : callback_(std::move(callback)) {}
  bool active() const { return !callback_.is_none(); }
  void operator()(std::size_t done, std::size_t total);
  void operator()(const std::string& stage, long done, long total);
  /// With the GIL held: raises the callback's exception, if it raised one.
  void rethrow();

 private:
  py::object callback_;
  std::mutex mutex_;
  std::exception_ptr error_;
};

/// Outputs of a vectorised Python model on the rows of `x`: the model gets
/// NumPy arrays of at most `batch_size` points (0: all at once) and returns
/// one value per point (1-D) or one row of outputs per point (2-D). A row
/// with a non-finite value is a failure of that point (as uq::evaluate_batch
/// treats a C++ model's), NaN in the result. `single_output` tells whether
/// the model returned 1-D arrays. Called with the GIL held.
/// @throws std::invalid_argument naming "model" on a wrong shape or count;
/// the model's own exceptions propagate.
struct PythonBatch {
  Eigen::MatrixXd outputs;
  std::vector<uq::SampleFailure> failures;
  bool single_output = false;
};
PythonBatch evaluate_python(const py::object& model, const Eigen::Ref<const Eigen::MatrixXd>& x,
                            std::size_t batch_size, ProgressRelay& progress);

/// A model implemented in C++ (the flight): evaluated by uq::evaluate_batch
/// on every core, with the GIL released.
class NativeModel {
 public:
  virtual ~NativeModel() = default;
  /// The model of inputs `names` (in the columns' order).
  /// @throws std::invalid_argument naming "input" for a name it does not know.
  virtual uq::Model model(const std::vector<std::string>& names) const = 0;
  virtual const std::vector<std::string>& outputs() const = 0;
  unsigned threads = 0;  ///< worker threads; 0 = all cores
};

/// Output names: `names` (None or a sequence of count strings), or "y" for
/// a single output and "y0", "y1", ... for several.
/// @throws std::invalid_argument naming "outputs" on a wrong count.
std::vector<std::string> output_names(const py::object& names, std::size_t count, bool single);

/// JSON as Python dicts, lists, floats, ints, strings, bools and None.
py::object to_python(const nlohmann::json& j);

/// A message of apps' code with its flags named as Python keywords:
/// "--max-evaluations = 0: ..." -> "max_evaluations = 0: ...".
std::string keyword_message(const std::string& message);

/// Text of a path-like argument (str or os.PathLike).
std::string path_of(const py::handle& path);

}  // namespace gsashape::python
