gsashape_add_module(NAME uq PUBLIC_DEPS Eigen3::Eigen Boost::boost Threads::Threads)
if(GSASHAPE_MPI)
  add_subdirectory(mpi)
endif()
