add_library(tandem_sim src/robot_simulator.cpp src/mock_robots.cpp src/closed_loop.cpp
  src/obstacle_script.cpp src/command_line.cpp)
add_library(tandem::sim ALIAS tandem_sim)
target_include_directories(tandem_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The planner library holds the CVODE integrator (ShootingIntegrator, states only here), the
# trajectory interpolant that the planner's own verification uses, and the scenario loader.
target_link_libraries(tandem_sim PUBLIC tandem::planner tandem::description tandem::dynamics
                                        tandem::messaging PkgConfig::LCM
                                 PRIVATE tandem::warnings)

add_executable(tandem-sim src/main.cpp)
target_link_libraries(tandem-sim PRIVATE tandem::sim tandem::warnings)
