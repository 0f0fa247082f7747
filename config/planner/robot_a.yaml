# The planner daemon for robot A alone (tandem-planner config/planner/robot_a.yaml).
robots: [../robots/robot_a.yaml]
replan:
  period: 0.05
  deadline_fraction: 0.8
ocp:
  intervals: 40
  limit_scale: 0.95
