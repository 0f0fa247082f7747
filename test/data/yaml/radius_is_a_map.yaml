# robot_a.yaml with a map where the first sphere's radius belongs.
# Spheres: platform body 2, each wheel 1, lift column 6, arm 6 (paper, Fig. 3);
# inter-robot: 1 large sphere on the platform (paper, Fig. 4).
# Platform efforts (URDF): 1000 N for x, y, 500 N m for yaw (our choice); wheels 2 kg each.
# Home: lift at mid stroke, arm turned to face forward (shoulder_pan = pi), upper arm up,
# forearm forward, tool pointing down; TCP at (0.692, 0.133, 1.188) in base_link.
#
name: robot_a
urdf: ../../../config/robots/robot_a.urdf
tcp_frames: [tool0_a]
# Joints the FD model (paper eq. 9) drives by acceleration, as an integrator chain; the
# others are driven by torque through the forward dynamics.
platform_joints: [base_x, base_y, base_yaw]

# One entry per non-fixed URDF joint, m/s^2 (prismatic) or rad/s^2 (revolute), the spec.
acceleration_limits:
  base_x: 1.0
  base_y: 1.0
  base_yaw: 1.0
  lift: 1.0
  shoulder_pan: 10.0
  shoulder_lift: 10.0
  elbow: 10.0
  wrist_1: 10.0
  wrist_2: 10.0
  wrist_3: 10.0

# Home pose (every non-fixed joint, m or rad). Collision-free; test/config checks it.
# q = 0 is NOT collision-free: UR arms at q = 0 stretch horizontally backwards at
# shoulder height, i.e. through the platform spheres (which reach z = 0.69).
home:
  base_x: 0.0
  base_y: 0.0
  base_yaw: 0.0
  lift: 0.3
  shoulder_pan: 3.141592653589793
  shoulder_lift: -1.570796326794897
  elbow: 1.570796326794897
  wrist_1: -1.570796326794897
  wrist_2: -1.570796326794897
  wrist_3: 0.0

# Collision spheres: {center: [x, y, z] (m, in the frame of `link`), radius: m}.
# Self-collision pairs are all pairs of groups except groups on the same body or on
# parent/child bodies (bodies = links merged by fixed joints; the loader drops those)
# and the excluded_pairs below. Platform: the two sphere centres sit 0.25 m below the
# top face (not at the box centre) so the cap above the top is lower; the floor takes
# the bulge below. Arm spheres (6 per arm) cover the link tubes, the shoulder and elbow
# hubs (spheres centred on the joint axes, valid for any joint angle) and the wrist;
# the joint-1 housing is only partly covered and the gripper not at all (paper: only
# the spheres needed for the possible collisions are kept).
collision:
  self:
    groups:
      - name: platform              # 2 spheres, each enclosing one half (0.4 x 0.6 x 0.4) of the body box
        link: base_link
        spheres:
          - {center: [0.2, 0.0, 0.25], radius: {r: 0.44}}
          - {center: [-0.2, 0.0, 0.25], radius: 0.44}
      - name: wheel_fl              # encloses the wheel cylinder
        link: wheel_fl
        spheres:
          - {center: [0.0, 0.0, 0.0], radius: 0.11}
      - name: wheel_fr              # encloses the wheel cylinder
        link: wheel_fr
        spheres:
          - {center: [0.0, 0.0, 0.0], radius: 0.11}
      - name: wheel_rl              # encloses the wheel cylinder
        link: wheel_rl
        spheres:
          - {center: [0.0, 0.0, 0.0], radius: 0.11}
      - name: wheel_rr              # encloses the wheel cylinder
        link: wheel_rr
        spheres:
          - {center: [0.0, 0.0, 0.0], radius: 0.11}
      - name: lift                  # 6 spheres along the full 0.6 m column below the carriage
        link: lift_link
        spheres:
          - {center: [0.0, 0.0, -0.05], radius: 0.09}
          - {center: [0.0, 0.0, -0.15], radius: 0.09}
          - {center: [0.0, 0.0, -0.25], radius: 0.09}
          - {center: [0.0, 0.0, -0.35], radius: 0.09}
          - {center: [0.0, 0.0, -0.45], radius: 0.09}
          - {center: [0.0, 0.0, -0.55], radius: 0.09}
      - name: shoulder              # shoulder hub, centred on the joint-2 axis
        link: shoulder_link
        spheres:
          - {center: [0.0, -0.069, 0.1625], radius: 0.145}
      - name: upper_arm             # upper-arm tube; 2nd sphere on the joint-3 axis covers the elbow hub
        link: upper_arm_link
        spheres:
          - {center: [-0.1966, 0.0, 0.138], radius: 0.15}
          - {center: [-0.425, 0.0, 0.0875], radius: 0.15}
      - name: elbow                 # forearm tube (forearm_link: the link the elbow joint moves)
        link: forearm_link
        spheres:
          - {center: [-0.1431, 0.0, 0.007], radius: 0.105}
          - {center: [-0.3091, 0.0, 0.007], radius: 0.105}
      - name: wrist                 # wrist 1 top, wrist 2, wrist 3 up to the flange (any q5, q6)
        link: wrist_2_link
        spheres:
          - {center: [0.0, 0.0498, 0.0498], radius: 0.12}
    # paper: wrist-elbow, shoulder-elbow and shoulder-platform collisions cannot happen
    # (the wheels belong to the platform). Same/adjacent bodies are excluded by the loader.
    excluded_pairs:
      - [wrist, elbow]
      - [shoulder, elbow]
      - [shoulder, platform]
      - [shoulder, wheel_fl]
      - [shoulder, wheel_fr]
      - [shoulder, wheel_rl]
      - [shoulder, wheel_rr]
  inter_robot:
    groups:
      - name: hull                  # one large sphere enclosing platform body and wheels
        link: base_link
        spheres:
          - {center: [0.0, 0.0, 0.3], radius: 0.55}
