"""`tandem solve --json`: the file parses, holds every number that defines the problem, and its
result is consistent with itself (knot times, trajectory sizes, rest at both ends, start = q0), and
the initial guess and grasps are there for another solver to start from the same point.
--unverified: the plan is expected to fail verification (exit status 1, "not verified:"), the JSON
written all the same.
Usage: check_solve_json.py TANDEM SCENARIO OUT.json [--unverified]"""
import json
import subprocess
import sys

tandem, scenario, out = sys.argv[1:4]
unverified = sys.argv[4:] == ["--unverified"]
run = subprocess.run([tandem, "solve", scenario, "--json", out], capture_output=True, text=True)
assert run.returncode == (1 if unverified else 0), (run.returncode, run.stdout, run.stderr)
assert ("\nnot verified: verification: " in run.stdout) == unverified, run.stdout
d = json.load(open(out))
for key in ("scenario", "gravity", "settings", "robots", "grasps", "initial_guess", "result"):
    assert key in d, f"missing {key}"
r = d["result"]
assert r["status"] == ("not verified" if unverified else "solved"), r
# The guess is on the grid of the settings; the result on it too unless it was refined.
n0 = d["settings"]["intervals"]
n = len(r["times"]) - 1
assert (n == n0) == (r["refinements"] == 0) and n >= n0, (n, n0, r["refinements"])
assert abs(r["times"][-1] - r["t_opt"]) < 1e-12
for i, robot in enumerate(d["robots"]):
    nv = len(robot["joints"])
    for key in ("lower", "upper", "velocity", "acceleration", "effort", "q0"):
        assert len(robot[key]) == nv, key
    q, qd, u = r["q"][i], r["qd"][i], r["u"][i]
    assert len(q) == n + 1 and all(len(row) == nv for row in q)
    assert len(u) == n + 1 and all(len(row) == nv for row in u)
    assert all(j in robot["joints"] for j in robot["platform_joints"])
    if d["settings"]["model"] == "int":  # the controls are the accelerations
        assert u == r["qdd"][i]
    assert max(abs(a - b) for a, b in zip(q[0], robot["q0"])) < 1e-12
    assert max(abs(v) for v in qd[0] + qd[-1]) < 1e-12
    assert robot["self_groups"] and robot["self_pairs"]
    guess = d["initial_guess"]["q"][i]
    assert len(guess) == n0 + 1 and max(abs(a - b) for a, b in zip(guess[0], robot["q0"])) < 1e-12
# A robot without targets of its own follows a grasp's first holder.
held = {(h["robot"]) for g in d["grasps"] for h in g["holders"][1:]}
assert all(robot["targets"] or i in held for i, robot in enumerate(d["robots"]))
for g in d["grasps"]:
    assert len(g["relative"]) == len(g["holders"]) - 1
    assert r["verification"]["max_grasp_position_error"] < 1e-3
# Collision constraints hold at the knots; between them spheres may cut a corner of an active
# pair (robot_a_point_to_point_fd: 2.3e-5 m, measured).
assert r["verification"]["min_collision_distance"] > -1e-4
# Obstacle rows hold at the knots; between them a sphere may cut a corner of the margin.
if "obstacles" in d:
    assert d["obstacles"]["occupied_voxels"] > 0
    assert r["verification"]["min_obstacle_clearance"] > d["settings"]["obstacle_margin"] - 1e-3
print("1 passed, 0 failed")
