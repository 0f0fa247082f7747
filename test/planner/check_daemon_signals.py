"""tandem-planner as a process against signals (run it through tools/netns-run): SIGHUP, SIGUSR1,
SIGUSR2 and SIGPIPE leave it running (heartbeats go on, stderr says SIGHUP was ignored), and a
SIGTERM in the middle of a long cold solve (tandem-sim's robot A, a goal of six waypoints at 400
intervals each: seconds of Ipopt) stops it cleanly at Ipopt's next iteration, in well under the
solve's time.

Usage: check_daemon_signals.py TANDEM_PLANNER TANDEM_SIM (generated types on PYTHONPATH)
"""
import os
import signal
import subprocess
import sys
import tempfile
import time

import yaml

import tandem as msgs
from process_checks import Bus, Checks

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
planner_bin, sim_bin = sys.argv[1:3]
url = os.environ["TANDEM_LCM_URL"]
tmp = tempfile.mkdtemp(prefix="tandem-signals-")
robot = os.path.join(ROOT, "config", "robots", "robot_a.yaml")
with open(os.path.join(tmp, "planner.yaml"), "w", encoding="utf-8") as f:
    yaml.safe_dump({"robots": [robot], "replan": {"cold_time_limit": 60.0},
                    "ocp": {"intervals": 400}}, f)
# The waypoints of robot_a_waypoints.yaml twice: six phases.
with open(os.path.join(ROOT, "config", "scenarios", "robot_a_waypoints.yaml"),
          encoding="utf-8") as f:
    scenario = yaml.safe_load(f)
scenario["robots"][0]["description"] = robot
scenario["robots"][0]["waypoints"] *= 2
with open(os.path.join(tmp, "six.yaml"), "w", encoding="utf-8") as f:
    yaml.safe_dump(scenario, f)

bus = Bus(url, {"TANDEM_PLANNER_STATUS": msgs.planner_status_t.decode,
                "TANDEM_TRAJECTORY": None, "TANDEM_HEARTBEAT": None, "TANDEM_ROBOT_STATE": None})
statuses, plans, heartbeats, states = (bus[c] for c in (
    "TANDEM_PLANNER_STATUS", "TANDEM_TRAJECTORY", "TANDEM_HEARTBEAT", "TANDEM_ROBOT_STATE"))
spin = bus.spin
check = Checks()


log = open(os.path.join(tmp, "planner.stderr"), "w+", encoding="utf-8")
daemon = subprocess.Popen([planner_bin, os.path.join(tmp, "planner.yaml")], stderr=log)
sim = subprocess.Popen([sim_bin, os.path.join(ROOT, "config", "scenarios", "robot_a_waypoints.yaml")],
                       stdout=subprocess.DEVNULL)
spin(30, lambda: heartbeats and states)
check(bool(heartbeats) and bool(states), "daemon and simulator are up")

for sig in (signal.SIGHUP, signal.SIGUSR1, signal.SIGUSR2, signal.SIGPIPE):
    daemon.send_signal(sig)
beats = len(heartbeats)
spin(2.2)
check(daemon.poll() is None, "SIGHUP, SIGUSR1, SIGUSR2 and SIGPIPE leave it running")
check(len(heartbeats) >= beats + 2, "heartbeats go on after them")
log.seek(0)
check("SIGHUP ignored" in log.read(), "stderr says SIGHUP was ignored")

goal = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "tandem-goal"), "--scenario",
                       os.path.join(tmp, "six.yaml"), "--goal-id", "3"],
                      capture_output=True, text=True, timeout=60)
check(goal.returncode == 0, "the goal of six waypoints is sent: " + goal.stdout + goal.stderr)
spin(1.5)
check(not plans, "its cold solve runs (no plan after 1.5 s)")
start = time.monotonic()
daemon.send_signal(signal.SIGTERM)
try:
    code = daemon.wait(30)
except subprocess.TimeoutExpired:
    daemon.kill()
    code = None
took = time.monotonic() - start
print(f"tandem-planner stopped {took:.3f} s after SIGTERM in the middle of the cold solve")
check(code == 0, f"it stops cleanly on SIGTERM mid-solve (exit {code})")
# The solve would run for seconds more: stopped at Ipopt's next iteration (0.2 s apart here).
check(took < 3.0, f"it stops at the solve's next iteration, not at its end ({took:.3f} s)")
sim.send_signal(signal.SIGTERM)
sim.wait(10)
check.finish()
