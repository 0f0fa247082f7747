# The planner daemon for robots A and B (tandem-planner config/planner/cooperative.yaml).
# lcm.url is left to $TANDEM_LCM_URL (tools/netns-run sets it) or --url.
robots: [../robots/robot_a.yaml, ../robots/robot_b.yaml]
replan:
  period: 0.05             # s of robot time between re-solves
  deadline_fraction: 0.8   # of the period, wall time, per re-solve
  cold_time_limit: 5.0     # s, the solve of a new goal
  min_horizon: 0.25        # s: the last 0.25 s of a phase run out without re-solving
ocp:
  intervals: 40
  cost: time_and_effort
  effort_weight: 1.0e-8
  limit_scale: 0.95        # plan within 95 % of the velocity and acceleration limits
