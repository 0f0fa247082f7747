tandem_add_gtest(test_planner test_ik.cpp test_pose_error.cpp test_ocp.cpp test_verification.cpp)
target_link_libraries(test_planner PRIVATE tandem::planner)
