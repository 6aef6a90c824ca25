# Scenario explore (the default): overrides only (the defaults live in each node's Rust Default).
launch:
  description: three robots explore the office (sim, localizer, SLAM, SFSMNN controller, explorer each; coop PF)
  duration: 120.0
  rtf: 2.0                 # faster than real time; progress lines show what the machine achieves
  world: office
  robots:                  # the office's first three spawn poses (corridor, facing +x), wheel-torque drive
    - {name: robot1, x: 1.5, y: 8.0, yaw: 0.0, drive: dynamic, high_level: true}
    - {name: robot2, x: 3.0, y: 8.0, yaw: 0.0, drive: dynamic}
    - {name: robot3, x: 4.5, y: 8.0, yaw: 0.0, drive: dynamic}
  respawn: true            # a node that dies is started again (SLAM resumes from maps/ROBOT.slam)
  record:
    exclude: ["*/particles"]             # the particle clouds (heavy, and rebuilt by a replay)
    subsample: {"/clock": 10}            # /clock at 10 Hz; scans at their rate: a replay rebuilds the maps
# Node parameters (ROS 2 params-file sections, passed to every node with --params-file).
# Exactly one map -> odom authority per robot: SLAM (its tf_authority default, true).
/sim:
  ros__parameters:
    # Pacing: the rtf above is a ceiling. While a robot's navigation (nav/status) is more than
    # 0.25 s of simulated time behind, the simulator waits for it, so a machine too slow for
    # the factor runs the scenario slower instead of robots driving on stale sensing.
    max_lag: 0.25
/**/localizer:
  ros__parameters:
    tf_authority: none
/coop_pf:
  ros__parameters:
    tf_authority: false
/**/controller:
  ros__parameters:
    controller: sfsmnn
    pose_topic: slam/pose                # follow the explorer's map-frame plan on SLAM's pose
    pose_type: pose_with_covariance
/**/explorer:
  ros__parameters:
    utility: shannon_renyi
