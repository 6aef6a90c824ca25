# Ground-truth pose, velocity and acceleration of an entity in header.frame_id (empty: world).
std_msgs/Header header
geometry_msgs/Pose pose
geometry_msgs/Twist twist
geometry_msgs/Accel acceleration
