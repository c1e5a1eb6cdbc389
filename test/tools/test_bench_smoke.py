"""The benchmark scripts run (--quick) and report finite, positive figures (no timing asserted)."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODELS = {"1a", "1b", "2a", "2b", "3a", "3b"}


@pytest.mark.slow
def test_bench_quick_json(tmp_path):
    out = tmp_path / "bench.json"
    run = subprocess.run(
        [sys.executable, os.path.join(ROOT, "bench", "bench_core.py"), "--quick", "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert run.returncode == 0, run.stderr
    assert "| model |" in run.stdout  # the markdown table
    data = json.loads(out.read_text())
    assert data["machine"]["numpy"] == np.__version__ and data["machine"]["cpu"]
    results = data["results"]
    assert {r["model"] for r in results if r["curves"] == "anderson2007"} == MODELS
    for r in results:
        for key in ("min_us", "median_us", "max_us", "muscle_steps_per_s"):
            assert math.isfinite(r[key]) and r[key] > 0, (r, key)
        assert r["min_us"] <= r["median_us"] <= r["max_us"]


@pytest.mark.ros
@pytest.mark.slow
def test_node_and_memory_benchmarks_run(tmp_path):
    """bench_node.py / bench_memory.py --quick: three processes, figures present."""
    for script, key in (("bench_node.py", "node"), ("bench_memory.py", "memory")):
        out = tmp_path / f"{script}.json"
        subprocess.run(
            [
                "timeout",
                "-k",
                "5",
                "300",
                sys.executable,
                os.path.join(ROOT, "bench", script),
                "--quick",
                "--json",
                str(out),
            ],
            check=True,
            capture_output=True,
            cwd=ROOT,
        )
        rows = json.loads(out.read_text())[key]
        assert rows and all(math.isfinite(r["rss_end_mb"]) and r["rss_end_mb"] > 0 for r in rows)
        if key == "node":  # the node and its floor, both with exact latencies from the probe
            assert [r["process"] for r in rows] == ["muscle_node", "floor"]
            assert all(r["ticks_received"] > 0 and r["latency_p50_ms"] is not None for r in rows)


@pytest.mark.ros
@pytest.mark.slow
def test_tracking_node_benchmark_runs():
    """bench_node_tracking.py: the node in hybrid mode and in open loop, both ticking, the hybrid one
    solving (its tracking status: ticks solved, none fallen back in the measured period)."""
    script = os.path.join(ROOT, "bench", "bench_node_tracking.py")
    cmd = ["timeout", "-k", "5", "300", sys.executable, script, "--duration", "2.5", "--repeats", "1"]
    run = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT)
    cells = [line.split("|")[1:5] for line in run.stdout.splitlines() if line.startswith("| ")]
    rows = {c[0].strip(): c[1:] for c in cells}
    hybrid, open_loop = (float(v) for v in rows["tendon_force received [Hz]"][:2])
    assert hybrid > 100 and open_loop > 100
    assert all(float(v) > 0 for v in rows["CPU [% of a core]"][:2])
    solved = run.stdout.split("last status period: ")[1].split(" ticks solved, ")
    assert int(solved[0]) > 0 and solved[1].startswith("0 held, 0 fallen back")  # solve_every 1: none held


@pytest.mark.slow
def test_recorder_benchmark_runs():
    """bench_recorder.py --quick: the floor and both hand-offs measured, nothing dropped."""
    script = os.path.join(ROOT, "bench", "bench_recorder.py")
    cmd = ["timeout", "-k", "5", "300", sys.executable, script, "--quick", "--seconds", "1"]
    run = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT)
    rows = {c[1].strip(): c[2:] for c in (line.split("|") for line in run.stdout.splitlines()) if len(c) > 7}
    for recording in ("off (floor)", "on, one hand-off a tick", "on, per message"):
        cpu, dropped = float(rows[recording][0]), int(rows[recording][5])
        assert cpu > 0 and dropped == 0, (recording, rows[recording])
