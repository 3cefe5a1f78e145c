# The MPI executor's tests run under mpirun at 1, 2 and 3 ranks (3 oversubscribes
# a 2-core machine, which is the point: chunks then finish out of order).
add_executable(test_uq_mpi executor_test.cpp)
target_link_libraries(test_uq_mpi PRIVATE gsashape::mpi gsashape_catch_main)
gsashape_set_warnings(test_uq_mpi)
set_target_properties(test_uq_mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
# CI runs as root, which OpenMPI refuses unless told; --oversubscribe allows more
# ranks than cores.
set(GSASHAPE_MPIRUN ${MPIEXEC_EXECUTABLE} --oversubscribe --allow-run-as-root
    CACHE INTERNAL "mpirun as the tests call it")
foreach(ranks 1 2 3)
  add_test(NAME mpi:executor_ranks_${ranks}
           COMMAND ${GSASHAPE_MPIRUN} -np ${ranks} $<TARGET_FILE:test_uq_mpi>)
  set_tests_properties(mpi:executor_ranks_${ranks} PROPERTIES TIMEOUT 300 PROCESSORS ${ranks})
endforeach()

# The command line under mpirun: bit-identical JSON against the threaded run.
# name|arguments, comma-separated.
set(mpi_cli_cases
  "mc|mc,--samples,100,--seed,5,--threads,1"
  "mc_streamed|mc,--samples,100,--chunk-samples,30,--seed,5,--threads,1"
  "pce|pce,--degree,3,--threads,1"
  "design|design,--nodes,3,--max-evaluations,30,--horizon,4,--impulses,3,--no-comparison,--modes,0.5615:0.0318"
  "study|study,--quick")
foreach(ranks 1 2 3)
  foreach(case IN LISTS mpi_cli_cases)
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 1 args)
    add_test(NAME mpi:${name}_json_identical_at_${ranks}_ranks
             COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:gsashape>
                     "-DMPIRUN=${GSASHAPE_MPIRUN}" -DRANKS=${ranks} "-DARGS=${args}"
                     -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli-${name}-${ranks}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_cli.cmake)
    set_tests_properties(mpi:${name}_json_identical_at_${ranks}_ranks
                         PROPERTIES TIMEOUT 600 PROCESSORS ${ranks})
    # Under the sanitizers (scripts/test: ctest -LE sanitizer-duplicate) the
    # command line runs at 2 ranks only: the MPI paths at 1 and 3 ranks are the
    # executor's (mpi:executor_ranks_1..3, which stay), and the commands' own
    # code is the same at every rank count. The Release build runs all three.
    if(NOT ranks EQUAL 2)
      set_tests_properties(mpi:${name}_json_identical_at_${ranks}_ranks
                           PROPERTIES LABELS sanitizer-duplicate)
    endif()
  endforeach()
endforeach()
add_test(NAME mpi:killed_rank_fails_and_keeps_the_cache
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_rank.sh $<TARGET_FILE:gsashape>
                 ${CMAKE_CURRENT_BINARY_DIR}/kill-rank ${GSASHAPE_MPIRUN})
set_tests_properties(mpi:killed_rank_fails_and_keeps_the_cache PROPERTIES TIMEOUT 300 PROCESSORS 2)
# Under the sanitizers, 200 samples (800 flights) instead of 500 (2,000): the
# kill still comes after 200 cached flights, mid-run, and the threaded rerun
# of the rest at one thread was most of the test's time (207 s under ASan on a
# loaded machine).
if(GSASHAPE_SANITIZE)
  set_property(TEST mpi:killed_rank_fails_and_keeps_the_cache APPEND PROPERTY ENVIRONMENT
               "KILL_RANK_SAMPLES=200")
endif()

add_test(NAME mpi:bad_input_exits_2_with_one_message
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh $<TARGET_FILE:gsashape> ${GSASHAPE_MPIRUN})
set_tests_properties(mpi:bad_input_exits_2_with_one_message PROPERTIES TIMEOUT 120 PROCESSORS 2)

# Under ASan: OpenMPI's plugins (dlopened and closed again by OpenMPI, hwloc and
# PMIx) keep allocations until exit that LeakSanitizer cannot attribute to any
# module, so no suppression can name them. These tests therefore run with leak
# detection off; ASan's memory-error checks and UBSan stay on, and the leak
# checks of everything else (including uq::run_samples, which the executor
# calls) run in the other suites.
get_property(mpi_tests DIRECTORY PROPERTY TESTS)
set_property(TEST ${mpi_tests} APPEND PROPERTY ENVIRONMENT
             "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
