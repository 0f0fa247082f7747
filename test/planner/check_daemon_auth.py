"""tandem-planner with a key (auth.key_file) and tools/tandem-goal --key, as processes over UDP
multicast (run it through tools/netns-run): a goal the tool signs with the key is taken, one it
sends unsigned is rejected (its --wait exits 1 naming why), one signed with another key is
refused, and the same signed bytes sent again (a replay) are refused; the daemon stops cleanly.

Usage: check_daemon_auth.py TANDEM_PLANNER (generated types on PYTHONPATH)
"""
import os
import secrets
import signal
import subprocess
import sys
import tempfile

import lcm
import yaml

import tandem as msgs
from process_checks import Bus, Checks

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
planner_bin = sys.argv[1]
url = os.environ["TANDEM_LCM_URL"]
tmp = tempfile.mkdtemp(prefix="tandem-auth-")


def key_file(name):
    path = os.path.join(tmp, name)
    with open(os.open(path, os.O_WRONLY | os.O_CREAT, 0o600), "w", encoding="ascii") as f:
        f.write(secrets.token_hex(32) + "\n")
    return path


key, other = key_file("planner.key"), key_file("other.key")
with open(os.path.join(tmp, "planner.yaml"), "w", encoding="utf-8") as f:
    yaml.safe_dump({"robots": [os.path.join(ROOT, "config", "robots", "robot_a.yaml")],
                    "auth": {"key_file": "planner.key"}}, f)

bus = Bus(url, {"TANDEM_PLANNER_STATUS": msgs.planner_status_t.decode, "TANDEM_HEARTBEAT": None})
statuses, heartbeats = bus["TANDEM_PLANNER_STATUS"], bus["TANDEM_HEARTBEAT"]
spin = bus.spin
check = Checks()


def goal(goal_id, *args):
    """tandem-goal for robot A's TCP with ARGS, its completed process."""
    return subprocess.run([sys.executable, os.path.join(ROOT, "tools", "tandem-goal"), "--robot",
                           "robot_a", "--frame", "tool0_a", "--position", "0.95", "-0.15", "1.0",
                           "--goal-id", str(goal_id), *args],
                          capture_output=True, text=True, timeout=60)


def said(fragment, goal_id=None):
    return any(fragment in s.message and (goal_id is None or s.goal_id == goal_id)
               for s in statuses)


daemon = subprocess.Popen([planner_bin, os.path.join(tmp, "planner.yaml")])
spin(30, lambda: heartbeats)
check(bool(heartbeats), "the daemon with a key is up")

# Signed: taken (no robot states here, so it waits for them, as goal 11).
check(goal(11, "--key", key).returncode == 0, "tandem-goal --key sends goal 11")
spin(5, lambda: said("waiting: no state of robot 'robot_a' yet", 11))
check(said("waiting: no state of robot 'robot_a' yet", 11), "the signed goal 11 is taken")

unsigned = goal(12, "--wait", "10")
check(unsigned.returncode == 1 and "not signed" in unsigned.stdout,
      "unsigned goal 12 is rejected, tandem-goal --wait says why: " + unsigned.stdout.strip())

check(goal(13, "--key", other).returncode == 0, "goal 13 signed with another key is sent")
spin(5, lambda: said("not the MAC of this goal"))
check(said("not the MAC of this goal"), "and refused")

# A replay: the signed bytes of goal 14 recorded, then sent twice.
record = os.path.join(tmp, "signed.lcm")
check(goal(14, "--key", key, "--url", f"file://{record}?mode=w").returncode == 0,
      "goal 14 signed into a log")
[event] = list(lcm.EventLog(record))
bus.lcm.publish(event.channel, event.data)
spin(5, lambda: said("waiting", 14))
check(said("waiting", 14), "goal 14 taken")
bus.lcm.publish(event.channel, event.data)
spin(5, lambda: said("a replay?", 14))
check(said("a replay?", 14), "goal 14 sent again is refused as a replay")

daemon.send_signal(signal.SIGTERM)
check(daemon.wait(10) == 0, "tandem-planner stops cleanly on SIGTERM")
check.finish()
