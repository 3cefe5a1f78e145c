gsashape_add_test(NAME test_surrogate
  SOURCES polynomials_test.cpp index_set_test.cpp basis_test.cpp quadrature_test.cpp
          chaos_test.cpp least_squares_test.cpp sparse_regression_test.cpp fit_test.cpp
          multi_element_test.cpp adaptive_multi_element_test.cpp combination_test.cpp
          grid_match_test.cpp split_regression_test.cpp
  LIBS gsashape::surrogate)
add_subdirectory(study)
