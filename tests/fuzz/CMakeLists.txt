# libFuzzer targets, one per parser (docs/reliability.md). Built only by a
# separate clang configuration (scripts/test does it):
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DGSASHAPE_FUZZ=ON
# The main build stays g++. Each target links the few apps sources its parser
# needs, not the program.
set(app ${PROJECT_SOURCE_DIR}/apps)
add_library(gsashape_fuzz_parsers STATIC
  ${app}/cli.cpp ${app}/config.cpp ${app}/config_flight.cpp ${app}/config_uq.cpp
  ${app}/config_surrogate.cpp ${app}/distribution_spec.cpp ${app}/format.cpp ${app}/io.cpp)
# With MPI support (apps/parallel.cpp), the writers ask is_output_rank().
if(EXISTS ${app}/parallel.cpp)
  target_sources(gsashape_fuzz_parsers PRIVATE ${app}/parallel.cpp)
endif()
target_include_directories(gsashape_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gsashape_fuzz_parsers PUBLIC
  gsashape::uq gsashape::dynamics gsashape::surrogate
  CLI11::CLI11 nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus Threads::Threads)
# One unity source, as for gsashape_appcore (apps/CMakeLists.txt): its sources'
# order is the order their config sections register in.
set_target_properties(gsashape_fuzz_parsers PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
gsashape_precompile(gsashape_fuzz_parsers ${GSASHAPE_PCH_STD} <Eigen/Core> <nlohmann/json.hpp>
                    <CLI/CLI.hpp>)

foreach(target fuzz_config_toml fuzz_csv fuzz_shaper_json fuzz_model_json fuzz_distribution)
  add_executable(${target} ${target}.cpp)
  # The static config sections register themselves: link every object.
  target_link_libraries(${target} PRIVATE
    "$<LINK_LIBRARY:WHOLE_ARCHIVE,gsashape_fuzz_parsers>")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/fuzz")
  gsashape_set_warnings(${target})
endforeach()
