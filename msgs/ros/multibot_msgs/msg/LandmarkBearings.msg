# All landmark bearings of one camera frame (topic: landmarks).
std_msgs/Header header                 # stamp: when the frame was taken; frame_id: robotN/base_link
LandmarkBearing[] bearings
