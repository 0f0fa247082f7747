"""tools/tandem-goal builds the goal_t the scenario or the poses say, and refuses bad input.

The goals go to an LCM log (the file:// provider), are read back with lcm.EventLog and decoded
with the generated types (on PYTHONPATH). Usage: test_tandem_goal.py
"""
import hashlib
import hmac
import os
import struct
import subprocess
import sys
import tempfile
import time
import unittest

import lcm
import numpy as np
import pinocchio as pin
import yaml

import tandem

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENARIOS = os.path.join(ROOT, "config", "scenarios")


def scenario(name):
    with open(os.path.join(SCENARIOS, name), encoding="utf-8") as f:
        return yaml.safe_load(f)


def run_goal(*args, url=None):
    """tandem-goal's completed process, without $TANDEM_LCM_URL unless url is given."""
    env = {k: v for k, v in os.environ.items() if k != "TANDEM_LCM_URL"}
    if url:
        env["TANDEM_LCM_URL"] = url
    return subprocess.run([sys.executable, os.path.join(ROOT, "tools", "tandem-goal"), *args],
                          capture_output=True, text=True, env=env, timeout=60)


class Sent(unittest.TestCase):
    def send(self, *args):
        """[(channel, goal_t)] that tandem-goal ARGS publishes."""
        with tempfile.TemporaryDirectory() as tmp:
            log = os.path.join(tmp, "goal.lcm")
            result = run_goal(*args, url=f"file://{log}?mode=w")
            self.assertEqual(result.returncode, 0, result.stderr)
            return [(e.channel, tandem.goal_t.decode(e.data)) for e in lcm.EventLog(log)]

    def assert_pose(self, pose, frame, position, orientation):
        self.assertEqual(pose.frame, frame)
        np.testing.assert_allclose(pose.position, position, rtol=0, atol=1e-15)
        np.testing.assert_allclose(pose.orientation, orientation, rtol=0, atol=1e-15)

    def test_cooperative_panel_scenario(self):
        file = os.path.join(SCENARIOS, "cooperative_panel.yaml")
        [(channel, goal)] = self.send("--scenario", file, "--goal-id", "17", "--utime", "123456")
        self.assertEqual(channel, "TANDEM_GOAL")
        self.assertEqual((goal.goal_id, goal.utime, goal.command), (17, 123456, tandem.goal_t.GOAL))
        self.assertEqual([r.robot_id for r in goal.robots], ["robot_a", "robot_b"])
        a, b = goal.robots
        target = scenario("cooperative_panel.yaml")["robots"][0]["waypoints"][0][0]
        self.assertEqual(a.num_waypoints, 1)
        self.assertEqual(a.waypoints[0].num_poses, 1)
        self.assert_pose(a.waypoints[0].poses[0], "tool0_a", target["position"],
                         target["orientation"])
        self.assertEqual((b.num_waypoints, b.waypoints), (0, []))  # robot B follows the grasp
        [grasp] = goal.grasps
        self.assertEqual(grasp.num_holders, 2)
        self.assertEqual(grasp.robot_ids, ["robot_a", "robot_b"])
        self.assertEqual(grasp.tcp_frames, ["tool0_a", "tool0_left"])
        self.assertEqual(grasp.mass, 6.0)

    def test_waypoints_in_order_and_position_only_poses(self):
        [(_, goal)] = self.send("--scenario", os.path.join(SCENARIOS, "robot_a_waypoints.yaml"),
                                "--channel", "OTHER_GOAL")
        waypoints = goal.robots[0].waypoints
        self.assertEqual(len(waypoints), 3)
        expected_waypoints = scenario("robot_a_waypoints.yaml")["robots"][0]["waypoints"]
        for w, expected in zip(waypoints, expected_waypoints):
            self.assert_pose(w.poses[0], "tool0_a", expected[0]["position"],
                             expected[0]["orientation"])
        self.assertEqual(goal.num_grasps, 0)

        [(_, goal)] = self.send("--scenario", os.path.join(SCENARIOS, "two_robots_meet.yaml"))
        left, right = goal.robots[1].waypoints[0].poses
        self.assert_pose(left, "tool0_left", [1.30, -0.30, 0.90], [0, 0, 0, 0])
        self.assert_pose(right, "tool0_right", [1.30, 0.30, 0.90], [0, 0, 0, 0])

    def test_channel_option(self):
        [(channel, _)] = self.send("--cancel", "3", "--channel", "OTHER_GOAL")
        self.assertEqual(channel, "OTHER_GOAL")

    def test_poses(self):
        [(_, goal)] = self.send(
            "--robot", "robot_a", "--frame", "tool0_a", "--position", "1", "2", "3",
            "--rpy", "0.3", "-0.2", "1.5",
            "--robot", "robot_b", "--frame", "tool0_left", "--quaternion", "0", "0", "0", "2",
            "--position", "0.5", "-0.25", "1", "--frame", "tool0_right", "--position", "0", "0",
            "1.25", "--goal-id", "8")
        self.assertEqual(goal.goal_id, 8)
        self.assertEqual(goal.num_grasps, 0)
        a, b = goal.robots
        self.assertEqual((a.robot_id, b.robot_id), ("robot_a", "robot_b"))
        # Pinocchio's rpy convention as the reference, its quaternion up to sign.
        q = pin.Quaternion(pin.rpy.rpyToMatrix(0.3, -0.2, 1.5))
        expected = np.array([q.w, q.x, q.y, q.z])
        got = np.array(a.waypoints[0].poses[0].orientation)
        self.assertLess(min(np.abs(got - expected).max(), np.abs(got + expected).max()), 1e-12)
        self.assert_pose(b.waypoints[0].poses[0], "tool0_left", [0.5, -0.25, 1], [0, 0, 0, 1])
        self.assert_pose(b.waypoints[0].poses[1], "tool0_right", [0, 0, 1.25], [0, 0, 0, 0])

    def test_cancel(self):
        [(_, goal)] = self.send("--cancel", "42")
        self.assertEqual((goal.command, goal.goal_id), (tandem.goal_t.CANCEL, 42))
        self.assertEqual((goal.num_robots, goal.num_grasps), (0, 0))

    def test_signed_with_a_key(self):
        """--key: a signed_goal_t whose MAC is HMAC-SHA-256 under the key of the domain, the
        signing time and the goal's bytes (checked here independently of the tool's code)."""
        with tempfile.TemporaryDirectory() as tmp:
            key_file, log = os.path.join(tmp, "key"), os.path.join(tmp, "goal.lcm")
            key = bytes(range(100, 132))
            with open(key_file, "w") as f:
                f.write(key.hex()[:20] + " \n" + key.hex()[20:] + "\n")
            before = time.time_ns() // 1000
            result = run_goal("--cancel", "42", "--key", key_file, url=f"file://{log}?mode=w")
            self.assertEqual(result.returncode, 0, result.stderr)
            self.assertIn("signed", result.stdout)
            [event] = list(lcm.EventLog(log))
        self.assertEqual(event.channel, "TANDEM_GOAL")
        signed = tandem.signed_goal_t.decode(event.data)
        self.assertGreaterEqual(signed.utime, before)
        self.assertLess(signed.utime, before + 60_000_000)
        mac = hmac.new(key, b"tandem.signed_goal_t" + struct.pack(">q", signed.utime) +
                       signed.goal, hashlib.sha256).digest()
        self.assertEqual(signed.mac, mac)
        goal = tandem.goal_t.decode(signed.goal)
        self.assertEqual((goal.command, goal.goal_id), (tandem.goal_t.CANCEL, 42))

    def test_print_without_sending(self):
        result = run_goal("--cancel", "42", "--print", "--dry-run")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("goal 42 (CANCEL, 0 robots, 0 grasps)", result.stdout)
        self.assertNotIn("sent", result.stdout)


class Refused(unittest.TestCase):
    def assert_refused(self, result, *words):
        self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
        for word in words:
            self.assertIn(word, result.stderr)

    def test_without_url(self):
        self.assert_refused(run_goal("--cancel", "1"), "TANDEM_LCM_URL", "--url")

    def bad_scenario(self, edit):
        """tandem-goal on a copy of robot_a_point_to_point.yaml changed by edit, and the file."""
        changed = scenario("robot_a_point_to_point.yaml")
        changed["robots"][0]["description"] = os.path.join(ROOT, "config", "robots",
                                                           "robot_a.yaml")
        edit(changed)
        tmp = tempfile.TemporaryDirectory()
        self.addCleanup(tmp.cleanup)
        file = os.path.join(tmp.name, "bad.yaml")
        with open(file, "w") as f:
            yaml.safe_dump(changed, f)
        return run_goal("--scenario", file, "--dry-run"), file

    def test_bad_scenarios(self):
        target = "robots[0].waypoints[0][0]"
        cases = [
            (lambda s: s["robots"][0]["waypoints"][0][0].pop("position"),
             f"field '{target}': missing required key 'position'"),
            (lambda s: s["robots"][0]["waypoints"][0][0].update(frame="tool0_x"),
             f"field '{target}.frame': 'tool0_x' is not a TCP frame of robot 'robot_a'"),
            (lambda s: s["robots"][0]["waypoints"][0][0].update(orientation=[1, 1, 0, 0]),
             f"field '{target}.orientation': quaternion (w, x, y, z) must have unit norm"),
            (lambda s: s["robots"][0]["waypoints"][0][0].update(position=[1, "a", 2]),
             f"field '{target}.position[1]': expected a finite number"),
            (lambda s: s["robots"][0].update(description="nowhere.yaml"),
             "field 'robots[0].description': no such file"),
            (lambda s: s.pop("robots"), "field '<root>': missing required key 'robots'"),
            (lambda s: s.update(grasps=[{"holders": [{"robot": "robot_z", "frame": "tool0_a"},
                                                     {"robot": "robot_a", "frame": "tool0_a"}]}]),
             "field 'grasps[0].holders[0].robot': no robot of the scenario is named 'robot_z'"),
        ]
        for edit, message in cases:
            result, file = self.bad_scenario(edit)
            self.assert_refused(result, file, message)

    def test_unreadable_files(self):
        missing = os.path.join(tempfile.gettempdir(), "no-such-scenario.yaml")
        self.assert_refused(run_goal("--scenario", missing, "--dry-run"), missing, "cannot read")
        with tempfile.NamedTemporaryFile("w", suffix=".yaml") as f:
            f.write("robots: [a, b\n")
            f.flush()
            self.assert_refused(run_goal("--scenario", f.name, "--dry-run"), f.name,
                                "invalid YAML")

    def test_bad_keys(self):
        with tempfile.TemporaryDirectory() as tmp:
            missing = os.path.join(tmp, "missing.key")
            self.assert_refused(run_goal("--cancel", "1", "--key", missing, "--dry-run"), missing)
            for text, words in (("0011", "at least 16"), ("not hex at all", "hex digits"),
                                ("0" * 5000, "larger than 4 KiB")):
                file = os.path.join(tmp, "bad.key")
                with open(file, "w") as f:
                    f.write(text)
                self.assert_refused(run_goal("--cancel", "1", "--key", file, "--dry-run"), file,
                                    words)

    def test_bad_poses(self):
        self.assert_refused(run_goal("--frame", "tool0_a", "--position", "1", "2", "3",
                                     "--dry-run"), "--frame tool0_a: needs a --robot")
        self.assert_refused(run_goal("--robot", "robot_a", "--frame", "tool0_a", "--dry-run"),
                            "--frame tool0_a: no --position")
        self.assert_refused(run_goal("--robot", "robot_a", "--frame", "tool0_a", "--position",
                                     "1", "2", "3", "--quaternion", "0", "0", "0", "0",
                                     "--dry-run"), "not a rotation")
        self.assert_refused(run_goal("--robot", "robot_a", "--frame", "tool0_a", "--position",
                                     "1", "2", "3", "--cancel", "4", "--dry-run"),
                            "exactly one of")
        self.assert_refused(run_goal("--robot", "robot_a", "--position", "1", "2", "--dry-run"),
                            "--position")


if __name__ == "__main__":
    unittest.main(verbosity=2)
