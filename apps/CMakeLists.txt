# The gsashape program: main.cpp, the framework (cli, config, io, progress)
# and one cmd_*.cpp per subcommand, each registering itself.
file(GLOB app_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/report/*.cpp")

# The framework and the shared config, file and JSON code (everything but main,
# the commands and the HTML report) as one object library: the program and the
# Python module (apps/python/) link the same objects, so a model file, a config
# or a design result means the same in both. The commands register themselves
# through static initialisers and stay in the program; the config sections
# register in these objects, so both see every section.
set(app_core_sources ${app_sources})
list(FILTER app_core_sources EXCLUDE REGEX "/(main|cmd_[^/]*)\\.cpp$")
list(FILTER app_core_sources EXCLUDE REGEX "/report/")
set(app_program_sources ${app_sources})
list(REMOVE_ITEM app_program_sources ${app_core_sources})

add_library(gsashape_appcore OBJECT ${app_core_sources})
target_include_directories(gsashape_appcore PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gsashape_appcore PUBLIC
  gsashape::uq gsashape::dynamics gsashape::surrogate gsashape::shaping gsashape::design gsashape::study
  CLI11::CLI11 nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus Threads::Threads)
target_compile_definitions(gsashape_appcore PRIVATE GSASHAPE_VERSION="${PROJECT_VERSION}")
# The Python module is a shared object.
set_target_properties(gsashape_appcore PROPERTIES POSITION_INDEPENDENT_CODE ON)
gsashape_set_warnings(gsashape_appcore)
# CLI11 and nlohmann/json are most of each apps source's compile time (parsed,
# and much of them instantiated, in every one): precompiled once per target.
set(GSASHAPE_PCH_APPS ${GSASHAPE_PCH_STD} <Eigen/Core> <nlohmann/json.hpp> <CLI/CLI.hpp>
    CACHE INTERNAL "apps' precompiled headers")
gsashape_precompile(gsashape_appcore ${GSASHAPE_PCH_APPS})
# With the MPI executor (GSASHAPE_MPI, gsashape::mpi), apps' writers ask
# is_output_rank() in these shared objects: MPI belongs on them, not on the
# program alone, or the program would silently lose it. The module links it
# too, and without a launcher it stays the single output rank.
if(GSASHAPE_MPI)
  target_link_libraries(gsashape_appcore PUBLIC gsashape::mpi)
  target_compile_definitions(gsashape_appcore PUBLIC GSASHAPE_WITH_MPI=1)
endif()

add_executable(gsashape ${app_program_sources})
target_link_libraries(gsashape PRIVATE gsashape_appcore)
target_compile_definitions(gsashape PRIVATE GSASHAPE_VERSION="${PROJECT_VERSION}")
gsashape_set_warnings(gsashape)
gsashape_precompile(gsashape ${GSASHAPE_PCH_APPS})
install(TARGETS gsashape RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Unity builds: every apps source paid 5-10 s of one core before its own code
# (CLI11's namespace-scope validators, built in each translation unit, and the
# JSON code each one instantiates again, PCH or not); one unity source per
# target pays it once. One, not batches: the commands and the config sections
# register in static initialisers, and one source runs them in the order of its
# sources, as the link order of separate objects did (CMake links batches last
# first), so `--help` and the config's section order stay as they were. Each
# command file keeps its own namespace for this (apps/cli.hpp).
set_target_properties(gsashape_appcore gsashape PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
