# Fuzz harnesses, one per reader of outside input (docs/testing.md: Fuzzing). With TANDEM_FUZZ
# (clang) each is a libFuzzer binary (scripts/fuzz.sh runs them); otherwise each links
# fuzz_main.cpp, which runs it once per file. Either way the test fuzz.regression_NAME runs it on
# the seed corpus (made here at build time from test/logs, config/ and test/data) and on
# regressions/NAME/, the committed inputs of past findings.
set(_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)

add_library(tandem_fuzz_support OBJECT fuzz_support.cpp)
target_link_libraries(tandem_fuzz_support PRIVATE tandem::warnings)
target_compile_definitions(tandem_fuzz_support PRIVATE TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(NOT TANDEM_FUZZ)
  add_library(tandem_fuzz_main OBJECT fuzz_main.cpp)
  target_link_libraries(tandem_fuzz_main PRIVATE tandem::warnings)
endif()

add_custom_target(tandem_fuzzers)

# tandem_add_fuzzer(NAME SEEDS DICT SOURCE LIBRARIES...): fuzz_NAME from SOURCE, seeded by
# seeds/SEEDS, with the libFuzzer dictionary DICT.dict of this folder.
function(tandem_add_fuzzer name seeds dict source)
  add_executable(fuzz_${name} ${source} $<TARGET_OBJECTS:tandem_fuzz_support>)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} tandem::warnings)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(TANDEM_FUZZ)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(fuzz_${name} PRIVATE $<TARGET_OBJECTS:tandem_fuzz_main>)
  endif()
  add_dependencies(tandem_fuzzers fuzz_${name})
  set(_regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set(_inputs ${_seeds}/${seeds})
  if(IS_DIRECTORY ${_regressions})
    list(APPEND _inputs ${_regressions})
  endif()
  add_test(NAME fuzz.regression_${name} COMMAND fuzz_${name} -runs=0 ${_inputs})
  set_tests_properties(fuzz.regression_${name} PROPERTIES TIMEOUT 600)
  # The harness and its seeds, for scripts/fuzz.sh.
  file(APPEND ${CMAKE_CURRENT_BINARY_DIR}/harnesses.txt "${name} ${seeds} ${dict}\n")
endfunction()

file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/harnesses.txt "")
tandem_add_fuzzer(lcm lcm - lcm_messages.cpp tandem::messaging)
tandem_add_fuzzer(octomap_message octomap octomap octomap_message.cpp tandem::planner)
tandem_add_fuzzer(octomap_file octomap octomap octomap_file.cpp tandem::planner)
tandem_add_fuzzer(urdf urdf urdf urdf.cpp tandem::dynamics)
tandem_add_fuzzer(robot_yaml robot_yaml yaml robot_yaml.cpp tandem::description)
tandem_add_fuzzer(scenario_yaml scenario_yaml yaml scenario_yaml.cpp tandem::planner)
tandem_add_fuzzer(planner_yaml planner_yaml yaml planner_yaml.cpp tandem::planner)

add_executable(tandem_fuzz_make_seeds make_seeds.cpp)
target_link_libraries(tandem_fuzz_make_seeds PRIVATE tandem::planner tandem::warnings)
file(GLOB _seed_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/logs/*.lcm
     ${PROJECT_SOURCE_DIR}/config/*/* ${PROJECT_SOURCE_DIR}/test/data/urdf/*)
add_custom_command(
  OUTPUT ${_seeds}/stamp
  COMMAND tandem_fuzz_make_seeds ${PROJECT_SOURCE_DIR} ${_seeds}
  COMMAND ${CMAKE_COMMAND} -E touch ${_seeds}/stamp
  DEPENDS tandem_fuzz_make_seeds ${_seed_sources}
  COMMENT "Making the fuzz harnesses' seed corpus"
  VERBATIM)
add_custom_target(tandem_fuzz_seeds ALL DEPENDS ${_seeds}/stamp)
add_dependencies(tandem_fuzzers tandem_fuzz_seeds)
