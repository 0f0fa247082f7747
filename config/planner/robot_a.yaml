# The planner daemon for robot A alone (tandem-planner config/planner/robot_a.yaml).
robots: [../robots/robot_a.yaml]
replan:
  period: 0.05
  deadline_fraction: 0.8
  position_band: 0.002    # rad or m: tracking errors within it are the controller's
  velocity_band: 0.02     # rad/s or m/s
  cold_starts: 24         # guesses: robot A's take hundredths of a second each
  cold_search_time: 1.0   # s; a guess still running then is cut
ocp:
  intervals: 40
  limit_scale: 0.95
