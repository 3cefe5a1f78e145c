gsashape_add_test(NAME test_uq
  SOURCES distribution_test.cpp design_test.cpp batch_test.cpp statistics_test.cpp
          sensitivity_test.cpp distribution_text_test.cpp format_test.cpp
  LIBS gsashape::uq)
if(GSASHAPE_MPI)
  add_subdirectory(mpi)
endif()
