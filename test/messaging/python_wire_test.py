#!/usr/bin/env python3
"""The generated Python types and the C++ types speak the same wire format.

Usage: python_wire_test.py WRITER DIR, with the generated package on PYTHONPATH. WRITER (a C++
program) encodes messages into DIR/<type>.bin; this builds the same messages in Python, decodes
the C++ bytes and compares field by field, and encodes its own and compares the bytes; a goal
signed on both sides (C++'s messaging::sign_goal, tandem-goal's signing) has the same MAC.
"""
import os
import subprocess
import sys
import unittest

import tandem

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from tandem_tools.goal import signed  # noqa: E402  (tandem-goal's signing)


def pose(frame, x, y, z):
    p = tandem.pose_t()
    p.frame = frame
    p.position = [x, y, z]
    p.orientation = [0.7071067811865476, 0.0, 0.0, 0.7071067811865476]
    return p


def robot_state():
    m = tandem.robot_state_t()
    m.utime = 1700000000123456
    m.robot_id = "robot_a"
    m.num_joints = 3
    m.joint_names = ["base_x", "base_y", "arm_1"]
    m.q = [0.5, -1.25, 3.141592653589793]
    m.qd = [0.0, 0.1, -0.2]
    m.tau = [1e-3, -250.0, 7.0]
    return m


def goal():
    m = tandem.goal_t()
    m.utime = 1700000000200000
    m.goal_id = 42
    m.command = tandem.goal_t.GOAL
    a = tandem.robot_goal_t()
    a.robot_id = "robot_a"
    w0 = tandem.waypoint_t()
    w0.poses = [pose("tcp_a", 1.0, 2.0, 0.75)]
    w0.num_poses = 1
    w1 = tandem.waypoint_t()
    w1.poses = [pose("tcp_a", 1.5, 2.0, 0.5), pose("tcp_a2", -0.25, 0.0, 1.0)]
    w1.num_poses = 2
    a.waypoints = [w0, w1]
    a.num_waypoints = 2
    b = tandem.robot_goal_t()
    b.robot_id = "robot_b"
    m.robots = [a, b]
    m.num_robots = 2
    g = tandem.grasp_t()
    g.num_holders = 2
    g.robot_ids = ["robot_a", "robot_b"]
    g.tcp_frames = ["tcp_a", "tcp_b"]
    g.mass = 2.5
    m.grasps = [g]
    m.num_grasps = 1
    return m


def trajectory():
    m = tandem.trajectory_t()
    m.utime = 1700000000300000
    m.plan_id = 7
    m.goal_id = 42
    m.state_utime = 1700000000250000
    m.start_utime = 1700000000310000
    r = tandem.robot_trajectory_t()
    r.robot_id = "robot_a"
    r.num_joints = 2
    r.joint_names = ["j1", "j2"]
    r.num_knots = 3
    r.t = [0.0, 0.5, 1.0]
    r.q = [[0.0, 1.0], [0.5, 1.5], [1.0, 2.0]]
    r.qd = [[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]]
    r.qdd = [[4.0, 4.0], [0.0, 0.0], [-4.0, -4.0]]
    r.tau = [[10.5, -3.25], [0.0, 0.125], [-10.5, 3.25]]
    m.robots = [r]
    m.num_robots = 1
    return m


def planner_status():
    m = tandem.planner_status_t()
    m.utime = 1700000000400000
    m.plan_id = 7
    m.goal_id = 42
    m.state = tandem.planner_status_t.EXECUTING
    m.solve_time = 0.0125
    m.iterations = 17
    m.ipopt_status = 0
    m.t_opt = 3.75
    m.constraint_violation = 1e-9
    m.message = "ok"
    m.num_timers = 2
    m.timer_names = ["nlp_eval", "ipopt"]
    m.timer_seconds = [0.004, 0.008]
    return m


def octomap():
    m = tandem.octomap_t()
    m.utime = 1700000000500000
    m.frame = "world"
    m.resolution = 0.05
    m.id = "OcTree"
    m.binary = 1
    m.data = bytes((i * 37) % 256 for i in range(300))
    m.num_bytes = len(m.data)
    return m


def heartbeat():
    m = tandem.heartbeat_t()
    m.utime = 1700000000600000
    m.process = "planner"
    m.seq = 123456789012
    return m


EXPECTED = {
    "robot_state_t": robot_state,
    "goal_t": goal,
    "trajectory_t": trajectory,
    "planner_status_t": planner_status,
    "octomap_t": octomap,
    "heartbeat_t": heartbeat,
    "pose_t": lambda: pose("tcp_a", 1.0, 2.0, 0.75),
    # The C++ side signed goal() with messaging::sign_goal: the same MAC as tandem-goal --key.
    "signed_goal_t": lambda: signed(goal(), bytes(range(32)), 1700000000700000),
}


def plain(value):
    """A message as nested dicts and lists (decode gives tuples for fixed-size arrays)."""
    if hasattr(value, "__slots__"):
        return {name: plain(getattr(value, name)) for name in value.__slots__}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


class WireCompatibility(unittest.TestCase):
    writer = None
    directory = None

    @classmethod
    def setUpClass(cls):
        subprocess.run([cls.writer, cls.directory], check=True)

    def test_generated_package_is_the_build_trees(self):
        expected = os.path.join(os.environ["PYTHONPATH"].split(os.pathsep)[0], "tandem")
        self.assertEqual(os.path.realpath(os.path.dirname(tandem.__file__)),
                         os.path.realpath(expected))

    def test_python_decodes_cpp_bytes_field_by_field(self):
        for name, make in EXPECTED.items():
            with self.subTest(type=name):
                with open(os.path.join(self.directory, name + ".bin"), "rb") as f:
                    data = f.read()
                decoded = getattr(tandem, name).decode(data)
                self.assertEqual(plain(decoded), plain(make()))

    def test_python_encodes_the_same_bytes_as_cpp(self):
        for name, make in EXPECTED.items():
            with self.subTest(type=name):
                with open(os.path.join(self.directory, name + ".bin"), "rb") as f:
                    data = f.read()
                self.assertEqual(make().encode(), data)

    def test_every_cpp_type_is_in_the_python_package(self):
        for name in EXPECTED:
            self.assertTrue(hasattr(tandem, name), name)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    WireCompatibility.writer, WireCompatibility.directory = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1], verbosity=2)
