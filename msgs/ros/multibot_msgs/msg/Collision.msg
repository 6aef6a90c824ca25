# A robot was stopped by the simulator instead of moving into a wall or another robot
# (topic: /sim/collisions). Sent when a contact starts, then once per second of sim time
# while the robot keeps pushing into the obstacle.
std_msgs/Header header          # stamp: sim time of the step; frame_id: map
string robot                    # the stopped robot (its namespace name, e.g. robot1)
uint8 OBSTACLE_WALL = 0         # an occupied or unknown cell, or the edge of the world
uint8 OBSTACLE_ROBOT = 1        # another robot's footprint
uint8 obstacle
string other_robot              # the other robot when obstacle == OBSTACLE_ROBOT, else ""
geometry_msgs/Point position    # m, map frame: where the stopped robot stands
float64 duration                # s of sim time since this contact started (0 at onset)
