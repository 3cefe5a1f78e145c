// The C++ side of benchmarks/python_bindings.py: the same PCE fit as
// gsashape.fit (germ map, then surrogate::fit_outputs), timed in C++, so the
// cost of the binding layer is the difference of the two.
//   bench_python_fit RUNS.csv REPEATS METHOD DEGREE NAME=SPEC...
// RUNS.csv: header row, one input column per NAME, then the output column "y".
// Prints JSON: the median and minimum seconds of one fit, in wall time and in
// the thread's CPU time (what a loaded machine disturbs least: preemption
// adds wall time, not CPU time), and the mean and variance of the expansion
// (to check both sides fitted the same thing).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <ctime>
#include <string>
#include <vector>

#include "apps/distribution_spec.hpp"
#include "apps/io.hpp"
#include "surrogate/fit.hpp"
#include "surrogate/polynomials.hpp"

namespace {
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  using namespace gsashape;
  if (argc < 6) {
    std::cerr << "usage: bench_python_fit RUNS.csv REPEATS METHOD DEGREE NAME=SPEC...\n";
    return 2;
  }
  try {
    const app::CsvTable table = app::read_csv("runs", argv[1]);
    const int repeats = std::stoi(argv[2]);
    surrogate::FitOptions fo;
    fo.method = surrogate::fit_method_from_string(argv[3]);
    const int degree = std::stoi(argv[4]);
    std::vector<std::string> names;
    std::vector<uq::Distribution> dists;
    for (int a = 5; a < argc; ++a) {
      const std::string spec = argv[a];
      const auto eq = spec.find('=');
      names.push_back(spec.substr(0, eq));
      dists.push_back(app::parse_distribution(names.back(), spec.substr(eq + 1)));
    }
    const uq::JointDistribution inputs(names, dists);
    const auto rows = static_cast<Eigen::Index>(table.rows.size());
    Eigen::MatrixXd x(rows, static_cast<Eigen::Index>(names.size()));
    Eigen::MatrixXd y(rows, 1);
    for (Eigen::Index k = 0; k < rows; ++k) {
      for (std::size_t i = 0; i < names.size(); ++i) {
        x(k, static_cast<Eigen::Index>(i)) =
            table.rows[static_cast<std::size_t>(k)][table.column(names[i])];
      }
      y(k, 0) = table.rows[static_cast<std::size_t>(k)][table.column("y")];
    }
    std::vector<double> seconds, cpu;
    surrogate::MultiFit fit;
    for (int r = 0; r < repeats; ++r) {
      const auto start = std::chrono::steady_clock::now();
      const double cpu_start = thread_cpu_seconds();
      const Eigen::MatrixXd z = inputs.to_germ_rows(x);
      fit =
          surrogate::fit_outputs(surrogate::families_of(inputs), z, y, {nullptr, degree, 1.0, fo});
      cpu.push_back(thread_cpu_seconds() - cpu_start);
      seconds.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(seconds.begin(), seconds.end());
    std::sort(cpu.begin(), cpu.end());
    const auto& e = *fit.outputs.at(0).expansion;
    std::printf(
        "{\"median_s\": %.9g, \"min_s\": %.9g, \"cpu_median_s\": %.9g, \"cpu_min_s\": %.9g, "
        "\"mean\": %.17g, \"variance\": %.17g}\n",
        seconds[seconds.size() / 2], seconds.front(), cpu[cpu.size() / 2], cpu.front(), e.mean(),
        e.variance());
  } catch (const std::exception& e) {
    std::cerr << "bench_python_fit: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
