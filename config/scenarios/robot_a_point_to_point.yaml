# Robot A from its home pose to one TCP pose (position and orientation): the single-robot
# point-to-point problem of the paper's Table I, with the INT model and cost J2.
name: robot_a_point_to_point
robots:
  - description: ../robots/robot_a.yaml   # relative to this file
    start: home                           # or a map with every joint's position
    waypoints:                            # passed in turn; one free-time phase each
      - - frame: tool0_a                  # each waypoint: poses of one or more TCPs
          position: [0.95, -0.15, 1.00]   # m, world
          orientation: [0.0, 0.70710678118654752, 0.70710678118654752, 0.0]  # w, x, y, z
ocp:
  intervals: 40
  cost: time_and_effort                   # J2 = t_f + integral of u^T Q u
  effort_weight: 1.0e-8                   # Q = 1e-8 I, the paper's value for INT
  transcription: trapezoidal
  model: int
  tolerance: 1.0e-6
  exact_hessian: true
  self_collision: true
  collision_margin: 0.0
  screening_distance: 0.15
