"""Joint space for the engine: joint_states in, L^MT and dL^MT/dt of every muscle, joint torques out.

No ROS here. `JointInputs` holds the latest position and velocity of each coordinate of a Geometry
(zero-order hold), applies the input rules (names the geometry does not span ignored and counted,
or with ignore_unknown False counted as rejections; non-finite values rejected, a pose outside the
fit range clamped and flagged, stale coordinates held at zero speed) and, at each tick, evaluates
the geometry: L^MT, r (muscles x coordinates), dL^MT/dt = -r qdot. After the bank's step,
tau = r^T F^T.

Drivers whose conventions differ from the model's give, per coordinate, sign (+1 or -1) and offset:
q_model = sign q_driver + offset [rad or m], qdot_model = sign qdot_driver. Joint torques and the
pose they are reported with go back in the driver's convention (tau_driver = sign tau_model).
"""

from __future__ import annotations

import math

import numpy as np

from muscle_ros.core import ParameterError
from muscle_ros.geometry import Geometry, GeometryError
from muscle_ros.jit import jit
from muscle_ros.runtime.input_rules import MISMATCHED_LENGTHS, NEVER, NON_FINITE, layout_of

# Rejection and clamping reasons, counted in Engine.counts beside the engine's own.
UNKNOWN_COORDINATE = "unknown_coordinate_name"
DUPLICATE_COORDINATE = "duplicate_coordinate_name"
POSE_CLAMPED = "pose_clamped_to_fit_range"
SPEED_CLAMPED = "joint_speed_clamped"
MAX_JOINT_SPEED = 1000.0  # [rad/s or m/s] faster joint speeds are clamped (and counted): no human joint comes near
MAX_UNKNOWN_NAMES = 64  # names not in the geometry kept for diagnostics (a stream sends the same few)


def name_list(names, limit: int = 4) -> str:
    """'a, b, c' (at most `limit` names, then 'and N more') for diagnostics."""
    names = list(names)
    more = f" and {len(names) - limit} more" if len(names) > limit else ""
    return ", ".join(names[:limit]) + more


@jit
def take_joint_states(idx, pos, positions, velocities, stamp, now, rows, held, times_held, clamped, tc, max_speed):
    """A joint_states message's coordinates idx (at pos in it) applied: non-finite ones rejected, the
    others converted to the model's convention (rows: sign, offset, lower and upper fit bounds),
    flagged in `clamped` when outside the fit range, their velocity given (velocities not empty)
    or differentiated from stamps [ns] and low-passed (time constant tc [s]), clamped to
    max_speed, and stored in held (q, qdot) with now [ns] in times_held (time, last stamp,
    rejected). Returns the (rejected non-finite, pose outside the fit range, speed clamped) counts."""
    sign, offset, lower, upper = rows[0], rows[1], rows[2], rows[3]
    q, qdot = held[0], held[1]
    time, last_stamp, rejected = times_held[0], times_held[1], times_held[2]
    non_finite = outside = fast = 0
    given = velocities.size > 0
    for k in range(idx.size):
        i, j = idx[k], pos[k]
        if not math.isfinite(positions[j]) or (given and not math.isfinite(velocities[j])):
            non_finite += 1
            rejected[i] += 1
            continue
        x = sign[i] * positions[j] + offset[i]
        if x < lower[i] or x > upper[i]:
            outside += 1
            clamped[i] = True
        if given:
            v = sign[i] * velocities[j]
        else:  # backward difference of stamped positions, low-passed (first order)
            prev = last_stamp[i]
            dt = (stamp - prev) * 1e-9 if prev != NEVER else 0.0
            v = qdot[i]
            if dt > 0.0:
                raw = min(max((x - q[i]) / dt, -max_speed), max_speed)
                v += (1.0 - math.exp(-dt / tc)) * (raw - v)
            last_stamp[i] = max(prev, stamp)
        if abs(v) > max_speed:
            fast += 1
            v = min(max(v, -max_speed), max_speed)
        q[i], qdot[i], time[i] = x, v, now
    return non_finite, outside, fast


def load_geometry(path: str, muscle_names) -> Geometry:
    """The geometry file `path` restricted to the node's muscles; ParameterError if it cannot be."""
    try:
        return Geometry.load(path, muscles=muscle_names)
    except GeometryError as e:
        raise ParameterError(f"geometry.file = {path!r}: {e}") from e


class JointInputs:
    """Coordinates held for the engine (see the module docstring)."""

    def __init__(
        self,
        geometry: Geometry,
        sign: dict | None = None,
        offset: dict | None = None,
        velocity_filter_time_constant: float = 0.01,
        ignore_unknown: bool = True,
    ):
        self.geometry = geometry
        self.ignore_unknown = ignore_unknown
        self.ignored = 0  # entries of names not in the geometry, ignored (with ignore_unknown)
        self.unknown_names: dict = {}  # those names, in the order first seen (at most MAX_UNKNOWN_NAMES)
        names = geometry.coordinate_names
        self.index = {n: j for j, n in enumerate(names)}
        nq, n = len(names), len(geometry.muscle_names)
        # packed for the compiled rules (take_joint_states): rows of `rows` the driver's sign and
        # offset and the fit range; of `held` q and qdot (model convention); of `times_held` each
        # coordinate's receive time and last stamp [ns] and its rejected inputs
        self.rows = np.stack([np.ones(nq), np.zeros(nq), geometry.lower, geometry.upper])
        self.sign, self.offset = self.rows[0], self.rows[1]
        self.set_convention(sign, offset)
        self.velocity_filter_time_constant = velocity_filter_time_constant
        self.held = np.stack([geometry.default, np.zeros(nq)])
        self.q, self.qdot = self.held
        self.times_held = np.full((3, nq), NEVER, np.int64)
        self.time, self._stamp, self.rejected = self.times_held
        self.rejected[:] = 0
        self.spans = np.zeros((n, nq), bool)
        for i, m in enumerate(geometry.muscle_names):
            self.spans[i, [self.index[c] for c in geometry.spanned()[m]]] = True
        self.lmt = np.empty(n)
        self.vmt = np.zeros(n)
        self.moment_arms = np.zeros((n, nq))
        self.qdot_used = np.zeros(nq)
        self.clamped_since_report = np.zeros(nq, bool)
        self.last_torque = np.zeros(nq)
        self._layouts: dict = {}
        none = np.zeros(0, np.intp)  # compile (or load from numba's cache) the rules now, not at the first message
        take_joint_states(none, none, self.q, self.qdot, 0, 0, *self.compiled_state(), MAX_JOINT_SPEED)

    def set_convention(self, sign: dict | None = None, offset: dict | None = None) -> None:
        """The driver's convention per coordinate: {name: +1 or -1}, {name: offset [rad or m]}
        (ParameterError, changing nothing, for an unknown coordinate or a bad value)."""
        new_sign, new_offset = self.sign.copy(), self.offset.copy()
        for what, given, target in (("sign", sign, new_sign), ("offset", offset, new_offset)):
            for name, value in (given or {}).items():
                if name not in self.index:
                    raise ParameterError(
                        f"geometry.joints.{name}.{what}: {name!r} is not a coordinate of the geometry {self.names}"
                    )
                ok = value in (1, -1) if what == "sign" else isinstance(value, (int, float)) and math.isfinite(value)
                if isinstance(value, bool) or not ok:
                    raise ParameterError(
                        f"geometry.joints.{name}.{what} = {value!r}: must be "
                        f"{'+1 or -1' if what == 'sign' else 'a finite number [rad or m]'}"
                    )
                target[self.index[name]] = float(value)
        self.sign[:], self.offset[:] = new_sign, new_offset

    def convention(self) -> dict:
        """{coordinate: {"sign": s, "offset": o}} (the node's geometry.joints parameters)."""
        return {n: {"sign": float(s), "offset": float(o)} for n, s, o in zip(self.names, self.sign, self.offset)}

    @property
    def names(self) -> list:
        return self.geometry.coordinate_names

    def _layout(self, names, counts):
        """(indices of the known coordinates, their positions in the message): names not in the
        geometry ignored (counted in `ignored`, or under UNKNOWN_COORDINATE when not ignore_unknown)
        and kept in unknown_names; repeats (the first kept) counted under DUPLICATE_COORDINATE.
        Layouts are cached by name list (at most 64)."""
        key = tuple(names)
        cached = self._layouts.get(key)
        if cached is None:
            cached = layout_of(key, self.index)
            if cached[2]:
                for name in key:
                    if name not in self.index and len(self.unknown_names) < MAX_UNKNOWN_NAMES:
                        self.unknown_names[name] = None
            if len(self._layouts) < 64:
                self._layouts[key] = cached
        idx, pos, unknown, dup = cached
        if unknown:
            if self.ignore_unknown:
                self.ignored += unknown
            else:
                counts[UNKNOWN_COORDINATE] += unknown
        if dup:
            counts[DUPLICATE_COORDINATE] += dup
        return idx, pos

    def on_joint_states(self, names, positions, velocities, stamp_ns: int, now_ns: int, counts) -> None:
        """A joint_states message: position [rad or m] and velocity [rad/s or m/s] by coordinate
        name, any subset and order (velocity may be empty: then differentiated from stamps)."""
        positions = np.array(positions, float)  # writable, contiguous: the type take_joint_states is compiled for
        velocities = np.array(velocities, float)
        if len(positions) != len(names) or len(velocities) not in (0, len(names)):
            counts[MISMATCHED_LENGTHS] += 1
            return
        idx, pos = self._layout(names, counts)
        non_finite, outside, fast = take_joint_states(
            idx,
            pos,
            positions,
            velocities,
            stamp_ns if stamp_ns > 0 else now_ns,
            now_ns,
            self.rows,
            self.held,
            self.times_held,
            self.clamped_since_report,
            float(self.velocity_filter_time_constant),
            MAX_JOINT_SPEED,
        )
        for key, n in ((NON_FINITE, non_finite), (POSE_CLAMPED, outside), (SPEED_CLAMPED, fast)):
            if n:
                counts[key] += n

    def compiled_state(self) -> tuple:
        """The arrays and settings take_joint_states works on (raw_inputs.apply_batch's joint_*)."""
        return (
            self.rows,
            self.held,
            self.times_held,
            self.clamped_since_report,
            float(self.velocity_filter_time_constant),
        )

    def unreceived(self, stale_before_ns: int) -> tuple[list, list]:
        """(coordinates some muscle spans that never arrived, those received before stale_before_ns)."""
        needed = self.spans.any(axis=0)
        never = needed & (self.time == NEVER)
        stale = needed & (self.time < stale_before_ns) & ~never
        return [self.names[j] for j in np.flatnonzero(never)], [self.names[j] for j in np.flatnonzero(stale)]

    def muscle_times(self) -> np.ndarray:
        """Per muscle, the receive time of the oldest coordinate it spans [ns] (NEVER if one never came)."""
        return np.where(self.spans, self.time[None, :], np.iinfo(np.int64).max).min(axis=1)

    def evaluate(self, stale_before_ns: int):
        """L^MT [m] and dL^MT/dt [m/s] of every muscle at the held pose (stale coordinates at
        zero speed); the moment arms stay in `moment_arms` for torque()."""
        self.geometry.evaluate_into(self.q, self.lmt, self.moment_arms)
        np.copyto(self.qdot_used, np.where(self.time < stale_before_ns, 0.0, self.qdot))
        np.matmul(self.moment_arms, -self.qdot_used, out=self.vmt)
        return self.lmt, self.vmt

    def torque(self, tendon_force) -> np.ndarray:
        """tau = r^T F^T in the driver's convention [N m or N]."""
        self.last_torque = self.sign * (tendon_force @ self.moment_arms)
        return self.last_torque

    def pose_used(self):
        """(position, velocity) of the last evaluation, clamped, in the driver's convention."""
        q = np.clip(self.q, self.geometry.lower, self.geometry.upper)
        return (q - self.offset) * self.sign, self.qdot_used * self.sign

    def take_clamped(self) -> list:
        """Coordinates received outside their fit range since the last call."""
        names = [n for n, c in zip(self.names, self.clamped_since_report) if c]
        self.clamped_since_report[:] = False
        return names
