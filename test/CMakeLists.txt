# Tests mirror the source folders. Python tests run with TANDEM_PYTHON, which the set-up script
# points at its .venv.

function(tandem_add_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main tandem::warnings)
  target_compile_definitions(${name} PRIVATE TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  gtest_discover_tests(${name} TEST_PREFIX "${folder}." DISCOVERY_TIMEOUT 60)
endfunction()
include(GoogleTest)

# A command line given bad input (COMMAND): exit status STATUS, no signal, within a minute, and a
# message matching PATTERN (test/common/expect_exit.py; STDIN text or STDIN_FILE is its stdin).
function(tandem_expect_exit name status pattern)
  cmake_parse_arguments(PARSE_ARGV 3 arg "" "STDIN;STDIN_FILE" "COMMAND")
  set(stdin "")
  if(arg_STDIN)
    set(stdin --stdin ${arg_STDIN})
  elseif(arg_STDIN_FILE)
    set(stdin --stdin-file ${arg_STDIN_FILE})
  endif()
  add_test(NAME ${name}
    COMMAND ${TANDEM_PYTHON} ${PROJECT_SOURCE_DIR}/test/common/expect_exit.py ${status} ${pattern}
      ${stdin} -- ${arg_COMMAND})
  set_tests_properties(${name} PROPERTIES TIMEOUT 120)
endfunction()

add_subdirectory(common)
add_subdirectory(messaging)
add_subdirectory(net)
add_subdirectory(kkt)
add_subdirectory(dynamics)
add_subdirectory(description)
add_subdirectory(planner)
add_subdirectory(sim)
add_subdirectory(config)
add_subdirectory(tools)
add_subdirectory(bench)
add_subdirectory(apps)
add_subdirectory(fuzz)

# The code is formatted with the one .clang-format at the root.
find_program(TANDEM_CLANG_FORMAT clang-format REQUIRED)
add_test(NAME style.clang_format
  COMMAND bash -c "git ls-files -co --exclude-standard '*.cpp' '*.hpp' | xargs \"$0\" --dry-run --Werror"
    ${TANDEM_CLANG_FORMAT}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
