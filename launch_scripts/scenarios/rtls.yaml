# Scenario rtls: overrides only (the defaults live in each node's Rust Default).
launch:
  description: simulator + a localizer per robot (RTLS beside KF), robots driven in circles, lab world
  duration: 40.0
  rtf: 4.0
  world: lab
  robots:      # circles of 0.71 m radius to the left of each start pose stay clear of the walls
    - {name: robot1, x: 1.2, y: 1.0, yaw: 0.0}
    - {name: robot2, x: 3.8, y: 3.0, yaw: 0.0}
# Node parameters (ROS 2 params-file sections, passed to every node with --params-file).
/**/localizer:
  ros__parameters:
    tf_authority: rtls   # one map -> odom authority per robot: the RTLS estimate
