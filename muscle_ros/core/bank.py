"""MuscleBank: N muscles of any models and curves, held as arrays and stepped together at dt.

Muscles are kept internally sorted by kernel (activation-only, rigid tendon, elastic tendon) and
curve family, so each group is a contiguous slice stepped with whole-array numpy; inputs and
outputs are in the caller's muscle order.
"""
from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field, fields

import numpy as np

from . import activation, elastic, pennation, rigid
from .params import ParameterError, validate_muscle

KERNEL_BY_MODEL = {"1a": "activation_only", "1b": "activation_only", "2a": "rigid", "2b": "rigid", "3a": "elastic", "3b": "elastic"}
KERNEL_ORDER = ("activation_only", "rigid", "elastic")

# input_flags bits: what the step did to a muscle's inputs or result (documented in the README).
DRIVE_CLAMPED = 1  # excitation/activation outside [0, 1]: clamped
DRIVE_HELD = 2  # excitation/activation not finite: last valid value held
LENGTH_HELD = 4  # L^MT not finite, <= 0 or > MAX_LENGTH_FACTOR (L_s + L_o): last valid L^MT held
VELOCITY_HELD = 8  # dL^MT/dt not finite: last valid value held
SOLVER_FAILED = 16  # Newton did not converge (never seen; the state is then kept)
FORCE_HELD = 32  # a non-finite result: the last finite outputs are held

DEFAULT_MAX_STEP = 0.002  # [s]
# An internal step moves any muscle's activation by at most this much: a tick during a fast
# activation transient takes equal substeps (at most MAX_ACTIVATION_SUBSTEPS), which keeps the
# error right after a hard excitation step near that of a smooth input.
MAX_ACTIVATION_STEP = 0.02
MAX_ACTIVATION_SUBSTEPS = 16
MAX_LENGTH_FACTOR = 3.0  # an L^MT above 3 (L_s + L_o) is not a real length (units? a torn muscle?)
MAX_SPEED = 1e3  # |dL^MT/dt| above this [m/s] is clamped (and flagged VELOCITY_HELD)
# 0-d arrays: numpy combines them with arrays faster than Python floats (~0.15 µs a call).
_ZERO, _ONE, _MAX_SPEED, _GAMMA = np.array(0.0), np.array(1.0), np.array(MAX_SPEED), np.array(elastic.GAMMA)


def curve_family(name):
    """The curves module for a family name ('anderson2007' or 'thelen2003')."""
    return importlib.import_module(f".{name}", __package__)


def curve_parameters(dicts):
    """Arrays of validated parameter dicts of one curve family, as the curve functions take them."""
    return GroupParams(dicts, curves=curve_family(dicts[0]["curves"]))


class GroupParams:
    """Parameters of one group of muscles as arrays (attribute per parameter), plus derived ones
    (and, given a curve family, that family's parameter-only constants: `curves.derived`)."""

    def __init__(self, dicts, arrays=None, curves=None):
        if arrays is None:
            arrays = {k: np.array([d[k] for d in dicts], float) for k in dicts[0] if k not in ("model", "curves")}
            models = [d["model"] for d in dicts]
            unpennated = np.array([m.endswith("a") for m in models])
            arrays["ignores_length"] = np.array([m == "1a" for m in models])
            arrays["w"] = np.where(unpennated, 0.0, pennation.width(arrays["optimal_fiber_length"], arrays["pennation_angle_at_optimal"]))
            arrays["inv_Lo"] = 1.0 / arrays["optimal_fiber_length"]
            with np.errstate(divide="ignore"):
                arrays["inv_Ls"] = 1.0 / arrays["tendon_slack_length"]
            arrays["max_length"] = MAX_LENGTH_FACTOR * (arrays["tendon_slack_length"] + arrays["optimal_fiber_length"])
            arrays["vmax_lo"] = arrays["max_contraction_velocity"] * arrays["optimal_fiber_length"]
            arrays["min_fiber_length"] = pennation.minimum_fiber_length(arrays["optimal_fiber_length"], arrays["w"], arrays["maximum_pennation_angle"])
            arrays["w2"] = arrays["w"] * arrays["w"]
            arrays.update(elastic.derived_parameters(arrays["optimal_fiber_length"]))
            if curves is not None:
                arrays.update(curves.derived(arrays))
        self.__dict__.update(arrays)

    def take(self, idx):
        """The parameters of the muscles idx of this group."""
        return GroupParams(None, {k: v[idx] for k, v in self.__dict__.items()})


@dataclass
class Group:
    kernel: str
    curves: object
    sl: slice
    p: GroupParams


@dataclass
class BankOutputs:
    """Per-muscle results of a step, SI units, in the bank's muscle order."""

    tendon_force: np.ndarray  # F^T [N]
    fiber_length: np.ndarray  # L^M [m]
    fiber_velocity: np.ndarray  # dL^M/dt [m/s], lengthening > 0
    activation: np.ndarray  # a [1]
    pennation_angle: np.ndarray  # alpha [rad]
    active_fiber_force: np.ndarray  # F^CE [N], along the fibre
    passive_fiber_force: np.ndarray  # F^PE [N], along the fibre
    input_flags: np.ndarray = field(default=None)  # bits DRIVE_CLAMPED ... FORCE_HELD

    FIELDS = ("tendon_force", "fiber_length", "fiber_velocity", "activation", "pennation_angle", "active_fiber_force", "passive_fiber_force")


# MuscleBank._evaluate builds BankOutputs positionally from rows in FIELDS order.
assert BankOutputs.FIELDS == tuple(f.name for f in fields(BankOutputs))[: len(BankOutputs.FIELDS)]


class MuscleBank:
    """N muscles stepped together; see the README's "Models" section for the equations.

    muscles: {name: parameter dict} (validated with params.validate_muscle); input_mode:
    'excitation' (the drive is u, through activation dynamics) or 'activation' (the drive is a(t)).
    max_step: longest integration step [s]; a call of step() with a longer dt takes
    ceil(dt / max_step) equal substeps, inputs interpolated linearly (the default keeps 100 Hz as
    accurate as 500 Hz).
    """

    def __init__(self, muscles: dict, input_mode: str = "excitation", max_step: float = DEFAULT_MAX_STEP):
        if input_mode not in ("excitation", "activation"):
            raise ParameterError(f"input_mode = {input_mode!r} is not one of ['excitation', 'activation']")
        if not (isinstance(max_step, (int, float)) and 0 < max_step < math.inf):
            raise ParameterError(f"max_step = {max_step!r} [s] must be a positive number")
        self.input_mode = input_mode
        self.max_step = float(max_step)
        self._build({name: validate_muscle(name, values) for name, values in muscles.items()})
        self.reset()

    # ---- structure ------------------------------------------------------------------------
    def _build(self, params: dict):
        if not params:
            raise ParameterError("a muscle bank needs at least one muscle")
        self.names = list(params)
        self.params = params
        keys = [(KERNEL_ORDER.index(KERNEL_BY_MODEL[d["model"]]), d["curves"]) for d in params.values()]
        order = sorted(range(len(keys)), key=lambda i: keys[i])
        self._order = np.array(order)
        self._identity = order == list(range(len(order)))
        self._inverse = np.argsort(self._order)
        internal = [params[self.names[i]] for i in order]
        self.groups = []
        start = 0
        sorted_keys = [keys[i] for i in order]
        while start < len(order):
            end = start
            while end < len(order) and sorted_keys[end] == sorted_keys[start]:
                end += 1
            kernel = KERNEL_ORDER[sorted_keys[start][0]]
            family = curve_family(sorted_keys[start][1])
            self.groups.append(Group(kernel, family, slice(start, end), GroupParams(internal[start:end], curves=family)))
            start = end
        self._all = GroupParams(internal)
        # the shortest activation time constant any muscle can have [s]: tau_act (0.5 + 1.5 a) and
        # tau_deact / (0.5 + 1.5 a) are at least half of tau_act and tau_deact
        self._fastest_tau = 0.5 * float(min(self._all.activation_time_constant.min(), self._all.deactivation_time_constant.min()))
        # Outputs are written into one (field, muscle) buffer: one copy and one finiteness check a step.
        self._buf = np.zeros((len(BankOutputs.FIELDS), len(order)))
        self._out = dict(zip(BankOutputs.FIELDS, self._buf))
        self._elastic = [g for g in self.groups if g.kernel == "elastic"]

    @property
    def size(self) -> int:
        return len(self.names)

    def nominal_length(self):
        """L^MT [m] with the fibre at L_o and the tendon at slack length, in bank order."""
        p = self._all
        along = np.sqrt(np.maximum(p.optimal_fiber_length**2 - p.w**2, 0.0))
        return self._external(p.tendon_slack_length + along)

    def _internal(self, x):
        return x if self._identity else x[self._order]

    def _external(self, x):
        return x if self._identity else x[self._inverse]

    # ---- state ----------------------------------------------------------------------------
    def reset(self, lmt=None, vmt=None, activation=None):
        """Put every muscle at equilibrium for these inputs (bank order; None = nominal length, zero
        velocity, min_activation): activation as given, elastic tendons where dF^T/dt = 0."""
        n = self.size
        lmt = self.nominal_length() if lmt is None else np.asarray(lmt, float)
        vmt = np.zeros(n) if vmt is None else np.asarray(vmt, float)
        amin = self._all.min_activation
        self._lmt = self._internal(self.nominal_length()).copy()
        self._vmt = np.zeros(n)
        self._drive = amin.copy()
        lmt, vmt, _ = self._sanitize_geometry(self._internal(lmt), self._internal(vmt))
        self._lmt, self._vmt = lmt, vmt
        a = amin if activation is None else self._internal(np.broadcast_to(np.asarray(activation, float), (n,)))
        a = np.minimum(np.maximum(np.nan_to_num(a, nan=0.0), amin), 1.0)
        self._a = a.copy()
        self._drive = a.copy()
        self._L = np.zeros(n)
        self._v = np.zeros(n)
        self._history = np.zeros((4, n))  # elastic.step's predictor history (lead, lead, gap, gap)
        for g in self.groups:
            if g.kernel == "elastic":
                s = g.sl
                self._L[s] = elastic.equilibrium(lmt[s], vmt[s], a[s], g.p, g.curves)[0]
                self._v[s] = elastic.fiber_velocity(self._L[s], lmt[s], a[s], g.p, g.curves)[0]
        self._last = None
        return self._evaluate(lmt, vmt, np.zeros(n, np.uint8))

    def state(self) -> dict:
        """Integrator state per muscle name: activation and (elastic tendon) fibre length [m]."""
        a, L = self._external(self._a), self._external(self._L)
        return {name: {"activation": float(a[i]), "fiber_length": float(L[i])} for i, name in enumerate(self.names)}

    # ---- inputs ---------------------------------------------------------------------------
    def _sanitize_geometry(self, lmt, vmt):
        flags = np.zeros(lmt.shape, np.uint8)
        bad_l = ~((lmt > 0.0) & (lmt <= self._all.max_length))  # also catches NaN
        bad_v = ~np.isfinite(vmt) | (np.abs(vmt) > MAX_SPEED)
        if bad_l.any():
            lmt = np.where(bad_l, self._lmt, lmt)
            flags |= LENGTH_HELD * bad_l.astype(np.uint8)
        if bad_v.any():
            vmt = np.where(np.isfinite(vmt), np.clip(vmt, -MAX_SPEED, MAX_SPEED), self._vmt)
            flags |= VELOCITY_HELD * bad_v.astype(np.uint8)
        return lmt, vmt, flags

    def _sanitize_drive(self, drive, flags):
        bad = ~np.isfinite(drive)
        if bad.any():
            drive = np.where(bad, self._drive, drive)
            flags |= DRIVE_HELD * bad.astype(np.uint8)
        out = (drive < 0.0) | (drive > 1.0)
        if out.any():
            drive = np.minimum(np.maximum(drive, 0.0), 1.0)
            flags |= DRIVE_CLAMPED * out.astype(np.uint8)
        return drive

    # ---- stepping -------------------------------------------------------------------------
    def step(self, dt: float, drive, lmt, vmt) -> BankOutputs:
        """Advance all muscles by dt [s] with inputs held at these values (bank order):
        drive = excitation or activation in [0, 1], lmt = L^MT [m], vmt = dL^MT/dt [m/s]."""
        lmt = self._internal(np.array(lmt, float))  # copies: the caller may reuse its arrays
        vmt = self._internal(np.array(vmt, float))
        drive = self._internal(np.array(drive, float))
        p = self._all
        # Fast check (NaN fails every comparison); the sanitisers run only when something is wrong.
        ok = (lmt > _ZERO) & (lmt <= p.max_length) & (np.abs(vmt) <= _MAX_SPEED) & (drive >= _ZERO) & (drive <= _ONE)
        if np.count_nonzero(ok) == ok.size:
            flags = np.zeros(lmt.shape, np.uint8)
        else:
            lmt, vmt, flags = self._sanitize_geometry(lmt, vmt)
            drive = self._sanitize_drive(drive, flags)
        target = np.minimum(np.maximum(drive, self._all.min_activation), _ONE)  # u or a(t), in [a_min, 1]
        n = self._substeps(target, dt)
        lmt0 = self._lmt
        a_start = self._a
        if isinstance(n, int):
            h = dt / n
            for k in range(1, n + 1):
                if n == 1:
                    lmt_a, lmt_b = lmt0, lmt
                else:
                    lmt_a = lmt0 + (k - 1) / n * (lmt - lmt0)
                    lmt_b = lmt if k == n else lmt0 + k / n * (lmt - lmt0)
                self._advance(lmt_a, lmt_b, a_start, target, h, k, n, None, flags)
        else:
            n_max = int(n.max())
            h = dt / n  # each muscle its own substep: its result never depends on the others
            span = lmt - lmt0
            for k in range(1, n_max + 1):
                active = None if k <= int(np.min(n)) else k <= n
                lmt_a = lmt0 + (k - 1) / n * span
                lmt_b = np.where(k >= n, lmt, lmt0 + np.minimum(k, n) / n * span)
                self._advance(lmt_a, lmt_b, a_start, target, h, k, n, active, flags)
        self._lmt, self._vmt, self._drive = lmt, vmt, drive
        return self._evaluate(lmt, vmt, flags)

    def _substeps(self, target, dt):
        """Substeps: dt / max_step, and per muscle enough that no activation moves by more than
        MAX_ACTIVATION_STEP in one (at most MAX_ACTIVATION_SUBSTEPS for that reason). A scalar when
        every muscle takes the same number (the usual case, checked with a cheap bound). `target`: the
        drive clamped to [min_activation, 1]."""
        p = self._all
        base = max(1, math.ceil(dt / self.max_step - 1e-9))
        change = np.abs(target - self._a)
        if self.input_mode == "excitation":
            if float(change.max()) * dt / self._fastest_tau <= MAX_ACTIVATION_STEP:
                return base
            # the first-order response over dt, at its initial rate
            tau = activation.time_constant(self._a, target, p.activation_time_constant, p.deactivation_time_constant)
            change = change * (1.0 - np.exp(-dt / tau))
        elif float(change.max()) <= MAX_ACTIVATION_STEP:
            return base
        by_activation = np.minimum(np.ceil(change / MAX_ACTIVATION_STEP - 1e-9), MAX_ACTIVATION_SUBSTEPS)
        return np.maximum(by_activation, base).astype(np.int64)

    def _advance(self, lmt_a, lmt_b, a_start, target, h, k, n, active, flags):
        """Substep k of n (n, h: scalars or per-muscle arrays) from L^MT lmt_a to lmt_b; only the
        `active` muscles (None = all) take it."""
        a_stage, a_end = self._activation_path(a_start, target, h, k, n)
        for g in self._elastic:
            s = g.sl
            history = self._history[:, s]
            L, v, ok, lead, gap = elastic.step(self._L[s], self._v[s], lmt_a[s], lmt_b[s], a_stage[s], a_end[s],
                                               h if isinstance(h, float) else h[s], g.p, g.curves, history)
            good = ok & np.isfinite(L)
            if active is None and np.count_nonzero(good) == good.size:
                history[1], history[3] = history[0], history[2]
                self._L[s], self._v[s], history[0], history[2] = L, v, lead, gap
                continue
            taking = np.ones(good.shape, bool) if active is None else active[s]
            flags[s] |= SOLVER_FAILED * (~good & taking).astype(np.uint8)
            good &= taking
            history[1] = np.where(taking, history[0], history[1])
            history[3] = np.where(taking, history[2], history[3])
            self._L[s] = np.where(good, L, self._L[s])
            self._v[s] = np.where(good, v, self._v[s])
            history[0] = np.where(good & np.isfinite(lead), lead, np.where(taking, 0.0, history[0]))
            history[2] = np.where(good & np.isfinite(gap), gap, np.where(taking, 0.0, history[2]))
        self._a = a_end if active is None else np.where(active, a_end, self._a)

    def _activation_path(self, a_start, target, h, k, n):
        """Activation at t + gamma h and t + h of substep k of n (self._a is the value at t);
        `target` is the drive clamped to [min_activation, 1]."""
        p = self._all
        if self.input_mode == "activation":
            # a(t) is an input: linear from the previous call's value to the new one.
            if isinstance(n, int) and n == 1:  # the general formulas with k = n = 1, without their exact no-ops
                a1 = a_start + (target - a_start)
                return a_start + _GAMMA * (a1 - a_start), a1
            a0 = a_start + (k - 1) / n * (target - a_start)
            a1 = a_start + np.minimum(k, n) / n * (target - a_start)
            return a0 + elastic.GAMMA * (a1 - a0), a1
        rate = activation.exponential_midpoint(self._a, target, h, p.activation_time_constant, p.deactivation_time_constant)
        gap = self._a - target
        return target + gap * np.exp(-elastic.GAMMA * h * rate), target + gap * np.exp(-h * rate)

    def _evaluate(self, lmt, vmt, flags) -> BankOutputs:
        out = self._out
        a = self._a
        for g in self.groups:
            s, p = g.sl, g.p
            if g.kernel == "elastic":
                F, fce, fpe, cos = elastic.outputs(self._L[s], lmt[s], a[s], p, g.curves)
                L, v = self._L[s], self._v[s]
            elif g.kernel == "rigid":
                F, fce, fpe, L, v, cos = rigid.force_length_velocity(a[s], lmt[s], vmt[s], p, g.curves)
            else:
                F, fce, fpe, L, v, cos = rigid.activation_only(a[s], lmt[s], vmt[s], p)
            out["tendon_force"][s] = F
            out["fiber_length"][s] = L
            out["fiber_velocity"][s] = v
            out["active_fiber_force"][s] = fce
            out["passive_fiber_force"][s] = fpe
            out["pennation_angle"][s] = np.arccos(np.minimum(cos, _ONE))
        out["activation"][:] = a
        buf = self._buf.copy() if self._identity else self._buf[:, self._inverse]
        flags = self._external(flags)
        finite = np.isfinite(buf)
        if np.count_nonzero(finite) != finite.size or np.count_nonzero(buf[0] >= _ZERO) != buf.shape[1]:
            bad = ~(np.logical_and.reduce(finite, axis=0) & (buf[0] >= 0.0))
            flags = flags | FORCE_HELD * bad.astype(np.uint8)
            buf[:, bad] = 0.0 if self._last is None else self._last[:, bad]
        self._last = buf
        return BankOutputs(*buf, input_flags=flags)

    # ---- runtime changes ------------------------------------------------------------------
    def set_parameters(self, changes: dict):
        """Apply {muscle: {parameter: value}} atomically: everything is validated first, and an
        invalid request raises ParameterError and changes nothing. State carries over by name."""
        unknown = sorted(set(changes) - set(self.params))
        if unknown:
            raise ParameterError(f"unknown muscle(s) {unknown}; muscles: {self.names}")
        merged = {name: validate_muscle(name, {**self.params[name], **changes.get(name, {})}) for name in self.names}
        self.set_muscles(merged)

    def set_muscles(self, muscles: dict):
        """Replace the set of muscles (add, remove, reorder, change parameters) keeping the state of
        every muscle that stays: activation always; fibre length while its tendon stays elastic
        (clamped to the new model's range); elastic tendons new to that kernel start at equilibrium."""
        params = {name: validate_muscle(name, values) for name, values in muscles.items()}
        old_kernel = {n: KERNEL_BY_MODEL[d["model"]] for n, d in self.params.items()}
        old = {n: (a, L, lmt, vmt, u) for n, a, L, lmt, vmt, u in zip(self.names, *(self._external(x) for x in (self._a, self._L, self._lmt, self._vmt, self._drive)))}
        self._build(params)
        nominal = self.nominal_length()
        lmt = np.array([old[n][2] if n in old else nominal[i] for i, n in enumerate(self.names)])
        vmt = np.array([old[n][3] if n in old else 0.0 for n in self.names])
        a = np.array([old[n][0] if n in old else params[n]["min_activation"] for n in self.names])
        kept_L = {n: old[n][1] for n in self.names if n in old and old_kernel[n] == "elastic"}
        self.reset(lmt, vmt, a)
        self._drive = self._internal(np.array([old[n][4] if n in old else a[i] for i, n in enumerate(self.names)]))
        L = self._external(self._L).copy()
        for i, n in enumerate(self.names):
            if n in kept_L and KERNEL_BY_MODEL[params[n]["model"]] == "elastic":
                L[i] = kept_L[n]
        L = self._internal(L)
        for g in self.groups:
            if g.kernel == "elastic":
                s = g.sl
                self._L[s] = np.maximum(L[s], g.p.min_fiber_length)
                self._v[s] = elastic.fiber_velocity(self._L[s], self._lmt[s], self._a[s], g.p, g.curves)[0]
                self._history[:, s] = 0.0
