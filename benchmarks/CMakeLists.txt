# Benchmark programs, built to bin/. Each module adds its own below.

# Flight simulator: nominal 15-s flight, our DOP853 against Boost.Odeint peers.
add_executable(bench_flight dynamics_bench_flight.cpp)
target_link_libraries(bench_flight PRIVATE gsashape::dynamics Boost::headers)
gsashape_set_warnings(bench_flight)

# Monte Carlo: flights per second, parallel speed-up, the paper's 10,000-flight estimate.
add_executable(bench_mc bench_mc.cpp)
target_link_libraries(bench_mc PRIVATE gsashape::uq gsashape::dynamics)
gsashape_set_warnings(bench_mc)

# Polynomial chaos: fit time vs runs and terms, dense QR vs SuiteSparseQR, projection vs
# regression, Fitter reuse, and OpenTURNS (scripts/openturns_peer.py) on the same basis.
add_executable(bench_pce bench_pce.cpp)
target_link_libraries(bench_pce PRIVATE gsashape::surrogate nlohmann_json::nlohmann_json)
target_compile_definitions(bench_pce PRIVATE GSASHAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gsashape_set_warnings(bench_pce)

# Adaptive multi-element PCE (issue 19): flights and errors against the study's quadrature
# reference and the hand-split multi-element PCE, on the flight model.
add_executable(bench_adaptive_me bench_adaptive_me.cpp)
target_link_libraries(bench_adaptive_me PRIVATE gsashape::surrogate gsashape::shaping gsashape::study
                                                gsashape::dynamics gsashape::uq)
gsashape_set_warnings(bench_adaptive_me)

# The design's gradients (superposition model) against central differences of the model
# and of full flights (issue 13).
add_executable(bench_gradients bench_gradients.cpp)
target_link_libraries(bench_gradients PRIVATE gsashape::design gsashape::shaping gsashape::dynamics)
gsashape_set_warnings(bench_gradients)

# The design's first-order measure at a given shaper against the difference step and the
# integrator tolerance (issue 13).
add_executable(bench_stationarity bench_stationarity.cpp)
target_link_libraries(bench_stationarity PRIVATE gsashape::design gsashape::dynamics gsashape::uq
                                                 nlohmann_json::nlohmann_json)
gsashape_set_warnings(bench_stationarity)

# The six-input example's quadrature reference (issue 15, docs/uncertain-inputs.md):
# composite Gauss in mass and length, Gauss in the four smooth inputs.
add_executable(six_input_reference six_input_reference.cpp)
target_link_libraries(six_input_reference PRIVATE gsashape::design gsashape::surrogate
                                                  gsashape::dynamics gsashape::uq
                                                  nlohmann_json::nlohmann_json)
gsashape_set_warnings(six_input_reference)
add_executable(six_input_split six_input_split.cpp)
target_link_libraries(six_input_split PRIVATE gsashape::design gsashape::surrogate
                                                  gsashape::dynamics gsashape::uq
                                                  nlohmann_json::nlohmann_json)
gsashape_set_warnings(six_input_split)
