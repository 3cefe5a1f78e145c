#pragma once
// A thread-safe progress line on stderr for long runs. It prints only when
// enabled (stderr is a terminal or --progress), at most ~10 times a second.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <memory>
#include <mutex>
#include <string>

namespace gsashape::app {

class Progress {
 public:
  /// `label` names the task ("flights"); `total` is the number of work items.
  Progress(std::ostream& err, bool enabled, std::string label, long total);
  ~Progress();
  /// Marks `done` items finished in total (monotone; callable from any thread).
  void update(long done);
  /// Prints the final line with the elapsed time.
  void finish();

 private:
  std::ostream& err_;
  bool enabled_;
  std::string label_;
  long total_;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_;
  bool finished_ = false;
};

/// One Progress line per stage of a library's staged progress callback
/// (stage, done, total): a new stage finishes the previous line. Calls must be
/// serialised, as uq::evaluate_batch serialises its progress calls.
class StageProgress {
 public:
  StageProgress(std::ostream& err, bool enabled) : err_(err), enabled_(enabled) {}
  void update(const std::string& stage, std::size_t done, std::size_t total);
  /// Finishes the current line, if any.
  void finish();

 private:
  std::ostream& err_;
  bool enabled_;
  std::string stage_;
  std::unique_ptr<Progress> line_;
};

}  // namespace gsashape::app
