# Learning statistics of one agent (topic: /game/stats).
std_msgs/Header header
string agent                           # node or agent name
string role                            # attacker or defender
string learner                         # wolf, slow, fast, fixed or random
uint32 trials                          # trials completed
uint64 updates                         # policy updates made
float64 winning_share                  # share of updates that used the winning rate delta_w
float64 mean_discounted_reward         # over the last evaluation window
float64 most_probable_action_share     # average probability of the most probable action
float64[] policy                       # action probabilities in the current state
float64 delta_w
float64 delta_l
