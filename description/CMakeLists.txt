add_library(tandem_description src/yaml.cpp src/robot.cpp)
add_library(tandem::description ALIAS tandem_description)
target_include_directories(tandem_description PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tandem_description
  PUBLIC tandem::dynamics yaml-cpp
  PRIVATE tandem::warnings)
