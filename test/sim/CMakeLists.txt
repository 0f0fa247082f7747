tandem_add_gtest(test_sim test_robot_simulator.cpp test_mock_robots.cpp test_closed_loop.cpp
  test_obstacle_script.cpp)
target_link_libraries(test_sim PRIVATE tandem::sim tandem_test_allocation_probe)
target_include_directories(test_sim PRIVATE ${PROJECT_SOURCE_DIR}/test/planner)

# The executable over UDP multicast, in a private network namespace (tools/netns-run).
add_test(NAME sim.cli_udpm_in_private_namespace
  COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run $<TARGET_FILE:tandem-sim>
    ${PROJECT_SOURCE_DIR}/config/scenarios/two_robots_meet.yaml --duration 0.5 --speed 0)
set_tests_properties(sim.cli_udpm_in_private_namespace PROPERTIES
  PASS_REGULAR_EXPRESSION "0.500 s simulated, 0 plans received, 200 states published")
add_test(NAME sim.cli_bad_option COMMAND tandem-sim
  ${PROJECT_SOURCE_DIR}/config/scenarios/two_robots_meet.yaml --drop 2)
set_tests_properties(sim.cli_bad_option PROPERTIES
  PASS_REGULAR_EXPRESSION "drop_probability in \\[0, 1\\]")

# Two processes over UDP multicast: tandem-sim tracks what `tandem solve --publish` sends.
add_test(NAME sim.tracks_a_published_plan_over_udpm
  COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run ${TANDEM_PYTHON}
    ${CMAKE_CURRENT_SOURCE_DIR}/check_sim_tracks_plan.py $<TARGET_FILE:tandem> $<TARGET_FILE:tandem-sim>
    ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml)
set_tests_properties(sim.tracks_a_published_plan_over_udpm PROPERTIES
  ENVIRONMENT "PYTHONPATH=${TANDEM_LCM_PYTHON_DIR}" PASS_REGULAR_EXPRESSION "1 passed, 0 failed"
  TIMEOUT 600)  # about 1 s in the ci preset; minutes under the sanitizers (debug preset)

# tandem-sim's obstacle maps (--map, --moving-box, --map-rate) over UDP multicast, decoded.
add_test(NAME sim.publishes_obstacle_maps_over_udpm
  COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run ${TANDEM_PYTHON}
    ${CMAKE_CURRENT_SOURCE_DIR}/check_sim_maps.py $<TARGET_FILE:tandem-sim>
    ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml
    ${PROJECT_SOURCE_DIR}/config/maps/room.bt)
set_tests_properties(sim.publishes_obstacle_maps_over_udpm PROPERTIES
  ENVIRONMENT "PYTHONPATH=${TANDEM_LCM_PYTHON_DIR}" PASS_REGULAR_EXPRESSION "\n0 failed"
  TIMEOUT 120)
