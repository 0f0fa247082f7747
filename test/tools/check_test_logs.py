"""The logs in test/logs are what their NAME.json says, checked from the log bytes with the
generated types, Pinocchio and the YAML files (not with the recorder's code): every event listed,
in order, with its time and channel; states at rest at 200 Hz at the right pose (gaps and drops
as listed); the goals of the scenarios; every kind of bad input the recorder promises, once.

Usage: check_test_logs.py (generated types on PYTHONPATH)
"""
import glob
import json
import math
import os

import lcm
import numpy as np
import pinocchio as pin
import yaml

import tandem

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LOGS = os.path.join(ROOT, "test", "logs")
CONFIG = os.path.join(ROOT, "config")
TYPES = {"TANDEM_ROBOT_STATE": tandem.robot_state_t, "TANDEM_GOAL": tandem.goal_t,
         "TANDEM_OCTOMAP": tandem.octomap_t}
START, PERIOD = 1_000_000, 5_000


def load_yaml(*path):
    with open(os.path.join(CONFIG, *path), encoding="utf-8") as f:
        return yaml.safe_load(f)


MODELS = {name: pin.buildModelFromUrdf(os.path.join(CONFIG, "robots", f"{name}.urdf"))
          for name in ("robot_a", "robot_b")}
JOINTS = {name: list(m.names)[1:] for name, m in MODELS.items()}


def exact(message_type, data):
    """The message if data is exactly one encoded message of the type, else None."""
    if data[:8] != message_type._get_packed_fingerprint():
        return None
    try:
        message = message_type.decode(data)
    except Exception:  # truncated: the generated decoder raises struct.error and others
        return None
    return message if message.encode() == data else None


def check_goal(goal, goal_id, scenario):
    """goal is goal goal_id with the waypoints and grasps of the scenario."""
    s = load_yaml("scenarios", scenario)
    assert goal.goal_id == goal_id and goal.command == tandem.goal_t.GOAL, goal.goal_id
    assert [r.robot_id for r in goal.robots] == \
        [load_yaml("scenarios", r["description"])["name"] for r in s["robots"]]
    for r, entry in zip(goal.robots, s["robots"]):
        assert len(r.waypoints) == len(entry.get("waypoints", [])), r.robot_id
        for w, poses in zip(r.waypoints, entry.get("waypoints", [])):
            for p, expected in zip(w.poses, poses, strict=True):
                assert p.frame == expected["frame"] and list(p.position) == expected["position"]
                assert list(p.orientation) == expected.get("orientation", [0, 0, 0, 0])
    grasps = [([h["robot"] for h in g["holders"]], [h["frame"] for h in g["holders"]], g["mass"])
              for g in s.get("grasps", [])]
    assert [(g.robot_ids, g.tcp_frames, g.mass) for g in goal.grasps] == grasps


def check_log(json_file):
    with open(json_file, encoding="utf-8") as f:
        listing = json.load(f)
    lcm_file = os.path.join(LOGS, listing["log"])
    assert os.path.getsize(lcm_file) < 300_000, f"{lcm_file}: {os.path.getsize(lcm_file)} bytes"
    events = list(lcm.EventLog(lcm_file))
    listed = listing["events"]
    assert len(events) == len(listed), f"{lcm_file}: {len(events)} events, {len(listed)} listed"
    states, goals, bad = {}, [], []
    for event, entry in zip(events, listed):
        where = f"{lcm_file} event {entry['index']}"
        assert (event.eventnum, event.timestamp, event.channel) == \
            (entry["index"], entry["utime"], entry["channel"]), where
        assert entry["what"] and entry["expect"], where
        message = exact(TYPES[event.channel], event.data)
        if entry.get("decodable") is False:
            assert message is None, f"{where}: '{entry['what']}' decodes"
            bad.append((entry, None))
            continue
        assert message is not None, f"{where}: does not decode"
        if "status_names" in entry:
            assert entry["status_names"], where
            bad.append((entry, message))
        elif event.channel == "TANDEM_ROBOT_STATE":
            assert message.utime == event.timestamp, where
            states.setdefault(message.robot_id, []).append(message)
        else:
            assert message.utime == event.timestamp, where
            goals.append(message)
    assert events[0].timestamp == START and \
        all(a.timestamp <= b.timestamp for a, b in zip(events, events[1:])), lcm_file
    return listing, states, goals, bad


def check_states(states, start, utimes):
    """Robots at rest at start {robot: q by joint name} at exactly the utimes."""
    assert sorted(states) == sorted(start), sorted(states)
    for robot, messages in states.items():
        assert [s.utime for s in messages] == utimes, robot
        for s in messages:
            assert s.joint_names == JOINTS[robot], s.joint_names
            assert list(s.q) == [start[robot][j] for j in JOINTS[robot]], robot
            assert not any(s.qd) and not any(s.tau), robot


def ticks(seconds):
    return list(range(START, START + round(seconds * 1e6), PERIOD))


home_a = {"robot_a": load_yaml("robots", "robot_a.yaml")["home"]}

_, states, goals, bad = check_log(os.path.join(LOGS, "goal_robot_a.json"))
check_states(states, home_a, ticks(3.0))
[goal] = goals
check_goal(goal, 1, "robot_a_point_to_point.yaml")
assert goal.utime == START + 100_000 and not bad

_, states, goals, bad = check_log(os.path.join(LOGS, "preempt.json"))
check_states(states, home_a, ticks(3.0))
first, second, stop = goals
check_goal(first, 1, "robot_a_point_to_point.yaml")
check_goal(second, 2, "robot_a_waypoints.yaml")
assert (stop.command, stop.goal_id, stop.num_robots) == (tandem.goal_t.CANCEL, 2, 0)
assert [g.utime for g in goals] == [1_100_000, 2_000_000, 3_000_000] and not bad

listing, states, goals, bad = check_log(os.path.join(LOGS, "dropped_states.json"))
[gap] = listing["gaps"]
missing = set(range(gap["from_utime"] + PERIOD, gap["to_utime"], PERIOD))
assert len(missing) == gap["missing"] and gap["to_utime"] - gap["from_utime"] >= 500_000
dropped = set(listing["dropped_utimes"])
assert dropped and all(u - PERIOD not in dropped and u not in missing for u in dropped)
check_states(states, home_a, [u for u in ticks(3.0) if u not in missing | dropped])
check_goal(goals[0], 1, "robot_a_point_to_point.yaml")

_, states, goals, bad = check_log(os.path.join(LOGS, "malformed.json"))
check_states(states, home_a, ticks(2.5))
[valid] = goals
check_goal(valid, 1, "robot_a_point_to_point.yaml")
lift = JOINTS["robot_a"].index("lift")
upper = MODELS["robot_a"].upperPositionLimit[lift]
target = valid.robots[0].waypoints[0].poses[0]
bad_states = [(e, m) for e, m in bad if isinstance(m, tandem.robot_state_t)]
bad_goals = [(e, m) for e, m in bad if isinstance(m, tandem.goal_t)]
n = len(JOINTS["robot_a"])


def pose_of(g):
    return g.robots[0].waypoints[0].poses[0]


# Each kind of bad input, as a test of (listed event, message): exactly one event of each kind.
wanted_states = {
    "NaN": lambda e, s: any(math.isnan(v) for v in s.q),
    "beyond a limit": lambda e, s: s.q[lift] > upper,
    "unknown robot": lambda e, s: s.robot_id not in MODELS,
    "wrong joint count": lambda e, s: s.num_joints != n,
    "wrong joint names": lambda e, s: s.num_joints == n and s.joint_names != JOINTS["robot_a"],
    "stale": lambda e, s: s.utime < e["utime"] - PERIOD,  # older than the state before it
}
goal_ids = [valid.goal_id] + [g.goal_id for _, g in bad_goals if g.robots]
wanted_goals = {
    "unknown robot": lambda e, g: g.robots and g.robots[0].robot_id not in MODELS,
    "unknown frame": lambda e, g: g.robots and pose_of(g).frame != target.frame,
    "NaN pose": lambda e, g: g.robots and any(math.isnan(v) for v in pose_of(g).position),
    "10 m up": lambda e, g: g.robots and abs(np.linalg.norm(
        np.subtract(pose_of(g).position, target.position)) - 10.0) < 1e-9,
    "cancel of an unknown goal": lambda e, g: g.command == tandem.goal_t.CANCEL and
    g.goal_id not in goal_ids,
}
for wanted, messages in ((wanted_states, bad_states), (wanted_goals, bad_goals)):
    for name, test in wanted.items():
        assert sum(1 for e, m in messages if test(e, m)) == 1, f"malformed.lcm: {name}"
    assert len(messages) == len(wanted), f"malformed.lcm: {len(messages)} bad messages"
assert len(set(goal_ids)) == len(goal_ids), goal_ids
undecodable = [entry for entry, m in bad if m is None]
channels = {entry["channel"] for entry in undecodable}
assert len(undecodable) >= 4 and channels == set(TYPES), channels

_, states, goals, bad = check_log(os.path.join(LOGS, "cooperative_panel.json"))
starts = {}
for entry in load_yaml("scenarios", "cooperative_panel.yaml")["robots"]:
    robot = load_yaml("scenarios", entry["description"])
    starts[robot["name"]] = robot["home"] if entry["start"] == "home" else entry["start"]
check_states(states, starts, ticks(1.0))
check_goal(goals[0], 1, "cooperative_panel.yaml")

logs = sorted(glob.glob(os.path.join(LOGS, "*.lcm")))
assert len(logs) == 5 and len(glob.glob(os.path.join(LOGS, "*.json"))) == 5, logs
print(f"{len(logs)} logs as their JSON says: 1 passed, 0 failed")
