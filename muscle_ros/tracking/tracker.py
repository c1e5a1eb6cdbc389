"""TorqueTracker: the muscles' activations that track a reference joint torque, frame by frame
(frame.py's problem and solver, with the work arrays kept between frames)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core import ParameterError, kernel
from ..core.rows import parameter_rows, validate_representable
from . import frame, lookahead

MODES = ("hybrid", "emg_assisted", "static_optimization")


@dataclass
class Weights:
    """The objective's weights: alpha per DoF [1/(N m)^2], beta and gamma [1]."""

    alpha: np.ndarray
    beta: float
    gamma: float


def roles_for(mode: str, names, emg_muscles) -> list:
    """Each muscle's role in a mode: hybrid tracks the muscles with EMG and predicts the others;
    emg_assisted tracks the muscles with EMG and keeps the others at their (zero) input;
    static_optimization predicts every muscle."""
    if mode not in MODES:
        raise ParameterError(f"mode = {mode!r} is not one of {list(MODES)}")
    with_emg = set(emg_muscles)
    unknown = sorted(with_emg - set(names))
    if unknown:
        raise ParameterError(f"muscles with EMG {unknown} are not among the muscles {list(names)}")
    if mode == "static_optimization":
        return ["predicted"] * len(names)
    other = "predicted" if mode == "hybrid" else "fixed"
    return ["tracked" if m in with_emg else other for m in names]


class TorqueTracker:
    """Frame-by-frame torque tracking for a set of muscles about a set of DoFs.

    muscles: {name: parameter dict}; roles: one of frame.ROLES per muscle (in `muscles`' order);
    alpha: per DoF, or one value for all; passive: include the passive fibre force (OpenSim's
    StaticOptimization leaves it out); passes: linearisations per frame (frame.solve_frame);
    linearisation: "secant" (the tangent at the last solution) or "full_activation" (OpenSim's
    StaticOptimization: a times the active force at full activation; frame.py); activation_bounds:
    (lower, upper) of the solved muscles' activations, per muscle or one value each (OpenSim's tool
    uses each muscle's min and max control).
    """

    def __init__(
        self,
        muscles: dict,
        dofs,
        roles,
        alpha=1.0,
        beta: float = 0.0,
        gamma: float = 1.0,
        passive: bool = True,
        passes: int = 1,
        tolerance: float = 1e-9,
        linearisation: str = "secant",
        activation_bounds=(0.0, 1.0),
    ):
        self.names = list(muscles)
        self.dofs = list(dofs)
        if len(roles) != len(self.names) or any(r not in frame.ROLES for r in roles):
            raise ParameterError(f"roles {list(roles)}: one of {list(frame.ROLES)} per muscle ({len(self.names)})")
        alpha = np.broadcast_to(np.asarray(alpha, float), (len(self.dofs),)).copy()
        if not (np.all(np.isfinite(alpha)) and np.all(alpha >= 0) and beta >= 0 and gamma > 0 and passes >= 1):
            raise ParameterError(
                f"weights: alpha {alpha.tolist()} must be >= 0, beta {beta} >= 0, gamma {gamma} > 0; "
                f"passes {passes} >= 1"
            )
        if linearisation not in frame.LINEARISATIONS:
            raise ParameterError(f"linearisation = {linearisation!r} is not one of {list(frame.LINEARISATIONS)}")
        n = len(self.names)
        try:
            lower, upper = (np.broadcast_to(np.asarray(b, float), (n,)).copy() for b in activation_bounds)
        except (TypeError, ValueError) as e:
            raise ParameterError(f"activation_bounds: (lower, upper), one value or one per muscle ({n}): {e}") from e
        if not (
            np.all(np.isfinite(lower))
            and np.all(np.isfinite(upper))
            and np.all((0 <= lower) & (lower <= upper) & (upper <= 1))
        ):
            raise ParameterError(
                f"activation_bounds: 0 <= lower <= upper <= 1 per muscle, got {lower.tolist()} and {upper.tolist()}"
            )
        self.params = {m: validate_representable(m, p) for m, p in muscles.items()}
        self.rows = parameter_rows(list(self.params.values()))
        self.roles = np.array([frame.ROLES[r] for r in roles], np.int64)
        self.weights = Weights(alpha, float(beta), float(gamma))
        self.passive, self.passes, self.tolerance = bool(passive), int(passes), float(tolerance)
        self.linearisation, self.activation_bounds = linearisation, (lower, upper)
        d = len(self.dofs)
        code = frame.LINEARISATIONS[linearisation]
        self._options = (self.passive, self.passes, self.tolerance, 4 * n + 10, code, self.activation_bounds)
        self._work = frame.workspace(n, d)
        self.activation, self.force, self.torque = np.zeros(n), np.zeros(n), np.zeros(d)
        self.iterations = 0  # the solver's, in the last frame of solve() or solve_tick()
        self.drive = np.zeros(n)  # solve_tick's drives
        self._tick_work = lookahead.workspace(n, d)
        self.solve(np.ones(n), np.zeros(n), np.zeros((n, d)), np.zeros(d), np.zeros(n))  # compiles once
        state, out = np.zeros((n, len(kernel.STATE))), np.zeros((len(kernel.OUTPUTS), n))
        length = np.full(n, 0.3)
        kernel.reset(self.rows, state, length, np.zeros(n), np.full(n, 0.5), out, out.copy())
        self.solve_tick(self.rows, state, 1e-3, 1e-3, length, np.zeros(n), np.zeros((n, d)), np.zeros(d), np.zeros(n))
        self.activation[:], self.drive[:] = 0.0, 0.0

    def _weights(self):
        w = self.weights
        return w.alpha, w.beta, w.gamma

    def solve(self, lmt, vmt, moment_arms, reference, emg):
        """One frame: L^MT [m], dL^MT/dt [m/s] and the EMG-driven activation per muscle, moment arms
        (muscles x DoFs) [m], the reference torque per DoF [N m]. Warm-started from the last frame;
        returns (activations, tendon forces [N], torques [N m], converged), arrays reused by the
        next call (the solver's iterations in `iterations`)."""
        data = tuple(_f64(x) for x in (lmt, vmt, moment_arms, reference, emg))
        self.iterations, converged = frame.solve_frame(
            self.rows,
            data,
            self._weights(),
            self.roles,
            self._options,
            self.activation,
            self.force,
            self.torque,
            self._work,
        )
        return self.activation, self.force, self.torque, bool(converged)

    def solve_tick(self, rows, state, dt, max_step, lmt, vmt, moment_arms, reference, drive):
        """The next tick of a bank with excitation input (its parameter rows and state, kernel.py;
        max_step [s] its own): the activations its muscles will have after a step of dt [s] and
        the drives that give them (lookahead.solve_tick), warm-started from the last solution; the
        frame as solve's, with `drive` the muscles' held drives. Returns (activations, drives,
        converged), arrays reused by the next call."""
        data = tuple(_f64(x) for x in (lmt, vmt, moment_arms, reference, drive))
        options = (float(dt), float(max_step), self.tolerance, self._options[3], lookahead.MOVE_WEIGHT)
        self.iterations, converged = lookahead.solve_tick(
            rows, state, data, self._weights(), self.roles, options, self.activation, self.drive, self._tick_work
        )
        return self.activation, self.drive, bool(converged)

    def run(self, lmt, vmt, moment_arms, reference, emg, start=None):
        """Every frame at once (frames first on every argument): (activations, forces, torques,
        converged per frame), each frame warm-started from the one before (the first from `start`,
        else from the last solve)."""
        data = tuple(_f64(x) for x in (lmt, vmt, moment_arms, reference, emg))
        k, n = data[0].shape
        a = np.empty((k, n))
        a[0] = self.activation if start is None else start
        force, tau = np.empty((k, n)), np.empty((k, len(self.dofs)))
        iterations, converged = np.zeros(k, np.int64), np.zeros(k, np.bool_)
        frame.solve_frames(
            self.rows,
            data,
            self._weights(),
            self.roles,
            self._options,
            a,
            force,
            tau,
            iterations,
            converged,
            self._work,
        )
        self.activation[:] = a[-1]
        return a, force, tau, converged


def _f64(x):
    return np.ascontiguousarray(x, dtype=float)
