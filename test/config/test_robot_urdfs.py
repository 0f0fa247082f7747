#!/usr/bin/env python3
"""Checks config/robots/robot_{a,b}.{urdf,yaml} against the robot spec, with Pinocchio as an
independent reference model.

Usage: test_robot_urdfs.py [CONFIG_ROBOTS_DIR]     (default: <repo>/config/robots)
Exits 0 if every check passes, 1 otherwise (all failures are listed).

The expected values below are written out from config/robots/spec/robots.yaml on purpose:
they must not be read from it or imported from tools/make_robots.py, which is under test.
"""

import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import yaml

PI = math.pi
HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.join(
    HERE, "..", "..", "config", "robots")

# ---------------------------------------------------------------- expectations (the spec)
ARM_J = ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"]
ARM_L = ["shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link",
         "wrist_3_link"]
ALPHA = [PI / 2, 0, 0, PI / 2, -PI / 2, 0]
UR5E = dict(d=[0.1625, 0, 0, 0.1333, 0.0997, 0.0996], a=[0, -0.425, -0.3922, 0, 0, 0],
            mass=[3.761, 8.058, 2.846, 1.37, 1.3, 0.365], vel=[3.14] * 6,
            eff=[150, 150, 150, 28, 28, 28], acc=10.0)
UR3E = dict(d=[0.15185, 0, 0, 0.13105, 0.08535, 0.0921], a=[0, -0.24355, -0.2132, 0, 0, 0],
            mass=[1.98, 3.4445, 1.437, 0.871, 0.805, 0.261],
            vel=[3.14, 3.14, 3.14, 6.28, 6.28, 6.28], eff=[56, 56, 28, 12, 12, 12], acc=15.0)
TOOL = 0.10
PLATFORM_MASS = 80.0
WHEELS = ["wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr"]
WHEEL_MASS = 2.0  # extra to the 80 kg body

# joint -> (lower, upper, velocity, effort or None = "any positive"), acceleration
PLATFORM_LIMITS = {"base_x": (-10, 10, 1.0, None), "base_y": (-10, 10, 1.0, None),
                   "base_yaw": (-2 * PI, 2 * PI, 1.0, None)}
PLATFORM_ACC = {"base_x": 1.0, "base_y": 1.0, "base_yaw": 1.0}


def arm_limits(arm, prefix=""):
    return {prefix + j: (-2 * PI, 2 * PI, arm["vel"][i], arm["eff"][i]) for i, j in enumerate(ARM_J)}


ROBOTS = {
    "robot_a": dict(
        joints=["base_x", "base_y", "base_yaw", "lift"] + ARM_J,
        links=["world", "base_x_link", "base_y_link", "base_link", "lift_link"] + ARM_L
        + ["flange", "tool0_a"] + WHEELS,
        limits={**PLATFORM_LIMITS, "lift": (0.0, 0.60, 0.30, 1000.0), **arm_limits(UR5E)},
        acc={**PLATFORM_ACC, "lift": 1.0, **{j: UR5E["acc"] for j in ARM_J}},
        link_mass={"base_link": PLATFORM_MASS, "lift_link": 10.0,
                   **{w: WHEEL_MASS for w in WHEELS},
                   **{l: m for l, m in zip(ARM_L, UR5E["mass"])}},
        tcps=["tool0_a"],
    ),
    "robot_b": dict(
        joints=["base_x", "base_y", "base_yaw"] + ["left_" + j for j in ARM_J]
        + ["right_" + j for j in ARM_J],
        links=["world", "base_x_link", "base_y_link", "base_link"] + WHEELS
        + [s + "_" + l for s in ("left", "right") for l in ["arm_base"] + ARM_L + ["flange"]]
        + ["tool0_left", "tool0_right"],
        limits={**PLATFORM_LIMITS, **arm_limits(UR3E, "left_"), **arm_limits(UR3E, "right_")},
        acc={**PLATFORM_ACC, **{s + "_" + j: UR3E["acc"] for s in ("left", "right") for j in ARM_J}},
        link_mass={"base_link": PLATFORM_MASS, **{w: WHEEL_MASS for w in WHEELS},
                   **{s + "_" + l: m for s in ("left", "right") for l, m in zip(ARM_L, UR3E["mass"])}},
        tcps=["tool0_left", "tool0_right"],
    ),
}
# Pinocchio body masses (fixed links merged into their parent)
ROBOTS["robot_a"]["body_mass"] = {"base_x": 0.0, "base_y": 0.0,
                                  "base_yaw": PLATFORM_MASS + 4 * WHEEL_MASS, "lift": 10.0,
                                  **{j: m for j, m in zip(ARM_J, UR5E["mass"])}}
ROBOTS["robot_b"]["body_mass"] = {"base_x": 0.0, "base_y": 0.0,
                                  "base_yaw": PLATFORM_MASS + 4 * WHEEL_MASS,
                                  **{s + "_" + j: m for s in ("left", "right")
                                     for j, m in zip(ARM_J, UR3E["mass"])}}

# --------------------------------------------------------------------- homogeneous maths
def rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]], float)


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float)


def tr(x, y, z):
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def dh(theta, d, a, alpha):
    """Standard DH step Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    return rz(theta) @ tr(0, 0, d) @ tr(a, 0, 0) @ rx(alpha)


def arm_fk(arm, q6):
    t = np.eye(4)
    for i in range(6):
        t = t @ dh(q6[i], arm["d"][i], arm["a"][i], ALPHA[i])
    return t  # DH frame 6 = flange


def platform(q):
    return tr(q["base_x"], q["base_y"], 0) @ rz(q["base_yaw"])


def hand_tcps(name, q):
    """TCP poses from the spec: platform x mount x DH product x Tz(0.10)."""
    if name == "robot_a":
        mount = platform(q) @ tr(0.20, 0.0, 0.50 + q["lift"])
        flange = mount @ arm_fk(UR5E, [q[j] for j in ARM_J])
        return {"flange": flange, "tool0_a": flange @ tr(0, 0, TOOL)}
    out = {}
    # outward roll: left arm (y=+0.20) -45 deg about x, right arm (y=-0.20) +45 deg
    for side, y, roll in (("left", 0.20, -PI / 4), ("right", -0.20, PI / 4)):
        mount = platform(q) @ tr(0.15, y, 0.50) @ rx(roll)
        flange = mount @ arm_fk(UR3E, [q[side + "_" + j] for j in ARM_J])
        out[side + "_flange"] = flange
        out["tool0_" + side] = flange @ tr(0, 0, TOOL)
    return out


# --------------------------------------------------------------------------- the checks
FAILURES = []


def check(cond, msg):
    if not cond:
        FAILURES.append(msg)
        print("FAIL:", msg)
    return bool(cond)


def inertia_ok(tag, m, inertia):
    check(m > 0, "%s: mass %g not positive" % (tag, m))
    check(np.allclose(inertia, inertia.T, atol=1e-12), "%s: inertia not symmetric" % tag)
    ev = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    check(ev.min() > 0, "%s: inertia not positive definite, eigenvalues %s" % (tag, ev))
    tol = 1e-12 * max(1.0, ev.max())
    check(ev[0] + ev[1] >= ev[2] - tol, "%s: principal moments %s violate the triangle "
          "inequality" % (tag, ev))


def q_vector(model, qd):
    q = pin.neutral(model)
    for name, v in qd.items():
        q[model.joints[model.getJointId(name)].idx_q] = v
    return q


def check_urdf_xml(name, exp, path):
    root = ET.parse(path).getroot()
    with open(path, encoding="utf-8") as f:
        check("generated by tools/make_robots.py" in f.read(2000).lower(),
              "%s: header comment 'generated by tools/make_robots.py' missing" % name)
    moving = [j.get("name") for j in root.findall("joint") if j.get("type") != "fixed"]
    check(moving == exp["joints"], "%s: URDF joint order %s != %s" % (name, moving, exp["joints"]))
    links = [l.get("name") for l in root.findall("link")]
    check(sorted(links) == sorted(exp["links"]),
          "%s: links %s != expected %s" % (name, sorted(links), sorted(exp["links"])))
    for link in root.findall("link"):
        ln = link.get("name")
        inert = link.find("inertial")
        if ln in exp["link_mass"]:
            if not check(inert is not None, "%s: link %s has no inertial" % (name, ln)):
                continue
            m = float(inert.find("mass").get("value"))
            check(abs(m - exp["link_mass"][ln]) < 1e-9,
                  "%s: link %s mass %g != %g" % (name, ln, m, exp["link_mass"][ln]))
            i = inert.find("inertia")
            g = lambda k: float(i.get(k))
            mat = np.array([[g("ixx"), g("ixy"), g("ixz")], [g("ixy"), g("iyy"), g("iyz")],
                            [g("ixz"), g("iyz"), g("izz")]])
            inertia_ok("%s: URDF link %s" % (name, ln), m, mat)
            check(link.find("visual") is not None and link.find("collision") is not None,
                  "%s: link %s lacks visual or collision geometry" % (name, ln))
        else:
            check(inert is None, "%s: link %s should be massless" % (name, ln))
    check(root.find("link[@name='world']").find("inertial") is None,
          "%s: world has an inertial" % name)
    for j in root.findall("joint"):
        if j.get("type") != "fixed":
            ax = [float(v) for v in j.find("axis").get("xyz").split()]
            want = {"base_x": [1, 0, 0], "base_y": [0, 1, 0]}.get(j.get("name"), [0, 0, 1])
            check(np.allclose(ax, want), "%s: joint %s axis %s != %s" % (name, j.get("name"), ax, want))


def check_pinocchio(name, exp, model, data, rng):
    check(model.nq == len(exp["joints"]) and model.nv == len(exp["joints"]),
          "%s: nq=%d nv=%d, want %d" % (name, model.nq, model.nv, len(exp["joints"])))
    names = list(model.names)[1:]
    check(sorted(names) == sorted(exp["joints"]),
          "%s: pinocchio joints %s != %s" % (name, names, exp["joints"]))
    for jn in exp["joints"]:
        if not model.existJointName(jn):
            continue
        jid = model.getJointId(jn)
        iq, iv = model.joints[jid].idx_q, model.joints[jid].idx_v
        lo, hi, vel, eff = exp["limits"][jn]
        check(abs(model.lowerPositionLimit[iq] - lo) < 1e-9 and
              abs(model.upperPositionLimit[iq] - hi) < 1e-9,
              "%s: %s position limits [%g, %g] != [%g, %g]" % (
                  name, jn, model.lowerPositionLimit[iq], model.upperPositionLimit[iq], lo, hi))
        check(abs(model.velocityLimit[iv] - vel) < 1e-9,
              "%s: %s velocity limit %g != %g" % (name, jn, model.velocityLimit[iv], vel))
        if eff is None:
            check(model.effortLimit[iv] > 0, "%s: %s effort limit not positive" % (name, jn))
        else:
            check(abs(model.effortLimit[iv] - eff) < 1e-9,
                  "%s: %s effort limit %g != %g" % (name, jn, model.effortLimit[iv], eff))
        body = model.inertias[jid]
        want = exp["body_mass"][jn]
        check(abs(body.mass - want) < 1e-9, "%s: body of %s mass %g != %g" % (name, jn, body.mass, want))
        if want > 0:
            inertia_ok("%s: pinocchio body %s" % (name, jn), body.mass, body.inertia)
    for f in exp["tcps"]:
        check(model.existFrame(f), "%s: frame %s missing" % (name, f))

    # TCP poses: q = 0, and random q within limits, against the hand DH computation
    configs = [{j: 0.0 for j in exp["joints"]}]
    for _ in range(5):
        configs.append({j: rng.uniform(max(exp["limits"][j][0], -3.0), min(exp["limits"][j][1], 3.0))
                        for j in exp["joints"]})
    worst = 0.0
    for qd in configs:
        pin.framesForwardKinematics(model, data, q_vector(model, qd))
        for frame, t_hand in hand_tcps(name, qd).items():
            t_pin = data.oMf[model.getFrameId(frame)].homogeneous
            err = np.abs(t_pin - t_hand).max()
            worst = max(worst, err)
            check(err < 1e-9, "%s: %s pose differs from DH by %.3g at q=%s" % (name, frame, err, qd))
    print("%s: %d configurations, max |T_pinocchio - T_DH| = %.2e" % (name, len(configs), worst))


def sphere_clearances(model, data, groups, excluded, qd):
    """Clearance (distance - radii) of every checked group pair at qd."""
    pin.framesForwardKinematics(model, data, q_vector(model, qd))
    world, body = {}, {}
    for g in groups:
        fid = model.getFrameId(g["link"])
        oMf = data.oMf[fid]
        world[g["name"]] = [(oMf.act(np.array(s["center"], float)), float(s["radius"]))
                            for s in g["spheres"]]
        body[g["name"]] = model.frames[fid].parentJoint
    ex = {frozenset(p) for p in excluded}
    result = {}
    names = [g["name"] for g in groups]
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            ja, jb = body[a], body[b]
            if ja == jb or model.parents[ja] == jb or model.parents[jb] == ja:
                continue  # same body or parent/child bodies
            if frozenset((a, b)) in ex:
                continue
            result[(a, b)] = min(np.linalg.norm(ca - cb) - ra - rb
                                 for ca, ra in world[a] for cb, rb in world[b])
    return result


def check_yaml(name, exp, model, data, path):
    with open(path, encoding="utf-8") as f:
        cfg = yaml.safe_load(f)
    check(cfg.get("name") == name, "%s: yaml name %r" % (name, cfg.get("name")))
    check(cfg.get("urdf") == name + ".urdf", "%s: yaml urdf %r" % (name, cfg.get("urdf")))
    check(cfg.get("tcp_frames") == exp["tcps"], "%s: tcp_frames %r" % (name, cfg.get("tcp_frames")))
    acc = cfg.get("acceleration_limits", {})
    check(set(acc) == set(exp["joints"]), "%s: acceleration_limits keys %s" % (name, sorted(acc)))
    for j, v in exp["acc"].items():
        check(abs(float(acc.get(j, -1)) - v) < 1e-12, "%s: acceleration limit %s = %r != %g"
              % (name, j, acc.get(j), v))
    home = cfg.get("home")
    check(home is not None and set(home) == set(exp["joints"]), "%s: home must list every joint" % name)
    home = home or {}
    for j, v in home.items():
        lo, hi = exp["limits"][j][:2]
        check(lo <= float(v) <= hi, "%s: home %s = %g outside limits" % (name, j, v))

    col = cfg["collision"]
    groups = col["self"]["groups"]
    gnames = [g["name"] for g in groups]
    check(len(gnames) == len(set(gnames)), "%s: duplicate group names" % name)
    for g in groups + col["inter_robot"]["groups"]:
        check(model.existBodyName(g["link"]) or model.existFrame(g["link"]),
              "%s: group %s link %s not in URDF" % (name, g["name"], g["link"]))
        for s in g["spheres"]:
            check(len(s["center"]) == 3 and float(s["radius"]) > 0,
                  "%s: bad sphere in %s: %r" % (name, g["name"], s))
    for p in col["self"].get("excluded_pairs", []):
        check(len(p) == 2 and all(x in gnames for x in p), "%s: bad excluded pair %r" % (name, p))
    # sphere counts of the paper: body 2, wheel 1 each, arm 6 each, lift column 6
    count = {}
    for g in groups:
        count[g["link"]] = count.get(g["link"], 0) + len(g["spheres"])
    check(count.get("base_link") == 2, "%s: platform body must have 2 spheres" % name)
    for w in WHEELS:
        check(count.get(w) == 1, "%s: wheel %s must have 1 sphere" % (name, w))
    prefixes = [""] if name == "robot_a" else ["left_", "right_"]
    for p in prefixes:
        n = sum(count.get(p + l, 0) for l in ARM_L + ["flange"])
        check(n == 6, "%s: arm %r has %d spheres, want 6" % (name, p, n))
    if name == "robot_a":
        check(count.get("lift_link") == 6, "robot_a: lift column must have 6 spheres")
    inter = col["inter_robot"]["groups"]
    check(len(inter) == 1 and inter[0]["link"] == "base_link" and len(inter[0]["spheres"]) == 1,
          "%s: inter_robot must be one sphere on base_link" % name)
    excl = col["self"].get("excluded_pairs", [])
    # q = 0: reported only (UR at q = 0 stretches through the platform spheres, see YAML)
    zero = sphere_clearances(model, data, groups, excl, {j: 0.0 for j in exp["joints"]})
    bad = sorted((v, k) for k, v in zero.items() if v <= 0)
    print("%s: q = 0: %d checked pairs, min clearance %.3f m, %d colliding (expected, see "
          "YAML): %s" % (name, len(zero), min(zero.values()), len(bad),
                         ", ".join("%s-%s %.3f" % (k[0], k[1], v) for v, k in bad[:6])))
    # home (and, for robot A, home with the lift at both ends of its stroke): must be free
    poses = {"home": dict(home)}
    if "lift" in home:
        poses["home, lift 0"] = dict(home, lift=0.0)
        poses["home, lift 0.6"] = dict(home, lift=0.6)
    for label, qd in poses.items():
        cl = sphere_clearances(model, data, groups, excl, qd)
        (a, b), m = min(cl.items(), key=lambda kv: kv[1])
        print("%s: %s: %d checked pairs, min clearance %.3f m (%s-%s)" % (name, label, len(cl), m, a, b))
        for (a, b), v in sorted(cl.items()):
            check(v > 0, "%s: %s: groups %s and %s collide (clearance %.3f)" % (name, label, a, b, v))


def main():
    rng = np.random.default_rng(20240601)
    for name, exp in ROBOTS.items():
        urdf = os.path.join(CONFIG, name + ".urdf")
        print("== %s (%s)" % (name, urdf))
        check_urdf_xml(name, exp, urdf)
        model = pin.buildModelFromUrdf(urdf)
        data = model.createData()
        check_pinocchio(name, exp, model, data, rng)
        check_yaml(name, exp, model, data, os.path.join(CONFIG, name + ".yaml"))
    if FAILURES:
        print("\n%d check(s) FAILED" % len(FAILURES))
        return 1
    print("\nall checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
