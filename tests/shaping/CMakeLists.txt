gsashape_add_test(NAME test_shaping
  SOURCES
    cascade_test.cpp
    classic_test.cpp
    analysis_test.cpp
    identify_test.cpp
  LIBS gsashape::shaping)
add_subdirectory(design)
