tandem_add_gtest(test_sim test_robot_simulator.cpp test_mock_robots.cpp test_closed_loop.cpp
  test_obstacle_script.cpp test_command_line.cpp)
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

# Bad values on the command line: exit status 2 and one line naming the option (before: a box of
# 1e9 m or voxels of 1e-9 m hung, --seed x and --start-utime 1e30 were read as numbers).
set(meet ${PROJECT_SOURCE_DIR}/config/scenarios/two_robots_meet.yaml)
foreach(case IN ITEMS
    "moving_box_too_large|tandem-sim: obstacle script: the moving box of 1e\\+09 x 1 x 1 m spans up to .* voxels|--moving-box|0|0|1|1e9|1|1|0|0|0"
    "moving_box_negative|tandem-sim: obstacle script: the moving box needs .* a finite size >= 0|--moving-box|0|0|1|-1|1|1|0|0|0"
    "moving_box_nan|tandem-sim: --moving-box: 'nan' is not a number|--moving-box|0|0|1|nan|1|1|0|0|0"
    "map_resolution_tiny|tandem-sim: obstacle script: the resolution is 1e-09 m, expected \\[0.001, 10\\]|--map-resolution|1e-9|--moving-box|0|0|1|0.1|0.1|0.1|0|0|0"
    "map_rate_huge|tandem-sim: obstacle script: the map rate is 1e\\+09 Hz|--map-rate|1e9|--moving-box|0|0|1|0.1|0.1|0.1|0|0|0"
    "seed_not_an_integer|tandem-sim: --seed: 'x' is not an integer|--seed|x"
    "seed_negative|tandem-sim: --seed: -1 is out of range \\[0, 4294967295\\]|--seed|-1"
    "start_utime_not_an_integer|tandem-sim: --start-utime: '1e30' is not an integer|--start-utime|1e30"
    "duration_negative|tandem-sim: --duration: -1 is out of range|--duration|-1"
    "speed_tiny|tandem-sim: --speed: 1e-300 is neither 0 nor within \\[0.001, 1000\\]|--speed|1e-300"
    "latency_huge|tandem-sim: --latency: 1e\\+09 is out of range \\[0, 10\\]|--latency|1e9"
    "impulse_unknown_joint|tandem-sim: --impulse: the scenario has no robot 'robot_a' with a joint 'knee'|--impulse|0.1|robot_a|knee|1"
    "missing_value|tandem-sim: --rate needs a value|--rate")
  string(REPLACE "|" ";" parts "${case}")
  list(POP_FRONT parts name pattern)
  tandem_expect_exit(sim.cli_${name} 2 "${pattern}"
    COMMAND $<TARGET_FILE:tandem-sim> ${meet} --lcm memq:// --duration 0.01 --speed 0 ${parts})
endforeach()
tandem_expect_exit(sim.cli_scenario_is_a_directory 2
  "tandem-sim: .*/config/scenarios: the YAML file is a directory, not a regular file"
  COMMAND $<TARGET_FILE:tandem-sim> ${PROJECT_SOURCE_DIR}/config/scenarios --lcm memq://)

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
