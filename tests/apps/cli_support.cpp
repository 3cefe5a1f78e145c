#include "cli_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace gsashape::test {

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

nlohmann::json CliResult::json() const {
  auto j = nlohmann::json::parse(out);  // throws on anything but one JSON value
  if (!j.is_object()) throw std::runtime_error("stdout is JSON but not an object: " + out);
  return j;
}

std::string temp_dir(const std::string& tag) {
  static std::atomic<int> counter{0};
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() /
                       ("gsashape-test-" + tag + "-" + std::to_string(::getpid()) + "-" +
                        std::to_string(counter++));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

void write_text(const std::string& path, const std::string& content) {
  std::ofstream(path) << content;
}

CliResult run_cli(const std::string& args) {
  const char* bin = std::getenv("GSASHAPE_BIN");
  if (bin == nullptr) throw std::runtime_error("GSASHAPE_BIN is not set (run through ctest)");
  const std::string dir = temp_dir("cli");
  const std::string out = dir + "/out", err = dir + "/err";
  const std::string cmd = std::string(bin) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove_all(dir);
  return r;
}

nlohmann::json without_wall_time(nlohmann::json j) {
  j.erase("wall_time_s");
  return j;
}

}  // namespace gsashape::test
