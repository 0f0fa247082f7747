# The robot specification: the two robots of Tandem, robot A and robot B.
#
# tools/make_robots.py reads this file and writes config/robots/robot_{a,b}.{urdf,yaml} from it
# (run it after any change here; the test config.make_robots_up_to_date fails until you do).
# test/config/test_robot_urdfs.py checks the generated files against values written out from
# this file by hand, not read from it, so that a wrong generator cannot agree with itself.
#
# What is the paper's and what is ours. Hierholz, Gienger and Sawodny give only the structure:
#   - robot A: one 6-DOF arm on a telescopic (vertical prismatic) axis on an omnidirectional
#     platform, 10 DOF;
#   - robot B: two 6-DOF arms side by side on the platform, at 45 degrees, 15 DOF;
#   - the platform moves as x, y (prismatic) and yaw (revolute) joints;
#   - the collision spheres of its Fig. 3 and 4 (counts in `collision:` below).
# Every number below is our choice. The arms are Universal Robots' UR5e (robot A) and UR3e
# (robot B) with UR's published standard DH parameters, link masses and centres of mass, so that
# the models behave like real robots; platform, lift and gripper are sized to match them.
#
# Units: m, kg, s, rad, N, N m. An angle may be written as a multiple of pi: pi, 2pi, pi/2, -pi/4.
# Joint and link names (base_x, lift, shoulder_pan ... wrist_3, tool0_a, ...) are the generator's;
# the URDF headers list them.

platform:                       # both robots
  body:                         # a box, the base_link origin on the floor below its centre
    size: [0.80, 0.60, 0.40]    # length (x), width (y), height (z)
    bottom: 0.10                # height of the box's bottom above the floor (wheels below)
    mass: 80.0
  wheels:                       # four cylinders, axes along y, fixed to base_link
    radius: 0.10
    width: 0.08
    mass: 2.0                   # each, in addition to the body's mass
    centres:                    # (x, y) of each wheel's centre in base_link, at z = radius
      - {name: wheel_fl, xy: [0.28, 0.24]}
      - {name: wheel_fr, xy: [0.28, -0.24]}
      - {name: wheel_rl, xy: [-0.28, 0.24]}
      - {name: wheel_rr, xy: [-0.28, -0.24]}
  joints:                       # base_x, base_y along world x, y; base_yaw about z
    xy_limit: 10.0              # base_x, base_y within [-xy_limit, xy_limit]
    yaw_limit: 2pi              # base_yaw within [-yaw_limit, yaw_limit]
    velocity: 1.0               # m/s for x and y, rad/s for yaw
    acceleration: 1.0           # m/s^2, rad/s^2 (robot YAML: URDF has no acceleration limits)
    effort_xy: 1000.0           # N
    effort_yaw: 500.0           # N m

tool:
  length: 0.10                  # each TCP frame this far beyond its flange, along flange z

robot_a:                        # platform + telescopic lift + UR5e, 10 DOF; TCP tool0_a
  arm:                          # every arm joint rotates about its own z axis
    label: UR5e
    dh:                         # standard DH, joints 1-6
      d: [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996]
      a: [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0]
      alpha: [pi/2, 0.0, 0.0, pi/2, -pi/2, 0.0]
    masses: [3.761, 8.058, 2.846, 1.37, 1.3, 0.365]
    # centre of mass of link i in DH frame i (UR's published values)
    centres_of_mass:
      - [0.0, -0.02561, 0.00193]
      - [0.2125, 0.0, 0.11336]
      - [0.15, 0.0, 0.0265]
      - [0.0, -0.0018, 0.01634]
      - [0.0, 0.0018, 0.01634]
      - [0.0, 0.0, -0.001159]
    position_limit: 2pi         # every joint within [-position_limit, position_limit]
    velocity: [3.14, 3.14, 3.14, 3.14, 3.14, 3.14]
    effort: [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
    acceleration: 10.0          # every joint, rad/s^2 (robot YAML)
    geometry:                   # the link cylinders (visual and collision shapes, inertias)
      radius: 0.06              # shoulder, upper arm, forearm
      wrist_radius: 0.045       # wrists 1-3
      upper_offset: 0.138       # upper-arm tube off the joint-2 axis origin (UR's shoulder offset)
      fore_offset: 0.007        # forearm tube off the joint-3 axis origin (0.138 - 0.131)
  lift:                         # `lift`: prismatic along base_link z; the arm sits on its carriage
    origin: [0.20, 0.0, 0.50]   # the carriage (arm base) at stroke 0, in base_link
    range: [0.0, 0.60]
    velocity: 0.30
    acceleration: 1.0           # m/s^2 (robot YAML)
    effort: 1000.0
    mass: 10.0                  # the moving stage, one rigid column
    column_radius: 0.07
    column_length: 0.60         # the full stroke, hanging below the carriage
  # Collision-free home, also the test's collision check configuration (q = 0 is not: it
  # stretches the arm backwards through the platform's spheres): lift at mid stroke, arm facing
  # forward, upper arm up, forearm forward, tool pointing down.
  home: {base_x: 0.0, base_y: 0.0, base_yaw: 0.0, lift: 0.30, shoulder_pan: pi,
         shoulder_lift: -pi/2, elbow: pi/2, wrist_1: -pi/2, wrist_2: -pi/2, wrist_3: 0.0}

robot_b:                        # platform + two UR3e at 45 degrees, 15 DOF; TCPs tool0_left, _right
  arm:                          # both arms, as robot A's
    label: UR3e
    dh:                         # UR's standard DH, masses and centres of mass
      d: [0.15185, 0.0, 0.0, 0.13105, 0.08535, 0.0921]
      a: [0.0, -0.24355, -0.2132, 0.0, 0.0, 0.0]
      alpha: [pi/2, 0.0, 0.0, pi/2, -pi/2, 0.0]
    masses: [1.98, 3.4445, 1.437, 0.871, 0.805, 0.261]
    centres_of_mass:
      - [0.0, -0.02, 0.0]
      - [0.13, 0.0, 0.1157]
      - [0.05, 0.0, 0.0238]
      - [0.0, 0.0, 0.01]
      - [0.0, 0.0, 0.01]
      - [0.0, 0.0, -0.02]
    position_limit: 2pi
    velocity: [3.14, 3.14, 3.14, 6.28, 6.28, 6.28]
    effort: [56.0, 56.0, 28.0, 12.0, 12.0, 12.0]
    acceleration: 15.0
    geometry:
      radius: 0.045
      wrist_radius: 0.035
      upper_offset: 0.120
      fore_offset: 0.027        # 0.120 - 0.093
  # Arm bases on the platform's top, each rolled about the platform x axis so that its z axis
  # tilts outward, away from the centreline: the left arm (y > 0) by -45 degrees, its z axis
  # (0, +0.707, 0.707); the right arm by +45 degrees.
  mounts:
    left: {xyz: [0.15, 0.20, 0.50], roll: -pi/4}
    right: {xyz: [0.15, -0.20, 0.50], roll: pi/4}
  # Home, mirror-symmetric about the platform's xz plane: upper arms along the tilted base z,
  # forearms forward, TCPs pointing forward (+x). A UR arm is not its own mirror image, so the
  # two arms are on different inverse kinematics branches. Joints shoulder_pan ... wrist_3.
  home:
    base_x: 0.0
    base_y: 0.0
    base_yaw: 0.0
    left: [0.0, -pi/2, -pi/2, pi, -pi/2, 0.0]
    right: [pi, -pi/2, pi/2, 0.0, pi/2, 0.0]

# Collision spheres (robot YAML). The layout is the generator's, after the paper's Fig. 3 and 4:
# self-collision: the platform body 2 spheres, each wheel 1, each arm 6, the lift column 6 along
# its full length; inter-robot: one large sphere per platform. Self-collision pairs left out:
# wrist-elbow, shoulder-elbow, shoulder-platform (the wheels are the platform's), and spheres on
# the same or adjacent bodies. Radii enclose the link cylinders, rounded up.
collision:
  platform_sphere_depth: 0.25   # the body spheres' centres below its top face (not at its centre,
                                # so less of them bulges above the top; the floor takes the rest)
  upper_arm_start: 0.15         # the share of the upper-arm tube the shoulder sphere covers
