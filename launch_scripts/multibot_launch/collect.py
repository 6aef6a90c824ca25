"""What the launcher keeps from the run's messages for its report: simulated time, the
ground-truth world, each robot's ground truth, odometry and estimates (rtls/pose, kf/pose,
coop/pose, slam/pose), SLAM maps, explorer status, navigation status, contacts
(/sim/collisions), and the game's trials and statistics."""
import math
import time
from collections.abc import Mapping

from rclpy.serialization import deserialize_message

from . import cdr
from .observer import CLOCK, LATCHED, RELIABLE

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
        self.maps = Latest()                             # robot -> OccupancyGrid
        self._team = Latest()                            # "team" -> /map (multibot_map_merge), if any
        self.explorer = {}                               # robot -> (state, explored_share, utility)
        self.explorer_states = {r: [] for r in self.robots}   # robot -> [(t, state)] on changes
        self.collisions = []                             # (t, robot, obstacle, other) contact onsets
        self.nav = Latest()                              # robot -> latest NavigationStatus
        self.unreadable = 0                              # messages neither cdr.py nor rclpy could read
        self.explored = []                               # (sim t, team share) at progress ticks
        self.explored_robots = []                        # {robot: share} beside each entry of explored
        self.game_trial = None                           # current trial counter
        self.game_outcomes = {}                          # trial -> outcome (1 scored, 2 timeout)
        self.game_stats = {}                             # role -> LearningStats
        self.game_seen = False
        self.frozen = False     # set at the scenario's end: later messages are not kept

    def subscribe(self, obs, game=False):
        """Creates the subscriptions (before the recorder's, so these QoS settings stay).
        The topics of 50 Hz are read from their CDR bytes (cdr.py); maps and navigation
        status, of which the report wants the latest, are decoded when asked for."""
        obs = _Live(obs, self)
        obs.on_raw("/clock", "rosgraph_msgs/msg/Clock", CLOCK, self._clock)
        obs.on_message("/sim/world", "nav_msgs/msg/OccupancyGrid", LATCHED, self._world)
        for r in self.robots:
            if self.evaluate_poses:
                obs.on_raw(f"/{r}/ground_truth", "nav_msgs/msg/Odometry", RELIABLE,
                           self._track(self.gt[r], cdr.odometry))
                obs.on_raw(f"/{r}/odom", "nav_msgs/msg/Odometry", RELIABLE,
                           self._track(self.odom[r], cdr.odometry, every=5))  # 10 Hz of 50: plenty
                for e in ESTIMATORS:
                    obs.on_raw(f"/{r}/{e}/pose", "geometry_msgs/msg/PoseWithCovarianceStamped", RELIABLE,
                               self._track(self.est[r][e], cdr.pose_with_covariance_stamped))
            obs.on_raw(f"/{r}/map", "nav_msgs/msg/OccupancyGrid", LATCHED, self._latest(self.maps, r))
            obs.on_message(f"/{r}/exploration/status", "multibot_msgs/msg/ExplorationStatus", RELIABLE,
                           self._explorer(r))
            obs.on_raw(f"/{r}/nav/status", "multibot_msgs/msg/NavigationStatus", RELIABLE,
                       self._latest(self.nav, r))
        obs.on_message("/sim/collisions", "multibot_msgs/msg/Collision", RELIABLE, self._collision)
        if len(self.robots) > 1:
            obs.on_raw("/map", "nav_msgs/msg/OccupancyGrid", LATCHED, self._latest(self._team, "team"))
        if game:
            obs.on_message("/game/state", "multibot_msgs/msg/GameState", RELIABLE, self._game_state)
            obs.on_message("/game/stats", "multibot_msgs/msg/LearningStats", RELIABLE, self._game_stats)

    @property
    def team_map(self):
        return self._team.get("team")

    def add_explored(self, t, team, per):
        """One sample of the explored share: the team's and each robot's."""
        self.explored.append((t, team))
        self.explored_robots.append(dict(per))

    def _clock(self, topic, data):
        t = cdr.clock(data)
        if t is None:
            self.unreadable += 1
            return
        now = time.monotonic()
        if self.sim_time is None:
            self.first_clock = (now, t)
        if self.sim_time is None or t > self.sim_time:
            self.last_clock_advance = now
        self.sim_time = t

    def _world(self, m):
        self.world = m

    def _track(self, series, parse, every=1):
        """Appends parse(data) (a tuple starting with the stamp) of one message in `every`."""
        seen = [0]

        def h(topic, data):
            seen[0] += 1
            if (seen[0] - 1) % every:
                return
            v = parse(data)
            if v is None:   # not what cdr.py reads: rclpy's decoding, or a warning's count
                v = _decoded_fallback(topic, data, parse)
            if v is None:
                self.unreadable += 1
            else:
                series.append(v)
        return h

    @staticmethod
    def _latest(store, key):
        def h(topic, data):
            store.put(key, topic.cls, data)
        return h

    def _explorer(self, r):
        def h(m):
            self.explorer[r] = (m.state, m.explored_share, m.utility)
            hist = self.explorer_states[r]
            if not hist or hist[-1][1] != m.state:
                hist.append((stamp(m.header), m.state))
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

    def on_raw(self, name, type_name, qos, handler):
        def live(topic, data):
            if not self.data.frozen:
                handler(topic, data)
        return self.obs.on_raw(name, type_name, qos, live)


class Latest(Mapping):
    """key -> the latest message, kept as bytes and decoded when asked for (once each)."""

    def __init__(self):
        self._raw = {}
        self._msg = {}

    def put(self, key, cls, data):
        self._raw[key] = (cls, data)
        self._msg.pop(key, None)

    def __getitem__(self, key):
        if key not in self._msg:
            cls, data = self._raw[key]
            self._msg[key] = deserialize_message(data, cls)
        return self._msg[key]

    def __iter__(self):
        return iter(self._raw)

    def __len__(self):
        return len(self._raw)


def _decoded_fallback(topic, data, parse):
    """What `parse` would have returned, from rclpy's decoding; None if rclpy fails too."""
    try:
        m = deserialize_message(data, topic.cls)
    except Exception:  # noqa: BLE001 (malformed bytes: counted by the caller)
        return None
    h = m.header
    t = h.stamp.sec + h.stamp.nanosec * 1e-9
    p = m.pose.pose.position
    if parse is cdr.odometry:
        return t, p.x, p.y, yaw_of(m.pose.pose.orientation)
    return t, p.x, p.y
