#pragma once
// A file-backed uq::BatchCache so a long study resumes after a kill.
//
// The file is append-only text. Line 1 is a header naming the format, the
// study's key (a hash of everything besides the inputs that determines a
// result) and the input and output counts. Every later line is one finished
// sample: its inputs and outputs in hex-float (exact), then " #" and the
// FNV-1a 64 checksum of what precedes it, written with a single write(2) and
// no user-space buffering, so a killed process loses at most the line in
// flight. On open, a torn or corrupt LAST line is dropped (and cut from the
// file, so new lines start cleanly); a corrupt line anywhere else means the
// file was damaged by something else, and is an error.
#include <cstdint>
#include <mutex>
#include <string>
#include <unordered_map>

#include "apps/config_flight.hpp"
#include "uq/batch.hpp"

namespace gsashape::app {

class FileBatchCache : public uq::BatchCache {
 public:
  /// Opens (or creates) `path` for a study identified by `key`.
  /// @throws UsageError naming "--cache" if the file cannot be opened, was made
  /// for another key or shape, or has a corrupt line before the last.
  FileBatchCache(std::string path, const std::string& key, std::size_t inputs, std::size_t outputs);
  ~FileBatchCache() override;
  FileBatchCache(const FileBatchCache&) = delete;
  FileBatchCache& operator=(const FileBatchCache&) = delete;

  std::optional<Eigen::VectorXd> lookup(const Eigen::VectorXd& x) const override;
  /// @throws ComputationError if the line cannot be written.
  void store(const Eigen::VectorXd& x, const Eigen::VectorXd& y) override;

  std::size_t loaded() const { return loaded_; }       ///< samples read at open
  bool dropped_torn_line() const { return dropped_; }  ///< a torn last line was cut
  /// Lookups answered from the cache so far: every flight it saved, whichever
  /// part of a study (reference, estimators) asked.
  std::size_t hits() const {
    std::lock_guard lock(mutex_);
    return hits_;
  }

 private:
  std::string path_;
  std::size_t inputs_, outputs_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Eigen::VectorXd> map_;
  std::size_t loaded_ = 0;
  bool dropped_ = false;
  mutable std::size_t hits_ = 0;  // guarded by mutex_
};

/// A key of everything in `setup` that changes a flight's result, except the
/// payload mass and cable length (the inputs). Covers the plant, controller,
/// integrator and flight options, mission and shaper fields known today; a
/// field added to those structs must be added here.
std::string flight_setup_key(const dynamics::FlightScenario& setup);

/// FNV-1a 64-bit hash as 16 hex digits.
std::string fnv1a_hex(const std::string& text);

}  // namespace gsashape::app
