# What a robot's local navigation is doing, and where it goes next (topic: nav/status,
# published by multibot_controller at every planning step, about 20 Hz of message time).
# Teammates read it to coordinate: right of way at conflicts, making way for one that is
# blocked; the launcher's report counts its recoveries, yields and distance.
std_msgs/Header header             # stamp: time of the control step; frame_id: the pose's frame
string robot                        # the robot's namespace name, e.g. robot1
uint8 STATE_IDLE = 0                # no plan
uint8 STATE_FOLLOWING = 1           # following its plan
uint8 STATE_YIELDING = 2            # waiting for `other` to pass
uint8 STATE_MAKING_WAY = 3          # moving out of `other`'s way
uint8 STATE_RECOVERING = 4          # a recovery (back up, spin, wait; see message)
uint8 STATE_BLOCKED = 5             # no admissible motion; `other` is the teammate in the way, if any
uint8 STATE_ARRIVED = 6             # at the plan's end
uint8 state
string other                        # the teammate the state refers to, else ""
string message                      # human-readable: the last event (recovery, yielding)
geometry_msgs/Pose pose             # the pose navigation runs on (frame_id)
float64 radius                      # m, the robot's footprint radius
float64 speed                       # m/s, the forward speed commanded (negative: backing up)
float64 yaw_rate                    # rad/s, commanded
float64 priority                    # right of way: higher goes first; s spent yielding so far
geometry_msgs/Point[] path_ahead    # m, the next metres of its global plan from its projection
geometry_msgs/Point[] trajectory    # m, the local arc it chose (planner horizon)
uint32 recoveries                   # recoveries started so far
uint32 yields                       # times it started yielding so far
uint32 safety_stops                 # times the safety layer stopped it so far
float64 distance                    # m driven so far
float64 stalled                     # s without progress in the current episode (yielding excluded)
float64 longest_stall               # s, the longest so far
