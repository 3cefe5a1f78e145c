// gsashape eval: evaluates a saved polynomial chaos model at the points of a CSV.
#include <memory>
#include <ostream>

#include "apps/cli.hpp"
#include "apps/config_surrogate.hpp"
#include "apps/format.hpp"
#include "apps/io.hpp"

namespace gsashape::app::cmd_eval {
namespace {

struct Options {
  std::string model, data, out;
};

Runner setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--model", opt->model, "Model file written by `gsashape fit --save`")->required();
  sub.add_option("--data", opt->data, "CSV with one column per model input")->required();
  sub.add_option("--out", opt->out, "Write the CSV here instead of printing it");
  return [opt](const Context& ctx) {
    if (!opt->out.empty()) {
      check_output_file(
          "--out", opt->out,
          {{"--config", ctx.config_path}, {"--model", opt->model}, {"--data", opt->data}});
    }
    const SavedModel m = model_from_json(read_json_file("--model", opt->model), opt->model);
    const CsvTable t = read_csv("--data", opt->data);
    const std::size_t d = m.inputs.size();
    std::vector<std::size_t> cols;
    for (const auto& name : m.input_names) cols.push_back(t.column(name));
    std::vector<std::string> header = m.input_names;
    for (const auto& o : m.outputs) header.push_back(o.name);
    std::vector<std::vector<double>> rows;
    Eigen::VectorXd z(static_cast<Eigen::Index>(d));
    for (std::size_t k = 0; k < t.rows.size(); ++k) {
      std::vector<double> row;
      for (std::size_t i = 0; i < d; ++i) {
        const double x = t.rows[k][cols[i]];
        if (!(x >= m.inputs[i].lower() && x <= m.inputs[i].upper())) {
          throw UsageError(t.source + ": line " + std::to_string(t.line_of(k)) + ", column " +
                           m.input_names[i] + " = " + fmt(x) +
                           ": expected a value in the support of " + m.inputs[i].describe());
        }
        row.push_back(x);
        z[static_cast<Eigen::Index>(i)] = m.inputs[i].to_germ(x);
      }
      for (const auto& o : m.outputs) row.push_back(o.expansion.evaluate(z));
      rows.push_back(std::move(row));
    }
    if (ctx.json) {
      nlohmann::json j{{"rows", rows.size()}, {"outputs", nlohmann::json::object()}};
      for (std::size_t c = d; c < header.size(); ++c) {
        std::vector<double> v;
        for (const auto& r : rows) v.push_back(r[c]);
        j["outputs"][header[c]] = v;
      }
      if (!opt->out.empty()) {
        write_file_atomic(opt->out, csv_text(header, rows));
        j["written"] = opt->out;
      }
      ctx.out << j.dump(2) << "\n";
    } else if (!opt->out.empty()) {
      write_file_atomic(opt->out, csv_text(header, rows));
      ctx.out << "wrote " << rows.size() << " rows to " << opt->out << "\n";
    } else {
      ctx.out << csv_text(header, rows);
    }
    return kExitSuccess;
  };
}

const CommandRegistrar kReg{
    {"eval", "Evaluate a saved PCE model at the points of a CSV",
     "Examples:\n"
     "  gsashape eval --model model.json --data points.csv\n"
     "  gsashape eval --model model.json --data points.csv --out pred.csv\n",
     61, &setup}};

}  // namespace
}  // namespace gsashape::app::cmd_eval
