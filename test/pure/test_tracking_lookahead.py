"""tracking/lookahead.py against the bank's own step (MuscleBank, stepped on copies): the drive
that lands a tick's activation on a target inside the reachable range, and the one-tick force line
of an elastic tendon."""

import copy

import numpy as np

from muscle_ros.core.bank import MuscleBank
from muscle_ros.core.kernel import STATE
from muscle_ros.tracking import lookahead

DT = 1e-3
MUSCLE = {
    "model": "3b",
    "curves": "thelen2003",
    "max_isometric_force": 800.0,
    "optimal_fiber_length": 0.1,
    "tendon_slack_length": 0.25,
    "pennation_angle_at_optimal": 0.1,
}


def moving_bank():
    """Four elastic muscles after 50 ms of varied excitations and lengthening/shortening."""
    bank = MuscleBank({f"m{i}": MUSCLE for i in range(4)}, input_mode="excitation")
    lmt = bank.nominal_length() + 0.005  # the tendons taut
    bank.reset(lmt, 0.0, [0.05, 0.3, 0.6, 0.9])
    for k in range(50):
        t = k * DT
        speed = np.array([0.2, -0.3, 0.1, -0.1]) * np.cos(20 * t)
        bank.step(DT, [0.02, 0.5, 0.3, 1.0], lmt + 0.002 * np.sin(20 * t), speed)
    return bank, lmt, speed


def stepped(bank, drive, lmt, vmt):
    """The outputs of a copy of the bank after one tick of these drives (the bank unchanged)."""
    return copy.deepcopy(bank).step(DT, drive, lmt, vmt)


def test_the_drive_lands_the_tick_on_any_reachable_activation():
    bank, lmt, vmt = moving_bank()
    rows, state = bank.kernel_arrays()
    a_now = state[:, STATE.index("activation")].copy()
    low = stepped(bank, 0.0, lmt, vmt).activation  # u = min_activation
    high = stepped(bank, 1.0, lmt, vmt).activation
    assert np.all(high - low > 0.03)  # a tick's reach at 1 kHz
    landed, gaps = 0, 0
    for target in np.linspace(low, high, 41)[1:-1]:
        u = np.array([lookahead.drive_for(rows[i], a_now[i], target[i], DT, 1, low[i], high[i]) for i in range(4)])
        got = stepped(bank, u, lmt, vmt).activation
        for i in np.flatnonzero(np.abs(got - target) > 1e-9):
            # only where the bank's step jumps over the target (its substep count changes there)
            up = u.copy()
            up[i] = np.nextafter(u[i], 2.0)
            after = stepped(bank, up, lmt, vmt).activation[i]
            assert min(got[i], after) < target[i] < max(got[i], after) and abs(after - got[i]) < 1e-5
            gaps += 1
        landed += 4
    assert gaps <= 2 and landed == 156
    np.testing.assert_array_equal(
        stepped(bank, lookahead.drive_for(rows[0], a_now[0], 2.0, DT, 1, low[0], high[0]), lmt, vmt).activation[0],
        high[0],
    )


def test_the_one_tick_line_predicts_the_stepped_force():
    bank, lmt, vmt = moving_bank()
    rows, state = bank.kernel_arrays()
    a_now = state[:, STATE.index("activation")]
    row = np.zeros(len(STATE))
    low = stepped(bank, 0.0, lmt, vmt).activation
    high = stepped(bank, 1.0, lmt, vmt).activation
    for i in range(4):
        a0 = 0.5 * (low[i] + high[i])
        u0 = lookahead.drive_for(rows[i], a_now[i], a0, DT, 1, low[i], high[i])
        F0, G, a_line = lookahead.force_line(rows[i], state[i], u0, 0.0, 1.0, lmt[i], vmt[i], DT, 1, row)
        assert abs(a_line - a0) <= 1e-9 and G > 0.0, (i, F0, G)
        for a in (a0, low[i] + 0.1 * (high[i] - low[i]), high[i] - 0.1 * (high[i] - low[i])):  # a0, then a third
            drive = np.full(4, 0.5)
            drive[i] = lookahead.drive_for(rows[i], a_now[i], a, DT, 1, low[i], high[i])
            F = stepped(bank, drive, lmt, vmt).tendon_force[i]
            tolerance = 1e-9 if a == a0 else 1e-3 * MUSCLE["max_isometric_force"]  # 0.8 N
            assert abs(F0 + G * a - F) <= tolerance, (i, a, F0 + G * a, F)
