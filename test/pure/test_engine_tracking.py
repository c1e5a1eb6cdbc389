"""The engine's tracking modes (runtime/tracking_mode.py): each tick solves the activations the bank
will have after its step (checked against copies of the bank stepped independently) and lands on
them, a stale or missing reference falls back to open loop (0 for the predicted muscles), bad
inputs never leave [0, 1], and the parameters are checked."""

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.optimize import lsq_linear

from muscle_ros.core import ParameterError
from muscle_ros.runtime import input_rules
from muscle_ros.runtime.engine import Engine
from muscle_ros.runtime.node_parameters import NODE_PARAMETERS, apply_changes, check_node_value

ROOT = Path(__file__).resolve().parents[2]
GEOMETRY = ROOT / "config" / "geometry" / "gait10dof18musc.npz"
EVERY = yaml.safe_load((ROOT / "config" / "lower_limb.yaml").read_text())["/**"]["ros__parameters"]["muscles"]
NAMES = ["hamstrings_r", "bifemsh_r", "glut_max_r", "iliopsoas_r", "rect_fem_r", "vasti_r", "gastroc_r", "soleus_r"]
MUSCLES = {m: EVERY[m] for m in NAMES}
PREDICTED = ["glut_max_r", "iliopsoas_r"]
SIGN = {"knee_angle_r": -1.0}  # the driver's knee is the model's negated
COORDINATES = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
MS = 1_000_000


def settings(mode="hybrid", **changes):
    s = {name: check_node_value(name, default) for name, (default, _, _) in NODE_PARAMETERS.items()}
    s.update({"geometry.file": str(GEOMETRY), "mode": mode, "tracking.predicted_muscles": PREDICTED, **changes})
    return s


def engine(mode="hybrid", **changes):
    return Engine.from_settings(MUSCLES, settings(mode, **changes), {"sign": SIGN, "offset": {}})


def inputs(e, k, reference=True, drive=0.3):
    """Joint states, drives and (optionally) the reference of tick k, received at its time."""
    now = k * MS
    t = k * 1e-3
    e.on_joint_states(COORDINATES, [0.3 + 0.2 * np.sin(3 * t), 0.6, 0.1 * np.cos(2 * t)], [0.6, 0.0, -0.2], 0, now)
    tracked = [m for m in NAMES if m not in PREDICTED]
    e.on_drive(tracked, [drive + 0.1 * np.sin(5 * t + i) for i in range(len(tracked))], now)
    if reference:
        e.on_reference(COORDINATES, [15.0 + 5 * np.sin(4 * t), 30.0, -25.0], now)
    return now


def _one_tick_problem(bank, dt, lmt, vmt, start, held):
    """The tick's program from copies of the bank stepped by dt: each muscle's reachable
    activations, its EMG target, and its force line through the one-tick predictions of the last
    tick's drives `start` (kept in [min_activation, 1], below which every drive lands on the same
    activation) and start + 0.01 (start - 0.01 above 0.99), the secant lookahead.py poses."""

    def step(drive):
        return copy.deepcopy(bank).step(dt, drive, lmt, vmt)

    u0 = np.clip(start, 0.01, 1.0)  # min_activation 0.01 in config/lower_limb.yaml
    u1 = np.where(u0 + 0.01 <= 1.0, u0 + 0.01, u0 - 0.01)
    out0, out1 = step(u0), step(u1)
    G = (out1.tendon_force - out0.tendon_force) / (out1.activation - out0.activation)
    low, high = step(0.0).activation, step(1.0).activation
    return low, high, step(held).activation, out0.tendon_force - G * out0.activation, G


def test_each_tick_solves_the_next_ticks_activations_and_lands_on_them():
    e = engine(**{"tracking.one_tick_ahead": True})
    tracked = ~np.isin(NAMES, PREDICTED)
    sign = np.array([SIGN.get(c, 1.0) for c in e.joints.names])
    beta = 1000.0  # the node's default weights: alpha 1, beta 1000, gamma 1
    move = 100.0  # lookahead.MOVE_WEIGHT: each activation's move over the tick
    inside = 0
    for k in range(1, 30):
        before = copy.deepcopy(e)
        tick = e.tick(inputs(e, k), 1e-3)
        if k == 1:  # the first inputs reset the bank inside the tick
            continue
        reference = sign * np.array([15.0 + 5 * np.sin(4 * k * 1e-3), 30.0, -25.0, 0, 0, 0])
        start = before.tracking.tracker.drive
        low, high, emg, F0, G = _one_tick_problem(before.bank, 1e-3, e.lmt, e.joints.vmt, start, e.drive)
        arms = e.joints.moment_arms * G[:, None]
        now = before.bank.state()
        a_now = np.array([now[m]["activation"] for m in NAMES])
        n = len(NAMES)
        A = np.vstack([arms.T, np.sqrt(beta) * np.diag(tracked * 1.0), np.eye(n), np.sqrt(move) * np.eye(n)])
        b = np.concatenate(
            [reference - e.joints.moment_arms.T @ F0, np.sqrt(beta) * emg * tracked, np.zeros(n), np.sqrt(move) * a_now]
        )
        expected = lsq_linear(A, b, bounds=(low, high), method="bvls", tol=1e-14).x
        solved = e.tracking.tracker.activation
        np.testing.assert_allclose(solved, expected, rtol=0, atol=1e-7)
        free = (solved > low + 1e-12) & (solved < high - 1e-12)
        np.testing.assert_allclose(tick.outputs.activation[free], solved[free], rtol=0, atol=1e-9)
        np.testing.assert_array_equal(e.tracking.residual, sign * reference - tick.joint_torque)
        inside += free.sum()
    assert inside > 28  # solved muscles inside their reach, not only at its ends
    glut_max, iliopsoas = (tick.drive_used[NAMES.index(m)] for m in PREDICTED)
    assert iliopsoas > 0.05 and glut_max == 0.01  # the predicted hip flexor carries the flexion moment
    assert e.tracking.stats.take()["solved_ticks"] == 29


def held_inputs_drives(e, ticks=1500):
    """The drives of `ticks` ticks at a held pose, excitation and reference (a steady state)."""
    tracked = [m for m in NAMES if m not in PREDICTED]
    used = []
    for k in range(1, ticks + 1):
        now = k * MS
        e.on_joint_states(COORDINATES, [0.3, 0.6, 0.1], [0.0] * 3, 0, now)
        e.on_drive(tracked, [0.3] * len(tracked), now)
        e.on_reference(COORDINATES, [20.0, 30.0, -15.0], now)
        used.append(e.tick(now, 1e-3).drive_used.copy())
    return np.array(used)


def test_one_tick_ahead_excitations_do_not_chatter_between_their_bounds(monkeypatch):
    """Solved a tick ahead with the elastic tendons' weak one-tick response, an undamped solve
    drives the muscles bang-bang between min_activation and 1 at a held pose; the penalty on each
    activation's move over the tick (lookahead.MOVE_WEIGHT) cuts the ripple to a third or less
    (it does not remove it: docs/tracking.md); the frame as it stands (the default) holds still."""
    from muscle_ros.tracking import lookahead

    ripple = held_inputs_drives(engine(**{"tracking.one_tick_ahead": True}))[-500:].std(axis=0).max()
    monkeypatch.setattr(lookahead, "MOVE_WEIGHT", 0.0)
    undamped = held_inputs_drives(engine(**{"tracking.one_tick_ahead": True}))[-500:].std(axis=0).max()
    plain = held_inputs_drives(engine())[-500:].std(axis=0).max()
    assert undamped > 0.3 and ripple < 0.12 and plain < 1e-6, (undamped, ripple, plain)


def test_a_stale_or_missing_reference_falls_back_to_open_loop():
    e = engine(input_timeout=0.01)
    predicted = np.isin(NAMES, PREDICTED)
    tick = e.tick(inputs(e, 1, reference=False), 1e-3)
    assert not e.tracking.fresh
    np.testing.assert_array_equal(tick.drive_used[~predicted], e.drive[~predicted])
    assert np.all(tick.drive_used[predicted] == 0.0)
    for k in range(2, 10):
        tick = e.tick(inputs(e, k), 1e-3)
    assert e.tracking.fresh and np.any(tick.drive_used[~predicted] != e.drive[~predicted])
    for k in range(10, 40):  # no reference for 30 ms: older than input_timeout
        tick = e.tick(inputs(e, k, reference=False), 1e-3)
    assert not e.tracking.fresh
    np.testing.assert_array_equal(tick.drive_used[~predicted], e.drive[~predicted])
    assert np.all(tick.drive_used[predicted] == 0.0)
    stats = e.tracking.stats.take()
    assert stats["fallback_ticks"] == 1 + 20 and stats["solved_ticks"] == 8 + 10


def test_bad_references_are_counted_and_never_leave_the_box():
    e = engine()
    for k in range(1, 5):
        tick = e.tick(inputs(e, k), 1e-3)
    before = e.tracking.reference.copy()
    e.on_reference(["hip_flexion_r", "knee_angle_r"], [np.nan, np.inf], 5 * MS)
    e.on_reference(["hip_flexion_r"], [1.0, 2.0], 5 * MS)  # two values for one name
    e.on_reference(["wrist"], [1.0], 5 * MS)
    np.testing.assert_array_equal(e.tracking.reference, before)
    assert e.counts[input_rules.NON_FINITE] == 2 and e.counts[input_rules.MISMATCHED_LENGTHS] == 1
    e.on_reference(COORDINATES, [1e9, -1e9, 1e9], 5 * MS)  # far beyond what the muscles give
    tick = e.tick(5 * MS, 1e-3)
    used = tick.drive_used
    assert np.all(np.isfinite(used)) and np.all((used >= 0) & (used <= 1))
    assert np.all(np.isfinite(tick.outputs.tendon_force)) and np.all(np.isfinite(e.tracking.residual))


def test_by_default_the_frame_as_it_stands_is_the_drive_and_one_tick_ahead_switches_at_runtime():
    e = engine()  # tracking.one_tick_ahead false
    frame_solver = copy.deepcopy(e.tracking.tracker)  # the same frame problems, solved apart, warm-started alike
    for k in range(1, 20):
        tick = e.tick(inputs(e, k), 1e-3)
        a = frame_solver.solve(e.lmt, e.joints.vmt, e.joints.moment_arms, e.tracking.reference, e.drive)[0]
        np.testing.assert_allclose(tick.drive_used, np.clip(a, 0, 1), rtol=0, atol=1e-9)
    apply_changes(e, settings(), {"tracking.one_tick_ahead": True})
    tick = e.tick(inputs(e, 20), 1e-3)
    np.testing.assert_array_equal(tick.drive_used, e.tracking.tracker.drive)  # solve_tick's drives
    a = frame_solver.solve(e.lmt, e.joints.vmt, e.joints.moment_arms, e.tracking.reference, e.drive)[0]
    assert np.abs(tick.drive_used - a).max() > 1e-3  # one tick ahead: other drives than the frame's
    with pytest.raises(ParameterError, match="true or false"):
        apply_changes(e, settings(), {"tracking.one_tick_ahead": 1})


def test_static_optimization_and_emg_assisted_roles():
    so = engine("static_optimization")
    assert so.tracking.predicted.all()
    tick = so.tick(inputs(so, 1, drive=0.0), 1e-3)
    assert tick.drive_used.max() > 0.01  # every muscle solved, none with an input
    ea = engine("emg_assisted")
    tick = ea.tick(inputs(ea, 1), 1e-3)
    fixed = np.isin(NAMES, PREDICTED)
    assert not ea.tracking.predicted.any() and np.all(tick.drive_used[fixed] == 0.0)  # kept at their (no) input


def test_open_loop_has_no_tracking():
    e = Engine.from_settings(MUSCLES, settings("open_loop"))
    assert e.tracking is None and e.tick(MS, 1e-3).drive_used is None


def test_parameters_are_checked():
    with pytest.raises(ParameterError, match="needs geometry.file"):
        Engine.from_settings(MUSCLES, settings("hybrid", **{"geometry.file": ""}))
    with pytest.raises(ParameterError, match="predicted_muscles"):
        engine(**{"tracking.predicted_muscles": ["nobody"]})
    with pytest.raises(ParameterError, match="not one of"):
        check_node_value("mode", "closed_loop")
    with pytest.raises(ParameterError, match="tracking.gamma"):
        check_node_value("tracking.gamma", 0.0)
    with pytest.raises(ParameterError, match="tracking.beta"):
        check_node_value("tracking.beta", -1.0)
    assert check_node_value("tracking.predicted_muscles", [""]) == []


def test_weights_and_muscles_change_at_runtime():
    e = engine()
    s = settings()
    apply_changes(e, s, {"tracking.beta": 5.0, "tracking.alpha": 2})
    w = e.tracking.tracker.weights
    assert w.beta == 5.0 and np.all(w.alpha == 2.0) and s["tracking.alpha"] == 2.0
    with pytest.raises(ParameterError):
        apply_changes(e, s, {"tracking.gamma": -1.0})
    assert w.gamma == 1.0
    apply_changes(e, s, {"muscles.iliopsoas_r.max_isometric_force": 2000.0})  # reaches the solve's forces
    np.testing.assert_array_equal(e.tracking.tracker.rows, e.bank._rows)


@pytest.mark.parametrize("mode", ["hybrid", "emg_assisted"])
def test_a_lower_solver_rate_holds_the_solved_drives_between_solves(mode):
    """tracking.solve_every = 3: one tick in three solves (each solution the frame solver's, warm
    started alike), the two between hold its drives (a fixed muscle follows its input), the first
    fresh tick after a fallback solves, and the period's statistics count both."""
    e = engine(mode, input_timeout=0.01, **{"tracking.solve_every": 3})
    frame_solver = copy.deepcopy(e.tracking.tracker)
    fixed = e.tracking.fixed
    assert fixed.any() == (mode == "emg_assisted")
    solved_at, last = [], None
    for k in range(1, 20):
        tick = e.tick(inputs(e, k), 1e-3)
        if e.tracking.solved:
            solved_at.append(k)
            a = frame_solver.solve(e.lmt, e.joints.vmt, e.joints.moment_arms, e.tracking.reference, e.drive)[0]
            np.testing.assert_allclose(tick.drive_used[~fixed], np.clip(a, 0, 1)[~fixed], rtol=0, atol=1e-9)
        else:
            np.testing.assert_array_equal(tick.drive_used[~fixed], last[~fixed])
        np.testing.assert_array_equal(tick.drive_used[fixed], e.drive[fixed])
        last = tick.drive_used.copy()
    assert solved_at == [1, 4, 7, 10, 13, 16, 19]
    for k in range(20, 140):  # no reference after tick 19: fresh to tick 29 (solves at 22, 25, 28), then stale
        e.tick(inputs(e, k, reference=False), 1e-3)
    assert not e.tracking.fresh
    e.tick(inputs(e, 140), 1e-3)
    assert e.tracking.solved  # at once, not at the old phase
    stats = e.tracking.stats.take()
    assert (stats["solved_ticks"], stats["held_ticks"], stats["fallback_ticks"]) == (7 + 3 + 1, 12 + 7, 110)
    apply_changes(e, settings(mode), {"tracking.solve_every": 1})
    for k in range(141, 144):
        e.tick(inputs(e, k), 1e-3)
        assert e.tracking.solved


def test_the_solver_rate_is_checked():
    for bad in (0, 1001, 2.0, True):
        with pytest.raises(ParameterError, match="tracking.solve_every"):
            check_node_value("tracking.solve_every", bad)
    e = engine()
    with pytest.raises(ParameterError, match="tracking.solve_every"):
        e.tracking.set_solve_every(0)
    assert e.tracking.solve_every == 1
