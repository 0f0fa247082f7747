# Robot A from its home pose to one TCP pose, as robot_a_point_to_point.yaml, with the FD model
# (paper eq. 9: the platform by acceleration, lift and arm by their URDF efforts) and cost J2 with
# the paper's FD weight. Ipopt approximates the Hessian (limited-memory) with FD.
name: robot_a_point_to_point_fd
robots:
  - description: ../robots/robot_a.yaml   # relative to this file
    start: home
    waypoints:
      - - frame: tool0_a
          position: [0.95, -0.15, 1.00]   # m, world
          orientation: [0.0, 0.70710678118654752, 0.70710678118654752, 0.0]  # w, x, y, z
ocp:
  intervals: 40
  cost: time_and_effort                   # J2 = t_f + integral of u^T Q u
  effort_weight: 1.0e-2                   # Q = 1e-2 I on platform accelerations and efforts
  transcription: trapezoidal
  model: fd
  tolerance: 1.0e-6
  self_collision: true
  collision_margin: 0.0
  screening_distance: 0.15
