tandem_add_gtest(test_sim test_robot_simulator.cpp)
target_link_libraries(test_sim PRIVATE tandem::sim tandem_test_allocation_probe)
target_include_directories(test_sim PRIVATE ${PROJECT_SOURCE_DIR}/test/planner)
