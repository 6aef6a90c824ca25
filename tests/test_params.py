"""rclpy lists, gets and sets a Rust node's parameters through the ROS parameter services;
invalid values are refused with a reason naming the parameter; bad start-up values, unknown
parameters and unreadable params files stop the node with a clear error and a non-zero exit."""
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import (DescribeParameters, GetParameters, ListParameters, SetParameters,
                                SetParametersAtomically)

from conftest import output

NODE = "/cfg/msg_probe"


def call(ros, srv, name, req):
    return ros.call(srv, f"{NODE}/{name}", req)


def get(ros, *names):
    return call(ros, GetParameters, "get_parameters", GetParameters.Request(names=list(names))).values


def set_one(ros, name, value):
    return call(ros, SetParameters, "set_parameters",
                SetParameters.Request(parameters=[Parameter(name=name, value=value)])).results[0]


def double(v):
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v)


@pytest.fixture
def cfg_probe(ros, tmp_path):
    params = tmp_path / "probe.yaml"
    params.write_text(
        "/**:\n  ros__parameters:\n    label: from-wildcard\n    not_ours: 1\n"
        "/cfg/msg_probe:\n  ros__parameters:\n    label: from-file\n    depth: 7\n    gain: 3.0\n")
    p = ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/cfg", "--params-file", str(params),
                  "-p", "gain:=2", "-p", "sample_period:=0.0")
    ros.wait_node("msg_probe", "/cfg")
    return p


def test_list_and_get(ros, cfg_probe):
    names = call(ros, ListParameters, "list_parameters", ListParameters.Request()).result.names
    assert set(names) == {"depth", "gain", "label", "sample_period", "sample_seq_len", "use_sim_time"}
    gain, label, depth, sim = get(ros, "gain", "label", "depth", "use_sim_time")
    assert gain.type == ParameterType.PARAMETER_DOUBLE and gain.double_value == 2.0  # -p wins, int widened
    assert label.string_value == "from-file"  # node section beats the wildcard
    assert depth.type == ParameterType.PARAMETER_INTEGER and depth.integer_value == 7
    assert sim.type == ParameterType.PARAMETER_BOOL and sim.bool_value is False


def test_descriptors_give_the_description_range_and_read_only_flag(ros, cfg_probe):
    """describe_parameters (issue 20): the config's doc comment, the range validate() accepts
    (probed), and what it says at the range's ends."""
    names = ["gain", "sample_period", "depth", "label", "use_sim_time"]
    ds = {d.name: d for d in call(ros, DescribeParameters, "describe_parameters",
                                  DescribeParameters.Request(names=names)).descriptors}
    gain = ds["gain"]
    assert gain.type == ParameterType.PARAMETER_DOUBLE and "must be in [0, 100]" in gain.description
    r = gain.floating_point_range[0]
    assert (r.from_value, r.to_value, r.step) == (0.0, 100.0, 0.0), r
    assert "must be in [0, 100]" in gain.additional_constraints and not gain.read_only
    period = ds["sample_period"].floating_point_range[0]
    assert period.from_value == 0.0 and period.to_value == float("inf")
    depth = ds["depth"]
    assert depth.type == ParameterType.PARAMETER_INTEGER and depth.description.startswith("Queue depth")
    assert (depth.integer_range[0].from_value, depth.integer_range[0].step) == (1, 1)
    assert depth.integer_range[0].to_value == 2 ** 63 - 1 and "must be >= 1" in depth.additional_constraints
    assert ds["label"].description == "An example string parameter." and not ds["label"].integer_range
    assert "clock" in ds["use_sim_time"].description
    unknown = call(ros, DescribeParameters, "describe_parameters",
                   DescribeParameters.Request(names=["nope"])).descriptors[0]
    assert unknown.type == ParameterType.PARAMETER_NOT_SET


def test_set_valid_and_refuse_invalid(ros, cfg_probe):
    ok = set_one(ros, "gain", double(50.0))
    assert ok.successful, ok.reason
    assert get(ros, "gain")[0].double_value == 50.0
    bad = set_one(ros, "gain", double(500.0))
    assert not bad.successful and "gain" in bad.reason and "[0, 100]" in bad.reason
    assert get(ros, "gain")[0].double_value == 50.0
    wrong_type = set_one(ros, "gain", ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="x"))
    assert not wrong_type.successful and "gain" in wrong_type.reason
    unknown = set_one(ros, "no_such_param", double(1.0))
    assert not unknown.successful
    sim = set_one(ros, "use_sim_time", ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="yes"))
    assert not sim.successful and "use_sim_time" in sim.reason
    atomic = call(ros, SetParametersAtomically, "set_parameters_atomically", SetParametersAtomically.Request(
        parameters=[Parameter(name="gain", value=double(10.0)),
                    Parameter(name="depth", value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=0))]))
    assert not atomic.result.successful and "depth" in atomic.result.reason
    assert get(ros, "gain")[0].double_value == 50.0
    assert cfg_probe.poll() is None  # still running
    assert "parameter 'gain' set to" in output(cfg_probe)


@pytest.mark.parametrize("args,expect", [
    (["-p", "gain:=500.0"], "parameter 'gain': must be in [0, 100]"),
    (["-p", "gain:=abc"], "parameter 'gain': must be double, got string"),
    (["-p", "no_such:=1"], "unknown parameter 'no_such'"),
    (["--params-file", "/nonexistent/p.yaml"], "cannot read params file /nonexistent/p.yaml"),
    (["-r", "__ns:=/bad name"], "bad name"),
    (["--bogus"], "unknown ROS argument '--bogus'"),
])
def test_bad_start_up_is_a_clear_error(ros, args, expect):
    p = ros.start("multibot_msg_probe", "--ros-args", *args)
    assert p.wait(20) == 2
    assert expect in output(p)


@pytest.mark.parametrize("exe,param,value,names", [
    ("multibot_controller", "mode", "warp", "dynamic, kinematic"),
    ("multibot_controller", "controller", "fuzzy", "sfsmnn, smc, pid"),
    ("multibot_coop_pf", "algorithm", "pdpsopf", "pf, pso, pdpso"),
    ("multibot_localizer", "tf_authority", "both", "rtls, kf, none"),
    ("multibot_sim", "bearing_noise", "laplace", "uniform, gaussian"),
    ("multibot_explorer", "goal_priority", "first", "all, above"),
])
def test_an_unknown_enum_name_is_refused_with_the_names_it_may_take(ros, exe, param, value, names):
    """Enum parameters parse once, by serde, and the refusal names the parameter and lists the
    accepted names (issue 23), even beside other valid settings."""
    p = ros.start(exe, "--ros-args", "-r", "__ns:=/enum", "-p", "use_sim_time:=true",
                  "-p", f"{param}:={value}")
    assert p.wait(20) == 2
    assert f"parameter '{param}': must be one of: {names}; got '{value}'" in output(p)


def test_bad_domain_id_is_a_clear_error(ros):
    p = ros.start("multibot_msg_probe", env={"ROS_DOMAIN_ID": "999"})
    assert p.wait(20) == 2
    assert "ROS_DOMAIN_ID=999 is out of range" in output(p)


def test_use_sim_time_follows_clock_and_can_be_switched(ros):
    from builtin_interfaces.msg import Time
    from rosgraph_msgs.msg import Clock
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from test_messages import reliable
    ros.start("multibot_msg_probe", "--ros-args", "-r", "__ns:=/cfg", "-p", "use_sim_time:=true",
              "-p", "sample_period:=0.0")
    ros.wait_node("msg_probe", "/cfg")
    got = []
    ros.node.create_subscription(Time, "/cfg/probe/now", lambda m: got.append(m.sec + m.nanosec * 1e-9), reliable())
    clock = ros.node.create_publisher(Clock, "/clock", QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    ros.wait_for(lambda: clock.get_subscription_count() > 0, what="/clock subscriber")
    ros.spin(1.0)
    assert got == [], "a sim-time node must not tick before /clock arrives"
    t = 100.0
    for _ in range(60):  # 3 s of sim time in 0.6 s of wall time
        t += 0.05
        clock.publish(Clock(clock=Time(sec=int(t), nanosec=int(round((t % 1) * 1e9)) % 1_000_000_000)))
        ros.spin(0.01)
    ros.spin(0.3)
    assert len(got) >= 20, got
    assert all(100.0 <= x <= t + 1e-6 for x in got), got
    res = set_one(ros, "use_sim_time", ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=False))
    assert res.successful, res.reason
    ros.wait_for(lambda: got and got[-1] > 1e9, what="wall-clock readings after use_sim_time:=false")


# Every node, each of its parameters set (to the value it has): the ones the node applies at
# run time are accepted, every other one is refused as read-only with the reason, and the
# node runs on with its values unchanged.
NODES = {
    "sim": (("multibot_sim", "--ros-args", "-r", "__ns:=/p", "-r", "__node:=sim"), "/p/sim", False),
    "localizer": (("multibot_localizer", "--ros-args", "-r", "__ns:=/p"), "/p/localizer", True),
    "slam": (("multibot_slam", "--ros-args", "-r", "__ns:=/p"), "/p/slam", False),
    "controller": (("multibot_controller", "--ros-args", "-r", "__ns:=/p"), "/p/controller", False),
    "explorer": (("multibot_explorer", "--ros-args", "-r", "__ns:=/p"), "/p/explorer", False),
    "coop_pf": (("multibot_coop_pf", "--ros-args", "-r", "__ns:=/p", "-p", "low_level:=[robot2]",
                 "-p", "high_level:=[robot1]"), "/p/coop_pf", True),
    "learner": (("multibot_learner", "--ros-args", "-r", "__ns:=/p", "-p", "role:=defender",
                 "-p", "policy_file:={policy}"), "/p/learner", False),
    "map_merge": (("multibot_map_merge", "--ros-args", "-r", "__ns:=/p", "-p", "robots:=[robot1, robot2]"),
                  "/p/map_merge", False),
}


# (Until issue 17's fix the simulator's get_parameters, SLAM's and the explorer's
# set_parameters and the controller's list_parameters never answered rclpy: their answers
# are larger than one RTPS fragment, and RustDDS wrote every DATA_FRAG that carries inline
# QoS one byte off. These four are the regression test.)
@pytest.mark.parametrize("which", list(NODES))
def test_every_parameter_is_applied_at_run_time_or_refused_as_read_only(ros, which, tmp_path):
    cmd, fqn, run_time = NODES[which]
    if which == "learner":
        from test_learner import train
        train(tmp_path / "policy.mbgw", trials=100)
        cmd = tuple(c.format(policy=tmp_path / "policy.mbgw") for c in cmd)
    p = ros.start(*cmd)
    ns, _, name = fqn.rpartition("/")
    ros.wait_node(name, ns)
    # Each service gets a fresh client and exactly one request.
    names = ros.call(ListParameters, f"{fqn}/list_parameters", ListParameters.Request()).result.names
    assert "use_sim_time" in names and len(names) > 2, names
    values = ros.call(GetParameters, f"{fqn}/get_parameters", GetParameters.Request(names=names)).values
    assert len(values) == len(names)
    req = SetParameters.Request(parameters=[Parameter(name=n, value=v) for n, v in zip(names, values)])
    results = ros.call(SetParameters, f"{fqn}/set_parameters", req).results
    refused = {n: r.reason for n, r in zip(names, results) if not r.successful}
    accepted = {n for n, r in zip(names, results) if r.successful}
    print(f"{which}: {len(names)} parameters, {len(accepted)} applied at run time, {len(refused)} read-only")
    assert "use_sim_time" in accepted
    if run_time:
        assert not refused, refused
    else:
        assert accepted == {"use_sim_time"}, accepted
        assert all("read-only" in why and n in why and "restart" in why for n, why in refused.items()), refused
    again = ros.call(GetParameters, f"{fqn}/get_parameters", GetParameters.Request(names=names)).values
    assert [str(v) for v in again] == [str(v) for v in values]
    # Every parameter is described (issue 20): its doc comment, its type, read-only exactly
    # for the ones refused above.
    ds = ros.call(DescribeParameters, f"{fqn}/describe_parameters", DescribeParameters.Request(names=names),
                  timeout=30).descriptors
    assert [d.name for d in ds] == list(names)
    bare = [d.name for d in ds if not d.description.strip()]
    assert not bare, bare
    assert [d.type for d in ds] == [v.type for v in values]
    assert {d.name for d in ds if d.read_only} == set(refused), {d.name for d in ds if d.read_only} ^ set(refused)
    ranged = [d for d in ds if d.floating_point_range or d.integer_range]
    print(f"{which}: {len(ranged)} of {len(ds)} parameters with a range")
    assert ranged or which == "learner"
    assert p.poll() is None, output(p)[-2000:]
