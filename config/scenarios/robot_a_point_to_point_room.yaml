# robot_a_point_to_point in the room of config/maps/room.bt (walls, a table beside the target,
# a stack of panels behind the robot; tools/make_room_map.cpp): every sphere keeps 3 cm from the
# occupied voxels at every knot.
name: robot_a_point_to_point_room
robots:
  - description: ../robots/robot_a.yaml   # relative to this file
    start: home                           # or a map with every joint's position
    waypoints:                            # passed in turn; one free-time phase each
      - - frame: tool0_a                  # each waypoint: poses of one or more TCPs
          position: [0.95, -0.15, 1.00]   # m, world
          orientation: [0.0, 0.70710678118654752, 0.70710678118654752, 0.0]  # w, x, y, z
obstacles:
  map: ../maps/room.bt                    # OctoMap .bt or .ot, relative to this file
  floor: 0.0                              # m: voxels at or below it are the floor
  self_filter: 0.05                       # m: voxels this near the robots at the start are theirs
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
  obstacle_margin: 0.03                   # m, spheres to occupied voxels
