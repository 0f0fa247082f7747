find_package(benchmark REQUIRED)

add_executable(bench_dynamics bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE tandem::dynamics benchmark::benchmark tandem::warnings)
target_compile_definitions(bench_dynamics PRIVATE TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
