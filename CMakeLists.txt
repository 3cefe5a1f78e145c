cmake_minimum_required(VERSION 3.25)
project(gsashape VERSION 0.1.0 DESCRIPTION "Uncertainty-aware input shaping with polynomial chaos"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GSASHAPE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GSASHAPE_BUILD_TESTS "Build the Catch2 test suite" ON)
option(GSASHAPE_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(GSASHAPE_BUILD_APPS "Build the gsashape command-line program" ON)
option(GSASHAPE_PCH "Precompiled headers (Eigen, CLI11, nlohmann/json, Catch2, the standard library) for the multi-source targets: a faster build" ON)
option(GSASHAPE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; a separate build)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(GsashapeModule)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")

# Warnings and sanitizers are applied per target by gsashape_set_warnings() so
# that they never leak into consumers through the exported targets.
if(GSASHAPE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GSASHAPE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # Everything the targets link is instrumented for coverage and checked by
  # ASan+UBSan; only the targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GSASHAPE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # Executables linked non-PIE here (Debian's GCC links PIE by default): the
  # sanitizers' metadata (ASan's global descriptors, UBSan's check sites) made
  # 1.8 million run-time relocations in the program, applied at every process
  # start, which was 0.12 of the 0.28 s each sanitized gsashape start took;
  # the command-line tests start it thousands of times. The checks are the
  # same; the Release build keeps the default (PIE).
  add_link_options($<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:-no-pie>)
endif()

# --- Dependencies: all from Debian packages (scripts/setup installs them). ---
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)               # header-only parts: Math, Odeint, Random
find_package(SuiteSparse REQUIRED COMPONENTS SPQR CHOLMOD)
find_package(NLopt REQUIRED)
find_package(GLPK REQUIRED)                     # the design's minimax linear programmes
find_package(Threads REQUIRED)
# MPI (OpenMPI from Debian) spreads flights over ranks; optional, ON when found.
find_package(MPI COMPONENTS CXX QUIET)
option(GSASHAPE_MPI "Build the MPI executor (flights over ranks under mpirun)" ${MPI_CXX_FOUND})
if(GSASHAPE_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "GSASHAPE_MPI is ON but no MPI was found (scripts/setup installs OpenMPI)")
endif()
if(GSASHAPE_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(tomlplusplus 3 REQUIRED)
endif()

# --- The Python module (apps/python/, docs/python.md): ON by default when
# pybind11 and a Python 3 that imports NumPy are found; it shares apps' config
# and JSON code, so it needs the apps. The first python3 on PATH may be a
# private one without NumPy (pyenv), so unless Python3_EXECUTABLE is given the
# system interpreter is tried after it.
set(gsashape_python_default OFF)
if(GSASHAPE_BUILD_APPS)
  if(NOT Python3_EXECUTABLE)
    find_program(gsashape_path_python python3)
    foreach(candidate IN ITEMS "${gsashape_path_python}" /usr/bin/python3)
      if(candidate AND EXISTS "${candidate}")
        execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE numpy_missing
                        OUTPUT_QUIET ERROR_QUIET)
        if(numpy_missing EQUAL 0)
          set(Python3_EXECUTABLE "${candidate}" CACHE FILEPATH "Python 3 of the gsashape module")
          break()
        endif()
      endif()
    endforeach()
  endif()
  if(Python3_EXECUTABLE)
    find_package(Python3 COMPONENTS Interpreter Development.Module)
    find_package(pybind11 CONFIG QUIET)
    if(Python3_FOUND AND pybind11_FOUND)
      set(gsashape_python_default ON)
    endif()
  endif()
endif()
option(GSASHAPE_PYTHON "Build the gsashape Python module (pybind11)" ${gsashape_python_default})
if(GSASHAPE_PYTHON AND NOT (GSASHAPE_BUILD_APPS AND Python3_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "GSASHAPE_PYTHON needs GSASHAPE_BUILD_APPS, pybind11 (pybind11-dev) and a "
                      "Python 3 with NumPy (python3-dev, python3-numpy): scripts/setup installs them")
endif()

# --- Modules. Dependency rule (docs/architecture.md): uq <- surrogate;
# dynamics stands alone; shaping may use dynamics, uq and surrogate. ---
add_subdirectory(uq)
add_subdirectory(dynamics)
add_subdirectory(surrogate)
add_subdirectory(shaping)
if(GSASHAPE_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(GSASHAPE_PYTHON)
  add_subdirectory(apps/python)
endif()
if(GSASHAPE_BUILD_BENCHMARKS AND GSASHAPE_BUILD_APPS)
  add_subdirectory(benchmarks)
endif()
if(GSASHAPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(GSASHAPE_PYTHON)
    add_subdirectory(tests/python)
  endif()
endif()
if(GSASHAPE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# --- Install: libraries, headers and a CMake package config. ---
include(CMakePackageConfigHelpers)
install(EXPORT gsashapeTargets NAMESPACE gsashape:: FILE gsashapeTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gsashape)
configure_package_config_file(cmake/gsashapeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/gsashapeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gsashape)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gsashapeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gsashapeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/gsashapeConfigVersion.cmake
              cmake/FindSuiteSparse.cmake
              cmake/FindGLPK.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gsashape)
