#include "apps/io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "apps/cli.hpp"
#include "apps/format.hpp"
#include "apps/parallel.hpp"

namespace gsashape::app {

namespace fs = std::filesystem;

namespace {

// Symlink hops followed before giving up (the kernel's own limit is 40).
constexpr int kMaxSymlinkHops = 40;

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

// The path a write lands on: symlinks followed, even dangling ones (writing
// through a dangling link creates its target, as the shell's > does).
fs::path resolve_symlinks(const std::string& field, const std::string& path) {
  fs::path p(path);
  for (int hop = 0; hop < kMaxSymlinkHops; ++hop) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) return p;
    const fs::path link = fs::read_symlink(p, ec);
    if (ec)
      throw UsageError(field + " = " + quoted(path) + ": unreadable symlink: " + ec.message());
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  throw UsageError(field + " = " + quoted(path) + ": expected a path, got a symlink loop");
}

std::string errno_text() { return std::strerror(errno); }

// Writes all of `content` to `fd`. Returns false (errno set) on failure.
bool write_all(int fd, const std::string& content) {
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

// The input among `inputs` that is the file `target` (an existing file), if any.
const InputPath* same_file(const fs::path& target, const std::vector<InputPath>& inputs) {
  for (const auto& in : inputs) {
    std::error_code ec;
    if (!in.path.empty() && fs::equivalent(target, in.path, ec) && !ec) return &in;
  }
  return nullptr;
}

// The input among `inputs` that lies inside the existing directory `dir`, if any.
const InputPath* inside_dir(const fs::path& dir, const std::vector<InputPath>& inputs) {
  std::error_code ec;
  const fs::path root = fs::canonical(dir, ec);
  if (ec) return nullptr;
  for (const auto& in : inputs) {
    if (in.path.empty()) continue;
    const fs::path p = fs::weakly_canonical(in.path, ec);
    if (ec) continue;
    auto r = root.begin();
    auto q = p.begin();
    for (; r != root.end() && q != p.end() && *r == *q; ++r, ++q) {
    }
    if (r == root.end()) return &in;
  }
  return nullptr;
}

}  // namespace

void check_output_file(const std::string& field, const std::string& path,
                       const std::vector<InputPath>& inputs) {
  if (path.empty()) throw UsageError(field + " = \"\": expected a file path");
  const fs::path target = resolve_symlinks(field, path);
  std::error_code ec;
  const fs::file_status st = fs::status(target, ec);
  if (fs::exists(st)) {
    if (const InputPath* in = same_file(target, inputs)) {
      throw UsageError(field + " = " + quoted(path) + ": expected a file other than " +
                       in->field + "'s " + quoted(in->path) + ", which it would overwrite");
    }
  }
  if (fs::is_directory(st)) {
    throw UsageError(field + " = " + quoted(path) + ": expected a file, got a directory");
  }
  if (fs::exists(st)) {
    if (::access(target.c_str(), W_OK) != 0) {
      throw UsageError(field + " = " + quoted(path) +
                       ": expected a writable file: " + errno_text());
    }
    if (!fs::is_regular_file(st)) return;  // a device or FIFO is written in place
  }
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(dir, ec)) {
    throw UsageError(field + " = " + quoted(path) + ": expected a file in an existing directory (" +
                     dir.string() + " does not exist)");
  }
  // The temporary file and the rename need write access to the directory.
  if (::access(dir.c_str(), W_OK) != 0) {
    throw UsageError(field + " = " + quoted(path) + ": expected a writable directory " +
                     dir.string() + ": " + errno_text());
  }
}

void check_output_dir(const std::string& field, const std::string& path,
                      const std::vector<InputPath>& inputs) {
  if (path.empty()) throw UsageError(field + " = \"\": expected a directory path");
  const fs::path target = resolve_symlinks(field, path);
  std::error_code ec;
  const fs::file_status st = fs::status(target, ec);
  if (fs::exists(st) && !fs::is_directory(st)) {
    throw UsageError(field + " = " + quoted(path) + ": expected a directory, got a file");
  }
  if (fs::is_directory(st)) {
    if (const InputPath* in = inside_dir(target, inputs)) {
      throw UsageError(field + " = " + quoted(path) + ": expected a directory that does not hold " +
                       in->field + "'s " + quoted(in->path) + " (it is replaced whole)");
    }
  }
  fs::path parent = target.lexically_normal().parent_path();
  if (target.lexically_normal().filename().empty()) parent = parent.parent_path();  // "dir/"
  if (parent.empty()) parent = ".";
  if (!fs::is_directory(parent, ec)) {
    throw UsageError(field + " = " + quoted(path) + ": expected a directory in an existing one (" +
                     parent.string() + " does not exist)");
  }
  if (::access(parent.c_str(), W_OK) != 0) {
    throw UsageError(field + " = " + quoted(path) + ": expected a writable parent directory " +
                     parent.string() + ": " + errno_text());
  }
}

void write_file_atomic(const std::string& path, const std::string& content) {
  if (!is_output_rank()) return;  // under MPI, rank 0 writes every file
  const std::string field = "output file";
  const fs::path target = resolve_symlinks(field, path);
  std::error_code ec;
  const fs::file_status st = fs::status(target, ec);
  if (fs::is_directory(st)) {
    throw UsageError(field + " = " + quoted(path) + ": expected a file, got a directory");
  }
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    // A device or FIFO: renaming over it would replace it (run as root, even
    // /dev/null), so write in place.
    const int fd = ::open(target.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw UsageError(field + " = " + quoted(path) + ": cannot open: " + errno_text());
    const bool ok = write_all(fd, content);
    const std::string why = ok ? "" : errno_text();
    if (::close(fd) != 0 && ok) throw OutputError(path + ": write failed: " + errno_text());
    if (!ok) throw OutputError(path + ": write failed: " + why);
    return;
  }
  // Same directory as the target, so the rename cannot cross file systems and
  // stays atomic; pid and a counter keep concurrent writers apart.
  static std::atomic<unsigned> counter{0};
  const fs::path tmp =
      target.parent_path() / ("." + target.filename().string() + ".tmp." +
                              std::to_string(::getpid()) + "." + std::to_string(counter++));
  // 0666 & ~umask, as a plain create would give; an existing file keeps its mode.
  mode_t mode = 0666;
  if (fs::exists(st)) mode = static_cast<mode_t>(st.permissions()) & 07777;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) {
    throw UsageError(field + " = " + quoted(path) + ": expected a writable path: " + errno_text());
  }
  if (fs::exists(st)) ::fchmod(fd, mode);  // the umask must not narrow an existing file's mode
  bool ok = write_all(fd, content);
  std::string why = ok ? "" : errno_text();
  if (ok && ::fsync(fd) != 0 && errno != EINVAL) {
    ok = false;
    why = errno_text();
  }
  if (::close(fd) != 0 && ok) {
    ok = false;
    why = errno_text();
  }
  if (!ok) {
    fs::remove(tmp, ec);
    throw OutputError(path + ": write failed (" + why + "); the old file is unchanged");
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    why = errno_text();
    fs::remove(tmp, ec);
    throw UsageError(field + " = " + quoted(path) + ": rename failed: " + why);
  }
}

StagedDir::StagedDir(const std::string& field, const std::string& target)
    : field_(field), target_(target) {
  check_output_dir(field, target);
  if (!is_output_rank()) {
    // Under MPI the other ranks build nothing beside the target: a private
    // scratch directory takes whatever they create, and goes at the end.
    tmp_ = (fs::temp_directory_path() / ("gsashape-rank-scratch." + std::to_string(::getpid())))
               .string();
    std::error_code ec;
    fs::remove_all(tmp_, ec);
    fs::create_directories(tmp_, ec);
    return;
  }
  const fs::path real = resolve_symlinks(field, target).lexically_normal();
  fs::path name = real.filename();
  fs::path parent = real.parent_path();
  if (name.empty()) {  // "dir/"
    name = parent.filename();
    parent = parent.parent_path();
  }
  target_ = (parent / name).string();
  tmp_ = (parent / ("." + name.string() + ".tmp." + std::to_string(::getpid()))).string();
  std::error_code ec;
  fs::remove_all(tmp_, ec);
  if (!fs::create_directory(tmp_, ec) || ec) {
    throw UsageError(field + " = \"" + target + "\": cannot create " + tmp_ + ": " + ec.message());
  }
}

StagedDir::~StagedDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(tmp_, ec);
}

void StagedDir::commit() {
  std::error_code ec;
  if (!is_output_rank()) {
    fs::remove_all(tmp_, ec);
    committed_ = true;
    return;
  }
  if (!fs::exists(target_, ec)) {
    if (::rename(tmp_.c_str(), target_.c_str()) != 0) {
      throw OutputError(field_ + " = \"" + target_ + "\": rename failed: " + errno_text());
    }
    committed_ = true;
    return;
  }
  // Move the old directory aside, the new one in, then drop the old one: at
  // every moment the target is a complete report.
  const std::string old = tmp_ + ".old";
  fs::remove_all(old, ec);
  if (::rename(target_.c_str(), old.c_str()) != 0) {
    throw OutputError(field_ + " = \"" + target_ +
                      "\": cannot move the old directory: " + errno_text());
  }
  if (::rename(tmp_.c_str(), target_.c_str()) != 0) {
    const std::string why = errno_text();
    ::rename(old.c_str(), target_.c_str());
    throw OutputError(field_ + " = \"" + target_ + "\": rename failed: " + why);
  }
  committed_ = true;
  fs::remove_all(old, ec);
}

std::string read_file(const std::string& field, const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) {
    throw UsageError(field + " = " + quoted(path) + ": expected a file, got a directory");
  }
  if (!fs::exists(st)) throw UsageError(field + " = " + quoted(path) + ": no such file");
  if (fs::is_regular_file(st) && fs::file_size(path, ec) > kMaxInputFileBytes) {
    throw UsageError(field + " = " + quoted(path) + ": file of " +
                     std::to_string(fs::file_size(path, ec) >> 20) + " MiB: expected at most " +
                     std::to_string(kMaxInputFileBytes >> 20) + " MiB");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError(field + " = " + quoted(path) + ": expected a readable file");
  std::string text;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxInputFileBytes) {  // a FIFO or device has no size to check first
      throw UsageError(field + " = " + quoted(path) + ": expected at most " +
                       std::to_string(kMaxInputFileBytes >> 20) + " MiB");
    }
  }
  if (in.bad()) throw UsageError(field + " = " + quoted(path) + ": read failed");
  return text;
}

namespace {

// A SAX pass that only tracks where it is, to name the field of a number out
// of range (the DOM parser reports only a byte offset).
class PathTracker : public nlohmann::json_sax<nlohmann::json> {
 public:
  std::string where;  ///< e.g. "times[1]", set at the parse error

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    stack_.push_back({false, 0, ""});
    return true;
  }
  bool key(string_t& k) override {
    stack_.back().key = k;
    return true;
  }
  bool end_object() override { return end(); }
  bool start_array(std::size_t) override {
    stack_.push_back({true, 0, ""});
    return true;
  }
  bool end_array() override { return end(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    for (const auto& f : stack_) {
      if (f.array) {
        where += "[" + std::to_string(f.index) + "]";
      } else {
        where += (where.empty() ? "" : ".") + f.key;
      }
    }
    return false;
  }

 private:
  struct Frame {
    bool array;
    std::size_t index;
    std::string key;
  };
  std::vector<Frame> stack_;
  bool value() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().index;
    return true;
  }
  bool end() {
    stack_.pop_back();
    return value();
  }
};

}  // namespace

nlohmann::json parse_json_text(const std::string& where, const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw UsageError(where + ": malformed JSON at byte " + std::to_string(e.byte));
  } catch (const nlohmann::json::exception& e) {
    // 406: a number beyond the double range (1e999).
    PathTracker tracker;
    nlohmann::json::sax_parse(text, &tracker);
    throw UsageError(where + ": field '" + (tracker.where.empty() ? "(top level)" : tracker.where) +
                     "': number out of range: expected a finite number (|x| < 1.8e308)");
  }
}

nlohmann::json read_json_file(const std::string& field, const std::string& path) {
  return parse_json_text(field + " = " + quoted(path), read_file(field, path));
}

namespace {
std::vector<double> number_array(const nlohmann::json& j, const std::string& where,
                                 const char* key) {
  const std::string field = where + ": '" + key + "'";
  if (!j.contains(key)) throw UsageError(field + " missing: expected an array of numbers");
  const auto& a = j.at(key);
  if (!a.is_array() || a.empty()) {
    std::string shown = a.dump();
    if (shown.size() > 40) shown = shown.substr(0, 40) + "...";
    throw UsageError(field + " = " + shown + ": expected a non-empty array of numbers");
  }
  if (a.size() > kMaxShaperImpulses) {
    throw UsageError(field + " has " + std::to_string(a.size()) + " entries: expected at most " +
                     std::to_string(kMaxShaperImpulses) +
                     " impulses (the flight's cost grows "
                     "with their square)");
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto& v = a[i];
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      std::string shown = v.dump();
      if (shown.size() > 40) shown = shown.substr(0, 40) + "...";
      throw UsageError(field + "[" + std::to_string(i) + "] = " + shown +
                       ": expected a finite number");
    }
    out.push_back(v.get<double>());
  }
  return out;
}

// A shaper document's impulses, checked and renormalised, before the shaper's own checks.
struct Impulses {
  std::vector<double> times, amplitudes;
  double renormalised_from = 1.0;
};

Impulses impulses_from_json(const nlohmann::json& j, const std::string& field,
                            const std::string& source) {
  const std::string where = field + " = " + quoted(source);
  if (!j.is_object()) {
    throw UsageError(where + ": expected a JSON object {\"times\", \"amplitudes\"}");
  }
  // A design result holds its shaper under "shaper": accept it directly.
  const nlohmann::json& s = j.contains("shaper") && !j.contains("times") ? j.at("shaper") : j;
  if (!s.is_object()) throw UsageError(where + ": 'shaper': expected an object");
  Impulses f{number_array(s, where, "times"), number_array(s, where, "amplitudes"), 1.0};
  if (f.times.size() != f.amplitudes.size()) {
    throw UsageError(where + ": 'times' has " + std::to_string(f.times.size()) +
                     " entries and 'amplitudes' " + std::to_string(f.amplitudes.size()) +
                     ": expected equal lengths");
  }
  double sum = 0.0;
  for (double a : f.amplitudes) sum += a;
  // The library's own tolerance: anything within it is rounding, not a typo.
  if (std::abs(sum - 1.0) > dynamics::kAmplitudeSumTolerance &&
      std::abs(sum - 1.0) <= kShaperSumRenormalise) {
    for (double& a : f.amplitudes) a /= sum;
    f.renormalised_from = sum;
  }
  return f;
}

dynamics::Shaper shaper_of(Impulses f, ShaperMessages messages) {
  if (messages == ShaperMessages::kShaper) {
    return dynamics::Shaper(std::move(f.times), std::move(f.amplitudes));
  }
  return dynamics::Shaper::from_keys(std::move(f.times), std::move(f.amplitudes));
}
}  // namespace

ShaperFile shaper_from_json(const nlohmann::json& j, const std::string& field,
                            const std::string& source, ShaperMessages messages) {
  Impulses f = impulses_from_json(j, field, source);
  const double renormalised_from = f.renormalised_from;
  return ShaperFile{shaper_of(std::move(f), messages), renormalised_from};
}

dynamics::Shaper read_shaper_file(const std::string& path, const std::string& field,
                                  ShaperMessages messages) {
  const nlohmann::json j = read_json_file(field, path);
  Impulses f = impulses_from_json(j, field, path);
  // Warned before the shaper's own checks, which may still refuse it.
  if (f.renormalised_from != 1.0) {
    std::cerr << "gsashape: warning: " << field << " = \"" << path << "\": amplitudes sum to "
              << fmt(f.renormalised_from) << ", not 1: divided by their sum (within "
              << fmt(kShaperSumRenormalise) << " of 1 it is taken as rounding)\n";
  }
  return shaper_of(std::move(f), messages);
}

dynamics::Shaper read_shaper_flag(const std::string& field, const std::string& path,
                                  ShaperMessages messages) {
  try {
    return read_shaper_file(path, field, messages);
  } catch (const UsageError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw UsageError(field + " " + path + ": " + e.what());
  }
}

nlohmann::json shaper_json(const dynamics::Shaper& shaper) {
  return nlohmann::json{{"times", shaper.times()}, {"amplitudes", shaper.amplitudes()}};
}

nlohmann::json shaper_json(const std::optional<dynamics::Shaper>& shaper) {
  if (!shaper) {
    return nlohmann::json{{"times", std::vector<double>{}}, {"amplitudes", std::vector<double>{}}};
  }
  return shaper_json(*shaper);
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

CsvTable parse_csv(const std::string& field, const std::string& text, const std::string& path) {
  // A UTF-8 byte-order mark (spreadsheets write one) is no part of the first name.
  const std::string kBom = "\xEF\xBB\xBF";
  std::istringstream in(text.rfind(kBom, 0) == 0 ? text.substr(kBom.size()) : text);
  CsvTable table;
  table.source = path;
  std::string line;
  long line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    auto cells = split_csv_line(line);
    const std::string at = path + ":" + std::to_string(line_no);
    if (table.columns.empty()) {
      for (std::size_t j = 0; j < cells.size(); ++j) {
        if (cells[j].empty()) {
          throw UsageError(at + ": header column " + std::to_string(j + 1) +
                           " is empty: expected a name");
        }
        for (std::size_t k = 0; k < j; ++k) {
          if (cells[k] == cells[j]) {
            throw UsageError(at + ": header column '" + cells[j] + "' appears twice (columns " +
                             std::to_string(k + 1) + " and " + std::to_string(j + 1) +
                             "): expected unique names");
          }
        }
      }
      table.columns = std::move(cells);
      continue;
    }
    if (cells.size() != table.columns.size()) {
      throw UsageError(at + ": " + std::to_string(cells.size()) + " cells: expected " +
                       std::to_string(table.columns.size()) + " as in the header");
    }
    std::vector<double> row;
    for (std::size_t j = 0; j < cells.size(); ++j) {
      row.push_back(parse_double(at + " column '" + table.columns[j] + "'", cells[j]));
    }
    table.rows.push_back(std::move(row));
    table.lines.push_back(line_no);
  }
  if (table.columns.empty())
    throw UsageError(field + " = " + quoted(path) + ": expected a header row");
  return table;
}

CsvTable read_csv(const std::string& field, const std::string& path) {
  return parse_csv(field, read_file(field, path), path);
}

std::string csv_text(const std::vector<std::string>& columns,
                     const std::vector<std::vector<double>>& rows) {
  std::string s;
  for (std::size_t j = 0; j < columns.size(); ++j) s += (j ? "," : "") + columns[j];
  s += '\n';
  char buf[32];
  for (const auto& row : rows) {
    for (std::size_t j = 0; j < row.size(); ++j) {
      if (j) s += ',';
      // Shortest decimal that reads back to the same double (exact, and short).
      const auto res = std::to_chars(buf, buf + sizeof buf, row[j]);
      s.append(buf, res.ptr);
    }
    s += '\n';
  }
  return s;
}

}  // namespace gsashape::app
