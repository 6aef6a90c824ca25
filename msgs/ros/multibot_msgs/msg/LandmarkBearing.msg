# One bearing measurement to a known landmark, seen from a robot's camera.
string id                              # landmark name (unique in the world)
geometry_msgs/Point map_position       # the landmark's known position in the map frame (m), from the landmark database
float64 bearing                        # angle of the landmark in the robot's base frame (rad, counter-clockwise, in (-pi, pi])
uint8 NOISE_GAUSSIAN = 0
uint8 NOISE_UNIFORM = 1
uint8 noise_model                      # which distribution bearing_error describes
float64 bearing_error                  # Gaussian: standard deviation (rad); uniform: half-width k (rad)
