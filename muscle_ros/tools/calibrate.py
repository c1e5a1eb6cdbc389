"""muscle_calibrate: fit a subject's muscle parameters to inverse-dynamics torques (CEINMS's objective).

    muscle_calibrate --params-file BASE.yaml --trial [TASK:]DIR@START-END[,START-END ...] [--trial ...]
                     [--validate DIR ...] [--setup SETUP.yaml] [--dofs ankle_angle_r knee_angle_r]
                     [--geometry FILE.npz | --model MODEL.osim] [--reference-topic /TOPIC]
                     [--optimiser cma|de] [--generations 60] [--popsize 16] [--seed 1]
                     [--prior-weight LAMBDA|cv] [--cv-generations N]
                     [--emg-rest PERCENT|none] [--compare-subject subjectCalibrated.xml]
                     [--workers N | --scheduler tcp://HOST:8786]
                     --output CALIBRATED.yaml

Trials are directories of OpenSim files (trials.py: ik.sto, id.sto, emgFilt.sto); L^MT and moment
arms come from --geometry (a fitted geometry file evaluated at ik.sto's coordinates,
calibration/geometry_trial.py), else from the trial's OpenSim `geometry.npz` (--model computes
it); windows are seconds from the trial's first frame. Several --trial may be of different tasks
(`--trial run:DIR@...`): every task then weighs the same in the objective whatever its number of
windows (problem.task_weights); a --trial without TASK: is a task of its own. The EMG channels drive the muscles as
--setup maps them (default: as CEINMS-RT's LowerLimbModel, ceinms.py),
after each channel's rest level (its --emg-rest percentile over the trial, default 1 %) is removed
(trials.py).
A trial (or --validate) may instead be a bag muscle_node recorded in joint space and excitation
mode (calibration/bag_trial.py): its excitations as recorded (no channel map, no rest removal),
its poses and L^MT, its geometry's moment arms, and as reference the recorded joint_states' effort
or --reference-topic's.
The calibrated values, the objective and the optimisers are described in calibration/problem.py
and calibration/optimise.py; every generation is evaluated as tasks on the TaskRunner. The
objective holds a prior toward the start values with weight --prior-weight (0: none; `cv`, the
default, chooses it by leave-one-window-out cross-validation on the calibration windows, the two
halves of a single window). After the fit, calibration/identifiability.py says of every value whether it sits at a
bound and how well the data determine it.

Writes CALIBRATED.yaml (a ROS params file muscle_node loads as it is: input_mode activation, the
muscles with their calibrated max_isometric_force, tendon_slack_length, optimal_fiber_length),
CALIBRATED.provenance.yaml (trials, windows, tasks, DoFs, objective, prior and its
cross-validation, identifiability, seed, versions, and the activation parameters the EMG stage
needs: delay, C1, C2, shape factor per muscle), CALIBRATED.report.md (R^2 and RMSE per DoF on each
calibration window and validation trial, before and after, and for --compare-subject; the prior;
the identifiability table), CALIBRATED.<trial>.predictions.csv per --validate trial (time [s], then per DoF
the reference, uncalibrated and calibrated torques [N m]) and CALIBRATED.torques.png (with
matplotlib). Exit status 0, or 2 on an error.
"""

from __future__ import annotations

import argparse
import datetime
import platform
import shlex
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from muscle_ros.bag.recording import params_yaml
from muscle_ros.calibration import activation, bag_trial, ceinms, geometry_trial, identifiability, trials
from muscle_ros.calibration.optimise import (
    OPTIMISERS,
    PRIOR_GRID,
    PopulationEvaluator,
    optimise,
    select_prior_weight,
)
from muscle_ros.calibration.problem import CalibratedValue, Problem, fit_statistics, task_weights
from muscle_ros.calibration.setup_file import DEFAULT, PHYSIOLOGICAL, RANGES, load_setup
from muscle_ros.calibration.storage import StorageError
from muscle_ros.core import ParameterError
from muscle_ros.distributed import TaskError, TaskRunner
from muscle_ros.emg.params import valid_rest_percentile
from muscle_ros.runtime.params_file import read_parameters

PROG = "muscle_calibrate"
CEINMS_DELAY = 0.1  # [s] CEINMS-RT's EMD in its LowerLimbModel Calibration.xml
PREDICTED = ("uncalibrated", "calibrated")  # the parameter sets written to a validation trial's predictions CSV


class CalibrationError(Exception):
    pass


def parse_trial(text: str):
    """[TASK:]DIR@A-B,C-D -> (task, Path, [(A, B), (C, D)]); no @: the whole trial; no TASK: the
    trial is a task of its own (named by its path)."""
    task, sep, rest = text.partition(":")
    if not sep or not task or "/" in task or "@" in task:
        task, rest = "", text
    path, _, spans = rest.partition("@")
    windows = []
    for span in filter(None, spans.split(",")):
        a, sep, b = span.partition("-")
        try:
            windows.append((float(a), float(b)))
        except ValueError:
            raise CalibrationError(f"--trial {text!r}: window {span!r} is not START-END in seconds") from None
        if not sep or windows[-1][1] <= windows[-1][0]:
            raise CalibrationError(f"--trial {text!r}: window {span!r} must be START-END with END > START")
    return task or path, Path(path), windows or [(None, None)]


def load_trial(path, muscles, channels, args, rest, shape=None) -> trials.Trial:
    """A trial directory of .sto files (EMG rest rule `rest`), or a muscle_node recording
    (bag_trial.py: its excitations as the node had them)."""
    if bag_trial.is_bag(path):
        return bag_trial.load_bag_trial(path, muscles, args.dofs, args.reference_topic, getattr(args, "geometry", None))
    return trials.load_trial(path, muscles, channels, args.dofs, args.model, rest_percentile=rest, geometry=shape)


def subject_problem(path, problem: Problem) -> tuple[Problem, np.ndarray]:
    """CEINMS-RT's calibrated subject as a fixed candidate: its F_o x strength, L_o, L_s, shape
    factors and delay CEINMS_DELAY on the base model's other parameters, with a rigid tendon (model
    2b) as CEINMS-RT's LowerLimbModel runs it."""
    subject = ceinms.read_subject(path)
    base = {}
    for m in problem.muscles:
        s = subject[m]
        base[m] = {
            **problem.base[m],
            "model": "2b",
            "max_isometric_force": s["max_isometric_force"] * s["strength"],
            "optimal_fiber_length": s["optimal_fiber_length"],
            "tendon_slack_length": s["tendon_slack_length"],
            "pennation_angle_at_optimal": s["pennation_angle_at_optimal"],
        }
    specs = [
        CalibratedValue(
            "shape_factor", m, subject[m]["shape_factor"], subject[m]["shape_factor"], subject[m]["shape_factor"]
        )
        for m in problem.muscles
    ] + [CalibratedValue("delay", "", CEINMS_DELAY, CEINMS_DELAY, CEINMS_DELAY)]
    fixed = Problem(base, problem.muscles, problem.dofs, problem.groups, specs)
    return fixed, fixed.initial


def statistics(problem: Problem, x: np.ndarray, w: trials.Window) -> dict:
    sim = problem.simulate(x[None], w)
    r2, rmse = fit_statistics(sim["torque"][0], w.torque)
    return {"r2": r2.tolist(), "rmse": rmse.tolist(), "torque": sim["torque"][0]}


def plot(path: Path, w: trials.Window, curves: dict, dofs, seconds: float = 6.0) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k = min(w.frames.size, int(round(seconds / w.dt)))
    t = w.start + np.arange(k) * w.dt
    fig, axes = plt.subplots(len(dofs), 1, figsize=(9, 3 * len(dofs)), sharex=True)
    for j, (ax, dof) in enumerate(zip(np.atleast_1d(axes), dofs)):
        ax.plot(t, w.torque[:k, j], "k", lw=2, label="inverse dynamics (6 Hz)")
        for label, torque in curves.items():
            ax.plot(t, torque[:k, j], lw=1.2, label=label)
        ax.set_ylabel(f"{dof} [N m]")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=8, loc="best")
    np.atleast_1d(axes)[0].set_title(f"{w.trial}: joint torques (first {k * w.dt:g} s)")
    np.atleast_1d(axes)[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def predictions_csv(path: Path, rows: list, dofs) -> None:
    """One validation window's torques as CSV: time [s] (from the trial's first frame), then per DoF
    the reference (inverse dynamics, 6 Hz) and each parameter set's prediction [N m]."""
    w = rows[0]["w"]
    columns = [("time_s", w.start + np.arange(w.frames.size) * w.dt)]
    for j, dof in enumerate(dofs):
        columns.append((f"{dof}_reference_Nm", w.torque[:, j]))
        columns += [(f"{dof}_{r['parameters'].replace(' ', '_')}_Nm", r["torque"][:, j]) for r in rows]
    np.savetxt(
        path,
        np.column_stack([c for _, c in columns]),
        delimiter=",",
        header=",".join(n for n, _ in columns),
        comments="",
        fmt="%.9g",
    )


def geometry_notes(geometry: dict, trial: trials.Trial, path) -> None:
    """Record a trial's clamped frames and defaulted coordinates (--geometry) in the provenance's
    geometry entry, with a warning on stderr (once per trial)."""
    notes = trial.geometry_notes
    if "node_geometry" in notes:  # a bag trial (bag_trial.py): the geometry file its node ran with
        geometry.setdefault("bags", {})[str(path)] = notes["node_geometry"]
        return
    if not notes or str(path) in geometry["trials"]:
        return
    geometry["trials"][str(path)] = notes
    if notes["clamped_frames"]:
        counts = ", ".join(f"{c} {n}" for c, n in notes["clamped_frames"].items())
        print(
            f"{PROG}: warning: {path}: frames outside the geometry's fit range, clamped to it: {counts} "
            f"(of {trial.time.size})",
            file=sys.stderr,
        )
    if notes["defaulted_coordinates"]:
        print(
            f"{PROG}: warning: {path}: ik.sto lacks {', '.join(notes['defaulted_coordinates'])}: held at the "
            "geometry's "
            f"defaults {notes['defaulted_coordinates']} [rad or m]",
            file=sys.stderr,
        )


def geometry_line(geometry: dict) -> str:
    """The report's line on where L^MT and moment arms came from."""
    bags = geometry.get("bags")
    prefix = (
        (
            "Geometry of the bags: L^MT as their node computed it, moment arms from the geometry file it ran with ("
            + "; ".join(f"{Path(t).name}: `{f}`" for t, f in bags.items())
            + "). Of the trial directories: "
        )
        if bags
        else "Geometry: "
    )
    if geometry["source"] != "geometry file":
        return f"{prefix}OpenSim per frame ({geometry['model']})."
    clamped = "; ".join(
        f"{Path(t).name}: " + ", ".join(f"{c} {n}" for c, n in notes["clamped_frames"].items())
        for t, notes in geometry["trials"].items()
        if notes["clamped_frames"]
    )
    return (
        f"{prefix}`{geometry['file']}` (sha256 {geometry['sha256'][:12]}…, fitted from "
        f"{geometry['model'].get('file', '?')}); "
        f"frames clamped to its fit range: {clamped or 'none'}."
    )


def rest_percentile(text: str):
    if text.lower() == "none":
        return None
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a percentile or 'none'") from None
    if not valid_rest_percentile(value):
        raise argparse.ArgumentTypeError(f"{text!r} must lie in [0, 50)")
    return value


def prior_weight(text: str):
    if text.lower() == "cv":
        return "cv"
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number or 'cv'") from None
    if not value >= 0.0 or not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number >= 0")
    return value


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG, description=__doc__.splitlines()[0], epilog="See muscle_ros/tools/calibrate.py."
    )
    p.add_argument("--params-file", type=Path, required=True, help="base ROS params file with the muscles")
    p.add_argument(
        "--trial",
        action="append",
        required=True,
        metavar="[TASK:]DIR@START-END,...",
        help="calibration trial (directory or bag) and windows [s]; trials of one TASK share its weight, every "
        "task weighs the same (default: each --trial its own task)",
    )
    p.add_argument(
        "--validate",
        action="append",
        default=[],
        type=Path,
        metavar="DIR",
        help="validation trial (whole; directory or bag)",
    )
    p.add_argument(
        "--reference-topic",
        help="bag trials: the JointState topic whose effort is the reference torque (default: joint_states)",
    )
    p.add_argument(
        "--setup",
        type=Path,
        help="channel map, strength groups and ranges (calibration/setup_file.py; default CEINMS-RT's)",
    )
    p.add_argument("--dofs", nargs="+", default=list(ceinms.DOFS))
    source = p.add_mutually_exclusive_group()
    source.add_argument(
        "--geometry",
        type=Path,
        metavar="FILE.npz",
        help="fitted geometry file (muscle_fit_geometry) for L^MT and moment arms",
    )
    source.add_argument(
        "--model", type=Path, help="OpenSim model to compute trial geometry with (cached as geometry.npz)"
    )
    p.add_argument("--optimiser", choices=OPTIMISERS, default="cma")
    p.add_argument("--generations", type=int, default=60)
    p.add_argument("--popsize", type=int, default=16)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument(
        "--prior-weight",
        type=prior_weight,
        default="cv",
        metavar="LAMBDA|cv",
        help="weight of the prior toward the start values (calibration/problem.py; 0: none); cv (the default): "
        f"chosen among {', '.join(f'{g:g}' for g in PRIOR_GRID)} by leave-one-window-out cross-validation",
    )
    p.add_argument(
        "--cv-generations",
        type=int,
        metavar="N",
        help="generations of each cross-validation fit, CMA-ES whatever --optimiser (default: a tenth of "
        "--generations, at least 1)",
    )
    p.add_argument(
        "--emg-rest",
        type=rest_percentile,
        default=trials.REST_PERCENTILE,
        metavar="PERCENT|none",
        help="remove each EMG channel's rest level, its PERCENT-th percentile over the trial (default %(default)s; "
        "none: as given)",
    )
    p.add_argument("--compare-subject", type=Path, help="a CEINMS subject XML to report on the same trials")
    p.add_argument(
        "--workers", type=int, help="local worker processes on 127.0.0.1 (default: CPUs; 0: in this process)"
    )
    p.add_argument("--scheduler", help="a running Dask scheduler (tcp://HOST:8786 or a scheduler file)")
    p.add_argument("--output", type=Path, required=True, help="calibrated params file (.yaml)")
    return p


def run(args) -> dict:
    base = read_parameters(args.params_file)
    setup = load_setup(args.setup) if args.setup else DEFAULT
    muscles = setup.muscles(base.muscles)
    if not muscles:
        driven = sorted({m for seq in setup.channels.values() for m in seq})
        raise CalibrationError(f"{args.params_file}: none of the muscles the channel map drives ({', '.join(driven)})")
    channels = setup.muscle_channels(muscles)
    groups = setup.groups(muscles)
    problem = Problem(base.muscles, muscles, args.dofs, groups, setup.specs(muscles))
    shape = geometry_trial.load(args.geometry, muscles, args.dofs) if args.geometry else None
    geometry = (
        {"source": "geometry file", **geometry_trial.describe(args.geometry, shape), "trials": {}}
        if shape
        else {"source": "OpenSim per frame", "model": str(args.model) if args.model else "cached geometry.npz"}
    )
    calibration = [parse_trial(text) for text in args.trial]

    def load(rest):
        """(calibration windows, validation windows, {trial: rest levels}) with the EMG rest rule `rest`."""
        windows, validation, levels = [], [], {}
        for _, path, wins in calibration:
            trial = load_trial(path, muscles, channels, args, rest, shape)
            geometry_notes(geometry, trial, path)
            levels[str(path)] = trial.rest
            windows += [trials.window(trial, a, b) for a, b in wins]
        for path in args.validate:
            trial = load_trial(path, muscles, channels, args, rest, shape)
            geometry_notes(geometry, trial, path)
            levels[str(path)] = trial.rest
            validation.append(trials.window(trial))
        return windows, validation, levels

    windows, validation, rest = load(args.emg_rest)
    paths = [(task, str(path)) for task, path, wins in calibration for _ in wins]
    weights = task_weights([task for task, _ in paths])
    spans = [{"trial": p, "start_s": w.start, "end_s": w.end} for (_, p), w in zip(paths, windows)]
    tasks = {}
    for (t, _), q in zip(paths, weights):
        tasks.setdefault(str(t), {"windows": 0, "weight_per_window": float(q)})["windows"] += 1
    seconds = {}
    with TaskRunner(scheduler=args.scheduler, workers=args.workers, progress=False) as runner:
        chunks = max(1, runner.worker_count() // len(windows))
        evaluator = PopulationEvaluator(runner, problem, windows, chunks=chunks, weights=weights)
        weight, cv = args.prior_weight, None
        if weight == "cv":
            started = time.perf_counter()
            folds = windows if len(windows) >= 2 else trials.halves(windows[0])
            generations = args.cv_generations or max(1, args.generations // 10)
            weight, held = select_prior_weight(
                runner,
                problem,
                folds,
                generations,
                args.popsize,
                args.seed,
                chunks=chunks,
                weights=weights if len(windows) >= 2 else None,
            )
            cv = {
                "folds": [f"{w.trial} {w.start:g}-{w.end:g} s" for w in folds],
                "generations": generations,
                "held_out_objective": {lam: [round(v, 6) for v in vs] for lam, vs in held.items()},
                "chosen": weight,
            }
            seconds["cross_validation"] = time.perf_counter() - started
        result = optimise(evaluator, args.optimiser, args.generations, args.popsize, args.seed, prior_weight=weight)
        seconds["calibration"] = result.seconds
        started = time.perf_counter()
        values = identifiability.assess(problem, evaluator.residuals, result.x, result.spread)
        seconds["identifiability"] = time.perf_counter() - started
        workers = runner.worker_count()
    candidates = {"uncalibrated": (problem, problem.initial), "calibrated": (problem, result.x)}
    if args.compare_subject:
        candidates["CEINMS-RT subject"] = subject_problem(args.compare_subject, problem)
    # CEINMS-RT's subject also on the envelopes as given, as CEINMS-RT ran it
    as_given = (
        load(None)
        if args.compare_subject and args.emg_rest is not None
        else ([None] * len(windows), [None] * len(validation))
    )
    table = []
    for kind, group, given in (("calibration", windows, as_given[0]), ("validation", validation, as_given[1])):
        for w, g in zip(group, given):
            for label, (pr, x) in candidates.items():
                table.append(_row(kind, w, label, pr, x))
            if g is not None:
                table.append(_row(kind, g, "CEINMS-RT subject, EMG as given", *candidates["CEINMS-RT subject"]))
    return {
        "problem": problem,
        "result": result,
        "windows": spans,
        "table": table,
        "base": base,
        "workers": workers,
        "rest": rest,
        "setup": setup,
        "geometry": geometry,
        "cv": cv,
        "tasks": tasks,
        "identifiability": values,
        "seconds": seconds,
    }


def _row(kind: str, w: trials.Window, label: str, problem: Problem, x: np.ndarray) -> dict:
    s = statistics(problem, x, w)
    return {
        "set": kind,
        "trial": w.trial,
        "window": f"{w.start:g}-{w.end:g} s",
        "parameters": label,
        "r2": s["r2"],
        "rmse": s["rmse"],
        "torque": s["torque"],
        "w": w,
    }


def widened_lines(setup) -> list:
    """The report's line on ranges the set-up widened beyond the defaults (calibration/setup_file.py)."""
    wide = setup.widened()
    if not wide:
        return []
    default = ", ".join(f"{k} {RANGES[k][0]:g}-{RANGES[k][1]:g}" for k in wide)
    given = ", ".join(f"{k} {lo:g}-{hi:g}" for k, (lo, hi) in wide.items())
    return [f"**Ranges widened beyond the defaults** (cited in calibration/setup_file.py: {default}): {given}.", ""]


def prior_lines(result, cv) -> list:
    """The report's lines on the regularised objective and how its weight was chosen."""
    how = (
        "given by --prior-weight"
        if cv is None
        else "chosen by leave-one-window-out cross-validation over "
        + ", ".join(f"{lam:g} (held-out J {sum(v):.4g})" for lam, v in cv["held_out_objective"].items())
        + f" ({len(cv['folds'])} folds, {cv['generations']} generations each; the smallest held-out J wins)"
    )
    return [
        f"Objective J + λ Σ ((x − x0)/range)² (calibration/problem.py), prior x0 the start values, λ = "
        f"{result.prior_weight:g}, {how}. At the optimum J = {result.data_objective:.4g} without the prior.",
        "",
    ]


def identifiability_lines(values: list, weight: float) -> list:
    """The report's identifiability section (calibration/identifiability.py)."""
    lines = [
        "## Identifiability",
        "",
        f"Per value: its bounds, the prior, whether it sits at a bound (within {identifiability.AT_BOUND:.0%} of "
        f"its range), and its spread: how far it can move (fraction of its range), the other values re-fitted, "
        f"before J rises by {identifiability.TOLERANCE:.0%} (from J's Gauss-Newton Hessian, the torque residuals' "
        f"Jacobian by finite differences, step {identifiability.STEP:g} of the range; "
        f"calibration/identifiability.py); alone: the same with the other values held at the optimum; "
        f"the value it trades off with (|correlation| >= "
        f"{identifiability.PARTNER:g}) and CMA-ES's final standard deviation. Spread above "
        f"{identifiability.UNDETERMINED:g}: **not determined** by the data.",
        "",
        "| value | calibrated | range | prior | at bound | spread | alone | trades off with | CMA-ES sd | determined |",
        "|---|---:|---|---:|---|---:|---:|---|---:|---|",
    ]
    for v in values:
        sd = "" if v["cma_sd"] is None else f"{v['cma_sd']:.3f}"
        lines.append(
            f"| {v['name']} | {v['value']:.4g} | {v['bounds'][0]:g}-{v['bounds'][1]:g} | {v['prior']:.4g} | "
            f"{v['at_bound'] or ''} | {v['spread']:.3g} | {v['spread_alone']:.3g} | {v['partner'] or ''} | {sd} | "
            f"{'**no**' if v['undetermined'] else 'yes'} |"
        )
    loose = [v for v in values if v["undetermined"]]
    bound = [v for v in values if v["at_bound"]]
    lines.append("")
    if loose:
        far = [abs(v["value"] - v["prior"]) / max(v["bounds"][1] - v["bounds"][0], 1e-12) for v in loose]
        lines.append(
            f"Not determined by the data: {', '.join(v['name'] for v in loose)}. "
            + (
                f"With the prior (λ = {weight:g}) they lie a median {np.median(far):.0%} (at most {max(far):.0%}) "
                "of their range from it."
                if weight > 0
                else "With no prior (λ = 0) they are wherever the optimiser left them: not to be trusted."
            )
        )
    else:
        lines.append("Every value is determined by the data.")
    lines.append(
        "At a bound (flagged): " + ", ".join(f"{v['name']} ({v['at_bound']})" for v in bound) + "."
        if bound
        else "No value at a bound."
    )
    for v in values:
        low, high = PHYSIOLOGICAL.get(v["name"], (-np.inf, np.inf))
        if not low <= v["value"] <= high:
            lines.append(
                f"**{v['name']} {v['value']:.4g} lies outside its physiological range** {low:g}-{high:g} "
                "(calibration/setup_file.py: Buchanan et al. (2004)); as the lag from the EMG envelopes to force "
                "it also holds their processing lag."
            )
    return lines + [""]


def write_outputs(args, out: dict, argv) -> None:
    problem, result, base = out["problem"], out["result"], out["base"]
    calibrated = problem.muscle_parameters(result.x)
    values = problem.values(result.x)
    muscles = {m: calibrated.get(m, base.muscles[m]) for m in base.muscles}
    command = " ".join(shlex.quote(a) for a in [PROG, *argv])
    import cma
    import distributed
    import scipy

    provenance = {
        "command": command,
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "base_parameters": str(args.params_file),
        "windows": out["windows"],
        "tasks": out["tasks"],
        "validation": [str(p) for p in args.validate],
        "dofs": list(problem.dofs),
        "objective": float(result.objective),
        "data_objective": float(result.data_objective),
        "prior": {
            "weight": result.prior_weight,
            "selection": "given" if out["cv"] is None else "cross-validation",
            "start_values": {spec.name: float(v) for spec, v in zip(problem.specs, problem.initial)},
            "cross_validation": out["cv"],
        },
        "optimiser": result.optimiser,
        "seed": args.seed,
        "generations": result.generations,
        "evaluations": result.evaluations,
        "seconds": round(result.seconds, 2),
        "workers": out["workers"],
        "geometry": out["geometry"],
        "versions": {
            "python": platform.python_version(),
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "cma": cma.__version__,
            "distributed": distributed.__version__,
        },
        "setup": {
            "file": str(args.setup) if args.setup else None,
            "channels": {c: list(m) for c, m in out["setup"].channels.items()},
            "strength_groups": {g: list(m) for g, m in problem.groups.items()},
            "ranges": {k: list(v) for k, v in out["setup"].ranges.items()},
            "calibrate": list(out["setup"].calibrate),
            "widened_beyond_defaults": {k: list(v) for k, v in out["setup"].widened().items()},
        },
        "emg_rest": {"percentile": args.emg_rest, "levels": out["rest"]},
        "activation": {
            "delay_s": values["delay"],
            "C1": activation.C1,
            "C2": activation.C2,
            "shape_factor": {m: float(values["shape_factor"][i]) for i, m in enumerate(problem.muscles)},
        },
        "calibrated": {s.name: float(v) for s, v in zip(problem.specs, result.x)},
        "identifiability": out["identifiability"],
        "seconds_by_stage": {k: round(v, 2) for k, v in out["seconds"].items()},
    }
    header = (
        f"# Calibrated by {PROG} (muscle_ros) on {provenance['date']}: {command}\n"
        f"# Objective {result.objective:.6g} after {result.evaluations} evaluations ({result.optimiser}, seed "
        f"{args.seed}); "
        f"activation delay {values['delay']:.4g} s and shape factors in {args.output.stem}.provenance.yaml\n"
    )
    settings = {
        "rate_hz": base.settings["rate_hz"],
        "input_mode": "activation",
        "muscle_names": list(muscles),
        "muscles": muscles,
    }
    args.output.write_text(header + params_yaml(base.node_name, settings))
    stem = args.output.with_suffix("")
    Path(f"{stem}.provenance.yaml").write_text(yaml.safe_dump(provenance, sort_keys=False))
    lines = [
        f"# Calibration report: {args.output.name}",
        "",
        f"Command: `{command}`",
        "",
        f"{result.optimiser}, seed {args.seed}: objective {result.objective:.4g} after {result.evaluations} "
        "evaluations "
        f"in {result.generations} generations, {result.seconds:.1f} s on {out['workers']} worker(s) "
        f"({result.evaluations / result.seconds:.1f} evaluations/s)",
        "",
        geometry_line(out["geometry"]),
        "",
        *prior_lines(result, out["cv"]),
        *widened_lines(out["setup"]),
        "| set | trial | window | parameters | " + " | ".join(f"R² {d} | RMSE {d} [N m]" for d in problem.dofs) + " |",
        "|---|---|---|---|" + "---:|---:|" * len(problem.dofs),
    ]
    for row in out["table"]:
        cells = " | ".join(f"{r:.3f} | {e:.2f}" for r, e in zip(row["r2"], row["rmse"]))
        lines.append(f"| {row['set']} | {row['trial']} | {row['window']} | {row['parameters']} | {cells} |")
    lines += ["", *identifiability_lines(out["identifiability"], result.prior_weight)]
    Path(f"{stem}.report.md").write_text("\n".join(lines) + "\n")
    validation = [r for r in out["table"] if r["set"] == "validation" and r["parameters"] in PREDICTED]
    for w in {id(r["w"]): r["w"] for r in validation}.values():
        predictions_csv(Path(f"{stem}.{w.trial}.predictions.csv"), [r for r in validation if r["w"] is w], problem.dofs)
    shown = [r for r in out["table"] if r["set"] == "validation"] or out["table"]
    w = shown[0]["w"]
    try:
        plot(Path(f"{stem}.torques.png"), w, {r["parameters"]: r["torque"] for r in shown if r["w"] is w}, problem.dofs)
    except ImportError:
        print(f"{PROG}: warning: no torque plot (needs matplotlib: pip install 'muscle_ros[plot]')", file=sys.stderr)
    print("\n".join(lines))


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    try:
        if args.generations < 1 or args.popsize < 2 or (args.cv_generations is not None and args.cv_generations < 1):
            raise CalibrationError("--generations and --cv-generations must be >= 1 and --popsize >= 2")
        if not args.output.parent.is_dir():
            raise CalibrationError(f"--output {args.output}: the directory {args.output.parent} does not exist")
        started = time.perf_counter()
        out = run(args)
        write_outputs(args, out, argv)
        print(
            f"{PROG}: wrote {args.output} (+ .provenance.yaml, .report.md, .predictions.csv, .torques.png) in "
            f"{time.perf_counter() - started:.1f} s"
        )
        return 0
    except (CalibrationError, StorageError, ParameterError, TaskError, ValueError, OSError) as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
