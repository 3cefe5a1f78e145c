gsashape_add_test(NAME test_study SOURCES study_test.cpp LIBS gsashape::study)
