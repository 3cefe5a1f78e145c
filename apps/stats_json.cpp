#include "apps/stats_json.hpp"

#include <algorithm>

#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "apps/format.hpp"

namespace gsashape::app {
std::vector<OutputReport> output_reports(const uq::SensitivityResult& result,
                                         const std::vector<std::string>& input_names,
                                         const std::vector<std::string>& output_names) {
  if (result.outputs.size() != output_names.size()) {
    throw std::invalid_argument("output_names: expected " + std::to_string(result.outputs.size()) +
                                " names, got " + std::to_string(output_names.size()));
  }
  std::vector<OutputReport> reports;
  for (std::size_t k = 0; k < result.outputs.size(); ++k) {
    const auto& o = result.outputs[k];
    if (o.first.size() != input_names.size()) {
      throw std::invalid_argument("input_names: expected " + std::to_string(o.first.size()) +
                                  " names, got " + std::to_string(input_names.size()));
    }
    OutputReport r;
    r.name = output_names[k];
    r.mean = o.moments.mean;
    r.std = o.moments.std;
    r.mean_ci = o.moments.mean_ci;
    r.std_ci = o.moments.std_ci;
    r.inputs = input_names;
    for (const auto& e : o.first) {
      r.sobol_first.push_back(e.value);
      r.sobol_first_ci.push_back(e.ci);
    }
    for (const auto& e : o.total) {
      r.sobol_total.push_back(e.value);
      r.sobol_total_ci.push_back(e.ci);
    }
    for (const auto& e : o.shapley) {
      r.shapley.push_back(e.value);
      r.shapley_ci.push_back(e.ci);
    }
    for (const auto& q : o.quantiles) r.quantiles.push_back({q.p, q.value, q.ci});
    reports.push_back(std::move(r));
  }
  return reports;
}

bool has_variance(double variance, double mean) {
  constexpr double kRounding = 64 * std::numeric_limits<double>::epsilon();
  const double floor = kRounding * std::abs(mean);
  return variance > floor * floor && variance > 0.0;
}

nlohmann::json outputs_json(const std::vector<OutputReport>& reports) {
  nlohmann::json outputs = nlohmann::json::object();
  for (const auto& r : reports) {
    nlohmann::json j{{"mean", r.mean}, {"std", r.std}};
    if (r.mean_ci) j["mean_ci"] = {r.mean_ci->lo, r.mean_ci->hi};
    if (r.std_ci) j["std_ci"] = {r.std_ci->lo, r.std_ci->hi};
    if (!r.sobol_first.empty()) j["sobol_first"] = per_input(r.inputs, r.sobol_first);
    if (!r.sobol_total.empty()) j["sobol_total"] = per_input(r.inputs, r.sobol_total);
    if (!r.shapley.empty()) j["shapley"] = per_input(r.inputs, r.shapley);
    if (!r.sobol_first_ci.empty()) j["sobol_first_ci"] = per_input(r.inputs, r.sobol_first_ci);
    if (!r.sobol_total_ci.empty()) j["sobol_total_ci"] = per_input(r.inputs, r.sobol_total_ci);
    if (!r.shapley_ci.empty()) j["shapley_ci"] = per_input(r.inputs, r.shapley_ci);
    if (!r.quantiles.empty()) {
      nlohmann::json q = nlohmann::json::object();
      for (const auto& e : r.quantiles) {
        std::ostringstream level;
        level << e.level;  // "0.05", "0.5", "0.95"
        q[level.str()] = {{"value", e.value}};
        if (e.ci) q[level.str()]["ci"] = {e.ci->lo, e.ci->hi};
      }
      j["quantiles"] = std::move(q);
    }
    outputs[r.name] = std::move(j);
  }
  return outputs;
}

void print_outputs(std::ostream& out, const std::vector<OutputReport>& reports, double confidence) {
  std::ostringstream label;
  label << std::lround(confidence * 100) << "% CI";
  print_outputs(out, reports, label.str());
}

void print_outputs(std::ostream& out, const std::vector<OutputReport>& reports,
                   const std::string& interval_label) {
  auto with_ci = [](double v, const std::optional<uq::Interval>& c) {
    std::ostringstream s;
    // Undefined (an index of a zero-variance output) reads "nan", as in
    // every command, never "-nan".
    if (!std::isfinite(v)) return std::string("nan");
    s << std::fixed << std::setprecision(4) << v;
    if (c) s << " [" << c->lo << ", " << c->hi << "]";
    return s.str();
  };
  out << std::left << std::setw(18) << "output" << std::setw(32)
      << ("mean [" + interval_label + "]") << "std [" << interval_label << "]\n";
  for (const auto& r : reports) {
    out << std::setw(18) << r.name << std::setw(32) << with_ci(r.mean, r.mean_ci)
        << with_ci(r.std, r.std_ci) << "\n";
  }
  for (const auto& r : reports) {
    if (r.quantiles.empty()) continue;
    out << std::setw(18) << r.name << "quantiles:";
    for (const auto& q : r.quantiles) {
      std::ostringstream level;
      level << q.level;
      out << "  q" << level.str() << " = " << with_ci(q.value, q.ci);
    }
    out << "\n";
  }
  // Wide enough for the longest input name (config keys such as controller.roll_pitch.kp).
  int input_width = 8;
  for (const auto& r : reports) {
    for (const auto& name : r.inputs) {
      input_width = std::max(input_width, static_cast<int>(name.size()) + 2);
    }
  }
  out << "\n"
      << std::setw(18) << "output" << std::setw(input_width) << "input" << std::setw(28) << "Sobol first"
      << std::setw(28) << "Sobol total"
      << "Shapley\n";
  auto cell = [&](const std::vector<double>& v, const std::vector<uq::Interval>& c, std::size_t i) {
    if (v.empty()) return std::string("-");
    return with_ci(v[i], c.empty() ? std::nullopt : std::optional<uq::Interval>(c[i]));
  };
  for (const auto& r : reports) {
    for (std::size_t i = 0; i < r.inputs.size(); ++i) {
      out << std::setw(18) << (i == 0 ? r.name : "") << std::setw(input_width) << r.inputs[i]
          << std::setw(28)
          << cell(r.sobol_first, r.sobol_first_ci, i) << std::setw(28)
          << cell(r.sobol_total, r.sobol_total_ci, i) << cell(r.shapley, r.shapley_ci, i) << "\n";
    }
  }
  out << std::right;
}

}  // namespace gsashape::app
