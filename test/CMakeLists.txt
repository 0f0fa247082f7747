# Tests mirror the source folders. Python tests run with the interpreter the set-up script prepared.
set(TANDEM_PYTHON "python3" CACHE STRING "Python interpreter with the test-only packages (pin, lcm, numpy)")

function(tandem_add_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main tandem::warnings)
  target_compile_definitions(${name} PRIVATE TANDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  gtest_discover_tests(${name} TEST_PREFIX "${folder}." DISCOVERY_TIMEOUT 60)
endfunction()
include(GoogleTest)

foreach(dir lcmtypes net dynamics description config)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
