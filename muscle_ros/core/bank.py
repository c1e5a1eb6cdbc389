"""MuscleBank: N muscles of any models and curves, stepped together at dt by the compiled kernel
(kernel.py: a loop over muscles, each on its own), inputs and outputs in the caller's order."""

from __future__ import annotations

import math

import numpy as np

from . import kernel
from .columns import ELASTIC, KIND_BY_MODEL, MAX_LENGTH_FACTOR  # noqa: F401 (the bank's API)
from .kernel import DRIVE_CLAMPED, DRIVE_HELD, FORCE_HELD, LENGTH_HELD, MAX_SPEED, SOLVER_FAILED, VELOCITY_HELD  # noqa: F401 (the bank's API)
from .params import ParameterError
from .rows import CurveParameters, parameter_rows, validate_representable

DEFAULT_MAX_STEP = 0.002  # [s]
_FLOAT = np.dtype(float)


def curve_family(name):
    """The curves module for a family name ('anderson2007' or 'thelen2003')."""
    from . import anderson2007, thelen2003

    return {"anderson2007": anderson2007, "thelen2003": thelen2003}[name]


def curve_parameters(dicts) -> CurveParameters:
    """Validated parameter dicts as the curve functions' array forms take them (rows.CurveParameters)."""
    return CurveParameters.of(dicts)


class BankOutputs:
    """Per-muscle results of a step, SI units, in the bank's muscle order: one attribute per name
    of FIELDS (a row of the kernel's output buffer, `buffer`), and `input_flags` (bits
    DRIVE_CLAMPED ... FORCE_HELD).

    tendon_force F^T [N]; fiber_length L^M [m]; fiber_velocity dL^M/dt [m/s], lengthening > 0;
    activation a [1]; pennation_angle alpha [rad]; active_fiber_force F^CE [N] and
    passive_fiber_force F^PE [N], along the fibre.
    """

    FIELDS = kernel.OUTPUTS
    __slots__ = ("buffer", "input_flags")

    def __init__(self, buffer: np.ndarray, input_flags: np.ndarray):
        self.buffer = buffer
        self.input_flags = input_flags

    def __repr__(self):
        return "BankOutputs(" + ", ".join(f"{k}={getattr(self, k)!r}" for k in (*self.FIELDS, "input_flags")) + ")"


for _row, _name in enumerate(BankOutputs.FIELDS):
    setattr(BankOutputs, _name, property(lambda self, row=_row: self.buffer[row]))


class MuscleBank:
    """N muscles stepped together; see the README's "Models" section for the equations.

    muscles: {name: parameter dict} (validated with rows.validate_representable); input_mode:
    'excitation' (the drive is u, through activation dynamics) or 'activation' (the drive is a(t)).
    max_step: longest integration step [s]; a call of step() with a longer dt takes
    ceil(dt / max_step) equal substeps, inputs interpolated linearly (the default keeps 100 Hz as
    accurate as 500 Hz). Construction compiles the kernel (or loads it from numba's cache), so no
    step ever compiles.
    """

    def __init__(self, muscles: dict, input_mode: str = "excitation", max_step: float = DEFAULT_MAX_STEP):
        if input_mode not in ("excitation", "activation"):
            raise ParameterError(f"input_mode = {input_mode!r} is not one of ['excitation', 'activation']")
        if not (isinstance(max_step, (int, float)) and 0 < max_step < math.inf):
            raise ParameterError(f"max_step = {max_step!r} [s] must be a positive number")
        self.input_mode = input_mode
        self._excitation = input_mode == "excitation"
        self.max_step = float(max_step)
        self._build({name: validate_representable(name, values) for name, values in muscles.items()})
        kernel.warm_up()
        self.reset()

    # ---- structure ------------------------------------------------------------------------
    def _build(self, params: dict):
        if not params:
            raise ParameterError("a muscle bank needs at least one muscle")
        self.names = list(params)
        self.params = params
        self._rows = parameter_rows(list(params.values()))
        self._state = np.zeros((len(params), len(kernel.STATE)))
        self._shape = (len(params),)
        self._out_shape = (len(kernel.OUTPUTS), len(params))
        self._nominal = self.nominal_length()

    @property
    def size(self) -> int:
        return len(self.names)

    def _column(self, name):
        return self._rows[:, CurveParameters.COLUMN[name]]

    def nominal_length(self):
        """L^MT [m] with the fibre at L_o and the tendon at slack length."""
        lo, w = self._column("optimal_fiber_length"), self._column("w")
        return self._column("tendon_slack_length") + np.sqrt(np.maximum(lo * lo - w * w, 0.0))

    def _vector(self, x):
        """x as a contiguous, writeable float array (the one type the kernel is compiled for) of one
        value per muscle (a scalar is broadcast; the kernel only reads it)."""
        if (
            type(x) is np.ndarray
            and x.dtype == _FLOAT
            and x.shape == self._shape
            and x.flags.c_contiguous
            and x.flags.writeable
        ):
            return x
        x = np.array(x, float)
        if x.shape != self._shape:
            x = np.ascontiguousarray(np.broadcast_to(x, self._shape))
        return x

    # ---- state ----------------------------------------------------------------------------
    def reset(self, lmt=None, vmt=None, activation=None):
        """Put every muscle at equilibrium for these inputs (None = nominal length, zero velocity,
        min_activation): activation as given, elastic tendons where dF^T/dt = 0. Bad lengths and
        velocities are replaced by the nominal length and 0."""
        lmt = self._vector(self._nominal if lmt is None else lmt)
        vmt = self._vector(0.0 if vmt is None else vmt)
        a = np.array(self._column("min_activation") if activation is None else self._vector(activation))
        out = np.empty(self._out_shape)
        kernel.restart(self._rows, self._state, self._nominal, lmt, vmt, a, out, np.zeros_like(out))
        self._last = out
        return BankOutputs(out, np.zeros(self.size, np.uint8))

    def state(self) -> dict:
        """Integrator state per muscle name: activation and (elastic tendon) fibre length [m]."""
        s = self._state
        return {
            name: {"activation": float(s[i, kernel.A]), "fiber_length": float(s[i, kernel.L])}
            for i, name in enumerate(self.names)
        }

    def tick_arguments(self) -> tuple:
        """(rows, state, nominal L^MT [m], max_step [s], excitation input?, the last outputs): what a
        compiled caller of kernel.step and kernel.restart passes them (runtime/compiled_tick.py),
        which then hands its outputs back with stepped()."""
        return self._rows, self._state, self._nominal, self.max_step, self._excitation, self._last

    def stepped(self, out) -> None:
        """The outputs of a step taken by a compiled caller (tick_arguments): the next step holds them
        where a result is not finite."""
        self._last = out

    def kernel_arrays(self) -> tuple:
        """(parameter rows, state): the arrays kernel.step reads and advances, for code that predicts
        a step without taking it (muscle_ros.tracking.lookahead); to be read, not written."""
        return self._rows, self._state

    # ---- stepping -------------------------------------------------------------------------
    def step(self, dt: float, drive, lmt, vmt) -> BankOutputs:
        """Advance all muscles by dt [s] with inputs held at these values (bank order):
        drive = excitation or activation in [0, 1], lmt = L^MT [m], vmt = dL^MT/dt [m/s]."""
        out = np.empty(self._out_shape)
        flags = np.empty(self._shape, np.uint8)
        kernel.step(
            self._rows,
            self._state,
            self._vector(drive),
            self._vector(lmt),
            self._vector(vmt),
            float(dt),
            self.max_step,
            self._excitation,
            out,
            flags,
            self._last,
        )
        self._last = out
        return BankOutputs(out, flags)

    def run(self, dt: float, drive, lmt, vmt) -> tuple[np.ndarray, np.ndarray]:
        """step() over a whole record in one compiled call: drive, lmt, vmt frames x muscles (one
        row a step of dt [s]). Returns the outputs, frames x len(BankOutputs.FIELDS) x muscles,
        and the input_flags, frames x muscles; the bank ends in the last frame's state."""
        shape = (len(drive), self.size)
        drive, lmt, vmt = (
            np.array(np.broadcast_to(np.asarray(x, float), shape), order="C") for x in (drive, lmt, vmt)
        )  # writeable
        out = np.empty((shape[0], *self._out_shape))
        flags = np.empty(shape, np.uint8)
        kernel.run(
            self._rows, self._state, drive, lmt, vmt, float(dt), self.max_step, self._excitation, out, flags, self._last
        )
        if shape[0]:
            self._last = out[-1]
        return out, flags

    # ---- runtime changes ------------------------------------------------------------------
    def set_parameters(self, changes: dict):
        """Apply {muscle: {parameter: value}} atomically: everything is validated first, and an
        invalid request raises ParameterError and changes nothing. State carries over by name."""
        unknown = sorted(set(changes) - set(self.params))
        if unknown:
            raise ParameterError(f"unknown muscle(s) {unknown}; muscles: {self.names}")
        merged = {
            name: validate_representable(name, {**self.params[name], **changes.get(name, {})}) for name in self.names
        }
        self.set_muscles(merged)

    def set_muscles(self, muscles: dict):
        """Replace the set of muscles (add, remove, reorder, change parameters) keeping the state of
        every muscle that stays: activation always; fibre length while its tendon stays elastic
        (clamped to the new model's range); elastic tendons new to that kernel start at equilibrium."""
        params = {name: validate_representable(name, values) for name, values in muscles.items()}
        old = {name: row for name, row in zip(self.names, self._state.copy())}
        was_elastic = {n: KIND_BY_MODEL[d["model"]] == ELASTIC for n, d in self.params.items()}
        self._build(params)
        nominal = self.nominal_length()
        amin = self._column("min_activation")
        lmt = np.array([old[n][kernel.LMT] if n in old else nominal[i] for i, n in enumerate(self.names)])
        vmt = np.array([old[n][kernel.VMT] if n in old else 0.0 for n in self.names])
        a = np.array([old[n][kernel.A] if n in old else amin[i] for i, n in enumerate(self.names)])
        self.reset(lmt, vmt, a)
        self._state[:, kernel.DRIVE] = [old[n][kernel.DRIVE] if n in old else a[i] for i, n in enumerate(self.names)]
        keep = np.array([n in old and was_elastic[n] for n in self.names])
        fiber_length = np.array([old[n][kernel.L] if n in old else 0.0 for n in self.names])
        kernel.keep_fiber_lengths(self._rows, self._state, fiber_length, keep)
