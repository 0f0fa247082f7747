# The README's main command: the real-time loop to the goal, in one process over memq:// and as
# separate processes over UDP multicast in a private network namespace.
add_test(NAME apps.demo_cooperative_panel
  COMMAND tandem demo --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/demo)
set_tests_properties(apps.demo_cooperative_panel PROPERTIES
  ENVIRONMENT "OPENBLAS_NUM_THREADS=1"
  PASS_REGULAR_EXPRESSION "goal 1 reached.*cooperative error" TIMEOUT 600)
add_test(NAME apps.demo_processes_robot_a
  COMMAND tandem demo --processes --out ${CMAKE_CURRENT_BINARY_DIR}/demo_processes
    --scenario ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml)
set_tests_properties(apps.demo_processes_robot_a PROPERTIES
  ENVIRONMENT "OPENBLAS_NUM_THREADS=1;PYTHONPATH=${TANDEM_LCM_PYTHON_DIR}"
  PASS_REGULAR_EXPRESSION "goal 1 reached.*tcp_paths.png" TIMEOUT 600)

# tandem bench goals, the short version: seeded goals verified, failures dumped as scenarios that
# tandem solve re-solves.
foreach(case IN ITEMS robot_a_point_to_point:3:robot_a cooperative_panel:1:cooperative_panel)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 scenario)
  list(GET parts 1 goals)
  list(GET parts 2 set)
  add_test(NAME apps.bench_goals_${scenario}
    COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_bench_goals.py $<TARGET_FILE:tandem>
      ${PROJECT_SOURCE_DIR}/config/scenarios/${scenario}.yaml
      ${CMAKE_CURRENT_BINARY_DIR}/bench_goals_${scenario} ${goals}
      ${PROJECT_SOURCE_DIR}/bench/goals/${set}.yaml)
  set_tests_properties(apps.bench_goals_${scenario} PROPERTIES
    ENVIRONMENT "OPENBLAS_NUM_THREADS=1" PASS_REGULAR_EXPRESSION "1 passed, 0 failed" TIMEOUT 300)
endforeach()

# tandem soak with seeded random goals, some sent mid-motion, for half a minute: the processes
# over UDP multicast in a private network namespace (bench/soak), goals reached, verdicts
# counted, no heartbeat skipped.
add_test(NAME apps.soak_random_goals_robot_a
  COMMAND ${PROJECT_SOURCE_DIR}/bench/soak ${CMAKE_BINARY_DIR}
    ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml
    ${PROJECT_SOURCE_DIR}/config/planner/robot_a.yaml 0.5 --random-goals 3 --mid-motion 0.3)
set_tests_properties(apps.soak_random_goals_robot_a PROPERTIES
  PASS_REGULAR_EXPRESSION
  "random goals of seed 3, 30 % of them sent mid-motion.*soak done: [1-9][0-9]* goals reached.*[0-9]+ heartbeats, 0 skipped"
  TIMEOUT 300)
