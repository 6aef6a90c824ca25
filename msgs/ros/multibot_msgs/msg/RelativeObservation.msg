# Range and bearing from an observing (high-level) robot to another robot.
string observer                        # observer robot name, e.g. robot1
string target                          # observed robot name (identity is known)
float64 range                          # m, from the observer's base_link origin to the target's
float64 bearing                        # rad in the observer's base frame, counter-clockwise
float64 range_stddev                   # m
float64 bearing_stddev                 # rad
