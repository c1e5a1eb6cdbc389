#!/usr/bin/env python3
"""Run every benchmark in bench/ and write one report, and the manual's performance tables (`make bench`).

    python bench/run_all.py [--quick] [--only NAME,...] [--report FILE.md] [--json FILE.json] [--docs DIR]

Runs each script of BENCHMARKS that exists as a subprocess of this Python, from the repository
root, with its arguments (its quick ones with --quick) and `--json FILE` where it takes one (FILE
next to the JSON report: bench/results/<script>.json by default), printing its output as it runs;
missing scripts are skipped with a note. Writes a markdown report (default
bench/results/report.md) and a JSON file (default bench/results/report.json) with the command,
date, CPU, core count, load average, numpy and Python versions, and per benchmark its command,
status, wall time, printed tables, its JSON, and every figure it reports as min / median / max.
With --docs DIR (`make bench`: docs/performance/generated) each benchmark's figures also go to
DIR/<script>.md, the page the manual includes: the command, date, machine, load average before and
after, and the tables the benchmark printed (its lines beginning with `|`; a benchmark that prints
no table gets its `name: value` summary lines as one). Exits 1 if a benchmark failed.
"""

from __future__ import annotations

import argparse
import ast
import datetime
import json
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from bench_core import cpu_model  # noqa: E402

GEOMETRY = "config/geometry/gait10dof18musc.npz"
# script: (arguments, arguments with --quick, takes --json FILE)
BENCHMARKS = {
    "bench_core.py": ([], ["--quick"], True),
    "profile_core.py": (["--sizes", "100,1000"], ["--sizes", "100"], False),
    "bench_opensim.py": ([], ["--quick"], True),
    "bench_mujoco.py": ([], ["--quick"], True),
    "bench_geometry.py": (
        [GEOMETRY, "--opensim", "test/data/opensim-models/gait10dof18musc.osim"],
        [GEOMETRY, "--poses", "200", "--repeats", "3"],
        True,
    ),
    "bench_startup.py": ([], ["--repeats", "1"], True),
    "bench_node.py": ([], ["--quick"], True),
    "bench_node_tick.py": ([], ["--ticks", "1000", "--repeats", "3"], True),
    "bench_emg.py": ([], ["--calls", "2000"], True),
    "bench_emg_node.py": ([], ["--duration", "5"], True),
    "bag_data_rate.py": ([], ["--muscles", "1,10", "--duration", "1"], True),
    "bench_replay.py": ([], ["--quick"], True),
    "bench_memory.py": ([], ["--quick"], True),
    "soak.py": ([], ["--quick"], True),
    "bench_batch.py": ([], ["--quick"], True),
    "bench_calibration.py": ([], ["--quick"], True),
    "bench_recorder.py": ([], ["--quick"], True),
    "bench_tracking_tick.py": ([], ["--seconds", "2", "--repeats", "1"], False),
    "bench_node_tracking.py": ([], ["--duration", "3", "--repeats", "1"], False),
    "bench_static_optimization.py": ([], ["--end", "10.5", "--repeats", "3"], False),
}
SCRIPTS = tuple(BENCHMARKS)
NOT_IDENTIFYING = ("steps", "repeats", "outputs")  # integers that describe a run, not name a figure


def figures(node, where=()):
    """Every min / median / max triple in a benchmark's JSON (keys min_X, median_X, max_X of one
    object), as rows {where, figure: X, min, median, max}; `where` names the enclosing records by their
    string and integer fields and the keys leading to them."""
    rows = []
    if isinstance(node, list):
        for item in node:
            rows += figures(item, where)
    elif isinstance(node, dict):
        ids = [
            f"{k}={v}"
            for k, v in node.items()
            if isinstance(v, (str, int))
            and not isinstance(v, bool)
            and k not in NOT_IDENTIFYING
            and not k.startswith(("min_", "median_", "max_"))
        ]
        here = where + tuple(ids)
        for key in node:
            suffix = key[len("median_") :] if key.startswith("median_") else None
            if suffix and f"min_{suffix}" in node and f"max_{suffix}" in node:
                rows.append(
                    {
                        "where": " ".join(here),
                        "figure": suffix,
                        "min": node[f"min_{suffix}"],
                        "median": node[key],
                        "max": node[f"max_{suffix}"],
                    }
                )
        for key, value in node.items():
            if key != "machine" and isinstance(value, (dict, list)):
                rows += figures(value, here + (key,))
    return rows


def run(script, quick, outdir):
    """Run one benchmark script (its JSON written to outdir); returns its entry of the report."""
    json_path = os.path.join(outdir, script.replace(".py", ".json"))
    if os.path.exists(json_path):
        os.remove(json_path)  # a stale file from an earlier run must not pass for this run's
    shown = os.path.relpath(json_path, ROOT) if json_path.startswith(ROOT + os.sep) else json_path
    full, quick_args, takes_json = BENCHMARKS.get(script, ([], ["--quick"], True))
    args = [os.path.join("bench", script), *(quick_args if quick else full)] + (["--json", shown] if takes_json else [])
    command = "python " + " ".join(shlex.quote(a) for a in args)
    print(f"\n=== {script}: {command}", flush=True)
    lines = []
    date = now()
    load_before = load_average()
    start = time.perf_counter()
    with tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen([sys.executable, *args], cwd=ROOT, stdout=subprocess.PIPE, stderr=err, text=True)
        for line in proc.stdout:
            print(line, end="", flush=True)
            lines.append(line)
        proc.wait()
        err.seek(0)
        stderr = err.read()
    entry = {
        "script": script,
        "command": command,
        "date": date,
        "load_before": load_before,
        "load_after": load_average(),
        "returncode": proc.returncode,
        "wall_s": time.perf_counter() - start,
        "stdout": "".join(lines),
    }
    if proc.returncode == 0 and not takes_json:
        entry["status"] = "ok"
    elif proc.returncode == 0 and os.path.exists(json_path):
        with open(json_path) as f:
            entry["json"] = json.load(f)
        entry["status"] = "ok"
        entry["figures"] = figures(entry["json"])
    else:
        entry["status"] = "failed" if proc.returncode else "no JSON written"
        entry["stderr_tail"] = stderr[-4000:]
        print(f"--- {script} {entry['status']} (exit {proc.returncode}):\n{entry['stderr_tail']}", file=sys.stderr)
    return entry


def now() -> str:
    return datetime.datetime.now().astimezone().isoformat(timespec="seconds")


def load_average() -> list:
    """The 1, 5 and 15 minute load averages."""
    return [round(x, 2) for x in os.getloadavg()]


def tables(stdout: str) -> list:
    """The Markdown tables a benchmark printed (runs of lines beginning with `|`), or, when it
    printed none, its `name: value` summary lines as one two-column table."""
    found, run = [], []
    for line in stdout.splitlines() + [""]:
        if line.lstrip().startswith("|"):
            run.append(line.strip())
        elif run:
            found.append(run)
            run = []
    if found:
        return found
    pairs = [line.split(":", 1) for line in stdout.splitlines() if ":" in line and not line.startswith(" ")]
    rows = [f"| {k.strip()} | {v.strip().replace('|', '/')} |" for k, v in pairs if k.strip() and v.strip()]
    return [["| figure | value |", "|---|---|", *rows]] if rows else []


def description(script: str) -> str:
    """The first line of a benchmark's docstring."""
    try:
        with open(os.path.join(HERE, script)) as f:
            doc = ast.get_docstring(ast.parse(f.read())) or ""
    except (OSError, SyntaxError):
        return ""
    return doc.splitlines()[0] if doc else ""


def docs_page(entry: dict, machine: dict, run_command: str) -> str:
    """The manual's page of one benchmark's run (MyST Markdown)."""
    name = entry["script"][: -len(".py")]
    out = [
        f"# {name}",
        "",
        description(entry["script"]),
        "",
        f"Generated by `{run_command}` (from the repository root); do not edit.",
        "",
        f"- Command: `{entry['command']}` ({entry['status']}, {entry['wall_s']:.1f} s)",
        f"- Date: {entry['date']}",
        f"- Machine: {machine['cpu']}, {machine['cores']} cores (nproc); Python {machine['python']}, "
        f"numpy {machine['numpy']}; {machine['platform']}",
        f"- Load average (1, 5, 15 min) before: {', '.join(map(str, entry['load_before']))}; "
        f"after: {', '.join(map(str, entry['load_after']))}",
    ]
    for table in tables(entry["stdout"]):
        out += ["", *table]
    if entry["status"] != "ok":
        out += ["", "The benchmark did not complete; its last output:", "", "```text"]
        out += [(entry.get("stderr_tail") or entry["stdout"]).rstrip()[-3000:], "```"]
    return "\n".join(out) + "\n"


def markdown(report):
    m = report["machine"]
    out = [
        "# muscle_ros benchmarks",
        "",
        f"- Command (from the repository root): `{report['command']}`",
        f"- Date: {report['date']}",
        f"- CPU: {m['cpu']} ({m['cores']} cores); load average at start {m['load_start']}, at end {m['load_end']}",
        f"- numpy {m['numpy']}, Python {m['python']}, {m['platform']}",
        "",
        "| benchmark | status | wall [s] | command |",
        "|---|---|---:|---|",
    ]
    for e in report["benchmarks"]:
        wall = f"{e['wall_s']:.1f}" if "wall_s" in e else ""
        out.append(f"| {e['script']} | {e['status']} | {wall} | `{e.get('command', '')}` |")
    for e in report["benchmarks"]:
        if "command" not in e:
            continue
        out += ["", f"## {e['script']}", "", f"Run as: `{e['command']}` ({e['status']})", ""]
        out += [e["stdout"].rstrip()] if e["stdout"].strip() else []
        if e.get("figures"):
            out += [
                "",
                "Figures (min / median / max):",
                "",
                "| where | figure | min | median | max |",
                "|---|---|---:|---:|---:|",
            ]
            out += [
                f"| {r['where']} | {r['figure']} | {r['min']:.4g} | {r['median']:.4g} | {r['max']:.4g} |"
                for r in e["figures"]
            ]
        if e.get("stderr_tail"):
            out += ["", "```", e["stderr_tail"].rstrip(), "```"]
    return "\n".join(out) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="pass --quick to every benchmark")
    ap.add_argument("--only", help="comma-separated script names (default: all of SCRIPTS)")
    ap.add_argument("--report", default=os.path.join(HERE, "results", "report.md"), help="markdown report path")
    ap.add_argument("--json", default=os.path.join(HERE, "results", "report.json"), help="JSON report path")
    ap.add_argument("--docs", help="also write each benchmark's page of the manual here (docs/performance/generated)")
    args = ap.parse_args(argv)
    scripts = [s if s.endswith(".py") else s + ".py" for s in args.only.split(",")] if args.only else SCRIPTS
    command = " ".join(["python bench/run_all.py"] + [shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv)])
    report = {
        "command": command,
        "date": now(),
        "machine": {
            "cpu": cpu_model(),
            "cores": os.cpu_count(),
            "numpy": np.__version__,
            "python": platform.python_version(),
            "platform": platform.platform(),
            "load_start": load_average(),
        },
        "benchmarks": [],
    }
    outdir = os.path.dirname(os.path.abspath(args.json))
    os.makedirs(outdir, exist_ok=True)
    for script in scripts:
        if os.path.exists(os.path.join(HERE, script)):
            report["benchmarks"].append(run(script, args.quick, outdir))
        else:
            print(f"\n=== {script}: not present, skipped", flush=True)
            report["benchmarks"].append({"script": script, "status": "skipped (not present)"})
    report["machine"]["load_end"] = load_average()
    if args.docs:
        os.makedirs(args.docs, exist_ok=True)
        for entry in report["benchmarks"]:
            if "command" in entry:
                with open(os.path.join(args.docs, entry["script"].replace(".py", ".md")), "w") as f:
                    f.write(docs_page(entry, report["machine"], command))
    for path, text in ((args.report, markdown(report)), (args.json, json.dumps(report, indent=1))):
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)
    print(f"\nReport: {args.report}, {args.json}  |  reproduce: `{command}`")
    return 0 if all(e["status"] in ("ok", "skipped (not present)") for e in report["benchmarks"]) else 1


if __name__ == "__main__":
    sys.exit(main())
