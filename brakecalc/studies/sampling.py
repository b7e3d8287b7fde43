"""The designs of a study: one row per run, a column per varied parameter path.

:func:`designs` turns a :class:`~brakecalc.studies.spec.StudySpec` and the nominal parameter
set into a table of parameter values (engineering units), the same for the same spec and seed
wherever the study then runs:

* ``sweep``: the full grid of every parameter's values (``values``, or ``n`` points from
  ``min`` to ``max``), the last parameter varying fastest;
* ``monte_carlo``: ``samples`` independent draws (numpy's PCG64 seeded with ``seed``, one
  parameter after the other in the spec's order): a distribution around the nominal value,
  uniform between ``min`` and ``max``, or one of the ``values`` with equal chance;
* ``lhs``: a Latin hypercube of ``samples`` points (:class:`scipy.stats.qmc.LatinHypercube`,
  seeded), mapped through each parameter's distribution as the Monte-Carlo draws are;
* ``sensitivity``: one at a time: the nominal design first, then each parameter alone at each
  of its values (``values``, the ``n`` range points, or nominal × (1 ± tolerance)), the others
  nominal; the column ``varied`` names the parameter moved (``nominal`` for the first row).

A normal distribution's tolerance is ±3σ (:data:`~brakecalc.studies.spec.TOLERANCE_SIGMAS`),
a uniform one's the half-width. Whole-number fields are rounded to whole numbers.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd

from brakecalc.errors import ParameterError
from brakecalc.params import BrakeSystem, field_specs
from brakecalc.studies.spec import TOLERANCE_SIGMAS, ParameterRange, StudySpec

#: the column of a sensitivity study naming the parameter each row moves
VARIED = "varied"
NOMINAL = "nominal"


def nominal_value(params: BrakeSystem, path: str) -> float:
    """The parameter set's value at ``path`` [engineering unit]; the pedal ratio in use
    where the set leaves it empty (taken from the levers)."""
    value = params.get(path)
    if value is None and path == "pedal.ratio":
        return float(params.pedal.effective_ratio)
    return float(value)


def levels(r: ParameterRange, nominal: float) -> np.ndarray:
    """The discrete values of a parameter in a sweep or sensitivity study."""
    if r.values is not None:
        return np.asarray(r.values, dtype=float)
    if r.distribution is not None:
        return np.array([nominal * (1 - r.tolerance), nominal * (1 + r.tolerance)])
    return np.linspace(r.low, r.high, r.n)


def run_count(spec: StudySpec) -> int:
    """Runs the study makes (without building them: a grid can be asked to be huge)."""
    if spec.kind in ("monte_carlo", "lhs"):
        return int(spec.samples)
    sizes = [len(r.values) if r.values is not None else (2 if r.distribution else r.n)
             for r in spec.parameters]
    if spec.kind == "sweep":
        return math.prod(sizes)
    return 1 + sum(sizes)


def _from_unit(r: ParameterRange, u: np.ndarray, nominal: float) -> np.ndarray:
    """Map uniform numbers ``u`` in (0, 1) through the parameter's distribution."""
    from scipy.special import ndtri  # the normal quantile (scipy.stats takes a second to load)

    if r.values is not None:
        values = np.asarray(r.values, dtype=float)
        return values[np.minimum((u * len(values)).astype(int), len(values) - 1)]
    if r.distribution == "normal":
        sigma = abs(nominal) * r.tolerance / TOLERANCE_SIGMAS
        return nominal + sigma * ndtri(u)
    if r.distribution == "uniform":
        low, high = nominal * (1 - r.tolerance), nominal * (1 + r.tolerance)
    else:
        low, high = r.low, r.high
    return low + (high - low) * u


def _draw(r: ParameterRange, rng: np.random.Generator, n: int, nominal: float) -> np.ndarray:
    """``n`` Monte-Carlo draws of one parameter (the generator's own normal and uniform
    variates: several times faster than the quantile of uniform numbers)."""
    if r.distribution == "normal":
        return nominal + abs(nominal) * r.tolerance / TOLERANCE_SIGMAS * rng.standard_normal(n)
    if r.values is not None:
        return np.asarray(r.values, dtype=float)[rng.integers(0, len(r.values), n)]
    if r.distribution == "uniform":
        return rng.uniform(nominal * (1 - r.tolerance), nominal * (1 + r.tolerance), n)
    return rng.uniform(r.low, r.high, n)


def designs(spec: StudySpec, params: BrakeSystem) -> pd.DataFrame:
    """The study's runs: one row each, a column per parameter path [engineering units]
    (and ``varied`` for a sensitivity study), index 0..n-1.

    Raises
    ------
    ParameterError
        A drawn value lies outside its parameter's allowed range (a tolerance too wide for
        the field): the message names the parameter, the value and the range.
    """
    nominal = {r.path: nominal_value(params, r.path) for r in spec.parameters}
    paths = spec.paths
    if spec.kind == "sweep":
        grids = [levels(r, nominal[r.path]) for r in spec.parameters]
        mesh = np.meshgrid(*grids, indexing="ij")
        table = {p: m.ravel() for p, m in zip(paths, mesh)}
    elif spec.kind == "sensitivity":
        rows, varied = [dict(nominal)], [NOMINAL]
        for r in spec.parameters:
            for value in levels(r, nominal[r.path]):
                rows.append({**nominal, r.path: float(value)})
                varied.append(r.path)
        table = {p: np.array([row[p] for row in rows]) for p in paths}
        table[VARIED] = np.array(varied, dtype=object)
    elif spec.kind == "lhs":
        from scipy.stats import qmc

        n, d = int(spec.samples), len(paths)
        u = qmc.LatinHypercube(d=d, seed=np.random.default_rng(spec.seed)).random(n)
        # (0, 1) open: the normal's quantile of an exact 0 would be -inf
        u = np.clip(u, np.finfo(float).tiny, 1 - np.finfo(float).eps)
        table = {r.path: _from_unit(r, np.ascontiguousarray(u[:, j]), nominal[r.path])
                 for j, r in enumerate(spec.parameters)}
    else:
        rng = np.random.default_rng(spec.seed)
        table = {r.path: _draw(r, rng, int(spec.samples), nominal[r.path])
                 for r in spec.parameters}
    frame = pd.DataFrame(table)
    specs = field_specs()
    for path in paths:
        if specs[path].kind == "int":
            frame[path] = np.rint(frame[path]).astype(int)
        _check_range(path, frame[path].to_numpy(dtype=float), spec.where)
    return frame


def _check_range(path: str, values: np.ndarray, where: str) -> None:
    spec = field_specs()[path]
    low = -np.inf if spec.ge is None else spec.ge
    high = np.inf if spec.le is None else spec.le
    outside = (values < low) | (values > high)
    if outside.any():
        worst = values[outside][np.argmax(np.abs(values[outside] - (low + high) / 2)
                                          if np.isfinite(low + high) else 0)]
        prefix = f"{where}: " if where else ""
        raise ParameterError(
            f"{prefix}parameters.{path}: {int(outside.sum())} of {len(values)} sampled values "
            f"lie outside the allowed range {spec.allowed} (e.g. {worst:g} {spec.unit}); "
            f"narrow the tolerance or give 'min'/'max' inside the range")


def check_designs(table: pd.DataFrame, params: BrakeSystem, where: str = "",
                  exact_rows: int = 2000) -> None:
    """Check that the designs are valid parameter sets (the cross-field rules of
    :mod:`brakecalc.params`: a lever longer than the other, Coulomb below stiction, ...).

    Up to ``exact_rows`` rows each row is validated. For more, every corner of the box the
    varied parameters of each group span is: the rules are inequalities between two fields
    of a group, each monotone, so a box whose corners are valid holds only valid designs.
    """
    paths = [c for c in table.columns if c != VARIED]
    prefix = f"{where}: " if where else ""
    if len(table) <= exact_rows:
        for i, row in enumerate(table[paths].itertuples(index=False)):
            values = dict(zip(paths, (v.item() if hasattr(v, "item") else v for v in row)))
            try:
                params.with_values(values)
            except ParameterError as exc:
                raise ParameterError(f"{prefix}run {i} is not a valid design: {exc}") from None
        return
    groups: dict[str, list[str]] = {}
    for path in paths:
        groups.setdefault(path.split(".")[0], []).append(path)
    for members in groups.values():
        bounds = [(table[p].min().item(), table[p].max().item()) for p in members]
        for corner in itertools.islice(itertools.product(*bounds), 4096):
            values = dict(zip(members, corner))
            try:
                params.with_values(values)
            except ParameterError as exc:
                raise ParameterError(
                    f"{prefix}the study's ranges include designs that are not valid, e.g. "
                    f"{', '.join(f'{p} = {v:g}' for p, v in values.items())}: {exc}") from None
