#!/usr/bin/env python3
"""Generate the Tandem robot models from the robot spec (config/robots/spec/robots.yaml).

Writes, deterministically:
  config/robots/robot_a.urdf   robot A: platform + telescopic lift + UR5e-like arm (10 DOF)
  config/robots/robot_b.urdf   robot B: platform + two UR3e-like arms at 45 deg (15 DOF)
  config/robots/robot_a.yaml   acceleration limits, home pose, collision spheres of robot A
  config/robots/robot_b.yaml   the same for robot B

Usage:
  python3 tools/make_robots.py            rewrite the four files
  python3 tools/make_robots.py --check    exit 1 if a committed file differs from the output
  (--spec FILE reads another spec; exit status 2 and the field named for a bad one)

Python 3.8+ with PyYAML (Debian's python3-yaml, or the .venv of scripts/setup.sh).
The spec holds the robots' numbers; this script holds the conventions below, the names of
joints and links, and how the collision spheres are laid out.

Kinematic convention (so that URDF forward kinematics equals the standard DH product
  T = prod_i Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),   theta_i = q_i
exactly): URDF joint i rotates about its own z axis; its origin, relative to the link of
joint i-1, is the constant part of DH step i-1, Tz(d_{i-1}) Tx(a_{i-1}) Rx(alpha_{i-1}),
i.e. xyz = (a_{i-1}, 0, d_{i-1}), rpy = (alpha_{i-1}, 0, 0); joint 1 sits on the arm base
with identity origin, and the fixed `flange` joint carries Tz(d6) Tx(a6) Rx(alpha6).
Hence the URDF frame of arm link i is DH frame i-1 rotated by theta_i about z, and a point
p given in DH frame i (e.g. UR's published centre of mass) is, in the URDF link frame,
Tz(d_i) Tx(a_i) Rx(alpha_i) * p.
"""

import argparse
import math
import os
import re
import sys

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT_DIR = os.path.join(ROOT, "config", "robots")
SPEC = os.path.join(OUT_DIR, "spec", "robots.yaml")
PI = math.pi

# ----------------------------------------------------------------------------------------
# The spec (config/robots/spec/robots.yaml)
# ----------------------------------------------------------------------------------------
PLATFORM_JOINTS = ["base_x", "base_y", "base_yaw"]
ARM_JOINTS = ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"]
ARM_LINKS = ["shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link",
             "wrist_2_link", "wrist_3_link"]


class SpecError(Exception):
    pass


class Spec:
    """The spec file's fields by dotted path; SpecError names the path of a missing, malformed
    or unknown one."""

    def __init__(self, path):
        with open(path, encoding="utf-8") as f:
            self.root = yaml.safe_load(f)
        self.read = set()

    def field(self, path):
        self.read.add(path)
        node = self.root
        for key in path.split("."):
            if not isinstance(node, dict) or key not in node:
                raise SpecError("field '%s' missing" % path)
            node = node[key]
        return node

    def seq(self, path, n, value=None):
        value = self.field(path) if value is None else value
        if not isinstance(value, list) or len(value) != n:
            raise SpecError("field '%s': expected a sequence of %d, got %r" % (path, n, value))
        return value

    def num(self, path, value=None):
        """A finite number, or an angle written as a multiple of pi (pi, 2pi, pi/2, -pi/4)."""
        value = self.field(path) if value is None else value
        if isinstance(value, str):
            m = re.fullmatch(r"(-?)(\d*)pi(?:/(\d+))?", value.strip())
            if not m:
                raise SpecError("field '%s': expected a number or a multiple of pi, got %r"
                                % (path, value))
            x = float(m.group(2)) * PI if m.group(2) else PI
            x = x / int(m.group(3)) if m.group(3) else x
            return -x if m.group(1) else x
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(value):
            raise SpecError("field '%s': expected a finite number, got %r" % (path, value))
        return float(value)

    def nums(self, path, n, value=None):
        value = self.seq(path, n, value)
        return [self.num("%s[%d]" % (path, i), v) for i, v in enumerate(value)]

    def check_all_read(self, node=None, prefix=""):
        """SpecError for a key nothing read (a typo must not pass silently)."""
        for key, value in (self.root if node is None else node).items():
            path = prefix + str(key)
            if path in self.read:
                continue
            if not isinstance(value, dict) or not any(r.startswith(path + ".") for r in self.read):
                raise SpecError("field '%s' is not a field of the spec" % path)
            self.check_all_read(value, path + ".")


def arm_type(spec, robot):
    p = robot + ".arm."
    return {
        "label": str(spec.field(p + "label")),
        "d": spec.nums(p + "dh.d", 6),
        "a": spec.nums(p + "dh.a", 6),
        "alpha": spec.nums(p + "dh.alpha", 6),
        "mass": spec.nums(p + "masses", 6),
        "com": [tuple(spec.nums("%scentres_of_mass[%d]" % (p, i), 3, c))
                for i, c in enumerate(spec.seq(p + "centres_of_mass", 6))],
        "position_limit": spec.num(p + "position_limit"),
        "velocity": spec.nums(p + "velocity", 6),
        "effort": spec.nums(p + "effort", 6),
        "acceleration": spec.num(p + "acceleration"),
        "radius": spec.num(p + "geometry.radius"),
        "wrist_radius": spec.num(p + "geometry.wrist_radius"),
        "upper_offset": spec.num(p + "geometry.upper_offset"),
        "fore_offset": spec.num(p + "geometry.fore_offset"),
    }


def load_spec(path):
    """The generator's tables, from the spec file."""
    spec = Spec(path)
    wheels = {}
    for i, w in enumerate(spec.field("platform.wheels.centres")):
        where = "platform.wheels.centres[%d]" % i
        if not isinstance(w, dict) or "name" not in w:
            raise SpecError("field '%s.name' missing" % where)
        if set(w) - {"name", "xy"}:
            raise SpecError("field '%s': only name and xy, got %s" % (where, sorted(w)))
        wheels[str(w["name"])] = tuple(spec.nums(where + ".xy", 2, w.get("xy")))
    platform = {
        "body_size": tuple(spec.nums("platform.body.size", 3)),
        "body_bottom": spec.num("platform.body.bottom"),  # the origin is on the floor
        "body_mass": spec.num("platform.body.mass"),
        "wheel_radius": spec.num("platform.wheels.radius"),
        "wheel_width": spec.num("platform.wheels.width"),
        "wheel_mass": spec.num("platform.wheels.mass"),  # each, extra to the body
        "wheels": wheels,
        "xy_limit": spec.num("platform.joints.xy_limit"),
        "yaw_limit": spec.num("platform.joints.yaw_limit"),
        "velocity": spec.num("platform.joints.velocity"),  # m/s for x, y; rad/s for yaw
        "effort_xy": spec.num("platform.joints.effort_xy"),
        "effort_yaw": spec.num("platform.joints.effort_yaw"),
        "acceleration": spec.num("platform.joints.acceleration"),  # robot YAML
    }
    lift = {k: spec.num("robot_a.lift." + k) for k in
            ("velocity", "effort", "mass", "column_radius", "column_length", "acceleration")}
    lift["origin"] = tuple(spec.nums("robot_a.lift.origin", 3))
    lift["range"] = tuple(spec.nums("robot_a.lift.range", 2))
    sides = ("left", "right")
    tables = {
        "PLATFORM": platform,
        "LIFT": lift,
        "UR5E": arm_type(spec, "robot_a"),
        "UR3E": arm_type(spec, "robot_b"),
        "TOOL_LENGTH": spec.num("tool.length"),
        "PLATFORM_SPHERE_DEPTH": spec.num("collision.platform_sphere_depth"),
        "UPPER_ARM_START": spec.num("collision.upper_arm_start"),
        "B_MOUNTS": {s: (tuple(spec.nums("robot_b.mounts.%s.xyz" % s, 3)),
                         spec.num("robot_b.mounts.%s.roll" % s)) for s in sides},
        "HOME_A": {j: spec.num("robot_a.home." + j)
                   for j in PLATFORM_JOINTS + ["lift"] + ARM_JOINTS},
        "HOME_B": {j: spec.num("robot_b.home." + j) for j in PLATFORM_JOINTS},
        "HOME_B_ARM": {s: spec.nums("robot_b.home." + s, 6) for s in sides},
    }
    spec.check_all_read()
    return tables


# The tables the generator reads, set from the spec by use_spec().
PLATFORM = LIFT = UR5E = UR3E = None
TOOL_LENGTH = None
PLATFORM_SPHERE_DEPTH = None  # below the body's top face
UPPER_ARM_START = None  # of the upper-arm tube, in the shoulder sphere
B_MOUNTS = None  # robot B's arm bases: (xyz, roll about the platform x axis)
HOME_A = HOME_B = HOME_B_ARM = None


def use_spec(path):
    global PLATFORM, LIFT, UR5E, UR3E, TOOL_LENGTH, PLATFORM_SPHERE_DEPTH, UPPER_ARM_START
    global B_MOUNTS, HOME_A, HOME_B, HOME_B_ARM
    t = load_spec(path)
    PLATFORM, LIFT, UR5E, UR3E = t["PLATFORM"], t["LIFT"], t["UR5E"], t["UR3E"]
    TOOL_LENGTH = t["TOOL_LENGTH"]
    PLATFORM_SPHERE_DEPTH, UPPER_ARM_START = t["PLATFORM_SPHERE_DEPTH"], t["UPPER_ARM_START"]
    B_MOUNTS, HOME_A, HOME_B, HOME_B_ARM = t["B_MOUNTS"], t["HOME_A"], t["HOME_B"], t["HOME_B_ARM"]


# ----------------------------------------------------------------------------------------
# Small helpers
# ----------------------------------------------------------------------------------------
def fmt(x, digits=15):
    """Deterministic number text: rounded to `digits` decimals, integers without ".0"."""
    v = round(float(x), digits)
    if v == 0.0:
        v = 0.0  # no "-0.0"
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return repr(v)


def yfmt(x, digits=15):
    """Number text for YAML: always a float literal (1.0, not 1)."""
    v = round(float(x), digits)
    return repr(v if v != 0.0 else 0.0)


def vec(v, digits=15):
    return " ".join(fmt(x, digits) for x in v)


def mat_vec(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]


def dh_fixed_point(d, a, alpha, p):
    """Tz(d) Tx(a) Rx(alpha) * p."""
    r = mat_vec(rot_x(alpha), p)
    return [r[0] + a, r[1], r[2] + d]


def ceil_to(x, step=0.005):
    return math.ceil(x / step - 1e-9) * step


def cylinder_inertia(m, r, length, axis):
    """Solid cylinder about its centre of mass; axis in 'xyz'. Returns (ixx, iyy, izz)."""
    ia = 0.5 * m * r * r
    ir = m * (3.0 * r * r + length * length) / 12.0
    return tuple(ia if k == axis else ir for k in "xyz")


def box_inertia(m, size):
    x, y, z = size
    return (m * (y * y + z * z) / 12.0, m * (x * x + z * z) / 12.0, m * (x * x + y * y) / 12.0)


def axis_of(p0, p1):
    d = [p1[i] - p0[i] for i in range(3)]
    nz = [i for i in range(3) if abs(d[i]) > 1e-12]
    if len(nz) != 1:
        raise ValueError("cylinders must be axis-aligned: %r -> %r" % (p0, p1))
    return "xyz"[nz[0]], abs(d[nz[0]])


# Primitives: ("box", centre, size) | ("cyl", p0, p1, radius) | ("sphere", centre, radius)
def geometry_xml(kind, prim, material):
    out = []
    if prim[0] == "box":
        _, c, size = prim
        origin = '<origin xyz="%s" rpy="0 0 0"/>' % vec(c)
        geom = '<box size="%s"/>' % vec(size)
    elif prim[0] == "cyl":
        _, p0, p1, r = prim
        ax, length = axis_of(p0, p1)
        c = [(p0[i] + p1[i]) / 2.0 for i in range(3)]
        rpy = {"x": (0.0, PI / 2, 0.0), "y": (PI / 2, 0.0, 0.0), "z": (0.0, 0.0, 0.0)}[ax]
        origin = '<origin xyz="%s" rpy="%s"/>' % (vec(c), vec(rpy))
        geom = '<cylinder radius="%s" length="%s"/>' % (fmt(r), fmt(length))
    else:
        _, c, r = prim
        origin = '<origin xyz="%s" rpy="0 0 0"/>' % vec(c)
        geom = '<sphere radius="%s"/>' % fmt(r)
    out.append("    <%s>" % kind)
    out.append("      " + origin)
    out.append("      <geometry>%s</geometry>" % geom)
    if kind == "visual":
        out.append('      <material name="%s"/>' % material)
    out.append("    </%s>" % kind)
    return out


class Urdf:
    def __init__(self, name, header):
        self.name = name
        self.lines = ['<?xml version="1.0"?>', "<!--"]
        self.lines += ["  " + h if h else "" for h in header]
        self.lines += ["-->", '<robot name="%s">' % name]
        for mat, rgba in (("grey", "0.6 0.6 0.6 1"), ("dark", "0.2 0.2 0.2 1"),
                          ("blue", "0.2 0.4 0.8 1"), ("orange", "0.9 0.5 0.1 1"),
                          ("black", "0.05 0.05 0.05 1")):
            self.lines.append('  <material name="%s"><color rgba="%s"/></material>' % (mat, rgba))

    def comment(self, text):
        self.lines.append("")
        self.lines.append("  <!-- %s -->" % text)

    def link(self, name, mass=None, com=(0, 0, 0), inertia=None, prims=(), material="grey"):
        if mass is None and not prims:
            self.lines.append('  <link name="%s"/>' % name)
            return
        self.lines.append('  <link name="%s">' % name)
        if mass is not None:
            ixx, iyy, izz = inertia
            self.lines += [
                "    <inertial>",
                '      <origin xyz="%s" rpy="0 0 0"/>' % vec(com),
                '      <mass value="%s"/>' % fmt(mass),
                '      <inertia ixx="%s" ixy="0" ixz="0" iyy="%s" iyz="0" izz="%s"/>'
                % (fmt(ixx), fmt(iyy), fmt(izz)),
                "    </inertial>",
            ]
        for p in prims:
            self.lines += geometry_xml("visual", p, material)
        for p in prims:
            self.lines += geometry_xml("collision", p, material)
        self.lines.append("  </link>")

    def joint(self, name, jtype, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=None,
              limit=None):
        self.lines.append('  <joint name="%s" type="%s">' % (name, jtype))
        self.lines.append('    <parent link="%s"/>' % parent)
        self.lines.append('    <child link="%s"/>' % child)
        self.lines.append('    <origin xyz="%s" rpy="%s"/>' % (vec(xyz), vec(rpy)))
        if axis is not None:
            self.lines.append('    <axis xyz="%s"/>' % vec(axis))
        if limit is not None:
            lo, hi, vel, eff = limit
            self.lines.append('    <limit lower="%s" upper="%s" velocity="%s" effort="%s"/>'
                              % (fmt(lo), fmt(hi), fmt(vel), fmt(eff)))
        self.lines.append("  </joint>")

    def text(self):
        text = "\n".join(self.lines + ["</robot>", ""])
        body = text.split("<!--")
        if any("--" in c.split("-->")[0] for c in body[1:]):
            raise ValueError("'--' is not allowed inside an XML comment")
        return text


# ----------------------------------------------------------------------------------------
# Model pieces
# ----------------------------------------------------------------------------------------
def add_platform(u):
    p = PLATFORM
    lx, ly, lz = p["body_size"]
    zc = p["body_bottom"] + lz / 2.0
    u.comment("Platform: x, y, yaw joints (virtual links base_x_link, base_y_link carry no mass)")
    u.link("world")
    xy = p["xy_limit"]
    u.joint("base_x", "prismatic", "world", "base_x_link", axis=(1, 0, 0),
            limit=(-xy, xy, p["velocity"], p["effort_xy"]))
    u.link("base_x_link")
    u.joint("base_y", "prismatic", "base_x_link", "base_y_link", axis=(0, 1, 0),
            limit=(-xy, xy, p["velocity"], p["effort_xy"]))
    u.link("base_y_link")
    u.joint("base_yaw", "revolute", "base_y_link", "base_link", axis=(0, 0, 1),
            limit=(-p["yaw_limit"], p["yaw_limit"], p["velocity"], p["effort_yaw"]))
    u.comment("Platform body: box %s m, bottom at z=%s, %s kg (origin on the floor)"
              % (vec(p["body_size"]), fmt(p["body_bottom"]), fmt(p["body_mass"])))
    u.link("base_link", p["body_mass"], (0, 0, zc), box_inertia(p["body_mass"], p["body_size"]),
           [("box", (0, 0, zc), p["body_size"])], "grey")
    r, w, m = p["wheel_radius"], p["wheel_width"], p["wheel_mass"]
    u.comment("Wheels: cylinders r=%s, width %s, axis along y, %s kg each (extra to the body)"
              % (fmt(r), fmt(w), fmt(m)))
    for name, (x, y) in p["wheels"].items():
        u.joint(name + "_joint", "fixed", "base_link", name, xyz=(x, y, r))
        u.link(name, m, (0, 0, 0), cylinder_inertia(m, r, w, "y"),
               [("cyl", (0, -w / 2, 0), (0, w / 2, 0), r)], "black")


def arm_link_prims(arm, i):
    """Visual/collision primitives of arm link i (0-based) in its URDF link frame."""
    d, a = arm["d"], arm["a"]
    R, Rw = arm["radius"], arm["wrist_radius"]
    ou, of = arm["upper_offset"], arm["fore_offset"]
    if i == 0:  # base housing + joint-1 motor, along the joint-1 axis
        return [("cyl", (0, 0, 0), (0, 0, d[0]), R)]
    if i == 1:  # shoulder (joint-2) hub along z, upper-arm tube along x at z = ou
        return [("cyl", (0, 0, -R), (0, 0, ou), R), ("cyl", (0, 0, ou), (a[1], 0, ou), R)]
    if i == 2:  # elbow (joint-3) hub along z, forearm tube along x at z = of
        return [("cyl", (0, 0, of), (0, 0, ou + R / 2), R), ("cyl", (0, 0, of), (a[2], 0, of), R)]
    if i == 3:  # wrist 1: from the forearm tube plane to the joint-5 axis
        return [("cyl", (0, 0, of), (0, 0, d[3]), Rw)]
    if i == 4:  # wrist 2: along the joint-5 axis up to the joint-6 axis
        return [("cyl", (0, 0, -Rw), (0, 0, d[4]), Rw)]
    return [("cyl", (0, 0, 0), (0, 0, d[5]), Rw)]  # wrist 3, ends at the flange


def arm_link_inertial(arm, i):
    """(mass, com in URDF link frame, principal moments about the com, axis-aligned)."""
    d, a, al = arm["d"], arm["a"], arm["alpha"]
    m = arm["mass"][i]
    com = dh_fixed_point(d[i], a[i], al[i], arm["com"][i])
    # solid cylinder along the link: the segment from the link frame to DH frame i
    # (a_i, 0, d_i) -- always along x or z of the URDF link frame
    if abs(a[i]) > 0.0:
        axis, length, r = "x", abs(a[i]), arm["radius"]
    else:
        axis, length = "z", d[i]
        r = arm["radius"] if i < 3 else arm["wrist_radius"]
    return m, com, cylinder_inertia(m, r, length, axis)


def add_arm(u, arm, parent, prefix, flange, tool, material):
    d, a, al = arm["d"], arm["a"], arm["alpha"]
    u.comment("%s-like arm (standard DH d=%s a=%s alpha=%s); joint i origin = "
              "Tz(d_i-1) Tx(a_i-1) Rx(alpha_i-1)"
              % (arm["label"], vec(d, 6), vec(a, 6), vec(al, 6)))
    prev = parent
    for i in range(6):
        if i == 0:
            xyz, rpy = (0, 0, 0), (0, 0, 0)
        else:
            xyz, rpy = (a[i - 1], 0, d[i - 1]), (al[i - 1], 0, 0)
        link = prefix + ARM_LINKS[i]
        u.joint(prefix + ARM_JOINTS[i], "revolute", prev, link, xyz=xyz, rpy=rpy, axis=(0, 0, 1),
                limit=(-arm["position_limit"], arm["position_limit"], arm["velocity"][i],
                       arm["effort"][i]))
        m, com, inertia = arm_link_inertial(arm, i)
        u.link(link, m, com, inertia, arm_link_prims(arm, i), material)
        prev = link
    u.comment("flange = DH frame 6; %s is %s m beyond it along flange z (gripper, massless "
              "placeholder geometry on the flange link)" % (tool, fmt(TOOL_LENGTH)))
    u.joint(prefix + "flange_joint", "fixed", prev, flange, xyz=(a[5], 0, d[5]), rpy=(al[5], 0, 0))
    g = 0.8 * arm["wrist_radius"]
    u.link(flange, prims=[("cyl", (0, 0, 0), (0, 0, TOOL_LENGTH), g)], material="dark")
    u.joint(tool + "_joint", "fixed", flange, tool, xyz=(0, 0, TOOL_LENGTH))
    u.link(tool)


def lift_prims():
    L, r = LIFT["column_length"], LIFT["column_radius"]
    return [("cyl", (0, 0, -L), (0, 0, 0), r)]


def build_robot_a():
    p, l = PLATFORM, LIFT
    header = [
        "Robot A of Tandem: omnidirectional platform + telescopic lift + UR5e-like arm, 10 DOF.",
        "GENERATED by tools/make_robots.py from config/robots/spec/robots.yaml; do not edit by",
        "hand, change the spec or the script and run `python3 tools/make_robots.py`.",
        "",
        "Joints: base_x, base_y (prismatic), base_yaw (revolute), lift (prismatic along",
        "base_link z), shoulder_pan ... wrist_3 (revolute, standard UR5e DH). TCP: tool0_a.",
        "Choices of note: platform efforts %s N (x, y), %s N m (yaw); four wheels of"
        % (fmt(p["effort_xy"]), fmt(p["effort_yaw"])),
        "%s kg each in addition to the %s kg body (platform total %s kg); lift column: the"
        % (fmt(p["wheel_mass"]), fmt(p["body_mass"]), fmt(p["body_mass"] + 4 * p["wheel_mass"])),
        "moving stage (lift_link, %s kg) is one rigid %s m column hanging below the arm"
        % (fmt(l["mass"]), fmt(l["column_length"])),
        "carriage (lift_link origin = arm base); retracted it reaches %s m below the floor in"
        % fmt(l["column_length"] - l["origin"][2]),
        "the visual model only (a real column telescopes in stages). Arm inertias: UR's",
        "published centres of mass, solid-cylinder inertias along each link. The gripper",
        "geometry on `flange` is massless.",
    ]
    u = Urdf("robot_a", header)
    add_platform(u)
    lo, hi = l["range"]
    u.comment("Telescopic lift at platform %s, stroke [%s, %s] m" % (vec(l["origin"]), fmt(lo), fmt(hi)))
    u.joint("lift", "prismatic", "base_link", "lift_link", xyz=l["origin"], axis=(0, 0, 1),
            limit=(lo, hi, l["velocity"], l["effort"]))
    L, r = l["column_length"], l["column_radius"]
    u.link("lift_link", l["mass"], (0, 0, -L / 2), cylinder_inertia(l["mass"], r, L, "z"),
           lift_prims(), "orange")
    add_arm(u, UR5E, "lift_link", "", "flange", "tool0_a", "blue")
    return u.text()


def build_robot_b():
    p = PLATFORM
    header = [
        "Robot B of Tandem: omnidirectional platform + two UR3e-like arms at 45 deg, 15 DOF.",
        "GENERATED by tools/make_robots.py from config/robots/spec/robots.yaml; do not edit by",
        "hand, change the spec or the script and run `python3 tools/make_robots.py`.",
        "",
        "Joints: base_x, base_y (prismatic), base_yaw (revolute), left_shoulder_pan ...",
        "left_wrist_3, right_shoulder_pan ... right_wrist_3 (revolute, standard UR3e DH).",
        "TCPs: tool0_left, tool0_right.",
        "Arm bases (fixed links left_arm_base / right_arm_base) on the platform top at",
        "x=+0.15, y=+-0.20, z=0.50, rolled OUTWARD by 45 deg about the platform x axis: the arm",
        "base z axis tilts away from the platform centreline, i.e. left (y=+0.20) roll -45 deg",
        "(its z axis = (0, +0.707, +0.707)), right (y=-0.20) roll +45 deg (z = (0, -0.707,",
        "+0.707)). Arm base x axis = platform x axis.",
        "Choices of note: platform efforts %s N (x, y), %s N m (yaw); four wheels of"
        % (fmt(p["effort_xy"]), fmt(p["effort_yaw"])),
        "%s kg each in addition to the %s kg body (platform total %s kg); massless arm base"
        % (fmt(p["wheel_mass"]), fmt(p["body_mass"]), fmt(p["body_mass"] + 4 * p["wheel_mass"])),
        "plates; arm inertias: UR's published centres of mass, solid-cylinder inertias along",
        "each link; massless gripper geometry on the flange links.",
    ]
    u = Urdf("robot_b", header)
    add_platform(u)
    for side in ("left", "right"):
        xyz, roll = B_MOUNTS[side]
        base = side + "_arm_base"
        u.comment("%s arm base: platform %s, roll %s deg (outward)" % (side, vec(xyz), fmt(math.degrees(roll))))
        u.joint(side + "_arm_mount", "fixed", "base_link", base, xyz=xyz, rpy=(roll, 0, 0))
        u.link(base, prims=[("cyl", (0, 0, -0.02), (0, 0, 0), UR3E["radius"] + 0.01)], material="dark")
        add_arm(u, UR3E, base, side + "_", side + "_flange", "tool0_" + side, "blue")
    return u.text()


# ----------------------------------------------------------------------------------------
# Robot YAML (collision spheres, acceleration limits, home)
# ----------------------------------------------------------------------------------------
def r4(x):
    return yfmt(x, 4)


def sph(c, r):
    return "{center: [%s], radius: %s}" % (", ".join(r4(v) for v in c), r4(r))


def platform_groups():
    p = PLATFORM
    lx, ly, lz = p["body_size"]
    top = p["body_bottom"] + lz
    depth = PLATFORM_SPHERE_DEPTH
    # two spheres, each enclosing one half (0.40 x 0.60 x 0.40) of the body box; centres
    # PLATFORM_SPHERE_DEPTH below the top face (not at the box centre, 0.20 below) so the
    # cap above the top face is lower (the floor takes the extra bulge at the bottom)
    rb = ceil_to(math.sqrt((lx / 4) ** 2 + (ly / 2) ** 2 + max(depth, lz - depth) ** 2), 0.01)
    groups = [("platform", "base_link", [((lx / 4, 0, top - depth), rb),
                                         ((-lx / 4, 0, top - depth), rb)],
               "2 spheres, each enclosing one half (%s x %s x %s) of the body box"
               % (fmt(lx / 2), fmt(ly), fmt(lz)))]
    rw = ceil_to(math.sqrt(p["wheel_radius"] ** 2 + (p["wheel_width"] / 2) ** 2), 0.01)
    for name in p["wheels"]:
        groups.append((name, name, [((0, 0, 0), rw)], "encloses the wheel cylinder"))
    return groups


def lift_group():
    L, r = LIFT["column_length"], LIFT["column_radius"]
    n, step = 6, L / 6
    rad = ceil_to(math.sqrt(r * r + (step / 2) ** 2), 0.01)
    spheres = [((0, 0, -(k + 0.5) * step), rad) for k in range(n)]
    return ("lift", "lift_link", spheres,
            "6 spheres along the full %s m column below the carriage" % fmt(L))


def cyl_far(c, p0, p1, r):
    """Largest distance from point c to a solid axis-aligned cylinder p0 -> p1 of radius r."""
    ax, _ = axis_of(p0, p1)
    k = "xyz".index(ax)
    radial = math.sqrt(sum((c[i] - p0[i]) ** 2 for i in range(3) if i != k))
    return max(math.hypot(e[k] - c[k], radial + r) for e in (p0, p1))


def arm_sphere_layout(arm):
    """The 6 arm spheres as (group, link index, centre in the URDF link frame, radius).

    shoulder (1, on shoulder_link): centred on the joint-2 axis, so it covers the shoulder
      hub and the first UPPER_ARM_START * |a2| of the upper-arm tube for every q2.
    upper_arm (2, on upper_arm_link): the tube middle, and one sphere centred on the
      joint-3 axis that covers the elbow hub (for every q3) and the end of the tube.
    elbow (2, on forearm_link = the link the elbow joint moves): the forearm tube.
    wrist (1, on wrist_2_link): wrist-1 top, wrist 2 and wrist 3 up to the flange; the
      flange lies on the joint-6 axis, so the cover is independent of q5 and q6.
    Radii enclose the assigned pieces of the link cylinders exactly, rounded up to 5 mm;
    the split point s1 of the upper-arm tube is chosen to equalise the two radii.
    """
    d, a = arm["d"], arm["a"]
    R, Rw = arm["radius"], arm["wrist_radius"]
    ou, of = arm["upper_offset"], arm["fore_offset"]
    s0 = UPPER_ARM_START * a[1]  # negative: the tube runs along -x
    # shoulder, in upper_arm_link coordinates (on the joint-2 axis), then in shoulder_link
    c_s = (0.0, 0.0, ou / 2)
    r_s = max(cyl_far(c_s, (0, 0, -R), (0, 0, ou), R), cyl_far(c_s, (0, 0, ou), (s0, 0, ou), R))
    # elbow hub (forearm_link piece (0,0,of)->(0,0,ou+R/2)) seen in upper_arm_link
    hub = ((a[1], 0, of), (a[1], 0, ou + R / 2))
    c_e = (a[1], 0.0, (of + ou + R / 2) / 2)

    def radii(s1):
        c1 = ((s0 + s1) / 2, 0.0, ou)
        r1 = cyl_far(c1, (s0, 0, ou), (s1, 0, ou), R)
        r2 = max(cyl_far(c_e, hub[0], hub[1], R), cyl_far(c_e, (s1, 0, ou), (a[1], 0, ou), R))
        return max(r1, r2), c1, r1, r2

    best = min((radii(a[1] * k / 200.0) + (k,) for k in range(int(200 * UPPER_ARM_START) + 1, 200)),
               key=lambda t: (round(t[0], 9), t[4]))
    _, c1, r1, r2, _ = best
    # forearm tube beyond the elbow-hub sphere (which covers about R of it)
    f0 = -R
    h = (a[2] - f0) / 4
    r_f = cyl_far((f0 + h, 0, of), (f0, 0, of), (f0 + 2 * h, 0, of), R)
    c_w = (0.0, d[5] / 2, d[4] / 2)
    r_w = math.hypot(d[4] / 2, d[5] / 2) + Rw
    return [
        ("shoulder", 0, (0.0, -c_s[2], d[0]), ceil_to(r_s)),
        ("upper_arm", 1, c1, ceil_to(r1)),
        ("upper_arm", 1, c_e, ceil_to(r2)),
        ("elbow", 2, (f0 + h, 0.0, of), ceil_to(r_f)),
        ("elbow", 2, (f0 + 3 * h, 0.0, of), ceil_to(r_f)),
        ("wrist", 4, c_w, ceil_to(r_w)),
    ]


GROUP_NOTES = {
    "shoulder": "shoulder hub, centred on the joint-2 axis",
    "upper_arm": "upper-arm tube; 2nd sphere on the joint-3 axis covers the elbow hub",
    "elbow": "forearm tube (forearm_link: the link the elbow joint moves)",
    "wrist": "wrist 1 top, wrist 2, wrist 3 up to the flange (any q5, q6)",
}


def arm_groups(arm, prefix):
    """6 spheres per arm: shoulder 1, upper_arm 2, elbow 2, wrist 1 (see arm_sphere_layout)."""
    groups = []
    for gname, li, c, r in arm_sphere_layout(arm):
        if not groups or groups[-1][0] != prefix + gname:
            groups.append((prefix + gname, prefix + ARM_LINKS[li], [], GROUP_NOTES[gname]))
        groups[-1][2].append((c, r))
    return groups


def yaml_groups(groups, indent):
    out = []
    sp = " " * indent
    for name, link, spheres, why in groups:
        out.append("%s- name: %s%s# %s" % (sp, name, " " * max(1, 22 - len(name)), why))
        out.append("%s  link: %s" % (sp, link))
        out.append("%s  spheres:" % sp)
        for c, r in spheres:
            out.append("%s    - %s" % (sp, sph(c, r)))
    return out


def inter_robot_group():
    p = PLATFORM
    lx, ly, lz = p["body_size"]
    zc = p["body_bottom"] + lz / 2.0
    r = ceil_to(math.sqrt((lx / 2) ** 2 + (ly / 2) ** 2 + (lz / 2) ** 2), 0.05)
    return [("hull", "base_link", [((0, 0, zc), r)],
             "one large sphere enclosing platform body and wheels")]


def build_yaml(name, header, joints_acc, home, groups, excluded):
    lines = ["# " + h if h else "#" for h in header]
    lines += [
        "name: %s" % name,
        "urdf: %s.urdf            # path relative to this file" % name,
        "tcp_frames: [%s]" % ", ".join(t for t in TCPS[name]),
        "# Joints the FD model (paper eq. 9) drives by acceleration, as an integrator chain; the",
        "# others are driven by torque through the forward dynamics.",
        "platform_joints: [base_x, base_y, base_yaw]",
        "",
        "# One entry per non-fixed URDF joint, m/s^2 (prismatic) or rad/s^2 (revolute), the spec.",
        "acceleration_limits:",
    ]
    for j, v in joints_acc:
        lines.append("  %s: %s" % (j, yfmt(v)))
    lines += [
        "",
        "# Home pose (every non-fixed joint, m or rad). Collision-free; test/config checks it.",
        "# q = 0 is NOT collision-free: UR arms at q = 0 stretch horizontally backwards at",
        "# shoulder height, i.e. through the platform spheres (which reach z = %s)."
        % fmt(PLATFORM["body_bottom"] + PLATFORM["body_size"][2] - PLATFORM_SPHERE_DEPTH
              + platform_groups()[0][2][0][1]),
        "home:",
    ]
    for j, _ in joints_acc:
        lines.append("  %s: %s" % (j, yfmt(home[j])))
    lines += [
        "",
        "# Collision spheres: {center: [x, y, z] (m, in the frame of `link`), radius: m}.",
        "# Self-collision pairs are all pairs of groups except groups on the same body or on",
        "# parent/child bodies (bodies = links merged by fixed joints; the loader drops those)",
        "# and the excluded_pairs below. Platform: the two sphere centres sit %s m below the"
        % fmt(PLATFORM_SPHERE_DEPTH),
        "# top face (not at the box centre) so the cap above the top is lower; the floor takes",
        "# the bulge below. Arm spheres (6 per arm) cover the link tubes, the shoulder and elbow",
        "# hubs (spheres centred on the joint axes, valid for any joint angle) and the wrist;",
        "# the joint-1 housing is only partly covered and the gripper not at all (paper: only",
        "# the spheres needed for the possible collisions are kept).",
        "collision:",
        "  self:",
        "    groups:",
    ]
    lines += yaml_groups(groups, 6)
    lines += [
        "    # paper: wrist-elbow, shoulder-elbow and shoulder-platform collisions cannot happen",
        "    # (the wheels belong to the platform). Same/adjacent bodies are excluded by the loader.",
        "    excluded_pairs:",
    ]
    for a, b in excluded:
        lines.append("      - [%s, %s]" % (a, b))
    lines += [
        "  inter_robot:",
        "    groups:",
    ]
    lines += yaml_groups(inter_robot_group(), 6)
    lines.append("")
    return "\n".join(lines)


TCPS = {"robot_a": ["tool0_a"], "robot_b": ["tool0_left", "tool0_right"]}


def platform_acc():
    a = PLATFORM["acceleration"]
    return [("base_x", a), ("base_y", a), ("base_yaw", a)]


def arm_excluded(prefix):
    ex = [(prefix + "wrist", prefix + "elbow"), (prefix + "shoulder", prefix + "elbow"),
          (prefix + "shoulder", "platform")]
    ex += [(prefix + "shoulder", w) for w in PLATFORM["wheels"]]
    return ex


def build_yaml_a():
    acc = platform_acc() + [("lift", LIFT["acceleration"])]
    acc += [(j, UR5E["acceleration"]) for j in ARM_JOINTS]
    groups = platform_groups() + [lift_group()] + arm_groups(UR5E, "")
    header = [
        "Robot A (platform + telescopic lift + UR5e-like arm, 10 DOF): planner data the URDF",
        "cannot hold. GENERATED by tools/make_robots.py (edit the spec or the script, then run it).",
        "Spheres: platform body 2, each wheel 1, lift column 6, arm 6 (paper, Fig. 3);",
        "inter-robot: 1 large sphere on the platform (paper, Fig. 4).",
        "Platform efforts (URDF): %s N for x, y, %s N m for yaw (our choice); wheels %s kg each."
        % (fmt(PLATFORM["effort_xy"]), fmt(PLATFORM["effort_yaw"]), fmt(PLATFORM["wheel_mass"])),
        "Home: lift at mid stroke, arm turned to face forward (shoulder_pan = pi), upper arm up,",
        "forearm forward, tool pointing down; TCP at (0.692, 0.133, 1.188) in base_link.",
        "",
    ]
    return build_yaml("robot_a", header, acc, HOME_A, groups, arm_excluded(""))


def build_yaml_b():
    acc = platform_acc()
    home = dict(HOME_B)
    for side in ("left", "right"):
        acc += [(side + "_" + j, UR3E["acceleration"]) for j in ARM_JOINTS]
        home.update({side + "_" + j: v for j, v in zip(ARM_JOINTS, HOME_B_ARM[side])})
    groups = platform_groups() + arm_groups(UR3E, "left_") + arm_groups(UR3E, "right_")
    header = [
        "Robot B (platform + two UR3e-like arms, 15 DOF): planner data the URDF cannot hold.",
        "GENERATED by tools/make_robots.py (edit the spec or the script, then run it).",
        "Arm bases at platform (0.15, +-0.20, 0.50) rolled OUTWARD by 45 deg about the platform",
        "x axis: each arm base z axis tilts away from the centreline (left: roll -45 deg,",
        "z = (0, 0.707, 0.707); right: roll +45 deg, z = (0, -0.707, 0.707)).",
        "Spheres: platform body 2, each wheel 1, each arm 6 (paper, Fig. 3); inter-robot:",
        "1 large sphere on the platform (paper, Fig. 4). Left/right arm pairs are all checked.",
        "Platform efforts (URDF): %s N for x, y, %s N m for yaw (our choice); wheels %s kg each."
        % (fmt(PLATFORM["effort_xy"]), fmt(PLATFORM["effort_yaw"]), fmt(PLATFORM["wheel_mass"])),
        "Home: mirror-symmetric; upper arms along the tilted arm base z, forearms forward,",
        "TCPs at (0.555, +-0.327, 0.812) in base_link pointing forward (+x). The arms use",
        "different IK branches (a UR arm is not its own mirror image).",
        "",
    ]
    return build_yaml("robot_b", header, acc, home, groups,
                      arm_excluded("left_") + arm_excluded("right_"))


def outputs():
    return {
        "robot_a.urdf": build_robot_a(),
        "robot_b.urdf": build_robot_b(),
        "robot_a.yaml": build_yaml_a(),
        "robot_b.yaml": build_yaml_b(),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true",
                    help="do not write; exit 1 if a file in config/robots differs")
    ap.add_argument("--out-dir", default=OUT_DIR, help="output directory (default: %(default)s)")
    ap.add_argument("--spec", default=SPEC, help="the robot spec (default: %(default)s)")
    args = ap.parse_args()
    try:
        use_spec(args.spec)
    except (OSError, yaml.YAMLError, SpecError) as e:
        print("make_robots.py: %s: %s" % (args.spec, e), file=sys.stderr)
        return 2
    stale = []
    for name, text in outputs().items():
        path = os.path.join(args.out_dir, name)
        if args.check:
            try:
                with open(path, encoding="utf-8") as f:
                    current = f.read()
            except OSError:
                current = None
            if current != text:
                stale.append(path)
        else:
            os.makedirs(args.out_dir, exist_ok=True)
            with open(path, "w", encoding="utf-8", newline="\n") as f:
                f.write(text)
            print("wrote", os.path.relpath(path, ROOT) if path.startswith(ROOT) else path)
    if stale:
        for path in stale:
            print("out of date (run python3 tools/make_robots.py):", path, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
