"""muscle_node's tick timing (runtime/timing.py, no ROS): compute time and scheduling lateness
summarised apart, and the diagnosis says which of the two made the overruns."""

import numpy as np
import pytest

from muscle_ros.runtime.timing import TimingStats, diagnose, percentiles

PERIOD = 1e-3  # [s]


def run(stats, ticks, lateness, compute, cpu):
    for k in range(ticks):
        stats.record(None if k == 0 else PERIOD, lateness(k), compute(k), cpu(k), PERIOD)
    return stats.take(PERIOD)


def test_on_time():
    s = run(TimingStats(), 1000, lambda k: 50e-6, lambda k: 100e-6 + 1e-7 * (k % 10), lambda k: 90e-6)
    assert diagnose(s) == (False, "on time")
    assert s["ticks"] == 1000 and s["overruns"] == 0 and s["period_us"] == 1000.0
    assert 100.0 <= s["compute_p50_us"] <= s["compute_p99_us"] <= 101.0
    assert s["lateness_p50_ms"] == pytest.approx(0.05) and s["lateness_p99_ms"] == pytest.approx(0.05)
    assert s["achieved_rate_hz"] == pytest.approx(1000.0)


def test_slow_node_is_told_apart_from_a_busy_machine():
    slow = run(TimingStats(), 1000, lambda k: 50e-6, lambda k: 1.5e-3 if k % 20 == 0 else 0.2e-3, lambda k: 1.4e-3)
    warn, message = diagnose(slow)
    assert warn and slow["slow_ticks"] == slow["heavy_ticks"] == 50 and slow["late_ticks"] == 0
    assert message.startswith("50 overruns: compute p99 1500 µs exceeds the period 1000 µs: the node's own work")
    assert "preempted" not in message and "late" not in message
    rare = run(TimingStats(), 1000, lambda k: 50e-6, lambda k: 1.5e-3 if k == 7 else 0.2e-3, lambda k: 1.4e-3)
    warn, message = diagnose(rare)
    assert warn and message.startswith("1 overruns: 1 tick computed longer than the period 1000 µs (compute p99 200")
    preempted = run(TimingStats(), 1000, lambda k: 50e-6, lambda k: 1.5e-3 if k % 20 == 0 else 0.2e-3, lambda k: 0.2e-3)
    warn, message = diagnose(preempted)
    assert warn and preempted["slow_ticks"] == 50 and preempted["heavy_ticks"] == 0
    assert "50 ticks took longer than the period 1000 µs in wall time but not in CPU time" in message
    assert "the node was preempted, the machine is busy" in message and "own work" not in message
    late = run(TimingStats(), 1000, lambda k: 3e-3 if k % 20 == 0 else 50e-6, lambda k: 0.2e-3, lambda k: 0.2e-3)
    warn, message = diagnose(late)
    assert warn and late["slow_ticks"] == 0 and late["late_ticks"] == 50
    assert message == (
        "50 overruns: ticks start late (p99 3.00 ms, 50 ticks more than half a period late): the machine is busy or "
        "the executor is shared (compute p99 200 µs of the 1000 µs period)"
    )
    assert diagnose(late, sim_time=True)[1].endswith("a /clock coarser than the period starts them late")
    assert "/clock" not in diagnose(slow, sim_time=True)[1]


def test_a_few_late_ticks_are_the_machine_s_scheduling_and_do_not_warn():
    """Up to 1 % of a period's ticks late or preempted, none heavy: OK, the count in the message;
    one more, or a single heavy tick among them, warns."""
    few = run(TimingStats(), 1000, lambda k: 3e-3 if k % 100 == 0 else 50e-6, lambda k: 0.2e-3, lambda k: 0.2e-3)
    warn, message = diagnose(few)
    assert not warn and few["late_ticks"] == few["overruns"] == 10
    assert (
        message
        == "on time but for 10 of 1000 ticks late or preempted (within the 1 % of the machine's scheduling tolerated)"
    )
    late = lambda k: 3e-3 if k % 100 == 0 or k == 1 else 50e-6  # noqa: E731
    assert diagnose(run(TimingStats(), 1000, late, lambda k: 0.2e-3, lambda k: 0.2e-3))[0]  # 11 of 1000
    heavy = run(TimingStats(), 1000, lambda k: 50e-6, lambda k: 1.5e-3 if k == 7 else 0.2e-3, lambda k: 1.4e-3)
    assert heavy["overruns"] == 1 and diagnose(heavy)[0]


def test_periods_are_apart_and_the_ring_keeps_the_newest():
    stats = TimingStats(capacity=100)
    run(stats, 10, lambda k: 5e-3, lambda k: 2e-3, lambda k: 2e-3)
    s = run(stats, 250, lambda k: None, lambda k: 1e-4 * (k >= 150), lambda k: 0.0)
    assert s["ticks"] == 250 and s["overruns"] == 0 and s["overruns_total"] == 10
    assert s["compute_p50_us"] == s["compute_p99_us"] == 100.0  # the newest 100 ticks
    assert s["lateness_p99_ms"] == 0.0  # no lateness known
    assert np.isfinite(list(s.values())).all()


def testpercentiles_are_numpys_of_the_finite_values():
    """The summary's percentiles: numpy.percentile's (linear between the closest ranks) of the
    finite values; none finite gives zeros."""
    rng = np.random.default_rng(3)
    for size in (1, 2, 7, 1000):
        values = rng.exponential(1e-4, size)
        with_unknown = np.concatenate([values, [np.nan, np.nan]])
        expected = np.percentile(values, (50, 99))
        assert percentiles(with_unknown, (50, 99)) == pytest.approx(expected, rel=1e-12, abs=0)
    assert percentiles(np.array([np.nan]), (50, 99)) == [0.0, 0.0]
