"""record-test-logs: write the LCM logs of test/logs, for logplayer-driven tests of the daemon.

  record-test-logs [--out-dir DIR]   write the logs (default: test/logs)
  record-test-logs --check           exit 1 if a committed log differs from what this writes

Deterministic: every event has an explicit timestamp, equal to the utime of its message, from
1 000 000 us on; robots at rest publish states at 200 Hz, joints in URDF order. Each NAME.lcm
has a NAME.json beside it that lists every event: its index in the log, utime, channel, what it
is and what the daemon (which subscribes TANDEM_ROBOT_STATE, TANDEM_GOAL and TANDEM_OCTOMAP and
publishes TANDEM_TRAJECTORY, TANDEM_PLANNER_STATUS, TANDEM_HEARTBEAT) should do with it; for a
bad input, `status_names` lists words its planner_status_t.message should contain, and
`decodable` is false for bytes that are no message of the channel's type.
  goal_robot_a.lcm       robot_a for 3 s, one reachable goal at 0.1 s
  preempt.lcm            goal 1 at 0.1 s, a different goal 2 at 1.0 s, a CANCEL of goal 2 at 2 s
  dropped_states.lcm     as goal_robot_a with a 0.5 s gap without states and single drops
  malformed.lcm          a valid goal among bad bytes, bad states and bad goals
  cooperative_panel.lcm  robot_a and robot_b at the scenario's start, its goal with its grasp
"""
import filecmp
import json
import math
import os
import random
import sys
import tempfile

import lcm

from tandem_tools.goal import cancel, goal_from_scenario, pose, scenario_robots
from tandem_tools.inputs import Field
from tandem_tools.launch import ROOT, argument_parser
from tandem_tools.lcmtypes import msgs
from tandem_tools.robots import Robot

START = 1_000_000  # us, the first utime of every log
PERIOD = 5_000  # us, states at 200 Hz
BETWEEN = PERIOD // 2  # us, injected events fall between two states
STATE, GOAL, OCTOMAP = "TANDEM_ROBOT_STATE", "TANDEM_GOAL", "TANDEM_OCTOMAP"
SCENARIOS = os.path.join(ROOT, "config", "scenarios")
OUT_DIR = os.path.join(ROOT, "test", "logs")


def at(seconds):
    """The utime `seconds` after the start of a log."""
    return START + round(seconds * 1e6)


def state(robot, utime, q):
    s = msgs.robot_state_t()
    s.utime = utime
    s.robot_id = robot.name
    s.joint_names = list(robot.joint_names)
    s.num_joints = len(s.joint_names)
    s.q = list(q)
    s.qd = [0.0] * s.num_joints
    s.tau = [0.0] * s.num_joints
    return s


def copy(message):
    return type(message).decode(message.encode())


class Log:
    """Events of one log with their descriptions, written in time order (ties: as added)."""

    def __init__(self, name, description):
        self.name, self.description = name, description
        self.events = []
        self.notes = {}

    def add(self, utime, channel, data, what, expect, **extra):
        self.events.append((utime, channel, bytes(data), dict(what=what, expect=expect, **extra)))

    def message(self, utime, channel, message, what, expect, **extra):
        self.add(utime, channel, message.encode(), what, expect, **extra)

    def states(self, robots, seconds, skip=()):
        """States of robots at rest, [(robot, q)], from START for `seconds`; utimes in skip are
        left out."""
        for k in range(round(seconds * 1e6) // PERIOD):
            utime = START + k * PERIOD
            if utime in skip:
                continue
            for robot, q in robots:
                self.message(utime, STATE, state(robot, utime, q), f"{robot.name} state, at rest",
                             f"use as {robot.name}'s newest state")

    def write(self, out_dir):
        self.events.sort(key=lambda e: e[0])
        path = os.path.join(out_dir, self.name)
        log = lcm.EventLog(path + ".lcm", "w", overwrite=True)
        listed = []
        for index, (utime, channel, data, text) in enumerate(self.events):
            log.write_event(utime, channel, data)
            listed.append(dict(index=index, utime=utime, channel=channel, **text))
        log.close()
        header = dict(log=self.name + ".lcm", description=self.description,
                      start_utime=START, end_utime=self.events[-1][0], **self.notes)
        # One event per line: a diff shows which events changed.
        text = json.dumps(header, indent=2)[:-2] + ',\n  "events": [\n' + \
            ",\n".join("    " + json.dumps(e) for e in listed) + "\n  ]\n}\n"
        with open(path + ".json", "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        return path + ".lcm"


def describe_goal(goal):
    targets = [f"{r.robot_id} " + " then ".join(
        "+".join(f"{p.frame} at ({', '.join(f'{v:g}' for v in p.position)})" for p in w.poses)
        for w in r.waypoints) for r in goal.robots if r.waypoints]
    grasps = "".join(f", grasp of {g.mass:g} kg by {' and '.join(g.robot_ids)}"
                     for g in goal.grasps)
    return f"goal {goal.goal_id}: {'; '.join(targets)}{grasps}"


def expect_plans(goal):
    return (f"accept: status PLANNING then EXECUTING with goal_id {goal.goal_id}; trajectory_t "
            f"with goal_id {goal.goal_id}, increasing plan_id, state_utime a state's utime of "
            "this log, every plan within limits and collision-free")


def robot_a():
    return Robot(os.path.join(ROOT, "config", "robots", "robot_a.yaml"))


def point_to_point_goal(goal_id, utime):
    return goal_from_scenario(os.path.join(SCENARIOS, "robot_a_point_to_point.yaml"), goal_id,
                              utime)


def goal_robot_a():
    log = Log("goal_robot_a", "robot_a at rest at home for 3 s; at 0.1 s one reachable goal for "
              "its TCP, the target of config/scenarios/robot_a_point_to_point.yaml")
    robot = robot_a()
    log.states([(robot, robot.home)], 3.0)
    goal = point_to_point_goal(1, at(0.1))
    log.message(goal.utime, GOAL, goal, describe_goal(goal), expect_plans(goal))
    return log


def preempt():
    log = Log("preempt", "robot_a at rest at home for 3 s; goal 1 (robot_a_point_to_point) at "
              "0.1 s, goal 2 (robot_a_waypoints, three waypoints) at 1.0 s, a CANCEL of goal 2 "
              "at 2.0 s")
    robot = robot_a()
    log.states([(robot, robot.home)], 3.0)
    first = point_to_point_goal(1, at(0.1))
    log.message(first.utime, GOAL, first, describe_goal(first), expect_plans(first))
    second = goal_from_scenario(os.path.join(SCENARIOS, "robot_a_waypoints.yaml"), 2, at(1.0))
    log.message(second.utime, GOAL, second, describe_goal(second),
                "preempts goal 1: from here on trajectory_t and planner_status_t carry goal_id 2 "
                "(no plan for goal 1 any more)")
    stop = cancel(2, at(2.0))
    log.message(stop.utime, GOAL, stop, "CANCEL of goal 2",
                "goal 2 ends: status IDLE (goal_id 0); no trajectory_t after it")
    return log


def dropped_states():
    gap = (at(1.5), at(2.0))  # no state in [from, to)
    dropped = [at(t) for t in (0.5, 0.8, 1.1, 2.3, 2.6)]
    log = Log("dropped_states", "as goal_robot_a, without the states of 1.5 s to 2.0 s (0.505 s "
              "between two states) and without single states at 0.5, 0.8, 1.1, 2.3 and 2.6 s")
    log.notes = dict(gaps=[dict(from_utime=gap[0] - PERIOD, to_utime=gap[1],
                                missing=(gap[1] - gap[0]) // PERIOD)],
                     dropped_utimes=dropped)
    robot = robot_a()
    log.states([(robot, robot.home)], 3.0, skip=set(range(*gap, PERIOD)) | set(dropped))
    goal = point_to_point_goal(1, at(0.1))
    log.message(goal.utime, GOAL, goal, describe_goal(goal),
                expect_plans(goal) + "; through the gap it keeps its last valid plan, and replans "
                "from the states after it")
    return log


def malformed():
    log = Log("malformed", "robot_a at rest at home for 2.5 s and a valid goal 1 at 0.1 s, among "
              "bytes that are no message, bad states and bad goals (each between two states); "
              "the daemon survives every one, names it in a status and goes on with goal 1")
    robot = robot_a()
    home = robot.home
    log.states([(robot, home)], 2.5)
    goal = point_to_point_goal(1, at(0.1))
    log.message(goal.utime, GOAL, goal, describe_goal(goal), expect_plans(goal))
    rng = random.Random(7)

    def bad(seconds, channel, data, what, status_names, decodable=True):
        log.add(at(seconds) + BETWEEN, channel, data, what,
                "refuse it with a status naming it; goal 1 and the newest valid state stay",
                status_names=status_names, decodable=decodable)

    def bad_state(seconds, what, status_names, **fields):
        s = state(robot, at(seconds) + BETWEEN, home)
        for field, value in fields.items():
            setattr(s, field, value)
        bad(seconds, STATE, s.encode(), what, status_names)

    valid = state(robot, at(0.3) + BETWEEN, home).encode()
    bad(0.3, STATE, valid[:len(valid) // 2], "robot_state_t cut to half its bytes",
        ["truncated"], decodable=False)
    bad(0.35, GOAL, goal.encode()[:-9], "goal_t without its last 9 bytes", ["truncated"],
        decodable=False)
    bad(0.4, STATE, bytes([valid[0] ^ 0xFF]) + valid[1:],
        "robot_state_t with a wrong fingerprint (first byte flipped)", ["fingerprint"],
        decodable=False)
    bad(0.45, STATE, rng.randbytes(64), "64 random bytes", ["fingerprint"], decodable=False)
    bad(0.5, OCTOMAP, rng.randbytes(64), "64 random bytes", ["fingerprint"], decodable=False)
    bad(0.55, GOAL, b"", "an empty message", ["truncated"], decodable=False)

    def home_but(joint, value):
        q = list(home)
        q[robot.joint_names.index(joint)] = value
        return q

    bad_state(0.6, "robot_a state with q[lift] = NaN", ["lift"], q=home_but("lift", math.nan))
    upper = robot.limits("lift")[1]
    bad_state(0.7, f"robot_a state with lift at {upper + 0.5:g} m, 0.5 m beyond its upper "
              "limit", ["lift"], q=home_but("lift", upper + 0.5))
    bad_state(0.8, "state of robot_c, a robot the daemon does not know", ["robot_c"],
              robot_id="robot_c")
    n = len(home) - 1
    bad_state(0.9, f"robot_a state with {n} joints (without wrist_3)", ["wrist_3"], num_joints=n,
              joint_names=robot.joint_names[:n], q=home[:n], qd=[0.0] * n, tau=[0.0] * n)
    bad_state(1.0, "robot_a state naming joint elbow 'knee'", ["knee"],
              joint_names=[name.replace("elbow", "knee") for name in robot.joint_names])
    bad_state(1.1, f"robot_a state with utime {at(0.6) + BETWEEN}, 0.5 s older than the state "
              f"before it ({at(1.1)}): stale", ["stale"], utime=at(0.6) + BETWEEN)

    target = goal.robots[0].waypoints[0].poses[0]

    def bad_goal(seconds, goal_id, what, status_names, robot_id="robot_a", frame=target.frame,
                 position=target.position):
        g = copy(goal)
        g.goal_id, g.utime = goal_id, at(seconds) + BETWEEN
        g.robots[0].robot_id = robot_id
        g.robots[0].waypoints[0].poses = [pose(frame, position, target.orientation)]
        log.message(g.utime, GOAL, g, f"goal {goal_id}: {what}",
                    f"no plan for goal {goal_id}: status REJECTED (or FAILED) with goal_id "
                    f"{goal_id} naming it; goal 1 stays if it was refused before planning",
                    status_names=status_names)

    bad_goal(1.3, 2, "for robot_c, a robot the daemon does not know", ["robot_c"],
             robot_id="robot_c")
    bad_goal(1.4, 3, "for frame tool0_x, no TCP of robot_a", ["tool0_x"], frame="tool0_x")
    bad_goal(1.5, 4, "with the target position (NaN, y, z)", ["position"],
             position=[math.nan, *target.position[1:]])
    stop = cancel(99, at(1.6) + BETWEEN)
    log.message(stop.utime, GOAL, stop, "CANCEL of goal 99, which was never sent",
                "refuse it with a status naming it; goal 1 stays", status_names=["99"])
    # 10 m up: the platform drives anywhere, but no lift reaches the ceiling.
    far = [*target.position[:2], target.position[2] + 10.0]
    bad_goal(1.8, 5, f"with its target 10 m up, at ({', '.join(f'{v:g}' for v in far)})",
             ["reach"], position=far)
    return log


def cooperative_panel():
    file = os.path.join(SCENARIOS, "cooperative_panel.yaml")
    log = Log("cooperative_panel", "robot_a and robot_b at rest at the starts of "
              "config/scenarios/cooperative_panel.yaml for 1 s (both at every state time); at "
              "0.1 s the scenario's goal with its grasp")
    starts = [(robot, robot.home if entry["start"].value == "home"
               else robot.positions(entry["start"]))
              for entry, robot in scenario_robots(Field.load(file))]
    log.states(starts, 1.0)
    goal = goal_from_scenario(file, 1, at(0.1))
    log.message(goal.utime, GOAL, goal, describe_goal(goal), expect_plans(goal) +
                "; the grasp holds: the TCPs keep their relative pose of the start")
    return log


LOGS = (goal_robot_a, preempt, dropped_states, malformed, cooperative_panel)


def record(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    return [make().write(out_dir) for make in LOGS]


def main(argv=None):
    ap = argument_parser("record-test-logs", __doc__)
    ap.add_argument("--out-dir", default=OUT_DIR, help="default: %(default)s")
    ap.add_argument("--check", action="store_true",
                    help=f"write into a temporary folder and compare with {OUT_DIR}")
    args = ap.parse_args(argv)
    if not args.check:
        for path in record(args.out_dir):
            print(f"wrote {path} ({os.path.getsize(path) / 1024:.0f} kB), "
                  f"{os.path.splitext(path)[0]}.json")
        return 0
    with tempfile.TemporaryDirectory() as fresh:
        record(fresh)
        names = sorted(os.listdir(fresh))
        committed = sorted(n for n in os.listdir(args.out_dir) if n.endswith((".lcm", ".json"))) \
            if os.path.isdir(args.out_dir) else []
        stale = [n for n in names if n not in committed or
                 not filecmp.cmp(os.path.join(fresh, n), os.path.join(args.out_dir, n),
                                 shallow=False)]
        extra = [n for n in committed if n not in names]
    for n in stale:
        print(f"out of date (run tools/record-test-logs): {os.path.join(args.out_dir, n)}",
              file=sys.stderr)
    for n in extra:
        print(f"not written by tools/record-test-logs: {os.path.join(args.out_dir, n)}",
              file=sys.stderr)
    if stale or extra:
        return 1
    print(f"{len(names)} files in {args.out_dir} are what tools/record-test-logs writes")
    return 0
