# Every parameter of multibot_slam at its default, with its description (generated from the
# node's config and its doc comments: do not edit; the node's unit tests check it, and
# MULTIBOT_WRITE_DEFAULTS=1 cargo test rewrites it). Copy it as a --params-file to
# change values; `ros2 param describe` gives the ranges.
/**/slam:
  ros__parameters:
    # Autosave period of `state_file` (s of message time); 0: only at shutdown and on request.
    # 5.
    autosave_period: 5.0
    # `slam/pose_graph` (poses with marginals) at most this often (s, message time).
    graph_interval: 2.0
    # Map pose of the robot at the first scan (m, m, rad), as slam_toolbox's `map_start_pose`: 0
    # puts the map frame at the start pose; the start pose in the world's frame makes the map
    # line up with the world's.
    initial_x: 0.0
    # Map pose of the robot at the first scan (m, m, rad), as slam_toolbox's `map_start_pose`: 0
    # puts the map frame at the start pose; the start pose in the world's frame makes the map
    # line up with the world's.
    initial_y: 0.0
    # Map pose of the robot at the first scan (m, m, rad), as slam_toolbox's `map_start_pose`: 0
    # puts the map frame at the start pose; the start pose in the world's frame makes the map
    # line up with the world's.
    initial_yaw: 0.0
    # Laser mount in the base frame (m, m, rad); the simulator's default mount is x = 0.1.
    laser_x: 0.1
    # Laser mount in the base frame (m, m, rad); the simulator's default mount is x = 0.1.
    laser_y: 0.0
    # Laser mount in the base frame (m, m, rad); the simulator's default mount is x = 0.1.
    laser_yaw: 0.0
    # Directory `save_map` requests write in: a request names a file relative to it (no absolute
    # path, no `..`, at most 200 bytes; `multibot_files::name_inside`). Empty: the directory of
    # `map_file` if that is set, else the working directory.
    map_dir: ""
    # Map file (path without extension) written at shutdown and by `save_map` with an empty
    # path; empty: no save at shutdown.
    map_file: ""
    # The map frame.
    map_frame: "map"
    # `map` is re-rendered from the optimised poses at most this often (s, message time).
    map_interval: 2.0
    # Occupancy grid cell size (m).
    map_resolution: 0.05
    # Odometry steps larger than this between two messages are jumps: reported, not applied (m).
    max_odometry_jump: 0.5
    # A new pose node every this many metres or radians of motion.
    node_angle: 0.3
    # A new pose node every this many metres or radians of motion.
    node_distance: 0.3
    # Heading error standard deviation after 45 degrees turned (deg), as
    # `odom_translation_stddev_per_m`; the simulator's `odom_rotation_stddev_per_45deg`. 1.
    odom_rotation_stddev_per_45deg: 1.0
    # The wheel odometry's noise as the SLAM models it: x/y error standard deviation after 1 m
    # (m). Set it to the robot's (the simulator's `odom_translation_stddev_per_m`): a model more
    # confident than the odometry pulls laser matches towards the wheels and refuses true loop
    # closures as inconsistent. 0.05, the spec's.
    odom_translation_stddev_per_m: 0.05
    # Scans that may wait for the odometry of their stamp (`multibot_slam::OdometryGate`);
    # beyond this many the oldest is used with the newest odometry. 0: no waiting.
    odom_wait_scans: 3
    # At start-up, go on from `state_file` when it exists, so that a restarted node keeps its
    # map (a damaged file is set aside as `<state_file>.damaged` and the node starts a new map).
    # false.
    resume: false
    # State file (the pose graph with every key scan, `multibot_slam::Slam::save_state`):
    # written atomically every `autosave_period`, at shutdown and by `slam/save_state`; empty:
    # no state kept.
    state_file: ""
    # Publish `map -> <odom frame>` on /tf (only one node per robot may).
    tf_authority: true
    # Use the /clock topic's time (simulated) instead of the system clock; the timers and
    # message stamps of the node follow it.
    use_sim_time: false
