find_package(benchmark REQUIRED)

add_executable(bench_dynamics bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE tandem::dynamics benchmark::benchmark tandem::warnings)
target_compile_definitions(bench_dynamics PRIVATE TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_shooting bench_shooting.cpp)
target_link_libraries(bench_shooting PRIVATE tandem::planner benchmark::benchmark tandem::warnings)
target_compile_definitions(bench_shooting PRIVATE TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Pinocchio's C++ library from the `pin` wheel, timed on the same URDFs and states (optional:
# -DTANDEM_BENCH_PINOCCHIO=ON; see bench/README.md).
option(TANDEM_BENCH_PINOCCHIO "Build bench_pinocchio against the pin wheel's C++ library" OFF)
if(TANDEM_BENCH_PINOCCHIO)
  add_subdirectory(pinocchio)
endif()

# Obstacle maps in the OCP: solve time with the room map, map build and NLP evaluation by map
# size (a table printer; figures in bench/README.md).
add_executable(bench_obstacles bench_obstacles.cpp)
target_link_libraries(bench_obstacles PRIVATE tandem::planner tandem::warnings)
target_compile_definitions(bench_obstacles PRIVATE TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
