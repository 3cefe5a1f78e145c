# Installs the project into a scratch prefix and builds a small consumer
# against it with find_package(gsashape): proof that the package config works.
add_test(NAME install:consumer_builds_against_installed_package
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
                 -DBUILD_TYPE=$<CONFIG>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(install:consumer_builds_against_installed_package PROPERTIES TIMEOUT 300)
