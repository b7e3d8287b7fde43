"""The dynamic model's deceleration: the brakes' demand limited by tyre-road adhesion.

The static module is the outside reference: at the same wheel pressures the dynamic model must
give the static orchestrator's adhesion-limited deceleration, and no configuration may brake
harder than μ g.
"""

import numpy as np
import pytest

from brakecalc.dynamic import CONFIGS, force_ramp, quasi_static, simulate
from brakecalc.static import G, StaticModel

BAR = 1e5


@pytest.mark.parametrize("mu, geometry", [
    (1.0, {}), (0.4, {}),
    # the tallest, shortest car the parameters allow: the rear wheels lift off first
    (1.0, {"vehicle.cg_height": 1500.0, "vehicle.wheelbase": 1500.0}),
], ids=["mu1", "mu0.4", "tall-short"])
@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_deceleration_never_exceeds_road_adhesion(params, config, mu, geometry):
    p = params.with_values({"vehicle.road_adhesion": mu, **geometry})
    frame = simulate(p, config, force_ramp(800.0, 800.0, 0.2, rest_s=0.0),
                     rate_hz=200.0).to_frame()
    assert frame["deceleration_mps2"].max() <= mu * G * (1 + 1e-9)


def test_hard_apply_reaches_but_does_not_pass_the_adhesion_limit(params):
    # 500 N at 250 N/s: the brakes demand ≈ 2 g (19.3 m/s² before the limit)
    frame = simulate(params, "full", force_ramp(500.0, 250.0)).to_frame()
    assert frame["deceleration_mps2"].max() == pytest.approx(1.0 * G, rel=1e-6)
    failed = simulate(params, "circuit_failed", force_ramp(500.0, 100.0)).to_frame()
    # one diagonal circuit: one braked wheel per axle, each with half the axle's adhesion
    assert failed["deceleration_mps2"].max() == pytest.approx(0.5 * G, rel=1e-6)


@pytest.mark.parametrize("peak", [150.0, 500.0])
def test_full_system_deceleration_is_the_static_one_at_the_same_pressures(params, peak):
    # quasi-static: every wheel of a circuit at its MC pressure. In the diagonal split each
    # axle has one wheel on each circuit, so above the pad thresholds the axle demand is the
    # static one at the mean of the two circuit pressures.
    frame = quasi_static(params, "full", force_ramp(peak, peak, 0.0), n_points=300).to_frame()
    p1 = frame["pressure_primary_bar"].to_numpy() * BAR
    p2 = frame["pressure_secondary_bar"].to_numpy() * BAR
    si = params.to_si()
    above = np.minimum(p1, p2) > max(si.front.threshold_pressure, si.rear.threshold_pressure)
    assert above.sum() > 50
    expected = StaticModel(params, "normal").deceleration((p1 + p2) / 2)
    np.testing.assert_allclose(frame["deceleration_mps2"].to_numpy()[above], expected[above],
                               rtol=1e-9, atol=1e-9)


def test_failed_circuit_deceleration_is_the_static_one_per_braked_wheel(params):
    frame = quasi_static(params, "circuit_failed", force_ramp(500.0, 500.0, 0.0),
                         n_points=300).to_frame()
    p1 = frame["pressure_primary_bar"].to_numpy() * BAR
    expected = StaticModel(params, "secondary_failed").deceleration(p1)
    np.testing.assert_allclose(frame["deceleration_mps2"], expected, rtol=1e-9, atol=1e-9)
    assert expected.max() == pytest.approx(0.5 * G, rel=1e-6)  # the limit is reached


def test_low_adhesion_limits_the_deceleration_per_axle(params):
    p = params.with_values({"vehicle.road_adhesion": 0.3})
    frame = quasi_static(p, "full", force_ramp(150.0, 150.0, 0.0), n_points=200).to_frame()
    p1 = frame["pressure_primary_bar"].to_numpy() * BAR
    p2 = frame["pressure_secondary_bar"].to_numpy() * BAR
    si = p.to_si()
    above = np.minimum(p1, p2) > max(si.front.threshold_pressure, si.rear.threshold_pressure)
    expected = StaticModel(p, "normal").deceleration((p1 + p2) / 2)
    np.testing.assert_allclose(frame["deceleration_mps2"].to_numpy()[above], expected[above],
                               rtol=1e-9, atol=1e-9)
    assert frame["deceleration_mps2"].max() == pytest.approx(0.3 * G, rel=1e-6)
