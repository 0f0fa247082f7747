# The panel in the room (config/maps/room.bt): 100 seeded random panel poses as for
# cooperative_panel.yaml, reachable with every sphere 3 cm from the occupied voxels. Figures as
# the panel's (the issue sets none of its own). bench/README.md ("Goal sweeps") has what it
# measured.
scenario: ../../config/scenarios/cooperative_panel_room.yaml
count: 100
seed: 1
starts: 8
time_limit: 5.0
planner: ../../config/planner/cooperative.yaml  # the daemon's settings, tolerances and cold search
figures:
  verified: 0.99
  within_best: 0.90
  p95_time: 1.0
