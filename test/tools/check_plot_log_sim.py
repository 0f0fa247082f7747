"""tools/plot-log on a log of a real run (run it through tools/netns-run, which sets
TANDEM_LCM_URL): lcm-logger records while tandem-sim tracks the plan that `tandem solve --publish`
sends, over UDP multicast in the private namespace; plot-log draws the log, and its figures are
real PNGs, its final TCP position is Pinocchio's at the newest state in the log, and that is the
scenario's target.

Usage: check_plot_log_sim.py TANDEM TANDEM_SIM (generated types on PYTHONPATH)
"""
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import lcm
import numpy as np
import yaml

from plot_checks import ROOT, check_final_tcp, check_png, plot_log

sys.path.insert(0, os.path.join(ROOT, "test", "sim"))
import sim_and_plan  # noqa: E402

tandem_bin, sim_bin = sys.argv[1:3]
url = os.environ["TANDEM_LCM_URL"]
assert url.startswith("udpm://"), url
scenario_file = os.path.join(ROOT, "config", "scenarios", "robot_a_point_to_point.yaml")
logger_bin = shutil.which("lcm-logger") or os.path.join(lcm.LCM_BIN_DIR, "lcm-logger")

with tempfile.TemporaryDirectory() as tmp:
    log_file = os.path.join(tmp, "run.lcm")
    logger = subprocess.Popen([logger_bin, f"--lcm-url={url}", "--flush-interval=10", log_file],
                              stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    sim = sim_and_plan.start(tandem_bin, sim_bin, scenario_file)
    out = sim.communicate(timeout=120)[0]
    assert sim.returncode == 0 and "1 plans received" in out, out
    time.sleep(0.3)  # what is still on its way to the logger
    logger.send_signal(signal.SIGINT)
    assert logger.wait(timeout=10) == 0, "lcm-logger failed"

    plots = os.path.join(tmp, "plots")
    result = plot_log(log_file, "--out", plots)
    assert result.returncode == 0, result.stdout + result.stderr
    print(result.stdout, end="")
    assert "trajectory_t 1" in result.stdout, result.stdout
    # Every LCM udpm instance publishes one message of its own at start: nothing else undecodable.
    undecodable = re.search(r"(\d+) undecodable( \((\d+) on LCM_SELF_TEST\))?", result.stdout)
    assert undecodable and undecodable[1] == (undecodable[3] or "0"), result.stdout
    assert "plans drawn: 1 of 1" in result.stdout, result.stdout
    assert not os.path.exists(os.path.join(plots, "planner_timing.png"))  # no planner_status_t
    for png in ("tcp_paths.png", "joints_robot_a.png"):
        check_png(os.path.join(plots, png))
    final = check_final_tcp(result.stdout, log_file, "robot_a", "tool0_a")
    with open(scenario_file, encoding="utf-8") as f:
        target = yaml.safe_load(f)["robots"][0]["waypoints"][0][0]["position"]
    assert np.linalg.norm(final - target) < 2e-3, f"final TCP {final}, target {target}"
print("plot-log on a recorded run: 1 passed, 0 failed")
