# bench/casadi/compare.py on a shipped scenario, as it is (scenarios fix their grid): CasADi's
# t_opt must be within 1 % of Tandem's, and the script exits non-zero when its kinematics miss
# Tandem's targets. About 5 s.
add_test(NAME bench.casadi_compare
  COMMAND ${TANDEM_PYTHON} ${PROJECT_SOURCE_DIR}/bench/casadi/compare.py --max-rel-diff 0.01
    --tandem $<TARGET_FILE:tandem> ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml)
set_tests_properties(bench.casadi_compare PROPERTIES TIMEOUT 60)
