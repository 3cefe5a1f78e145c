#pragma once
// File input and output for the subcommands. Libraries never touch files;
// every read and write goes through here. Writes are atomic: the content goes
// to a temporary file beside the target, which is then renamed over it, so a
// crash never leaves a half-written output.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gsashape::app {

/// Writes `content` to `path` atomically (temporary name, then rename).
/// @throws UsageError if the directory is not writable.
void write_file_atomic(const std::string& path, const std::string& content);

/// Reads a whole text file. @throws UsageError naming `field` and the path.
std::string read_file(const std::string& field, const std::string& path);

/// Parses JSON text read from `path`. @throws UsageError with the parser's position.
nlohmann::json read_json_file(const std::string& field, const std::string& path);

/// An impulse sequence as read from {"times": [...], "amplitudes": [...]}.
struct ShaperFile {
  std::vector<double> times;       ///< [s]
  std::vector<double> amplitudes;  ///< dimensionless, sum 1
};

/// Reads and checks a shaper file (numbers only, equal lengths, non-empty).
/// Physical validation (sum to 1, ordering) is the library's and also throws.
/// @throws UsageError naming the file and the field.
ShaperFile read_shaper_file(const std::string& path);

/// {"times": [...], "amplitudes": [...]} for a shaper.
nlohmann::json shaper_json(const std::vector<double>& times, const std::vector<double>& amplitudes);

/// A numeric table with a header row (comma separated; '#' lines are comments).
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< rows[i][j] is column j of run i
  /// Index of column `name`. @throws UsageError naming the column and the file.
  std::size_t column(const std::string& name) const;
  std::string source;  ///< the path, for messages
};

/// Reads a CSV of numbers. @throws UsageError on a ragged row, a non-number
/// (naming line and column) or NaN.
CsvTable read_csv(const std::string& field, const std::string& path);

/// Builds CSV text from columns and rows (full double precision).
std::string csv_text(const std::vector<std::string>& columns,
                     const std::vector<std::vector<double>>& rows);

}  // namespace gsashape::app
