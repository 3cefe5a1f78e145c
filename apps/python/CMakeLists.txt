# The Python module gsashape (docs/python.md): pybind11 bindings of the
# libraries and of apps' shared code (config, model files, the design run),
# built into build/python/ so that PYTHONPATH=build/python finds it.
file(GLOB python_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
# NO_EXTRAS: no link-time optimisation (minutes of linking on a small machine
# for nothing measurable: the time is in the libraries) and no stripping.
pybind11_add_module(gsashape_python MODULE NO_EXTRAS ${python_sources})
set_target_properties(gsashape_python PROPERTIES
  OUTPUT_NAME gsashape
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/python")
target_link_libraries(gsashape_python PRIVATE gsashape_appcore)
target_compile_definitions(gsashape_python PRIVATE GSASHAPE_VERSION="${PROJECT_VERSION}")
gsashape_set_warnings(gsashape_python)
# pybind11 first: it includes Python.h, which must precede the standard headers.
gsashape_precompile(gsashape_python <pybind11/pybind11.h> <pybind11/numpy.h> <pybind11/stl.h>
                    <pybind11/operators.h>
                    ${GSASHAPE_PCH_APPS})

# Install into the interpreter's package directory under the prefix:
# Python3_SITEARCH relative to the interpreter's own prefix (Debian:
# lib/python3/dist-packages), so `cmake --install --prefix P` puts it in P.
execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import sys; print(sys.prefix)"
                OUTPUT_VARIABLE python_prefix OUTPUT_STRIP_TRAILING_WHITESPACE)
cmake_path(IS_PREFIX python_prefix "${Python3_SITEARCH}" NORMALIZE sitearch_in_prefix)
if(sitearch_in_prefix)
  cmake_path(RELATIVE_PATH Python3_SITEARCH BASE_DIRECTORY "${python_prefix}"
             OUTPUT_VARIABLE python_site_default)
else()
  set(python_site_default "lib/python3/dist-packages")
endif()
set(GSASHAPE_PYTHON_INSTALL_DIR "${python_site_default}" CACHE STRING
    "Where cmake --install puts the gsashape module, relative to the prefix")
install(TARGETS gsashape_python LIBRARY DESTINATION "${GSASHAPE_PYTHON_INSTALL_DIR}"
        COMPONENT python)

# The C++ side of benchmarks/python_bindings.py: the same fit as gsashape.fit,
# timed without Python.
if(GSASHAPE_BUILD_BENCHMARKS)
  add_executable(bench_python_fit benchmark/bench_python_fit.cpp)
  target_link_libraries(bench_python_fit PRIVATE gsashape_appcore)
  gsashape_set_warnings(bench_python_fit)
endif()
