# The Python tools in tools/ (tandem-goal, record-test-logs, plot-log), with the generated types
# on PYTHONPATH (set for every test of this folder at the end).

add_test(NAME tools.tandem_goal
         COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_tandem_goal.py)

# Sent over UDP multicast and received in the same private network namespace (tools/netns-run).
add_test(NAME tools.tandem_goal_over_udpm_in_private_namespace
         COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run ${TANDEM_PYTHON}
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_goal_over_udpm.py)
set_tests_properties(tools.tandem_goal_over_udpm_in_private_namespace PROPERTIES
                     PASS_REGULAR_EXPRESSION "2 passed, 0 failed")

# test/logs: the committed logs are what the recorder writes, byte for byte, and what their
# JSON says.
add_test(NAME tools.record_test_logs_up_to_date
         COMMAND ${TANDEM_PYTHON} ${PROJECT_SOURCE_DIR}/tools/record-test-logs --check)
add_test(NAME tools.test_logs_as_listed
         COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_test_logs.py)
set_tests_properties(tools.test_logs_as_listed PROPERTIES
                     PASS_REGULAR_EXPRESSION "1 passed, 0 failed")

add_test(NAME tools.plot_log
         COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_plot_log.py)
set_tests_properties(tools.plot_log PROPERTIES PASS_REGULAR_EXPRESSION "1 passed, 0 failed")

# lcm-logger records tandem-sim tracking what `tandem solve --publish` sends; plot-log draws it.
add_test(NAME tools.plot_log_of_a_sim_run_over_udpm
         COMMAND ${PROJECT_SOURCE_DIR}/tools/netns-run ${TANDEM_PYTHON}
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_plot_log_sim.py $<TARGET_FILE:tandem>
                 $<TARGET_FILE:tandem-sim>)
set_tests_properties(tools.plot_log_of_a_sim_run_over_udpm PROPERTIES
                     PASS_REGULAR_EXPRESSION "1 passed, 0 failed"
                     TIMEOUT 600)  # seconds in the ci preset; minutes under the sanitizers

# make_room_map without its argument, and with a path it cannot write: exit status 2.
tandem_expect_exit(tools.make_room_map_usage 2 "usage: make_room_map OUT.bt"
  COMMAND $<TARGET_FILE:make_room_map>)
tandem_expect_exit(tools.make_room_map_unwritable 2 "make_room_map: cannot write /nonexistent/room.bt"
  COMMAND $<TARGET_FILE:make_room_map> /nonexistent/room.bt)

get_property(_tools_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${_tools_tests} PROPERTIES ENVIRONMENT "PYTHONPATH=${TANDEM_LCM_PYTHON_DIR}")
