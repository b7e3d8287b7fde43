"""Random parameter sets inside the allowed ranges, and the three models held to each other.

:func:`draw` gives a parameter set whose every field is drawn uniformly inside its allowed
range (:func:`brakecalc.params.field_specs`); a group its cross-field rules refuse (the
booster's valve springs over the vacuum-valve clearance above the threshold force, Coulomb
above stiction, a pedal lever shorter than its pushrod arm, ...) is drawn again, and the
refusals are counted. :func:`compare` runs the static model, the quasi-static and the dynamic
model on a slow force ramp with the hysteresis effects out and gives the pressure of each at
the same pedal forces::

    rng = np.random.default_rng(7)
    params, refused = draw(rng)
    row = compare(params)  # {"pedal_force_N": ..., "static_bar": ..., "quasi_static_bar": ...}

``scripts/random_sets.py`` measures the disagreement rate over many sets; the findings are in
``docs/design/numerics.md`` ("Random parameter sets").
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from brakecalc.effects import CATALOGUE, without
from brakecalc.errors import BrakecalcError
from brakecalc.params import GROUPS, BrakeSystem, default, field_specs, validate

#: the effects a comparison of the three models takes out: the static model has no friction,
#: damping or valve dead band
HYSTERESIS = ("seal_friction", "viscous_damping", "booster_hysteresis", "pedal_friction",
              "pedal_damping")
#: draws of one group before :func:`draw` gives up (a rule no draw can meet) [-]
MAX_DRAWS = 10_000


def _value(spec, rng: np.random.Generator):
    """One value of a field, uniform in its allowed range (a choice or count uniformly)."""
    if spec.kind == "choice":
        return str(rng.choice(spec.choices))
    if spec.kind == "int":
        return int(rng.integers(int(spec.ge), int(spec.le) + 1))
    if spec.kind == "optional_float" and rng.random() < 0.5:
        return None  # the pedal ratio from the lever lengths
    return float(rng.uniform(spec.ge, spec.le))


#: fields of the effects out of the default model: they do not act in a drawn set
_INERT = frozenset(par.path for e in CATALOGUE.values() if not getattr(default().effects, e.id)
                   for par in e.parameters)


def draw(rng: np.random.Generator) -> tuple[BrakeSystem, Counter]:
    """A parameter set with every numeric and choice field drawn uniformly in its allowed
    range (the effect switches at their defaults; the fields of an effect out of the default
    model, which act not, at their defaults too), and the refusals of each group.

    Each group is drawn until its cross-field rules accept it; ``refused[group]`` counts the
    draws they refused [-].
    """
    specs = field_specs()
    refused: Counter = Counter()
    data: dict = {}
    for group in GROUPS:
        if group == "effects":
            continue
        fields = [s for s in specs.values() if s.group == group and s.path not in _INERT]
        for _ in range(MAX_DRAWS):
            data[group] = {s.name: _value(s, rng) for s in fields}
            params, problems = validate({group: data[group]})
            if params is not None:
                break
            refused[group] += 1
        else:  # pragma: no cover - every group's rules can be met
            raise RuntimeError(f"no draw of {group} met its rules: {problems}")
    params, problems = validate(data)
    if params is None:  # pragma: no cover - the rules are per group
        raise RuntimeError(f"a random set was refused: {problems}")
    return params, refused


def compare(params: BrakeSystem, peak_N: float = 500.0, rate_N_per_s: float = 50.0,
            forces_N=(100.0, 200.0, 300.0, 400.0, 500.0)) -> dict[str, np.ndarray]:
    """Primary pressure [bar] of the static, quasi-static and dynamic model at the pedal
    forces ``forces_N`` [N] of a force ramp to ``peak_N`` [N] at ``rate_N_per_s`` [N/s] (the
    apply branch, no hold), with the effects :data:`HYSTERESIS` out.

    Returns ``{"pedal_force_N", "static_bar", "quasi_static_bar", "dynamic_bar"}``, arrays,
    and ``"errors"``: the message of each model that failed (its pressures are NaN).
    """
    from brakecalc.dynamic import force_ramp, quasi_static, simulate
    from brakecalc.static import StaticModel

    p = without(params, HYSTERESIS)
    F = np.asarray(forces_N, dtype=float)
    drive = force_ramp(peak_N, rate_N_per_s, hold_s=0.0, rest_s=0.0)
    t_peak = peak_N / rate_N_per_s

    def at_forces(frame):
        apply = frame[frame["time_s"] <= t_peak + 1e-9]
        return np.interp(F, apply["pedal_force_N"], apply["pressure_primary_bar"])

    out = {"pedal_force_N": F, "errors": {}}
    runs = {"static_bar": lambda: np.asarray(StaticModel(p).pressure(F)) / 1e5,
            "quasi_static_bar": lambda: at_forces(
                quasi_static(p, "full", drive, n_points=401).to_frame()),
            "dynamic_bar": lambda: at_forces(simulate(p, "full", drive, rate_hz=100.0)
                                             .to_frame())}
    for name, run in runs.items():
        try:
            out[name] = run()
        except BrakecalcError as exc:  # a model that fails disagrees with the others
            out[name] = np.full(len(F), np.nan)
            out["errors"][name] = str(exc)
    return out


#: the agreement of two models at one force: within this share of the larger pressure, or
#: within the absolute band below (the jump-in of a low set, a primary spring's preload over
#: the bore) [-] and [bar]
RTOL = 0.10
ATOL_BAR = 0.5


def agree(row: dict) -> str:
    """``"agree"`` when the three pressures of a :func:`compare` row are within
    :data:`RTOL` or :data:`ATOL_BAR` of each other at every force; else what differs: a model
    that failed, or the pair of models that disagree (``"dynamic vs static"``, ...)."""
    if row["errors"]:
        return "failed: " + ", ".join(k.removesuffix("_bar") for k in row["errors"])
    names = {"static_bar": "static", "quasi_static_bar": "quasi-static",
             "dynamic_bar": "dynamic"}
    bad = []
    for a, b in (("dynamic_bar", "static_bar"), ("dynamic_bar", "quasi_static_bar"),
                 ("quasi_static_bar", "static_bar")):
        pa, pb = row[a], row[b]
        if np.any(np.abs(pa - pb) > np.maximum(ATOL_BAR, RTOL * np.maximum(pa, pb))):
            bad.append(f"{names[a]} vs {names[b]}")
    return "agree" if not bad else "; ".join(bad)
