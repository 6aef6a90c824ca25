# All robot-to-robot observations of one observer at one time (topic: relative).
std_msgs/Header header                 # frame_id: the observer's base_link
RelativeObservation[] observations
