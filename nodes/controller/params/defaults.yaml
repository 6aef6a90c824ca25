# Every parameter of multibot_controller at its default, with its description (generated from the
# node's config and its doc comments: do not edit; the node's unit tests check it, and
# MULTIBOT_WRITE_DEFAULTS=1 cargo test rewrites it). Copy it as a --params-file to
# change values; `ros2 param describe` gives the ranges.
/**/controller:
  ros__parameters:
    # `dwa`: arrival radius around the plan's end (m); 0.2.
    arrival_tolerance: 0.2
    # `dwa`: the carrot's distance ahead on the plan (m); 0.8.
    carrot_distance: 0.8
    # Torque controller family for both loops: `sfsmnn` (the paper's), `smc` or `pid`.
    controller: "sfsmnn"
    coordination:
      # Intents closer than `2 * radius + conflict_margin` conflict (m); 0.25. (`dwa`: right of
      # way between teammates)
      conflict_margin: 0.25
      # Teammates farther than this are not coordinated with (m); 2.5. (`dwa`: right of way
      # between teammates)
      coordination_radius: 2.5
      # Length of the path ahead that counts (and is published) (m); 2.0. (`dwa`: right of way
      # between teammates)
      path_ahead: 2.0
      # Headings within this angle go "the same way" (rad); 1.0 (57 degrees). (`dwa`: right of
      # way between teammates)
      same_way_angle: 1.0
      # A teammate's status older than this is ignored (s); 1.0. (`dwa`: right of way between
      # teammates)
      stale_after: 1.0
      # How much farther along its path one robot may be than the other and still count as being
      # there at the same time (m of path); 0.6. More than `path_ahead` makes the test purely
      # spatial. (`dwa`: right of way between teammates)
      timing_slack: 0.6
    costmap:
      # Beams that end within this range mark their end cell (m); 2.5 (Nav2's). (`dwa`: the
      # rolling local costmap)
      obstacle_max_range: 2.5
      # Beams clear the cells they cross up to this range (m); 3.0 (Nav2's). (`dwa`: the rolling
      # local costmap)
      raytrace_max_range: 3.0
      # Cell side (m); 0.05 (Nav2's). (`dwa`: the rolling local costmap)
      resolution: 0.05
      # Side of the square window (m); 4.0 (Nav2: 3 m; ours holds a 2 s horizon at 0.4 m/s plus
      # the robot radius on every side with room to spare). (`dwa`: the rolling local costmap)
      size: 4.0
      # Teammate discs: their radius plus this margin (m); 0.05. (`dwa`: the rolling local
      # costmap)
      teammate_margin: 0.05
    # Wheel effort limit (N m).
    effort_limit: 0.5
    # Stop (zero effort) when odometry or the pose is older than this (s of message time against
    # the node clock).
    feedback_timeout: 0.5
    follower:
      # Arrival radius around the last point (m). (`pure_pursuit`: the path follower)
      goal_tolerance: 0.1
      # Lookahead distance L_d (m). (`pure_pursuit`: the path follower)
      lookahead: 0.6
      # Cruise speed (m/s). (`pure_pursuit`: the path follower)
      max_speed: 0.4
      # Yaw-rate limit of the reference (rad/s). (`pure_pursuit`: the path follower)
      max_yaw_rate: 1.5
      # Slowest speed while following (m/s), so the robot does not stall short of the goal.
      # (`pure_pursuit`: the path follower)
      min_speed: 0.05
      # Above this bearing error the speed reference is zero (turn in place) (rad).
      # (`pure_pursuit`: the path follower)
      rotate_in_place_angle: 1.2
      # Distance before the end over which the speed ramps down (m). (`pure_pursuit`: the path
      # follower)
      slow_down_distance: 1.0
    global_planner:
      # Extra cost, per metre of step, right at the robot's radius from a wall. (The global
      # planner that turns a `goal_pose` into a plan on the map of `map_topic`)
      cost_weight: 3.0
      # How far from a goal in an obstacle the plan may end instead (m). (The global planner
      # that turns a `goal_pose` into a plan on the map of `map_topic`)
      goal_tolerance: 0.5
      # Clearance below which a wall adds to a step's cost (m). (The global planner that turns a
      # `goal_pose` into a plan on the map of `map_topic`)
      inflation_radius: 0.55
      # Spacing of the path's points (m). (The global planner that turns a `goal_pose` into a
      # plan on the map of `map_topic`)
      spacing: 0.2
    # The laser's mount ahead of `base_link` (m); 0.1 (the simulator's `N/laser`).
    laser_offset_x: 0.1
    # What follows the plan: `dwa` (the team navigation layer: local costmap, dynamic window
    # planner, safety layer, recoveries, right of way; `multibot_control::nav`) or
    # `pure_pursuit` (the follower above, which stops for nothing).
    local_planner: "dwa"
    # The global (team) map for the local costmap's static layer; empty: none.
    map_topic: ""
    # Reference acceleration limit (m/s^2).
    max_reference_accel: 1.0
    # `dynamic`: publish `wheel_effort` through the torque loops (the simulator's dynamic
    # drive); `kinematic`: publish the follower's references as `cmd_vel`.
    mode: "dynamic"
    planner:
      # Critic weights. (`dwa`: the dynamic-window planner (speed and acceleration limits,
      # critics))
      goal_weight: 2.0
      # Heading critic weight. (`dwa`: the dynamic-window planner (speed and acceleration
      # limits, critics))
      heading_weight: 0.2
      # Rollout horizon (s); 2.0 (0.8 m at cruise: well inside half the 4 m window). (`dwa`: the
      # dynamic-window planner (speed and acceleration limits, critics))
      horizon: 2.0
      # Soft band beyond the radius where the obstacle critic costs (m); 0.25. (`dwa`: the
      # dynamic-window planner (speed and acceleration limits, critics))
      inflation: 0.25
      # Acceleration limits (m/s^2, rad/s^2); 0.8 and 3.0 (the torque loops reach them). (`dwa`:
      # the dynamic-window planner (speed and acceleration limits, critics))
      max_accel: 0.8
      # Speed limits (m/s): forward 0.4 (the follower's cruise), and the slowest forward sample
      # other than 0, 0.05. (`dwa`: the dynamic-window planner (speed and acceleration limits,
      # critics))
      max_speed: 0.4
      # Yaw acceleration limit (rad/s^2). (`dwa`: the dynamic-window planner (speed and
      # acceleration limits, critics))
      max_yaw_accel: 3.0
      # Yaw-rate limit (rad/s); 1.5. (`dwa`: the dynamic-window planner (speed and acceleration
      # limits, critics))
      max_yaw_rate: 1.5
      # Hard clearance beyond the radius (m), to obstacle cell centres: arcs closer are never
      # taken; 0.06 (more than the safety layer's stop margin plus half a cell). (`dwa`: the
      # dynamic-window planner (speed and acceleration limits, critics))
      min_clearance: 0.06
      # Slowest non-zero forward sample (m/s). (`dwa`: the dynamic-window planner (speed and
      # acceleration limits, critics))
      min_speed: 0.05
      # Obstacle critic weight. (`dwa`: the dynamic-window planner (speed and acceleration
      # limits, critics))
      obstacle_weight: 0.3
      # Path-distance critic weight. (`dwa`: the dynamic-window planner (speed and acceleration
      # limits, critics))
      path_weight: 1.0
      # Beyond this angle between the heading and the way to the carrot, turn in place (rad);
      # 1.2 (the follower's). (`dwa`: the dynamic-window planner (speed and acceleration limits,
      # critics))
      rotate_in_place_angle: 1.2
      # Speed critic weight. (`dwa`: the dynamic-window planner (speed and acceleration limits,
      # critics))
      speed_weight: 0.5
      # Rollout step (s); 0.1. (`dwa`: the dynamic-window planner (speed and acceleration
      # limits, critics))
      step: 0.1
      # Samples of v and of w (>= 2 each); 7 and 15. (`dwa`: the dynamic-window planner (speed
      # and acceleration limits, critics))
      v_samples: 7
      # Samples of w. (`dwa`: the dynamic-window planner (speed and acceleration limits,
      # critics))
      w_samples: 15
      # The dynamic window: what the limits allow within this time (s); 0.4. (`dwa`: the
      # dynamic-window planner (speed and acceleration limits, critics))
      window: 0.4
    # A pose that jumps further than this between two updates (m) makes the robot hold (zero
    # effort) and the loops restart.
    pose_jump: 1.0
    # Where the pose comes from: `odom` (the odometry's own pose, odom frame), or a topic of
    # type `pose_type` (e.g. `rtls/pose`, `coop/pose`, `slam/pose`).
    pose_topic: "odom"
    # `odometry` (nav_msgs/Odometry) or `pose_with_covariance`
    # (geometry_msgs/PoseWithCovarianceStamped); ignored when `pose_topic` is `odom`.
    pose_type: "odometry"
    recovery:
      # Backing up (m, m/s); 0.25 at 0.1 (Nav2: 0.30 m at 0.15 m/s). (`dwa`: progress checking
      # and recoveries)
      backup_distance: 0.25
      # Backing-up speed (m/s). (`dwa`: progress checking and recoveries)
      backup_speed: 0.1
      # A teammate closer than this (centre to centre, m) ahead is the blocker; 0.9. (`dwa`:
      # progress checking and recoveries)
      blocker_distance: 0.9
      # Longest a single recovery runs (s); 5. (`dwa`: progress checking and recoveries)
      max_duration: 5.0
      # Path gained that counts as progress (m); 0.2. (`dwa`: progress checking and recoveries)
      progress_distance: 0.2
      # Seconds without progress that start a recovery; 4 (Nav2: 0.5 m in 10 s; our explorer
      # gives a goal up after 6 s). (`dwa`: progress checking and recoveries)
      progress_timeout: 4.0
      # Turning towards the plan (rad/s); 1.0. (`dwa`: progress checking and recoveries)
      spin_rate: 1.0
      # Waiting for a teammate to pass (s); 3. (`dwa`: progress checking and recoveries)
      wait_time: 3.0
    # A `cmd_vel` reference (teleop) is dropped after this long without a new one (s).
    reference_timeout: 0.5
    # Footprint radius (m); 0.18 (the simulator's robots).
    robot_radius: 0.18
    safety:
      # Points needed to trigger a zone (debounce); 2. (`dwa`: the safety layer on the raw laser
      # points)
      min_points: 2
      # Slowdown zone length ahead of the disc (m); 0.25. (`dwa`: the safety layer on the raw
      # laser points)
      slowdown_distance: 0.25
      # Speed factor in the slowdown zone; 0.5 (Nav2's). (`dwa`: the safety layer on the raw
      # laser points)
      slowdown_ratio: 0.5
      # Stop zone: the disc grown by this (m); 0.02 (less than the planner's hard clearance, so
      # that only what the planner did not foresee stops the robot). (`dwa`: the safety layer on
      # the raw laser points)
      stop_margin: 0.02
      # Time to impact to keep (s); 1.2 (Nav2's lower default). (`dwa`: the safety layer on the
      # raw laser points)
      time_before_collision: 1.2
    # Teammates' namespaces (e.g. `[robot2, robot3]`): their `nav/status` is read for the local
    # costmap and the right of way (`dwa` only).
    team: []
    # Use the /clock topic's time (simulated) instead of the system clock; the timers and
    # message stamps of the node follow it.
    use_sim_time: false
