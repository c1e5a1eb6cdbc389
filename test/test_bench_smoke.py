"""bench/bench_core.py runs (--quick) and reports a finite, positive figure for every model."""
import json
import math
import os
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = {"1a", "1b", "2a", "2b", "3a", "3b"}


def test_bench_quick_json(tmp_path):
    out = tmp_path / "bench.json"
    run = subprocess.run([sys.executable, os.path.join(ROOT, "bench", "bench_core.py"), "--quick", "--json", str(out)],
                         capture_output=True, text=True, timeout=300, cwd=ROOT)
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
