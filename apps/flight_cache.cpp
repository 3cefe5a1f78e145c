#include "apps/flight_cache.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <vector>

#include "apps/cli.hpp"
#include "apps/io.hpp"
#include "apps/parallel.hpp"

namespace gsashape::app {
namespace {

constexpr const char* kMagic = "gsashape-cache v1";

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string hexfloat(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

std::string bytes_key(const Eigen::VectorXd& x) {
  return std::string(reinterpret_cast<const char*>(x.data()),
                     static_cast<std::size_t>(x.size()) * sizeof(double));
}

// "body #checksum" -> the numbers of body if the checksum matches.
bool parse_line(const std::string& line, std::size_t count, std::vector<double>& out) {
  const auto hash = line.rfind(" #");
  if (hash == std::string::npos || line.size() != hash + 2 + 16) return false;
  if (hex64(fnv1a(line.data(), hash)) != line.substr(hash + 2)) return false;
  out.clear();
  std::istringstream in(line.substr(0, hash));
  std::string tok;
  while (in >> tok) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end != tok.c_str() + tok.size()) return false;
    out.push_back(v);
  }
  return out.size() == count;
}

[[noreturn]] void cache_error(const std::string& path, const std::string& what) {
  throw UsageError("--cache = " + path + ": " + what);
}

void write_all_or_throw(int fd, const std::string& s, const std::string& path) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t w = ::write(fd, s.data() + off, s.size() - off);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw ComputationError("--cache = " + path + ": write failed: " + std::strerror(errno));
    }
    off += static_cast<std::size_t>(w);
  }
}

}  // namespace

std::string fnv1a_hex(const std::string& text) { return hex64(fnv1a(text.data(), text.size())); }

FileBatchCache::FileBatchCache(std::string path, const std::string& key, std::size_t inputs,
                               std::size_t outputs)
    : path_(std::move(path)), inputs_(inputs), outputs_(outputs) {
  const std::string header = std::string(kMagic) + " key=" + key +
                             " inputs=" + std::to_string(inputs) +
                             " outputs=" + std::to_string(outputs);
  std::string content;
  if (::access(path_.c_str(), F_OK) == 0) content = read_file("--cache", path_);

  // Split into complete lines; what follows the last '\n' is torn.
  std::vector<std::string> lines;
  std::size_t start = 0, good_end = 0;
  for (std::size_t pos; (pos = content.find('\n', start)) != std::string::npos; start = pos + 1) {
    lines.push_back(content.substr(start, pos - start));
  }
  const bool torn_tail = start < content.size();

  std::vector<double> values;
  bool need_header = lines.empty();
  if (lines.empty() && torn_tail) dropped_ = true;  // a header cut mid-write
  if (!lines.empty()) {
    if (lines[0] != header) {
      if (lines[0].rfind(kMagic, 0) != 0) cache_error(path_, "not a gsashape cache file");
      cache_error(path_, "made for a different study (header \"" + lines[0] +
                             "\", this study needs \"" + header + "\"); use another file");
    }
    good_end = lines[0].size() + 1;
    for (std::size_t i = 1; i < lines.size(); ++i) {
      if (!parse_line(lines[i], inputs + outputs, values)) {
        if (i + 1 == lines.size() && !torn_tail) {
          dropped_ = true;  // the last line is corrupt: treat as torn
          break;
        }
        cache_error(path_, "line " + std::to_string(i + 1) + " is corrupt");
      }
      Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(values.data(), inputs);
      map_[bytes_key(x)] = Eigen::Map<const Eigen::VectorXd>(values.data() + inputs, outputs);
      ++loaded_;
      good_end += lines[i].size() + 1;
    }
    if (torn_tail) dropped_ = true;
  }

  // Under MPI the other ranks read the same samples (so they take the same
  // decisions) but never write: rank 0 stores every flight.
  if (!is_output_rank()) return;
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) cache_error(path_, std::string("cannot open for writing: ") + std::strerror(errno));
  if (dropped_ && ::ftruncate(fd_, static_cast<off_t>(good_end)) != 0) {
    cache_error(path_, std::string("cannot cut the torn last line: ") + std::strerror(errno));
  }
  if (need_header) write_all_or_throw(fd_, header + "\n", path_);
}

FileBatchCache::~FileBatchCache() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<Eigen::VectorXd> FileBatchCache::lookup(const Eigen::VectorXd& x) const {
  std::lock_guard lock(mutex_);
  const auto it = map_.find(bytes_key(x));
  if (it == map_.end()) return std::nullopt;
  ++hits_;
  return it->second;
}

void FileBatchCache::store(const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
  std::string body;
  for (Eigen::Index i = 0; i < x.size(); ++i) body += (i ? " " : "") + hexfloat(x(i));
  for (Eigen::Index i = 0; i < y.size(); ++i) body += " " + hexfloat(y(i));
  const std::string line = body + " #" + hex64(fnv1a(body.data(), body.size())) + "\n";
  std::lock_guard lock(mutex_);
  if (fd_ >= 0) write_all_or_throw(fd_, line, path_);
  map_[bytes_key(x)] = y;
}

std::string flight_setup_key(const dynamics::FlightScenario& s) {
  std::string k;
  auto add = [&](double v) {
    k += hexfloat(v);
    k += ',';
  };
  const auto& p = s.plant;
  for (double v : {p.uav_mass, p.ixx, p.iyy, p.izz, p.arm, p.gravity}) add(v);
  // The model variants change every flight: a cache filled under one reading must not answer
  // for another. The defaults add nothing, so caches written before the variants stay valid.
  const dynamics::PlantParams spec;
  if (p.swing_angles != spec.swing_angles) k += dynamics::to_string(p.swing_angles) + ',';
  if (p.actuation != spec.actuation) k += dynamics::to_string(p.actuation) + ',';
  const auto& c = s.controller;
  for (const auto* g : {&c.xy, &c.z, &c.roll_pitch, &c.yaw}) {
    for (double v : {g->kp, g->kpv, g->kiv, g->kdv}) add(v);
  }
  add(c.derivative_filter);
  add(c.nominal_payload_mass);
  add(c.enabled ? 1.0 : 0.0);
  if (c.attitude_setpoint != dynamics::ControllerParams{}.attitude_setpoint) {
    k += dynamics::to_string(c.attitude_setpoint) + ',';
  }
  const auto& o = s.options;
  add(o.duration);
  const auto& i = o.integrator;
  for (double v :
       {i.rtol, i.atol, i.initial_step, i.max_step, i.min_step, static_cast<double>(i.max_steps),
        i.pi_beta, i.safety, i.min_factor, i.max_factor}) {
    add(v);
  }
  k += dynamics::to_string(s.mission.kind) + ',';
  for (const auto* v : {&s.mission.start, &s.mission.target, &s.mission.velocity}) {
    for (int j = 0; j < 3; ++j) add((*v)(j));
  }
  add(s.mission.pulse_duration);
  // Only when set, so caches written before the key existed stay valid.
  if (s.mission.scale != 1.0) add(s.mission.scale);
  k += "shaper:";
  // An unshaped scenario adds nothing (the key existing caches were written with).
  if (s.shaper) {
    for (double v : s.shaper->times()) add(v);
  }
  k += ';';
  if (s.shaper) {
    for (double v : s.shaper->amplitudes()) add(v);
  }
  return fnv1a_hex(k);
}

}  // namespace gsashape::app
