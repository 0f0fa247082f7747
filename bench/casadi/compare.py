"""Tandem against the paper's toolchain: the same OCP rebuilt in CasADi + Ipopt, solved by both.

Usage (the project's venv has casadi 3.8.2, see scripts/requirements-test.txt):

    # problems that `tandem solve SCENARIO.yaml --json FILE` wrote
    python bench/casadi/compare.py P2P.json [MORE.json ...]
    # run tandem on scenarios first, then CasADi on its exports
    python bench/casadi/compare.py --tandem build/release/apps/tandem \\
        config/scenarios/robot_a_point_to_point.yaml [MORE.yaml ...]
    options: --repeat R (R rounds of 3 solves per side, taking turns; medians),
             --default-mu (also solve with Ipopt's default mu_init 0.1),
             --max-rel-diff X (exit 1 when |t_opt difference| / t_opt(Tandem) > X)

What it measures, one thread on both sides (OPENBLAS_NUM_THREADS=OMP_NUM_THREADS=1, also for the
tandem it runs): Tandem's solve time is the JSON's result.solve_time (C++ steady clock around its
Ipopt solves, all screening rounds); CasADi's is Ipopt's wall time inside the nlpsol call
(solver.stats()["t_wall_total"]) and, of that, the share spent evaluating CasADi's functions
(the t_wall_nlp_* entries). Both exclude building the NLP. Each side solves in rounds of 3:
CasADi calls its nlpsol 3 times, one `tandem solve --repeat 3` process solves 3 times from
scratch (solver, NLP, guess); a round's figure is its median (either side's first solve pays
cold caches and page faults, which the median leaves out on both). With --repeat R the sides
take R rounds in turn and each side's figure is the median of its rounds. It prints
both times, iteration counts and t_opt, the relative t_opt difference and the ratio CasADi /
Tandem (Tandem's speed-up), as a markdown table with means for several problems. "TANDEM WORSE"
flags a Tandem t_opt more than 0.5 % above CasADi's (a worse local optimum, or a constraint
screening left out).

How the problem maps to the paper (eq. 10-17) and to the collocation NLP of planner/src/ocp/, which it reproduces:
- the OCP (12) for model INT (10, u = qdd), its system equations (12b) as trapezoidal defects
  over P free-time phases of N intervals; knot variables [q, qd, u] of all robots stacked, then
  the phase durations T_p in [1e-3, t_max];
- boundary conditions (14): q(0) = q0, at rest at both ends, the TCP targets at the end of their
  phase: the position, and for a given rotation, instead of the paper's R - R_target = 0, the
  error-quaternion vector vee(E - E^T) / (2 sqrt(1 + tr E)) = 0 with tr E >= -0.9, E = R_target^T R;
- path constraints (15): q within the URDF limits, qd within the velocity limits, u within the
  robot YAML's acceleration limits, and the sphere pairs (11): every self pair and every
  inter-robot pair at every knot 1..K, as the paper states it, with no screening (Tandem screens
  pairs by distance, then re-solves);
- cooperative grasps at every knot 1..K when the JSON has "grasps": the paper's constant distance
  (16) or the rigid relative position, and equal orientation (17) as the same error quaternion;
- cost J1 = sum T_p (12) or J2 (13) = J1 + trapezoidal quadrature of effort_weight * |u|^2;
- Ipopt with MUMPS and the exact Hessian, Tandem's tol, mu_init 1e-3 and max_iter 500, started
  from the JSON's "initial_guess" (Tandem's own starting point). Without it, a linear blend is
  used and the row is marked "not like-for-like": t_opt is a local optimum of the guess.
Forward kinematics is symbolic, from the URDF (revolute, continuous, prismatic, fixed joints),
in Tandem's joint order; it is checked at Tandem's solution (every target within 1e-4) before
solving, and the run aborts if it does not match.
"""
import os

# One thread for OpenBLAS/OpenMP, before numpy and casadi load them (and for the tandem we run).
os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import xml.etree.ElementTree as ET  # noqa: E402
from collections.abc import Callable  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from functools import partial  # noqa: E402
from pathlib import Path  # noqa: E402

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
# m and error-quaternion norm at Tandem's solution: Ipopt meets the targets to about its tol (1e-6),
# a kinematics mismatch (joint order, an origin, a frame) misses them by far more.
FK_TOLERANCE = 1e-4
WORSE_FLAG = 0.005  # Tandem's t_opt this much above CasADi's is flagged


class CompareError(Exception):
    """A problem file that cannot be rebuilt, or a rebuild that does not match Tandem's."""


# ---------------------------------------------------------------------------------------------
# Symbolic forward kinematics from the URDF


def rpy_matrix(rpy: list[float]) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw: Rz(y) Ry(p) Rx(r)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_rotation(axis: np.ndarray, angle: ca.SX) -> ca.SX:
    """Rodrigues' rotation about a unit axis."""
    K = ca.DM([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return ca.DM.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * (K @ K)


def numbers(element: ET.Element | None, attribute: str, default: str) -> np.ndarray:
    text = element.get(attribute, default) if element is not None else default
    return np.array([float(v) for v in text.split()])


@dataclass
class UrdfJoint:
    kind: str
    parent: str
    R: np.ndarray  # origin rotation in the parent link
    p: np.ndarray  # origin translation in the parent link
    axis: np.ndarray
    index: int  # into Tandem's q, -1 for fixed joints


class Kinematics:
    """Link placements of one robot as CasADi expressions of its q (Tandem's joint order)."""

    def __init__(self, urdf: Path, joint_names: list[str]):
        self.by_child: dict[str, UrdfJoint] = {}
        movable = set()
        for j in ET.parse(urdf).getroot().iter("joint"):
            kind, name = j.get("type"), j.get("name")
            if kind not in ("revolute", "continuous", "prismatic", "fixed"):
                raise CompareError(f"{urdf}: joint '{name}' of type '{kind}' is not supported")
            origin, axis = j.find("origin"), j.find("axis")
            xyz = numbers(origin, "xyz", "0 0 0")
            rpy = numbers(origin, "rpy", "0 0 0")
            a = numbers(axis, "xyz", "1 0 0")  # URDF's default axis
            if kind != "fixed":
                if name not in joint_names:
                    raise CompareError(f"{urdf}: joint '{name}' is not in the JSON's joint list")
                movable.add(name)
            self.by_child[j.find("child").get("link")] = UrdfJoint(
                kind, j.find("parent").get("link"), rpy_matrix(rpy), xyz, a / np.linalg.norm(a),
                joint_names.index(name) if kind != "fixed" else -1)
        if movable != set(joint_names):
            missing = sorted(set(joint_names) - movable)
            raise CompareError(f"{urdf}: has no joints {missing} of the JSON's joint list")

    def placements(self, q: ca.SX) -> "Placements":
        return Placements(self, q)


class Placements:
    """World rotation and position of links at one configuration, each chain built once."""

    def __init__(self, kinematics: Kinematics, q: ca.SX):
        self.kinematics, self.q = kinematics, q
        self.cache: dict[str, tuple[ca.SX, ca.SX]] = {}

    def __call__(self, link: str) -> tuple[ca.SX, ca.SX]:
        if link in self.cache:
            return self.cache[link]
        joint = self.kinematics.by_child.get(link)
        if joint is None:  # the root
            result = (ca.SX.eye(3), ca.SX.zeros(3))
        else:
            R, p = self(joint.parent)
            R, p = R @ joint.R, p + R @ joint.p
            if joint.kind in ("revolute", "continuous"):
                R = R @ axis_rotation(joint.axis, self.q[joint.index])
            elif joint.kind == "prismatic":
                p = p + R @ (joint.axis * self.q[joint.index])
            result = (R, p)
        self.cache[link] = result
        return result


def quaternion_error(E: ca.SX) -> ca.SX:
    """Vector part of the error quaternion of E, sin(angle / 2) axis, as planner/src/pose_error.cpp
    computes it (with its clamp, so iterates beyond the branch bound stay finite)."""
    vee = ca.vertcat(E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1])
    return vee / (2 * ca.sqrt(ca.fmax(1 + ca.trace(E), 1e-6)))


# ---------------------------------------------------------------------------------------------
# The NLP of planner/src/ocp/ (its terms), every constraint written out


@dataclass
class Problem:
    name: str
    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    x_tandem: np.ndarray
    guess_given: bool
    phases: int
    collision_rows: int
    target_error: ca.Function  # x -> per target [position error norm, orientation error norm]
    tolerance: float  # Ipopt's tol, Tandem's setting
    tandem: dict  # the JSON's result: solve_time, iterations, t_opt, ...


def resolve(path: str, json_file: Path) -> Path:
    """A path the JSON holds as tandem saw it: relative to tandem's working directory, which the
    file does not record, so try here, next to the file and at the repository root."""
    for base in (Path.cwd(), json_file.parent, REPO):
        if (base / path).exists():
            return base / path
    raise CompareError(f"{json_file}: cannot find '{path}'")


def build(json_file: Path) -> Problem:
    d = json.loads(json_file.read_text())
    s, result, robots = d["settings"], d["result"], d["robots"]
    if s["model"] != "int" or s["transcription"] != "trapezoidal":
        raise CompareError(f"{json_file}: only model int with trapezoidal collocation is rebuilt")
    if result["status"] != "solved":
        raise CompareError(f"{json_file}: Tandem did not solve it ({result['message']})")
    N = s["intervals"]
    P = 1 + max(t["waypoint"] for r in robots for t in r["targets"])
    K = P * N
    nv = [len(r["joints"]) for r in robots]
    offset = np.concatenate([[0], np.cumsum(nv)]).astype(int)
    nt = int(offset[-1])
    block = 3 * nt
    n = (K + 1) * block + P

    x = ca.SX.sym("x", n)
    T = x[(K + 1) * block:]
    q = [[x[k * block + offset[r]:k * block + offset[r + 1]] for r in range(len(robots))]
         for k in range(K + 1)]
    qd = [x[k * block + nt:k * block + 2 * nt] for k in range(K + 1)]
    u = [x[k * block + 2 * nt:(k + 1) * block] for k in range(K + 1)]
    kinematics = [Kinematics(resolve(r["urdf"], json_file), r["joints"]) for r in robots]
    fk = [[kinematics[r].placements(q[k][r]) for r in range(len(robots))] for k in range(K + 1)]
    q_all = [x[k * block:k * block + nt] for k in range(K + 1)]

    g, lbg, ubg = [], [], []

    def add(rows: ca.SX, lower: float, upper: float) -> None:
        g.append(rows)
        lbg.extend([lower] * rows.numel())
        ubg.extend([upper] * rows.numel())

    # Trapezoidal defects of (12b), interval k of phase k // N.
    for k in range(K):
        h = T[k // N] / N
        add(q_all[k + 1] - q_all[k] - h / 2 * (qd[k] + qd[k + 1]), 0, 0)
        add(qd[k + 1] - qd[k] - h / 2 * (u[k] + u[k + 1]), 0, 0)

    # Targets (14) at the knot ending their phase.
    errors = []
    for r, robot in enumerate(robots):
        for t in robot["targets"]:
            R, p = fk[(t["waypoint"] + 1) * N][r](t["frame"])
            add(p - ca.DM(t["position"]), 0, 0)
            orientation = ca.SX(0)
            if t["rotation"] is not None:
                E = ca.DM(t["rotation"]).T @ R
                add(quaternion_error(E), 0, 0)
                add(ca.trace(E), s["orientation_branch_bound"], ca.inf)
                orientation = ca.norm_2(quaternion_error(E))
            errors.append(ca.vertcat(ca.norm_2(p - ca.DM(t["position"])), orientation))

    # Cooperative grasps (16-17) between the first holder and each other one, knots 1..K.
    for grasp in d.get("grasps", []):
        first, others = grasp["holders"][0], grasp["holders"][1:]
        for k in range(1, K + 1):
            Ri, pi = fk[k][first["robot"]](first["frame"])
            for holder, rel in zip(others, grasp["relative"]):
                Rj, pj = fk[k][holder["robot"]](holder["frame"])
                if grasp["form"] == "rigid":
                    add(Ri.T @ (pj - pi) - ca.DM(rel["position"]), 0, 0)
                else:
                    add(ca.norm_2(pj - pi) - rel["distance"], 0, 0)
                add(quaternion_error(ca.DM(rel["rotation"]).T @ Ri.T @ Rj), 0, 0)

    # Sphere pairs (11): all of them, at every knot after the fixed start.
    def spheres(r: int, group: dict, k: int) -> list[tuple[ca.SX, float]]:
        R, p = fk[k][r](group["frame"])
        return [(p + R @ ca.DM(sp["center"]), sp["radius"]) for sp in group["spheres"]]

    pairs = []  # (robot a, group a, robot b, group b)
    if s["self_collision"]:
        for r, robot in enumerate(robots):
            groups = robot["self_groups"]
            pairs += [(r, groups[a], r, groups[b]) for a, b in robot["self_pairs"]]
    if s["inter_robot_collision"]:
        for ra in range(len(robots)):
            for rb in range(ra + 1, len(robots)):
                pairs += [(ra, A, rb, B) for A in robots[ra]["inter_robot_groups"]
                          for B in robots[rb]["inter_robot_groups"]]
    collision_rows = 0
    for k in range(1, K + 1):
        for ra, A, rb, B in pairs:
            for ca_, ra_ in spheres(ra, A, k):
                for cb, rb_ in spheres(rb, B, k):
                    add(ca.norm_2(ca_ - cb) - ra_ - rb_, s["collision_margin"], ca.inf)
                    collision_rows += 1

    # Cost J1 or J2, the effort by the trapezoidal rule within each phase.
    f = ca.sum1(T)
    if s["cost"] == "time_and_effort":
        for p in range(P):
            effort = sum((0.5 if k in (p * N, (p + 1) * N) else 1.0) * ca.sumsqr(u[k])
                         for k in range(p * N, (p + 1) * N + 1))
            f += T[p] / N * s["effort_weight"] * effort

    # Bounds (14-15): the start fixed, at rest at both ends.
    lbx, ubx = np.empty(n), np.empty(n)
    for k in range(K + 1):
        for r, robot in enumerate(robots):
            iq = k * block + offset[r]
            vel, acc = np.array(robot["velocity"]), np.array(robot["acceleration"])
            lbx[iq:iq + nv[r]] = robot["q0"] if k == 0 else robot["lower"]
            ubx[iq:iq + nv[r]] = robot["q0"] if k == 0 else robot["upper"]
            rest = k in (0, K)
            lbx[iq + nt:iq + nt + nv[r]] = 0 if rest else -vel
            ubx[iq + nt:iq + nt + nv[r]] = 0 if rest else vel
            lbx[iq + 2 * nt:iq + 2 * nt + nv[r]] = -acc
            ubx[iq + 2 * nt:iq + 2 * nt + nv[r]] = acc
    lbx[(K + 1) * block:] = 1e-3
    ubx[(K + 1) * block:] = s["max_final_time"]

    times = np.array(result["times"])
    durations = times[N::N] - times[:-N:N]
    x_tandem = pack(result, durations, K, P, nv)
    guess = d.get("initial_guess")
    x0 = pack(guess, np.array(guess["phase_durations"]), K, P, nv) if guess else \
        linear_guess(robots, result, N, P, nv)
    return Problem(d["scenario"], {"x": x, "f": f, "g": ca.vertcat(*g)}, lbx, ubx,
                   np.array(lbg), np.array(ubg), x0, x_tandem, guess is not None, P, collision_rows,
                   ca.Function("target_error", [x], [ca.horzcat(*errors).T]), s["tolerance"],
                   result)


def pack(traj: dict, durations: np.ndarray, K: int, P: int, nv: list[int]) -> np.ndarray:
    """Trajectory (per robot: knots x joints of q, qd, qdd) and durations in the NLP's layout."""
    knots = [np.hstack([np.asarray(traj[key][r]) for r in range(len(nv))])
             for key in ("q", "qd", "qdd")]
    return np.concatenate([np.hstack(knots).reshape(-1), durations])


def linear_guess(robots: list[dict], result: dict, N: int, P: int, nv: list[int]) -> np.ndarray:
    """Without Tandem's guess: positions blended linearly between the phase ends of Tandem's
    result, at rest, each phase lasting 1.25 times its slowest joint's bang-bang time."""
    K = P * N
    ends = [np.hstack([np.asarray(result["q"][r])[p * N] for r in range(len(nv))])
            for p in range(P + 1)]
    vel = np.concatenate([r["velocity"] for r in robots])
    acc = np.concatenate([r["acceleration"] for r in robots])
    q = np.empty((K + 1, len(vel)))
    durations = np.empty(P)
    for p in range(P):
        d = np.abs(ends[p + 1] - ends[p])
        bang = np.where(d <= vel**2 / acc, 2 * np.sqrt(d / acc), d / vel + vel / acc)
        durations[p] = 1.25 * max(0.1, bang.max())
        for k in range(p * N, (p + 1) * N + 1):
            q[k] = ends[p] + (k - p * N) / N * (ends[p + 1] - ends[p])
    zeros = np.zeros_like(q)
    return np.concatenate([np.hstack([q, zeros, zeros]).reshape(-1), durations])


# ---------------------------------------------------------------------------------------------
# Solving and comparing


@dataclass
class Solve:
    seconds: float  # median Ipopt wall time
    evaluation_share: float
    iterations: int
    status: str
    t_opt: float


# Solves per side in each round (--repeat R rounds): both sides' figures are medians of their
# rounds' medians, the rounds taking turns, so that a slow spell of the machine (seconds long
# here, a Tandem round is ~1 s at most) falls on both sides alike.
SOLVES_PER_ROUND = 3


def solve(problem: Problem, mu_init: float, rounds: int,
          tandem_round: Callable[[], float] | None = None) -> tuple[Solve, list[float]]:
    """CasADi's solves, SOLVES_PER_ROUND a round; with tandem_round, a Tandem round (its median
    solve time) before each CasADi round after the first. Returns CasADi's figures and the
    Tandem rounds' times."""
    opts = {"ipopt.tol": problem.tolerance, "ipopt.mu_init": mu_init, "ipopt.max_iter": 500,
            "ipopt.hessian_approximation": "exact", "ipopt.linear_solver": "mumps",
            "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "record_time": True}
    solver = ca.nlpsol("casadi", "ipopt", problem.nlp, opts)
    medians, shares, tandem_times = [], [], []
    for r in range(rounds):
        if tandem_round is not None and r > 0:
            tandem_times.append(tandem_round())
        runs = []
        for _ in range(SOLVES_PER_ROUND):
            x = solver(x0=problem.x0, lbx=problem.lbx, ubx=problem.ubx, lbg=problem.lbg,
                       ubg=problem.ubg)["x"]
            st = solver.stats()
            evaluation = sum(v for k, v in st.items() if k.startswith("t_wall_nlp_"))
            runs.append((st["t_wall_total"], evaluation / st["t_wall_total"]))
        medians.append(statistics.median(t for t, _ in runs))
        shares.append(statistics.median(e for _, e in runs))
    t_opt = float(ca.sum1(x[-problem.phases:]))
    return (Solve(statistics.median(medians), statistics.median(shares), st["iter_count"],
                  st["return_status"], t_opt), tandem_times)


def check_kinematics(problem: Problem) -> str:
    """Every target met at Tandem's solution by this script's kinematics, or CompareError; then
    how far Tandem's solution is from feasible in this (unscreened) NLP."""
    errors = np.array(problem.target_error(problem.x_tandem))
    if errors.max() > FK_TOLERANCE:
        raise CompareError(
            f"{problem.name}: the CasADi kinematics miss Tandem's targets at Tandem's solution by "
            f"{errors[:, 0].max():.2e} m / {errors[:, 1].max():.2e} (error quaternion), more "
            f"than {FK_TOLERANCE:g}: URDF, joint order or frames differ from Tandem's")
    g = np.array(ca.Function("g", [problem.nlp["x"]], [problem.nlp["g"]])(problem.x_tandem)).ravel()
    violation = max(np.max(problem.lbg - g), np.max(g - problem.ubg),
                    np.max(problem.lbx - problem.x_tandem), np.max(problem.x_tandem - problem.ubx))
    return (f"targets met to {errors[:, 0].max():.1e} m, {errors[:, 1].max():.1e} (error "
            f"quaternion); Tandem's solution violates the full NLP by at most "
            f"{max(violation, 0.0):.1e}")


def run_tandem(binary: str, scenario: str, out: Path) -> float:
    """One Tandem round: a process solving SOLVES_PER_ROUND times from scratch, its JSON (whose
    solve_time is their median) written to out; that median."""
    out.unlink(missing_ok=True)
    # Exit status 1 is an unsolved problem, which build() reports from the JSON.
    run = subprocess.run([binary, "solve", scenario, "--json", str(out), "--repeat",
                          str(SOLVES_PER_ROUND)], capture_output=True, text=True)
    if not out.exists():
        raise CompareError(f"{scenario}: tandem wrote no JSON ({run.stderr.strip()})")
    return json.loads(out.read_text())["result"]["solve_time"]


def machine() -> str:
    cpu = platform.processor() or "?"
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name:"):
                cpu = line.split(":", 1)[1].strip()
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; "
            f"{time.strftime('%Y-%m-%d')}; casadi {ca.__version__}, one thread")


@dataclass
class Row:
    problem: Problem
    casadi: Solve
    default_mu: Solve | None
    notes: list[str] = field(default_factory=list)
    failed: bool = False

    @property
    def tandem(self) -> dict:
        return self.problem.tandem

    @property
    def difference(self) -> float:
        """t_opt(CasADi) / t_opt(Tandem) - 1."""
        return self.casadi.t_opt / self.tandem["t_opt"] - 1

    @property
    def speed_up(self) -> float:
        return self.casadi.seconds / self.tandem["solve_time"]


def compare(json_file: Path, repeat: int, default_mu: bool, max_rel_diff: float | None,
            tandem_round: Callable[[], float] | None = None) -> Row:
    """CasADi on json_file's problem; with tandem_round, Tandem's rounds taking turns with
    CasADi's (json_file's own solve_time is the first)."""
    problem = build(json_file)
    print(f"{problem.name}: {check_kinematics(problem)}", flush=True)
    casadi, tandem_times = solve(problem, 1e-3, repeat, tandem_round)
    if tandem_times:
        problem.tandem["solve_time"] = statistics.median(
            [problem.tandem["solve_time"]] + tandem_times)
    default = solve(problem, 0.1, repeat)[0] if default_mu else None
    row = Row(problem, casadi, default)
    if casadi.status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
        row.notes.append(f"CasADi: {casadi.status}")
        row.failed = True
    if not problem.guess_given:
        row.notes.append("guess missing: not like-for-like")
    if row.tandem["t_opt"] > (1 + WORSE_FLAG) * casadi.t_opt:
        row.notes.append("TANDEM WORSE")
    if max_rel_diff is not None and abs(row.difference) > max_rel_diff:
        row.notes.append(f"t_opt differs by more than {max_rel_diff:g}")
        row.failed = True
    return row


def print_table(rows: list[Row]) -> None:
    head = ("| problem | variables | constraints (collision) | Tandem ms | it | t_opt s "
            "| CasADi ms | eval % | it | t_opt s | t_opt diff | speed-up |")
    with_default = rows[0].default_mu is not None
    if with_default:
        head += " CasADi mu 0.1 ms | it | t_opt s |"
    print(head + " notes |")
    print("|" + "---|" * head.count("|"))
    for r in rows:
        line = (f"| {r.problem.name} | {r.problem.lbx.size} "
                f"| {r.problem.lbg.size} ({r.problem.collision_rows}) "
                f"| {1e3 * r.tandem['solve_time']:.0f} | {r.tandem['iterations']} "
                f"| {r.tandem['t_opt']:.6f} | {1e3 * r.casadi.seconds:.0f} "
                f"| {100 * r.casadi.evaluation_share:.0f} | {r.casadi.iterations} "
                f"| {r.casadi.t_opt:.6f} | {100 * r.difference:+.4f} % | {r.speed_up:.1f} |")
        if r.default_mu:
            line += (f" {1e3 * r.default_mu.seconds:.0f} | {r.default_mu.iterations} "
                     f"| {r.default_mu.t_opt:.6f} |")
        print(line + f" {'; '.join(r.notes)} |")
    if len(rows) < 2:
        return

    def mean(values: list[float]) -> float:
        return sum(values) / len(values)

    line = (f"| mean of {len(rows)} | | | {1e3 * mean([r.tandem['solve_time'] for r in rows]):.0f} "
            f"| {mean([r.tandem['iterations'] for r in rows]):.1f} | "
            f"| {1e3 * mean([r.casadi.seconds for r in rows]):.0f} "
            f"| {100 * mean([r.casadi.evaluation_share for r in rows]):.0f} "
            f"| {mean([r.casadi.iterations for r in rows]):.1f} | "
            f"| {100 * mean([abs(r.difference) for r in rows]):.4f} % (abs.) "
            f"| {mean([r.speed_up for r in rows]):.1f} |")
    if with_default:
        line += (f" {1e3 * mean([r.default_mu.seconds for r in rows]):.0f} "
                 f"| {mean([r.default_mu.iterations for r in rows]):.1f} | |")
    print(line + " |")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("files", nargs="+", help="JSON files, or scenario YAML files with --tandem")
    parser.add_argument("--tandem", metavar="BINARY",
                        help="run `BINARY solve` on each scenario first")
    parser.add_argument("--repeat", type=int, default=1,
                        help=f"rounds of {SOLVES_PER_ROUND} solves per side, taking turns")
    parser.add_argument("--default-mu", action="store_true",
                        help="also solve with Ipopt's default mu_init (0.1)")
    parser.add_argument("--max-rel-diff", type=float,
                        help="exit 1 when |t_opt(CasADi) / t_opt(Tandem) - 1| exceeds it")
    args = parser.parse_args()

    print(f"machine: {machine()}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.files:
            try:
                tandem_round = None
                json_file = Path(name)
                if args.tandem:
                    json_file = Path(tmp) / (Path(name).stem + ".json")
                    run_tandem(args.tandem, name, json_file)
                    again = Path(tmp) / "round.json"
                    tandem_round = partial(run_tandem, args.tandem, name, again)
                rows.append(compare(json_file, args.repeat, args.default_mu, args.max_rel_diff,
                                    tandem_round))
            except CompareError as e:
                print(f"error: {e}", file=sys.stderr)
                return 2
    print_table(rows)
    return 1 if any(r.failed for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
