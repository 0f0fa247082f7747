"""tandem-goal: send a goal_t (or a cancel) to the planner over LCM.

  tandem-goal --scenario FILE.yaml [options]
  tandem-goal --robot ID --frame F --position X Y Z [--quaternion W X Y Z | --rpy R P Y]
              [--frame F2 --position ...] [--robot ID2 ...] [options]
  tandem-goal --cancel GOAL_ID [options]
  tandem-goal ... --key FILE    (signed, for a planner with auth.key_file)

A scenario's robots (robot_id = the robot YAML's name) with their waypoints, and its grasps,
become the goal; a robot without waypoints of its own (it follows a grasp) is listed with none.
On the command line, each --robot starts a robot with one waypoint, and each --frame a pose of
it. A pose without orientation (no --quaternion/--rpy, none in the scenario) is sent with the
orientation (0, 0, 0, 0), which is no rotation: the position alone is the target. The LCM URL is
--url or $TANDEM_LCM_URL, never LCM's default (multicast on the host network). With --key the
goal (or cancel) is sent as a signed_goal_t: HMAC-SHA-256 under the key of the file (hex digits,
`openssl rand -hex 32`, as the planner's auth.key_file), signed at the wall clock now. Exit status
2 for bad input.
"""
import argparse
import hashlib
import hmac
import math
import os
import select
import struct
import time

import lcm

from tandem_tools.errors import InputError
from tandem_tools.inputs import Field
from tandem_tools.launch import argument_parser
from tandem_tools.lcmtypes import lcm_url, msgs
from tandem_tools.robots import Robot

POSITION_ONLY = (0.0, 0.0, 0.0, 0.0)


def pose(frame, position, orientation=POSITION_ONLY):
    p = msgs.pose_t()
    p.frame = frame
    p.position = list(position)
    p.orientation = list(orientation)
    return p


def robot_goal(robot_id, waypoints):
    """A robot_goal_t from a list of waypoints, each a list of pose_t."""
    r = msgs.robot_goal_t()
    r.robot_id = robot_id
    r.waypoints = []
    for poses in waypoints:
        w = msgs.waypoint_t()
        w.poses = list(poses)
        w.num_poses = len(w.poses)
        r.waypoints.append(w)
    r.num_waypoints = len(r.waypoints)
    return r


def grasp(holders, mass):
    """A grasp_t from (robot_id, tcp_frame) pairs."""
    g = msgs.grasp_t()
    g.robot_ids = [robot_id for robot_id, _ in holders]
    g.tcp_frames = [frame for _, frame in holders]
    g.num_holders = len(holders)
    g.mass = float(mass)
    return g


def goal(goal_id, utime, robots, grasps=()):
    m = msgs.goal_t()
    m.utime = utime
    m.goal_id = goal_id
    m.command = msgs.goal_t.GOAL
    m.robots = list(robots)
    m.num_robots = len(m.robots)
    m.grasps = list(grasps)
    m.num_grasps = len(m.grasps)
    return m


def cancel(goal_id, utime):
    m = goal(goal_id, utime, [])
    m.command = msgs.goal_t.CANCEL
    return m


def read_key(path):
    """The key of a key file: hex digits, two a byte, whitespace ignored, at least 16 bytes."""
    try:
        with open(path, encoding="ascii", errors="replace") as f:
            text = f.read(4097)
    except OSError as e:
        raise InputError(f"--key {path}: {e.strerror}") from None
    digits = "".join(text.split())
    if len(text) > 4096:
        raise InputError(f"--key {path}: larger than 4 KiB")
    try:
        key = bytes.fromhex(digits)
    except ValueError:
        raise InputError(f"--key {path}: the key must be hex digits (openssl rand -hex 32)") \
            from None
    if len(key) < 16:
        raise InputError(f"--key {path}: the key has {len(key)} bytes, at least 16 are needed")
    return key


def signed(message, key, utime):
    """message (a goal_t) in a signed_goal_t: the MAC of b"tandem.signed_goal_t", utime (8 bytes,
    big-endian) and the goal's bytes under key (lcmtypes/signed_goal_t.lcm)."""
    m = msgs.signed_goal_t()
    m.utime = utime
    m.goal = message.encode()
    m.num_bytes = len(m.goal)
    m.mac = hmac.new(key, b"tandem.signed_goal_t" + struct.pack(">q", utime) + m.goal,
                     hashlib.sha256).digest()
    return m


def quaternion_from_rpy(roll, pitch, yaw):
    """(w, x, y, z) of Rz(yaw) Ry(pitch) Rx(roll), URDF's rpy."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def scenario_target(field, robot):
    """A pose_t from a scenario waypoint entry {frame, position, orientation?}."""
    unknown = sorted(set(field.value) - {"frame", "position", "orientation"}) \
        if isinstance(field.value, dict) else []
    if unknown:
        field.fail(f"unknown key '{unknown[0]}' (allowed: frame, position, orientation)")
    frame = field["frame"].string()
    if frame not in robot.tcp_frames:
        field["frame"].fail(f"'{frame}' is not a TCP frame of robot '{robot.name}' "
                            f"(tcp_frames: {', '.join(robot.tcp_frames)})")
    position = field["position"].numbers(3)
    if not field.has("orientation"):
        return pose(frame, position)
    orientation = field["orientation"].numbers(4)
    if abs(math.sqrt(sum(v * v for v in orientation)) - 1.0) > 1e-6:
        field["orientation"].fail("quaternion (w, x, y, z) must have unit norm")
    return pose(frame, position, orientation)


def scenario_robots(root):
    """[(entry, Robot)] of a scenario's `robots` field, the robots by their YAML's name."""
    entries, names = [], set()
    for entry in root["robots"].items():
        description = entry["description"]
        path = description.path_relative_to_file()
        if not os.path.isfile(path):
            description.fail(f"no such file {path}")
        robot = Robot(path)
        if robot.name in names:
            description.fail(f"robot '{robot.name}' is in the scenario twice")
        names.add(robot.name)
        entries.append((entry, robot))
    if not entries:
        root["robots"].fail("at least one robot is needed")
    return entries


def goal_from_scenario(file, goal_id, utime):
    root = Field.load(file)
    entries = scenario_robots(root)
    robots = {robot.name: robot for _, robot in entries}
    goals = []
    for entry, robot in entries:
        waypoints = entry["waypoints"].items() if entry.has("waypoints") else []
        poses = []
        for w in waypoints:
            if not w.items():
                w.fail("a waypoint needs at least one TCP pose")
            poses.append([scenario_target(p, robot) for p in w.items()])
        goals.append(robot_goal(robot.name, poses))
    grasps = []
    for g in root["grasps"].items() if root.has("grasps") else []:
        holders = []
        for h in g["holders"].items():
            name, frame = h["robot"].string(), h["frame"].string()
            if name not in robots:
                h["robot"].fail(f"no robot of the scenario is named '{name}'")
            if frame not in robots[name].tcp_frames:
                h["frame"].fail(f"'{frame}' is not a TCP frame of robot '{name}'")
            holders.append((name, frame))
        if len(holders) < 2:
            g["holders"].fail("a grasp needs at least two holders")
        mass = g["mass"].number() if g.has("mass") else 0.0
        if mass < 0:
            g["mass"].fail(f"mass {mass} kg is negative")
        grasps.append(grasp(holders, mass))
    return goal(goal_id, utime, goals, grasps)


def int64(text):
    """An argparse type: LCM's int64_t."""
    value = int(text)
    if not -2**63 <= value < 2**63:
        raise ValueError(text)
    return value


class _InOrder(argparse.Action):
    """Keeps --robot, --frame, --position, --quaternion and --rpy in command-line order."""

    def __call__(self, parser, namespace, values, option_string=None):
        namespace.poses.append((self.dest, values))


def goal_from_poses(items, goal_id, utime):
    """The goal of --robot/--frame/--position/--quaternion/--rpy, in order."""
    robots = []  # [robot_id, [[frame, position, orientation], ...]]
    for option, value in items:
        if option == "robot":
            if any(r[0] == value for r in robots):
                raise InputError(f"--robot {value}: given twice (list all its frames after one "
                                 "--robot)")
            robots.append([value, []])
        elif option == "frame":
            if not robots:
                raise InputError(f"--frame {value}: needs a --robot before it")
            robots[-1][1].append([value, None, POSITION_ONLY])
        elif not robots or not robots[-1][1]:
            raise InputError(f"--{option}: needs a --frame before it")
        else:
            current = robots[-1][1][-1]
            if option == "position":
                current[1] = value
            elif current[2] != POSITION_ONLY:
                raise InputError(f"--{option}: frame '{current[0]}' has an orientation already")
            elif option == "rpy":
                current[2] = quaternion_from_rpy(*value)
            else:
                norm = math.sqrt(sum(v * v for v in value))
                if not norm > 0 or not math.isfinite(norm):
                    raise InputError(f"--quaternion {' '.join(map(str, value))}: not a rotation")
                current[2] = tuple(v / norm for v in value)
    for robot_id, poses in robots:
        if not poses:
            raise InputError(f"--robot {robot_id}: no --frame given")
        for frame, position, _ in poses:
            if position is None:
                raise InputError(f"--robot {robot_id} --frame {frame}: no --position given")
    return goal(goal_id, utime, [robot_goal(robot_id, [[pose(*p) for p in poses]])
                                 for robot_id, poses in robots])


def describe(message):
    command = "CANCEL" if message.command == msgs.goal_t.CANCEL else "GOAL"
    return (f"goal {message.goal_id} ({command}, {message.num_robots} robots, "
            f"{message.num_grasps} grasps)")


def show(message):
    """Every field of a goal_t, a line per pose, numbers at full precision."""
    def numbers(values):
        return "(" + ", ".join(repr(float(v)) for v in values) + ")"

    lines = [f"goal_t utime {message.utime}: {describe(message)}"]
    for r in message.robots:
        lines.append(f"  robot {r.robot_id}: {r.num_waypoints} waypoints")
        for i, w in enumerate(r.waypoints):
            lines += [f"    waypoint {i}: {p.frame} position {numbers(p.position)} orientation "
                      f"{numbers(p.orientation)}" for p in w.poses]
    for g in message.grasps:
        holders = ", ".join(f"{robot_id} {frame}" for robot_id, frame in
                            zip(g.robot_ids, g.tcp_frames))
        lines.append(f"  grasp: {holders}; mass {g.mass!r} kg")
    return "\n".join(lines)


def main(argv=None):
    ap = argument_parser("tandem-goal", __doc__)
    source = ap.add_argument_group("what to send (one of)")
    source.add_argument("--scenario", metavar="FILE.yaml", help="the scenario's waypoints, grasps")
    source.add_argument("--robot", metavar="ID", action=_InOrder, help="a robot by its name")
    source.add_argument("--frame", metavar="F", action=_InOrder, help="a TCP frame of it")
    source.add_argument("--position", metavar=("X", "Y", "Z"), type=float, nargs=3,
                        action=_InOrder, help="m, world")
    source.add_argument("--quaternion", metavar=("W", "X", "Y", "Z"), type=float, nargs=4,
                        action=_InOrder, help="orientation, normalized")
    source.add_argument("--rpy", metavar=("R", "P", "Y"), type=float, nargs=3, action=_InOrder,
                        help="orientation: roll, pitch, yaw (rad; URDF's Rz Ry Rx)")
    source.add_argument("--cancel", metavar="GOAL_ID", type=int64, help="cancel goal GOAL_ID")
    ap.add_argument("--goal-id", type=int64, help="default: the time in microseconds")
    ap.add_argument("--utime", type=int64, help="goal_t.utime, us (default: now)")
    ap.add_argument("--channel", default="TANDEM_GOAL", help="default: %(default)s")
    ap.add_argument("--key", metavar="FILE",
                    help="sign it with the key in FILE (hex), as a planner with auth.key_file "
                         "requires")
    ap.add_argument("--url", help="LCM URL (default: $TANDEM_LCM_URL)")
    ap.add_argument("--print", action="store_true", help="print the message")
    ap.add_argument("--dry-run", action="store_true", help="do not send (no URL needed)")
    ap.add_argument("--wait", metavar="S", type=float,
                    help="wait up to S seconds for the planner's verdict on the goal (status on "
                         "--status-channel): exit 0 when it is reached, 1 otherwise")
    ap.add_argument("--status-channel", default="TANDEM_PLANNER_STATUS",
                    help="default: %(default)s")
    ap.set_defaults(poses=[])
    args = ap.parse_args(argv)

    now = time.time_ns() // 1000
    utime = now if args.utime is None else args.utime
    sources = [args.scenario is not None, bool(args.poses), args.cancel is not None]
    if sum(sources) != 1:
        raise InputError("give exactly one of --scenario, --robot ... poses, --cancel")
    if args.cancel is not None:
        if args.goal_id is not None:
            raise InputError("--cancel GOAL_ID names the goal; --goal-id does not go with it")
        message = cancel(args.cancel, utime)
    else:
        goal_id = now if args.goal_id is None else args.goal_id
        message = (goal_from_scenario(args.scenario, goal_id, utime) if args.scenario
                   else goal_from_poses(args.poses, goal_id, utime))
    key = read_key(args.key) if args.key else None
    url = None if args.dry_run else lcm_url(args.url)
    if args.print:
        print(show(message) + (f"\n  signed with the key of {args.key}" if key else ""))
    if url:
        try:
            bus = lcm.LCM(url)
        except RuntimeError as e:
            raise InputError(f"LCM URL '{url}': {e}") from None
        verdicts = []
        if args.wait is not None:
            bus.subscribe(args.status_channel,
                          lambda channel, raw: verdicts.append(msgs.planner_status_t.decode(raw)))
        data = signed(message, key, time.time_ns() // 1000).encode() if key else message.encode()
        bus.publish(args.channel, data)
        print(f"sent {describe(message)}{', signed,' if key else ''} on {args.channel}")
        if args.wait is not None:
            return wait_for_verdict(bus, verdicts, message.goal_id, args.wait)
    return 0


def wait_for_verdict(bus, statuses, goal_id, seconds):
    """Exit status 0 once the planner reports goal_id reached, 1 when it fails, refuses or is
    silent for `seconds`."""
    done = {msgs.planner_status_t.REACHED: "reached", msgs.planner_status_t.FAILED: "failed",
            msgs.planner_status_t.REJECTED: "rejected"}
    end = time.time() + seconds
    while time.time() < end:
        if select.select([bus.fileno()], [], [], 0.05)[0]:
            bus.handle()
        for s in statuses:
            if s.goal_id == goal_id and s.state in done:
                print(s.message or f"goal {goal_id} {done[s.state]}")
                return 0 if s.state == msgs.planner_status_t.REACHED else 1
        statuses.clear()
    print(f"goal {goal_id}: no verdict within {seconds:g} s")
    return 1
