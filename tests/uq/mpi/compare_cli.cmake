# cmake -P script: runs `gsashape ARGS --json` plainly and under
# `mpirun -np RANKS`, and fails unless the two JSON documents are identical
# once the wall time (the only field that depends on the run) is removed.
# Variables: BIN, MPIRUN (;-list), RANKS, ARGS (comma-separated), WORK_DIR.
file(MAKE_DIRECTORY "${WORK_DIR}")
string(REPLACE "," ";" ARGS "${ARGS}")
# Exit 1 (a design that did not converge) is a result too; it must match.
function(run_to out_var)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                  WORKING_DIRECTORY "${WORK_DIR}")
  if(NOT (rc EQUAL 0 OR rc EQUAL 1))
    message(FATAL_ERROR "exit ${rc}: ${ARGN}\n${err}")
  endif()
  set(out "exit ${rc}\n${out}")
  string(REGEX REPLACE "\"wall_time_s\": *[-+.0-9eE]+" "\"wall_time_s\": 0" out "${out}")
  set(${out_var} "${out}" PARENT_SCOPE)
endfunction()
run_to(threaded "${BIN}" ${ARGS} --json)
run_to(spread ${MPIRUN} -np ${RANKS} "${BIN}" ${ARGS} --json)
if(threaded STREQUAL "")
  message(FATAL_ERROR "no JSON from ${BIN} ${ARGS}")
endif()
if(NOT threaded STREQUAL spread)
  file(WRITE "${WORK_DIR}/threaded.json" "${threaded}")
  file(WRITE "${WORK_DIR}/mpi.json" "${spread}")
  message(FATAL_ERROR "JSON differs at ${RANKS} ranks: see ${WORK_DIR}/threaded.json and mpi.json")
endif()
