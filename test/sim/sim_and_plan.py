"""tandem-sim tracking the plan that `tandem solve --publish` sends: two processes over
$TANDEM_LCM_URL (tests run them through tools/netns-run)."""
import subprocess
import time


def start(tandem_bin, sim_bin, scenario_file):
    """The running tandem-sim (2.5 s simulated; stdout piped, text), after the plan was
    published. Its clock waits for the plan, then runs as fast as it can, the plan starting at its
    time 0: the run does not depend on how fast this machine (or a sanitizer build) is."""
    sim = subprocess.Popen([sim_bin, scenario_file, "--duration", "2.5", "--speed", "0",
                            "--wait-for-plan", "--start-utime", "0"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(0.3)
    solve = subprocess.run([tandem_bin, "solve", scenario_file, "--publish", "TANDEM_TRAJECTORY",
                            "--start-utime", "0"], capture_output=True, text=True)
    assert solve.returncode == 0, solve.stdout + solve.stderr
    assert "plan published on TANDEM_TRAJECTORY" in solve.stdout, solve.stdout
    return sim
