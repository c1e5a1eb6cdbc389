"""muscle_batch: replay or --verify many bags, with one parameter set or a sweep, on the task runner (Dask).

    muscle_batch BAG [BAG ...] [--verify [--tolerance 1e-9]] [--params-file PARAMS ...]
                 [--sweep [MUSCLE.]PARAMETER=V1,V2,... ...] [--rate HZ]
                 [--output PREFIX] [--no-parquet] [--workers N | --scheduler tcp://HOST:8786]

Each BAG (a rosbag2 MCAP directory or a bare .mcap file) is replayed offline by muscle_replay's
own functions (replay.open_source, replay.replay_offline; no output bag is written) once per
variant:

- no --params-file: the variant `recorded`, the recording's own parameters at its recorded ticks
  (with --verify: every recorded output compared, as `muscle_replay --verify` does);
- each --params-file: a variant named after the file, at a fixed rate (--rate, else its rate_hz);
- each --sweep multiplies the variants: PARAMETER (every muscle) or MUSCLE.PARAMETER takes each
  value in turn; a value written `x1.2` scales the variant's own value by 1.2. Several --sweep
  options give their Cartesian product. A swept variant is replayed at a fixed rate.

One row per bag and variant goes to PREFIX.csv and PREFIX.parquet (default PREFIX `muscle_batch`):
bag, variant, status (ok / failed), error (the reason of a failed row), verify (OK / FAILED /
empty), verify_detail, max_torque_difference_Nm (joint space, --verify: the largest |replayed -
recorded| joint torque), ticks, mode, bag_seconds, replay_seconds (wall), replay_cpu_seconds,
muscles, peak_force_N and mean_force_N (over muscles and ticks); for a node in joint space, per
coordinate C of its geometry C_peak_abs_torque_Nm and C_mean_torque_Nm (over the ticks; _N for a
translational coordinate); then per muscle (lists in Parquet, `;`-joined in CSV):
muscle_names, peak_forces_N, mean_forces_N. Columns a row has no value for (no joint space, another
bag's coordinates, a failed row) are empty (null in Parquet). A bag that cannot be read, a parameter
that is invalid, or any other error in one replay is a failed row with its reason, never a failed batch.

Exit status: 0 every row ok (and verified), 1 some row failed or differed, 2 a usage error.
The tasks run on muscle_ros.distributed.TaskRunner: an embedded LocalCluster of --workers
processes on 127.0.0.1 (default: the number of CPUs), --scheduler for a running Dask cluster
(whose workers must see the bag paths), or --workers 0 in this process.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from muscle_ros.bag.cdr import decode_joint_state
from muscle_ros.core import ParameterError, validate_muscle
from muscle_ros.distributed import TaskError, TaskRunner
from muscle_ros.runtime.params_file import NodeParameters, ParamsFileError, read_parameters
from muscle_ros.tools.replay import ReplayError, open_source, replay_offline

PROG = "muscle_batch"
SCALAR_COLUMNS = (
    "bag",
    "variant",
    "status",
    "error",
    "verify",
    "verify_detail",
    "max_torque_difference_Nm",
    "ticks",
    "mode",
    "bag_seconds",
    "replay_seconds",
    "replay_cpu_seconds",
    "muscles",
    "peak_force_N",
    "mean_force_N",
)
LIST_COLUMNS = ("muscle_names", "peak_forces_N", "mean_forces_N")


@dataclass
class Variant:
    """One parameter set: `base` None means the recording's own; overrides [(muscle or None,
    parameter, value, scale)]."""

    name: str
    base: NodeParameters | None = None
    overrides: list = field(default_factory=list)

    @property
    def recorded(self) -> bool:
        return self.base is None and not self.overrides


def parse_sweep(text: str) -> list:
    """`[MUSCLE.]PARAMETER=V1,V2` as [(muscle or None, parameter, value, scale), ...] (one per value)."""
    name, sep, values = text.partition("=")
    if not sep or not name or not values:
        raise ReplayError(f"--sweep {text!r}: expected [MUSCLE.]PARAMETER=V1,V2,...")
    muscle, _, parameter = name.rpartition(".")
    out = []
    for v in values.split(","):
        scale = v.startswith("x")
        try:
            number = float(v[1:] if scale else v)
        except ValueError:
            raise ReplayError(f"--sweep {text!r}: {v!r} is not a number (or xFACTOR)") from None
        out.append((muscle or None, parameter, number, scale))
    return out


def build_variants(params_files, sweeps) -> list[Variant]:
    """The variants of the command line: bases (params files, or the recording) times the sweeps."""
    bases = [Variant(Path(p).stem, read_parameters(Path(p))) for p in params_files] or [Variant("recorded")]
    variants = []
    for base in bases:
        for combo in itertools.product(*[parse_sweep(s) for s in sweeps]):
            label = ",".join(f"{m + '.' if m else ''}{p}={'x' if s else ''}{v:g}" for m, p, v, s in combo)
            variants.append(Variant(f"{base.name}:{label}" if label else base.name, base.base, list(combo)))
    return variants


def apply_overrides(params: NodeParameters, overrides) -> NodeParameters:
    """params with the overrides applied, every changed muscle validated again (ParameterError)."""
    muscles = {name: dict(values) for name, values in params.muscles.items()}
    for muscle, parameter, value, scale in overrides:
        if muscle is not None and muscle not in muscles:
            raise ParameterError(f"--sweep: no muscle {muscle!r} (muscles: {', '.join(muscles)})")
        for name in [muscle] if muscle is not None else list(muscles):
            if parameter not in muscles[name]:
                raise ParameterError(f"--sweep: muscle {name!r} has no parameter {parameter!r}")
            muscles[name][parameter] = muscles[name][parameter] * value if scale else value
    return NodeParameters(
        params.node_name, params.settings, {n: validate_muscle(n, v) for n, v in muscles.items()}, params.use_sim_time
    )


class ForceStats:
    """Peak and mean tendon force per muscle, and in joint space peak |tau| and mean tau per
    coordinate, over the ticks (an on_tick observer); keep_torques: every tick's tau as well."""

    def __init__(self, keep_torques: bool = False):
        self.peak = self.total = self.torque_peak = self.torque_total = None
        self.torques = [] if keep_torques else None
        self.ticks = 0

    def __call__(self, now_ns, arrays) -> None:
        self.add_forces(np.asarray(arrays["tendon_force"][2], float)[np.newaxis])
        if "joint_torque" in arrays:
            tau = np.array(arrays["joint_torque"][2], float)
            self.torque_peak = np.abs(tau) if self.torque_peak is None else np.maximum(self.torque_peak, np.abs(tau))
            self.torque_total = tau.copy() if self.torque_total is None else self.torque_total + tau
            if self.torques is not None:
                self.torques.append(tau)

    def add_forces(self, forces) -> None:
        """The tendon forces of ticks (ticks x muscles, N), as that many on_tick calls would add them
        (the sum tick after tick, in order: the same mean to the last digit)."""
        if not len(forces):
            return
        peak = forces.max(axis=0)
        self.peak = peak if self.peak is None else np.maximum(self.peak, peak)
        rows = forces if self.total is None else np.concatenate([self.total[np.newaxis], forces])
        self.total = np.add.reduce(rows, axis=0)  # along the first axis: row after row
        self.ticks += len(forces)


def torque_columns(coordinates: dict) -> list:
    """[(peak |tau| column, mean tau column)] per coordinate {name: unit}: N m about a rotation, N
    along a translation."""
    return [
        (f"{c}_peak_abs_torque_{'N' if unit == 'm' else 'Nm'}", f"{c}_mean_torque_{'N' if unit == 'm' else 'Nm'}")
        for c, unit in coordinates.items()
    ]


def max_torque_difference(recorded: list, replayed: list) -> float:
    """The largest |replayed - recorded| joint torque over the ticks (inf when they do not pair up)."""
    if len(recorded) != len(replayed) or any(a.shape != b.shape for a, b in zip(recorded, replayed)):
        return float("inf")
    return max((float(np.max(np.abs(a - b), initial=0.0)) for a, b in zip(recorded, replayed)), default=0.0)


def empty_row(bag, variant: str) -> dict:
    return {
        **{c: None for c in SCALAR_COLUMNS},
        **{c: [] for c in LIST_COLUMNS},
        "bag": str(bag),
        "variant": variant,
        "status": "failed",
        "error": "",
        "verify": "",
    }


def replay_job(job, variants, verify: bool, tolerance: float, rate):
    """One task: bag job[0] with variant job[1] of the shared list; a row, failed rows included."""
    bag, k = job
    variant = variants[k]
    row = empty_row(bag, variant.name)
    cpu = time.process_time()
    try:
        source = open_source(bag, variant.base)
        try:
            if variant.overrides:
                if source.params is None:
                    raise ReplayError(f"{bag}: not a muscle_node recording: --sweep needs --params-file")
                source.params = apply_overrides(source.params, variant.overrides)
            verifying = verify and variant.recorded
            stats = ForceStats(keep_torques=verifying)
            result = replay_offline(
                source,
                given_params=not variant.recorded,
                rate=rate,
                write=False,
                verify=verifying,
                tolerance=tolerance,
                on_tick=stats,
                on_run=lambda tick_times, forces: stats.add_forces(forces),
                progress=False,
            )
            if verifying and result.coordinates:
                topic = source.recorded_topics.get("joint_torque", "/joint_torque")
                recorded = [
                    decode_joint_state(m.data).effort for m in source.reader.messages(topics=[topic], order="sequence")
                ]
                row["max_torque_difference_Nm"] = max_torque_difference(recorded, stats.torques)
        finally:
            source.reader.close()
    except Exception as e:  # noqa: BLE001  a corrupt bag (or anything else) is this row's failure, not the batch's
        row["error"] = f"{type(e).__name__}: {e}"
        return row
    row.update(
        status="ok",
        ticks=result.ticks,
        mode=result.how,
        bag_seconds=result.bag_seconds,
        replay_seconds=result.elapsed,
        replay_cpu_seconds=time.process_time() - cpu,
        muscles=len(result.names),
        muscle_names=result.names,
    )
    if stats.ticks:
        mean = stats.total / stats.ticks
        row.update(
            peak_force_N=float(stats.peak.max()),
            mean_force_N=float(mean.mean()),
            peak_forces_N=stats.peak.tolist(),
            mean_forces_N=mean.tolist(),
        )
    if stats.torque_peak is not None:
        for i, (peak, mean) in enumerate(torque_columns(result.coordinates)):
            row[peak], row[mean] = float(stats.torque_peak[i]), float(stats.torque_total[i] / stats.ticks)
    if result.verify is not None:
        status, text = result.verify
        row.update(verify="OK" if status == 0 else "FAILED", verify_detail=text)
    return row


def torque_column_names(rows) -> list:
    """The per-coordinate torque columns of any row, in the order they first appear."""
    fixed = {*SCALAR_COLUMNS, *LIST_COLUMNS}
    return list(dict.fromkeys(k for row in rows for k in row if k not in fixed))


def write_csv(rows, path: Path) -> None:
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=[*SCALAR_COLUMNS, *torque_column_names(rows), *LIST_COLUMNS])
        w.writeheader()
        for row in rows:
            w.writerow(
                {
                    **row,
                    **{
                        c: ";".join(f"{v:.17g}" if isinstance(v, float) else str(v) for v in row[c])
                        for c in LIST_COLUMNS
                    },
                }
            )


def write_parquet(rows, path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = pa.schema(
        [
            ("bag", pa.string()),
            ("variant", pa.string()),
            ("status", pa.string()),
            ("error", pa.string()),
            ("verify", pa.string()),
            ("verify_detail", pa.string()),
            ("max_torque_difference_Nm", pa.float64()),
            ("ticks", pa.int64()),
            ("mode", pa.string()),
            ("bag_seconds", pa.float64()),
            ("replay_seconds", pa.float64()),
            ("replay_cpu_seconds", pa.float64()),
            ("muscles", pa.int64()),
            ("peak_force_N", pa.float64()),
            ("mean_force_N", pa.float64()),
            *((name, pa.float64()) for name in torque_column_names(rows)),
            ("muscle_names", pa.list_(pa.string())),
            ("peak_forces_N", pa.list_(pa.float64())),
            ("mean_forces_N", pa.list_(pa.float64())),
        ]
    )
    pq.write_table(pa.Table.from_pylist(rows, schema=schema), path)


def run_batch(
    bags, variants, runner: TaskRunner, verify: bool = False, tolerance: float = 1e-9, rate=None
) -> list[dict]:
    """Rows for every bag and variant (bag-major order), computed as tasks on `runner`."""
    jobs = [(str(bag), k) for bag in bags for k in range(len(variants))]
    return runner.map(
        replay_job, jobs, label=PROG, variants=runner.share(variants), verify=verify, tolerance=tolerance, rate=rate
    )


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG, description=__doc__.splitlines()[0], epilog="See the module docstring (muscle_ros/tools/batch.py)."
    )
    p.add_argument("bags", nargs="+", type=Path, help="rosbag2 MCAP bag directories or .mcap files")
    p.add_argument("--verify", action="store_true", help="compare the recorded outputs (variant `recorded` only)")
    p.add_argument("--tolerance", type=float, default=1e-9, help="--verify relative tolerance (default 1e-9)")
    p.add_argument(
        "--params-file", action="append", default=[], type=Path, help="a parameter set (repeatable): one variant each"
    )
    p.add_argument(
        "--sweep",
        action="append",
        default=[],
        metavar="[MUSCLE.]PARAMETER=V1,V2",
        help="sweep a muscle parameter (values, or xFACTOR); repeatable (Cartesian product)",
    )
    p.add_argument("--rate", type=float, help="fixed tick rate [Hz] for parameter-file and swept variants")
    p.add_argument(
        "--output", default="muscle_batch", help="PREFIX of PREFIX.csv and PREFIX.parquet (default muscle_batch)"
    )
    p.add_argument("--no-parquet", action="store_true", help="write the CSV only")
    p.add_argument(
        "--workers", type=int, help="local worker processes on 127.0.0.1 (default: CPUs; 0: in this process)"
    )
    p.add_argument(
        "--scheduler", help="a running Dask scheduler (tcp://HOST:8786 or a scheduler file) instead of local workers"
    )
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.workers is not None and args.workers < 0:
            raise ReplayError(f"--workers {args.workers}: must be >= 0")
        if args.rate is not None and not 0 < args.rate < np.inf:
            raise ReplayError(f"--rate {args.rate!r}: must be a positive number of Hz")
        if not args.no_parquet:
            try:
                import pyarrow.parquet  # noqa: F401
            except ImportError:
                raise ReplayError(
                    "Parquet output needs pyarrow: pip install 'muscle_ros[parquet]', or give --no-parquet"
                ) from None
        variants = build_variants(args.params_file, args.sweep)
        started = time.perf_counter()
        with TaskRunner(scheduler=args.scheduler, workers=args.workers) as runner:
            rows = run_batch(args.bags, variants, runner, args.verify, args.tolerance, args.rate)
        elapsed = time.perf_counter() - started
    except (ReplayError, ParamsFileError, TaskError) as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    csv_path = Path(f"{args.output}.csv")
    write_csv(rows, csv_path)
    written = [str(csv_path)]
    if not args.no_parquet:
        write_parquet(rows, Path(f"{args.output}.parquet"))
        written.append(f"{args.output}.parquet")
    failed = [r for r in rows if r["status"] != "ok"]
    differ = [r for r in rows if r["verify"] == "FAILED"]
    print(
        f"{PROG}: {len(rows)} rows ({len(args.bags)} bags x {len(variants)} variants) in {elapsed:.2f} s: "
        f"{len(rows) - len(failed)} ok, {len(failed)} failed, {len(differ)} differ -> {', '.join(written)}"
    )
    for r in failed:
        print(f"{PROG}: failed: {r['bag']} [{r['variant']}]: {r['error']}", file=sys.stderr)
    return 1 if failed or differ else 0


if __name__ == "__main__":
    sys.exit(main())
