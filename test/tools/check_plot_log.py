"""tools/plot-log on a log written here, with planner statuses, two plans, bytes that are no
message and states it cannot use; then on test/logs/malformed.lcm; then on bad input.

Usage: check_plot_log.py (generated types on PYTHONPATH)
"""
import json
import os
import re
import tempfile

import lcm
import numpy as np
import pinocchio as pin

import tandem
from plot_checks import ROOT, check_final_tcp, check_png, plot_log

ROBOTS = os.path.join(ROOT, "config", "robots")


def joint_names(robot):
    model = pin.buildModelFromUrdf(os.path.join(ROBOTS, f"{robot}.urdf"))
    return [model.names[j] for j in range(1, model.njoints)]


def state(robot, utime, q):
    s = tandem.robot_state_t()
    s.utime, s.robot_id = utime, robot
    s.joint_names = joint_names(robot if robot in ("robot_a", "robot_b") else "robot_a")
    s.num_joints = len(s.joint_names)
    s.q, s.qd, s.tau = list(q), [0.0] * s.num_joints, [0.0] * s.num_joints
    return s


def plan(plan_id, start_utime, entries):
    """A trajectory_t of (robot_id, joint names, knot times, q per knot)."""
    m = tandem.trajectory_t()
    m.utime, m.plan_id, m.goal_id = start_utime, plan_id, 1
    m.state_utime, m.start_utime = start_utime, start_utime
    for robot_id, names, t, q in entries:
        r = tandem.robot_trajectory_t()
        r.robot_id, r.joint_names, r.num_joints = robot_id, names, len(names)
        r.t, r.num_knots = list(t), len(t)
        r.q = [list(row) for row in q]
        r.qd = r.qdd = r.tau = [[0.0] * len(names) for _ in t]
        m.robots.append(r)
    m.num_robots = len(m.robots)
    return m


def status(utime, plan_id, solve_time, timers):
    s = tandem.planner_status_t()
    s.utime, s.plan_id, s.goal_id = utime, plan_id, 1
    s.state = tandem.planner_status_t.EXECUTING
    s.solve_time = solve_time
    s.timer_names, s.timer_seconds = list(timers), list(timers.values())
    s.num_timers = len(timers)
    return s


def write_log(path):
    home_a = np.array([0.0, 0.0, 0.0, 0.3, np.pi, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2,
                       0.0])
    dq = np.array([0.4, -0.2, 0.5, 0.1, -0.8, 0.3, -0.4, 0.2, 0.6, 1.0])
    start = 5_000_000
    log = lcm.EventLog(path, "w", overwrite=True)

    def put(channel, message_or_bytes, utime):
        data = message_or_bytes if isinstance(message_or_bytes, bytes) else \
            message_or_bytes.encode()
        log.write_event(utime, channel, data)

    knots = np.linspace(0.0, 1.0, 11)
    put("TANDEM_TRAJECTORY", plan(1, start, [("robot_a", joint_names("robot_a"), knots,
                                              [home_a + s * dq for s in knots])]), start)
    names_b = joint_names("robot_b")
    put("TANDEM_TRAJECTORY", plan(2, start + 500_000, [
        ("robot_a", joint_names("robot_a"), knots, [home_a + (1 - s) * dq for s in knots]),
        ("robot_b", names_b[::-1][1:], knots[:2], np.zeros((2, len(names_b) - 1)))]),
        start + 500_000)
    for k in range(101):
        put("TANDEM_ROBOT_STATE", state("robot_a", start + 10_000 * k, home_a + k / 100 * dq),
            start + 10_000 * k)
        if k % 5 == 0:
            put("TANDEM_ROBOT_STATE",
                state("robot_b", start + 10_000 * k, np.full(15, 0.1 * k / 5)), start + 10_000 * k)
    put("TANDEM_ROBOT_STATE", state("robot_z", start, home_a), start + 1_000_001)
    valid = state("robot_a", start, home_a).encode()
    put("TANDEM_ROBOT_STATE", valid[:40], start + 1_000_002)
    put("TANDEM_ROBOT_STATE", valid + b"\0\0\0", start + 1_000_003)
    put("OTHER", b"not a message", start + 1_000_004)
    # Older than the newest state although logged last: not the final state.
    put("TANDEM_ROBOT_STATE", state("robot_a", start + 5_000, home_a - dq), start + 1_000_005)
    put("TANDEM_PLANNER_STATUS", status(start + 20_000, 1, 0.020,
                                        {"nlp_eval": 0.005, "ipopt": 0.015}), start + 20_000)
    put("TANDEM_PLANNER_STATUS", status(start + 300_000, 1, 0.020, {}), start + 300_000)
    put("TANDEM_PLANNER_STATUS", status(start + 520_000, 2, 0.010,
                                        {"nlp_eval": 0.004, "ipopt": 0.006}), start + 520_000)
    log.close()


with tempfile.TemporaryDirectory() as tmp:
    log_file = os.path.join(tmp, "synthetic.lcm")
    write_log(log_file)
    plots = os.path.join(tmp, "plots")
    result = plot_log(log_file, "--out", plots)
    assert result.returncode == 0, result.stdout + result.stderr
    print(result.stdout, end="")
    out = result.stdout
    for expected in (
            "132 events (planner_status_t 3, robot_state_t 124, trajectory_t 2); 3 undecodable "
            "(1 on OTHER, 2 on TANDEM_ROBOT_STATE)",
            "1 plan entries of robot_b with other joints than its URDF's",
            "1 states of unknown robot 'robot_z'",
            "plans drawn: 1 and 2 of 2",
            "joints_robot_a.png: 10 joints, 102 states over 1.000 s, 11 + 11 planned knots",
            "joints_robot_b.png: 15 joints, 21 states over 1.000 s, 0 planned knots",
            "planner_timing.png: 2 plans, solve time median 15.0 ms, max 20.0 ms"):
        assert expected in out, f"'{expected}' not in:\n{out}"
    for png in ("tcp_paths.png", "joints_robot_a.png", "joints_robot_b.png",
                "planner_timing.png"):
        check_png(os.path.join(plots, png))
    check_final_tcp(out, log_file, "robot_a", "tool0_a")
    check_final_tcp(out, log_file, "robot_b", "tool0_left")
    check_final_tcp(out, log_file, "robot_b", "tool0_right")

    # The committed log of bad input: every event the recorder lists as no message is counted.
    malformed = os.path.join(ROOT, "test", "logs", "malformed.lcm")
    with open(os.path.join(ROOT, "test", "logs", "malformed.json"), encoding="utf-8") as f:
        listed = json.load(f)["events"]
    result = plot_log(malformed, "--out", os.path.join(tmp, "malformed"))
    assert result.returncode == 0, result.stdout + result.stderr
    undecodable = sum(1 for e in listed if e.get("decodable") is False)
    assert f"{len(listed)} events" in result.stdout and \
        f"; {undecodable} undecodable" in result.stdout, result.stdout
    for expected in ("1 states of robot_a not finite",
                     "2 states of robot_a with other joints than its URDF's",
                     "1 states of unknown robot 'robot_c'"):
        assert expected in result.stdout, f"'{expected}' not in:\n{result.stdout}"

    # Bad input: exit status 2, the file named.
    missing = os.path.join(tmp, "missing.lcm")
    result = plot_log(missing)
    assert result.returncode == 2 and missing in result.stderr, result.stderr
    result = plot_log(log_file, "--config", tmp)
    assert result.returncode == 2 and "no robot YAML" in result.stderr, result.stderr
    empty = os.path.join(tmp, "empty.lcm")
    lcm.EventLog(empty, "w").close()
    result = plot_log(empty)
    assert result.returncode == 1 and re.search("nothing to plot", result.stdout), result.stdout
print("plot-log: 1 passed, 0 failed")
