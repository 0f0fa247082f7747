add_library(tandem_sim src/robot_simulator.cpp)
add_library(tandem::sim ALIAS tandem_sim)
target_include_directories(tandem_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The planner library holds the CVODE integrator (ShootingIntegrator, states only here) and the
# trajectory interpolant that the planner's own verification uses.
target_link_libraries(tandem_sim PUBLIC tandem::planner tandem::description tandem::dynamics
                                 PRIVATE tandem::warnings)
