"""Calibration (muscle_ros/calibration, muscle_calibrate) on CEINMS-RT's LowerLimbModel trials
(test/data/ceinms, Apache-2.0, see its PROVENANCE.md)."""

import math
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from dask_harness import LocalDaskCluster

from muscle_ros.calibration import activation, ceinms, trials
from muscle_ros.calibration.optimise import PopulationEvaluator, optimise, select_prior_weight
from muscle_ros.calibration.problem import Problem
from muscle_ros.calibration.setup_file import DEFAULT, SetupError, load_setup
from muscle_ros.calibration.storage import StorageError, read_storage
from muscle_ros.distributed import TaskRunner
from muscle_ros.runtime.params_file import load_parameters, read_parameters
from muscle_ros.tools import calibrate

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).parents[1] / "data" / "ceinms"
WALK36, WALK45 = DATA / "data" / "walk36", DATA / "data" / "walk45"
PARAMS = ROOT / "config" / "ceinms_lowerlimb_r.yaml"


@pytest.fixture(scope="module")
def problem():
    base = read_parameters(PARAMS).muscles
    return Problem(
        base, ceinms.CEINMS_MUSCLES, ceinms.DOFS, ceinms.STRENGTH_GROUPS, DEFAULT.specs(ceinms.CEINMS_MUSCLES)
    )


@pytest.fixture(scope="module")
def walk36():
    return trials.load_trial(WALK36, ceinms.CEINMS_MUSCLES, ceinms.muscle_channels(), ceinms.DOFS)


def test_storage_reader_and_its_errors(tmp_path):
    ik = read_storage(WALK36 / "ik.sto")
    assert ik.in_degrees and ik.time.size == 6097 and ik.time[1] == pytest.approx(0.01)
    assert ik.angles("knee_angle_r")[0] == pytest.approx(math.radians(-9.03192846))  # the file's first row, degrees
    with pytest.raises(StorageError, match="no column 'knee_angle_l'"):
        ik.column("knee_angle_l")
    bad = tmp_path / "bad.sto"
    bad.write_text("header\ntime\ta\n0\t1\n")
    with pytest.raises(StorageError, match="no 'endheader'"):
        read_storage(bad)


def test_neural_filter_is_ceinms_recursion():
    """u_k = alpha e_k - beta1 u_(k-1) - beta2 u_(k-2) (CEINMS), written out as a loop here."""
    rng = np.random.default_rng(0)
    e = rng.uniform(0, 1, 300)
    c1, c2 = -0.6, -0.3
    b1, b2 = c1 + c2, c1 * c2
    alpha = 1 + b1 + b2
    u = np.empty_like(e)
    prev1 = prev2 = e[0]  # at rest at the first value
    for k, x in enumerate(e):
        u[k] = alpha * x - b1 * prev1 - b2 * prev2
        prev2, prev1 = prev1, u[k]
    np.testing.assert_allclose(activation.neural_filter(e, c1, c2), u, rtol=1e-12, atol=1e-14)
    assert activation.neural_filter(np.full(50, 0.3))[-1] == pytest.approx(0.3)  # unit gain


def test_shape_factor_and_delay_closed_forms():
    assert activation.shape(np.array(0.5), -3.0) == pytest.approx(math.expm1(-1.5) / math.expm1(-3.0))
    np.testing.assert_array_equal(activation.shape(np.array([0.2, 0.7]), 0.0), [0.2, 0.7])  # A -> 0: linear
    u = np.arange(20.0)[None, :] * np.array([[1.0], [2.0]])  # 2 muscles x 20 samples
    out = activation.delayed(u, np.arange(10.0, 15.0), np.array([0.03, 0.015]), 0.01)
    np.testing.assert_allclose(out[0, 0], np.arange(7.0, 12.0))  # 3 samples back
    np.testing.assert_allclose(out[1, 1], 2 * np.arange(8.5, 13.5))  # 1.5 samples back, interpolated


def test_population_in_one_bank_equals_each_candidate_alone(problem, walk36):
    w = trials.window(walk36, 20, 21)
    rng = np.random.default_rng(3)
    population = problem.lower + rng.uniform(size=(5, len(problem.specs))) * (problem.upper - problem.lower)
    together = problem.window_objective(population, w)
    alone = np.vstack([problem.window_objective(x[None], w) for x in population])
    np.testing.assert_allclose(together, alone, rtol=1e-12)
    assert np.ptp(together[:, 0]) > 0  # the candidates differ


def test_a_window_starts_at_equilibrium_not_with_a_transient(problem, walk36):
    """The window 20-21 s alone against the same frames at the end of 19-21 s: the elastic fibres
    start at equilibrium with the first frame (dF^T/dt = 0, which the first step corrects), so the
    torques agree from the second frame on and to 1e-3 after 0.1 s, instead of starting at L_o
    (measured: 9.6 N m at the knee at the second frame, 3.4 N m after 0.1 s)."""
    short = problem.simulate(problem.initial[None], trials.window(walk36, 20, 21))["torque"][0]
    long = problem.simulate(problem.initial[None], trials.window(walk36, 19, 21))["torque"][0][-short.shape[0] :]
    scale = np.abs(long).max(axis=0)
    assert np.all(np.abs(short[1:10] - long[1:10]) < 0.05 * scale)
    np.testing.assert_allclose(short[10:], long[10:], atol=1e-3 * scale.max())


def test_torque_is_linear_in_strength_and_objective_is_ceinms(problem, walk36):
    """Activation given, F_o only scales the normalised dynamics (rigid: F^T = F_o (a f_L f_V + f_PE)
    cos(alpha); elastic, the shipped 3b: the fibre-length ODE is in F / F_o), so F^T is linear in F_o."""
    w = trials.window(walk36, 30, 31)
    half = problem.initial.copy()
    for i, s in enumerate(problem.specs):
        if s.kind == "strength":
            half[i] = 0.5
    sim = problem.simulate(problem.initial[None], w)
    full = sim["torque"][0]
    np.testing.assert_allclose(problem.simulate(half[None], w)["torque"][0], 0.5 * full, rtol=1e-9, atol=1e-9)
    # CEINMS's torque term: sum of squared errors over the ID torque's variance, per frame
    terms = problem.window_objective(problem.initial[None], w)[0]
    expected = np.sum((full - w.torque) ** 2, axis=0) / (w.frames.size * np.var(w.torque, axis=0))
    np.testing.assert_allclose(terms[:2], expected, rtol=1e-12)
    lo = np.array([problem.base[m]["optimal_fiber_length"] for m in problem.muscles])
    ls = np.array([problem.base[m]["tendon_slack_length"] for m in problem.muscles])
    fibre = np.mean(np.maximum(0, np.abs(sim["fiber_length"][0] / lo - 1) - 0.5) ** 2)
    slack = np.mean(np.maximum(0, (ls - sim["tendon_length"][0]) / ls) ** 2)
    assert terms[2] == pytest.approx(10 * fibre + 10 * slack, rel=1e-12) and 0 < terms[2] < 0.1


def test_rest_level_is_the_percentile_removed_and_rescaled():
    """clip((e - r) / (1 - r), 0, 1), r the channel's P-th percentile (trials.py), by hand here."""
    rng = np.random.default_rng(5)
    e = {"a": 0.06 + rng.uniform(0, 0.3, 1001), "b": rng.uniform(-0.01, 0.5, 1001)}
    out, rest = trials.without_rest(e, 1.0)
    r = np.sort(e["a"])[10]  # 1 % of 1000 intervals: an exact order statistic
    assert rest["a"] == pytest.approx(r, rel=1e-12) and rest["b"] == 0.0  # an undershoot below zero is no floor
    np.testing.assert_allclose(out["a"], np.clip((e["a"] - r) / (1 - r), 0, 1), rtol=1e-14)
    np.testing.assert_array_equal(out["b"], np.clip(e["b"], 0, 1))
    assert trials.without_rest(e, None) == (e, {})
    with pytest.raises(StorageError, match="not below 1"):
        trials.without_rest({"c": np.full(10, 2.0)}, 1.0)


def test_walk45_soleus_rests_on_a_floor_that_the_trial_loader_removes():
    """walk45's soleus envelope never drops below ~0.06 (walk36's: ~0.001): a floor, not a gain."""
    raw = read_storage(WALK45 / "emgFilt.sto").column("soleus_r")
    given = trials.load_trial(
        WALK45, ceinms.CEINMS_MUSCLES, ceinms.muscle_channels(), ceinms.DOFS, rest_percentile=None
    )
    removed = trials.load_trial(WALK45, ceinms.CEINMS_MUSCLES, ceinms.muscle_channels(), ceinms.DOFS)
    r = removed.rest["soleus_r"]
    assert r == pytest.approx(np.percentile(raw, 1)) and 0.05 < r < 0.07 and given.rest == {}
    i = ceinms.CEINMS_MUSCLES.index("soleus_r")
    np.testing.assert_allclose(
        removed.excitation[i], activation.neural_filter(np.clip((raw - r) / (1 - r), 0, 1)), rtol=1e-12, atol=1e-15
    )
    np.testing.assert_allclose(
        given.excitation[i], activation.neural_filter(np.clip(raw, 0, 1)), rtol=1e-12, atol=1e-15
    )
    assert removed.excitation[i].min() < 0.01 < given.excitation[i].min()


def test_geometry_cache_matches_opensim(tmp_path):
    """The shipped geometry.npz against OpenSim 4.6 recomputed for the first frames."""
    pytest.importorskip("opensim")
    from muscle_ros.calibration import opensim_geometry

    lines = (WALK36 / "ik.sto").read_text().splitlines()
    end = lines.index("endheader")
    short = tmp_path / "ik.sto"
    short.write_text("\n".join(lines[: end + 2] + lines[end + 2 : end + 2 + 300 : 30]) + "\n")
    got = opensim_geometry.compute(
        DATA / "model" / "gait2392.osim", short, list(ceinms.CEINMS_MUSCLES), list(ceinms.DOFS)
    )
    with np.load(WALK36 / "geometry.npz") as f:
        np.testing.assert_allclose(got["lmt"], f["lmt"][:300:30], rtol=1e-12)
        np.testing.assert_allclose(got["moment_arms"], f["moment_arms"][:300:30], rtol=1e-9, atol=1e-12)
    soleus, ankle = ceinms.CEINMS_MUSCLES.index("soleus_r"), 0
    assert np.all(got["moment_arms"][:, soleus, ankle] < -0.02)  # a plantarflexor: negative about ankle_angle_r


def _optimise(engine, problem, windows, progress=False):
    return optimise(PopulationEvaluator(engine, problem, windows, chunks=2), "cma", 3, 6, seed=5, progress=progress)


@pytest.mark.slow
def test_seeded_calibration_equal_on_a_cluster_with_a_killed_worker(problem, walk36, tmp_path):
    windows = [trials.window(walk36, 12, 12.5), trials.window(walk36, 40, 40.5)]
    with TaskRunner(workers=0, progress=False) as engine:
        reference = _optimise(engine, problem, windows)
    cluster = LocalDaskCluster(tmp_path, workers=2)
    killed = []

    def kill_after_first_generation(done, total):
        if done == 1 and not killed:
            cluster.kill_worker(0)
            killed.append(done)

    try:
        with TaskRunner(scheduler=cluster.scheduler_file, progress=False) as engine:
            result = _optimise(engine, problem, windows, progress=kill_after_first_generation)
            deadline = time.monotonic() + 30.0  # the scheduler may learn of the death after the run (heartbeat)
            while engine.worker_count() != 1 and time.monotonic() < deadline:
                time.sleep(0.1)
            assert killed and engine.worker_count() == 1
    finally:
        cluster.close()
    assert result.objective == reference.objective and result.evaluations == reference.evaluations == 18
    np.testing.assert_array_equal(result.x, reference.x)
    assert reference.history[-1][1] <= reference.history[0][1]


def test_cross_validation_in_lockstep_equals_each_fit_alone(problem, walk36):
    """select_prior_weight runs every fold and prior weight together; each held-out J must be
    the one of that fit run alone (optimise on the other windows, then J on the held-out one)."""
    windows = [trials.window(walk36, 12, 12.4), trials.window(walk36, 30, 30.4), trials.window(walk36, 40, 40.4)]
    weights = np.array([1.0, 0.5, 1.5])
    grid = (0.0, 0.1, 1.0)
    with TaskRunner(workers=0, progress=False) as engine:
        chosen, held = select_prior_weight(engine, problem, windows, 3, 6, 4, grid=grid, weights=weights)
        alone = {lam: [] for lam in grid}
        for k in range(len(windows)):
            rest = [i for i in range(len(windows)) if i != k]
            fit = PopulationEvaluator(engine, problem, [windows[i] for i in rest], weights=weights[rest])
            score = PopulationEvaluator(engine, problem, [windows[k]])
            for lam in grid:
                r = optimise(fit, "cma", 3, 6, 4, progress=False, prior_weight=lam)
                alone[lam].append(float(score(r.x[None])[0]))
    assert held == alone
    totals = {lam: float(np.dot(weights, v)) for lam, v in alone.items()}
    assert totals[chosen] == min(totals.values())


def test_differential_evolution_runs_seeded(problem, walk36):
    windows = [trials.window(walk36, 12, 12.5)]
    with TaskRunner(workers=0, progress=False) as engine:
        a = optimise(PopulationEvaluator(engine, problem, windows), "de", 2, 6, seed=2, progress=False)
        b = optimise(PopulationEvaluator(engine, problem, windows), "de", 2, 6, seed=2, progress=False)
    assert a.objective == b.objective and a.evaluations == b.evaluations > 0
    np.testing.assert_array_equal(a.x, b.x)


def test_muscle_calibrate_writes_a_loadable_parameter_file(tmp_path, capsys):
    out = tmp_path / "calibrated.yaml"
    status = calibrate.main(
        [
            "--params-file",
            str(PARAMS),
            "--trial",
            f"{WALK36}@20-21",
            "--validate",
            str(WALK45),
            "--generations",
            "2",
            "--popsize",
            "4",
            "--workers",
            "0",
            "--compare-subject",
            str(DATA / "data" / "subjectCalibrated.xml"),
            "--output",
            str(out),
        ]
    )
    assert status == 0, capsys.readouterr().err
    params = load_parameters(out.read_text(), str(out))  # what muscle_node's parameter rules accept
    base = read_parameters(PARAMS)
    assert params.settings["input_mode"] == "activation" and list(params.muscles) == list(base.muscles)
    provenance = yaml.safe_load((tmp_path / "calibrated.provenance.yaml").read_text())
    assert provenance["seed"] == 1 and provenance["windows"] == [{"trial": str(WALK36), "start_s": 20.0, "end_s": 21.0}]
    strength = provenance["calibrated"]["strength.soleus"]
    assert params.muscles["soleus_r"]["max_isometric_force"] == pytest.approx(
        strength * base.muscles["soleus_r"]["max_isometric_force"]
    )
    assert set(provenance["activation"]["shape_factor"]) == set(ceinms.CEINMS_MUSCLES)
    assert provenance["emg_rest"]["percentile"] == 1.0
    assert provenance["emg_rest"]["levels"][str(WALK45)]["soleus_r"] == pytest.approx(
        np.percentile(read_storage(WALK45 / "emgFilt.sto").column("soleus_r"), 1)
    )
    report = (tmp_path / "calibrated.report.md").read_text()
    assert "| validation | walk45 | 0-59.04 s | calibrated |" in report and "| CEINMS-RT subject |" in report
    assert "| validation | walk45 | 0-59.04 s | CEINMS-RT subject, EMG as given |" in report
    assert (tmp_path / "calibrated.torques.png").stat().st_size > 10_000


def test_ceinms_subject_runs_rigid_and_no_rest_leaves_the_envelopes_as_given(problem, tmp_path, capsys):
    fixed, x = calibrate.subject_problem(DATA / "data" / "subjectCalibrated.xml", problem)
    assert {p["model"] for p in fixed.base.values()} == {"2b"} and {p["model"] for p in problem.base.values()} == {"3b"}
    out = tmp_path / "c.yaml"
    status = calibrate.main(
        [
            "--params-file",
            str(PARAMS),
            "--trial",
            f"{WALK36}@20-21",
            "--emg-rest",
            "none",
            "--generations",
            "1",
            "--popsize",
            "2",
            "--workers",
            "0",
            "--output",
            str(out),
        ]
    )
    assert status == 0, capsys.readouterr().err
    provenance = yaml.safe_load((tmp_path / "c.provenance.yaml").read_text())
    assert provenance["emg_rest"] == {"percentile": None, "levels": {str(WALK36): {}}}
    with pytest.raises(SystemExit):
        calibrate.main(["--params-file", str(PARAMS), "--trial", str(WALK36), "--emg-rest", "60", "--output", str(out)])
    assert "must lie in [0, 50)" in capsys.readouterr().err


def test_setup_file_defaults_xml_channels_and_refusals(tmp_path):
    shipped = load_setup(ROOT / "config" / "calibration" / "ceinms_lowerlimb.yaml")
    assert shipped == DEFAULT and len(DEFAULT.specs(ceinms.CEINMS_MUSCLES)) == 6 + 3 * 11 + 1  # 40 values as CEINMS-RT
    xml = tmp_path / "setup.yaml"
    xml.write_text(
        f"channels: {DATA / 'data' / 'subjectCalibrated.xml'}\ncalibrate: [strength, delay]\nranges: {{delay: [0.05, "
        "0.2]}\n"
    )
    setup = load_setup(xml)
    assert setup.channels == ceinms.CHANNELS  # the subject XML's <Channels>
    specs = setup.specs(["soleus_r", "med_gas_r", "lat_gas_r"])
    assert [s.name for s in specs] == ["strength.soleus", "strength.gastrocnemii", "delay"] and specs[-1].lower == 0.05
    p = Problem(
        read_parameters(PARAMS).muscles,
        ["soleus_r", "med_gas_r", "lat_gas_r"],
        ceinms.DOFS,
        setup.groups(["soleus_r", "med_gas_r", "lat_gas_r"]),
        specs,
    )
    assert p.values(p.initial)["shape_factor"].tolist() == [-0.5] * 3  # not calibrated: stays at its start
    for text, message in [
        ("ranges: {shape_factor: [-3.5, -1]}", r"ranges.shape_factor: \[-3.5, -1\] must lie within \(-3.0, 0.0\)"),
        ("ranges: {strength: [2, 1]}", "lower <= upper"),
        ("calibrate: [strength, gain]", "gain not among"),
        ("strength_groups: {all: [soleus_r, med_gas_r], x: [soleus_r]}", "soleus_r in more than one group"),
        ("strength_groups: {tri: [soleus_r]}", "med_gas_r in no group"),
        ("channel: {}", "keys among"),
    ]:
        bad = tmp_path / "bad.yaml"
        bad.write_text(text + "\n")
        with pytest.raises(SetupError, match=message):
            load_setup(bad).specs(["soleus_r", "med_gas_r"])


def test_muscle_calibrate_rejects_a_bad_window(tmp_path, capsys):
    status = calibrate.main(
        ["--params-file", str(PARAMS), "--trial", f"{WALK36}@5-3", "--output", str(tmp_path / "c.yaml")]
    )
    assert status == 2 and "must be START-END with END > START" in capsys.readouterr().err


def test_geometry_cache_is_reused_and_remade_when_its_inputs_change(tmp_path, monkeypatch):
    from muscle_ros.calibration import opensim_geometry

    ik = tmp_path / "ik.sto"
    ik.write_text((WALK36 / "ik.sto").read_text())
    calls = []

    def fake(osim, ik_path, muscles, dofs):
        calls.append(ik_path)
        return {
            "time": np.arange(3.0),
            "lmt": np.full((3, len(muscles)), float(len(calls))),
            "moment_arms": np.zeros((3, len(muscles), len(dofs))),
        }

    monkeypatch.setattr(opensim_geometry, "compute", fake)
    osim, cache, names = DATA / "model" / "gait2392.osim", tmp_path / "geometry.npz", list(ceinms.CEINMS_MUSCLES)
    first = opensim_geometry.cached(osim, ik, names, list(ceinms.DOFS), cache)
    again = opensim_geometry.cached(osim, ik, names, list(ceinms.DOFS), cache)
    assert len(calls) == 1 and np.array_equal(first["lmt"], again["lmt"])  # read back, not recomputed
    ik.write_text(ik.read_text().replace("0.01000000", "0.01000001", 1))  # another IK file
    assert opensim_geometry.cached(osim, ik, names, list(ceinms.DOFS), cache)["lmt"][0, 0] == 2.0 and len(calls) == 2
    opensim_geometry.cached(osim, ik, names, ["knee_angle_r"], cache)  # other DoFs
    assert len(calls) == 3
