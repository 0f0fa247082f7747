tandem_add_gtest(test_dynamics
  test_urdf.cpp
  test_kinematics.cpp
  test_dynamics_invariants.cpp
  test_derivatives.cpp
  test_collision.cpp
  test_hybrid_dynamics.cpp
  test_no_allocation.cpp)
target_link_libraries(test_dynamics PRIVATE tandem::dynamics tandem_test_allocation_probe)

# An independent implementation on many kinds of robot: arms, a mobile manipulator, legged robots,
# humanoids (example-robot-data, from PyPI), and Tandem's own two robots.
add_test(NAME dynamics.against_pinocchio
  COMMAND ${TANDEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_against_pinocchio.py $<TARGET_FILE:tandem>
    ${PROJECT_SOURCE_DIR}/config/robots/robot_a.urdf
    ${PROJECT_SOURCE_DIR}/config/robots/robot_b.urdf
    erd:ur_description/urdf/ur5_robot.urdf
    erd:kinova_description/robots/kinova.urdf
    erd:z1_description/urdf/z1.urdf
    erd:xarm_description/urdf/xarm7.urdf
    erd:so_arm_description/urdf/so100.urdf
    erd:tiago_description/robots/tiago.urdf
    erd:tiago_description/robots/tiago_dual.urdf
    erd:solo_description/robots/solo12.urdf
    erd:anymal_b_simple_description/robots/anymal.urdf
    erd:go2_description/urdf/go2.urdf
    erd:g1_description/urdf/g1_29dof_rev_1_0.urdf
    erd:simple_humanoid_description/urdf/simple_humanoid.urdf
    erd:icub_description/robots/icub_reduced.urdf)
