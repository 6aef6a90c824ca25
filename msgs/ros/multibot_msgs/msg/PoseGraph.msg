# The SLAM pose graph for planners (topic: slam/pose_graph): every node's optimised pose with
# its marginal covariance, and the edges. Published after new nodes or loop closures, at most
# at the SLAM node's graph_rate.
std_msgs/Header header                          # frame_id: map; stamp: the newest node's scan
geometry_msgs/PoseWithCovariance[] nodes        # map_from_base of each node; covariance: x, y, yaw marginal (6x6 layout)
float64[] node_stamps                           # s, when each node's scan was taken
uint32[] edge_from                              # node indices
uint32[] edge_to
uint8 EDGE_ODOMETRY = 0                         # consecutive nodes (wheel and laser odometry)
uint8 EDGE_LOOP_CLOSURE = 1                     # a verified loop closure
uint8[] edge_kind
float64[] edge_weight                           # robust-kernel weight after the last optimisation (1 = fully trusted)
