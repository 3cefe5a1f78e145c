# cmake -P script: fails if a module includes a header of a module it may not
# depend on (docs/architecture.md), or if a library reads files or flags.
cmake_minimum_required(VERSION 3.25)
# A module is a folder; uq/mpi, shaping/design and surrogate/study are
# libraries of their own inside the module they extend.
set(modules uq uq/mpi dynamics surrogate surrogate/study shaping shaping/design)
set(allowed_uq "uq")
# The MPI executor extends the batch evaluator and nothing else.
set(allowed_uq/mpi "uq/mpi;uq")
set(allowed_dynamics "dynamics")
set(allowed_surrogate "surrogate;uq")
set(allowed_surrogate/study "surrogate/study;surrogate;uq")
# Shaper theory needs the flight alone: no statistics, no surrogates.
set(allowed_shaping "shaping;dynamics")
set(allowed_shaping/design "shaping/design;shaping;dynamics;uq;surrogate")
set(failures "")
foreach(module IN LISTS modules)
  file(GLOB files "${SOURCE_DIR}/${module}/*.hpp" "${SOURCE_DIR}/${module}/*.cpp")
  foreach(f IN LISTS files)
    file(STRINGS "${f}" includes REGEX "^#include \"[a-z]+/")
    foreach(line IN LISTS includes)
      # File names may carry digits (dynamics/vern98.hpp).
      string(REGEX REPLACE "^#include \"([a-z_/]+)/[a-z0-9_]+\\.hpp\".*" "\\1" used "${line}")
      if(NOT used IN_LIST allowed_${module})
        list(APPEND failures "${f}: ${line} (${module} may use: ${allowed_${module}})")
      endif()
    endforeach()
    # Only apps/ touches files, flags and the terminal.
    file(STRINGS "${f}" io REGEX "#include <(fstream|iostream|CLI/|toml\\+\\+/|nlohmann/)")
    foreach(line IN LISTS io)
      list(APPEND failures "${f}: ${line} (I/O belongs in apps/)")
    endforeach()
  endforeach()
endforeach()
if(failures)
  string(REPLACE ";" "\n" text "${failures}")
  message(FATAL_ERROR "module dependency rule broken:\n${text}")
endif()
