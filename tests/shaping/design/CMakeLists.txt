gsashape_add_test(NAME test_design
  SOURCES
    estimator_test.cpp
    optimizer_test.cpp
    report_data_test.cpp
  LIBS gsashape::design)
