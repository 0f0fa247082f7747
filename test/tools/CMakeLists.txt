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

get_property(_tools_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${_tools_tests} PROPERTIES ENVIRONMENT "PYTHONPATH=${TANDEM_LCM_PYTHON_DIR}")
