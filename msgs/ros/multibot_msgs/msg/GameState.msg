# State of the adversarial game arena (topic: /game/state), published every simulation tick.
std_msgs/Header header                 # frame_id: map
uint32 trial                           # trial counter, from 0
float64 trial_time                     # s since the trial started
geometry_msgs/Point goal_center        # m, map frame
float64 goal_radius                    # m
geometry_msgs/Point attacker_position  # m, map frame
geometry_msgs/Vector3 attacker_velocity   # m/s, map frame
geometry_msgs/Point defender_position
geometry_msgs/Vector3 defender_velocity
uint8 OUTCOME_RUNNING = 0
uint8 OUTCOME_ATTACKER_SCORED = 1      # attacker reached the circle: attacker +1, defender -1
uint8 OUTCOME_TIMEOUT = 2              # trial time limit reached: no reward
uint8 outcome
float64 attacker_reward                # reward of this tick (non-zero only when a trial ends)
float64 defender_reward
