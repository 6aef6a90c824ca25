"""The simulator node over DDS, as a user sees it: every contract topic with its type, frame
and QoS; a velocity command moves the robot as ground truth shows; services (teleport,
reset, pause and step) work and refuse bad requests with a reason; /clock advances at the
requested real-time factor; bad commands are ignored with a warning."""
import math
import time

import pytest
from geometry_msgs.msg import TwistStamped
from multibot_msgs.msg import LandmarkBearings, RelativeObservations
from multibot_msgs.srv import Reset, Step, Teleport
from nav_msgs.msg import OccupancyGrid, Odometry
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, LaserScan
from std_srvs.srv import SetBool

from conftest import LATCHED, output

BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def start_sim(ros, *params):
    args = ["--ros-args", "-p", "world:=lab", "-p", "robots:=[robot1, robot2]", "-p", "high_level:=[true, false]",
            "-p", "robot_x:=[1.0, 3.5]", "-p", "robot_y:=[2.5, 2.5]", "-p", "robot_yaw:=[0.0, 3.14159]"]
    for p in params:
        args += ["-p", p]
    proc = ros.start("multibot_sim", *args)
    ros.wait_node("sim", "/")
    return proc


def latest(ros, cls, topic, qos=RELIABLE, n=1, timeout=10):
    got = []
    sub = ros.node.create_subscription(cls, topic, got.append, qos)
    ros.wait_for(lambda: len(got) >= n, timeout=timeout, what=f"{n} messages on {topic}")
    ros.node.destroy_subscription(sub)
    return got


def yaw(q):
    return 2 * math.atan2(q.z, q.w)


def test_contract_topics_types_frames_and_qos(ros):
    start_sim(ros)
    topics = ros.wait_for(lambda: (lambda d: d if "/robot2/scan" in d and "/sim/world" in d else None)(
        dict(ros.node.get_topic_names_and_types())), what="topics")
    expected = {
        "/robot1/scan": "sensor_msgs/msg/LaserScan", "/robot1/odom": "nav_msgs/msg/Odometry",
        "/robot1/ground_truth": "nav_msgs/msg/Odometry", "/robot1/joint_states": "sensor_msgs/msg/JointState",
        "/robot1/landmarks": "multibot_msgs/msg/LandmarkBearings",
        "/robot1/relative": "multibot_msgs/msg/RelativeObservations",
        "/robot1/cmd_vel": "geometry_msgs/msg/TwistStamped", "/clock": "rosgraph_msgs/msg/Clock",
        "/tf": "tf2_msgs/msg/TFMessage", "/tf_static": "tf2_msgs/msg/TFMessage",
        "/sim/world": "nav_msgs/msg/OccupancyGrid",
    }
    for t, ty in expected.items():
        assert topics.get(t) == [ty], t
    assert "/robot2/relative" not in topics  # robot2 is low-level
    qos = {t: ros.node.get_publishers_info_by_topic(t)[0].qos_profile for t in ["/robot1/scan", "/robot1/odom", "/clock", "/sim/world", "/tf_static"]}
    assert qos["/robot1/scan"].reliability == ReliabilityPolicy.RELIABLE
    assert qos["/robot1/odom"].reliability == ReliabilityPolicy.RELIABLE
    assert qos["/clock"].reliability == ReliabilityPolicy.BEST_EFFORT
    assert qos["/sim/world"].durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert qos["/tf_static"].durability == DurabilityPolicy.TRANSIENT_LOCAL
    scan = latest(ros, LaserScan, "/robot1/scan", BEST_EFFORT)[0]  # a best-effort consumer matches
    assert scan.header.frame_id == "robot1/laser" and len(scan.ranges) == 1080
    assert abs(scan.angle_max - scan.angle_min - math.radians(270)) < 1e-5 and scan.range_max == 10.0
    # robot1 at x = 1 faces +x: robot2's disc (x = 3.5, r = 0.18) is 2.22 m from the laser at 1.1
    assert abs(min(scan.ranges[535:545]) - 2.22) < 0.05
    odom = latest(ros, Odometry, "/robot1/odom")[0]
    assert (odom.header.frame_id, odom.child_frame_id) == ("robot1/odom", "robot1/base_link")
    truth = latest(ros, Odometry, "/robot2/ground_truth")[0]
    assert truth.header.frame_id == "map" and abs(truth.pose.pose.position.x - 3.5) < 1e-9
    assert abs(abs(yaw(truth.pose.pose.orientation)) - 3.14159) < 1e-4
    js = latest(ros, JointState, "/robot1/joint_states")[0]
    assert js.name == ["robot1/wheel_right_joint", "robot1/wheel_left_joint"]
    lm = latest(ros, LandmarkBearings, "/robot1/landmarks")[0]
    assert lm.header.frame_id == "robot1/base_link" and len(lm.bearings) >= 3
    rel = latest(ros, RelativeObservations, "/robot1/relative")[0]
    assert [(o.observer, o.target) for o in rel.observations] == [("robot1", "robot2")]
    assert abs(rel.observations[0].range - 2.5) < 0.3
    world = latest(ros, OccupancyGrid, "/sim/world", LATCHED)[0]
    assert (world.info.width, world.info.height) == (100, 100) and abs(world.info.resolution - 0.05) < 1e-7
    assert set(world.data) <= {0, 100}


def test_cmd_vel_moves_the_robot_and_bad_commands_are_ignored(ros):
    p = start_sim(ros)
    pub = ros.node.create_publisher(TwistStamped, "/robot1/cmd_vel", 10)
    ros.wait_for(lambda: pub.get_subscription_count() > 0, what="cmd_vel subscriber")
    nan = TwistStamped()
    nan.twist.linear.x = float("nan")
    pub.publish(nan)
    cmd = TwistStamped()
    cmd.twist.linear.x = 0.3
    t_end = time.monotonic() + 2.0
    while time.monotonic() < t_end:
        pub.publish(cmd)
        ros.spin(0.1)
    pub.publish(TwistStamped())  # stop
    ros.spin(0.5)
    truth = latest(ros, Odometry, "/robot1/ground_truth")[-1]
    moved = truth.pose.pose.position.x - 1.0
    assert 0.35 < moved < 0.75, moved  # ~2 s at 0.3 m/s, after the ramp
    assert abs(truth.pose.pose.position.y - 2.5) < 1e-6
    assert "non-finite velocity command" in output(p)


def test_services_teleport_reset_pause_step(ros):
    start_sim(ros)
    bad = ros.call(Teleport, "/sim/teleport", Teleport.Request(robot="robot1", x=0.02, y=2.5, yaw=0.0))
    assert not bad.success and "wall" in bad.message
    unknown = ros.call(Teleport, "/sim/teleport", Teleport.Request(robot="robot9", x=2.0, y=2.0, yaw=0.0))
    assert not unknown.success and "robot9" in unknown.message
    ok = ros.call(Teleport, "/sim/teleport", Teleport.Request(robot="robot1", x=2.0, y=1.0, yaw=1.0))
    assert ok.success, ok.message
    ros.wait_for(lambda: abs(latest(ros, Odometry, "/robot1/ground_truth")[-1].pose.pose.position.y - 1.0) < 1e-9,
                 what="teleported pose")
    assert ros.call(Reset, "/sim/reset", Reset.Request(robot="robot1")).success
    ros.wait_for(lambda: abs(latest(ros, Odometry, "/robot1/ground_truth")[-1].pose.pose.position.x - 1.0) < 1e-9,
                 what="reset pose")
    assert ros.call(SetBool, "/sim/pause", SetBool.Request(data=True)).success
    t0 = ros.call(Step, "/sim/step", Step.Request(steps=0)).sim_time  # idempotent: warms the client up
    r = ros.call(Step, "/sim/step", Step.Request(steps=50))
    assert r.success
    dt = (r.sim_time.sec + r.sim_time.nanosec * 1e-9) - (t0.sec + t0.nanosec * 1e-9)
    assert abs(dt - 0.5) < 1e-6
    ros.spin(0.5)
    r2 = ros.call(Step, "/sim/step", Step.Request(steps=0))
    assert r2.sim_time == r.sim_time  # paused: time stands still
    # One request for 4e9 steps would hold the node for hours: refused at once, with the
    # reason, and nothing stepped.
    t_ask = time.monotonic()
    huge = ros.call(Step, "/sim/step", Step.Request(steps=2**32 - 1), timeout=5.0)
    assert not huge.success and "max_steps_per_request" in huge.message, huge.message
    assert huge.sim_time == r.sim_time and time.monotonic() - t_ask < 5.0
    assert ros.call(SetBool, "/sim/pause", SetBool.Request(data=False)).success
    refused = ros.call(Step, "/sim/step", Step.Request(steps=1))
    assert not refused.success and "not paused" in refused.message


def test_the_standard_simulation_interfaces_drive_the_simulator(ros):
    """simulation_interfaces (issue 20): state, play / pause / stop, step, reset, set entity
    state, each answered with its Result code; refusals say why and change nothing."""
    from geometry_msgs.msg import Quaternion
    from simulation_interfaces.msg import EntityState, Result, SimulationState
    from simulation_interfaces.srv import (GetSimulationState, ResetSimulation, SetEntityState, SetSimulationState,
                                           StepSimulation)
    start_sim(ros)
    S = SimulationState

    def state():
        r = ros.call(GetSimulationState, "/sim/get_simulation_state", GetSimulationState.Request())
        assert r.result.result == Result.OK
        return r.state.state

    def set_state(s):
        return ros.call(SetSimulationState, "/sim/set_simulation_state",
                        SetSimulationState.Request(state=SimulationState(state=s))).result

    def sim_time():   # our own /sim/step with 0 steps reads the time without changing it
        t = ros.call(Step, "/sim/step", Step.Request(steps=0)).sim_time
        return t.sec + t.nanosec * 1e-9

    def entity(name, x, y, yaw, frame="map", vx=0.0):
        st = EntityState()
        st.header.frame_id = frame
        st.pose.position.x, st.pose.position.y = x, y
        st.pose.orientation = Quaternion(z=math.sin(yaw / 2), w=math.cos(yaw / 2))
        st.twist.linear.x = vx
        return ros.call(SetEntityState, "/sim/set_entity_state", SetEntityState.Request(name=name, state=st)).result

    def step(n=None):
        req = StepSimulation.Request() if n is None else StepSimulation.Request(steps=n)
        return ros.call(StepSimulation, "/sim/step_simulation", req).result

    truth = []
    ros.node.create_subscription(Odometry, "/robot1/ground_truth", truth.append, RELIABLE)
    ros.wait_for(lambda: truth, what="ground truth")

    def pose_after_a_step():   # paused, the simulator publishes only when it steps (at 50 Hz)
        n = len(truth)
        assert step(10).result == Result.OK
        ros.wait_for(lambda: len(truth) > n, what="the step's ground truth")
        return truth[-1].pose.pose

    assert state() == S.STATE_PLAYING
    assert set_state(S.STATE_PLAYING).result == SetSimulationState.Response.ALREADY_IN_TARGET_STATE
    r = step(5)
    assert r.result == Result.OPERATION_FAILED and "paused" in r.error_message, r
    assert set_state(S.STATE_PAUSED).result == Result.OK and state() == S.STATE_PAUSED
    t0 = sim_time()
    assert step(50).result == Result.OK
    assert abs(sim_time() - t0 - 0.5) < 1e-6
    assert StepSimulation.Request().steps == 1 and step().result == Result.OK   # the file's default: 1 step
    assert abs(sim_time() - t0 - 0.51) < 1e-6
    ros.spin(0.3)
    assert abs(sim_time() - t0 - 0.51) < 1e-6                                 # paused: time stands still
    huge = step(2**40)
    assert huge.result == Result.OPERATION_FAILED and "max_steps_per_request" in huge.error_message
    assert abs(sim_time() - t0 - 0.51) < 1e-6

    # Entities are the robots: a pose at rest in the world frame.
    assert entity("robot1", 2.0, 1.0, 1.0).result == Result.OK
    gt = pose_after_a_step()
    assert abs(gt.position.x - 2.0) < 1e-9 and abs(gt.position.y - 1.0) < 1e-9 and abs(yaw(gt.orientation) - 1.0) < 1e-9
    refusals = [(entity("robot9", 2.0, 2.0, 0.0), Result.NOT_FOUND, "robot9"),
                (entity("robot1", 0.02, 2.5, 0.0), Result.OPERATION_FAILED, "wall"),
                (entity("robot1", 2.0, 2.0, 0.0, vx=0.3), Result.FEATURE_UNSUPPORTED, "velocity"),
                (entity("robot1", 2.0, 2.0, 0.0, frame="robot2/base_link"), Result.OPERATION_FAILED, "frame"),
                (entity("robot1", float("nan"), 2.0, 0.0), Result.OPERATION_FAILED, "finite")]
    for got, code, why in refusals:
        assert got.result == code and why in got.error_message, (got, code, why)
    gt = pose_after_a_step()
    assert abs(gt.position.x - 2.0) < 1e-9 and abs(gt.position.y - 1.0) < 1e-9   # refusals moved nothing

    # Reset: time and state together.
    partial = ros.call(ResetSimulation, "/sim/reset_simulation",
                       ResetSimulation.Request(scope=ResetSimulation.Request.SCOPE_TIME)).result
    assert partial.result == Result.FEATURE_UNSUPPORTED and "together" in partial.error_message
    assert sim_time() > 0.5
    assert ros.call(ResetSimulation, "/sim/reset_simulation", ResetSimulation.Request()).result.result == Result.OK
    assert sim_time() < 1e-9 and state() == S.STATE_PAUSED
    gt = pose_after_a_step()
    assert abs(gt.position.x - 1.0) < 1e-3 and abs(gt.position.y - 2.5) < 1e-3   # back at its start

    # Stop = reset and paused; it is played, not paused or stepped, out of it.
    assert set_state(S.STATE_PLAYING).result == Result.OK
    ros.wait_for(lambda: sim_time() > 0.3, what="time running")
    assert set_state(S.STATE_STOPPED).result == Result.OK and state() == S.STATE_STOPPED
    assert sim_time() < 1e-9
    assert step(1).result == Result.OPERATION_FAILED
    assert set_state(S.STATE_PAUSED).result == SetSimulationState.Response.INCORRECT_TRANSITION
    quit_ = set_state(S.STATE_QUITTING)
    assert quit_.result == Result.FEATURE_UNSUPPORTED and "launcher" in quit_.error_message
    assert set_state(S.STATE_PLAYING).result == Result.OK and state() == S.STATE_PLAYING
    ros.wait_for(lambda: sim_time() > 0.3, what="time running again")


@pytest.mark.serial
@pytest.mark.parametrize("factor", [1.0, 4.0])
def test_clock_advances_at_the_real_time_factor(ros, factor):
    start_sim(ros, f"real_time_factor:={factor}")
    stamps = []
    ros.node.create_subscription(Clock, "/clock", lambda m: stamps.append((time.monotonic(), m.clock.sec + m.clock.nanosec * 1e-9)), BEST_EFFORT)
    ros.wait_for(lambda: stamps, what="/clock")
    ros.spin(3.0)
    (w0, s0), (w1, s1) = stamps[0], stamps[-1]
    rate = (s1 - s0) / (w1 - w0)
    assert abs(rate / factor - 1.0) < 0.1, rate


def test_bad_world_is_a_clear_error(ros, tmp_path):
    (tmp_path / "w.yaml").write_text("image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    p = ros.start("multibot_sim", "--ros-args", "-p", f"world_file:={tmp_path / 'w.yaml'}")
    assert p.wait(20) == 1
    assert "world_file" in output(p) and "missing.pgm" in output(p)
    p2 = ros.start("multibot_sim", "--ros-args", "-p", "robot_drive:=[flying]")
    assert p2.wait(20) == 2 and "robot_drive" in output(p2)


def test_game_arena_trials_timeouts_and_scoring(ros):
    from geometry_msgs.msg import PoseStamped
    from multibot_msgs.msg import GameState
    ros.start("multibot_sim", "--ros-args", "-p", "world:=arena", "-p", "game:=true", "-p", "real_time_factor:=5.0",
              "-p", "game_trial_duration:=2.0")
    ros.wait_node("sim", "/")
    states = []
    ros.node.create_subscription(GameState, "/game/state", states.append, QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    ros.wait_for(lambda: any(s.outcome == GameState.OUTCOME_TIMEOUT for s in states), timeout=15, what="a timed-out trial")
    end = [s for s in states if s.outcome == GameState.OUTCOME_TIMEOUT][0]
    assert (end.attacker_reward, end.defender_reward) == (0.0, 0.0) and abs(end.trial_time - 2.0) < 0.011
    running = [s for s in states if s.outcome == GameState.OUTCOME_RUNNING]
    s0 = running[-1]
    d = math.hypot(s0.attacker_position.x - s0.goal_center.x, s0.attacker_position.y - s0.goal_center.y)
    assert abs(d - (s0.goal_radius + 1.0)) < 0.05  # attacker starts 1 m from the circle (idle robots)
    pub = ros.node.create_publisher(PoseStamped, "/attacker/goal", 10)
    ros.wait_for(lambda: pub.get_subscription_count() > 0, what="/attacker/goal subscriber")
    away = ros.node.create_publisher(PoseStamped, "/defender/goal", 10)
    ros.wait_for(lambda: away.get_subscription_count() > 0, what="/defender/goal subscriber")
    goal = PoseStamped()
    goal.header.frame_id = "map"
    goal.pose.position.x, goal.pose.position.y = s0.goal_center.x, s0.goal_center.y
    corner = PoseStamped()
    corner.pose.position.x, corner.pose.position.y = s0.goal_center.x + 3.0, s0.goal_center.y + 2.5

    def scored():
        pub.publish(goal)
        away.publish(corner)
        return any(s.outcome == GameState.OUTCOME_ATTACKER_SCORED for s in states)
    ros.wait_for(scored, timeout=15, what="the attacker to score")
    win = [s for s in states if s.outcome == GameState.OUTCOME_ATTACKER_SCORED][0]
    assert (win.attacker_reward, win.defender_reward) == (1.0, -1.0)
    trials = [s.trial for s in states]
    assert trials == sorted(trials) and trials[-1] >= 1


def test_noise_free_bearings_match_the_geometry_over_dds(ros):
    start_sim(ros, "bearing_noise:=gaussian", "bearing_error_deg:=0.0", "bearing_fov_deg:=120.0",
              "bearing_axis_deg:=90.0", "laser_beams:=360", "laser_noise_stddev:=0.0")
    truth = latest(ros, Odometry, "/robot1/ground_truth")[0].pose.pose
    msg = latest(ros, LandmarkBearings, "/robot1/landmarks")[0]
    assert msg.bearings, "a camera looking left from (1, 2.5) sees the lab's north landmarks"
    x, y, th = truth.position.x, truth.position.y, yaw(truth.orientation)
    for b in msg.bearings:
        assert b.noise_model == b.NOISE_GAUSSIAN and b.bearing_error == 0.0
        expect = math.atan2(b.map_position.y - y, b.map_position.x - x) - th
        expect = math.atan2(math.sin(expect), math.cos(expect))
        assert abs(b.bearing - expect) < 1e-9, b.id
        assert abs(expect - math.pi / 2) <= math.radians(60) + 1e-9  # inside the field of view
    assert len(latest(ros, LaserScan, "/robot1/scan", BEST_EFFORT)[0].ranges) == 360


def test_collisions_are_reported_on_a_topic_and_stop_the_robot(ros):
    from multibot_msgs.msg import Collision
    p = start_sim(ros)
    hits = []
    ros.node.create_subscription(Collision, "/sim/collisions", hits.append, RELIABLE)
    assert ros.call(Teleport, "/sim/teleport", Teleport.Request(robot="robot1", x=4.4, y=1.0, yaw=0.0)).success
    pub = ros.node.create_publisher(TwistStamped, "/robot1/cmd_vel", 10)
    ros.wait_for(lambda: pub.get_subscription_count() > 0, what="cmd_vel subscriber")
    cmd = TwistStamped()
    cmd.twist.linear.x = 0.4  # into the east wall of the 5 m lab
    t_end = time.monotonic() + 4.0
    while time.monotonic() < t_end:
        pub.publish(cmd)
        ros.spin(0.1)
    pub.publish(TwistStamped())
    ros.wait_for(lambda: len(hits) >= 2, what="a collision and its reminder")
    first = hits[0]
    assert first.robot == "robot1" and first.obstacle == Collision.OBSTACLE_WALL and first.other_robot == ""
    assert first.duration == 0.0 and first.header.frame_id == "map"
    assert 4.4 < first.position.x < 5.0 and abs(first.position.y - 1.0) < 1e-6
    # While the robot keeps pushing: one reminder per second of sim time, not one per step.
    assert all(abs(h.duration - round(h.duration)) < 0.02 and h.duration >= 0.99 for h in hits[1:]), [(h.duration, h.position.x) for h in hits]
    assert len(hits) <= 5
    truth = latest(ros, Odometry, "/robot1/ground_truth")[-1]
    assert truth.pose.pose.position.x < 5.0 - 0.1  # stopped short of the wall, never through it
    assert "collision with a wall" in output(p)


@pytest.mark.serial
def test_lockstep_delivers_every_sample_faster_than_real_time(ros):
    """real_time_factor 0: the simulator waits for each reliable subscriber's acknowledgement,
    so a KEEP_ALL subscriber gets every odometry message even while the run is many times
    faster than real time."""
    from rclpy.qos import HistoryPolicy
    start_sim(ros, "real_time_factor:=0.0")
    keep_all = QoSProfile(depth=10, history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
    stamps = []
    ros.node.create_subscription(Odometry, "/robot1/odom", lambda m: stamps.append(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9), keep_all)
    ros.wait_for(lambda: stamps, what="odometry")
    w0 = time.monotonic()
    ros.spin(3.0)
    wall = time.monotonic() - w0
    span = stamps[-1] - stamps[0]
    gaps = [b - a for a, b in zip(stamps, stamps[1:]) if b - a > 0.02 + 1e-6]
    assert not gaps, f"{len(gaps)} gaps, largest {max(gaps):.3f} s"
    assert span > 3.0 * wall, (span, wall)  # lock-step, yet well faster than real time


def test_the_same_seed_gives_the_same_run_over_dds(ros):
    """Two runs of the node, paused and stepped with the same commands: bit-identical
    odometry and scans."""
    def run():
        p = start_sim(ros, "paused:=true", "seed:=11")
        got = []
        sub = ros.node.create_subscription(Odometry, "/robot1/odom", got.append, RELIABLE)
        scans = []
        sub2 = ros.node.create_subscription(LaserScan, "/robot1/scan", scans.append, RELIABLE)
        pub = ros.node.create_publisher(TwistStamped, "/robot1/cmd_vel", 10)
        ros.wait_for(lambda: pub.get_subscription_count() > 0 and sub.get_publisher_count() > 0
                     and sub2.get_publisher_count() > 0, what="endpoints")
        ros.call(Step, "/sim/step", Step.Request(steps=0))
        cmd = TwistStamped()
        cmd.twist.linear.x, cmd.twist.angular.z = 0.3, 0.4
        for _ in range(5):
            pub.publish(cmd)
            ros.spin(0.2)  # the command arrives before the steps
            assert ros.call(Step, "/sim/step", Step.Request(steps=20)).success
        ros.spin(0.5)
        ros.node.destroy_subscription(sub)
        ros.node.destroy_subscription(sub2)
        ros.node.destroy_publisher(pub)
        ros.stop(p)
        odo = [(o.header.stamp.sec, o.header.stamp.nanosec, o.pose.pose.position.x, o.pose.pose.position.y,
                o.pose.pose.orientation.z) for o in got]
        return odo, [(s.header.stamp.sec, s.header.stamp.nanosec, tuple(s.ranges)) for s in scans]
    def from_common_start(x, y):
        # The t = 0 sample goes out on step 0, as soon as rclpy has matched the node's writers;
        # the node's writer may match rclpy's reader a moment later, and a volatile sample
        # written before then is not delivered (CI, 2026-12-25: one run had the t = 0
        # odometry, the other not). Compare from the first stamp both runs received, and allow
        # no more than that one sample to be missed.
        start = max(x[0][:2], y[0][:2])
        xs, ys = [e for e in x if e[:2] >= start], [e for e in y if e[:2] >= start]
        assert len(x) - len(xs) <= 1 and len(y) - len(ys) <= 1, (x[:2], y[:2])
        return xs, ys

    a, b = run(), run()
    assert len(a[0]) >= 40 and len(a[1]) >= 8
    assert a[0][-1][2] > 0.15  # it moved (odom frame: starts at 0)
    odo_a, odo_b = from_common_start(a[0], b[0])
    scan_a, scan_b = from_common_start(a[1], b[1])
    assert odo_a == odo_b
    assert scan_a == scan_b


@pytest.mark.serial
def test_pacing_holds_the_simulation_for_a_lagging_navigator_and_never_stops_it(ros):
    """`max_lag`: a navigator that can only keep up at 4 Hz of wall time (it reports the
    latest /clock it has seen every 0.25 s) holds a simulator asked for rtf 2 to within
    max_lag of what it has acted on; once it falls silent, the simulator runs free again
    after at most one 0.5 s hold."""
    from multibot_msgs.msg import NavigationStatus
    start_sim(ros, "real_time_factor:=2.0", "max_lag:=0.25")
    clock, echoes = [], []
    ros.node.create_subscription(Clock, "/clock", lambda m: clock.append(
        (time.monotonic(), m.clock.sec + m.clock.nanosec * 1e-9)), BEST_EFFORT)
    pub = ros.node.create_publisher(NavigationStatus, "/robot1/nav/status", RELIABLE)
    ros.wait_for(lambda: clock and pub.get_subscription_count() > 0, what="/clock and the sim's status reader")
    state = {"on": True}

    def echo():
        if state["on"] and clock:
            m = NavigationStatus(robot="robot1")
            m.header.stamp.sec, frac = int(clock[-1][1]), clock[-1][1] % 1.0
            m.header.stamp.nanosec = int(frac * 1e9)
            m.header.frame_id = "map"
            pub.publish(m)
            echoes.append(clock[-1][1])
    ros.node.create_timer(0.25, echo)
    ros.spin(1.0)             # the first reports reach the simulator
    n0, e0 = len(clock), len(echoes)
    ros.spin(4.0)
    paced = clock[n0:]
    rate = (paced[-1][1] - paced[0][1]) / (paced[-1][0] - paced[0][0])
    # Never more than max_lag (plus a step and the clock's own delivery) ahead of the
    # latest report, and slowed to about the navigator's pace (free: 2).
    lead = max(c - max(echoes[:e0 + 1] + [e for e in echoes if e <= c]) for _, c in paced)
    print(f"[pacing] lead {lead:.3f} s, paced rate {rate:.2f}")
    assert lead <= 0.25 + 0.1, lead
    assert 0.6 < rate < 1.6, rate
    state["on"] = False
    ros.spin(1.5)
    n1 = len(clock)
    ros.spin(2.0)
    free = clock[n1:]
    rate = (free[-1][1] - free[0][1]) / (free[-1][0] - free[0][0])
    print(f"[pacing] free rate {rate:.2f}")
    assert abs(rate / 2.0 - 1.0) < 0.15, rate
