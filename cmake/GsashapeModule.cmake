# gsashape_set_warnings(target): the project's warning set, kept off exported flags.
function(gsashape_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# Precompiled headers (GSASHAPE_PCH, top-level CMakeLists.txt): the third-party
# and standard headers most translation units parse, compiled once per target.
# Only for targets of two or more sources (one source gains nothing), and only
# third-party and standard headers, never the project's. A source that forgets
# to include one of these still compiles with the PCH: -DGSASHAPE_PCH=OFF is the
# build that catches it (CI builds with the PCH).
set(GSASHAPE_PCH_STD <algorithm> <cmath> <cstddef> <cstdint> <functional> <limits> <map>
    <memory> <optional> <sstream> <stdexcept> <string> <string_view> <vector>)
# gsashape_precompile(target <header>...): the headers as the target's PCH.
function(gsashape_precompile target)
  if(GSASHAPE_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

# gsashape_add_module(NAME <name> [HEADER_DIR <dir>] [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Builds the library gsashape_<name> with alias gsashape::<name> from every .cpp
# in the calling folder (not its subfolders: a subfolder is its own library).
# Public headers sit beside their sources and are included as
# "<dir>/<header>.hpp", where <dir> is the folder's path from the top
# (HEADER_DIR, default <name>: e.g. shaping/design). Installs library and headers.
function(gsashape_add_module)
  cmake_parse_arguments(ARG "" "NAME;HEADER_DIR" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_HEADER_DIR)
    set(ARG_HEADER_DIR ${ARG_NAME})
  endif()
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  file(GLOB headers CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.hpp")
  set(target gsashape_${ARG_NAME})
  if(NOT sources)
    # A module still being written has no sources yet; an empty translation
    # unit keeps the target a normal static library for its dependants.
    set(sources "${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}_empty.cpp")
    file(WRITE "${sources}" "// generated: module ${ARG_NAME} has no sources yet\n")
  endif()
  add_library(${target} STATIC ${sources} ${headers})
  add_library(gsashape::${ARG_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME}
                                             POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/gsashape>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  gsashape_set_warnings(${target})
  # Every module uses Eigen (uq, dynamics, surrogate, and the ones on them).
  list(LENGTH sources source_count)
  if(source_count GREATER 1)
    gsashape_precompile(${target} ${GSASHAPE_PCH_STD} <Eigen/Core>)
  endif()
  install(TARGETS ${target} EXPORT gsashapeTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gsashape/${ARG_HEADER_DIR})
endfunction()

# gsashape_add_test(NAME <name> SOURCES ... LIBS ... [PCH <header>...])
# One Catch2 executable per test folder; test cases are discovered one by one.
# Precompiled: Catch2, the standard headers and PCH (default <Eigen/Core>:
# the libraries' tests).
function(gsashape_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS;PCH" ${ARGN})
  if(NOT ARG_PCH)
    set(ARG_PCH <Eigen/Core>)
  endif()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} gsashape_catch_main)
  gsashape_set_warnings(${ARG_NAME})
  list(LENGTH ARG_SOURCES source_count)
  if(source_count GREATER 1)
    gsashape_precompile(${ARG_NAME} ${GSASHAPE_PCH_STD} <catch2/catch.hpp> ${ARG_PCH})
  endif()
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
  # --warn NoTests: a test whose name the discovery mangled (a ';' or '[' in
  # it) matches nothing, and must then fail rather than pass having run nothing.
  catch_discover_tests(${ARG_NAME} TEST_PREFIX "${ARG_NAME}:" EXTRA_ARGS --warn NoTests
                       PROPERTIES ENVIRONMENT "GSASHAPE_BIN=${CMAKE_BINARY_DIR}/bin/gsashape")
endfunction()
