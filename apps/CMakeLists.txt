# The `tandem` command line: composes the libraries, so it lives above all of them.
add_executable(tandem
  tandem/main.cpp
  tandem/model_command.cpp
  tandem/eval_command.cpp
  tandem/demo_command.cpp
  tandem/solve_command.cpp
  tandem/bench_command.cpp
  tandem/bench_goals.cpp
  tandem/soak_command.cpp)
target_link_libraries(tandem PRIVATE tandem::sim tandem::planner tandem::description tandem::dynamics
                                     tandem::messaging PkgConfig::LCM tandem::warnings)
target_compile_definitions(tandem PRIVATE TANDEM_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                                          TANDEM_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools"
                                          TANDEM_PLANNER_BIN="$<TARGET_FILE:tandem-planner>"
                                          TANDEM_SIM_BIN="$<TARGET_FILE:tandem-sim>")
add_dependencies(tandem tandem-planner tandem-sim)
