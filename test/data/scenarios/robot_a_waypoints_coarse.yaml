# robot_a_waypoints with 4 intervals per phase: the knots keep the spheres apart, between them
# the wrist passes through the shoulder (-0.017 m). `tandem solve` must not call it solved.
name: robot_a_waypoints_coarse
robots:
  - description: ../../../config/robots/robot_a.yaml
    start: home
    waypoints:
      - - frame: tool0_a
          position: [0.80, 0.30, 1.10]
          orientation: [0.0, -0.70710678118654752, 0.70710678118654752, 0.0]
      - - frame: tool0_a
          position: [0.80, 0.30, 0.80]
          orientation: [0.0, -0.70710678118654752, 0.70710678118654752, 0.0]
      - - frame: tool0_a
          position: [0.95, -0.25, 1.05]
          orientation: [0.0, 0.70710678118654752, 0.70710678118654752, 0.0]
ocp:
  intervals: 4
  cost: time_and_effort
  effort_weight: 1.0e-8
  max_refinements: 0   # no finer grid: the plan as solved on its 4 intervals
  max_interval: 0
