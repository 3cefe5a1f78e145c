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
# gsashape_collect_definitions(target out): the compile definitions of the
# target and of everything it links, transitively, as configured so far.
function(gsashape_collect_definitions target out)
  set(seen ${target})
  set(queue ${target})
  set(definitions "")
  while(queue)
    list(POP_FRONT queue t)
    get_target_property(aliased ${t} ALIASED_TARGET)
    if(aliased)
      set(t ${aliased})
    endif()
    set(props INTERFACE_COMPILE_DEFINITIONS INTERFACE_LINK_LIBRARIES)
    if(t STREQUAL target)
      list(APPEND props COMPILE_DEFINITIONS LINK_LIBRARIES)
    endif()
    foreach(prop IN LISTS props)
      get_target_property(values ${t} ${prop})
      if(NOT values)
        continue()
      endif()
      if(prop MATCHES "DEFINITIONS")
        list(APPEND definitions ${values})
      else()
        foreach(lib IN LISTS values)
          string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
          if(TARGET ${lib} AND NOT lib IN_LIST seen)
            list(APPEND seen ${lib})
            list(APPEND queue ${lib})
          endif()
        endforeach()
      endif()
    endforeach()
  endwhile()
  list(REMOVE_DUPLICATES definitions)
  list(SORT definitions)
  set(${out} "${definitions}" PARENT_SCOPE)
endfunction()

# gsashape_precompile(target <header>...): the headers as the target's PCH.
# With GCC, the first target of a given header list and kind (position-
# independent or not) compiles it and later ones reuse that PCH
# (PRECOMPILE_HEADERS_REUSE_FROM): the libraries share one, the libraries'
# tests another. Each PCH took 5-12 s of one core, per target, per build tree.
# GCC checks that a reused PCH fits (same code-generation options, no macro
# of the command line changing it) and -Winvalid-pch names any that does not.
# Clang (the fuzz build) rejects any mismatch outright, so it keeps one per target.
function(gsashape_precompile target)
  if(NOT GSASHAPE_PCH)
    return()
  endif()
  get_target_property(pic ${target} POSITION_INDEPENDENT_CODE)
  if(pic)
    set(pic ON)
  else()
    set(pic OFF)
  endif()
  # Macros reach a target through what it links (Boost's BOOST_ALL_NO_LIB).
  # GCC needs every macro defined when the PCH was compiled to be defined the
  # same way where it is used: a donor's definitions must be a subset of the
  # target's (a macro only the target has is fine unless the headers test it,
  # which GCC also checks).
  gsashape_collect_definitions(${target} definitions)
  string(MD5 key "${pic};${ARGN}")
  get_property(donors GLOBAL PROPERTY gsashape_pch_donors_${key})
  set(donor "")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    foreach(candidate IN LISTS donors)
      get_property(donor_definitions GLOBAL PROPERTY gsashape_pch_definitions_${candidate})
      set(subset TRUE)
      foreach(d IN LISTS donor_definitions)
        if(NOT d IN_LIST definitions)
          set(subset FALSE)
        endif()
      endforeach()
      if(subset)
        set(donor ${candidate})
        break()
      endif()
    endforeach()
  endif()
  if(donor)
    set_target_properties(${target} PROPERTIES PRECOMPILE_HEADERS_REUSE_FROM ${donor})
  else()
    target_precompile_headers(${target} PRIVATE ${ARGN})
    set_property(GLOBAL APPEND PROPERTY gsashape_pch_donors_${key} ${target})
    set_property(GLOBAL PROPERTY gsashape_pch_definitions_${target} "${definitions}")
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
