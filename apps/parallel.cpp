#include "apps/parallel.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string_view>
#include <thread>

#ifdef GSASHAPE_WITH_MPI
#include "uq/mpi/executor.hpp"
#endif

namespace gsashape::app {

namespace {
std::atomic<bool> g_output_rank{true};

#ifdef GSASHAPE_WITH_MPI
// When one rank dies, the launcher stops the others with SIGTERM: rank 0 then
// says which samples were in flight where (the cache keeps the finished ones).
extern "C" void on_launcher_stop(int) {
  const std::string_view text = uq::mpi::in_flight_report();
  if (!text.empty()) {
    constexpr std::string_view kPrefix = "gsashape: ";
    ssize_t ignored = write(STDERR_FILENO, kPrefix.data(), kPrefix.size());
    ignored = write(STDERR_FILENO, text.data(), text.size());
    (void)ignored;
  }
  _exit(1);
}
#endif
}  // namespace

bool is_output_rank() { return g_output_rank.load(); }

struct Parallel::State {
#ifdef GSASHAPE_WITH_MPI
  std::optional<uq::mpi::Session> session;
  std::optional<uq::mpi::Executor> executor;
#endif
};

Parallel::Parallel([[maybe_unused]] int* argc, [[maybe_unused]] char*** argv)
    : state_(std::make_unique<State>()) {
#ifdef GSASHAPE_WITH_MPI
  if (!uq::mpi::launched_by_mpi()) return;
  // One rank flies everything itself: the threaded path, without MPI's 0.1 s
  // of start-up and shutdown (docs/parallel.md).
  if (uq::mpi::launched_world_size() == 1) return;
  state_->session.emplace(argc, argv);
  if (state_->session->size() == 1) return;  // one rank: the threaded path, unchanged
  state_->executor.emplace(*state_->session);
  uq::set_default_executor(&*state_->executor);
  if (state_->session->rank() == 0) std::signal(SIGTERM, on_launcher_stop);
  if (state_->session->rank() != 0) {
    g_output_rank.store(false);
    // The same run happens on every rank; only rank 0 speaks.
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) {
      dup2(null, STDOUT_FILENO);
      dup2(null, STDERR_FILENO);
      close(null);
    }
  }
#endif
}

Parallel::~Parallel() {
#ifdef GSASHAPE_WITH_MPI
  uq::set_default_executor(nullptr);
#endif
}

int Parallel::finish(int code) {
#ifdef GSASHAPE_WITH_MPI
  if (code != 0 && state_->session && state_->session->size() > 1) {
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    // The same failure usually happens on every rank (bad input is read by
    // all); rank 0's message is the one a user sees, so the others give it
    // time to abort first.
    if (state_->session->rank() != 0) std::this_thread::sleep_for(std::chrono::seconds(2));
    state_->session->abort(code);
  }
#endif
  return code;
}

}  // namespace gsashape::app
