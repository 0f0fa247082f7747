# The paper's cooperative point-to-point motion (Sec. V B, Fig. 7): robot A and robot B hold a
# panel horizontally between them, turn it by 90 degrees about the line between them and set it
# vertically against a wall 0.5 m to their left (+y), 0.05 m higher.
# Start: A grips the panel's near edge from above at (0.75, 0, 0.95) m, tool pointing down; B,
# at x = 1.95 m facing A, grips the far edge from the side with its left arm at
# (1.40, -0.25, 0.95) m, tool pointing at A (its home tool orientation); its right arm is free
# (with both of B's arms on the panel every target tried put one of them into B's platform or
# the other arm: UR3e-like arms reach little). The joint values are the inverse kinematics of
# those TCP poses with the platforms where they stand (computed once with Pinocchio); the grasp
# keeps the TCPs' relative pose of this start.
# Target: A's TCP turned with the panel, at (0.75, 0.5, 1.0) m; B's left TCP
# follows from the grasp.
# This variant: in the room of config/maps/room.bt, the wall the panel is set against at y = 0.75,
# a table beside the panel's start; every sphere keeps 3 cm from the occupied voxels.
name: cooperative_panel_room
robots:
  - description: ../robots/robot_a.yaml
    start:
      base_x: 0.0
      base_y: 0.0
      base_yaw: 0.0
      elbow: 1.556873129039296
      lift: 0.09874924594020866
      shoulder_lift: -1.468931751941644
      shoulder_pan: 2.896791268412259
      wrist_1: -1.6587377038925493
      wrist_2: -1.5707963267948977
      wrist_3: -1.8155977118809956
    waypoints:
      - - frame: tool0_a
          position: [0.75, 0.5, 1.0]
          orientation: [0.7071067811865476, -0.7071067811865476, 0.0, 0.0]  # w, x, y, z
  - description: ../robots/robot_b.yaml
    start:
      base_x: 1.95
      base_y: 0.0
      base_yaw: 3.141592653589793
      left_elbow: -0.633852316262039
      left_shoulder_lift: -2.1239702331103354
      left_shoulder_pan: -0.5543448862942091
      left_wrist_1: 2.757822549372473
      left_wrist_2: -2.1251412130890555
      left_wrist_3: 5.2197097428318295e-14
      right_elbow: 0.6338523162620402
      right_shoulder_lift: -1.0176224204794577
      right_shoulder_pan: 3.6959375398840018
      right_wrist_1: 0.38377010421731766
      right_wrist_2: 2.125141213089055
      right_wrist_3: -5.274281688277068e-14
grasps:
  - holders:
      - {robot: robot_a, frame: tool0_a}
      - {robot: robot_b, frame: tool0_left}
    mass: 6.0   # kg, its weight shared by the two holders in verification and the FD dynamics (the paper: 9 kg max)
    form: rigid
obstacles:
  map: ../maps/room.bt
  floor: 0.0
  self_filter: 0.05
ocp:
  intervals: 40
  cost: time_and_effort
  effort_weight: 1.0e-8
  obstacle_margin: 0.03
