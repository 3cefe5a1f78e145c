gsashape_add_test(NAME test_dynamics
  SOURCES plant_test.cpp controller_test.cpp reference_test.cpp integrator_test.cpp flight_test.cpp
          scenario_test.cpp shaper_test.cpp flight_sensitivity_test.cpp
  LIBS gsashape::dynamics)
