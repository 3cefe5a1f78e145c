# Command-line tests: they run build/bin/gsashape (path in $GSASHAPE_BIN) and
# check exit codes, messages and JSON shapes. One file per subcommand.
file(GLOB app_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
gsashape_add_test(NAME test_apps SOURCES ${app_tests} cli_support.cpp
                  LIBS nlohmann_json::nlohmann_json PCH <nlohmann/json.hpp>)
target_include_directories(test_apps PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(test_apps gsashape)
target_compile_definitions(test_apps PRIVATE GSASHAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# GCC 12 at -O1 with ASan warns "may be used uninitialized" inside libstdc++'s
# own <regex> (std::function moved in _NFA::_M_insert_*), which report_test.cpp
# uses to read the HTML: a false positive in a system header, sanitizer build only.
if(GSASHAPE_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_apps PRIVATE -Wno-maybe-uninitialized)
endif()
