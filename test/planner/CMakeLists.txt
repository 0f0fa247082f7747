tandem_add_gtest(test_planner test_ik.cpp test_pose_error.cpp test_ocp.cpp test_ocp_fd.cpp
  test_ocp_nlp.cpp test_verification.cpp test_scenario.cpp test_shooting_integrator.cpp
  test_plan_message.cpp test_shooting_ocp.cpp test_ocp_solver.cpp test_daemon_logs.cpp
  test_obstacle_map.cpp test_ocp_obstacles.cpp test_daemon_maps.cpp test_daemon_run.cpp
  test_reachability.cpp test_replanner.cpp test_goal_sampler.cpp test_multistart.cpp
  test_daemon_abuse.cpp test_ocp_terms.cpp)
target_link_libraries(test_planner PRIVATE tandem::planner tandem_test_allocation_probe)
# The OCP terms are the planner's own (planner/src/ocp/): their factory test reaches them.
target_include_directories(test_planner PRIVATE ${PROJECT_SOURCE_DIR}/planner/src)

# The command line on a shipped scenario: solves, verifies, writes the trajectory.
add_test(NAME planner.cli_solve_point_to_point
  COMMAND tandem solve ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml
    --csv ${CMAKE_CURRENT_BINARY_DIR}/point_to_point.csv)
set_tests_properties(planner.cli_solve_point_to_point PROPERTIES
  PASS_REGULAR_EXPRESSION "solved.*verification at 401 samples.*trajectory written")
add_test(NAME planner.cli_solve_waypoints
  COMMAND tandem solve ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_waypoints.yaml)
set_tests_properties(planner.cli_solve_waypoints PROPERTIES
  PASS_REGULAR_EXPRESSION "solved.*verification at 601 samples")
add_test(NAME planner.cli_solve_json
  COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_solve_json.py $<TARGET_FILE:tandem>
    ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml
    ${CMAKE_CURRENT_BINARY_DIR}/point_to_point.json)
# --repeat: the median of that many solves from scratch, and a count below 1 refused.
add_test(NAME planner.cli_solve_repeat
  COMMAND tandem solve ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml
    --repeat 3)
set_tests_properties(planner.cli_solve_repeat PROPERTIES
  PASS_REGULAR_EXPRESSION "solved.*the median of 3 solves.*verification")
add_test(NAME planner.cli_solve_repeat_refused
  COMMAND tandem solve ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml
    --repeat none)
set_tests_properties(planner.cli_solve_repeat_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "tandem solve: --repeat: 'none' is not an integer")
add_test(NAME planner.cli_solve_two_robots
  COMMAND tandem solve ${PROJECT_SOURCE_DIR}/config/scenarios/two_robots_meet.yaml)
set_tests_properties(planner.cli_solve_two_robots PROPERTIES
  PASS_REGULAR_EXPRESSION "solved.*verification at 401 samples")
add_test(NAME planner.cli_solve_cooperative_panel
  COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_solve_json.py $<TARGET_FILE:tandem>
    ${PROJECT_SOURCE_DIR}/config/scenarios/cooperative_panel.yaml
    ${CMAKE_CURRENT_BINARY_DIR}/cooperative_panel.json)
# FD's plan fails verification: the torque-driven wrist's accelerations, unbounded, alternate
# from knot to knot (+-114 rad/s^2) and its velocity bulges 18 % beyond the limit between them.
add_test(NAME planner.cli_solve_json_fd
  COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_solve_json.py $<TARGET_FILE:tandem>
    ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point_fd.yaml
    ${CMAKE_CURRENT_BINARY_DIR}/point_to_point_fd.json --unverified)
# A plan that fails verification is not called solved: exit status 1, the verification's words.
add_test(NAME planner.cli_solve_not_verified
  COMMAND sh -c "$0 solve $1; echo exit status $?" $<TARGET_FILE:tandem>
    ${PROJECT_SOURCE_DIR}/test/data/scenarios/robot_a_waypoints_coarse.yaml)
set_tests_properties(planner.cli_solve_not_verified PROPERTIES
  PASS_REGULAR_EXPRESSION
  "not verified: verification: robot_a [^\n]*\nexit status 1")
add_test(NAME planner.cli_solve_point_to_point_room
  COMMAND tandem solve ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point_room.yaml)
set_tests_properties(planner.cli_solve_point_to_point_room PROPERTIES
  PASS_REGULAR_EXPRESSION "solved.*against 32060 occupied voxels.*least obstacle distance \\+0\\.0[23]")
add_test(NAME planner.cli_solve_cooperative_panel_room
  COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_solve_json.py $<TARGET_FILE:tandem>
    ${PROJECT_SOURCE_DIR}/config/scenarios/cooperative_panel_room.yaml
    ${CMAKE_CURRENT_BINARY_DIR}/cooperative_panel_room.json)

# tandem-planner and tandem-sim as processes over UDP multicast in a private network namespace:
# a goal is reached, no state beyond a limit or in collision, clean stops, heartbeats.
add_executable(daemon_processes daemon_processes.cpp)
target_link_libraries(daemon_processes PRIVATE tandem::planner tandem::warnings)
foreach(case IN ITEMS robot_a:robot_a_point_to_point cooperative:cooperative_panel)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 config)
  list(GET parts 1 scenario)
  add_test(NAME planner.processes_over_udpm_${scenario}
    COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run $<TARGET_FILE:daemon_processes>
      $<TARGET_FILE:tandem-planner> $<TARGET_FILE:tandem-sim>
      ${PROJECT_SOURCE_DIR}/config/planner/${config}.yaml
      ${PROJECT_SOURCE_DIR}/config/scenarios/${scenario}.yaml)
  set_tests_properties(planner.processes_over_udpm_${scenario} PROPERTIES
    PASS_REGULAR_EXPRESSION "\n0 failed" TIMEOUT 300)
endforeach()

# The same with planner and simulator on two hosts of a LAN: two namespaces and a veth pair.
add_test(NAME planner.processes_on_two_hosts_robot_a_point_to_point
  COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run --two-hosts $<TARGET_FILE:daemon_processes>
    $<TARGET_FILE:tandem-planner> $<TARGET_FILE:tandem-sim>
    ${PROJECT_SOURCE_DIR}/config/planner/robot_a.yaml
    ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml)
set_tests_properties(planner.processes_on_two_hosts_robot_a_point_to_point PROPERTIES
  PASS_REGULAR_EXPRESSION "\n0 failed" TIMEOUT 300)

# The recorded logs replayed by lcm-logplayer into the daemon process, over UDP multicast.
foreach(log IN ITEMS malformed preempt)
  add_test(NAME planner.logplayer_${log}
    COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run ${TANDEM_PYTHON}
      ${CMAKE_CURRENT_SOURCE_DIR}/check_daemon_logplayer.py $<TARGET_FILE:tandem-planner>
      ${PROJECT_SOURCE_DIR}/config/planner/robot_a.yaml ${PROJECT_SOURCE_DIR}/test/logs/${log}.lcm)
  set_tests_properties(planner.logplayer_${log} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${TANDEM_LCM_PYTHON_DIR}" PASS_REGULAR_EXPRESSION "\n0 failed"
    TIMEOUT 300)
endforeach()

# The simulator killed mid-goal and started again: stale states reported, a new goal reached.
add_test(NAME planner.processes_with_a_simulator_restart
  COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run $<TARGET_FILE:daemon_processes>
    $<TARGET_FILE:tandem-planner> $<TARGET_FILE:tandem-sim>
    ${PROJECT_SOURCE_DIR}/config/planner/robot_a.yaml
    ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml --restart-sim)
set_tests_properties(planner.processes_with_a_simulator_restart PROPERTIES
  PASS_REGULAR_EXPRESSION "\n0 failed" TIMEOUT 300)

# A flood: the malformed log played 50 times too fast.
add_test(NAME planner.logplayer_flood
  COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run ${TANDEM_PYTHON}
    ${CMAKE_CURRENT_SOURCE_DIR}/check_daemon_logplayer.py $<TARGET_FILE:tandem-planner>
    ${PROJECT_SOURCE_DIR}/config/planner/robot_a.yaml ${PROJECT_SOURCE_DIR}/test/logs/malformed.lcm
    --flood 50)
set_tests_properties(planner.logplayer_flood PROPERTIES
  ENVIRONMENT "PYTHONPATH=${TANDEM_LCM_PYTHON_DIR}" PASS_REGULAR_EXPRESSION "\n0 failed"
  TIMEOUT 300)

# Signals: SIGHUP, SIGUSR1, SIGUSR2, SIGPIPE leave the daemon running; SIGTERM mid-solve stops it
# at Ipopt's next iteration.
add_test(NAME planner.processes_signals
  COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run ${TANDEM_PYTHON}
    ${CMAKE_CURRENT_SOURCE_DIR}/check_daemon_signals.py $<TARGET_FILE:tandem-planner>
    $<TARGET_FILE:tandem-sim>)
set_tests_properties(planner.processes_signals PROPERTIES
  ENVIRONMENT "PYTHONPATH=${TANDEM_LCM_PYTHON_DIR}" PASS_REGULAR_EXPRESSION "\n0 failed"
  TIMEOUT 300)

# Signed goals: a daemon with a key takes what tools/tandem-goal --key signs, nothing else.
add_test(NAME planner.processes_signed_goals
  COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run ${TANDEM_PYTHON}
    ${CMAKE_CURRENT_SOURCE_DIR}/check_daemon_auth.py $<TARGET_FILE:tandem-planner>)
set_tests_properties(planner.processes_signed_goals PROPERTIES
  ENVIRONMENT "PYTHONPATH=${TANDEM_LCM_PYTHON_DIR}" PASS_REGULAR_EXPRESSION "\n0 failed"
  TIMEOUT 300)
