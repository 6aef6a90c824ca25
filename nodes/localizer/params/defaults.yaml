# Every parameter of multibot_localizer at its default, with its description (generated from the
# node's config and its doc comments: do not edit; the node's unit tests check it, and
# MULTIBOT_WRITE_DEFAULTS=1 cargo test rewrites it). Copy it as a --params-file to
# change values; `ros2 param describe` gives the ranges.
/**/localizer:
  ros__parameters:
    # Bearing standard deviation when a message states none (deg).
    default_bearing_stddev_deg: 1.0
    # RTLS forgetting factor per row (0, 1].
    forgetting: 0.98
    # RTLS gap tolerance on |gamma|.
    gap_tolerance: 1.0e-6
    # Heading correction gain [0, 1].
    heading_gain: 0.2
    # Map heading of the odom frame's x axis (rad): the start heading.
    initial_yaw: 0.0
    # Kalman filter prior position (m) and standard deviation (m).
    kf_initial_stddev: 10.0
    # Kalman filter prior position (m) and standard deviation (m).
    kf_initial_x: 0.0
    # Kalman filter prior position (m) and standard deviation (m).
    kf_initial_y: 0.0
    # Known landmarks (parallel arrays). Empty: trust the positions carried by each bearing
    # message. Non-empty: bearings to other ids are skipped with a warning.
    landmark_ids: []
    # Known landmarks (parallel arrays). Empty: trust the positions carried by each bearing
    # message. Non-empty: bearings to other ids are skipped with a warning.
    landmark_x: []
    # Known landmarks (parallel arrays). Empty: trust the positions carried by each bearing
    # message. Non-empty: bearings to other ids are skipped with a warning.
    landmark_y: []
    # The map frame.
    map_frame: "map"
    # Standard deviation published when nothing is known (m).
    max_stddev: 1000.0
    # Bearings stamped further than this outside the odometry history are refused (s).
    max_time_offset: 0.25
    # Landmarks nearer than this are skipped (m).
    min_landmark_range: 0.2
    # Rows before an RTLS estimate counts as determined.
    min_rows: 3
    # Odometry drift per metre (m).
    odom_stddev_per_m: 0.05
    # Pose and tf publishing rate (Hz); between bearings the pose follows the odometry.
    publish_rate: 10.0
    # Warn when no bearing has been folded in for this long (s of message time).
    stale_timeout: 5.0
    # Which estimate is published as `map -> odom` on /tf: `rtls`, `kf` or `none` (another node
    # is the authority). Only one node per robot may publish it.
    tf_authority: "rtls"
    # Use the /clock topic's time (simulated) instead of the system clock; the timers and
    # message stamps of the node follow it.
    use_sim_time: false
    # RTLS zero tolerance (the paper: 0).
    zero_tolerance: 0.0
