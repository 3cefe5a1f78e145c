// Adaptive multi-element PCE (issue 19) against the study's quadrature reference
// and the hand-split multi-element PCE (split at L = 0.5 m), on the flight
// model (m, L) -> (R_alpha, R_beta) [deg], 15-s paper step, default tolerances.
//
// Cases: unshaped and robust (ZVD cascade of the identified modes, as
// `gsashape study`) on m ~ U[0.2, 1] kg, L ~ U[0.2, 1.8] m; robust on
// m ~ U[0.5, 2] kg, L ~ U[0.5, 3] m. For each: the composite Gauss reference
// (study::compute_reference, refined until the relative change < 1e-4, its
// level history states its accuracy), the adaptive PCE at several budgets, the
// hand-split PCE with 2 n^2 flights (paper bounds) and the error of mu, sigma,
// every Sobol index and Shapley effect against the reference (worse output).
//
//   bench_adaptive_me [--out DIR] [--cache FILE] [--threads N] [--quick]
//                     [--budgets 40,60,80,100] [--degree 5] [--oversampling 1.5]
//                     [--indicator max|loo|decay] [--cases unshaped,robust,robust_wide]
//                     [--gauss 3,4,5] [--hand-cut 0.4,0.5] [--hand-cut-wide 1.0]
//                     [--hand-points 6,7,6x7]
//                     [--pilot-gauss 13:6:6,13:6:7] [--pilot-detector hinge|both]
//                     [--two-phase 30,40,50] [--two-phase-total 100] [--pilot-fill]
//
// --gauss adds the adaptive multi-element projection (gauss_adaptive below) with P x P Gauss
// points per element, total-degree ("gaussP_total") and tensor ("gaussP_tensor") bases, at each
// budget.
// --hand-cut / --hand-points: the hand split's cut(s) in L [m] (default 0.5) and its Gauss
// points per element, n (n x n) or PMxPL (default 2..8, n x n); --hand-cut-wide the same on
// the wide bounds, which have no hand split otherwise. --pilot-gauss N:PM:PL,...: "pilot cut +
// Gauss projection" (pilot_cuts and split_fit below): N flights on a line along L at the centre of m, the root
// cut at the line's hinge (the detector of the reverted SplitRule::kPilot, commit ca2480d, copied
// here), each child fitted by PM x PL tensor Gauss projection as the hand split; N + 2 PM PL
// flights. Rows pilotN_PMxPL_{joint,alpha,beta}: the hinge of both outputs' normalised residuals
// summed, of R_alpha alone, of R_beta alone.
// --pilot-detector both: also rows pilot2dN_PMxPL_{joint,alpha,beta}, the same pilot line cut by
// the reverted rule's second-difference detector (largest |y_{j-1} - 2 y_j + y_{j+1}|; joint: each
// output's divided by the root of its squared deviation on the line, summed).
// --two-phase A,...: "two-phase" (box_gauss_fit below): the library's adaptive PCE with
// max_flights = A only for its final partition; its fits are discarded and each final element
// is refitted by its own PM x PL tensor Gauss projection (total degree min(PM, PL) - 1, the hand
// split's per-element fit), the flights left of --two-phase-total (default 100) shared by
// share_grids: 3 x 3 each, then grid steps by the element's weight per flight, rows
// twophaseA_mass (weight: probability) and twophaseA_error (weight: the adaptive fit's own
// per-element indicator P_k eta_k / V, worst output). Flights: the adaptive's plus the grids'.
// With it, row boxfit_hand_check fits the hand split's boxes (0.5 m, 7 x 7) by the same code
// (must equal hand_split 0.5 7x7).
// --pilot-fill: once per pilot size (at its first --pilot-gauss entry), rows
// pilot{,2d}N_fill_joint: the joint cut's two elements with the --two-phase-total - N flights
// left after the pilot shared equally by share_grids (the hand split's equal grids), so the
// pilot is compared at the hand split's flights rather than at N + 2 PM PL.
// --cache keeps every flight in FILE.<case> (binary, bitwise keys), so a rerun flies only new
// points. DIR gets results.csv, elements_<case>.csv, nodes_<case>.csv, grid_<case>.csv
// (the reference nodes with R, for the heat map of scripts/plot_adaptive_me.sh).
#include <Eigen/QR>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "dynamics/flight.hpp"
#include "dynamics/shaper.hpp"
#include "shaping/classic.hpp"
#include "shaping/identify.hpp"
#include "surrogate/adaptive_multi_element.hpp"
#include "surrogate/fit.hpp"
#include "surrogate/multi_element.hpp"
#include "surrogate/quadrature.hpp"
#include "surrogate/study/study.hpp"
#include "uq/batch.hpp"
#include "uq/distribution.hpp"

namespace {

using namespace gsashape;

// A file-backed flight store: every finished flight is appended as (x, y) doubles.
class FileCache : public uq::BatchCache {
 public:
  explicit FileCache(std::string path) : path_(std::move(path)) {
    std::ifstream in(path_, std::ios::binary);
    double buf[4];
    while (in.read(reinterpret_cast<char*>(buf), sizeof buf)) {
      map_[key(Eigen::Vector2d(buf[0], buf[1]))] = Eigen::Vector2d(buf[2], buf[3]);
    }
    out_.open(path_, std::ios::binary | std::ios::app);
  }
  std::optional<Eigen::VectorXd> lookup(const Eigen::VectorXd& x) const override {
    std::lock_guard<std::mutex> g(mu_);
    const auto it = map_.find(key(x));
    if (it == map_.end()) return std::nullopt;
    return it->second;
  }
  void store(const Eigen::VectorXd& x, const Eigen::VectorXd& y) override {
    std::lock_guard<std::mutex> g(mu_);
    map_[key(x)] = y;
    const double buf[4] = {x(0), x(1), y(0), y(1)};
    out_.write(reinterpret_cast<const char*>(buf), sizeof buf);
    out_.flush();
  }

 private:
  static std::string key(const Eigen::VectorXd& x) {
    return std::string(reinterpret_cast<const char*>(x.data()),
                       static_cast<std::size_t>(x.size()) * sizeof(double));
  }
  std::string path_;
  mutable std::mutex mu_;
  std::map<std::string, Eigen::VectorXd> map_;
  std::ofstream out_;
};

uq::Model flight(const dynamics::Shaper& shaper) {
  const dynamics::PlantParams plant;
  const dynamics::ControllerParams controller;
  const dynamics::FlightOptions options;
  const dynamics::Reference reference = dynamics::Reference::paper_step(shaper);
  return [=](const Eigen::Ref<const Eigen::VectorXd>& x) -> Eigen::VectorXd {
    dynamics::PlantParams p = plant;
    p.payload_mass = x(0);
    p.cable_length = x(1);
    const auto r = dynamics::simulate_flight(p, controller, reference, options);
    if (r.status != dynamics::IntegrationStatus::kSuccess) throw std::runtime_error(r.message);
    return Eigen::Vector2d(r.range_alpha_deg, r.range_beta_deg);
  };
}

dynamics::Shaper robust_shaper() {
  const dynamics::PlantParams plant;
  const dynamics::ControllerParams controller;
  dynamics::FlightOptions options;
  options.trace_interval = 0.01;
  const auto id =
      shaping::identify_flight(plant, controller, dynamics::Reference::paper_step(), options);
  if (!id.modes.alpha.ok || !id.modes.beta.ok) throw std::runtime_error("identification failed");
  std::printf("robust shaper: ZVD cascade of alpha %.5f Hz / %.4f, beta %.5f Hz / %.4f\n",
              id.modes.alpha.mode.frequency_hz, id.modes.alpha.mode.damping_ratio,
              id.modes.beta.mode.frequency_hz, id.modes.beta.mode.damping_ratio);
  return shaping::cascade_modes({id.modes.alpha.mode, id.modes.beta.mode}, shaping::zvd);
}

struct Errors {
  double mean = 0, std = 0, first = 0, total = 0, shapley = 0, true_mse = 0;
  double shapley_sum_dev = 0, shapley_min = 1;
};

// Worse output of the estimate against the reference.
Errors errors_of(const std::vector<surrogate::SensitivitySummary>& est,
                 const study::Reference& ref, const std::vector<Eigen::VectorXd>& at_nodes) {
  Errors e;
  for (std::size_t j = 0; j < est.size(); ++j) {
    const auto& s = est[j];
    const auto& r = ref.outputs[j];
    e.mean = std::max(e.mean, std::abs(s.mean - r.mean) / std::abs(r.mean));
    e.std = std::max(e.std, std::abs(std::sqrt(s.variance) - r.std) / r.std);
    for (Eigen::Index i = 0; i < s.first.size(); ++i) {
      const auto ii = static_cast<std::size_t>(i);
      e.first = std::max(e.first, std::abs(s.first(i) - r.sobol_first[ii]));
      e.total = std::max(e.total, std::abs(s.total(i) - r.sobol_total[ii]));
      e.shapley = std::max(e.shapley, std::abs(s.shapley(i) - r.shapley[ii]));
      e.shapley_min = std::min(e.shapley_min, s.shapley(i));
    }
    e.shapley_sum_dev = std::max(e.shapley_sum_dev, std::abs(s.shapley.sum() - 1.0));
    const Eigen::VectorXd diff = at_nodes[j] - ref.values.col(static_cast<Eigen::Index>(j));
    e.true_mse = std::max(e.true_mse, ref.weights.dot(diff.cwiseAbs2()) / (r.std * r.std));
  }
  return e;
}

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> v;
  std::stringstream in(s);
  for (std::string t; std::getline(in, t, ',');) v.push_back(std::stod(t));
  return v;
}

struct Case {
  std::string name;
  dynamics::Shaper shaper;
  uq::JointDistribution inputs;
  std::vector<double> reference_breaks;  // L [m]
  bool hand_split;                       // the study's split at L = 0.5 m applies
};


// A variant measured against the library's adaptive PCE (--gauss P,...;
// docs/surrogate-accuracy.md): adaptive multi-element projection, the
// Wan-Karniadakis ME-gPC with a hand split's integration. Every element
// carries its own p x p tensor Gauss grid and a projection of degree p - 1
// (tensor or total); the element with the largest top-degree variance share
// P_k v_top / V (worst output) is bisected along the input that carries most
// of it, both children flying fresh grids, until the next split would exceed
// the budget.
struct GaussAdaptive {
  std::vector<surrogate::PiecewiseExpansion> expansions;
  std::vector<surrogate::GermBox> boxes;
  std::size_t flights = 0;
  double estimate = 0.0;
};

GaussAdaptive gauss_adaptive(const uq::Model& model, const uq::JointDistribution& inputs,
                             std::size_t budget, unsigned p, bool tensor,
                             const uq::BatchOptions& batch) {
  using namespace surrogate;
  const std::vector<OrthonormalFamily> fam(2, OrthonormalFamily::legendre());
  const Rule1D g = OrthonormalFamily::legendre().gauss(p);
  const MultiIndexSet set =
      tensor ? MultiIndexSet::tensor({p - 1, p - 1}) : MultiIndexSet::total_degree(2, p - 1);
  const PolynomialBasis basis(fam, set);
  Eigen::MatrixXd local(p * p, 2);
  Eigen::VectorXd w(p * p);
  for (unsigned i = 0; i < p; ++i) {
    for (unsigned j = 0; j < p; ++j) {
      local(i * p + j, 0) = g.nodes(i);
      local(i * p + j, 1) = g.nodes(j);
      w(i * p + j) = g.weights(i) * g.weights(j);
    }
  }
  w /= w.sum();
  const Eigen::MatrixXd psi = basis.design_matrix(local);
  struct El {
    GermBox box;
    Eigen::MatrixXd coef;  // terms x outputs
  };
  auto fly = [&](const std::vector<GermBox>& boxes) {
    Eigen::MatrixXd x(static_cast<Eigen::Index>(boxes.size() * p * p), 2);
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      for (Eigen::Index q = 0; q < local.rows(); ++q) {
        Eigen::VectorXd z(2);
        for (int d = 0; d < 2; ++d) {
          z(d) = boxes[b].lower(d) + 0.5 * (local(q, d) + 1.0) * (boxes[b].upper(d) - boxes[b].lower(d));
        }
        x.row(static_cast<Eigen::Index>(b * p * p) + q) = inputs.from_germ(z).transpose();
      }
    }
    const auto y = uq::evaluate_batch(model, x, batch);
    if (!y.ok()) throw std::runtime_error("flights failed");
    std::vector<El> out;
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      const Eigen::MatrixXd yb = y.outputs.middleRows(static_cast<Eigen::Index>(b * p * p), p * p);
      out.push_back({boxes[b], psi.transpose() * w.asDiagonal() * yb});
    }
    return out;
  };
  GaussAdaptive r;
  std::vector<El> els = fly({full_box(fam)});
  r.flights = p * p;
  auto assemble = [&] {
    r.expansions.clear();
    r.boxes.clear();
    for (const auto& e : els) r.boxes.push_back(e.box);
    for (Eigen::Index o = 0; o < 2; ++o) {
      std::vector<ChaosExpansion> ce;
      for (const auto& e : els) ce.emplace_back(basis, e.coef.col(o));
      r.expansions.emplace_back(r.boxes, std::move(ce));
    }
  };
  for (;;) {
    assemble();
    // Indicator: top-degree variance (|alpha| = p - 1 for total, max alpha_i = p - 1 for
    // tensor) times the element's probability over the global variance, worst output.
    std::size_t worst = 0;
    int dir = 0;
    double top_worst = -1.0;
    r.estimate = 0.0;
    for (std::size_t k = 0; k < els.size(); ++k) {
      const double pk = r.expansions[0].probability(k);
      double eta = 0.0;
      Eigen::Vector2d by_dir = Eigen::Vector2d::Zero();
      for (Eigen::Index o = 0; o < 2; ++o) {
        const double V = r.expansions[static_cast<std::size_t>(o)].variance();
        double top = 0.0;
        Eigen::Vector2d bd = Eigen::Vector2d::Zero();
        for (std::size_t t = 0; t < set.size(); ++t) {
          const auto& a = set[t];
          const bool is_top = tensor ? std::max(a[0], a[1]) == p - 1 : a[0] + a[1] == p - 1;
          if (!is_top) continue;
          const double c2 = std::pow(els[k].coef(static_cast<Eigen::Index>(t), o), 2);
          top += c2;
          for (int d = 0; d < 2; ++d) bd(d) += c2 * (tensor ? (a[d] == p - 1) : a[d]);
        }
        const double e = pk * top / V;
        if (e > eta) eta = e, by_dir = bd;
      }
      r.estimate += eta;
      if (eta > top_worst) {
        top_worst = eta;
        worst = k;
        dir = by_dir(1) > by_dir(0) ? 1 : 0;
      }
    }
    if (r.flights + 2 * p * p > budget) break;
    GermBox lo = els[worst].box, hi = els[worst].box;
    const double mid = 0.5 * (lo.lower(dir) + lo.upper(dir));
    lo.upper(dir) = mid;
    hi.lower(dir) = mid;
    auto kids = fly({lo, hi});
    r.flights += 2 * p * p;
    els.erase(els.begin() + static_cast<std::ptrdiff_t>(worst));
    els.insert(els.end(), kids.begin(), kids.end());
  }
  return r;
}

// The hinge detector of the reverted SplitRule::kPilot (commit ca2480d, surrogate/
// adaptive_multi_element.cpp, detect_kink): for each interior pilot index j in [first, last],
// the least residual of the continuous two-piece linear fit a + b t + c (t - j)_+ on the
// abscissae t = 0 .. n-1; here the residual of each output is divided by that output's
// squared deviation on the line, and `use` picks the output(s) summed (0 alpha, 1 beta,
// 2 both). Ties: nearest the line's centre.
// second_diff: the reverted rule's other detector instead, the largest |y_{j-1} - 2 y_j + y_{j+1}|
// (score -|.|), each output's divided by the root of its squared deviation on the line when
// both are summed.
std::size_t hinge_index(const Eigen::MatrixXd& y, std::size_t first, std::size_t last, int use,
                        bool second_diff = false) {
  const auto n = static_cast<std::size_t>(y.rows());
  const double centre = (static_cast<double>(n) - 1.0) / 2.0;
  std::size_t best = first;
  double best_score = std::numeric_limits<double>::infinity();
  for (std::size_t j = first; j <= last; ++j) {
    if (second_diff) {
      const auto jj = static_cast<Eigen::Index>(j);
      double score = 0.0;
      for (Eigen::Index o = 0; o < 2; ++o) {
        if (use != 2 && o != use) continue;
        const double d2 = std::abs(y(jj - 1, o) - 2.0 * y(jj, o) + y(jj + 1, o));
        score -= use == 2 ? d2 / std::sqrt((y.col(o).array() - y.col(o).mean()).square().sum())
                          : d2;
      }
      const double off = std::abs(static_cast<double>(j) - centre);
      const double best_off = std::abs(static_cast<double>(best) - centre);
      const double slack =
          1e-12 * std::max(std::abs(score), std::isinf(best_score) ? 0.0 : std::abs(best_score));
      if (score < best_score - slack || (std::abs(score - best_score) <= slack && off < best_off)) {
        best_score = score;
        best = j;
      }
      continue;
    }
    Eigen::MatrixXd a(static_cast<Eigen::Index>(n), 3);
    for (std::size_t r = 0; r < n; ++r) {
      const double t = static_cast<double>(r);
      a(static_cast<Eigen::Index>(r), 0) = 1.0;
      a(static_cast<Eigen::Index>(r), 1) = t;
      a(static_cast<Eigen::Index>(r), 2) = std::max(0.0, t - static_cast<double>(j));
    }
    double score = 0.0;
    for (Eigen::Index o = 0; o < 2; ++o) {
      if (use != 2 && o != use) continue;
      const Eigen::VectorXd yo = y.col(o);
      const Eigen::VectorXd c = a.colPivHouseholderQr().solve(yo);
      score += (yo - a * c).squaredNorm() / (yo.array() - yo.mean()).square().sum();
    }
    const double off = std::abs(static_cast<double>(j) - centre);
    const double best_off = std::abs(static_cast<double>(best) - centre);
    const double slack =
        1e-12 * std::max(std::abs(score), std::isinf(best_score) ? 0.0 : best_score);
    if (score < best_score - slack || (std::abs(score - best_score) <= slack && off < best_off)) {
      best_score = score;
      best = j;
    }
  }
  return best;
}

struct PilotCuts {
  double joint, alpha, beta;  // L [m] of the cut by each choice of output (hinge)
  std::size_t flights;
  double joint2, alpha2, beta2;  // the same by the second difference
};

// Pilot line: n equispaced L (ends on the bounds) at the centre of m; the cut at an interior
// point within [1/8, 7/8] of the width (the reverted rule's default clamp).
PilotCuts pilot_cuts(const uq::Model& model, const uq::JointDistribution& inputs, unsigned n,
                     const uq::BatchOptions& batch) {
  Eigen::MatrixXd z(n, 2);
  for (unsigned j = 0; j < n; ++j) {
    z(j, 0) = 0.0;
    z(j, 1) = j == 0 ? -1.0 : j == n - 1 ? 1.0 : -1.0 + 2.0 * j / (n - 1.0);
  }
  Eigen::MatrixXd x(n, 2);
  for (unsigned j = 0; j < n; ++j) x.row(j) = inputs.from_germ(z.row(j).transpose()).transpose();
  const auto y = uq::evaluate_batch(model, x, batch);
  if (!y.ok()) throw std::runtime_error("pilot flights failed");
  std::size_t first = n, last = 0;
  for (std::size_t j = 1; j + 1 < n; ++j) {
    const double f = (z(static_cast<Eigen::Index>(j), 1) + 1.0) / 2.0;
    if (f >= 0.125 * (1.0 - 1e-12) && f <= 1.0 - 0.125 * (1.0 - 1e-12)) {
      first = std::min(first, j);
      last = std::max(last, j);
    }
  }
  auto at = [&](int use, bool second_diff = false) {
    return x(static_cast<Eigen::Index>(hinge_index(y.outputs, first, last, use, second_diff)), 1);
  };
  std::printf("  pilot line (%u flights, m = %.3f):", n, x(0, 0));
  for (unsigned j = 0; j < n; ++j)
    std::printf(" L %.3f (%.3f, %.3f)", x(j, 1), y.outputs(j, 0), y.outputs(j, 1));
  std::printf("\n");
  return {at(2), at(0), at(1), n, at(2, true), at(0, true), at(1, true)};
}

// Two-phase (--two-phase): the final boxes of the library's adaptive PCE, each refitted by its
// own pm x pl tensor Gauss projection with the total-degree basis of degree min(pm, pl) - 1,
// as the hand split's MultiElementProjection does per element (the same Fitter on the same
// local rule), the elements joined as a PiecewiseExpansion for the exact statistics.
struct BoxFit {
  std::vector<surrogate::PiecewiseExpansion> expansions;  // per output
  std::size_t flights = 0;
};

BoxFit box_gauss_fit(const uq::Model& model, const uq::JointDistribution& inputs,
                     const std::vector<surrogate::GermBox>& boxes,
                     const std::vector<std::array<unsigned, 2>>& grids,
                     const uq::BatchOptions& batch) {
  using namespace surrogate;
  const std::vector<OrthonormalFamily> fam(2, OrthonormalFamily::legendre());
  std::vector<Fitter> fitters;
  std::vector<Eigen::Index> start;
  Eigen::Index rows = 0;
  std::vector<Eigen::MatrixXd> local;
  for (const auto& [pm, pl] : grids) {
    const QuadratureRule rule = tensor_gauss_grid(fam, {pm, pl});
    local.push_back(rule.nodes);
    fitters.emplace_back(PolynomialBasis(fam, MultiIndexSet::total_degree(2, std::min(pm, pl) - 1)),
                         rule);
    start.push_back(rows);
    rows += rule.nodes.rows();
  }
  Eigen::MatrixXd x(rows, 2);
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    for (Eigen::Index q = 0; q < local[b].rows(); ++q) {
      Eigen::VectorXd z(2);
      for (int d = 0; d < 2; ++d) {
        z(d) = from_local_germ(local[b](q, d), boxes[b].lower(d), boxes[b].upper(d));
      }
      x.row(start[b] + q) = inputs.from_germ(z).transpose();
    }
  }
  const auto y = uq::evaluate_batch(model, x, batch);
  if (!y.ok()) throw std::runtime_error("flights failed");
  BoxFit r;
  r.flights = static_cast<std::size_t>(rows);
  for (Eigen::Index o = 0; o < 2; ++o) {
    std::vector<ChaosExpansion> ce;
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      OutputFit f = fitters[b].fit_one(y.outputs.col(o).segment(start[b], local[b].rows()));
      if (!f.ok()) throw std::runtime_error("element could not be projected");
      ce.push_back(std::move(*f.expansion));
    }
    r.expansions.emplace_back(boxes, std::move(ce));
  }
  return r;
}

// Grids for `weight.size()` elements within `flights`: every element 3 x 3 first, then one
// step at a time (pm x pl -> pm x (pl + 1) if pl <= pm, else (pm + 1) x pl, so L first) to the
// element with the largest weight per flight it holds whose step still fits; stops when none
// fits. Empty if even 3 x 3 each does not fit.
std::vector<std::array<unsigned, 2>> share_grids(const std::vector<double>& weight,
                                                 std::size_t flights) {
  std::vector<std::array<unsigned, 2>> g(weight.size(), {3u, 3u});
  if (9 * weight.size() > flights) return {};
  std::size_t used = 9 * weight.size();
  for (;;) {
    std::size_t best = g.size();
    double best_ratio = -1.0;
    for (std::size_t k = 0; k < g.size(); ++k) {
      const auto [pm, pl] = g[k];
      const std::size_t step = pl <= pm ? pm : pl;
      if (used + step > flights) continue;
      const double ratio = weight[k] / static_cast<double>(pm * pl);
      if (ratio > best_ratio) best_ratio = ratio, best = k;
    }
    if (best == g.size()) break;
    auto& [pm, pl] = g[best];
    used += pl <= pm ? pm : pl;
    if (pl <= pm) ++pl;
    else ++pm;
  }
  return g;
}
}  // namespace

// The final partition of a case: its elements (with the true error in each, from the
// reference nodes inside it), its nodes and its refinement history.
void write_partition(const std::string& out_dir, const Case& c,
                     const surrogate::AdaptiveMultiElementResult& r, const study::Reference& ref,
                     const std::vector<Eigen::VectorXd>& at) {
  std::ofstream e(out_dir + "/elements_" + c.name + ".csv");
  e << "mass_lo,mass_hi,length_lo,length_hi,probability,nodes,depth,degree,indicator,"
       "true_mse_share_alpha,mean_error_share_alpha\n";
  // True error per element from the reference nodes inside it (worst output's share).
  std::vector<double> el_mse(r.elements.size(), 0.0), el_mean(r.elements.size(), 0.0);
  for (Eigen::Index q = 0; q < ref.germ_points.rows(); ++q) {
    const std::size_t k = r.fit.expansions[0].element_of(ref.germ_points.row(q).transpose());
    const double dy = at[0](q) - ref.values(q, 0);
    el_mse[k] += ref.weights(q) * dy * dy / (ref.outputs[0].std * ref.outputs[0].std);
    el_mean[k] += ref.weights(q) * dy / std::abs(ref.outputs[0].mean);
  }
  std::size_t kk = 0, used = 0;
  for (const auto& el : r.elements) {
    e << el.physical_lower(0) << "," << el.physical_upper(0) << "," << el.physical_lower(1)
      << "," << el.physical_upper(1) << "," << el.probability << "," << el.nodes << ","
      << el.depth << "," << el.degree << "," << el.error << "," << el_mse[kk] << ","
      << el_mean[kk] << "\n";
    std::printf(
        "    element m [%.3f, %.3f] L [%.3f, %.3f]: %2zu nodes, degree %u, indicator "
        "%.2e; R_alpha true MSE share %.2e, mean error share %+.2e\n",
        el.physical_lower(0), el.physical_upper(0), el.physical_lower(1),
        el.physical_upper(1), el.nodes, el.degree, el.error, el_mse[kk], el_mean[kk]);
    used += el.nodes;
    ++kk;
  }
  std::printf("    %zu flights serve %zu element nodes (face nodes shared by neighbours)\n",
              r.flights, used);
  std::ofstream n(out_dir + "/nodes_" + c.name + ".csv");
  n << "mass,length\n";
  for (Eigen::Index k = 0; k < r.design->nodes().rows(); ++k) {
    const Eigen::VectorXd x = c.inputs.from_germ(r.design->nodes().row(k).transpose());
    n << x(0) << "," << x(1) << "\n";
  }
  std::printf("    history:");
  for (const auto& h : r.history) {
    std::printf(" [%zu el, %zu fl, est %.1e]", h.elements, h.flights, h.error_estimate);
  }
  std::printf("\n");
}

struct Args {
  std::string out_dir = "bench-adaptive-me", cache_path;
  unsigned threads = 0;
  bool quick = false;
  std::string only;  // ",name,name," or empty = every case
  std::vector<double> budgets = {40, 60, 80, 100};
  std::vector<unsigned> gauss_points;
  surrogate::AdaptiveMultiElementOptions ao;
  std::vector<double> hand_cuts = {0.5};
  std::vector<double> hand_cuts_wide;  // wide bounds: no hand split unless given
  std::vector<std::array<unsigned, 2>>
      hand_points;  // {PM, PL}; empty: n x n, n = 2 .. 8 (2 .. 4 with --quick)
  std::vector<std::array<unsigned, 3>> pilot_gauss;  // {pilot points, PM, PL}
  bool pilot_second_diff = false;  // --pilot-detector both: second-difference rows too
  std::vector<double> two_phase;   // adaptive budgets A for the partition
  double two_phase_total = 100;
  bool pilot_fill = false;  // --pilot-fill
};

// The command line; false (after a message) for an unknown argument.
bool parse_args(int argc, char** argv, Args& args) {
  auto& [out_dir, cache_path, threads, quick, only, budgets, gauss_points, ao, hand_cuts,
         hand_cuts_wide, hand_points, pilot_gauss, pilot_second_diff, two_phase,
         two_phase_total, pilot_fill] = args;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    auto next = [&]() -> std::string {
      if (a + 1 >= argc) throw std::invalid_argument(k + ": expected a value");
      return argv[++a];
    };
    if (k == "--out") out_dir = next();
    else if (k == "--cache") cache_path = next();
    else if (k == "--threads") threads = static_cast<unsigned>(std::stoul(next()));
    else if (k == "--quick") quick = true;
    else if (k == "--budgets") budgets = parse_list(next());
    else if (k == "--cases") only.append(",").append(next()).append(",");
    else if (k == "--degree") ao.degree = static_cast<unsigned>(std::stoul(next()));
    else if (k == "--max-degree") ao.max_degree = static_cast<unsigned>(std::stoul(next()));
    else if (k == "--p-gain") ao.p_gain = std::stod(next());
    else if (k == "--oversampling") ao.oversampling = std::stod(next());
    else if (k == "--candidates") ao.candidates = surrogate::candidate_rule_from_string(next());
    else if (k == "--indicator") ao.element.indicator = surrogate::error_indicator_from_string(next());
    else if (k == "--weighted") ao.element.christoffel_weighting = true;
    else if (k == "--gauss") for (double v : parse_list(next())) gauss_points.push_back(static_cast<unsigned>(v));
    else if (k == "--hand-cut")
      hand_cuts = parse_list(next());
    else if (k == "--hand-cut-wide")
      hand_cuts_wide = parse_list(next());
    else if (k == "--hand-points") {  // n (n x n) or PMxPL
      std::stringstream in(next());
      for (std::string t; std::getline(in, t, ',');) {
        std::array<unsigned, 2> v{};
        const int got = std::sscanf(t.c_str(), "%ux%u", &v[0], &v[1]);
        if (got < 1) throw std::invalid_argument("--hand-points: expected n or PMxPL, got " + t);
        if (got == 1) v[1] = v[0];
        hand_points.push_back(v);
      }
    } else if (k == "--pilot-gauss") {
      std::stringstream in(next());
      for (std::string t; std::getline(in, t, ',');) {
        std::array<unsigned, 3> v{};
        if (std::sscanf(t.c_str(), "%u:%u:%u", &v[0], &v[1], &v[2]) != 3 || v[0] < 5) {
          throw std::invalid_argument("--pilot-gauss: expected N:PM:PL with N >= 5, got " + t);
        }
        pilot_gauss.push_back(v);
      }
    } else if (k == "--pilot-detector") {
      const std::string v = next();
      if (v != "hinge" && v != "both") throw std::invalid_argument("--pilot-detector: hinge or both");
      pilot_second_diff = v == "both";
    } else if (k == "--two-phase") {
      two_phase = parse_list(next());
    } else if (k == "--pilot-fill") {
      pilot_fill = true;
    } else if (k == "--two-phase-total") {
      two_phase_total = std::stod(next());
    } else {
      std::fprintf(stderr, "unknown argument %s\n", k.c_str());
      return false;
    }
  }
  return true;
}

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they come, also into a file
  Args args;
  if (!parse_args(argc, argv, args)) return 2;
  auto& [out_dir, cache_path, threads, quick, only, budgets, gauss_points, ao, hand_cuts,
         hand_cuts_wide, hand_points, pilot_gauss, pilot_second_diff, two_phase,
         two_phase_total, pilot_fill] = args;
  if (hand_points.empty()) {
    for (unsigned n = 2; n <= (quick ? 4u : 8u); ++n) hand_points.push_back({n, n});
  }
  std::filesystem::create_directories(out_dir);

  const dynamics::Shaper robust = robust_shaper();
  const auto paper = uq::JointDistribution(
      {"mass", "length"}, {uq::Distribution::uniform(0.2, 1.0), uq::Distribution::uniform(0.2, 1.8)});
  const auto wide = uq::JointDistribution(
      {"mass", "length"}, {uq::Distribution::uniform(0.5, 2.0), uq::Distribution::uniform(0.5, 3.0)});
  const std::vector<Case> cases = {
      {"unshaped", {}, paper, {0.5}, true},
      {"robust", robust, paper, {0.5}, true},
      {"robust_wide", robust, wide, {1.0}, false},
  };

  std::ofstream csv(out_dir + "/results.csv");
  csv << "case,method,budget,flights,elements,mean_error,std_error,first_error,total_error,"
         "shapley_error,true_mse,error_estimate,shapley_min,shapley_sum_deviation,status\n";
  std::printf(
      "adaptive options: degree %u (max %u, p_gain %.2f), oversampling %.2f, indicator %s, candidates %s, tolerance "
      "%g, christoffel weighting %s\n",
      ao.degree, ao.max_degree, ao.p_gain, ao.oversampling, surrogate::to_string(ao.element.indicator).c_str(),
      surrogate::to_string(ao.candidates).c_str(), ao.tolerance,
      ao.element.christoffel_weighting ? "yes" : "no");

  for (const Case& c : cases) {
    if (!only.empty() && only.find(std::string(",").append(c.name).append(",")) == std::string::npos) {
      continue;
    }
    const uq::Model model = flight(c.shaper);
    // One store per case: the key is (m, L) only.
    std::unique_ptr<FileCache> cache;
    if (!cache_path.empty()) cache = std::make_unique<FileCache>(cache_path + "." + c.name);
    uq::BatchOptions batch;
    batch.threads = threads;
    batch.cache = cache.get();
    study::StudyOptions so;
    so.reference.breaks = {{}, c.reference_breaks};
    so.reference.max_level = quick ? 2 : 5;
    so.batch = batch;
    const auto t0 = std::chrono::steady_clock::now();
    const study::Reference ref = study::compute_reference(model, c.inputs, so);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!ref.ok()) {
      std::fprintf(stderr, "%s: reference failed: %s\n", c.name.c_str(), ref.message.c_str());
      return 1;
    }
    std::printf("\n== %s: m ~ %s, L ~ %s\n", c.name.c_str(), c.inputs.marginal(0).describe().c_str(),
                c.inputs.marginal(1).describe().c_str());
    std::printf("reference: level %u, %zu nodes (%zu over all levels), %.0f s, converged %s\n",
                ref.level, ref.runs, ref.total_runs, secs, ref.converged ? "yes" : "no");
    for (const auto& lv : ref.history) {
      std::printf("  level %u: %6zu nodes, change %.2e\n", lv.level, lv.runs, lv.change);
    }
    for (std::size_t j = 0; j < ref.outputs.size(); ++j) {
      const auto& r = ref.outputs[j];
      std::printf("  %s: mu %.4f sigma %.4f S (%.4f %.4f) ST (%.4f %.4f) Sh (%.4f %.4f)\n",
                  j == 0 ? "R_alpha" : "R_beta", r.mean, r.std, r.sobol_first[0],
                  r.sobol_first[1], r.sobol_total[0], r.sobol_total[1], r.shapley[0], r.shapley[1]);
    }
    {  // Heat-map data: the reference nodes in physical units with both outputs.
      std::ofstream g(out_dir + "/grid_" + c.name + ".csv");
      g << "mass,length,R_alpha,R_beta\n";
      for (Eigen::Index r = 0; r < ref.germ_points.rows(); ++r) {
        const Eigen::VectorXd x = c.inputs.from_germ(ref.germ_points.row(r).transpose());
        g << x(0) << "," << x(1) << "," << ref.values(r, 0) << "," << ref.values(r, 1) << "\n";
      }
    }

    std::printf("%-14s %6s %7s %5s %9s %9s %9s %9s %9s %9s  %s\n", "method", "budget", "flights",
                "elem", "mu", "sigma", "S/ST", "Shapley", "true MSE", "estimate", "status");
    auto report = [&](const std::string& method, std::size_t budget, std::size_t flights,
                      std::size_t elements, const Errors& e, double estimate,
                      const std::string& status) {
      std::printf("%-14s %6zu %7zu %5zu %9.2e %9.2e %9.2e %9.2e %9.2e %9.2e  %s\n",
                  method.c_str(), budget, flights, elements, e.mean, e.std,
                  std::max(e.first, e.total), e.shapley, e.true_mse, estimate, status.c_str());
      csv << c.name << "," << method << "," << budget << "," << flights << "," << elements << ","
          << e.mean << "," << e.std << "," << e.first << "," << e.total << "," << e.shapley << ","
          << e.true_mse << "," << estimate << "," << e.shapley_min << "," << e.shapley_sum_dev
          << "," << status << "\n";
    };

    // The library's adaptive PCE at a flight budget; a failure ends the benchmark.
    auto adapt_at = [&](double budget) {
      surrogate::AdaptiveMultiElementOptions o = ao;
      o.max_flights = static_cast<std::size_t>(budget);
      return surrogate::adapt_multi_element(model, c.inputs, o, batch);
    };
    for (double b : budgets) {
      const auto r = adapt_at(b);
      if (!r.ok()) {
        std::fprintf(stderr, "%s: adaptive failed: %s\n", c.name.c_str(), r.message.c_str());
        return 1;
      }
      std::vector<surrogate::SensitivitySummary> s;
      std::vector<Eigen::VectorXd> at;
      for (std::size_t j = 0; j < r.fit.outputs.size(); ++j) {
        s.push_back(r.fit.outputs[j].statistics);
        at.push_back(r.fit.expansions[j].evaluate_rows(ref.germ_points));
      }
      report("adaptive", static_cast<std::size_t>(b), r.flights, r.elements.size(), errors_of(s, ref, at),
             r.error_estimate, surrogate::to_string(r.status));
      if (b == budgets.back()) write_partition(out_dir, c, r, ref, at);
    }

    for (unsigned p : gauss_points) {
      for (bool tensor : {false, true}) {
        for (double b : budgets) {
          const auto r = gauss_adaptive(model, c.inputs, static_cast<std::size_t>(b), p, tensor, batch);
          std::vector<surrogate::SensitivitySummary> s;
          std::vector<Eigen::VectorXd> at;
          for (const auto& e : r.expansions) {
            s.push_back(e.sensitivity());
            at.push_back(e.evaluate_rows(ref.germ_points));
          }
          report(std::string("gauss") + std::to_string(p) + (tensor ? "_tensor" : "_total"),
                 static_cast<std::size_t>(b), r.flights, r.boxes.size(), errors_of(s, ref, at),
                 r.estimate, "budget_reached");
          if (b == budgets.back()) {
            for (const auto& bx : r.boxes) {
              const Eigen::VectorXd a = c.inputs.from_germ(bx.lower), z = c.inputs.from_germ(bx.upper);
              std::printf("      m [%.3f %.3f] L [%.3f %.3f]\n", a(0), z(0), a(1), z(1));
            }
          }
        }
      }
    }
    // The hand split's (and the pilot cut's) fit: a cut at L = cut [m], pm x pl tensor Gauss
    // projection per element, total degree min(pm, pl) - 1 (MultiElementProjection).
    auto split_fit = [&](const std::string& method, double cut, unsigned pm, unsigned pl,
                         std::size_t extra_flights, const std::string& status) {
      std::vector<surrogate::OrthonormalFamily> fam(2, surrogate::OrthonormalFamily::legendre());
      const std::vector<double> edges{-1.0, c.inputs.marginal(1).to_germ(cut), 1.0};
      const surrogate::MultiElementProjection proj(fam, 1, edges, {pm, pl});
      Eigen::MatrixXd x(proj.nodes().rows(), 2);
      for (Eigen::Index r = 0; r < x.rows(); ++r) {
        x.row(r) = c.inputs.from_germ(proj.nodes().row(r).transpose()).transpose();
      }
      const auto y = uq::evaluate_batch(model, x, batch);
      if (!y.ok()) throw std::runtime_error("flights failed");
      std::vector<surrogate::SensitivitySummary> s;
      std::vector<Eigen::VectorXd> at;
      double loo = 0.0;
      for (Eigen::Index j = 0; j < 2; ++j) {
        const auto f = proj.fit(y.outputs.col(j));
        s.push_back(f.expansion.sensitivity());
        at.push_back(f.expansion.evaluate_rows(ref.germ_points));
        loo = std::max(loo, f.loo_error);
      }
      report(method, 0, static_cast<std::size_t>(x.rows()) + extra_flights, 2,
             errors_of(s, ref, at), loo, status);
    };
    for (double cut : c.hand_split ? hand_cuts : hand_cuts_wide) {
      for (const auto& [pm, pl] : hand_points) {
        char st[64];
        std::snprintf(st, sizeof st, "split L=%.3g %ux%u", cut, pm, pl);
        split_fit("hand_split", cut, pm, pl, 0, st);
      }
    }
    auto box_report = [&](const std::string& method, std::size_t budget, std::size_t extra,
                          const std::vector<surrogate::GermBox>& boxes,
                          const std::vector<std::array<unsigned, 2>>& grids,
                          const std::string& status) {
      const BoxFit f = box_gauss_fit(model, c.inputs, boxes, grids, batch);
      std::vector<surrogate::SensitivitySummary> s;
      std::vector<Eigen::VectorXd> at;
      for (const auto& e : f.expansions) {
        s.push_back(e.sensitivity());
        at.push_back(e.evaluate_rows(ref.germ_points));
      }
      report(method, budget, extra + f.flights, boxes.size(), errors_of(s, ref, at),
             std::nan(""), status);
    };
    // The two boxes of a cut at L = cut [m] over the whole range of m.
    auto cut_boxes = [&](double cut) {
      const std::vector<surrogate::OrthonormalFamily> fam(2, surrogate::OrthonormalFamily::legendre());
      surrogate::GermBox lo = surrogate::full_box(fam), hi = lo;
      lo.upper(1) = hi.lower(1) = c.inputs.marginal(1).to_germ(cut);
      return std::vector<surrogate::GermBox>{lo, hi};
    };
    std::set<unsigned> filled;
    for (const auto& [np, pm, pl] : pilot_gauss) {
      const PilotCuts pc = pilot_cuts(model, c.inputs, np, batch);
      std::printf("  pilot %u: hinge cut L = %.4f (both outputs), %.4f (R_alpha), %.4f (R_beta)\n",
                  np, pc.joint, pc.alpha, pc.beta);
      // One row per output that places the cut: both, R_alpha alone, R_beta alone.
      auto fit_cuts = [&, np = np, pm = pm, pl = pl](const char* prefix, double joint, double alpha,
                                                     double beta) {
        const std::pair<const char*, double> uses[] = {
            {"joint", joint}, {"alpha", alpha}, {"beta", beta}};
        for (const auto& [use, cut] : uses) {
          char name[64], st[64];
          std::snprintf(name, sizeof name, "%s%u_%ux%u_%s", prefix, np, pm, pl, use);
          std::snprintf(st, sizeof st, "cut L=%.4f", cut);
          split_fit(name, cut, pm, pl, pc.flights, st);
        }
      };
      fit_cuts("pilot", pc.joint, pc.alpha, pc.beta);
      // --pilot-fill: the joint cut's two boxes with the flights left of --two-phase-total after
      // the pilot shared equally (share_grids, equal weights: the hand split's equal grids).
      auto fill = [&](const char* tag, double cut) {
        if (!pilot_fill) return;
        const auto total = static_cast<std::size_t>(two_phase_total);
        const auto grids = share_grids({1.0, 1.0}, total > pc.flights ? total - pc.flights : 0);
        if (grids.empty()) return;
        char name[64], st[96];
        std::snprintf(name, sizeof name, "%s%u_fill_joint", tag, np);
        std::snprintf(st, sizeof st, "cut L=%.4f grids %ux%u %ux%u", cut, grids[0][0], grids[0][1],
                      grids[1][0], grids[1][1]);
        box_report(name, 0, pc.flights, cut_boxes(cut), grids, st);
      };
      const bool first_of_size = filled.insert(np).second;  // fill once per pilot size
      if (first_of_size) fill("pilot", pc.joint);
      if (!pilot_second_diff) continue;
      std::printf("  pilot %u: second-difference cut L = %.4f (both outputs), %.4f (R_alpha), %.4f (R_beta)\n",
                  np, pc.joint2, pc.alpha2, pc.beta2);
      fit_cuts("pilot2d", pc.joint2, pc.alpha2, pc.beta2);
      if (first_of_size) fill("pilot2d", pc.joint2);
    }
    if (!two_phase.empty() && c.hand_split) {
      // The same code path on the hand split's boxes: must reproduce hand_split 0.5 7x7.
      box_report("boxfit_hand_check", 0, 0, cut_boxes(0.5), {{7u, 7u}, {7u, 7u}},
                 "split L=0.5 7x7");
    }
    for (double a : two_phase) {
      const auto r = adapt_at(a);
      if (!r.ok()) {
        std::fprintf(stderr, "%s: adaptive failed: %s\n", c.name.c_str(), r.message.c_str());
        return 1;
      }
      const auto total = static_cast<std::size_t>(two_phase_total);
      const std::size_t rest = total > r.flights ? total - r.flights : 0;
      std::printf("  two-phase A = %.0f: %zu flights, %zu elements, %zu flights left of %zu\n", a,
                  r.flights, r.elements.size(), rest, total);
      std::vector<surrogate::GermBox> boxes;
      std::vector<double> mass, err;
      for (const auto& el : r.elements) {
        boxes.push_back(el.germ);
        mass.push_back(el.probability);
        err.push_back(el.error);
      }
      const std::pair<const char*, const std::vector<double>*> shares[] = {{"mass", &mass},
                                                                          {"error", &err}};
      for (const auto& [share, w] : shares) {
        const auto grids = share_grids(*w, rest);
        if (grids.empty()) {
          std::printf("    share %s: %zu elements do not get 3 x 3 each from %zu flights\n", share,
                      boxes.size(), rest);
          continue;
        }
        std::string st = "grids";
        for (std::size_t k = 0; k < boxes.size(); ++k) {
          const auto& el = r.elements[k];
          std::printf(
              "    share %-5s element m [%.3f, %.3f] L [%.3f, %.3f] P %.4f indicator %.2e: %u x %u\n",
              share, el.physical_lower(0), el.physical_upper(0), el.physical_lower(1),
              el.physical_upper(1), el.probability, el.error, grids[k][0], grids[k][1]);
          st += " " + std::to_string(grids[k][0]) + "x" + std::to_string(grids[k][1]);
        }
        char name[64];
        std::snprintf(name, sizeof name, "twophase%.0f_%s", a, share);
        box_report(name, static_cast<std::size_t>(a), r.flights, boxes, grids, st);
      }
    }
  }
  std::printf("\nresults in %s/results.csv\n", out_dir.c_str());
  return 0;
}
