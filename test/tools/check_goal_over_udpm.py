"""tools/tandem-goal over UDP multicast (run it through tools/netns-run, which sets
TANDEM_LCM_URL): a subscriber in this process receives the goal that the tool sends, on the
default channel and on --channel, with the scenario's target.

Usage: check_goal_over_udpm.py (generated types on PYTHONPATH)
"""
import os
import select
import subprocess
import sys
import time

import lcm
import yaml

import tandem

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENARIO = os.path.join(ROOT, "config", "scenarios", "robot_a_point_to_point.yaml")

url = os.environ["TANDEM_LCM_URL"]
assert url.startswith("udpm://"), url
received = []
bus = lcm.LCM(url)
for channel in ("TANDEM_GOAL", "OTHER_GOAL"):
    bus.subscribe(channel, lambda c, data: received.append((c, tandem.goal_t.decode(data))))


def send(*args):
    result = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "tandem-goal"), *args],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    deadline = time.monotonic() + 5.0
    count = len(received)
    while len(received) == count and time.monotonic() < deadline:
        if select.select([bus.fileno()], [], [], 0.05)[0]:
            bus.handle()
    assert len(received) == count + 1, f"{len(received) - count} goals received after {args}"
    return received[-1]


channel, goal = send("--scenario", SCENARIO, "--goal-id", "5")
with open(SCENARIO, encoding="utf-8") as f:
    target = yaml.safe_load(f)["robots"][0]["waypoints"][0][0]
assert channel == "TANDEM_GOAL", channel
assert goal.goal_id == 5 and goal.command == tandem.goal_t.GOAL, (goal.goal_id, goal.command)
[robot] = goal.robots
pose = robot.waypoints[0].poses[0]
assert robot.robot_id == "robot_a" and pose.frame == target["frame"], (robot.robot_id, pose.frame)
assert list(pose.position) == target["position"], pose.position
assert list(pose.orientation) == target["orientation"], pose.orientation

channel, goal = send("--cancel", "5", "--channel", "OTHER_GOAL")
assert channel == "OTHER_GOAL" and goal.command == tandem.goal_t.CANCEL and goal.goal_id == 5
print("2 goals sent and received over", url, ": 2 passed, 0 failed")
