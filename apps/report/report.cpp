// write_report: the report's numbers from design::build_report_data, then
// one section after another into DIR (see report.hpp).
#include "apps/report/report.hpp"

#include <filesystem>
#include <stdexcept>

#include "apps/io.hpp"
#include "apps/progress.hpp"
#include "apps/report/plot.hpp"
#include "apps/report/sections.hpp"
#include "uq/sensitivity.hpp"

namespace gsashape::app {

namespace fs = std::filesystem;

namespace report {

std::string ReportDir::path(const std::string& rel) const { return (fs::path(dir) / rel).string(); }

void ReportDir::write_csv(const std::string& rel, const std::vector<std::string>& columns,
                          const std::vector<std::vector<double>>& rows) const {
  write_file_atomic(path(rel), csv_text(columns, rows));
}

void ReportDir::draw(const std::string& name, const std::string& script, Figure figure) {
  run_gnuplot(dir, name, script, figure.file);
  figures.push_back(std::move(figure));
}

const Table& ReportDir::table(const std::string& id) const {
  for (const auto& t : tables)
    if (t.id == id) return t;
  throw std::logic_error("report table " + id);
}

const Figure& ReportDir::figure(const std::string& file) const {
  for (const auto& f : figures)
    if (f.file == file) return f;
  throw std::logic_error("report figure " + file);
}

std::string colour(std::size_t i) {
  static const std::vector<std::string> kColours = {"#000000", "#E69F00", "#56B4E9", "#009E73",
                                                    "#D55E00", "#CC79A7", "#0072B2", "#F0E442"};
  return kColours[i % kColours.size()];
}

std::string fixed(double v, int p) { return Cell::num(v, p).format(); }

std::string input_symbol(const std::string& name) {
  if (name == kMassInput) return "m";
  if (name == kLengthInput) return "L";
  return name;
}

std::string input_axis_label(const std::string& name) {
  if (name == kMassInput) return "payload mass m [kg]";
  if (name == kLengthInput) return "cable length L [m]";
  return name;
}

std::string input_column(const std::string& name) {
  if (name == kMassInput) return "mass_kg";
  if (name == kLengthInput) return "length_m";
  return name;
}

}  // namespace report

namespace {

// The library's option names as the flags that set them.
const std::pair<const char*, const char*> kFlagOfField[] = {
    {"grid", "--grid"}, {"mc_samples", "--mc-samples"}, {"pce_nodes", "--pce-nodes"},
    {"mc_seed", "--seed"}};

}  // namespace

long check_report_grid(const std::string& field, long grid) {
  if (grid < 2 || grid > kMaxReportGrid) {
    throw UsageError(field + " = " + std::to_string(grid) + ": expected 2 .. " +
                     std::to_string(kMaxReportGrid) + " points per input (grid^2 flights)");
  }
  return grid;
}

design::Estimate mc_statistics(const Context& ctx, const design::ShapedModel& model,
                               const uq::JointDistribution& inputs, const dynamics::Shaper& shaper,
                               const std::string& label, long samples, long seed,
                               unsigned threads) {
  if (samples < 2) {
    throw UsageError("--mc-samples = " + std::to_string(samples) + ": expected >= 2");
  }
  Progress pm(ctx.err, ctx.progress, "Monte Carlo " + label,
              static_cast<long>(uq::model_runs(static_cast<std::size_t>(samples),
                                               inputs.dimension(), true)));
  uq::BatchOptions batch;
  batch.threads = threads;
  batch.progress = [&pm](std::size_t done, std::size_t) { pm.update(static_cast<long>(done)); };
  design::Estimate e = design::mc_statistics(model, inputs, shaper,
                                             static_cast<std::size_t>(samples),
                                             static_cast<std::uint64_t>(seed), batch);
  pm.finish();
  if (!e.ok()) {
    throw ComputationError("Monte Carlo (" + label +
                           "): " + (!e.failures.empty() ? e.failures.front().message : e.message));
  }
  return e;
}

void validate_report_options(const ReportOptions& opt) {
  try {
    opt.validate();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    for (const auto& [field, flag] : kFlagOfField) {
      if (what.rfind(std::string(field) + " =", 0) == 0) {
        throw UsageError(flag + what.substr(std::string(field).size()));
      }
    }
    throw UsageError("report: " + what);
  }
}

ReportResult write_report(const Context& ctx, const ReportInput& in, const ReportOptions& opt,
                          const std::string& dir) {
  validate_report_options(opt);
  if (in.shapers.empty()) throw UsageError("report: no shapers to show");
  if (!in.given.empty() && in.given.size() != in.shapers.size()) {
    throw UsageError("report: given statistics do not match the shapers");
  }
  const auto& names = in.inputs.names();
  if (names.size() < 2 || names[0] != kMassInput || names[1] != kLengthInput) {
    throw UsageError("report inputs: expected mass, length, then any other parameters");
  }
  require_gnuplot();  // before any flight: fail fast
  // Built under a temporary name and swapped in whole by the caller's
  // commit(): a failure leaves the old report, a rerun never mixes files.
  auto staged = std::make_shared<StagedDir>("--out", dir);
  std::error_code ec;
  fs::create_directories(fs::path(staged->path()) / "data", ec);
  fs::create_directories(fs::path(staged->path()) / "figures", ec);
  if (ec) throw UsageError("--out = \"" + dir + "\": cannot create the directory: " + ec.message());

  StageProgress lines(ctx.err, ctx.progress);
  const design::ReportData data = design::build_report_data(
      in.flight, in.inputs, in.modes.modes, in.shapers, in.given, opt,
      [&lines](const std::string& stage, std::size_t done, std::size_t total) {
        lines.update(stage, done, total);
      });
  lines.finish();
  if (!data.ok()) throw ComputationError(data.message);

  report::ReportDir out{staged->path(), in.lead_tables, {}};
  report::modes_section(out, in, data);
  report::shapers_section(out, in, data);
  report::nominal_section(out, in, data);
  const report::HeatMaps heat = report::heatmap_section(out, in, data);
  const nlohmann::json statistics = report::statistics_section(out, in, data);
  out.tables.push_back(heat.table);

  ReportResult result;
  result.staged = staged;
  result.json = report::write_page(out, in, opt, data, statistics, heat);
  result.tables = std::move(out.tables);
  for (const auto& s : data.statistics) {
    result.mc.push_back(s.mc);
    result.pce.push_back(s.pce);
  }
  return result;
}

}  // namespace gsashape::app
