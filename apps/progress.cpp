#include "apps/progress.hpp"

#include <cstdio>
#include <iomanip>
#include <ostream>

namespace gsashape::app {

Progress::Progress(std::ostream& err, bool enabled, std::string label, long total)
    : err_(err), enabled_(enabled), label_(std::move(label)), total_(total),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() {
  if (!finished_) finish();
}

void Progress::update(long done) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  // Throttled: a progress line per flight would cost more than the flight.
  if (done < total_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
  err_ << "\r" << label_ << ": " << done << "/" << total_ << " (" << std::fixed
       << std::setprecision(0) << (total_ > 0 ? 100.0 * done / total_ : 100.0) << "%), "
       << std::setprecision(1) << elapsed << " s elapsed, ~" << eta << " s left   " << std::flush;
}

void Progress::finish() {
  finished_ = true;
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  err_ << "\r" << label_ << ": " << total_ << "/" << total_ << " done in " << std::fixed
       << std::setprecision(1) << elapsed << " s" << std::string(20, ' ') << "\n"
       << std::flush;
}

void StageProgress::update(const std::string& stage, std::size_t done, std::size_t total) {
  if (stage != stage_ || !line_) {
    finish();
    stage_ = stage;
    line_ = std::make_unique<Progress>(err_, enabled_, stage, static_cast<long>(total));
  }
  line_->update(static_cast<long>(done));
}

void StageProgress::finish() {
  if (line_) line_->finish();
  line_.reset();
}

}  // namespace gsashape::app
