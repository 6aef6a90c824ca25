# Scenario coop_localization: overrides only.
launch:
  description: robot1 (high-level, localizer) observes robot2 and robot3 (low-level, poor odometry, circles); coop PF localizes them
  duration: 60.0
  rtf: 4.0
  world: lab
  robots:
    - {name: robot1, x: 2.5, y: 2.5, yaw: 0.0, high_level: true}
    - {name: robot2, x: 1.2, y: 1.0, yaw: 0.0}
    - {name: robot3, x: 3.8, y: 3.0, yaw: 0.0}
/sim:
  ros__parameters:
    # Deliberately poor odometry, so that cooperation has something to correct.
    odom_translation_stddev_per_m: 0.2
    odom_rotation_stddev_per_45deg: 8.0
/**/localizer:
  ros__parameters:
    tf_authority: rtls    # the high-level robots' map -> odom
/coop_pf:
  ros__parameters:
    algorithm: pdpso
    tf_authority: true    # the low-level robots' map -> odom
