#pragma once
// A thread-safe progress line on stderr for long runs. It prints only when
// enabled (stderr is a terminal or --progress), at most ~10 times a second.
#include <atomic>
#include <chrono>
#include <iosfwd>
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

}  // namespace gsashape::app
