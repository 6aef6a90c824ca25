# One candidate exploration goal with its utility terms.
geometry_msgs/Point goal               # m, map frame
uint32 frontier_cells                  # size of the frontier region
float64 path_length                    # m along the action plan (inf if unreachable)
float64 information_gain               # expected entropy reduction of the map (bits)
float64 sigma                          # uncertainty criterion of the predicted covariance (A-, D- or E-optimality)
float64 alpha                          # Renyi order, 1 + 1/sigma
float64 utility                        # value under the selected utility
bool reachable
