tandem_add_gtest(test_planner test_ik.cpp)
target_link_libraries(test_planner PRIVATE tandem::planner)
