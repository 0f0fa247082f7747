"""plot-log: plot a Tandem LCM log as PNG files.

  plot-log LOG.lcm [--out DIR] [--config DIR]

Messages are told apart by their fingerprint, whatever the channel; events that are no Tandem
message (truncated, garbage, other types) are skipped and counted. Robots are the robot YAMLs
below --config (default: the repository's config/) whose `name` is a robot_state_t.robot_id;
forward kinematics is Pinocchio's on their URDF. Writes into DIR (default: LOG without .lcm, plus
-plots):
  tcp_paths.png        TCP paths in 3D: measured (robot_state_t, solid), the first and the last
                       plan (trajectory_t knots, dashed and dotted), the goals' targets (x), each
                       robot as a stick figure of its link frames at its first (left) and last
                       state (right)
  joints_ROBOT.png     joint positions over time: measured, and the first and last plan's knots
  planner_timing.png   solve time and its phases per plan (planner_status_t), if any
and prints one line per figure. States are taken in utime order; the final TCP position printed
is that of the newest state.
"""
import collections
import math
import os

import lcm
import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tandem_tools.errors import InputError
from tandem_tools.launch import ROOT, argument_parser
from tandem_tools.lcmtypes import decode, msgs
from tandem_tools.robots import load_robots


class Log:
    """What a log holds, decoded, with what could not be used counted."""

    def __init__(self, path, robots):
        self.events = 0
        self.types = collections.Counter()
        self.undecodable = collections.Counter()  # channel -> events that are no message
        self.unusable = collections.Counter()  # reason -> number of states or plan entries
        self.states = collections.defaultdict(list)  # robot -> [(utime, q in URDF order)]
        self.plans = []  # [(trajectory_t, its knots as plan_knots() gives them)]
        self.statuses, self.goals = [], []
        self.robots = robots
        if not os.path.isfile(path):
            raise InputError(f"{path}: no such file")
        try:
            log = lcm.EventLog(path, "r")
        except (OSError, ValueError) as e:
            raise InputError(f"{path}: cannot read the log: {e}") from None
        for event in log:
            self.events += 1
            message = decode(event.data)
            if message is None:
                self.undecodable[event.channel] += 1
                continue
            self.types[type(message).__name__] += 1
            if isinstance(message, msgs.robot_state_t):
                self._add_state(message)
            elif isinstance(message, msgs.trajectory_t):
                self.plans.append((message, self.plan_knots(message)))
            elif isinstance(message, msgs.planner_status_t):
                self.statuses.append(message)
            elif isinstance(message, msgs.goal_t) and message.command == msgs.goal_t.GOAL:
                self.goals.append(message)
        log.close()
        for states in self.states.values():
            states.sort(key=lambda s: s[0])

    def joints(self, robot_id, joint_names, q, what):
        """q (a row per state or knot) with its columns in the robot's URDF order, or None,
        counted under `what`, when it cannot be used."""
        robot = self.robots.get(robot_id)
        if robot is None:
            self.unusable[f"{what} of unknown robot '{robot_id}'"] += 1
            return None
        if not robot.has_joints(joint_names):
            self.unusable[f"{what} of {robot_id} with other joints than its URDF's"] += 1
            return None
        q = np.array(q, dtype=float).reshape(-1, len(joint_names))
        if not np.all(np.isfinite(q)):
            self.unusable[f"{what} of {robot_id} not finite"] += 1
            return None
        return q[:, [list(joint_names).index(name) for name in robot.joint_names]]

    def _add_state(self, s):
        q = self.joints(s.robot_id, s.joint_names, [s.q], "states")
        if q is not None:
            self.states[s.robot_id].append((s.utime, q[0]))

    def plan_knots(self, plan):
        """{robot_id: (times in us, q per knot in URDF order)} of a plan's usable entries."""
        knots = {}
        for r in plan.robots:
            q = self.joints(r.robot_id, r.joint_names, r.q, "plan entries")
            if q is not None and len(q):
                knots[r.robot_id] = (plan.start_utime + 1e6 * np.array(r.t), q)
        return knots

    def t0(self):
        """The earliest utime of a state, plan or status: time zero of the plots."""
        utimes = [s[0][0] for s in self.states.values() if s]
        utimes += [p.start_utime for p, _ in self.plans] + [s.utime for s in self.statuses]
        return min(utimes) if utimes else 0

    def summary(self, path):
        types = ", ".join(f"{name} {n}" for name, n in sorted(self.types.items()))
        line = f"{path}: {self.events} events ({types or 'none decoded'}); " \
               f"{sum(self.undecodable.values())} undecodable"
        if self.undecodable:
            line += " (" + ", ".join(f"{n} on {channel}" for channel, n in
                                     sorted(self.undecodable.items())) + ")"
        if self.unusable:
            line += "; unusable: " + ", ".join(f"{n} {why}" for why, n in
                                               sorted(self.unusable.items()))
        return line


def first_and_last(items):
    return items[:1] + items[1:][-1:]


def agg_figure(**kwargs):
    """A figure drawn by the Agg backend: no display, no pyplot state."""
    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def tcp_path(robot, frame, qs):
    points = []
    for q in qs:
        robot.kinematics(q)
        points.append(robot.frame_position(frame))
    return np.array(points)


def equal_axes(ax, points):
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = (lo + hi) / 2, max((hi - lo).max() / 2, 0.1) * 1.05
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")


def plot_tcp_paths(log, out):
    names = sorted(log.states)
    planned = first_and_last(log.plans)
    colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    fig = agg_figure(figsize=(13, 6.5))
    axes = [fig.add_subplot(1, 2, i + 1, projection="3d") for i in range(2)]
    finals, everything, c = [], [], 0
    for name in names:
        robot = log.robots[name]
        qs = [q for _, q in log.states[name]]
        for frame in robot.tcp_frames:
            colour = colours[c % len(colours)]
            c += 1
            path = tcp_path(robot, frame, qs)
            finals.append(f"{name} {frame} final ({', '.join(f'{v:.6f}' for v in path[-1])}) m")
            everything.append(path)
            for ax in axes:  # wide and pale, so that a plan it follows shows on top
                ax.plot(*path.T, color=colour, linewidth=3.5, alpha=0.4,
                        label=f"{name} {frame} measured")
            for k, (plan, knots) in enumerate(planned):
                if name not in knots:
                    continue
                p = tcp_path(robot, frame, knots[name][1])
                everything.append(p)
                which = "first" if k == 0 else "last"
                for ax in axes:
                    ax.plot(*p.T, "--" if k == 0 else ":", color=colour, linewidth=1.5,
                            label=f"{name} {frame} plan {plan.plan_id} ({which})")
    for goal in log.goals:
        for r in goal.robots:
            for w in r.waypoints:
                for pose in w.poses:
                    if all(math.isfinite(v) for v in pose.position):
                        everything.append(np.array([pose.position]))
                        for ax in axes:
                            ax.scatter(*np.array(pose.position), marker="x", color="k")
    for ax, which, title in ((axes[0], 0, "first state"), (axes[1], -1, "last state")):
        for name in names:
            robot = log.robots[name]
            robot.kinematics(log.states[name][which][1])
            for a, b in robot.sticks():
                ax.plot(*np.array([a, b]).T, color="0.35", linewidth=1.2)
                everything.append(np.array([a, b]))
        ax.set_title(f"TCP paths, robots at their {title}")
    equal_axes(axes[0], np.vstack(everything))
    equal_axes(axes[1], np.vstack(everything))
    axes[1].legend(loc="upper left", fontsize=7, bbox_to_anchor=(1.02, 1.0))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tcp_paths.png"), dpi=110)
    drawn = " and ".join(str(p.plan_id) for p, _ in planned) if planned else "none"
    return f"tcp_paths.png: {', '.join(finals)}; plans drawn: {drawn} of {len(log.plans)}"


def joint_unit(robot, name):
    kind = robot.model.joints[robot.model.getJointId(name)].shortname()
    return "m" if "Prismatic" in kind or kind.startswith("JointModelP") else "rad"


def plot_joints(log, name, out, t0):
    robot = log.robots[name]
    states = log.states[name]
    t = (np.array([u for u, _ in states]) - t0) / 1e6
    q = np.array([q for _, q in states])
    planned = [(plan, knots[name]) for plan, knots in first_and_last(log.plans) if name in knots]
    n = len(robot.joint_names)
    cols = 5 if n > 12 else 4
    rows = math.ceil(n / cols)
    fig = agg_figure(figsize=(3.2 * cols, 2.3 * rows))
    axes = fig.subplots(rows, cols, squeeze=False)
    for j, joint in enumerate(robot.joint_names):
        ax = axes.flat[j]
        ax.plot(t, q[:, j], color="C0", label="measured")
        for k, (plan, (utimes, knots)) in enumerate(planned):
            ax.plot((utimes - t0) / 1e6, knots[:, j], "o--" if k == 0 else "x:",
                    color="C1" if k == 0 else "C3", markersize=3, linewidth=1,
                    label=f"plan {plan.plan_id} knots")
        ax.set_title(joint, fontsize=9)
        ax.set_ylabel(joint_unit(robot, joint))
        ax.grid(alpha=0.3)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax in axes.flat[max(n - cols, 0):n]:
        ax.set_xlabel("t (s)")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"{name}: joint positions")
    fig.tight_layout()
    file = f"joints_{name}.png"
    fig.savefig(os.path.join(out, file), dpi=100)
    knots = " + ".join(str(len(k[0])) for _, k in planned) or "0"
    return (f"{file}: {n} joints, {len(states)} states over {t[-1] - t[0]:.3f} s, {knots} "
            "planned knots")


def plot_timing(log, out, t0):
    per_plan = {}
    for s in log.statuses:  # the first status naming a plan reports the solve that made it
        if s.plan_id > 0:
            per_plan.setdefault(s.plan_id, s)
    fig = agg_figure(figsize=(9, 6.5))
    top, bottom = fig.subplots(2, 1, sharex=True)
    ids = sorted(per_plan)
    solve = np.array([per_plan[i].solve_time * 1e3 for i in ids])
    t = np.array([(per_plan[i].utime - t0) / 1e6 for i in ids])
    top.plot(t, solve, "o-", markersize=3)
    top.set_ylabel("solve time (ms)")
    top.set_title("planner: solve time per plan")
    top.grid(alpha=0.3)
    phases = sorted({name for s in per_plan.values() for name in s.timer_names})
    bottom_of = np.zeros(len(ids))
    width = (t.max() - t.min()) / max(len(ids), 1) * 0.8 if len(ids) > 1 else 0.05
    for phase in phases:
        ms = np.array([dict(zip(per_plan[i].timer_names, per_plan[i].timer_seconds)).get(phase, 0)
                       * 1e3 for i in ids])
        bottom.bar(t, ms, width, bottom=bottom_of, label=phase)
        bottom_of += ms
    bottom.set_ylabel("phases (ms)")
    bottom.set_xlabel("t (s)")
    if phases:
        bottom.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "planner_timing.png"), dpi=100)
    if not ids:
        return f"planner_timing.png: {len(log.statuses)} statuses, no plan"
    return (f"planner_timing.png: {len(ids)} plans, solve time median {np.median(solve):.1f} ms, "
            f"max {solve.max():.1f} ms")


def main(argv=None):
    ap = argument_parser("plot-log", __doc__)
    ap.add_argument("log", metavar="LOG.lcm")
    ap.add_argument("--out", metavar="DIR", help="output folder (default: LOG-plots)")
    ap.add_argument("--config", metavar="DIR", default=os.path.join(ROOT, "config"),
                    help="robot YAMLs below here (default: %(default)s)")
    args = ap.parse_args(argv)
    log = Log(args.log, load_robots(args.config))
    print(log.summary(args.log))
    if not log.states and not log.statuses:
        print(f"{args.log}: nothing to plot (no usable robot_state_t, no planner_status_t)")
        return 1
    out = args.out or os.path.splitext(args.log)[0] + "-plots"
    os.makedirs(out, exist_ok=True)
    t0 = log.t0()
    if log.states:
        print(plot_tcp_paths(log, out))
    for name in sorted(log.states):
        print(plot_joints(log, name, out, t0))
    if log.statuses:
        print(plot_timing(log, out, t0))
    return 0
