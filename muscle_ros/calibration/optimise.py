"""Population optimisers over the calibration problem, evaluated as tasks on the TaskRunner.

Both work in the unit cube (z in [0, 1]^D, x = lower + z (upper - lower)) and evaluate a whole
generation at once: one task per window (and population chunk), each a single MuscleBank of the
chunk's candidates x N muscles (problem.evaluate_task). Results are summed in a fixed order, so a
seeded run gives the same result on any number of workers.

- `cma`: CMA-ES (the `cma` package), bounds handled by its boundary handler, seeded;
- `de`: differential evolution (scipy.optimize.differential_evolution, vectorized, deferred
  updating, no polishing), seeded.

With prior_weight lambda > 0 each candidate's value is J_lambda = J + lambda prior(x) (problem.py);
the Result keeps both. select_prior_weight chooses lambda by leave-one-window-out cross-validation
on the calibration windows: for each lambda of a grid and each window k, calibrate on the other
windows (J_lambda, CMA-ES with the run's seed, its own number of generations), and score J (no
prior) on window k; the lambda with the smallest sum of held-out J (each window's times its task
weight) wins (a tie goes to the larger lambda). The grid's fits run in lockstep: each generation
evaluates the populations of every fold and lambda in one round of tasks (each window only for
the fits that calibrate on it), so the cross-validation costs its evaluations, not one round of
tasks per fit and generation; each fit is the one optimise() would give alone.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..distributed.tasks import ProgressBar
from .problem import Problem, evaluate_task, prior, residual_task, scores

OPTIMISERS = ("cma", "de")
PRIOR_GRID = (0.0, 0.01, 0.1, 1.0)  # lambdas cross-validation chooses among


@dataclass
class Result:
    optimiser: str
    x: np.ndarray  # best candidate, physical units
    objective: float
    evaluations: int
    generations: int
    seconds: float
    history: list = field(default_factory=list)  # (evaluations, best objective so far) per generation
    prior_weight: float = 0.0  # lambda: objective = data_objective + lambda prior(x)
    data_objective: float = float("nan")  # J of x without the prior
    spread: np.ndarray | None = None  # CMA-ES's final standard deviation per value, fractions of its range


class PopulationEvaluator:
    """J of populations (P x D, physical units) through the runner; counts evaluations."""

    def __init__(self, runner, problem: Problem, windows: list, chunks: int = 1, weights=None):
        self.runner, self.problem, self.n_windows = runner, problem, len(windows)
        self.weights = None if weights is None else np.asarray(weights, float)  # per window (problem.scores)
        self._problem, self._windows = runner.share(problem), runner.share(windows)
        self.chunks = max(1, int(chunks))
        self.evaluations = 0

    def terms(self, population: np.ndarray, needed=None) -> np.ndarray:
        """windows x P x (dofs + 1) objective terms; needed (windows x P, bool): only those window
        and candidate pairs are evaluated (the others NaN)."""
        population = np.atleast_2d(population)
        p = population.shape[0]
        needed = np.ones((self.n_windows, p), bool) if needed is None else np.asarray(needed, bool)
        items, where = [], []
        for w in range(self.n_windows):
            rows = np.flatnonzero(needed[w])
            for idx in np.array_split(rows, min(self.chunks, rows.size)) if rows.size else ():
                items.append((w, population[idx]))
                where.append((w, idx))
        results = self.runner.map(evaluate_task, items, problem=self._problem, windows=self._windows)
        self.evaluations += p
        out = np.full((self.n_windows, p, len(self.problem.dofs) + 1), np.nan)
        for (w, idx), r in zip(where, results):
            out[w, idx] = r
        return out

    def __call__(self, population: np.ndarray) -> np.ndarray:
        return scores(self.terms(population), self.weights)

    def residuals(self, population: np.ndarray) -> np.ndarray:
        """P x M torque residuals of every window (problem.residual_task, times sqrt of the window's
        weight): their squares sum to J's torque terms."""
        population = np.atleast_2d(population)
        items = [(w, population) for w in range(self.n_windows)]
        results = self.runner.map(residual_task, items, problem=self._problem, windows=self._windows)
        self.evaluations += population.shape[0]
        weights = np.ones(self.n_windows) if self.weights is None else self.weights
        return np.hstack([r * np.sqrt(q) for r, q in zip(results, weights)])


def _physical(problem: Problem, z: np.ndarray) -> np.ndarray:
    return problem.lower + np.clip(z, 0.0, 1.0) * (problem.upper - problem.lower)


def _unit(problem: Problem, x: np.ndarray) -> np.ndarray:
    span = np.where(problem.upper > problem.lower, problem.upper - problem.lower, 1.0)
    return (x - problem.lower) / span


class CmaRun:
    """One seeded CMA-ES run in the unit cube of problem's bounds, stepped by the caller: ask() a
    generation (physical units), tell() its values; keeps the best candidate and its J without the prior.
    The `cma` package draws from NumPy's global generator, which its seed option seeds: each run
    keeps that generator's state as its own, so runs stepped together sample as each would alone."""

    def __init__(self, problem: Problem, generations: int, popsize: int, seed: int):
        import cma

        self.problem, self.generations = problem, generations
        outer = np.random.get_state()
        self.es = cma.CMAEvolutionStrategy(
            _unit(problem, problem.initial),
            0.25,
            {
                "bounds": [0.0, 1.0],
                "popsize": popsize,
                "seed": seed + 1,
                "verbose": -9,
                "maxiter": generations,
                "tolfun": 1e-10,
                "tolx": 1e-8,
            },
        )
        self._random = np.random.get_state()
        np.random.set_state(outer)
        self.best = (np.inf, problem.initial.copy(), np.inf)  # (value, x, data objective)
        self.generation = 0  # generations told
        self._zs = None

    def done(self) -> bool:
        return bool(self.es.stop()) or self.generation >= self.generations

    def _own_random(self, step):
        outer = np.random.get_state()
        np.random.set_state(self._random)
        try:
            return step()
        finally:
            self._random = np.random.get_state()
            np.random.set_state(outer)

    def ask(self) -> np.ndarray:
        self._zs = np.array(self._own_random(self.es.ask))
        return np.array([_physical(self.problem, z) for z in self._zs])

    def tell(self, population: np.ndarray, values: np.ndarray, data: np.ndarray) -> None:
        self._own_random(lambda: self.es.tell(list(self._zs), values.tolist()))
        i = int(np.argmin(values))
        if values[i] < self.best[0]:
            self.best = (float(values[i]), population[i].copy(), float(data[i]))
        self.generation += 1

    @property
    def spread(self) -> np.ndarray:
        return np.asarray(self.es.stds, float)


def optimise(
    evaluate: PopulationEvaluator,
    method: str,
    generations: int,
    popsize: int,
    seed: int,
    progress=True,
    prior_weight: float = 0.0,
) -> Result:
    problem = evaluate.problem
    if method not in OPTIMISERS:
        raise ValueError(f"optimiser {method!r} is not one of {OPTIMISERS}")
    report = ProgressBar(f"calibration ({method})") if progress is True else (progress or (lambda d, t: None))
    started = time.perf_counter()
    history = []
    best = [np.inf, problem.initial.copy(), np.inf]
    spread = None

    def objective(population):
        data = evaluate(population)
        return data + prior_weight * prior(problem, population) if prior_weight else data, data

    def record(population, values, data):
        i = int(np.argmin(values))
        if values[i] < best[0]:
            best[:] = [float(values[i]), population[i].copy(), float(data[i])]
        history.append((evaluate.evaluations, best[0]))
        report(len(history), generations)

    z0 = _unit(problem, problem.initial)
    if method == "cma":
        run = CmaRun(problem, generations, popsize, seed)
        while not run.done():
            population = run.ask()
            values, data = objective(population)
            run.tell(population, values, data)
            record(population, values, data)
        spread = run.spread
    else:
        from scipy.optimize import differential_evolution

        def batch(zt):  # scipy passes D x S
            population = np.array([_physical(problem, z) for z in zt.T])
            values, data = objective(population)
            record(population, values, data)
            return values

        multiplier = max(1, int(np.ceil(popsize / len(z0))))
        differential_evolution(
            batch,
            [(0.0, 1.0)] * len(z0),
            maxiter=max(generations - 1, 0),
            popsize=multiplier,
            seed=seed,
            vectorized=True,
            updating="deferred",
            polish=False,
            tol=0.0,
            x0=z0,
            init="latinhypercube",
        )
    return Result(
        method,
        best[1],
        best[0],
        evaluate.evaluations,
        len(history),
        time.perf_counter() - started,
        history,
        float(prior_weight),
        best[2],
        spread,
    )


def select_prior_weight(
    runner,
    problem: Problem,
    windows: list,
    generations: int,
    popsize: int,
    seed: int,
    grid=PRIOR_GRID,
    chunks: int = 1,
    weights=None,
) -> tuple[float, dict]:
    """(lambda, {lambda: [held-out J per window]}) by leave-one-window-out cross-validation, the
    fits in lockstep (module docstring); weights: per window (problem.task_weights), the held-out
    J's weights in the sum and the other windows' in each fit. Needs at least 2 windows."""
    if len(windows) < 2:
        raise ValueError("choosing the prior weight by cross-validation needs at least 2 calibration windows")
    weights = np.ones(len(windows)) if weights is None else np.asarray(weights, float)
    evaluate = PopulationEvaluator(runner, problem, windows, chunks)
    fits = [(k, float(lam), CmaRun(problem, generations, popsize, seed)) for k in range(len(windows)) for lam in grid]
    while True:
        active = [fit for fit in fits if not fit[2].done()]
        if not active:
            break
        populations = [run.ask() for _, _, run in active]
        folds = np.concatenate([np.full(len(pop), k) for (k, _, _), pop in zip(active, populations)])
        stacked = np.vstack(populations)
        terms = evaluate.terms(stacked, needed=np.arange(len(windows))[:, None] != folds[None, :])
        start = 0
        for (k, lam, run), population in zip(active, populations):
            rest = [i for i in range(len(windows)) if i != k]
            data = scores(terms[rest, start : start + len(population)], weights[rest])
            values = data + lam * prior(problem, population) if lam else data
            run.tell(population, values, data)
            start += len(population)
    best = np.array([run.best[1] for _, _, run in fits])
    held = evaluate.terms(best, needed=np.arange(len(windows))[:, None] == np.array([k for k, _, _ in fits])[None, :])
    held_out = {float(lam): [] for lam in grid}
    for j, (k, lam, _) in enumerate(fits):
        held_out[lam].append(float(scores(held[[k], j : j + 1])[0]))
    totals = {lam: float(np.dot(weights, v)) for lam, v in held_out.items()}
    low = min(totals.values())
    return max(lam for lam, t in totals.items() if t == low), held_out
