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
endif()

# --- Dependencies: all from Debian packages (scripts/setup installs them). ---
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)               # header-only parts: Math, Odeint, Random
find_package(SuiteSparse REQUIRED COMPONENTS SPQR CHOLMOD)
find_package(NLopt REQUIRED)
find_package(Threads REQUIRED)
if(GSASHAPE_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(tomlplusplus 3 REQUIRED)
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
if(GSASHAPE_BUILD_BENCHMARKS AND GSASHAPE_BUILD_APPS)
  add_subdirectory(benchmarks)
endif()
if(GSASHAPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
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
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gsashape)
