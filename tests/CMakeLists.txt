find_package(Catch2 2 REQUIRED)
include(Catch)

# One shared Catch2 main: compiling it once saves ~20 s per test executable.
add_library(gsashape_catch_main STATIC catch_main.cpp)
target_link_libraries(gsashape_catch_main PUBLIC Catch2::Catch2)
target_include_directories(gsashape_catch_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Under the sanitizers the main is Catch2's runner alone (no project code, which
# the test sources and libraries carry, instrumented): left uninstrumented it
# compiles in a fraction of the time (measured: 129 s of one core, the slowest
# source of the sanitizer build, on a loaded machine).
if(GSASHAPE_SANITIZE)
  target_compile_options(gsashape_catch_main PRIVATE -fno-sanitize=all)
endif()

foreach(module uq dynamics surrogate shaping apps install architecture)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
