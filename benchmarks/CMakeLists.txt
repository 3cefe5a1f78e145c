# Benchmark programs, built to bin/. Each module adds its own below.

# Flight simulator: nominal 15-s flight, our DOP853 against Boost.Odeint peers.
add_executable(bench_flight dynamics_bench_flight.cpp)
target_link_libraries(bench_flight PRIVATE gsashape::dynamics Boost::headers)
gsashape_set_warnings(bench_flight)
