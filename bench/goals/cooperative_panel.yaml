# The cooperative panel's goal sweep: 100 seeded random panel poses within 0.25 m and 30 degrees
# of the scenario's target, reachable (both holders' configurations found collision-free), each
# solved cold from where the one before left the robots, from the start, and by 8-start
# multi-start. `tandem bench goals --set bench/goals/cooperative_panel.yaml` runs it and exits 1
# when a figure below is missed; bench/README.md ("Goal sweeps") has what it measured.
scenario: ../../config/scenarios/cooperative_panel.yaml
count: 100
seed: 1
starts: 8
time_limit: 5.0     # s per cold solve, the daemon's cold_time_limit
planner: ../../config/planner/cooperative.yaml  # the daemon's settings, tolerances and cold search
figures:            # to reach (Release, one thread, OPENBLAS_NUM_THREADS=1)
  verified: 0.99         # share of goals the daemon's search verified from the last goal
  within_best: 0.90      # share of those within 1 % of the best t_opt of the 8 starts
  p95_time: 1.0          # s, cold solve (setup + Ipopt)
