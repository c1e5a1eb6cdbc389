"""muscle_batch: golden bags verified, a corrupt bag a failed row (never a failed batch), a sweep as
variants, CSV and Parquet holding the same rows, and the same rows on a real local Dask cluster."""

import csv
import shutil
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from muscle_ros.bag.reader import BagReader
from muscle_ros.distributed import TaskRunner
from muscle_ros.tools import batch

GOLDEN = Path(__file__).parents[1] / "data" / "golden"
BAGS = sorted(p for p in GOLDEN.iterdir() if p.is_dir())
TIMING = ("replay_seconds", "replay_cpu_seconds")


@pytest.fixture
def bags(tmp_path):
    """The golden bags, a file of garbage named .mcap, and an empty bag directory."""
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"\x89MCAP0\r\n" + b"\x00not a record" * 50)
    empty = tmp_path / "empty_bag"
    empty.mkdir()
    return [*BAGS, garbage, empty]


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_verify_golden_bags_and_failed_rows(bags, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(Path(__file__).parents[2])  # hybrid_joint_space names its geometry from the repository root
    status = batch.main([*map(str, bags), "--verify", "--workers", "0", "--output", str(tmp_path / "out")])
    assert status == 1  # two failed rows
    rows = read_csv(tmp_path / "out.csv")
    assert [r["bag"] for r in rows] == [str(b) for b in bags]
    by_bag = {Path(r["bag"]).name: r for r in rows}
    for bag in BAGS:
        r = by_bag[bag.name]
        assert r["status"] == "ok" and r["verify"] == "OK" and "max relative error 0 " in r["verify_detail"], r
        with BagReader(bag) as reader:  # one tick per recorded tendon_force message
            assert int(r["ticks"]) == reader.topics["/tendon_force"].message_count > 0 and r["mode"] == "recorded ticks"
        peaks = [float(v) for v in r["peak_forces_N"].split(";")]
        assert len(peaks) == int(r["muscles"]) == len(r["muscle_names"].split(";"))
        assert float(r["peak_force_N"]) == max(peaks) > float(r["mean_force_N"]) > 0
    assert by_bag["garbage.mcap"]["status"] == "failed" and "garbage.mcap" in by_bag["garbage.mcap"]["error"]
    assert by_bag["empty_bag"]["status"] == "failed" and by_bag["empty_bag"]["error"]
    table = pq.read_table(tmp_path / "out.parquet").to_pylist()
    assert [t["bag"] for t in table] == [r["bag"] for r in rows]
    for t, r in zip(table, rows):
        assert t["status"] == r["status"] and t["error"] == r["error"] and t["verify"] == r["verify"]
        assert [float(v) for v in r["peak_forces_N"].split(";") if v] == t["peak_forces_N"]  # %.17g: exact
    assert "2 failed" in capsys.readouterr().out


def test_sweep_scales_the_force_of_model_1a(tmp_path):
    bag = GOLDEN / "rigid_activation"
    variants = batch.build_variants([], ["max_isometric_force=x1,x2", "m2a.max_isometric_force=500"])
    assert [v.name for v in variants] == [
        "recorded:max_isometric_force=x1,m2a.max_isometric_force=500",
        "recorded:max_isometric_force=x2,m2a.max_isometric_force=500",
    ]
    with TaskRunner(workers=0, progress=False) as engine:
        one, two = batch.run_batch([bag], variants, engine)
    assert one["status"] == two["status"] == "ok" and one["mode"].startswith("fixed rate")
    names = one["muscle_names"]
    i = names.index("m1a")  # model 1a: F = a F_o, and a does not depend on F_o (Anderson (2007) Eq 1)
    assert two["peak_forces_N"][i] == pytest.approx(2 * one["peak_forces_N"][i], rel=1e-12)
    j = names.index("m2a")  # an absolute value: both variants equal there
    assert two["peak_forces_N"][j] == one["peak_forces_N"][j]


def test_sweep_of_an_unknown_parameter_is_a_failed_row(tmp_path):
    variants = batch.build_variants([], ["tendon_stiffness=1"])
    with TaskRunner(workers=0, progress=False) as engine:
        (row,) = batch.run_batch([GOLDEN / "rigid_activation"], variants, engine)
    assert row["status"] == "failed" and "no parameter 'tendon_stiffness'" in row["error"]


def test_bad_sweep_syntax_is_a_usage_error(tmp_path, capsys):
    assert batch.main([str(BAGS[0]), "--sweep", "max_isometric_force", "--output", str(tmp_path / "o")]) == 2
    assert "expected [MUSCLE.]PARAMETER=V1,V2" in capsys.readouterr().err


@pytest.mark.slow
def test_local_cluster_rows_equal_in_process_rows(bags, tmp_path):
    copies = []
    for k in range(3):  # more tasks than workers
        for bag in BAGS:
            copies.append(shutil.copytree(bag, tmp_path / f"{bag.name}_{k}"))
    jobs = [*copies, bags[-2]]
    variants = batch.build_variants([], [])
    with TaskRunner(workers=0, progress=False) as engine:
        reference = batch.run_batch(jobs, variants, engine, verify=True)
    with TaskRunner(workers=2, progress=False) as engine:
        rows = batch.run_batch(jobs, variants, engine, verify=True)
    strip = [{k: v for k, v in r.items() if k not in TIMING} for r in rows]
    assert strip == [{k: v for k, v in r.items() if k not in TIMING} for r in reference]
    assert [r["status"] for r in rows] == ["ok"] * len(copies) + ["failed"]


@pytest.fixture(scope="module")
def joint_space_bag(tmp_path_factory):
    """2 s of walk36 recorded by the node's engine in joint space (walk36_bag.py)."""
    import walk36_bag

    return walk36_bag.record(tmp_path_factory.mktemp("joint_space"), "walk36_joint_space", seconds=2.0)["recording"]


def recorded_torques(bag):
    """(coordinates, ticks x coordinates) of a recording's joint_torque messages, decoded here."""
    from muscle_ros.bag.cdr import decode_joint_state

    with BagReader(bag) as reader:
        msgs = [decode_joint_state(m.data) for m in reader.messages(topics=["/joint_torque"])]
    return msgs[0].names, np.array([m.effort for m in msgs])


def test_joint_space_rows_carry_torques_and_other_rows_empty_columns(joint_space_bag, tmp_path):
    bags = [joint_space_bag, GOLDEN / "rigid_activation"]
    assert batch.main([*map(str, bags), "--verify", "--workers", "0", "--output", str(tmp_path / "out")]) == 0
    rows = read_csv(tmp_path / "out.csv")
    table = pq.read_table(tmp_path / "out.parquet").to_pylist()
    names, tau = recorded_torques(joint_space_bag)
    assert names == ["ankle_angle_r", "knee_angle_r"] and tau.shape == (200, 2) and np.abs(tau).max() > 10
    joint, muscle = rows
    assert (
        joint["verify"] == "OK"
        and float(joint["max_torque_difference_Nm"]) == 0.0 == table[0]["max_torque_difference_Nm"]
    )
    for j, c in enumerate(names):  # the recorded torques' own peak |tau| and mean, in CSV (%.17g) and Parquet
        peak, mean = f"{c}_peak_abs_torque_Nm", f"{c}_mean_torque_Nm"
        assert float(joint[peak]) == table[0][peak] == pytest.approx(np.abs(tau[:, j]).max(), rel=1e-12)
        assert float(joint[mean]) == table[0][mean] == pytest.approx(tau[:, j].mean(), rel=1e-12)
        assert muscle[peak] == muscle[mean] == "" and table[1][peak] is None and table[1][mean] is None
    assert muscle["status"] == "ok" and muscle["verify"] == "OK" and muscle["max_torque_difference_Nm"] == ""
    assert table[1]["max_torque_difference_Nm"] is None


def test_torque_difference_of_replays_that_do_not_pair_up():
    a = [np.array([1.0, -2.0]), np.array([0.5, 0.0])]
    assert batch.max_torque_difference(a, [np.array([1.0, -2.5]), np.array([0.5, 0.25])]) == 0.5
    assert batch.max_torque_difference(a, a[:1]) == float("inf")


def test_rows_of_bags_with_other_coordinates_leave_each_others_columns_empty(tmp_path):
    rows = [
        {
            **batch.empty_row("a", "recorded"),
            "status": "ok",
            "knee_peak_abs_torque_Nm": 3.5,
            "knee_mean_torque_Nm": -1.25,
        },
        {
            **batch.empty_row("b", "recorded"),
            "status": "ok",
            "pelvis_tx_peak_abs_torque_N": 7.0,
            "pelvis_tx_mean_torque_N": 2.0,
        },
        batch.empty_row("c", "recorded"),
    ]
    batch.write_csv(rows, tmp_path / "o.csv")
    batch.write_parquet(rows, tmp_path / "o.parquet")
    csv_rows, table = read_csv(tmp_path / "o.csv"), pq.read_table(tmp_path / "o.parquet")
    columns = [
        "knee_peak_abs_torque_Nm",
        "knee_mean_torque_Nm",
        "pelvis_tx_peak_abs_torque_N",
        "pelvis_tx_mean_torque_N",
    ]
    assert (
        list(csv_rows[0])[len(batch.SCALAR_COLUMNS) : -len(batch.LIST_COLUMNS)] == columns
    )  # after the scalars, in order
    assert [r["knee_mean_torque_Nm"] for r in csv_rows] == ["-1.25", "", ""]
    assert [r["pelvis_tx_peak_abs_torque_N"] for r in csv_rows] == ["", "7.0", ""]
    assert table.column("knee_peak_abs_torque_Nm").to_pylist() == [3.5, None, None]
    assert table.column("pelvis_tx_mean_torque_N").to_pylist() == [None, 2.0, None]
    assert batch.torque_columns({"knee": "rad", "pelvis_tx": "m"}) == [tuple(columns[:2]), tuple(columns[2:])]


@pytest.mark.parametrize("bag", [b for b in BAGS if "joint" not in b.name], ids=lambda b: b.name)
def test_force_statistics_of_compiled_runs_are_the_recorded_forces(bag):
    """Peak and mean tendon force per muscle, taken a compiled run at a time (on_run), equal those of
    the recorded tendon_force messages (which the golden bags reproduce exactly), summed tick after
    tick: the same numbers to the last digit as the per-tick observer."""
    from muscle_ros.bag.cdr import decode_joint_state
    from muscle_ros.tools.replay import open_source, replay_offline

    with BagReader(bag) as reader:
        recorded = [
            decode_joint_state(m.data).effort for m in reader.messages(topics=["/tendon_force"], order="sequence")
        ]
    peak, total = recorded[0].copy(), recorded[0].copy()
    for force in recorded[1:]:
        peak, total = np.maximum(peak, force), total + force
    runs = []

    def stats_of(by_run: bool):
        stats = batch.ForceStats()
        on_run = (lambda tick_times, forces: (runs.append(len(forces)), stats.add_forces(forces))) if by_run else None
        source = open_source(bag)
        try:
            replay_offline(source, write=False, on_tick=stats, on_run=on_run, progress=False)
        finally:
            source.reader.close()
        return stats

    for stats in (stats_of(True), stats_of(False)):
        assert stats.ticks == len(recorded)
        assert stats.peak.tobytes() == peak.tobytes() and stats.total.tobytes() == total.tobytes()
    assert sum(runs) == len(recorded) and len(runs) < len(recorded) / 10  # runs of many ticks each
