gsashape_add_test(NAME test_design
  SOURCES
    estimator_test.cpp
    optimizer_test.cpp
    superposition_test.cpp
    trust_region_test.cpp
    flight_model_test.cpp
    report_data_test.cpp
    pipeline_test.cpp
    problem_text_test.cpp
    peak_model_test.cpp
  LIBS gsashape::design)
