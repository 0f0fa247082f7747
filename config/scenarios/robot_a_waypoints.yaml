# Robot A through a sequence of TCP poses: over to a stack, down to pick height, and over to a
# wall, passing each in turn (one free-time phase per waypoint, at rest only at the end).
name: robot_a_waypoints
robots:
  - description: ../robots/robot_a.yaml
    start: home
    waypoints:
      - - frame: tool0_a
          position: [0.80, 0.30, 1.10]
          orientation: [0.0, -0.70710678118654752, 0.70710678118654752, 0.0]  # tool down
      - - frame: tool0_a
          position: [0.80, 0.30, 0.80]
          orientation: [0.0, -0.70710678118654752, 0.70710678118654752, 0.0]
      - - frame: tool0_a
          position: [0.95, -0.25, 1.05]
          orientation: [0.0, 0.70710678118654752, 0.70710678118654752, 0.0]  # turned 90 deg
ocp:
  intervals: 20            # per phase
  cost: time_and_effort
  effort_weight: 1.0e-8
