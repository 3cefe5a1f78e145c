find_package(Catch2 2 REQUIRED)
include(Catch)

# One shared Catch2 main: compiling it once saves ~20 s per test executable.
add_library(gsashape_catch_main STATIC catch_main.cpp)
target_link_libraries(gsashape_catch_main PUBLIC Catch2::Catch2)
target_include_directories(gsashape_catch_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

foreach(module uq dynamics surrogate shaping apps install architecture)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
