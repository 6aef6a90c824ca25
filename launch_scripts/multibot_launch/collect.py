"""What the launcher keeps from the run's messages for its report: simulated time, the
ground-truth world, each robot's ground truth, odometry and estimates (rtls/pose, kf/pose,
coop/pose, slam/pose), SLAM maps, explorer status, navigation status, contacts
(/sim/collisions), and the game's trials and statistics."""
import math
import time

from .observer import BEST_EFFORT, LATCHED, RELIABLE

ESTIMATORS = ("rtls", "kf", "coop", "slam")


def stamp(h):
    return h.stamp.sec + h.stamp.nanosec * 1e-9


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class RunData:
    def __init__(self, robots, evaluate_poses=True):
        self.robots = {r.name: r for r in robots}
        self.evaluate_poses = evaluate_poses
        self.sim_time = None
        self.first_clock = None           # (wall, sim) of the first /clock received
        self.last_clock_advance = None    # wall time of the last /clock that moved time forward
        self.world = None
        self.gt = {r: [] for r in self.robots}          # (t, x, y, yaw)
        self.odom = {r: [] for r in self.robots}        # (t, x, y, yaw) in robot/odom
        self.est = {r: {e: [] for e in ESTIMATORS} for r in self.robots}   # (t, x, y)
        self.maps = {}                                   # robot -> OccupancyGrid
        self.team_map = None                             # /map (multibot_map_merge), if any
        self.explorer = {}                               # robot -> (state, explored_share, utility)
        self.explorer_states = {r: [] for r in self.robots}   # robot -> [(t, state)] on changes
        self.collisions = []                             # (t, robot, obstacle, other) contact onsets
        self.nav = {}                                    # robot -> latest NavigationStatus
        self.explored = []                               # (sim t, team share) at progress ticks
        self.explored_robots = []                        # {robot: share} beside each entry of explored
        self.game_trial = None                           # current trial counter
        self.game_outcomes = {}                          # trial -> outcome (1 scored, 2 timeout)
        self.game_stats = {}                             # role -> LearningStats
        self.game_seen = False
        self.frozen = False     # set at the scenario's end: later messages are not kept

    def subscribe(self, obs, game=False):
        """Creates the subscriptions (before the recorder's, so these QoS settings stay)."""
        obs = _Live(obs, self)
        obs.on_message("/clock", "rosgraph_msgs/msg/Clock", BEST_EFFORT, self._clock)
        obs.on_message("/sim/world", "nav_msgs/msg/OccupancyGrid", LATCHED, self._world)
        for r in self.robots:
            if self.evaluate_poses:
                obs.on_message(f"/{r}/ground_truth", "nav_msgs/msg/Odometry", RELIABLE, self._gt(r))
                t = obs.on_message(f"/{r}/odom", "nav_msgs/msg/Odometry", RELIABLE, self._odom(r))
                t.decode_every = 5  # 10 Hz of the 50 Hz is plenty for the dead-reckoning baseline
                for e in ESTIMATORS:
                    obs.on_message(f"/{r}/{e}/pose", "geometry_msgs/msg/PoseWithCovarianceStamped", RELIABLE,
                                   self._est(r, e))
            obs.on_message(f"/{r}/map", "nav_msgs/msg/OccupancyGrid", LATCHED, self._map(r))
            obs.on_message(f"/{r}/exploration/status", "multibot_msgs/msg/ExplorationStatus", RELIABLE,
                           self._explorer(r))
            obs.on_message(f"/{r}/nav/status", "multibot_msgs/msg/NavigationStatus", RELIABLE, self._nav(r))
        obs.on_message("/sim/collisions", "multibot_msgs/msg/Collision", RELIABLE, self._collision)
        if len(self.robots) > 1:
            obs.on_message("/map", "nav_msgs/msg/OccupancyGrid", LATCHED, self._team_map)
        if game:
            obs.on_message("/game/state", "multibot_msgs/msg/GameState", RELIABLE, self._game_state)
            obs.on_message("/game/stats", "multibot_msgs/msg/LearningStats", RELIABLE, self._game_stats)

    def add_explored(self, t, team, per):
        """One sample of the explored share: the team's and each robot's."""
        self.explored.append((t, team))
        self.explored_robots.append(dict(per))

    def _clock(self, m):
        t = m.clock.sec + m.clock.nanosec * 1e-9
        now = time.monotonic()
        if self.sim_time is None:
            self.first_clock = (now, t)
        if self.sim_time is None or t > self.sim_time:
            self.last_clock_advance = now
        self.sim_time = t

    def _world(self, m):
        self.world = m

    def _gt(self, r):
        def h(m):
            p, q = m.pose.pose.position, m.pose.pose.orientation
            self.gt[r].append((stamp(m.header), p.x, p.y, yaw_of(q)))
        return h

    def _odom(self, r):
        def h(m):
            p, q = m.pose.pose.position, m.pose.pose.orientation
            self.odom[r].append((stamp(m.header), p.x, p.y, yaw_of(q)))
        return h

    def _est(self, r, e):
        def h(m):
            p = m.pose.pose.position
            self.est[r][e].append((stamp(m.header), p.x, p.y))
        return h

    def _map(self, r):
        def h(m):
            self.maps[r] = m
        return h

    def _team_map(self, m):
        self.team_map = m

    def _explorer(self, r):
        def h(m):
            self.explorer[r] = (m.state, m.explored_share, m.utility)
            hist = self.explorer_states[r]
            if not hist or hist[-1][1] != m.state:
                hist.append((stamp(m.header), m.state))
        return h

    def _nav(self, r):
        def h(m):
            self.nav[r] = m
        return h

    def _collision(self, m):
        # One message at a contact's onset (duration 0), then reminders while it lasts.
        if m.duration == 0.0:
            self.collisions.append((stamp(m.header), m.robot, int(m.obstacle), m.other_robot))

    def _game_state(self, m):
        self.game_seen = True
        self.game_trial = m.trial
        if m.outcome:
            self.game_outcomes[m.trial] = m.outcome

    def _game_stats(self, m):
        self.game_stats[m.role] = m


class _Live:
    """Subscribes handlers that stop keeping messages once the run data is frozen."""

    def __init__(self, obs, data):
        self.obs, self.data = obs, data

    def on_message(self, name, type_name, qos, handler):
        def live(msg):
            if not self.data.frozen:
                handler(msg)
        return self.obs.on_message(name, type_name, qos, live)
