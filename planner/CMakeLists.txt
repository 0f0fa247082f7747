pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(SUNDIALS REQUIRED COMPONENTS cvodes nvecserial sunmatrixdense sunlinsoldense)
find_package(octomap REQUIRED)

add_library(tandem_planner src/ik.cpp src/pose_error.cpp src/ocp.cpp src/verification.cpp
  src/scenario.cpp src/plan_message.cpp src/shooting_integrator.cpp src/shooting_nlp.cpp
  src/obstacle_map.cpp src/obstacle_filter.cpp src/reachability.cpp src/replanner.cpp
  src/daemon.cpp src/goal_sampler.cpp src/multistart.cpp)
add_library(tandem::planner ALIAS tandem_planner)
target_include_directories(tandem_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tandem_planner PUBLIC tandem::description tandem::dynamics tandem::lcmtypes
                                     tandem::messaging
                                     PkgConfig::IPOPT octomap tandem::kkt
                                     PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial
                                             SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
                                             tandem::warnings)

add_executable(tandem-planner src/daemon_main.cpp)
target_link_libraries(tandem-planner PRIVATE tandem::planner tandem::warnings)
