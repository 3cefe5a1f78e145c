gsashape_add_test(NAME test_shaping
  SOURCES
    shaper_test.cpp
    classic_test.cpp
    analysis_test.cpp
    identify_test.cpp
    design_estimator_test.cpp
    design_optimizer_test.cpp
    study_test.cpp
  LIBS gsashape::shaping)
