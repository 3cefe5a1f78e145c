#include "apps/report/plot.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "apps/cli.hpp"
#include "apps/io.hpp"
#include "apps/parallel.hpp"

namespace gsashape::app {
namespace {

// Single-quoted for /bin/sh: safe for any path.
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

std::string first_error_line(const std::string& log_path) {
  std::ifstream in(log_path);
  std::string line, first;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (first.empty()) first = line;
    // gnuplot prints the offending line, then a caret, then the message.
    if (line.find("error") != std::string::npos || line.find("rror:") != std::string::npos) {
      return line;
    }
  }
  return first.empty() ? "no message" : first;
}

}  // namespace

std::string gnuplot_program() {
  const char* env = std::getenv("GSASHAPE_GNUPLOT");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string("gnuplot");
}

void require_gnuplot() {
  const std::string program = gnuplot_program();
  const std::string cmd =
      shell_quote(program) + " -e \"set terminal pngcairo\" > /dev/null 2>&1 < /dev/null";
  if (std::system(cmd.c_str()) != 0) {
    throw ComputationError("gnuplot = \"" + program +
                           "\": not found or without the pngcairo terminal; the report's "
                           "figures need it (Debian: apt-get install gnuplot-nox)");
  }
}

void run_gnuplot(const std::string& dir, const std::string& name, const std::string& script,
                 const std::string& output) {
  if (!is_output_rank()) return;  // under MPI, rank 0 draws the figures
  namespace fs = std::filesystem;
  const fs::path gp_dir = fs::path(dir) / "gnuplot";
  fs::create_directories(gp_dir);
  const std::string script_rel = "gnuplot/" + name + ".gp";
  const std::string log_rel = "gnuplot/" + name + ".log";
  write_file_atomic((fs::path(dir) / script_rel).string(), script);
  const fs::path out_path = fs::path(dir) / output;
  std::error_code ignored;
  fs::remove(out_path, ignored);
  const std::string cmd = "cd " + shell_quote(dir) + " && " + shell_quote(gnuplot_program()) + " " +
                          shell_quote(script_rel) + " > " + shell_quote(log_rel) +
                          " 2>&1 < /dev/null";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  const bool written = fs::exists(out_path, ec) && fs::file_size(out_path, ec) > 0;
  if (rc != 0 || !written) {
    // gnuplot's own words first, as it printed them: they name the line.
    std::ifstream log(fs::path(dir) / log_rel);
    for (std::string line; std::getline(log, line);) std::cerr << "gnuplot: " << line << "\n";
    std::string why = "wrote no " + output;
    if (rc != 0) {
      const std::string first = first_error_line((fs::path(dir) / log_rel).string());
      why = first != "no message"
                ? first
                : (WIFEXITED(rc) ? "exited with status " + std::to_string(WEXITSTATUS(rc))
                                 : std::string("was killed by a signal")) +
                      " and printed nothing";
    }
    throw ComputationError("gnuplot " + script_rel + ": " + why);
  }
  // An empty log is noise in the report directory.
  if (fs::file_size(fs::path(dir) / log_rel, ec) == 0) fs::remove(fs::path(dir) / log_rel, ec);
}

std::string gp_quote(const std::string& text) {
  std::string q = "\"";
  for (char c : text) {
    if (c == '\\' || c == '"') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string gp_preamble(const std::string& output, int width_px, int height_px) {
  std::ostringstream s;
  s << "# Drawn by gsashape report; run from the report directory: gnuplot "
    << "<this file>\n"
    << "set terminal pngcairo enhanced font 'DejaVu Sans,10' size " << width_px << "," << height_px
    << "\n"
    << "set output " << gp_quote(output) << "\n"
    << "set datafile separator ','\n"
    << "set key autotitle columnhead\n"
    << "set grid lc rgb '#dddddd'\n"
    << "set border lc rgb '#444444'\n";
  return s.str();
}

}  // namespace gsashape::app
