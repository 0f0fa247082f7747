# Robot A from its home pose to a TCP pose 1.2 m ahead: the platform drives most of the way,
# about 1.7 s. The scenario of the evasive replan (the daemon learns of a box on its path after
# its first plan and replans around it):
#   tandem demo --scenario config/scenarios/robot_a_long_reach.yaml \
#     --moving-box 1.15 -0.2 1.4 0.1 0.1 0.1 0 0 0 --box-time 0.12 --map-rate 0
name: robot_a_long_reach
robots:
  - description: ../robots/robot_a.yaml   # relative to this file
    start: home
    waypoints:
      - - frame: tool0_a
          position: [1.85, -0.15, 1.00]   # m, world
          orientation: [0.0, 0.70710678118654752, 0.70710678118654752, 0.0]  # w, x, y, z
ocp:
  intervals: 40
  cost: time_and_effort
  effort_weight: 1.0e-8
  collision_margin: 0.0
  screening_distance: 0.15
  obstacle_margin: 0.02                   # m, spheres to occupied voxels (the box)
