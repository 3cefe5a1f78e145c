#pragma once
// File input and output for the subcommands. Libraries never touch files;
// every read and write goes through here.
//
// Writes never destroy what is there by accident: a symlink is followed and
// its target written; a special file (a device such as /dev/null, a FIFO) is
// written in place, never replaced; a regular file is written to a temporary
// file in the target's own directory and renamed over it, so a crash leaves
// either the old content or the new, never half of it. Every command checks
// its output paths before any work (check_output_file, check_output_dir).
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dynamics/shaper.hpp"

namespace gsashape::app {

/// Largest input file read whole [bytes]: far above any config, shaper, model
/// or run table (a 1e6-run CSV is ~50 MB), small enough to hold in memory.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{256} << 20;

/// Most impulses a shaper file may hold. The shaped reference and the shaper
/// analysis cost grows with n^2 (20,000 impulses: ~4 s per flight), so 10,000
/// keeps one flight near a second; printed shapers have tens.
inline constexpr std::size_t kMaxShaperImpulses = 10000;

/// Amplitude sums within this of 1 are accepted with a warning and
/// renormalised: a shaper typed from a 4-decimal table (9 entries, each off
/// by <= 5e-5) sums within 4.5e-4 of 1. The library itself accepts 1e-9.
inline constexpr double kShaperSumRenormalise = 1e-3;

/// An input file of the command, by the flag that gave it ("--data", "--config").
struct InputPath {
  std::string field, path;  ///< an empty path is no input
};

/// Checks, before any work, that `path` can be written as a file: not empty,
/// not a directory, in an existing directory, and none of `inputs` (writing
/// the result over the command's own input would destroy it).
/// @throws UsageError naming `field`.
void check_output_file(const std::string& field, const std::string& path,
                       const std::vector<InputPath>& inputs = {});

/// Checks, before any work, that `path` can be created or replaced as a
/// directory: not empty, not an existing non-directory, with an existing parent,
/// and holding none of `inputs` (the directory is replaced whole).
/// @throws UsageError naming `field`.
void check_output_dir(const std::string& field, const std::string& path,
                      const std::vector<InputPath>& inputs = {});

/// Writes `content` to `path` (see the file comment: symlinks followed, special
/// files in place, regular files by temporary file and rename).
/// @throws UsageError if the path cannot be written (missing directory, a
/// directory, no permission), OutputError (exit 1) if the write fails.
void write_file_atomic(const std::string& path, const std::string& content);

/// A directory built under a temporary name beside its target and swapped in
/// whole by commit(): a failed run leaves the old directory untouched, and a
/// rerun never mixes old and new files. The temporary tree is removed unless
/// committed.
class StagedDir {
 public:
  /// Checks `target` (check_output_dir) and creates the temporary directory.
  /// @throws UsageError naming `field`.
  StagedDir(const std::string& field, const std::string& target);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;
  /// Where to write now.
  const std::string& path() const { return tmp_; }
  /// Replaces the target by the staged directory (the old one is removed).
  /// @throws OutputError if the swap fails (the old directory is kept).
  void commit();

 private:
  std::string field_, target_, tmp_;
  bool committed_ = false;
};

/// Reads a whole text file. @throws UsageError naming `field` and the path
/// (missing, a directory, unreadable, larger than kMaxInputFileBytes).
std::string read_file(const std::string& field, const std::string& path);

/// Parses JSON text; `where` names the source in messages ("--model = \"m.json\"").
/// @throws UsageError with the byte of a syntax error, or the field of a number
/// out of the double range.
nlohmann::json parse_json_text(const std::string& where, const std::string& text);

/// Parses JSON text read from `path`. @throws UsageError as parse_json_text.
nlohmann::json read_json_file(const std::string& field, const std::string& path);

/// The messages that name a shaper file's invalid impulse: dynamics::Shaper checks
/// with either.
enum class ShaperMessages {
  kFlightKeys,  ///< dynamics::Shaper::from_keys: "shaper.times[1] = 0.5: expected >= ..."
  kShaper,      ///< the dynamics::Shaper constructor: "shaper times[1] = 0.5: expected ..."
};

/// A shaper as read from {"times": [...], "amplitudes": [...]}.
struct ShaperFile {
  dynamics::Shaper shaper;
  /// The amplitudes' sum as read, when it was off by more than 1e-9 but within
  /// kShaperSumRenormalise and the amplitudes were divided by it; else 1.
  double renormalised_from = 1.0;
};

/// Checks a parsed shaper document (numbers only, equal lengths, non-empty, at
/// most kMaxShaperImpulses), renormalises a sum within kShaperSumRenormalise and
/// builds the shaper, whose own checks (ordering, the sum) name the impulse as
/// `messages` says.
/// @throws UsageError naming `field`, the source and the key for the document;
///         std::invalid_argument (not a UsageError) from the shaper's checks.
ShaperFile shaper_from_json(const nlohmann::json& j, const std::string& field,
                            const std::string& source,
                            ShaperMessages messages = ShaperMessages::kFlightKeys);

/// Reads a shaper file (shaper_from_json), printing a one-line warning on
/// stderr when it renormalised the amplitudes.
/// @throws as shaper_from_json, `field` being the flag that gave the file.
dynamics::Shaper read_shaper_file(const std::string& path,
                                  const std::string& field = "--shaper-file",
                                  ShaperMessages messages = ShaperMessages::kFlightKeys);

/// read_shaper_file for the file of a flag: every error is a UsageError, the
/// shaper's own message after "`field` `path`: " (e.g. "--start s.json: ...").
dynamics::Shaper read_shaper_flag(const std::string& field, const std::string& path,
                                  ShaperMessages messages = ShaperMessages::kFlightKeys);

/// {"times": [...], "amplitudes": [...]} for a shaper.
nlohmann::json shaper_json(const dynamics::Shaper& shaper);
/// As above; both arrays empty for none (unshaped).
nlohmann::json shaper_json(const std::optional<dynamics::Shaper>& shaper);

/// A numeric table with a header row (comma separated; '#' lines are comments).
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< rows[i][j] is column j of run i
  std::vector<long> lines;  ///< lines[i]: the file line of run i (comments and blanks counted)
  /// Index of column `name`. @throws UsageError naming the column and the file.
  std::size_t column(const std::string& name) const;
  /// The file line of run `row`, for messages.
  long line_of(std::size_t row) const { return row < lines.size() ? lines[row] : -1; }
  std::string source;  ///< the path, for messages
};

/// Parses CSV text from `source`. @throws UsageError on an empty or duplicate
/// header, a ragged row, a non-number (naming line and column) or NaN.
CsvTable parse_csv(const std::string& field, const std::string& text, const std::string& source);

/// Reads a CSV of numbers (parse_csv of the file).
CsvTable read_csv(const std::string& field, const std::string& path);

/// Builds CSV text from columns and rows (shortest round-trip decimals).
std::string csv_text(const std::vector<std::string>& columns,
                     const std::vector<std::vector<double>>& rows);

}  // namespace gsashape::app
