# Scenario tracking: overrides only.
launch:
  description: a dynamic robot (randomised wheels) follows an L-shaped path with SFSMNN in the lab
  duration: 60.0
  rtf: 3.0
  world: lab
  robots:
    - {name: robot1, x: 1.0, y: 1.0, yaw: 0.0, drive: dynamic}
/sim:
  ros__parameters:
    randomize_wheels: 0.2     # the controller must cope with an unknown plant
/**/controller:
  ros__parameters:
    controller: sfsmnn
    pose_topic: ground_truth  # judge control alone
    local_planner: pure_pursuit   # the paper's path tracking: follow the path itself
