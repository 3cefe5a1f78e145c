# The Python module's tests (pytest), one CTest test per file so that ctest -j
# runs them side by side. They compare the module with build/bin/gsashape.
file(GLOB python_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.py")
execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE pytest_missing
                OUTPUT_QUIET ERROR_QUIET)
if(GSASHAPE_SANITIZE)
  # An ASan-built extension cannot be loaded into a python that is not built
  # with ASan unless libasan is LD_PRELOADed first, and then CPython's own
  # allocations are reported as leaks: the tests would test the setup, not
  # the module. They are registered but disabled, so ctest lists them as
  # "Not Run (Disabled)" instead of hiding them; the Release build runs them.
  set(python_tests_disabled TRUE)
  message(STATUS "Python tests disabled in the sanitizer build: an ASan extension needs "
                 "LD_PRELOAD of libasan into a non-ASan python (they run in the Release build)")
elseif(NOT pytest_missing EQUAL 0)
  message(FATAL_ERROR "The Python tests need pytest for ${Python3_EXECUTABLE} "
                      "(python3-pytest; scripts/setup installs it), or -DGSASHAPE_PYTHON=OFF")
else()
  set(python_tests_disabled FALSE)
endif()
foreach(test_file ${python_tests})
  get_filename_component(name "${test_file}" NAME_WE)
  add_test(NAME python:${name}
           COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${test_file}"
           WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}")
  set_tests_properties(python:${name} PROPERTIES
    DISABLED ${python_tests_disabled}
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GSASHAPE_BIN=${CMAKE_BINARY_DIR}/bin/gsashape;GSASHAPE_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
