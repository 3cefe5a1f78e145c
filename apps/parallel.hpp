#pragma once
// MPI, when a launcher started the program: every rank runs the same command
// (the serial parts replicated, bit-identical), flights are shared out by the
// batch executor of uq/mpi, and rank 0 alone writes: stdout, stderr, files,
// caches and figures. Without a launcher (or without GSASHAPE_MPI) nothing
// here does anything.
#include <memory>

namespace gsashape::app {

/// True on the process that writes outputs: rank 0 under MPI, or the only process.
/// Every writer in apps/ asks this first, so the other ranks never touch a file.
bool is_output_rank();

/// The MPI session of the program, if a launcher started it.
class Parallel {
 public:
  /// Initialises MPI when launched by mpirun/srun and installs the MPI batch
  /// executor; on ranks other than 0, stdout and stderr go to /dev/null.
  /// @throws std::runtime_error if MPI cannot start.
  Parallel(int* argc, char*** argv);
  ~Parallel();
  Parallel(const Parallel&) = delete;
  Parallel& operator=(const Parallel&) = delete;

  /// The exit code to return from main. With more than one rank, a failure
  /// ends every rank (MPI_Abort with `code`): the others may be waiting for
  /// this one in a batch, and must not hang.
  int finish(int code);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace gsashape::app
