cmake_minimum_required(VERSION 3.25)
project(tandem VERSION 0.1.0 LANGUAGES C CXX)

option(TANDEM_BUILD_TESTS "Build the unit and process-level tests" ON)
option(TANDEM_BUILD_BENCHMARKS "Build the benchmarks in bench/" OFF)
option(TANDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TANDEM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
set(TANDEM_PYTHON "python3" CACHE STRING
    "Python with the test-only packages (pin, example-robot-data, lcm, numpy): scripts/setup.sh --test")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TandemWarnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)

if(TANDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

# Libraries, lowest first: each folder is one library and depends only on those above it.
add_subdirectory(lcmtypes)
add_subdirectory(messaging)
add_subdirectory(dynamics)
add_subdirectory(description)
add_subdirectory(planner)
add_subdirectory(sim)
add_subdirectory(apps)
add_subdirectory(tools)

if(TANDEM_BUILD_TESTS)
  add_subdirectory(test)
endif()
if(TANDEM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
