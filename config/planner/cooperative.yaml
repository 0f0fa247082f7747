# The planner daemon for robots A and B (tandem-planner config/planner/cooperative.yaml).
# lcm.url is left to $TANDEM_LCM_URL (tools/netns-run sets it) or --url.
robots: [../robots/robot_a.yaml, ../robots/robot_b.yaml]
replan:
  period: 0.05             # s of robot time between re-solves
  deadline_fraction: 0.8   # of the period, wall time, per re-solve
  cold_time_limit: 5.0     # s, the solve of a new goal
  min_horizon: 0.25        # s: the last 0.25 s of a phase run out without re-solving
  position_band: 0.002     # rad or m: tracking errors within it are the controller's
  velocity_band: 0.02      # rad/s or m/s
  obstacle_tolerance: 0.002  # m below ocp.obstacle_margin a published plan may come (corners)
  map_replan_budget: 2.0   # a new map's replan may take 2x the last cold solve's time
ocp:
  intervals: 40
  cost: time_and_effort
  effort_weight: 1.0e-8
  limit_scale: 0.95        # plan within 95 % of the velocity and acceleration limits
maps:                      # octomap_t on TANDEM_OCTOMAP (lcm.channels.octomap)
  floor: 0.0               # m: voxels whose top is at or below it are the floor
  self_filter: 0.05        # m: voxels this near the robots (at their newest states) are theirs
  max_voxels: 1048576      # larger maps are refused (the map in force stays)
limits:                    # what one message may ask, checked before any work (the defaults)
  max_message_bytes: 4194304
  max_string_bytes: 256    # ids, names, frames
  max_waypoints: 32        # per robot of a goal
  max_poses: 8             # per waypoint
  max_grasps: 4
  max_holders: 8           # per grasp
# auth: {key_file: planner.key, window: 30}  # goals only signed with the key (tandem-goal --key)
