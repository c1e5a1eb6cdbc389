"""Every compiled signature the bank and the engine use is compiled at construction (warm-up),
never inside a step: the dispatchers' signature lists do not grow once a bank and engine exist."""

import numpy as np

from muscle_ros.bag import cdr
from muscle_ros.core import MuscleBank, kernel
from muscle_ros.runtime import compiled_tick, input_rules, raw_inputs
from muscle_ros.runtime.engine import Engine
from muscle_ros.runtime.node_tick import NodeTick

MUSCLES = {
    "e": {
        "model": "3b",
        "curves": "thelen2003",
        "max_isometric_force": 1000.0,
        "optimal_fiber_length": 0.1,
        "tendon_slack_length": 0.2,
    },
    "r": {"model": "2a", "max_isometric_force": 500.0, "optimal_fiber_length": 0.08, "tendon_slack_length": 0.1},
    "s": {"model": "1a", "max_isometric_force": 100.0},
}
DISPATCHERS = (
    kernel.step,
    kernel.run,
    kernel.reset,
    kernel.restart,
    kernel.keep_fiber_lengths,
    input_rules.take_drive,
    input_rules.take_lengths,
    input_rules.held_inputs,
    raw_inputs.apply_batch,
    compiled_tick.tick,
    compiled_tick.start_first_inputs,
    compiled_tick.step,
)


def signatures():
    return [len(d.signatures) for d in DISPATCHERS]


def test_inputs_of_any_array_kind_never_compile():
    for mode in ("excitation", "activation"):
        bank = MuscleBank(MUSCLES, input_mode=mode)
        engine = Engine(MUSCLES, input_mode=mode)
        before = signatures()
        lmt = bank.nominal_length()
        readonly = np.frombuffer(lmt.tobytes())  # as decoded messages are
        strided = np.repeat(lmt, 2)[::2]
        for drive, lengths, speeds in (
            ([0.5, 0.2, 1.0], list(lmt), [0, 0, 0]),
            (0.3, readonly, np.zeros(3, np.float32)),
            (np.array([1, 0, 1]), strided, 0.0),
        ):
            bank.step(1e-3, drive, lengths, speeds)
            bank.step(5e-3, drive, lengths, speeds)
        bank.run(1e-3, np.full((3, 3), 0.4), np.tile(readonly, (3, 1)), 0.0)  # a record in one call
        bank.reset(readonly, 0.0, 0.2)
        bank.set_parameters({"e": {"max_isometric_force": 900.0}})
        names = list(MUSCLES)
        for velocity in ([0.0, 0.0, 0.0], []):
            data = cdr.decode_joint_state(cdr.encode_joint_state(0, 1, "", names, lmt, velocity, []))
            engine.on_lengths(data.names, data.position, data.velocity, 1_000_000, 1_000_000)
            engine.on_drive(data.names, data.position * 0.0 + 0.4, 1_000_000)
        engine.tick(2_000_000, 1e-3)
        engine.reset()
        assert signatures() == before


def test_the_node_tick_never_compiles():
    """NodeTick (the node's and the replay's per-message path and tick) on raw messages of every
    kind: batches, single messages, new name lists, malformed bytes, both input modes."""
    names = list(MUSCLES)
    for mode in ("excitation", "activation"):
        engine = Engine(MUSCLES, input_mode=mode)
        node = NodeTick(engine, {"input_mode": mode, "rate_hz": 1000.0, "publish_details": True})
        before = signatures()
        lmt = engine.bank.nominal_length()
        good = cdr.encode_joint_state(0, 1, "", names, lmt, [0.0] * 3, [])
        items = [
            (mode, cdr.encode_joint_state(0, 1, "", names, [0.4] * 3, [], []), 1_000_000),
            ("musculotendon_state", good, 1_000_000),
            ("musculotendon_state", cdr.encode_joint_state(0, 2, "", names[::-1], lmt[::-1], [], []), 1_100_000),
            ("musculotendon_state", good[:-3], 1_200_000),
            (mode, b"\x00\x01junk", 1_300_000),
        ]
        node.on_inputs(items)
        node.on_input(mode, items[0][1], 1_500_000)
        for t in (2_000_000, 3_000_000):
            assert len(node.tick(t)) == 6
        assert len(node.step(items, 4_000_000)[0]) == len(node.step([], 5_000_000)[0]) == 6  # the node's tick
        assert signatures() == before


def test_a_tracking_node_tick_never_compiles(tmp_path):
    """The hybrid mode (joint space, a geometry, torque tracking) through fresh and stale references:
    no compiled function of the package gains a signature after the engine is built (its tick calls
    some compiled pieces on their own, which the warm-up compiles too)."""
    import sys
    from pathlib import Path

    import numba
    import yaml

    from muscle_ros.runtime.params_file import read_parameters

    root = Path(__file__).resolve().parents[2]
    config = yaml.safe_load((root / "config" / "lower_limb.yaml").read_text())["/**"]["ros__parameters"]["muscles"]
    names = ["hamstrings_r", "glut_max_r", "iliopsoas_r", "rect_fem_r", "vasti_r", "gastroc_r", "soleus_r", "tib_ant_r"]
    node_params = {
        "mode": "hybrid",
        "input_timeout": 0.2,
        "tracking": {"beta": 100.0, "predicted_muscles": ["glut_max_r", "iliopsoas_r"]},
        "geometry": {"file": str(root / "config" / "geometry" / "gait10dof18musc.npz")},
        "muscle_names": names,
        "muscles": {m: config[m] for m in names},
    }
    (tmp_path / "p.yaml").write_text(yaml.safe_dump({"muscle_node": {"ros__parameters": node_params}}))
    params = read_parameters(tmp_path / "p.yaml")
    engine = Engine.from_settings(params.muscles, params.settings, params.joint_map)
    node = NodeTick(engine, dict(params.settings))

    def package_signatures():
        return {
            f"{module.__name__}.{name}": len(f.signatures)
            for module in list(sys.modules.values())
            if getattr(module, "__name__", "").startswith("muscle_ros")
            for name, f in vars(module).items()
            if isinstance(f, numba.core.registry.CPUDispatcher)
        }

    before = package_signatures()
    coordinates = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
    pose = cdr.encode_joint_state(0, 1, "", coordinates, [0.3, -0.6, 0.1], [0.0] * 3, [])
    excitation = cdr.encode_joint_state(0, 1, "", names, [0.3] * len(names), [], [])
    reference = cdr.encode_joint_state(0, 1, "", coordinates, [], [], [20.0, -10.0, -15.0])
    for k in range(1, 500):  # a fresh reference, then none: the open-loop fallback
        t = k * 1_000_000
        items = [("joint_states", pose, t), ("excitation", excitation, t)]
        node.on_inputs(items + ([("reference_torque", reference, t)] if k < 200 else []))
        node.tick(t)
    assert engine.tracking.stats.solved > 0 and engine.tracking.stats.fallback > 0
    assert package_signatures() == before
