"""Each muscle's parameters as one row of floats, the layout the compiled kernel reads (columns.py).

A row holds the validated parameters (params.NUMERIC, in that order) and the constants derived from
them once per parameter change (pennation width, reciprocals, Newton tolerances, the thelen2003
curve constants).
"""

from __future__ import annotations

import math

import numpy as np

from . import elastic, pennation, thelen2003  # the modules that own the derived constants
from .columns import COLUMNS, FAMILY_BY_NAME, KIND_BY_MODEL, MAX_LENGTH_FACTOR
from .params import NUMERIC, ParameterError, validate_muscle


def parameter_rows(dicts) -> np.ndarray:
    """(muscles, COLUMNS) float array of validated parameter dicts (params.validate_muscle)."""
    rows = np.zeros((len(dicts), len(COLUMNS)))
    for row, d in zip(rows, dicts):
        v = {k: d[k] for k in NUMERIC}
        lo, ls = v["optimal_fiber_length"], v["tendon_slack_length"]
        w = 0.0 if d["model"].endswith("a") else pennation.width(lo, v["pennation_angle_at_optimal"])
        v.update(
            kind=KIND_BY_MODEL[d["model"]],
            family=FAMILY_BY_NAME[d["curves"]],
            ignores_length=float(d["model"] == "1a"),
            w=w,
            w2=w * w,
            inv_Lo=1.0 / lo,
            inv_Ls=math.inf if ls == 0.0 else 1.0 / ls,
            max_length=MAX_LENGTH_FACTOR * (ls + lo),
            vmax_lo=v["max_contraction_velocity"] * lo,
            min_fiber_length=pennation.minimum_fiber_length(lo, w, v["maximum_pennation_angle"]),
            newton_tolerance=elastic.TOLERANCE * lo,
            newton_accept=elastic.ACCEPT * lo,
        )
        v.update(thelen2003.derived(v))
        row[:] = [v[k] for k in COLUMNS]
    return rows


def validate_representable(muscle: str, values: dict) -> dict:
    """validate_muscle, and ParameterError when a value in its range is still too small or too large
    for the curves: a constant they derive from it (thelen2003.derived) is not finite."""
    p = validate_muscle(muscle, values)
    bad = thelen2003.non_finite_constants(p)
    if bad:
        constant, names = bad[0]
        given = ", ".join(f"{n} = {p[n]!r}" for n in names)
        raise ParameterError(
            f"muscle '{muscle}': {given} gives the curves a non-finite {constant}: too small or too large to represent"
        )
    return p


class CurveParameters:
    """Parameters of some muscles as `rows` and as one array per column (attribute per name), for
    evaluating the curves over arrays (tests, plots, notebooks: the curve modules' array forms)."""

    COLUMN = {name: k for k, name in enumerate(COLUMNS)}

    def __init__(self, rows: np.ndarray):
        self.rows = rows
        for k, name in enumerate(COLUMNS):
            setattr(self, name, rows[:, k])

    @classmethod
    def of(cls, dicts) -> "CurveParameters":
        return cls(parameter_rows(dicts))

    def take(self, idx) -> "CurveParameters":
        """The parameters of the muscles idx."""
        return CurveParameters(np.atleast_2d(self.rows[idx]))
