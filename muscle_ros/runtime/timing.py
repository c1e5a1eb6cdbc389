"""muscle_node's tick timing for the diagnostics (no ROS here): per tick, how late it started on its
timer's schedule (scheduling), how long its callback took (wall time and CPU time: the node's own
work) and the interval since the previous tick, kept in ring buffers and summarised once per
diagnostics period, with the reading that tells load from fault.

A tick is *slow* when its callback takes longer than the period (*heavy* when its CPU time alone
does: the node's own work; else it was preempted), *late* when it starts more than half a period
after the slot it was due at; either is an overrun. A heavy tick always warns; overruns of the
scheduling alone (late or preempted ticks) warn when they are more than SCHEDULING_TOLERANCE of
the period's ticks: a general-purpose kernel delays a wake-up now and then even on an idle
machine (the model-free floor of bench/bench_node.py has as many late ticks as the node).
"""

from __future__ import annotations

import numpy as np

CAPACITY = 16384  # ticks kept per period (the newest ones): 1.6 s at 10 kHz
SCHEDULING_TOLERANCE = 0.01  # late or preempted ticks (none heavy) up to this fraction of a period's: no warning


class TimingStats:
    """Tick timings of the current diagnostics period (see the module docstring)."""

    def __init__(self, capacity: int = CAPACITY):
        self.overruns_total = 0
        self._capacity = capacity
        self._columns = np.zeros((4, capacity))  # per tick: interval, lateness (NaN: unknown), wall and CPU time [s]
        self._interval, self._lateness, self._compute, self._cpu = self._columns
        self._clear()

    def _clear(self):
        self.ticks = self.slow = self.heavy = self.late = self.overruns = 0

    def record(self, interval_s, lateness_s, compute_s, cpu_s, period_s) -> None:
        """One tick: interval since the previous tick's start (None for the first), lateness of its
        start after its scheduled slot (None when unknown), its callback's wall and CPU time [s]."""
        i = self.ticks % self._capacity
        self._interval[i] = np.nan if interval_s is None else interval_s
        self._lateness[i] = np.nan if lateness_s is None else lateness_s
        self._compute[i] = compute_s
        self._cpu[i] = cpu_s
        self.ticks += 1
        slow = compute_s > period_s
        late = lateness_s is not None and lateness_s > 0.5 * period_s
        if slow or late:
            self.slow += slow
            self.heavy += slow and cpu_s > period_s
            self.late += late
            self.overruns += 1
            self.overruns_total += 1

    def take(self, period_s: float) -> dict:
        """Summary of the period (times of its newest `capacity` ticks), then start a new one."""
        n = min(self.ticks, self._capacity)
        columns = self._columns[:, :n]
        interval, lateness, compute, cpu = (percentiles(column, (50, 99)) for column in columns)
        intervals = columns[0][np.isfinite(columns[0])]
        summary = {
            "ticks": self.ticks,
            "period_us": period_s * 1e6,
            "compute_p50_us": compute[0] * 1e6,
            "compute_p99_us": compute[1] * 1e6,
            "cpu_p99_us": cpu[1] * 1e6,
            "lateness_p50_ms": lateness[0] * 1e3,
            "lateness_p99_ms": lateness[1] * 1e3,
            "achieved_rate_hz": 1.0 / intervals.mean() if intervals.size else 0.0,
            "interval_p50_ms": interval[0] * 1e3,
            "interval_p99_ms": interval[1] * 1e3,
            "slow_ticks": self.slow,
            "heavy_ticks": self.heavy,
            "late_ticks": self.late,
            "overruns": self.overruns,
            "overruns_total": self.overruns_total,
        }
        self._clear()
        return summary


def percentiles(values, q) -> list:
    """The q-th percentiles of the finite `values` (zeros when there are none), interpolated
    linearly between the closest ranks as numpy.percentile does, at a fifth of its cost: the
    diagnostics callback runs between two ticks."""
    ordered = np.sort(values[np.isfinite(values)])
    if not ordered.size:
        return [0.0] * len(q)
    return np.interp(np.asarray(q, float) * ((ordered.size - 1) / 100), np.arange(ordered.size), ordered).tolist()


def diagnose(summary: dict, sim_time: bool = False) -> tuple[bool, str]:
    """(whether to warn, the message) for a take() summary: which of the node's own work and the
    scheduling made the overruns (sim_time: the node's clock is /clock, whose steps start ticks)."""
    s = summary
    if not s["overruns"]:
        return False, "on time"
    if not s["heavy_ticks"] and s["overruns"] <= SCHEDULING_TOLERANCE * s["ticks"]:
        return False, (
            f"on time but for {s['overruns']} of {s['ticks']} ticks late or preempted (within the "
            f"{100 * SCHEDULING_TOLERANCE:g} % of the machine's scheduling tolerated)"
        )
    period, compute = s["period_us"], s["compute_p99_us"]
    heavy, preempted, parts = s["heavy_ticks"], s["slow_ticks"] - s["heavy_ticks"], []
    if heavy:
        what = (
            f"compute p99 {compute:.0f} µs exceeds the period {period:.0f} µs"
            if compute > period
            else f"{_ticks(heavy)} computed longer than the period {period:.0f} µs (compute p99 {compute:.0f} µs)"
        )
        parts.append(
            f"{what}: the node's own work is too much for this machine (fewer muscles per node, "
            "publish_details: false, or a lower rate_hz)"
        )
    if preempted:
        parts.append(
            f"{_ticks(preempted)} took longer than the period {period:.0f} µs in wall time but not in CPU time "
            f"(CPU p99 {s['cpu_p99_us']:.0f} µs): the node was preempted, the machine is busy"
        )
    if s["late_ticks"]:
        parts.append(
            f"ticks start late (p99 {s['lateness_p99_ms']:.2f} ms, {_ticks(s['late_ticks'])} more than half a period "
            f"late): the machine is busy or the executor is shared (compute p99 {compute:.0f} µs of the "
            f"{period:.0f} µs period)"
        )
        if sim_time:
            parts[-1] += "; with use_sim_time ticks wait for /clock: a /clock coarser than the period starts them late"
    return True, f"{s['overruns']} overruns: " + "; ".join(parts)


def _ticks(n: int) -> str:
    return f"{n} tick{'' if n == 1 else 's'}"
