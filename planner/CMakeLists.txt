pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(SUNDIALS REQUIRED COMPONENTS cvodes nvecserial sunmatrixdense sunlinsoldense)
find_package(octomap REQUIRED)

add_library(tandem_planner src/ik.cpp src/pose_error.cpp src/ocp.cpp src/ocp_setup.cpp src/verification.cpp
  src/scenario.cpp src/plan_message.cpp src/shooting_integrator.cpp src/shooting_nlp.cpp
  src/obstacle_map.cpp src/obstacle_filter.cpp src/reachability.cpp src/replanner.cpp
  src/daemon.cpp src/goal_sampler.cpp src/multistart.cpp src/sphere_pairs.cpp
  src/ocp/term.cpp src/ocp/trapezoidal_defects.cpp src/ocp/hermite_simpson_defects.cpp
  src/ocp/forward_dynamics_defects.cpp src/ocp/phase_durations.cpp src/ocp/pose_targets.cpp
  src/ocp/grasp_links.cpp src/ocp/sphere_pair_rows.cpp src/ocp/obstacle_box_rows.cpp
  src/ocp/time_cost.cpp src/ocp/effort_cost.cpp src/ocp/posture_cost.cpp
  src/ocp/collocation_nlp.cpp src/ocp/collocation_start.cpp src/ocp/collocation_warm_start.cpp)
add_library(tandem::planner ALIAS tandem_planner)
target_include_directories(tandem_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tandem_planner PUBLIC tandem::description tandem::dynamics tandem::lcmtypes
                                     tandem::messaging
                                     PkgConfig::IPOPT octomap tandem::kkt
                                     PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial
                                             SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
                                             tandem::warnings)

add_executable(tandem-planner src/daemon_main.cpp)
target_link_libraries(tandem-planner PRIVATE tandem::planner tandem::warnings)
