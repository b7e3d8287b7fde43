"""The vectorised static model against brakecalc calc, design by design."""

import math

import numpy as np
import pytest

from brakecalc.errors import ParameterError
from brakecalc.params import default
from brakecalc.studies.outputs import static_row
from brakecalc.studies.static_batch import BATCH_OUTPUTS, BatchStaticModel, batch_outputs
from brakecalc.static import StaticModel

#: varied together: every group the force chain and the volumes read
RANGES = {
    "master_cylinder.bore": (17.0, 25.0),
    "booster.boost_ratio": (3.0, 9.0),
    "booster.threshold_force": (60.0, 120.0),
    "booster.vacuum": (0.3, 0.8),
    "front.piston_diameter": (45.0, 60.0),
    "rear.piston_diameter": (30.0, 42.0),
    "pedal.ratio": (2.2, 4.5),
    "lines.hose_expansion": (5.0, 40.0),
    "front.pad_compressibility": (0.5, 4.0),
    "vehicle.cg_height": (400.0, 700.0),
    "vehicle.road_adhesion": (0.6, 1.2),
}

#: features read from calc's 2001-point curve between points, against the exact inverse
CURVE_READ = {"threshold_force_N": 0.6, "travel_at_10_bar_mm": 0.05, "travel_at_50_bar_mm": 0.05,
              "pedal_force_at_0_3g_N": 0.6, "pedal_travel_at_0_3g_mm": 0.05,
              "pedal_force_at_0_5g_N": 0.6, "pedal_travel_at_0_5g_mm": 0.05,
              "pedal_force_at_0_8g_N": 0.6, "pedal_travel_at_0_8g_mm": 0.05}


def _designs(n, seed=7):
    rng = np.random.default_rng(seed)
    return {p: rng.uniform(lo, hi, n) for p, (lo, hi) in RANGES.items()}


def test_model_attributes_match_the_scalar_model():
    # every attribute StaticModel sets must be set by the batch model too, so that a change of
    # StaticModel.__init__ shows here rather than as a silently stale batch attribute
    params = default()
    values = {p: np.array([params.get(p) or params.pedal.effective_ratio]) for p in RANGES}
    from brakecalc.studies.static_batch import batch_si

    for mode in ("normal", "booster_failed", "primary_failed", "secondary_failed"):
        scalar = StaticModel(params, mode)
        batch = BatchStaticModel(params, batch_si(params, values), mode)
        assert set(vars(batch)) == set(vars(scalar))
        for name, value in vars(scalar).items():
            if isinstance(value, float):
                np.testing.assert_allclose(np.asarray(getattr(batch, name), float), value,
                                           rtol=1e-12, err_msg=name)


def test_every_batch_output_equals_calc_per_design():
    n = 12
    params = default()
    values = _designs(n)
    names = list(BATCH_OUTPUTS)
    batch = batch_outputs(params, values, names)
    compared = set()
    for i in range(n):
        design = params.with_values({p: float(v[i]) for p, v in values.items()})
        expected = static_row(design, names)
        for name in names:
            want, got = expected[name], batch[name][i]
            if want is None or (isinstance(want, float) and math.isnan(want)):
                assert math.isnan(got), (name, i, got)
                continue
            if name in CURVE_READ:
                assert got == pytest.approx(want, abs=CURVE_READ[name]), (name, i)
            else:
                assert got == pytest.approx(want, rel=1e-9, abs=1e-9), (name, i)
            compared.add(name)
    # every figure was compared on some design, but 0.9 g with a circuit failed: half the
    # brakes of a diagonal split cannot reach it on any road (both models give none)
    unreachable = {n for n in names if "_failed." in n and n.endswith("0_9g")
                   and "booster" not in n}
    assert len(unreachable) == 6
    assert compared == set(names) - unreachable


def test_degraded_mode_as_the_study_mode():
    params = default()
    values = _designs(4, seed=3)
    batch = batch_outputs(params, values, ["deceleration_mps2_at_500N"], mode="booster_failed")
    for i in range(4):
        design = params.with_values({p: float(v[i]) for p, v in values.items()})
        want = static_row(design, ["deceleration_mps2_at_500N"], "booster_failed")
        assert batch["deceleration_mps2_at_500N"][i] == pytest.approx(
            want["deceleration_mps2_at_500N"], rel=1e-9)


def test_varying_a_parameter_of_a_switched_off_effect_is_refused():
    params = default().with_values({"effects.pad_clearance": False})
    with pytest.raises(ParameterError, match="front.running_clearance.*switches off"):
        batch_outputs(params, {"front.running_clearance": np.array([0.1, 0.2])},
                      ["pedal_travel_mm_at_0_9g"])
