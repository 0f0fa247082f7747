# Robot A's goal sweep: 200 seeded random reachable goals, each solved cold from where the one
# before left the robot (as the daemon would), from its start, and by 8-start multi-start.
# `tandem bench goals --set bench/goals/robot_a.yaml` runs it and exits 1 when a figure below is
# missed; bench/README.md ("Goal sweeps") has what it measured.
scenario: ../../config/scenarios/robot_a_point_to_point.yaml
count: 200
seed: 1
starts: 8
time_limit: 5.0     # s per cold solve, the daemon's cold_time_limit
planner: ../../config/planner/robot_a.yaml  # the daemon's settings, tolerances and cold search
figures:            # to reach (Release, one thread, OPENBLAS_NUM_THREADS=1)
  verified: 1.0          # share of goals the daemon's search verified from the last goal
  within_best: 0.95      # share of those within 1 % of the best t_opt of the 8 starts
  p95_over_median: 3.0   # cold solve time (setup + Ipopt)
