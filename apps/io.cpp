#include "apps/io.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/cli.hpp"
#include "apps/parallel.hpp"

namespace gsashape::app {

void write_file_atomic(const std::string& path, const std::string& content) {
  if (!is_output_rank()) return;  // under MPI, rank 0 writes every file
  namespace fs = std::filesystem;
  const fs::path target(path);
  // Same directory as the target, so the rename cannot cross file systems;
  // the pid keeps two concurrent writers apart.
  const fs::path tmp = target.parent_path() /
                       (target.filename().string() + ".tmp." + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw UsageError("output file = \"" + path + "\": expected a writable path");
    out << content;
    out.flush();
    if (!out) {
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw UsageError("output file = \"" + path + "\": write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw UsageError("output file = \"" + path + "\": rename failed: " + ec.message());
  }
}

std::string read_file(const std::string& field, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError(field + " = \"" + path + "\": expected a readable file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json read_json_file(const std::string& field, const std::string& path) {
  const std::string text = read_file(field, path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw UsageError(field + " = \"" + path + "\": malformed JSON at byte " +
                     std::to_string(e.byte));
  }
}

namespace {
std::vector<double> number_array(const nlohmann::json& j, const std::string& path,
                                 const char* key) {
  const std::string field = "shaper file " + path + ": '" + key + "'";
  if (!j.contains(key)) throw UsageError(field + " missing: expected an array of numbers");
  const auto& a = j.at(key);
  if (!a.is_array() || a.empty()) {
    throw UsageError(field + " = " + a.dump() + ": expected a non-empty array of numbers");
  }
  std::vector<double> out;
  for (const auto& v : a) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      throw UsageError(field + " element " + v.dump() + ": expected a finite number");
    }
    out.push_back(v.get<double>());
  }
  return out;
}
}  // namespace

ShaperFile read_shaper_file(const std::string& path) {
  const nlohmann::json j = read_json_file("--shaper-file", path);
  if (!j.is_object()) {
    throw UsageError("shaper file " + path + ": expected a JSON object {\"times\", \"amplitudes\"}");
  }
  // A design result holds its shaper under "shaper": accept it directly.
  const nlohmann::json& s = j.contains("shaper") && !j.contains("times") ? j.at("shaper") : j;
  ShaperFile f{number_array(s, path, "times"), number_array(s, path, "amplitudes")};
  if (f.times.size() != f.amplitudes.size()) {
    throw UsageError("shaper file " + path + ": 'times' has " + std::to_string(f.times.size()) +
                     " entries and 'amplitudes' " + std::to_string(f.amplitudes.size()) +
                     ": expected equal lengths");
  }
  return f;
}

nlohmann::json shaper_json(const std::vector<double>& times,
                           const std::vector<double>& amplitudes) {
  return nlohmann::json{{"times", times}, {"amplitudes", amplitudes}};
}

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t j = 0; j < columns.size(); ++j) {
    if (columns[j] == name) return j;
  }
  std::string have;
  for (const auto& c : columns) have += (have.empty() ? "" : ", ") + c;
  throw UsageError("column '" + name + "' not in " + source + ": expected one of " + have);
}

namespace {
std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}
}  // namespace

CsvTable read_csv(const std::string& field, const std::string& path) {
  std::istringstream in(read_file(field, path));
  CsvTable table;
  table.source = path;
  std::string line;
  long line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    auto cells = split_csv_line(line);
    if (table.columns.empty()) {
      table.columns = std::move(cells);
      continue;
    }
    if (cells.size() != table.columns.size()) {
      throw UsageError(path + ":" + std::to_string(line_no) + ": " + std::to_string(cells.size()) +
                       " cells: expected " + std::to_string(table.columns.size()) +
                       " as in the header");
    }
    std::vector<double> row;
    for (std::size_t j = 0; j < cells.size(); ++j) {
      row.push_back(parse_double(path + ":" + std::to_string(line_no) + " column '" +
                                     table.columns[j] + "'",
                                 cells[j]));
    }
    table.rows.push_back(std::move(row));
  }
  if (table.columns.empty()) throw UsageError(field + " = \"" + path + "\": expected a header row");
  return table;
}

std::string csv_text(const std::vector<std::string>& columns,
                     const std::vector<std::vector<double>>& rows) {
  std::ostringstream os;
  for (std::size_t j = 0; j < columns.size(); ++j) os << (j ? "," : "") << columns[j];
  os << '\n';
  char buf[32];
  for (const auto& row : rows) {
    for (std::size_t j = 0; j < row.size(); ++j) {
      std::snprintf(buf, sizeof buf, "%.17g", row[j]);
      os << (j ? "," : "") << buf;
    }
    os << '\n';
  }
  return os.str();
}

}  // namespace gsashape::app
