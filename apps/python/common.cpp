#include "apps/python/common.hpp"

#include <pybind11/stl.h>

#include <cctype>
#include <cmath>
#include <stdexcept>

#include "apps/distribution_spec.hpp"
#include "uq/distribution_text.hpp"

namespace gsashape::python {

void bad_argument(const std::string& field, const std::string& message) {
  throw std::invalid_argument(field + (message.starts_with("= ") ? " " : ": ") + message);
}

uq::JointDistribution joint_of(const py::handle& inputs, const std::string& field) {
  if (py::isinstance<uq::JointDistribution>(inputs)) return inputs.cast<uq::JointDistribution>();
  if (!py::isinstance<py::dict>(inputs)) {
    bad_argument(field, "expected a JointDistribution or a dict {name: Distribution}, got " +
                            std::string(py::str(py::type::handle_of(inputs).attr("__name__"))));
  }
  std::vector<std::string> names;
  std::vector<uq::Distribution> marginals;
  for (const auto& [key, value] : inputs.cast<py::dict>()) {
    if (!py::isinstance<py::str>(key)) bad_argument(field, "expected input names as str keys");
    names.push_back(key.cast<std::string>());
    if (py::isinstance<uq::Distribution>(value)) {
      marginals.push_back(value.cast<uq::Distribution>());
    } else if (py::isinstance<py::str>(value)) {
      // apps' parser: the same text as `--input NAME=SPEC`, the same message.
      marginals.push_back(
          app::parse_distribution(field + "[" + names.back() + "]", value.cast<std::string>()));
    } else {
      bad_argument(field + "[" + names.back() + "]",
                   "expected a Distribution (e.g. gsashape.Uniform(0, 1)) or a spec text");
    }
  }
  try {
    return uq::JointDistribution(std::move(names), std::move(marginals));
  } catch (const std::invalid_argument& e) {
    bad_argument(field, e.what());
  }
}

Eigen::MatrixXd matrix_of(const py::handle& array, std::size_t dim, const std::string& field) {
  py::array_t<double, py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::forcecast>::ensure(array);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) bad_argument(field, "expected an array of numbers");
  if (a.ndim() == 1 && dim == 1) a = a.reshape({a.shape(0), py::ssize_t{1}});
  if (a.ndim() != 2) {
    bad_argument(field, "expected a 2-D array (points x " + std::to_string(dim) + " inputs), got " +
                            std::to_string(a.ndim()) + " dimensions");
  }
  if (static_cast<std::size_t>(a.shape(1)) != dim) {
    bad_argument(field, "expected " + std::to_string(dim) + " columns (one per input), got " +
                            std::to_string(a.shape(1)));
  }
  if (a.shape(0) == 0) bad_argument(field, "expected at least one point, got none");
  const auto r = a.unchecked<2>();
  Eigen::MatrixXd m(a.shape(0), a.shape(1));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    for (py::ssize_t j = 0; j < a.shape(1); ++j) {
      if (!std::isfinite(r(i, j))) {
        bad_argument(field, "row " + std::to_string(i) + ", column " + std::to_string(j) + " = " +
                                std::to_string(r(i, j)) + ": expected a finite number");
      }
      m(i, j) = r(i, j);
    }
  }
  return m;
}

py::array_t<double> to_numpy(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto w = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) w(i, j) = m(i, j);
  return a;
}

py::array_t<double> to_numpy(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  auto w = a.mutable_unchecked<1>();
  for (Eigen::Index i = 0; i < v.size(); ++i) w(i) = v[i];
  return a;
}

py::array_t<double> to_numpy(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

namespace {
app::AppConfig load_config(const py::object& path) {
  if (path.is_none()) return app::AppConfig();
  return app::AppConfig::load(path_of(path));
}
}  // namespace

Session::Session(const py::object& path)
    : config_(load_config(path)), context_{config_, true, false,
                                           out_,    err_, path.is_none() ? "" : path_of(path)} {}

void ProgressRelay::operator()(std::size_t done, std::size_t total) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (error_ || callback_.is_none()) return;
  py::gil_scoped_acquire gil;
  try {
    callback_(done, total);
  } catch (...) {
    error_ = std::current_exception();
  }
}

void ProgressRelay::operator()(const std::string& stage, long done, long total) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (error_ || callback_.is_none()) return;
  py::gil_scoped_acquire gil;
  try {
    callback_(stage, done, total);
  } catch (...) {
    error_ = std::current_exception();
  }
}

void ProgressRelay::rethrow() {
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

PythonBatch evaluate_python(const py::object& model, const Eigen::Ref<const Eigen::MatrixXd>& x,
                            std::size_t batch_size, ProgressRelay& progress) {
  if (!PyCallable_Check(model.ptr())) {
    bad_argument("model", "expected a callable f(X) -> outputs (X: points x inputs)");
  }
  const auto n = static_cast<std::size_t>(x.rows());
  const std::size_t step = batch_size == 0 ? n : batch_size;
  PythonBatch out;
  for (std::size_t start = 0; start < n; start += step) {
    const std::size_t count = std::min(step, n - start);
    const auto rows = static_cast<Eigen::Index>(count);
    const Eigen::MatrixXd chunk = x.middleRows(static_cast<Eigen::Index>(start), rows);
    py::object y = model(to_numpy(chunk));
    py::array_t<double, py::array::forcecast> a;
    try {
      a = py::array_t<double, py::array::forcecast>::ensure(y);
    } catch (const py::error_already_set&) {
      a = {};
    }
    if (!a || (a.ndim() != 1 && a.ndim() != 2)) {
      bad_argument("model",
                   "expected it to return a 1-D or 2-D array of numbers, one entry or "
                   "row per point");
    }
    if (static_cast<std::size_t>(a.shape(0)) != count) {
      bad_argument("model", "returned " + std::to_string(a.shape(0)) + " rows for " +
                                std::to_string(count) + " points (expected one per point)");
    }
    const bool single = a.ndim() == 1;
    const Eigen::Index cols = single ? 1 : a.shape(1);
    if (start == 0) {
      out.single_output = single;
      out.outputs.resize(x.rows(), cols);
    } else if (single != out.single_output || cols != out.outputs.cols()) {
      bad_argument("model", "returned " + std::to_string(cols) + " outputs per point in a " +
                                "later batch, " + std::to_string(out.outputs.cols()) +
                                " in the first");
    }
    if (cols == 0) bad_argument("model", "returned no outputs");
    for (Eigen::Index k = 0; k < rows; ++k) {
      const Eigen::Index row = static_cast<Eigen::Index>(start) + k;
      bool finite = true;
      for (Eigen::Index j = 0; j < cols; ++j) {
        const double v = single ? a.at(k) : a.at(k, j);
        out.outputs(row, j) = v;
        finite = finite && std::isfinite(v);
      }
      if (!finite) {
        // As uq::evaluate_batch: a failed sample is a NaN row and a message.
        out.outputs.row(row).setConstant(std::nan(""));
        out.failures.push_back({static_cast<std::size_t>(row), "non-finite model output"});
      }
    }
    progress(start + count, n);
    progress.rethrow();
  }
  return out;
}

std::vector<std::string> output_names(const py::object& names, std::size_t count, bool single) {
  std::vector<std::string> out;
  if (names.is_none()) {
    if (single) return {"y"};
    for (std::size_t j = 0; j < count; ++j) out.push_back("y" + std::to_string(j));
    return out;
  }
  if (py::isinstance<py::str>(names)) {
    out.push_back(names.cast<std::string>());
  } else {
    out = names.cast<std::vector<std::string>>();
  }
  if (out.size() != count) {
    bad_argument("outputs", "expected " + std::to_string(count) + " names (one per output), got " +
                                std::to_string(out.size()));
  }
  return out;
}

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& e : j) l.append(to_python(e));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    default:
      return py::none();
  }
}

std::string keyword_message(const std::string& message) {
  std::string out;
  for (std::size_t i = 0; i < message.size(); ++i) {
    const bool at_word = i == 0 || message[i - 1] == ' ' || message[i - 1] == '(';
    if (at_word && message.compare(i, 2, "--") == 0 && i + 2 < message.size() &&
        std::isalpha(static_cast<unsigned char>(message[i + 2]))) {
      i += 2;
      std::string flag;
      while (i < message.size() &&
             (std::isalnum(static_cast<unsigned char>(message[i])) || message[i] == '-')) {
        flag += message[i] == '-' ? '_' : message[i];
        ++i;
      }
      // The keywords of design() that take lists are plural.
      if (flag == "shapley_limit" || flag == "constraint") flag += 's';
      out += flag;
      --i;
    } else {
      out += message[i];
    }
  }
  return out;
}

std::string path_of(const py::handle& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

}  // namespace gsashape::python
