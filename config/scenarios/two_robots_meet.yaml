# Robot A and robot B, facing each other 2.6 m apart, each reach into the space between them:
# their platforms close in, and the inter-robot spheres (one hull each) keep them apart. Not yet
# the cooperative panel (no grasp constraints in the OCP so far): two independent tasks.
name: two_robots_meet
robots:
  - description: ../robots/robot_a.yaml
    start: home
    waypoints:
      - - frame: tool0_a
          position: [1.50, 0.00, 1.00]
  - description: ../robots/robot_b.yaml
    start:                       # robot B's home, with its platform at x = 2.6 m turned to face A
      base_x: 2.6
      base_y: 0.0
      base_yaw: 3.141592653589793
      left_shoulder_pan: 0.0
      left_shoulder_lift: -1.570796326794897
      left_elbow: -1.570796326794897
      left_wrist_1: 3.141592653589793
      left_wrist_2: -1.570796326794897
      left_wrist_3: 0.0
      right_shoulder_pan: 3.141592653589793
      right_shoulder_lift: -1.570796326794897
      right_elbow: 1.570796326794897
      right_wrist_1: 0.0
      right_wrist_2: 1.570796326794897
      right_wrist_3: 0.0
    waypoints:
      - - frame: tool0_left
          position: [1.30, -0.30, 0.90]
        - frame: tool0_right
          position: [1.30, 0.30, 0.90]
ocp:
  intervals: 40
  cost: time_and_effort
  effort_weight: 1.0e-8
