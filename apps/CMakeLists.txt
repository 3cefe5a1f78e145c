# The gsashape program: main.cpp, the framework (cli, config, io, progress)
# and one cmd_*.cpp per subcommand, each registering itself.
file(GLOB app_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/report/*.cpp")
add_executable(gsashape ${app_sources})
target_include_directories(gsashape PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gsashape PRIVATE
  gsashape::uq gsashape::dynamics gsashape::surrogate gsashape::shaping gsashape::design gsashape::study
  CLI11::CLI11 nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus Threads::Threads)
target_compile_definitions(gsashape PRIVATE GSASHAPE_VERSION="${PROJECT_VERSION}")
if(GSASHAPE_MPI)
  target_link_libraries(gsashape PRIVATE gsashape::mpi)
  target_compile_definitions(gsashape PRIVATE GSASHAPE_WITH_MPI=1)
endif()
gsashape_set_warnings(gsashape)
install(TARGETS gsashape RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
