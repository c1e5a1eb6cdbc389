"""The engine's torque-tracking modes (no ROS): at each tick, the drives of the solved muscles come
from muscle_ros.tracking's frame problem against a reference torque instead of from their inputs.

The reference arrives as reference_torque (effort by coordinate name, in the driver's convention
of joint_torque: tau_model = sign tau_driver) and is held per coordinate like every input. Each
tick with a fresh reference on every coordinate that a muscle spans solves one frame at the
tick's L^MT, dL^MT/dt and moment arms, warm-started from the last tick's solution, as it stands
(TorqueTracker.solve): its activations are the drives. With excitation input and
tracking.one_tick_ahead it is posed one tick ahead instead (TorqueTracker.solve_tick,
tracking/lookahead.py): its variables are the activations the muscles will have after the bank's
step, each bounded to what that step can reach from the bank's state, its forces the bank's own
one-tick response, and the tracked muscles' EMG target the activation their held drive gives
after the step; the bank is stepped with the drives that land on the solution, so the activation
dynamics' lag does not reach the torque. A fixed muscle keeps its held drive. A reference older
than input_timeout on any coordinate, or never received, solves nothing: the tracked and fixed
muscles take their inputs (open loop) and the predicted ones 0. With tracking.solve_every = k > 1
the frame is solved on one tick in k and the solved drives are held on the k - 1 ticks between
(a lower solver rate, for a node that cannot afford a solve every tick); the first fresh tick after
a fallback always solves.
"""

from __future__ import annotations

import math

import numpy as np

from muscle_ros.core import ParameterError
from muscle_ros.core.rows import parameter_rows
from muscle_ros.jit import jit
from muscle_ros.runtime.input_rules import MISMATCHED_LENGTHS, NEVER, NON_FINITE, name_layout
from muscle_ros.runtime.joint_space import DUPLICATE_COORDINATE, UNKNOWN_COORDINATE
from muscle_ros.tracking import MODES as TRACKING_MODES
from muscle_ros.tracking import TorqueTracker, roles_for
from muscle_ros.tracking.frame import FIXED, PREDICTED

OPEN_LOOP = "open_loop"
MODES = (OPEN_LOOP, *TRACKING_MODES)
WEIGHTS = ("tracking.alpha", "tracking.beta", "tracking.gamma")
MAX_SOLVE_EVERY = 1000  # [ticks] the longest hold between solves


@jit
def take_reference(idx, pos, effort, now, sign, reference, reference_time):
    """A reference_torque message's coordinates idx (at pos in it) held in the model's convention
    (tau_model = sign tau_driver) with now [ns]; non-finite ones rejected. Returns their count."""
    non_finite = 0
    for k in range(idx.size):
        value = effort[pos[k]]
        if not math.isfinite(value):
            non_finite += 1
            continue
        i = idx[k]
        reference[i], reference_time[i] = sign[i] * value, now
    return non_finite


def check_weights(alpha, beta, gamma) -> None:
    """ParameterError unless alpha >= 0, beta >= 0 and gamma > 0, all finite."""
    for name, value, low in zip(WEIGHTS, (alpha, beta, gamma), (0.0, 0.0, None)):
        ok = math.isfinite(value) and (value > 0.0 if low is None else value >= low)
        if not ok:
            raise ParameterError(f"{name} = {value!r} must be {'> 0' if low is None else '>= 0'} and finite")


class TrackingMode:
    """Torque tracking inside the engine for `mode` (one of tracking.MODES).

    muscles: {name: validated parameter dict}; joints: the engine's JointInputs; predicted: the
    muscles without EMG (hybrid: predicted; emg_assisted: kept at their input; roles_for);
    one_tick_ahead: with excitation input, solve past the tick's activation dynamics (solve_tick),
    else the frame as it stands; solve_every: solve on one tick in this many, the solved drives
    held between."""

    def __init__(
        self,
        muscles: dict,
        joints,
        mode: str,
        alpha: float,
        beta: float,
        gamma: float,
        predicted=(),
        one_tick_ahead=False,
        solve_every=1,
    ):
        names = list(muscles)
        unknown = sorted(set(predicted) - set(names))
        if unknown:
            raise ParameterError(f"tracking.predicted_muscles {unknown} are not among the muscles {names}")
        check_weights(alpha, beta, gamma)
        roles = roles_for(mode, names, [m for m in names if m not in set(predicted)])
        self.mode, self.joints = mode, joints
        self.one_tick_ahead = bool(one_tick_ahead)  # with excitation input: solve_tick, else the frame as it stands
        self.set_solve_every(solve_every)
        self._since_solve = 0  # fresh ticks since the last solve (0: the next fresh tick solves)
        self.tracker = TorqueTracker(muscles, joints.names, roles, alpha=alpha, beta=beta, gamma=gamma)
        self.predicted = self.tracker.roles == PREDICTED
        self.fixed = self.tracker.roles == FIXED
        nq, n = len(joints.names), len(names)
        self.reference = np.zeros(nq)  # held, model convention [N m or N]
        self.reference_time = np.full(nq, NEVER, np.int64)
        self.spanned = joints.spans.any(axis=0)  # the coordinates whose reference the solve needs
        self.used = np.zeros(n)  # the drives the bank was stepped with
        self.residual = np.zeros(nq)  # reference - joint torque, driver's convention
        self.fresh = False  # the last tick tracked its reference (it was fresh): solved or held
        self.solved = False  # the last tick solved (else it held the last solution or fell back)
        self.iterations, self.converged = 0, False
        self._layouts: dict = {}
        none = np.zeros(0, np.intp)  # compile (or load from numba's cache) the rule now, not at the first message
        take_reference(none, none, self.reference, 0, joints.sign, self.reference, self.reference_time)
        self.stats = TrackingStats()

    def set_weights(self, alpha=None, beta=None, gamma=None) -> None:
        """Change the objective's weights (None keeps one); ParameterError changes nothing."""
        w = self.tracker.weights
        alpha = float(w.alpha[0]) if alpha is None else float(alpha)
        beta = w.beta if beta is None else float(beta)
        gamma = w.gamma if gamma is None else float(gamma)
        check_weights(alpha, beta, gamma)
        w.alpha[:], w.beta, w.gamma = alpha, beta, gamma

    def set_solve_every(self, ticks) -> None:
        """Solve on one tick in `ticks` (an integer in [1, MAX_SOLVE_EVERY]); ParameterError changes nothing."""
        if isinstance(ticks, bool) or not isinstance(ticks, int) or not 1 <= ticks <= MAX_SOLVE_EVERY:
            raise ParameterError(
                f"tracking.solve_every = {ticks!r} [ticks] must be an integer in [1, {MAX_SOLVE_EVERY}]"
            )
        self.solve_every = ticks

    def set_muscles(self, params: dict) -> None:
        """The muscles' parameters after a runtime change (the bank's validated ones)."""
        self.tracker.rows = parameter_rows([params[m] for m in self.tracker.names])

    def on_reference(self, names, effort, now_ns: int, counts) -> None:
        """A reference_torque message: effort [N m or N] by coordinate name, any subset and order."""
        effort = np.array(effort, float)  # writable, contiguous: the type take_reference is compiled for
        if len(effort) != len(names):
            counts[MISMATCHED_LENGTHS] += 1
            return
        idx, pos = name_layout(
            names, self.joints.index, self._layouts, counts, UNKNOWN_COORDINATE, DUPLICATE_COORDINATE
        )
        non_finite = take_reference(idx, pos, effort, now_ns, self.joints.sign, self.reference, self.reference_time)
        if non_finite:
            counts[NON_FINITE] += non_finite

    def solves_ahead(self, bank) -> bool:
        """Whether the next drive() poses the frame one tick ahead of `bank` (reading its state)."""
        return self.one_tick_ahead and bank.input_mode == "excitation"

    def drive(self, held, lmt, vmt, stale_before_ns: int, dt: float, bank) -> np.ndarray:
        """The drive per muscle, in [0, 1], for the bank's (MuscleBank) next step of dt [s] from
        the held one (stale inputs already 0)."""
        self.fresh = bool(np.all(self.reference_time[self.spanned] >= stale_before_ns))
        self.solved = self.fresh and (self._since_solve == 0 or self._since_solve >= self.solve_every)
        arms, reference = self.joints.moment_arms, self.reference
        if not self.fresh:
            self._since_solve = 0
        elif not self.solved:  # between solves: the last solution's drives held, a fixed muscle's input
            self._since_solve += 1
            self.used[self.fixed] = held[self.fixed]
            return self.used
        else:
            self._since_solve = 1
        if self.solved and self.solves_ahead(bank):
            rows, state = bank.kernel_arrays()
            tick = (rows, state, dt, bank.max_step)
            _, u, self.converged = self.tracker.solve_tick(*tick, lmt, vmt, arms, reference, held)
            self.iterations = self.tracker.iterations
            np.copyto(self.used, u)
        elif self.solved:  # the frame as it stands: the solved activations are the drives
            a, _, _, self.converged = self.tracker.solve(lmt, vmt, arms, reference, held)
            self.iterations = self.tracker.iterations
            np.clip(a, 0.0, 1.0, out=self.used)
        else:
            self.iterations, self.converged = 0, False
            np.copyto(self.used, held)
            self.used[self.predicted] = 0.0
        return self.used

    def after_step(self, torque) -> None:
        """The residual of the tick's joint torques (driver's convention) and the period's statistics."""
        np.subtract(self.joints.sign * self.reference, torque, out=self.residual)
        self.stats.record(self)


class TrackingStats:
    """Per diagnostics period: ticks solved, held between solves and fallen back, unconverged
    solves, worst iterations and the residual's RMS over the tracked (solved or held) ticks."""

    def __init__(self):
        self._clear()

    def _clear(self):
        self.solved = self.held = self.fallback = self.unconverged = self.max_iterations = 0
        self._squares, self._values = 0.0, 0

    def record(self, mode: TrackingMode) -> None:
        if not mode.fresh:
            self.fallback += 1
            return
        if mode.solved:
            self.solved += 1
            self.unconverged += not mode.converged
            self.max_iterations = max(self.max_iterations, mode.iterations)
        else:
            self.held += 1
        self._squares += float(mode.residual @ mode.residual)
        self._values += mode.residual.size

    def take(self) -> dict:
        """The period's summary, then start a new one."""
        out = {
            "solved_ticks": self.solved,
            "held_ticks": self.held,
            "fallback_ticks": self.fallback,
            "unconverged_solves": self.unconverged,
            "max_iterations": self.max_iterations,
            "residual_rms": math.sqrt(self._squares / self._values) if self._values else 0.0,
        }
        self._clear()
        return out
