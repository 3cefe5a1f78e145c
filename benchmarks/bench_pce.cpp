// Polynomial chaos fitting: time against runs and terms; dense Householder QR
// against SuiteSparseQR (on PCE designs, which are dense, and on sparse
// matrices of the same shape); projection against regression; the cost of one
// more output through a reused Fitter; LARS; and OpenTURNS 1.20 on the same
// basis and runs (when /usr/bin/python3 has openturns). Prints markdown tables.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "surrogate/fit.hpp"

using namespace gsashape::surrogate;

namespace {

using Clock = std::chrono::steady_clock;

template <class F>
double seconds(F&& f, int min_reps = 1, double min_time = 0.2) {
  std::vector<double> t;
  const auto start = Clock::now();
  while (static_cast<int>(t.size()) < min_reps ||
         std::chrono::duration<double>(Clock::now() - start).count() < min_time) {
    const auto a = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - a).count());
    if (t.size() >= 50) break;
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];  // median
}

Eigen::MatrixXd uniform_points(Eigen::Index n, Eigen::Index d, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd p(n, d);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = u(rng);
  return p;
}

double ishigami(const Eigen::Ref<const Eigen::VectorXd>& z) {
  const double pi = std::numbers::pi;
  return std::sin(pi * z[0]) + 7.0 * std::pow(std::sin(pi * z[1]), 2) +
         0.1 * std::pow(pi * z[2], 4) * std::sin(pi * z[0]);
}

Eigen::VectorXd apply_ishigami(const Eigen::Ref<const Eigen::MatrixXd>& z) {
  Eigen::VectorXd y(z.rows());
  for (Eigen::Index k = 0; k < z.rows(); ++k) y[k] = ishigami(z.row(k).transpose());
  return y;
}

// Random sparse N x P with the given density, plus a scaled identity block so it has full rank.
Eigen::MatrixXd sparse_matrix(Eigen::Index n, Eigen::Index p, double density, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, p);
  for (Eigen::Index j = 0; j < p; ++j) {
    a(j, j) = 1.0;
    for (Eigen::Index i = 0; i < n; ++i)
      if (u(rng) < density) a(i, j) = g(rng);
  }
  return a;
}

double time_qr(const Eigen::MatrixXd& a, QrBackend b) {
  LeastSquaresOptions o;
  o.backend = b;
  return seconds([&] { LeastSquaresFactorization ls(a, o); }, 1, 0.15);
}

}  // namespace

int main() {
  std::cout << "# bench_pce\n\n";
  const std::vector<OrthonormalFamily> f3(3, OrthonormalFamily::legendre());

  std::cout
      << "## Least-squares QR: dense PCE designs (d = 3 Legendre, uniform runs)\n\n"
      << "| degree | terms P | runs N | density | householder [ms] | colpiv [ms] | spqr [ms] |\n"
      << "|---|---|---|---|---|---|---|\n";
  for (unsigned p : {4u, 7u, 10u}) {
    const PolynomialBasis basis(f3, MultiIndexSet::total_degree(3, p));
    const auto terms = static_cast<Eigen::Index>(basis.size());
    for (Eigen::Index mult : {2, 8}) {
      const Eigen::MatrixXd a = basis.design_matrix(uniform_points(mult * terms, 3, p * 10 + mult));
      std::printf("| %u | %ld | %ld | %.2f | %.3f | %.3f | %.3f |\n", p, static_cast<long>(terms),
                  static_cast<long>(a.rows()), (a.array() != 0.0).cast<double>().mean(),
                  1e3 * time_qr(a, QrBackend::kHouseholder),
                  1e3 * time_qr(a, QrBackend::kColPivHouseholder),
                  1e3 * time_qr(a, QrBackend::kSuiteSparse));
    }
  }

  std::cout << "\n## Least-squares QR: sparse matrices of PCE shapes\n\n"
            << "| P | N | density | householder [ms] | colpiv [ms] | spqr [ms] "
               "|\n|---|---|---|---|---|---|\n";
  for (Eigen::Index p : {56, 120, 286}) {
    for (double density : {0.01, 0.05, 0.2}) {
      const Eigen::MatrixXd a = sparse_matrix(8 * p, p, density, static_cast<std::uint64_t>(p));
      std::printf("| %ld | %ld | %.2f | %.3f | %.3f | %.3f |\n", static_cast<long>(p),
                  static_cast<long>(a.rows()), (a.array() != 0.0).cast<double>().mean(),
                  1e3 * time_qr(a, QrBackend::kHouseholder),
                  1e3 * time_qr(a, QrBackend::kColPivHouseholder),
                  1e3 * time_qr(a, QrBackend::kSuiteSparse));
    }
  }

  std::cout << "\n## Projection vs regression (Ishigami, total degree n - 1)\n\n"
            << "| n per input | terms | grid nodes | project() [ms] | Fitter(projection) build + "
               "fit [ms] "
               "| OLS on 2P runs build + fit [ms] | LARS on 2P runs [ms] "
               "|\n|---|---|---|---|---|---|---|\n";
  for (unsigned n : {5u, 9u, 13u}) {
    const auto rule = tensor_gauss_grid(f3, {n, n, n});
    const PolynomialBasis basis(f3, MultiIndexSet::total_degree(3, n - 1));
    const Eigen::VectorXd y = apply_ishigami(rule.nodes);
    const double tp = seconds([&] { project(basis, rule, y); });
    const double tf = seconds([&] { Fitter(basis, rule).fit_one(y); });
    const auto runs = static_cast<Eigen::Index>(2 * basis.size());
    const Eigen::MatrixXd z = uniform_points(runs, 3, n);
    const Eigen::VectorXd yr = apply_ishigami(z);
    const double to = seconds([&] { Fitter(basis, z).fit_one(yr); });
    FitOptions lo;
    lo.method = FitMethod::kLars;
    const double tl = seconds([&] { Fitter(basis, z, lo).fit_one(yr); });
    std::printf("| %u | %zu | %ld | %.3f | %.3f | %.3f | %.3f |\n", n, basis.size(),
                static_cast<long>(rule.nodes.rows()), 1e3 * tp, 1e3 * tf, 1e3 * to, 1e3 * tl);
  }

  std::cout << "\n## One more output through a reused Fitter (the optimiser's inner loop)\n\n"
            << "| method | terms | runs | build [ms] | fit_one [us] |\n|---|---|---|---|---|\n";
  {
    const std::vector<OrthonormalFamily> f2(2, OrthonormalFamily::legendre());
    const auto rule = tensor_gauss_grid(f2, {8, 8});
    const PolynomialBasis basis(f2, MultiIndexSet::total_degree(2, 7));
    const Eigen::VectorXd y = rule.nodes.col(0).array().sin() * rule.nodes.col(1).array().exp();
    std::optional<Fitter> fp;
    const double bp = seconds([&] { fp.emplace(basis, rule); });
    const double up = seconds([&] { fp->fit_one(y); });
    std::printf("| projection | %zu | %ld | %.3f | %.2f |\n", basis.size(),
                static_cast<long>(rule.nodes.rows()), 1e3 * bp, 1e6 * up);
    const Eigen::MatrixXd z = uniform_points(128, 2, 1);
    const Eigen::VectorXd yr = z.col(0).array().sin() * z.col(1).array().exp();
    std::optional<Fitter> fo;
    const double bo = seconds([&] { fo.emplace(basis, z); });
    const double uo = seconds([&] { fo->fit_one(yr); });
    std::printf("| ols | %zu | 128 | %.3f | %.2f |\n", basis.size(), 1e3 * bo, 1e6 * uo);
  }

  // OpenTURNS on the same basis and runs.
  std::cout << "\n## OpenTURNS 1.20 on the same basis and runs (Ishigami, d = 3)\n\n";
  const char* python = "/usr/bin/python3";
  const std::string script = std::string(GSASHAPE_SOURCE_DIR) + "/scripts/openturns_peer.py";
  if (std::system((std::string(python) + " -c 'import openturns' 2>/dev/null").c_str()) != 0) {
    std::cout << "python3-openturns not installed: comparison skipped.\n";
    return 0;
  }
  std::cout << "| method | degree | terms | runs | gsashape [ms] | OpenTURNS [ms] | terms kept "
               "(ours / OT) "
               "| max coefficient difference | mean (ours / OT) "
               "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (unsigned p : {6u, 10u}) {
    const PolynomialBasis basis(f3, MultiIndexSet::total_degree(3, p));
    const Eigen::Index runs = static_cast<Eigen::Index>(3 * basis.size());
    const Eigen::MatrixXd z = uniform_points(runs, 3, 100 + p);
    const Eigen::VectorXd y = apply_ishigami(z);
    const std::string csv = "/tmp/gsashape_bench_pce_" + std::to_string(p) + ".csv";
    {
      std::ofstream out(csv);
      out.precision(17);
      out << "z1,z2,z3,y\n";
      for (Eigen::Index k = 0; k < runs; ++k)
        out << z(k, 0) << "," << z(k, 1) << "," << z(k, 2) << "," << y[k] << "\n";
    }
    for (const char* m : {"ols", "lars"}) {
      FitOptions o;
      o.method = fit_method_from_string(m);
      std::optional<OutputFit> fit;
      const double ours = seconds([&] { fit = Fitter(basis, z, o).fit_one(y); });
      const std::string cmd =
          std::string(python) + " " + script + " " + csv + " 3 " + std::to_string(p) + " " + m;
      std::string text;
      if (FILE* pipe = popen(cmd.c_str(), "r")) {
        char buf[4096];
        while (fgets(buf, sizeof buf, pipe)) text += buf;
        pclose(pipe);
      }
      const auto j = nlohmann::json::parse(text);
      std::map<MultiIndex, double> ot;
      for (const auto& c : j["coefficients"])
        ot[c["index"].get<MultiIndex>()] = c["value"].get<double>();
      std::map<MultiIndex, double> us;
      const auto& e = *fit->expansion;
      for (std::size_t k = 0; k < e.basis().size(); ++k)
        us[e.basis().indices()[k]] = e.coefficients()[static_cast<Eigen::Index>(k)];
      double diff = 0.0;
      for (const auto& a : basis.indices().indices()) {
        const double cu = us.count(a) ? us[a] : 0.0, co = ot.count(a) ? ot[a] : 0.0;
        diff = std::max(diff, std::abs(cu - co));
      }
      std::printf("| %s | %u | %zu | %ld | %.3f | %.3f | %zu / %zu | %.2e | %.6f / %.6f |\n", m, p,
                  basis.size(), static_cast<long>(runs), 1e3 * ours,
                  1e3 * j["seconds"].get<double>(), us.size(), ot.size(), diff, e.mean(),
                  ot[MultiIndex(3, 0)]);
    }
  }
  return 0;
}
