"""muscle_node as a user runs it: a separate process started with --ros-args --params-file,
driven over ROS from this test process."""

import math
import time

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from ros_harness import Driver, write_params
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from muscle_ros.core import MuscleBank

RIGID = {
    "simple": {"model": "1a", "max_isometric_force": 500.0},
    "pennate": {
        "model": "1b",
        "max_isometric_force": 800.0,
        "optimal_fiber_length": 0.08,
        "tendon_slack_length": 0.2,
        "pennation_angle_at_optimal": 0.3,
    },
    "vastus": {
        "model": "2b",
        "max_isometric_force": 2500.0,
        "optimal_fiber_length": 0.09,
        "tendon_slack_length": 0.15,
        "pennation_angle_at_optimal": 0.05,
    },
}
ELASTIC = {
    "soleus": {
        "model": "3b",
        "curves": "thelen2003",
        "max_isometric_force": 3549.0,
        "optimal_fiber_length": 0.05,
        "tendon_slack_length": 0.25,
        "pennation_angle_at_optimal": 0.436,
    },
    "short": {"model": "3a", "max_isometric_force": 1000.0, "optimal_fiber_length": 0.10, "tendon_slack_length": 0.03},
}


# Tests that compare forces with the core keep their inputs fresh for 5 s: on a loaded machine the
# test's publisher can pause longer than the default input_timeout (0.1 s), and a tick on stale
# inputs (drive 0) is what another test checks.
FRESH = 5.0  # input_timeout [s]


def test_rigid_forces_equal_the_core(ros):
    params = write_params(ros.tmp_path / "p.yaml", RIGID, input_mode="activation", input_timeout=FRESH)
    ros.start_node(params)
    d = Driver(ros, "activation")
    d.wait_connected()
    names = list(RIGID)
    a, lmt, vmt = [0.7, 0.4, 0.9], [0.3, 0.27, 0.25], [0.0, 0.1, -0.2]
    last = d.run(1.0, names, a, lmt, vmt)
    assert list(last.name) == names
    bank = MuscleBank(RIGID, input_mode="activation")
    bank.reset(lmt, vmt, a)
    expected = bank.step(1e-3, a, lmt, vmt).tendon_force  # rigid tendons: no state but activation
    np.testing.assert_allclose(last.effort, expected, rtol=1e-12)
    # muscle_state: fibre length, fibre velocity, tendon force (CEINMS convention)
    s = d.states[-1]
    out = bank.step(1e-3, a, lmt, vmt)
    np.testing.assert_allclose(s.position, out.fiber_length, rtol=1e-12)
    np.testing.assert_allclose(s.velocity, out.fiber_velocity, rtol=1e-12)
    np.testing.assert_allclose(s.effort, out.tendon_force, rtol=1e-12)


def test_elastic_forces_settle_at_the_core_equilibrium(ros):
    params = write_params(ros.tmp_path / "p.yaml", ELASTIC)
    ros.start_node(params)
    d = Driver(ros)
    d.wait_connected()
    names, u, lmt = list(ELASTIC), [0.6, 0.3], [0.30, 0.135]
    expected = MuscleBank(ELASTIC).reset(lmt, [0.0, 0.0], u).tendon_force
    deadline = time.monotonic() + 30.0  # activation settles in < 0.5 s of the node's ticks; a loaded machine runs fewer
    last = d.run(1.5, names, u, lmt, [0.0, 0.0])
    while not np.allclose(last.effort, expected, rtol=1e-6) and time.monotonic() < deadline:
        last = d.run(0.25, names, u, lmt, [0.0, 0.0])
    np.testing.assert_allclose(last.effort, expected, rtol=1e-6)
    stamp = last.header.stamp.sec + last.header.stamp.nanosec * 1e-9
    assert stamp > 0  # stamped with the tick's time


def test_integer_yaml_values_load(ros):
    text = """muscle_node:
  ros__parameters:
    rate_hz: 500
    input_timeout: 1
    muscle_names: [m]
    muscles:
      m: {model: 1a, max_isometric_force: 1000}
"""
    (ros.tmp_path / "p.yaml").write_text(text)
    ros.start_node(ros.tmp_path / "p.yaml")
    d = Driver(ros)
    d.wait_connected()
    ros.spin_until(lambda: len(d.forces) > 20, what="forces")
    client = AsyncParameterClient(ros.node, "muscle_node")
    assert client.wait_for_services(10.0)
    fut = client.get_parameters(["rate_hz", "muscles.m.max_isometric_force", "muscles.m.min_activation"])
    ros.spin_until(fut.done)
    values = [v for v in fut.result().values]
    assert values[0].type == ParameterType.PARAMETER_DOUBLE and values[0].double_value == 500.0
    assert values[1].type == ParameterType.PARAMETER_DOUBLE and values[1].double_value == 1000.0
    assert values[2].double_value == 0.01  # defaults are filled in and visible


def test_an_integer_set_at_runtime_keeps_a_double_parameter_a_double(ros):
    ros.start_node(write_params(ros.tmp_path / "p.yaml", RIGID, input_mode="activation"))
    d = Driver(ros, "activation")
    d.wait_connected()
    client = AsyncParameterClient(ros.node, "muscle_node")
    assert client.wait_for_services(10.0)
    names = ["rate_hz", "muscles.simple.max_isometric_force", "input_timeout"]
    fut = client.set_parameters([Parameter(n, value=v) for n, v in zip(names, (500, 1200, 1))])
    ros.spin_until(fut.done, what="set_parameters")
    assert all(r.successful for r in fut.result().results)
    fut = client.get_parameters(names)
    ros.spin_until(fut.done, what="get_parameters")
    values = fut.result().values
    assert [v.type for v in values] == [ParameterType.PARAMETER_DOUBLE] * 3
    assert [v.double_value for v in values] == [500.0, 1200.0, 1.0]
    effort = d.run(0.3, list(RIGID), [0.5, 0.5, 0.5], [0.3, 0.27, 0.25], [0, 0, 0]).effort[0]
    assert effort == pytest.approx(600.0, rel=1e-12)  # 1a: a F_o (Eq 1) with the new F_o


def test_invalid_parameter_file_exits_with_a_clear_error(ros):
    bad = {"m": {"model": "3b", "max_isometric_force": -1.0, "optimal_fiber_length": 0.1, "tendon_slack_length": 0.2}}
    proc = ros.start_node(write_params(ros.tmp_path / "p.yaml", bad))
    assert proc.wait(timeout=60) == 2
    log = ros.node_log()
    assert "invalid parameters" in log and "max_isometric_force = -1.0" in log and "(0, inf)" in log
    assert "Traceback" not in log


def test_set_parameters_accepted_rejected_and_atomic(ros):
    params = write_params(ros.tmp_path / "p.yaml", RIGID, input_mode="activation", input_timeout=FRESH)
    ros.start_node(params)
    d = Driver(ros, "activation")
    d.wait_connected()
    names, a, lmt = list(RIGID), [0.5, 0.5, 0.5], [0.3, 0.27, 0.25]
    before = d.run(0.3, names, a, lmt, [0, 0, 0]).effort[0]
    assert before == pytest.approx(250.0, rel=1e-12)  # 1a: a F_o (Eq 1)
    client = AsyncParameterClient(ros.node, "muscle_node")
    assert client.wait_for_services(10.0)

    def call(fut):
        ros.spin_until(fut.done, what="a parameter service")
        return fut.result().results if hasattr(fut.result(), "results") else fut.result().result

    ok = call(client.set_parameters([Parameter("muscles.simple.max_isometric_force", value=1000.0)]))
    assert ok[0].successful
    after = d.run(0.3, names, a, lmt, [0, 0, 0]).effort[0]
    assert after == pytest.approx(500.0, rel=1e-12)
    bad = call(client.set_parameters([Parameter("muscles.simple.max_isometric_force", value=-3.0)]))
    assert not bad[0].successful
    assert "simple" in bad[0].reason and "max_isometric_force = -3.0" in bad[0].reason and "(0, inf)" in bad[0].reason
    # atomically: one valid and one invalid value -> nothing changes
    res = call(
        client.set_parameters_atomically(
            [
                Parameter("muscles.simple.max_isometric_force", value=2000.0),
                Parameter("muscles.vastus.optimal_fiber_length", value=0.0),
            ]
        )
    )
    assert not res.successful and "optimal_fiber_length" in res.reason
    assert d.run(0.3, names, a, lmt, [0, 0, 0]).effort[0] == pytest.approx(500.0, rel=1e-12)
    fut = client.get_parameters(["muscles.simple.max_isometric_force"])
    ros.spin_until(fut.done)
    assert fut.result().values[0].double_value == 1000.0
    # read-only ones are refused by ROS itself, with a reason
    ro = call(client.set_parameters([Parameter("muscle_names", value=["x"])]))
    assert not ro[0].successful and "read-only" in ro[0].reason
    rate = call(client.set_parameters([Parameter("rate_hz", value=0.0)]))
    assert not rate[0].successful and "rate_hz" in rate[0].reason


def test_reset_service(ros):
    ros.start_node(write_params(ros.tmp_path / "p.yaml", ELASTIC, input_timeout=FRESH))  # a stale drive resets to 0
    d = Driver(ros)
    d.wait_connected()
    cli = ros.node.create_client(Trigger, "/muscle_node/reset")
    assert cli.wait_for_service(timeout_sec=10.0)
    high = d.run(0.3, list(ELASTIC), [1.0, 1.0], [0.30, 0.135], [0.0, 0.0]).effort[0]
    before = len(d.forces)
    fut = cli.call_async(Trigger.Request())
    d.run(0.3, list(ELASTIC), [1.0, 1.0], [0.30, 0.135], [0.0, 0.0])  # inputs stay fresh while the reset is served
    assert fut.done() and fut.result().success and "2 muscles" in fut.result().message
    # the reset restarts at da/dt = 0 (activation = the excitation, 1): the force stays where it
    # was (a restart from min_activation would drop it below half for tens of ms)
    assert len(d.forces) > before + 5
    assert min(m.effort[0] for m in d.forces[before:]) > 0.97 * high


def test_bad_messages_are_counted_and_never_reach_the_forces(ros):
    ros.start_node(
        write_params(
            ros.tmp_path / "p.yaml", RIGID, input_mode="activation", diagnostics_period=0.2, input_timeout=10.0
        )
    )
    d = Driver(ros, "activation")
    d.wait_connected()
    names, a, lmt = list(RIGID), [0.5, 0.5, 0.5], [0.3, 0.27, 0.25]
    d.run(0.3, names, a, lmt, [0, 0, 0])

    def settled():  # the good inputs reached the outputs (a loaded machine delivers them late)
        d.send(names, a, lmt, [0, 0, 0])
        f = [m.effort for m in d.forces[-3:]]
        return len(f) == 3 and np.array_equal(f[0], f[2]) and not np.array_equal(f[2], d.forces[0].effort)

    ros.spin_until(settled, what="the forces of the good inputs")
    good = d.forces[-1].effort

    def bad():
        d.send(["simple", "nobody"], [math.nan, 0.3])  # NaN rejected, unknown name rejected
        d.pub_drive.publish(JointState(name=["simple", "vastus"], position=[0.4]))  # mismatched lengths
        d.send(["pennate"], [7.0])  # clamped to 1
        d.send(["vastus"], lmt=[-1.0], vmt=[0.0])  # negative length rejected
        d.send(names, lmt=lmt, vmt=[0, 0, 0])

    ros.spin_for(0.6, bad)
    last = d.forces[-1].effort
    assert np.all(np.isfinite(last))
    assert last[0] == good[0]  # NaN held the last valid activation
    assert last[1] == pytest.approx(800.0 * good[1] / (0.5 * 800.0), rel=1e-12)  # clamped to a = 1
    assert last[2] == good[2]  # the negative length never reached the force
    keys = (
        "total_non_finite_value",
        "total_unknown_muscle_name",
        "total_mismatched_array_lengths",
        "total_excitation_clamped_to_0_1",
        "total_non_positive_length",
    )

    def counted():
        s = d.status("inputs")
        values = {} if s is None else {kv.key: int(kv.value) for kv in s.values if kv.key in keys}
        return all(values.get(k, 0) > 0 for k in keys)

    ros.spin_until(counted, what="diagnostics counting every kind of bad input")


def test_stale_inputs_relax_the_force_and_are_reported(ros):
    ros.start_node(
        write_params(ros.tmp_path / "p.yaml", {"simple": RIGID["simple"]}, input_timeout=0.2, diagnostics_period=0.2)
    )
    d = Driver(ros)
    d.wait_connected()
    high = d.run(0.5, ["simple"], [1.0], [0.3], [0.0]).effort[0]
    assert high > 0.9 * 500.0
    # excitation stops, lengths continue: excitation is taken as 0 and the force relaxes
    lengths_only = lambda: d.send(["simple"], None, [0.3], [0.0])  # noqa: E731
    # a -> min_activation at the deactivation rate (tau_deact / (0.5 + 1.5 a), 0.097 s near a = 0.01):
    # within 1 % after ~1 s of node time (waited for, not slept: a loaded machine delivers late)
    d.run(1.2, ["simple"], None, [0.3], [0.0])
    ros.spin_until(
        lambda: (lengths_only(), d.forces[-1].effort[0] < 1.01 * 0.01 * 500.0)[1], timeout_s=10.0, what="force relaxed"
    )
    assert d.forces[-1].effort[0] == pytest.approx(0.01 * 500.0, rel=1e-2)
    d.wait_status("inputs", DiagnosticStatus.WARN, lengths_only)
    # lengths stop too: ERROR; both come back: OK again, without a reset
    d.wait_status("inputs", DiagnosticStatus.ERROR)
    both = lambda: d.send(["simple"], [1.0], [0.3], [0.0])  # noqa: E731
    d.wait_status("inputs", DiagnosticStatus.OK, both)
    # the force rises again (waited for: on a loaded machine the outputs can lag by 100s of ms)
    deadline = time.monotonic() + 10.0
    while d.forces[-1].effort[0] <= 0.9 * 500.0:
        assert time.monotonic() < deadline, f"force {d.forces[-1].effort[0]} N 10 s after both inputs returned"
        ros.spin_for(0.05, both)


def test_sim_time_ticks_follow_clock(ros):
    ros.start_node(
        write_params(ros.tmp_path / "p.yaml", {"simple": RIGID["simple"]}, rate_hz=100.0, input_timeout=10.0),
        "-p",
        "use_sim_time:=true",
    )
    d = Driver(ros)
    clock = ros.node.create_publisher(Clock, "/clock", 10)
    d.wait_connected(ticking=False)
    ros.spin_until(lambda: clock.get_subscription_count() > 0, what="/clock subscriber")
    t = [1000.0]

    def advance():
        t[0] += 0.001
        sec = int(t[0])
        clock.publish(Clock(clock=Time(sec=sec, nanosec=int(round((t[0] - sec) * 1e9)))))
        d.send(["simple"], [0.5], [0.3], [0.0])

    ros.spin_for(1.5, advance)
    assert len(d.forces) > 10
    stamps = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in d.forces])
    assert np.all((stamps >= 1000.0) & (stamps <= t[0] + 1e-9))  # stamped in sim time
    steps = np.diff(stamps)
    assert np.median(steps) == pytest.approx(0.01, abs=1e-6)  # 100 Hz of sim time
    n = len(d.forces)
    ros.spin_for(0.5)  # the clock stops: no ticks
    assert len(d.forces) <= n + 1
