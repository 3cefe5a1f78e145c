// gsashape: uncertainty-aware input shaping. All logic is in apps/cli.cpp and
// the cmd_*.cpp files; main only starts MPI when launched by mpirun and hands over.
#include <exception>
#include <iostream>

#include "apps/cli.hpp"
#include "apps/parallel.hpp"

int main(int argc, char** argv) {
  try {
    gsashape::app::Parallel parallel(&argc, &argv);
    return parallel.finish(gsashape::app::run(argc, argv));
  } catch (const std::exception& e) {  // MPI could not start
    std::cerr << "gsashape: " << e.what() << "\n";
    return 1;
  }
}
