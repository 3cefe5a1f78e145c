#pragma once
// Flights spread over MPI ranks. The program runs as the same process on every
// rank (SPMD): the serial parts (sampling, fits, the optimiser's steps) are
// replicated, each bit-identical since they depend only on the inputs, and
// every batch of samples is shared out by rank 0 in chunks on request
// (dynamic load balancing: flights differ in cost by 2-3x), each rank running
// its chunks on its own threads. Every outcome is then broadcast, so all ranks
// leave execute() with the same results and go on identically. Rank 0 alone
// consults and fills the cache and reports progress.
#include <cstddef>
#include <string_view>
#include <vector>

#include "uq/batch.hpp"

namespace gsashape::uq::mpi {

/// True when a launcher (mpirun/mpiexec, Slurm's srun with PMI/PMIx) started
/// this process, judged by the environment it sets. Without one, gsashape never
/// initialises MPI and behaves exactly as a plain threaded program.
bool launched_by_mpi();

/// The number of ranks the launcher announced (Open MPI, PMI-1/2, MVAPICH), or
/// 0 when it did not say (PMIx alone does not). A world of 1 needs no MPI at all.
int launched_world_size();

/// MPI for the lifetime of the object (MPI_THREAD_FUNNELED: only the thread
/// that made the session calls MPI). One per process.
class Session {
 public:
  /// Under Open MPI, selects the ob1 point-to-point layer unless OMPI_MCA_pml
  /// is already set (it starts 0.2 s faster than the default probe of UCX).
  /// @throws std::runtime_error if MPI cannot be initialised.
  Session(int* argc, char*** argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Ends every rank with `code` (MPI_Abort). For errors on rank 0 while the
  /// others may be waiting for it.
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0;
  int size_ = 1;
};

/// The executor that shares each batch out over the session's ranks.
class Executor : public BatchExecutor {
 public:
  /// `threads` per rank (0 = all cores of the rank's node).
  explicit Executor(const Session& session, unsigned threads = 0);
  /// Collective: every rank must call it with the same model and inputs.
  /// A failed sample's message names the rank that flew it.
  /// @throws whatever the cache throws (rank 0).
  std::vector<SampleOutcome> execute(const Model& model,
                                     const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                     const BatchOptions& options) override;

 private:
  const Session& session_;
  unsigned threads_;
};

/// On rank 0, while a batch runs over several ranks: one line saying which
/// rank is flying which samples and how many have finished, for the message
/// printed if the launcher stops the run (a rank died). Empty otherwise.
/// Async-signal-safe (no allocation, no lock), so a SIGTERM handler may write it.
std::string_view in_flight_report();

/// Chunk size for the next assignment (guided self-scheduling): a share of
/// what remains, so chunks shrink towards the end and the ranks finish
/// together, never below `min_chunk` nor above `max_chunk`.
std::size_t next_chunk(std::size_t remaining, int ranks, std::size_t min_chunk,
                       std::size_t max_chunk);

}  // namespace gsashape::uq::mpi
