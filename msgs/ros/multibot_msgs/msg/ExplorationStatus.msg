# What the exploration planner is doing and why (topic: exploration/status).
std_msgs/Header header
uint8 STATE_WAITING_FOR_MAP = 0
uint8 STATE_EXPLORING = 1
uint8 STATE_DONE = 2                   # nothing left to explore
uint8 STATE_NO_REACHABLE_FRONTIER = 3
uint8 STATE_ERROR = 4
uint8 state
string message                         # human-readable reason for the state
string utility                         # nearest, shannon, shannon_renyi
float64 explored_share                 # known cells / reachable cells, in [0, 1]
FrontierCandidate[] candidates
int32 selected                         # index into candidates, -1 if none
