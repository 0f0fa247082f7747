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

# tandem eval's JSON with names that must be escaped.
add_test(NAME apps.eval_escapes_names
  COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_eval_names.py $<TARGET_FILE:tandem>
    ${PROJECT_SOURCE_DIR}/test/data/urdf/names_with_quotes.urdf)
set_tests_properties(apps.eval_escapes_names PROPERTIES PASS_REGULAR_EXPRESSION "1 passed, 0 failed")

# Bad input on the command line and in the files it names: exit status 2 and one line naming the
# file, field or argument (before: SIGABRT from an uncaught exception, unbounded reads of
# /dev/zero, a stack overflow on a cycle of links).
set(data ${PROJECT_SOURCE_DIR}/test/data)
set(point_to_point ${PROJECT_SOURCE_DIR}/config/scenarios/robot_a_point_to_point.yaml)
foreach(case IN ITEMS
    "model_directory|tandem model: .*/test/data: the URDF file is a directory, not a regular file|model|${data}"
    "model_dev_zero|tandem model: /dev/zero: the URDF file is a character device, not a regular file|model|/dev/zero"
    "model_binary_junk|tandem model: .*binary_junk.bin: not a valid URDF: a control character or a byte that is not UTF-8 \\(binary data\\?\\)|model|${data}/binary_junk.bin"
    "model_cycle_below_root|cycle_below_root.urdf: link 'b' is the child of joints 'j1' and 'j3'|model|${data}/urdf/cycle_below_root.urdf"
    "model_nan_mass|nan_mass.urdf: not a valid URDF: .*mass \\[nan\\] is not a float.*Link \\[arm\\]|model|${data}/urdf/nan_mass.urdf"
    "model_negative_planar_limit|joint 'platform': limit velocity = -1, effort = 100, expected finite values >= 0|model|${data}/urdf/negative_planar_limit.urdf"
    "model_yaml_key_is_a_sequence|key_is_a_sequence.yaml: field '<root>': a key is a sequence, expected a name|model|${data}/yaml/key_is_a_sequence.yaml"
    "model_yaml_radius_is_a_map|radius_is_a_map.yaml: field 'collision.self.groups\\[0\\].spheres\\[0\\].radius': expected a finite number, got a map|model|${data}/yaml/radius_is_a_map.yaml"
    "solve_empty_yaml|tandem solve: .*empty.yaml: field '<root>': expected a map, got nothing \\(an empty file\\?\\)|solve|${data}/yaml/empty.yaml"
    "solve_directory|tandem solve: .*/test/data: the YAML file is a directory, not a regular file|solve|${data}"
    "solve_dev_zero|tandem solve: /dev/zero: the YAML file is a character device|solve|/dev/zero"
    "solve_binary_junk|tandem solve: .*binary_junk.bin: |solve|${data}/binary_junk.bin"
    "solve_start_utime_not_an_integer|tandem solve: --start-utime: 'x' is not an integer|solve|${point_to_point}|--publish|C|--start-utime|x"
    "solve_repeat_not_an_integer|tandem solve: --repeat: '3x' is not an integer|solve|${point_to_point}|--repeat|3x"
    "solve_repeat_out_of_range|tandem solve: --repeat: 0 is out of range \\[1, 1000000\\]|solve|${point_to_point}|--repeat|0"
    "bench_goals_not_an_integer|tandem bench: --goals: 'x' is not an integer|bench|replan|--goals|x"
    "soak_pid_not_an_integer|tandem soak: --planner-pid: 'x' is not an integer|soak|${point_to_point}|--planner-pid|x"
    "soak_minutes_negative|tandem soak: --minutes: -1 is out of range|soak|${point_to_point}|--planner-pid|1|--minutes|-1"
    "demo_map_rate_not_a_number|tandem demo: --map-rate: 'fast' is not a number|demo|--map-rate|fast"
    "demo_moving_box_too_large|tandem demo: obstacle script: the moving box of 1e\\+09 x 1 x 1 m spans up to .* voxels of 0.05 m, more than the 2097152 allowed|demo|--no-plots|--out|${CMAKE_CURRENT_BINARY_DIR}/demo_bad_box|--scenario|${point_to_point}|--moving-box|1|0|1|1e9|1|1|0|0|0"
    "unknown_command|tandem: unknown command 'fly'|fly")
  string(REPLACE "|" ";" parts "${case}")
  list(POP_FRONT parts name pattern)
  tandem_expect_exit(apps.cli_${name} 2 "${pattern}" COMMAND $<TARGET_FILE:tandem> ${parts})
endforeach()
tandem_expect_exit(apps.cli_eval_bad_state 2 "tandem eval: stdin line 1: expected 4 numbers"
  STDIN "0 0 zero 0" COMMAND $<TARGET_FILE:tandem> eval ${data}/urdf/names_with_quotes.urdf)
tandem_expect_exit(apps.cli_eval_too_many_numbers 2 "tandem eval: stdin line 2: expected 4 numbers"
  STDIN "0 0 0 0\n0 0 0 0 1" COMMAND $<TARGET_FILE:tandem> eval ${data}/urdf/names_with_quotes.urdf)
tandem_expect_exit(apps.cli_eval_dev_zero_as_stdin 2 "tandem eval: stdin line 1: longer than 1 MiB"
  STDIN_FILE /dev/zero COMMAND $<TARGET_FILE:tandem> eval ${data}/urdf/names_with_quotes.urdf)
