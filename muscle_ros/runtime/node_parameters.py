"""The node's ROS parameters: names, defaults, descriptors, and the checks of runtime changes.

Per muscle: `muscles.<name>.<parameter>` with the core's names (core/params.py). Node-level
parameters are in NODE_PARAMETERS. Numbers may be written as integers in YAML (`1000`).
"""

from __future__ import annotations

import math

from muscle_ros.bag.writer import COMPRESSIONS
from muscle_ros.core.params import ALL_NAMES, NUMERIC, STRINGS, ParameterError, Range
from muscle_ros.runtime.record_root import default_root
from muscle_ros.runtime.tracking_mode import MAX_SOLVE_EVERY, MODES, WEIGHTS

# name: (default, read_only, description). read_only ones are fixed at start-up.
NODE_PARAMETERS = {
    "rate_hz": (1000.0, False, "tick rate [Hz] on the node's clock (ROS time: use_sim_time works)"),
    "input_mode": (
        "excitation",
        True,
        "'excitation' (topic excitation, through activation dynamics) or 'activation' (topic activation)",
    ),
    "input_timeout": (0.1, False, "age [s] beyond which an input is stale (excitation -> 0, length held)"),
    "velocity_filter_time_constant": (0.01, False, "low-pass [s] on dL^MT/dt differentiated from stamped lengths"),
    "max_step": (0.002, False, "longest integration step [s]; slower ticks take substeps"),
    "publish_details": (
        True,
        False,
        "also publish muscle_activation, pennation_angle, active_fiber_force, passive_fiber_force (and "
        "musculotendon_geometry with a geometry)",
    ),
    "diagnostics_period": (1.0, True, "period [s] of /diagnostics"),
    "lock_parameters": (False, True, "reject every runtime parameter change (muscle parameters, rate_hz, ...)"),
    "record.root": (
        default_root(),
        True,
        "directory every recording must be under (record.path outside it is refused)",
    ),
    "record.path": ("", False, "bag directory to record to, under record.root ('' = not recording); also ~/record"),
    "record.compression": ("zstd", False, "chunk compression of recordings: none, zstd or lz4"),
    "record.max_file_size": (
        0,
        False,
        "split a recording into <name>_N.mcap files of about this size [bytes] (0 = unlimited; next recording)",
    ),
    "record.max_duration": (
        0.0,
        False,
        "split a recording into <name>_N.mcap files of this duration [s] (0 = unlimited; next recording)",
    ),
    "geometry.file": (
        "",
        True,
        "musculotendon geometry (.npz from muscle_fit_geometry): subscribe joint_states instead of "
        "musculotendon_state, publish joint_torque ('' = no geometry)",
    ),
    "mode": (
        "open_loop",
        True,
        "open_loop (every drive from its input), hybrid, emg_assisted or static_optimization: the drives "
        "solved each tick to track reference_torque (needs geometry.file; docs/tracking.md)",
    ),
    "tracking.alpha": (1.0, False, "weight of the squared torque error per DoF [1/(N m)^2]"),
    "tracking.beta": (1000.0, False, "weight of a tracked muscle's squared distance to its input [1]"),
    "tracking.gamma": (1.0, False, "weight of the solved muscles' squared activations [1]"),
    "tracking.one_tick_ahead": (
        False,
        False,
        "with input_mode excitation: solve the frame as it stands (false: the torque lags by the activation "
        "dynamics), or the activations the muscles will have after the tick's activation dynamics (true: a "
        "smaller residual, twice the solve's cost, excitations that ripple; docs/tracking.md)",
    ),
    "tracking.solve_every": (
        1,
        False,
        "solve the tracking frame on one tick in this many [ticks], the solved drives held between (1 = every "
        "tick; a lower solver rate for a node that cannot afford a solve every tick)",
    ),
    "tracking.predicted_muscles": (
        [""],
        True,
        "the muscles without EMG: predicted in hybrid, kept at their input in emg_assisted",
    ),
    "geometry.ignore_unknown_joints": (
        True,
        True,
        "joint_states names the geometry does not span are ignored and counted (ignored_joints in the inputs "
        "status); false: counted as rejections (unknown_coordinate_name, WARN)",
    ),
}
JOINT_KEYS = {"sign": 1.0, "offset": 0.0}  # geometry.joints.<coordinate>.<key>: the driver's convention, default
RATE_LIMITS = (1.0, 10000.0)  # [Hz]
MIN_STEP = 1e-4  # [s] shortest max_step: the period at 10 kHz (smaller ones only multiply substeps, to a hang)


def muscle_parameter(muscle: str, key: str) -> str:
    return f"muscles.{muscle}.{key}"


def joint_parameter(coordinate: str, key: str) -> str:
    return f"geometry.joints.{coordinate}.{key}"


def joint_map(values: dict) -> dict:
    """{"sign": {c: s}, "offset": {c: o}} from parameters {name: value} (geometry.joints.<c>.<key>)."""
    out = {key: {} for key in JOINT_KEYS}
    for name, value in values.items():
        if name.startswith("geometry.joints."):
            coordinate, _, key = name[len("geometry.joints.") :].rpartition(".")
            if key not in JOINT_KEYS or not coordinate:
                raise ParameterError(f"{name}: expected geometry.joints.<coordinate>.<{'|'.join(JOINT_KEYS)}>")
            out[key][coordinate] = value
    return out


def split_muscle_parameter(name: str):
    """'muscles.<muscle>.<key>' -> (muscle, key), or None for any other name."""
    if not name.startswith("muscles."):
        return None
    muscle, _, key = name[len("muscles.") :].rpartition(".")
    return (muscle, key) if muscle and key in ALL_NAMES else None


def coerce_muscle_value(muscle: str, key: str, value):
    """A ROS parameter value as the core expects it: integers become doubles for numeric keys."""
    if key in NUMERIC and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if key in STRINGS and not isinstance(value, str):
        raise ParameterError(f"muscle '{muscle}': {key} = {value!r} must be a string, one of {list(STRINGS[key])}")
    return value


# Node-level numbers: (allowed range, unit, integer). Integers are accepted for the doubles.
NUMBERS = {
    "rate_hz": (Range(*RATE_LIMITS, False, False), "Hz", False),
    "max_step": (Range(MIN_STEP, math.inf, False, True), "s", False),
    "input_timeout": (Range(0.0, math.inf), "s", False),
    "velocity_filter_time_constant": (Range(0.0, math.inf), "s", False),
    "diagnostics_period": (Range(0.0, math.inf), "s", False),
    "record.max_file_size": (Range(0, math.inf, False, True), "bytes", True),  # 0 = unlimited
    "record.max_duration": (Range(0.0, math.inf, False, True), "s", False),  # 0 = unlimited
    "tracking.alpha": (Range(0.0, math.inf, False), "1/(N m)^2", False),
    "tracking.beta": (Range(0.0, math.inf, False), "1", False),
    "tracking.gamma": (Range(0.0, math.inf), "1", False),
    "tracking.solve_every": (Range(1, MAX_SOLVE_EVERY, False, False), "ticks", True),
}
CHOICES = {"input_mode": ("excitation", "activation"), "record.compression": tuple(COMPRESSIONS), "mode": MODES}


def check_node_value(name: str, value):
    """The value of a node-level parameter in canonical type, or ParameterError with the range."""
    if name in NUMBERS:
        allowed, unit, integer = NUMBERS[name]
        return allowed.check(name, value, unit, integer)
    if name in CHOICES:
        if value not in CHOICES[name]:
            raise ParameterError(f"{name} = {value!r} is not one of {list(CHOICES[name])}")
        return value
    if name in ("publish_details", "lock_parameters", "geometry.ignore_unknown_joints", "tracking.one_tick_ahead"):
        if not isinstance(value, bool):
            raise ParameterError(f"{name} = {value!r} must be true or false")
        return value
    if name == "geometry.file":
        if not isinstance(value, str):
            raise ParameterError(f"geometry.file = {value!r} must be a string (a path)")
        return value
    if name == "record.root":
        if not isinstance(value, str) or not value.strip():
            raise ParameterError(f"record.root = {value!r} must be a directory path")
        return value
    if name == "tracking.predicted_muscles":
        if not isinstance(value, (list, tuple)) or not all(isinstance(m, str) for m in value):
            raise ParameterError(f"{name} = {value!r} must be a list of muscle names")
        return [m for m in value if m]  # the ROS default [""] is the empty list
    if name == "record.path":
        if not isinstance(value, str):
            raise ParameterError(f"record.path = {value!r} must be a string")
        return value
    raise ParameterError(f"unknown parameter {name!r}")


def apply_changes(engine, settings: dict, values: dict) -> dict:
    """Validate {parameter name: value} as one request and apply it to `engine` and `settings`;
    all or nothing (ParameterError, with the reason, changes nothing). Returns the node-level
    values applied. Shared by the node and the replay, so they cannot apply a change differently.
    """
    changes, node_values = {}, {}
    for name, value in values.items():
        split = split_muscle_parameter(name)
        if split is not None:
            muscle, key = split
            if muscle not in engine.index:
                raise ParameterError(f"unknown muscle '{muscle}' in {name}; muscles: {engine.names}")
            changes.setdefault(muscle, {})[key] = coerce_muscle_value(muscle, key, value)
        elif name in NODE_PARAMETERS:
            node_values[name] = check_node_value(name, value)
        elif name != "use_sim_time":
            raise ParameterError(f"parameter {name!r} cannot be changed at runtime")
    if changes:
        engine.set_parameters(changes)  # validates every muscle first: all or nothing
    for name, value in node_values.items():
        settings[name] = value
        if name == "input_timeout":
            engine.set_input_timeout(value)
        elif name == "velocity_filter_time_constant":
            engine.velocity_filter_time_constant = value
            if engine.joints is not None:
                engine.joints.velocity_filter_time_constant = value
        elif name == "max_step":
            engine.bank.max_step = value
        elif name in WEIGHTS and engine.tracking is not None:
            engine.tracking.set_weights(**{name[len("tracking.") :]: value})
        elif name == "tracking.one_tick_ahead" and engine.tracking is not None:
            engine.tracking.one_tick_ahead = value
        elif name == "tracking.solve_every" and engine.tracking is not None:
            engine.tracking.set_solve_every(value)
    return node_values
