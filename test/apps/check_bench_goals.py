"""`tandem bench goals`, the short version: a few seeded goals (GOALS) are all verified and the
report and CSV say so; with a time limit no solve can meet, every goal fails out of time, each is
dumped as a scenario, and each dump, solved alone by `tandem solve`, is verified (the dumps are
reproducers of the problems the sweep solved).
A regression set's figures are judged, and bad input is named.
Usage: check_bench_goals.py TANDEM SCENARIO OUT_DIR GOALS REGRESSION_SET"""
import csv
import pathlib
import re
import shutil
import subprocess
import sys

tandem, scenario, out = sys.argv[1], sys.argv[2], pathlib.Path(sys.argv[3])
n, regression_set = int(sys.argv[4]), pathlib.Path(sys.argv[5])
shutil.rmtree(out, ignore_errors=True)
out.mkdir(parents=True)


def sweep(*args):
    run = subprocess.run([tandem, "bench", "goals", scenario, *args], capture_output=True, text=True)
    assert run.returncode == 0, (run.returncode, run.stdout, run.stderr)
    return run.stdout


text = sweep("--count", str(n), "--seed", "1", "--starts", "2", "--time-limit", "0",
             "--csv", str(out / "goals.csv"))
assert re.search(rf"^sampler: {n} goals, \d+ draws rejected", text, re.M), text
assert re.search(rf"^from the last goal +{n}/{n} ", text, re.M), text
assert re.search(rf"^from the start +{n}/{n} ", text, re.M), text
assert re.search(rf"^multi-start, K = 2 +{n}/{n} ", text, re.M), text
assert re.search(rf"^t_opt within 1 % of the best of 2 starts: \d/{n} goals$", text, re.M), text
rows = list(csv.DictReader(open(out / "goals.csv")))
assert [r["start"] for r in rows] == ["chain", "home", "multistart"] * n, rows
for r in rows:
    assert r["verified"] == "1" and float(r["t_opt"]) > 0, r
    if r["start"] == "chain":  # the best of the starts, the chain's own guess among them
        assert float(r["ratio_to_best"]) >= 1.0 - 1e-6, r

text = sweep("--count", "2", "--seed", "1", "--starts", "0", "--time-limit", "1e-6",
             "--dump", str(out / "dump"))
assert re.search(r"^failures, from the last goal: out of time: 2$", text, re.M), text
dumps = sorted(p.name for p in (out / "dump").iterdir())
assert dumps == ["goal_000_chain.yaml", "goal_000_home.yaml", "goal_001_chain.yaml",
                 "goal_001_home.yaml"], dumps
for d in dumps:
    run = subprocess.run([tandem, "solve", str(out / "dump" / d)], capture_output=True, text=True)
    assert run.returncode == 0 and run.stdout.rstrip().endswith("verified"), (d, run.stdout)
# A regression set (bench/goals/) with its counts overridden: its figures are judged.
run = subprocess.run([tandem, "bench", "goals", "--set", str(regression_set), "--count", "1",
                      "--starts", "1", "--time-limit", "0"], capture_output=True, text=True)
assert run.returncode in (0, 1), (run.returncode, run.stdout, run.stderr)
assert re.search(r"^figure: verified from the last goal 1\.000, to reach >= [0-9.]+: reached$",
                 run.stdout, re.M), run.stdout
# Bad input is named.
run = subprocess.run([tandem, "bench", "goals", scenario, "--count", "x"], capture_output=True,
                     text=True)
assert run.returncode == 2 and "--count needs a whole number of at least 1, not 'x'" in run.stderr
bad = out / "bad_set.yaml"
bad.write_text(f"scenario: {scenario}\ncount: 2\nseed: 1\ncuont: 3\n")
run = subprocess.run([tandem, "bench", "goals", "--set", str(bad)], capture_output=True, text=True)
assert run.returncode == 2 and "cuont" in run.stderr and str(bad) in run.stderr, run.stderr
print("1 passed, 0 failed")
