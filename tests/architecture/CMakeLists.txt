# The dependency rules of docs/architecture.md, checked on the sources.
add_test(NAME architecture:module_dependencies
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_dependencies.cmake)
