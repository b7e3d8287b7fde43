"""Every parameter of the set is read by a model: changing it changes the static result, the
dynamic model's parameter vector in some configuration, or a dynamic run."""

import numpy as np
import pytest

from brakecalc.dynamic.model import build_model
from brakecalc.params import default, field_specs
from brakecalc.static import StaticModel

#: parameters that no model reads, and why they stay
NOT_READ = {
    "master_cylinder.type": "a name: the types differ by the lost stroke their sets give "
                            "(master_cylinder.dead_stroke), which the models read",
}


#: parameters read only under another setting, and that setting
CONTEXT = {
    "booster.reaction_disc_bulge_ref": {"booster.reaction_disc_law": "power"},
    "booster.reaction_disc_exponent": {"booster.reaction_disc_law": "power"},
    "booster.plunger_rounding": {"booster.plunger_end": "rounded"},
    # the load transfer shows where an axle's adhesion limits it: on a slippery road
    "vehicle.cg_height": {"vehicle.road_adhesion": 0.5},
    # out of the default model (the thesis measured none)
    "pedal.friction": {"effects.pedal_friction": True},
    "pedal.friction_share": {"effects.pedal_friction": True},
    "pedal.damping": {"effects.pedal_damping": True},
}

F_PEDAL = np.linspace(0.0, 1500.0, 31)  # [N]
P_LINE = np.linspace(0.0, 200e5, 21)  # [Pa]
A_TARGET = np.linspace(1.0, 10.0, 10)  # [m/s²]


def _fingerprint(params):
    """What the models make of a parameter set: the static model's pressure, travel and
    deceleration (adhesion and lift-off included), and the dynamic model's parameter vector
    with all its components (configuration 'full'; the degraded modes' strokes are in it)."""
    m = StaticModel(params)
    parts = [m.pressure(F_PEDAL), m.travel(P_LINE), m.deceleration(P_LINE),
             m.pressure_to_reach(A_TARGET), np.atleast_1d(m.jump_in_pressure()),
             build_model(params, "full").q]
    return np.concatenate([np.ravel(np.asarray(x, float)) for x in parts])


def _changed(spec, value):
    if spec.kind == "choice":
        return next(c for c in spec.choices if c != value)
    if spec.kind == "bool":
        return not value
    lo = spec.ge if spec.ge is not None else 0.0
    hi = spec.le if spec.le is not None else max(2 * abs(value), 1.0)
    new = value * 1.1 if value else 0.5 * (lo + hi)
    if new > hi or new < lo:
        new = value * 0.9
    return int(round(new)) if spec.kind == "int" and round(new) != value else (
        value + 1 if spec.kind == "int" else new)


def test_every_parameter_is_read_by_a_model():
    unread = []
    for path, spec in field_specs().items():
        if path.startswith("effects.") or path in NOT_READ or spec.kind == "optional_float":
            continue
        base = default().with_values(CONTEXT.get(path, {}))
        reference = _fingerprint(base)
        value = base.get(path)
        try:
            changed = base.with_values({path: _changed(spec, value)})
        except Exception:  # a cross-field rule refuses this change: try the other way
            changed = base.with_values({path: value * 0.9 if value else 1.0})
        got = _fingerprint(changed)
        same = got.shape == reference.shape and np.allclose(got, reference, rtol=1e-12,
                                                             atol=0.0, equal_nan=True)
        if same:
            unread.append(path)
    assert unread == [], f"parameters no model reads: {unread}"
