# Every parameter of multibot_coop_pf at its default, with its description (generated from the
# node's config and its doc comments: do not edit; the node's unit tests check it, and
# MULTIBOT_WRITE_DEFAULTS=1 cargo test rewrites it). Copy it as a --params-file to
# change values; `ros2 param describe` gives the ranges.
/**/coop_pf:
  ros__parameters:
    # `pdpso` (the paper's PDPSO-PF), `pso` (PSO-PF) or `pf` (plain particle filter).
    algorithm: "pdpso"
    # High-level robots: their pose estimates and relative observations are fused.
    high_level: ["robot1"]
    # The high-level robots' pose topic (relative to each robot's namespace,
    # geometry_msgs/PoseWithCovarianceStamped, map frame).
    high_level_pose_topic: "rtls/pose"
    # Prior standard deviations (m, rad).
    initial_stddev_xy: 0.3
    # Prior standard deviations (m, rad).
    initial_stddev_yaw: 0.2
    # Optional priors of the low-level robots (parallel to `low_level`; empty: none, the filter
    # starts from the first observation's ring).
    initial_x: []
    # Optional priors of the low-level robots (parallel to `low_level`; empty: none, the filter
    # starts from the first observation's ring).
    initial_y: []
    # Optional priors of the low-level robots (parallel to `low_level`; empty: none, the filter
    # starts from the first observation's ring).
    initial_yaw: []
    # Low-level robots (odometry only): each gets a filter, `coop/pose` and `coop/particles`.
    # Changing the list at run time adds and removes robots.
    low_level: ["robot2"]
    # The map frame.
    map_frame: "map"
    # Oldest usable high-level pose relative to an observation (s).
    max_pose_age: 1.0
    # Particles per low-level robot.
    particles: 100
    # Particle clouds are published at most this often (Hz, message time).
    particles_rate: 5.0
    # Seed of the filters' random draws.
    seed: 1
    # Messages of all topics are applied in stamp order, each once it is this much older than
    # the newest stamp seen (s of message time): DDS delivers topics in any order, and an
    # observation must not be applied after newer odometry. The estimates lag by this much (they
    # carry their own stamps).
    sequencer_delay: 0.3
    # Publish `map -> <robot>/odom` for the low-level robots.
    tf_authority: true
    # Use the /clock topic's time (simulated) instead of the system clock; the timers and
    # message stamps of the node follow it.
    use_sim_time: false
