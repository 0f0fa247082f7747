"""A recorded log (test/logs/) replayed by lcm-logplayer into tandem-planner, as separate
processes over UDP multicast (run it through tools/netns-run): every bad input of the log gets a
status naming it (the log's JSON listing says which words), plans have increasing ids, start
after the state they were made from (a state of the log), and the daemon stops cleanly.

With --flood SPEED the log is played SPEED times too fast, a flood of messages: the daemon
must survive it (heartbeats on time, a clean stop); messages may be dropped by the network then,
so the statuses are not checked one by one.

Usage: check_daemon_logplayer.py TANDEM_PLANNER PLANNER.yaml LOG.lcm [--flood SPEED] (generated
types on PYTHONPATH)
"""
import json
import os
import signal
import subprocess
import sys

import lcm

import tandem as msgs
from process_checks import Bus, Checks

planner_bin, config, log_file = sys.argv[1:4]
flood = float(sys.argv[5]) if len(sys.argv) == 6 and sys.argv[4] == "--flood" else None
url = os.environ["TANDEM_LCM_URL"]
listing = json.load(open(log_file[:-len(".lcm")] + ".json"))

bus = Bus(url, {"TANDEM_PLANNER_STATUS": msgs.planner_status_t.decode,
                "TANDEM_TRAJECTORY": msgs.trajectory_t.decode,
                "TANDEM_HEARTBEAT": msgs.heartbeat_t.decode})
statuses, plans, heartbeats = (bus[c] for c in ("TANDEM_PLANNER_STATUS", "TANDEM_TRAJECTORY",
                                                "TANDEM_HEARTBEAT"))
spin = bus.spin
check = Checks()


daemon = subprocess.Popen([planner_bin, config])
spin(30, lambda: heartbeats)
check(bool(heartbeats), "the daemon is up (a heartbeat)")
# Listening all along: a socket left unread would overflow with the log's own messages.
play = subprocess.Popen(["lcm-logplayer", "-l", url, "-s", str(flood or 1.0), log_file],
                        stdout=subprocess.DEVNULL)
spin(60, lambda: play.poll() is not None)
check(play.wait() == 0, "lcm-logplayer played the log")
# Until the daemon has caught up with the log's last states (it solves as they come).
last = max(e["utime"] for e in listing["events"] if e["channel"] == "TANDEM_ROBOT_STATE")
if flood:
    beats = len(heartbeats)
    spin(2.2)
    check(len(heartbeats) >= beats + 2, "heartbeats go on after the flood")
else:
    spin(30, lambda: any(s.utime >= last - 100_000 for s in statuses))
spin(0.5)
daemon.send_signal(signal.SIGTERM)
check(daemon.wait(10) == 0, "tandem-planner stops cleanly on SIGTERM")

texts = [s.message.lower() for s in statuses]
check(bool(statuses), f"{len(statuses)} status messages")
if flood:
    check.finish()
for event in listing["events"]:
    for word in event.get("status_names", []):
        check(any(word.lower() in t for t in texts),
              f"event {event['index']} ({event['what']}): a status names '{word}'")

state_utimes = set()
for event in lcm.EventLog(log_file, "r"):
    if event.channel == "TANDEM_ROBOT_STATE":
        try:
            state_utimes.add(msgs.robot_state_t.decode(event.data).utime)
        except Exception:  # the log's undecodable bytes
            pass
check(bool(plans), f"{len(plans)} plans published")
ids = [p.plan_id for p in plans]
check(ids == sorted(set(ids)), "plan ids increase")
check(all(p.state_utime in state_utimes for p in plans), "plans start from states of the log")
check(all(p.start_utime >= p.state_utime for p in plans), "plans start after their state")
check.finish()
