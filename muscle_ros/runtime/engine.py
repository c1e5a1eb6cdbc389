"""The engine shared by the live node and the offline replay: inputs held per muscle, ticks.

No ROS here. Callers hand in the contents of decoded JointState messages and the clock's time
in ns; the engine applies the input rules (README, "Inputs"), holds each muscle's latest inputs
(zero-order hold), treats stale inputs safely, and steps the MuscleBank at each tick.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from muscle_ros.core import MuscleBank, ParameterError
from muscle_ros.core.bank import MAX_SPEED, BankOutputs
from muscle_ros.core.kernel import FORCE
from muscle_ros.runtime import compiled_tick, input_rules
from muscle_ros.runtime.compiled_tick import MAX_TICK_DT, NO_TICK  # noqa: F401 (MAX_TICK_DT: the engine's API)
from muscle_ros.runtime.input_rules import (  # noqa: F401 (the reasons are the engine's API)
    CLAMPED,
    DUPLICATE_NAME,
    INVALID_LENGTH,
    MISMATCHED_LENGTHS,
    NEVER,
    NON_FINITE,
    UNKNOWN_NAME,
    name_layout,
)
from muscle_ros.runtime.joint_space import JointInputs, load_geometry
from muscle_ros.runtime.tracking_mode import OPEN_LOOP, TrackingMode


@dataclass
class Tick:
    """What one tick computed: the bank's outputs and which muscles ran on substituted inputs."""

    time_ns: int
    dt: float  # [s]
    outputs: BankOutputs
    drive_stale: np.ndarray  # excitation/activation older than input_timeout (or never received): 0 used
    length_stale: np.ndarray  # L^MT older than input_timeout: last value held, velocity 0
    length_missing: np.ndarray  # no L^MT received yet: nominal length L_s + L_o cos(alpha_o) used
    joint_torque: np.ndarray | None = None  # with a geometry: tau per coordinate [N m or N] (joint_space.py)
    drive_used: np.ndarray | None = None  # in a tracking mode: the drive the bank was stepped with (tracking_mode.py)


class Engine:
    """Holds inputs, applies the input rules and steps the bank at each tick.

    muscles: {name: parameter dict}; input_mode: 'excitation' or 'activation';
    input_timeout [s]: age beyond which an input is stale; velocity_filter_time_constant [s]:
    low-pass on the velocity differentiated from stamped lengths when a message has none.
    joints: a joint_space.JointInputs: L^MT and dL^MT/dt then come from joint_states through its
    geometry (on_joint_states), and each tick also gives the joint torques. tracking: a
    tracking_mode.TrackingMode (joint space only): each tick's drives then come from its solve.
    """

    def __init__(
        self,
        muscles: dict,
        input_mode: str = "excitation",
        input_timeout: float = 0.1,
        velocity_filter_time_constant: float = 0.01,
        max_step: float | None = None,
        joints=None,
        tracking=None,
    ):
        if not (isinstance(input_timeout, (int, float)) and input_timeout > 0):
            raise ParameterError(f"input_timeout = {input_timeout!r} [s] must be > 0")
        kwargs = {} if max_step is None else {"max_step": max_step}
        self.bank = MuscleBank(muscles, input_mode=input_mode, **kwargs)
        self.input_timeout = float(input_timeout)
        self.velocity_filter_time_constant = float(velocity_filter_time_constant)
        self.counts: Counter = Counter()
        self.joints = joints
        self.tracking = tracking
        input_rules.warm_up()
        compiled_tick.warm_up(self.bank)
        self._init_inputs()

    def _init_inputs(self):
        names = self.bank.names
        n = len(names)
        self.index = {name: i for i, name in enumerate(names)}
        self._layouts: dict = {}
        # held inputs, packed for the compiled per-message path (raw_inputs.py): rows of `values`
        # drive, L^MT [m], dL^MT/dt [m/s]; rows of `times_held` the drive's and the length's receive
        # times, the last length's stamp (for differentiation) [ns] and the rejected inputs
        self.values = np.zeros((3, n))
        self.drive, self.lmt, self.vmt = self.values
        self.lmt[:] = self.bank.nominal_length()
        self.times_held = np.full((4, n), NEVER, np.int64)
        self.drive_time, self.length_time, self._stamp, self.rejected_per_muscle = self.times_held
        self.rejected_per_muscle[:] = 0
        self._first_input = np.zeros(n, bool)  # a first drive or length arrived since the last tick
        self.clock = np.array([NO_TICK])  # the last tick's time [ns] (compiled_tick.advance_clock)

    @classmethod
    def from_settings(cls, muscles: dict, settings: dict, joint_map: dict | None = None) -> "Engine":
        """An engine with the node-level parameters of `settings` (node_parameters.NODE_PARAMETERS
        names); with geometry.file set, in joint space (joint_map: {"sign": {coordinate: +-1},
        "offset": {coordinate: value}}); a mode other than open_loop needs the geometry."""
        mode = settings.get("mode", OPEN_LOOP)
        if mode != OPEN_LOOP and not settings.get("geometry.file"):
            raise ParameterError(f"mode = {mode!r} tracks joint torques: it needs geometry.file (the moment arms)")
        joints = None
        if settings.get("geometry.file"):
            joints = JointInputs(
                load_geometry(settings["geometry.file"], list(muscles)),
                **(joint_map or {}),
                velocity_filter_time_constant=settings["velocity_filter_time_constant"],
                ignore_unknown=settings.get("geometry.ignore_unknown_joints", True),
            )
        engine = cls(
            muscles,
            **{k: settings[k] for k in ("input_mode", "input_timeout", "velocity_filter_time_constant", "max_step")},
            joints=joints,
        )
        if mode != OPEN_LOOP:
            engine.tracking = TrackingMode(
                engine.bank.params,
                joints,
                mode,
                *(settings[f"tracking.{k}"] for k in ("alpha", "beta", "gamma")),
                predicted=settings["tracking.predicted_muscles"],
                one_tick_ahead=settings.get("tracking.one_tick_ahead", False),
                solve_every=settings.get("tracking.solve_every", 1),
            )
        return engine

    @property
    def last_tick_ns(self) -> int | None:
        """The last tick's time [ns], None before the first (and after restart)."""
        t = int(self.clock[0])
        return None if t == NO_TICK else t

    @last_tick_ns.setter
    def last_tick_ns(self, value: int | None) -> None:
        self.clock[0] = NO_TICK if value is None else value

    @property
    def names(self) -> list:
        return self.bank.names

    # ---- inputs ---------------------------------------------------------------------------
    def _layout(self, names):
        """(indices of known muscle names, their positions in the message) for a message's names."""
        return name_layout(names, self.index, self._layouts, self.counts, UNKNOWN_NAME, DUPLICATE_NAME)

    def on_drive(self, names, values, now_ns: int) -> None:
        """An excitation (or activation) message: values[i] in [0, 1] for muscle names[i]."""
        values = np.asarray(values, float)
        if len(values) != len(names):
            self.counts[MISMATCHED_LENGTHS] += 1
            return
        idx, pos = self._layout(names)
        non_finite, clamped = input_rules.take_drive(
            idx, pos, np.array(values), now_ns, self.drive, self.drive_time, self.rejected_per_muscle, self._first_input
        )
        self._count(NON_FINITE, non_finite)
        self._count(CLAMPED, clamped)

    def on_lengths(self, names, lengths, velocities, stamp_ns: int, now_ns: int) -> None:
        """A musculotendon_state message: L^MT [m] and dL^MT/dt [m/s] (velocities may be empty:
        then they are differentiated from stamped lengths and low-passed)."""
        lengths = np.asarray(lengths, float)
        velocities = np.asarray(velocities, float)
        if len(lengths) != len(names) or len(velocities) not in (0, len(names)):
            self.counts[MISMATCHED_LENGTHS] += 1
            return
        idx, pos = self._layout(names)
        non_finite, invalid = input_rules.take_lengths(
            idx,
            pos,
            np.array(lengths.reshape(-1)),
            np.array(velocities.reshape(-1)),
            stamp_ns if stamp_ns > 0 else now_ns,
            now_ns,
            self.lmt,
            self.vmt,
            self.length_time,
            self._stamp,
            self.rejected_per_muscle,
            self._first_input,
            self.velocity_filter_time_constant,
            MAX_SPEED,
        )
        self._count(NON_FINITE, non_finite)
        self._count(INVALID_LENGTH, invalid)

    def on_joint_states(self, names, positions, velocities, stamp_ns: int, now_ns: int) -> None:
        """A joint_states message (joint space only): see JointInputs.on_joint_states."""
        self.joints.on_joint_states(names, positions, velocities, stamp_ns, now_ns, self.counts)

    def on_reference(self, names, effort, now_ns: int) -> None:
        """A reference_torque message (tracking modes only): see TrackingMode.on_reference."""
        self.tracking.on_reference(names, effort, now_ns, self.counts)

    def _count(self, reason, n):
        if n:
            self.counts[reason] += n

    # ---- ticks ----------------------------------------------------------------------------
    def tick(self, now_ns: int, nominal_dt: float) -> Tick:
        """Step every muscle to now_ns with the inputs held so far; nominal_dt [s] is used for
        the first tick and when the clock did not advance."""
        limit = self.stale_before(now_ns)
        if self.joints is not None:
            self._lengths_from_joints(limit)
        n = len(self.drive)
        used, stale = np.empty((2, n)), np.empty((3, n), bool)
        if self.tracking is None:
            *model, last = self.bank.tick_arguments()
            out, flags = np.empty_like(last), np.empty(n, np.uint8)
            held = (self.values, self.times_held, self._first_input)
            dt = compiled_tick.tick(
                now_ns, nominal_dt, self.clock, now_ns - limit, *held, *model, used, stale, out, flags, last
            )
            self.bank.stepped(out)
            torque = None if self.joints is None else self.joints.torque(out[FORCE])
            return Tick(now_ns, dt, BankOutputs(out, flags), *stale, torque)
        dt = compiled_tick.advance_clock(now_ns, nominal_dt, self.clock)
        drive, vmt = used
        first = input_rules.held_inputs(
            self.drive, self.drive_time, self.vmt, self.length_time, limit, drive, vmt, *stale, self._first_input
        )
        # the frame as it stands is solved first, so that first inputs start the bank at its
        # solution; one tick ahead is solved from the state the step starts from
        ahead = self.tracking.solves_ahead(self.bank)
        if not ahead:
            drive = self.tracking.drive(drive, self.lmt, vmt, limit, dt, self.bank)
        if first:
            P, S, nominal, *_, last = self.bank.tick_arguments()
            start = np.empty_like(last)
            compiled_tick.start_first_inputs(self._first_input, np.array(drive), self.lmt, vmt, P, S, nominal, start)
            self.bank.stepped(start)
        if ahead:
            drive = self.tracking.drive(drive, self.lmt, vmt, limit, dt, self.bank)
        out = self.bank.step(dt, drive, self.lmt, vmt)
        torque = self.joints.torque(out.tendon_force)
        self.tracking.after_step(torque)
        return Tick(now_ns, dt, out, *stale, torque, self.tracking.used)

    def _lengths_from_joints(self, stale_before_ns: int) -> None:
        """L^MT, dL^MT/dt and their receive times from the held joint states (a muscle's time is
        that of the oldest coordinate it spans)."""
        times = self.joints.muscle_times()
        self._first_input |= (self.length_time == NEVER) & (times != NEVER)
        self.length_time[:] = times
        lmt, vmt = self.joints.evaluate(stale_before_ns)
        received = times != NEVER  # the others keep the nominal length, as without a geometry
        self.lmt[received] = lmt[received]
        self.vmt[received] = vmt[received]

    def stale_before(self, now_ns: int) -> int:
        """Inputs received before this time [ns] are stale (a huge input_timeout saturates: never stale)."""
        return now_ns - int(min(self.input_timeout * 1e9, 2.0**62))

    def reset(self) -> BankOutputs:
        """Every muscle back to equilibrium for the current inputs, with da/dt = 0: activation =
        the current excitation (or activation input), clamped to [min_activation, 1], 0 if stale."""
        if self.joints is not None:
            self._lengths_from_joints(
                NEVER
            )  # the lengths at the joint states held now (they may have come between ticks)
        drive = self.drive
        if self.last_tick_ns is not None:
            drive = np.where(self.drive_time < self.stale_before(self.last_tick_ns), 0.0, drive)
        return self.bank.reset(self.lmt, self.vmt, drive)

    def restart(self) -> BankOutputs:
        """Start ticking anew after a pause (a managed node's activation): reset() at the current
        inputs, and the next tick steps the nominal period, not the time since the last tick."""
        self._first_input[:] = False  # the reset covers the inputs received so far
        out = self.reset()
        self.last_tick_ns = None
        return out

    # ---- parameters -----------------------------------------------------------------------
    def set_parameters(self, changes: dict) -> None:
        """{muscle: {parameter: value}}, applied atomically (ParameterError changes nothing)."""
        self.bank.set_parameters(changes)
        if self.tracking is not None:
            self.tracking.set_muscles(self.bank.params)

    def set_input_timeout(self, value) -> None:
        if not (isinstance(value, (int, float)) and not isinstance(value, bool) and 0 < value < math.inf):
            raise ParameterError(f"input_timeout = {value!r} [s] must be > 0")
        self.input_timeout = float(value)
