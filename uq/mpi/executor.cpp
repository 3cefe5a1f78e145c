#include "uq/mpi/executor.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace gsashape::uq::mpi {

namespace {

constexpr int kTagRequest = 7101;  // worker -> rank 0: results of the last chunk, asks for more
constexpr int kTagAssign = 7102;   // rank 0 -> worker: [begin, end) into the pending list, or stop
// Between polls, rank 0's dispatcher (and a worker waiting for its chunk)
// sleeps this long, the dispatcher more while nobody asks: short against a
// chunk of flights (>= 1 ms each), and it keeps the waiting thread off the
// cores the flights need (OpenMPI's blocking calls spin).
constexpr auto kPollInterval = std::chrono::microseconds(200);
// The dispatcher's longest sleep: a worker that asks waits at most this long,
// a few flights' time, once per chunk (tens of chunks per batch).
constexpr auto kMaxPollInterval = std::chrono::microseconds(2000);

// --- What rank 0 would say if the launcher stops the run (a rank died). ---
// A signal handler may read it, so the text is kept ready in one of two
// buffers: the dispatcher fills the idle one and flips.
std::array<std::array<char, 2048>, 2> g_status{};
std::array<std::size_t, 2> g_status_len{};
std::atomic<int> g_status_live{-1};

void publish_status(const std::string& text) {
  const int next = g_status_live.load() == 0 ? 1 : 0;
  const std::size_t len = std::min(text.size(), g_status[next].size());
  std::memcpy(g_status[next].data(), text.data(), len);
  g_status_len[next] = len;
  g_status_live.store(next);
}

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

// Waits for a request without spinning (see kPollInterval).
void wait_politely(MPI_Request& request) {
  for (;;) {
    int done = 0;
    check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "MPI_Test");
    if (done) return;
    std::this_thread::sleep_for(kPollInterval);
  }
}

// --- Outcomes as bytes: index, width (-1 = failed), values, error text, cached. ---
template <class T>
void put(std::vector<char>& b, const T& v) {
  const auto* p = reinterpret_cast<const char*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}
template <class T>
T get(const std::vector<char>& b, std::size_t& at) {
  if (at + sizeof(T) > b.size()) throw std::runtime_error("MPI: truncated message");
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  at += sizeof(T);
  return v;
}

void pack(std::vector<char>& b, std::uint64_t index, const SampleOutcome& o) {
  put(b, index);
  put(b, static_cast<std::int64_t>(o.error.empty() ? o.outputs.size() : -1));
  if (o.error.empty()) {
    const auto* p = reinterpret_cast<const char*>(o.outputs.data());
    b.insert(b.end(), p, p + sizeof(double) * static_cast<std::size_t>(o.outputs.size()));
  } else {
    put(b, static_cast<std::uint64_t>(o.error.size()));
    b.insert(b.end(), o.error.begin(), o.error.end());
  }
  put(b, static_cast<std::uint8_t>(o.cached ? 1 : 0));
}

std::uint64_t unpack(const std::vector<char>& b, std::size_t& at, SampleOutcome& o) {
  const auto index = get<std::uint64_t>(b, at);
  const auto width = get<std::int64_t>(b, at);
  if (width >= 0) {
    o.outputs.resize(width);
    const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(width);
    if (at + bytes > b.size()) throw std::runtime_error("MPI: truncated message");
    std::memcpy(o.outputs.data(), b.data() + at, bytes);
    at += bytes;
    o.error.clear();
  } else {
    const auto len = get<std::uint64_t>(b, at);
    if (at + len > b.size()) throw std::runtime_error("MPI: truncated message");
    o.error.assign(b.data() + at, len);
    at += len;
    o.outputs.resize(0);
  }
  o.cached = get<std::uint8_t>(b, at) != 0;
  return index;
}

std::vector<char> receive_bytes(int source, int tag, int* from) {
  MPI_Status status;
  check(MPI_Probe(source, tag, MPI_COMM_WORLD, &status), "MPI_Probe");
  int count = 0;
  check(MPI_Get_count(&status, MPI_BYTE, &count), "MPI_Get_count");
  std::vector<char> b(static_cast<std::size_t>(count));
  check(MPI_Recv(b.data(), count, MPI_BYTE, status.MPI_SOURCE, tag, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE),
        "MPI_Recv");
  if (from != nullptr) *from = status.MPI_SOURCE;
  return b;
}

void name_rank(SampleOutcome& o, int rank) {
  if (!o.error.empty()) o.error += " [MPI rank " + std::to_string(rank) + "]";
}

}  // namespace

std::string_view in_flight_report() {
  const int live = g_status_live.load();
  if (live < 0) return {};
  return {g_status[static_cast<std::size_t>(live)].data(),
          g_status_len[static_cast<std::size_t>(live)]};
}

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE",
                        "MPI_LOCALNRANKS", "MV2_COMM_WORLD_SIZE"}) {
    if (std::getenv(v) != nullptr) return true;
  }
  return false;
}

int launched_world_size() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "MV2_COMM_WORLD_SIZE"}) {
    const char* text = std::getenv(v);
    if (text == nullptr) continue;
    char* end = nullptr;
    const long size = std::strtol(text, &end, 10);
    if (end != text && *end == '\0' && size > 0 && size <= std::numeric_limits<int>::max()) {
      return static_cast<int>(size);
    }
  }
  return 0;
}

Session::Session(int* argc, char*** argv) {
  // Open MPI's default selection of the point-to-point layer probes UCX and
  // the MTLs (OFI, PSM2) first: 0.2 s of every start-up on a machine without
  // such fabrics (docs/parallel.md), for messages of a few bytes per flight,
  // which ob1 over shared memory or TCP carries as well. A pml the user or the
  // site set (mpirun --mca pml ucx, OMPI_MCA_pml) is kept: setenv does not
  // overwrite. Other MPI libraries ignore the variable.
  if (std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr) setenv("OMPI_MCA_pml", "ob1", 0);
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_FUNNELED) {
    throw std::runtime_error("MPI: the library does not support MPI_THREAD_FUNNELED");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Session::~Session() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

void Session::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);  // MPI_Abort does not return; this keeps [[noreturn]] honest
}

std::size_t next_chunk(std::size_t remaining, int ranks, std::size_t min_chunk,
                       std::size_t max_chunk) {
  const std::size_t share = remaining / (2 * static_cast<std::size_t>(std::max(ranks, 1)));
  return std::min(remaining, std::clamp(share, std::max<std::size_t>(min_chunk, 1), max_chunk));
}

namespace {

// What to say if the launcher stops the run now: which rank held which
// samples, and how many had finished (and are cached, with a cache).
std::string stop_text(const std::vector<std::pair<std::size_t, std::size_t>>& held,
                      const std::vector<std::size_t>& pending, std::size_t done, std::size_t n,
                      bool cached) {
  std::string text = "the MPI launcher stopped the run (a rank died or was killed);";
  for (std::size_t r = 0; r < held.size(); ++r) {
    const auto& h = held[r];
    if (h.second > h.first) {
      text.append(" rank ").append(std::to_string(r)).append(" was flying samples ");
      text.append(std::to_string(pending[h.first])).append("..");
      text.append(std::to_string(pending[h.second - 1])).append(";");
    }
  }
  text.append(" ").append(std::to_string(done)).append(" of ").append(std::to_string(n));
  text.append(" samples had finished");
  text.append(cached ? " and are in the cache\n" : "\n");
  return text;
}

// A rank other than 0: asks rank 0 for chunks of `pending` (sending the last
// chunk's outcomes with each request) and flies them, until it gets none.
void serve_as_worker(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                     const std::vector<std::size_t>& pending, unsigned threads) {
  std::vector<char> reply;  // the results of the last chunk
  for (;;) {
    MPI_Request r;
    check(MPI_Isend(reply.data(), static_cast<int>(reply.size()), MPI_BYTE, 0, kTagRequest,
                    MPI_COMM_WORLD, &r),
          "MPI_Isend");
    wait_politely(r);
    std::array<std::uint64_t, 2> assign{};
    check(MPI_Irecv(assign.data(), 2, MPI_UINT64_T, 0, kTagAssign, MPI_COMM_WORLD, &r),
          "MPI_Irecv");
    wait_politely(r);
    if (assign[0] >= assign[1]) break;
    std::vector<std::size_t> idx(pending.begin() + static_cast<std::ptrdiff_t>(assign[0]),
                                 pending.begin() + static_cast<std::ptrdiff_t>(assign[1]));
    auto out = run_samples(model, inputs, idx, threads, nullptr, nullptr);
    reply.clear();
    for (std::size_t k = 0; k < idx.size(); ++k) pack(reply, idx[k], out[k]);
  }
}

// Everyone leaves with every outcome, the cached ones included (only rank 0
// read the cache): rank 0's `results` go to every rank.
void broadcast_outcomes(int rank, std::vector<SampleOutcome>& results) {
  std::vector<char> all;
  if (rank == 0) {
    for (std::size_t i = 0; i < results.size(); ++i) pack(all, i, results[i]);
  }
  std::uint64_t size = all.size();
  MPI_Request r;
  check(MPI_Ibcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD, &r), "MPI_Ibcast");
  wait_politely(r);
  if (rank != 0) all.resize(size);
  // Counts are int in MPI: send in pieces below 1 GiB.
  constexpr std::uint64_t kPiece = std::uint64_t{1} << 30;
  for (std::uint64_t at = 0; at < size; at += kPiece) {
    const auto len = static_cast<int>(std::min(kPiece, size - at));
    check(MPI_Ibcast(all.data() + at, len, MPI_BYTE, 0, MPI_COMM_WORLD, &r), "MPI_Ibcast");
    wait_politely(r);
  }
  if (rank != 0) {
    std::size_t at = 0;
    while (at < all.size()) {
      SampleOutcome o;
      const auto i = unpack(all, at, o);
      results[i] = std::move(o);
    }
  }
}

}  // namespace

Executor::Executor(const Session& session, unsigned threads)
    : session_(session), threads_(threads) {}

std::vector<SampleOutcome> Executor::execute(const Model& model,
                                             const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                             const BatchOptions& options) {
  const auto n = static_cast<std::size_t>(inputs.rows());
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::invalid_argument("inputs: at most " +
                                std::to_string(std::numeric_limits<int>::max()) +
                                " samples in one MPI batch, got " + std::to_string(n));
  }
  const unsigned threads = options.threads != 0 ? options.threads : threads_;
  const int rank = session_.rank();
  const int ranks = session_.size();
  if (ranks == 1) {
    std::vector<std::size_t> all(n);
    for (std::size_t i = 0; i < n; ++i) all[i] = i;
    return run_samples(model, inputs, all, threads, options.cache, options.progress);
  }
  const unsigned local_threads = threads != 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  // Chunks of at least a few flights per thread, so a chunk's thread start-up
  // and its message are small against the flights in it.
  const std::size_t min_chunk = 2 * static_cast<std::size_t>(local_threads);
  constexpr std::size_t kMaxChunk = 512;

  std::vector<SampleOutcome> results(n);
  // Which samples still need a flight: rank 0 asks the cache, then everyone
  // learns the answer (one byte per sample).
  std::vector<char> pending_mask(n, 1);
  std::size_t done = 0;
  std::mutex mutex;  // guards results, done, progress and the cache's store on rank 0
  auto report = [&](std::size_t count) {
    done += count;
    if (options.progress) options.progress(done, n);
  };
  if (rank == 0 && options.cache != nullptr) {
    Eigen::VectorXd x(inputs.cols());
    for (std::size_t i = 0; i < n; ++i) {
      x = inputs.row(static_cast<Eigen::Index>(i)).transpose();
      if (auto hit = options.cache->lookup(x)) {
        results[i].outputs = std::move(*hit);
        results[i].cached = true;
        pending_mask[i] = 0;
      }
    }
  }
  {
    MPI_Request r;
    check(MPI_Ibcast(pending_mask.data(), static_cast<int>(n), MPI_BYTE, 0, MPI_COMM_WORLD, &r),
          "MPI_Ibcast");
    wait_politely(r);
  }
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < n; ++i) {
    if (pending_mask[i]) pending.push_back(i);
  }

  if (rank == 0) {
    if (n > pending.size()) report(n - pending.size());
    std::size_t next = 0;  // into `pending`, under `mutex`
    std::vector<std::pair<std::size_t, std::size_t>> held(static_cast<std::size_t>(ranks), {0, 0});
    auto take = [&](int who) -> std::pair<std::size_t, std::size_t> {
      std::lock_guard lock(mutex);
      const std::size_t len = next_chunk(pending.size() - next, ranks, min_chunk, kMaxChunk);
      const std::pair<std::size_t, std::size_t> c{next, next + len};
      next += len;
      held[static_cast<std::size_t>(who)] = c;
      publish_status(stop_text(held, pending, done, n, options.cache != nullptr));
      return c;
    };
    auto accept = [&](std::uint64_t i, SampleOutcome&& o, int who) {
      name_rank(o, who);
      if (o.error.empty() && options.cache != nullptr) {
        options.cache->store(inputs.row(static_cast<Eigen::Index>(i)).transpose(), o.outputs);
      }
      results[i] = std::move(o);
    };

    // Rank 0 flies too, on a thread of its own, while this thread serves the others.
    std::exception_ptr local_error;
    std::atomic<bool> stop{false};
    std::thread local([&] {
      try {
        while (!stop.load()) {
          const auto c = take(0);
          if (c.first == c.second) return;
          std::vector<std::size_t> idx(pending.begin() + static_cast<std::ptrdiff_t>(c.first),
                                       pending.begin() + static_cast<std::ptrdiff_t>(c.second));
          auto out = run_samples(model, inputs, idx, threads, nullptr, nullptr);
          std::lock_guard lock(mutex);
          for (std::size_t k = 0; k < idx.size(); ++k) accept(idx[k], std::move(out[k]), 0);
          report(idx.size());
        }
      } catch (...) {
        local_error = std::current_exception();
      }
    });
    int working = ranks - 1;
    // The dispatcher shares the cores with the flights: every wake-up preempts
    // one (3 threads on 2 cores at 2 ranks x 1 thread), so its sleep grows while
    // nobody asks and is short again after a request.
    auto pause = kPollInterval;
    try {
    while (working > 0) {
      int flag = 0;
      MPI_Status status;
      check(MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &status), "MPI_Iprobe");
      if (!flag) {
        std::this_thread::sleep_for(pause);
        pause = std::min(pause * 3 / 2, kMaxPollInterval);
        continue;
      }
      pause = kPollInterval;
      int who = 0;
      const std::vector<char> msg = receive_bytes(status.MPI_SOURCE, kTagRequest, &who);
      std::size_t at = 0, count = 0;
      {
        std::lock_guard lock(mutex);
        while (at < msg.size()) {
          SampleOutcome o;
          const auto i = unpack(msg, at, o);
          if (i >= n) throw std::runtime_error("MPI: sample index out of range");
          accept(i, std::move(o), who);
          ++count;
        }
        if (count > 0) report(count);
      }
      const auto c = take(who);
      std::array<std::uint64_t, 2> assign{c.first, c.second};
      check(MPI_Send(assign.data(), 2, MPI_UINT64_T, who, kTagAssign, MPI_COMM_WORLD), "MPI_Send");
      if (c.first == c.second) --working;
    }
    } catch (...) {
      // The cache failed or a message was bad: stop the local flights before
      // the error leaves (the caller ends the run; the others cannot go on).
      stop.store(true);
      local.join();
      throw;
    }
    local.join();
    g_status_live.store(-1);
    if (local_error) std::rethrow_exception(local_error);
  } else {
    serve_as_worker(model, inputs, pending, threads);
  }
  broadcast_outcomes(rank, results);
  return results;
}

}  // namespace gsashape::uq::mpi
