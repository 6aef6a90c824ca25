# Every parameter of multibot_sim at its default, with its description (generated from the
# node's config and its doc comments: do not edit; the node's unit tests check it, and
# MULTIBOT_WRITE_DEFAULTS=1 cargo test rewrites it). Copy it as a --params-file to
# change values; `ros2 param describe` gives the ranges.
/**/sim:
  ros__parameters:
    # Landmark camera: optical axis in the base frame (deg); 0 = forward, 90 = left.
    bearing_axis_deg: 0.0
    # Landmark camera: angle error (deg); 2.
    bearing_error_deg: 2.0
    # Landmark camera: field of view (deg); 360 = omnidirectional.
    bearing_fov_deg: 360.0
    # Landmark camera: `uniform` (+- bearing_error_deg) or `gaussian` (stddev
    # bearing_error_deg).
    bearing_noise: "uniform"
    # Landmark camera: range (m); 10.
    bearing_range: 10.0
    # Landmark camera: standard deviation of the error in the reported time (s); 0.
    bearing_timing_jitter: 0.0
    # `cmd_vel` is geometry_msgs/TwistStamped (true, the contract) or plain Twist.
    cmd_vel_stamped: true
    # Command watchdog (s of sim time): a robot whose `cmd_vel` / `wheel_effort` stopped coming
    # for this long is stopped (zero velocity or torque), as a base driver's watchdog does when
    # its controller dies. 0 (the default) = off: the last command holds until the next, as
    # before.
    command_timeout: 0.0
    # Run the adversarial game arena: `/game/state`, targets on `/attacker/goal` and
    # `/defender/goal` (geometry_msgs/PoseStamped, map frame). The goal circle is at the world's
    # centre.
    game: false
    # Game trial time limit (s); 10 s in the paper.
    game_trial_duration: 10.0
    # Whether each robot is high-level (measures the others' range and bearing); empty: none.
    high_level: []
    # Landmark bearing rate (Hz).
    landmark_rate: 10.0
    # Laser: beams; 1080.
    laser_beams: 1080
    # Laser: field of view (deg); 270.
    laser_fov_deg: 270.0
    # Laser: Gaussian range noise (m); 0.01.
    laser_noise_stddev: 0.01
    # Laser: range (m); 10.
    laser_range: 10.0
    # Laser scan rate (Hz).
    laser_rate: 10.0
    # Lock-step (real_time_factor 0): longest wait for acknowledgements per step (s); a
    # subscriber that stays silent longer (stopped, or stuck) is warned about and the simulation
    # goes on. 1 s.
    lockstep_timeout: 1.0
    # Pacing (s of simulated time; 0, the default, = off): while a robot's navigation status
    # (`<robot>/nav/status`, stamped with the odometry time it acted on) is more than this far
    # behind, the simulator holds its next step (at most 0.5 s of wall-clock time per hold; a
    # robot that stays silent longer is ignored until its status moves). The real-time factor
    # becomes a ceiling: a machine too slow for it slows the simulation instead of letting the
    # robots drive on commands computed from stale sensing.
    max_lag: 0.0
    # Most physics steps one `/sim/step` request may ask for; more is refused with the reason
    # (the node steps them all before it answers or does anything else, so one request for 4e9
    # steps would hold it for hours). 6000 (a minute at the default step).
    max_steps_per_request: 6000
    # Odometry, ground truth, joint states and tf rate (Hz).
    odom_rate: 50.0
    # Odometry: heading error standard deviation after 45 degrees turned (deg); the spec's 1.
    odom_rotation_stddev_per_45deg: 1.0
    # Odometry: x/y error standard deviation after 1 m (m); the spec's 0.05.
    odom_translation_stddev_per_m: 0.05
    # Start paused (advance with the `/sim/step` service).
    paused: false
    # Per-run randomisation of the dynamic model's parameters (fraction, 0 = none).
    randomize_wheels: 0.0
    # Simulated seconds per wall-clock second; 0 = as fast as possible, lock-stepped: after each
    # step that published, the simulator waits until every matched *reliable* subscription has
    # acknowledged it (best-effort subscriptions opt out).
    real_time_factor: 1.0
    # Relative sensor: bearing noise standard deviation (deg); 2.
    relative_bearing_stddev_deg: 2.0
    # Relative sensor (high-level robots): range (m); 5.
    relative_range: 5.0
    # Relative sensor: range noise standard deviation (m); 0.05.
    relative_range_stddev: 0.05
    # Relative observation rate (Hz).
    relative_rate: 10.0
    # `kinematic` (cmd_vel) or `dynamic` (wheel_effort) per robot; empty: all kinematic.
    robot_drive: []
    # Start x of each robot (m); empty: the world's spawn poses.
    robot_x: []
    # Start y of each robot (m).
    robot_y: []
    # Start yaw of each robot (rad).
    robot_yaw: []
    # Robot names (namespaces).
    robots: ["robot1"]
    # Seed of every random draw (noise, randomised parameters).
    seed: 1
    # Physics step (s); 0.01.
    step: 0.01
    # Threads for per-robot sensor work (the laser fans, cast in parallel); 0 = all cores.
    # Default 1: the node shares the machine with the rest of the stack, and over DDS the
    # casting is not what sets its pace (8 robots at real_time_factor 0 on the 2-core VM: 69x
    # real time on 1 thread, 66x on both cores). Results do not depend on it.
    threads: 1
    # Use the /clock topic's time (simulated) instead of the system clock; the timers and
    # message stamps of the node follow it.
    use_sim_time: false
    # Embedded world: office, cave, lab or arena.
    world: "office"
    # A map_server YAML file; when set it replaces `world`.
    world_file: ""
