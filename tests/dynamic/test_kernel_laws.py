"""The kernel's component laws on grids of inputs: against the static module's closed forms
where the two claim the same law, and against the properties the step's solvers rely on."""

import numpy as np
import pytest

from brakecalc import static
from brakecalc.dynamic import _kernels as K
from brakecalc.dynamic import build_model
from brakecalc.effects import resolve, without

PRESSURES = np.r_[0.0, np.geomspace(1e2, 2.5e7, 60)]  # 0 to 250 bar [Pa]


def kernel_volume(q, p):
    """Volume [m³] both circuits take with every node and caliper group at pressure p [Pa]."""
    total = 0.0
    for c in range(2):
        total += K.node_volume(q, c, p)[0]
        for k in range(2):
            g = 2 * c + k
            if q[K.group_index(g, K.G_ON)] > 0:
                total += K.group_volume(q, g, p)[0]
    return total


@pytest.mark.parametrize("config", ["full", "no_booster", "mc_front", "mc_rear",
                                    "mc_front_rear"])
@pytest.mark.parametrize("split", ["diagonal", "front_rear"])
def test_circuit_volumes_are_the_static_volume_losses(params, config, split):
    """The nodes and caliper groups of both circuits take what brakecalc.static counts as
    volume losses (all of them but the dead stroke, which the kernel has as a lost stroke)."""
    p = params.with_values({"lines.split": split})
    model = build_model(p, config)
    wheels = model.wheels
    counts = static.Wheels(wheels[0][0] + wheels[1][0], wheels[0][1] + wheels[1][1])
    losses = static.volume_losses(resolve(p), PRESSURES, counts)
    expected = sum(v for name, v in losses.items() if name != "dead_stroke")
    got = np.array([kernel_volume(model.q, x) for x in PRESSURES])
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-18)
    assert got[-1] > 2e-6  # more than 2 cm³ at 250 bar: the grid reaches the laws' range


@pytest.mark.parametrize("law", ["node", "group"])
def test_volume_derivatives_are_those_of_the_volumes(params, law):
    """Newton in circuit_pressure uses the laws' dV/dp: it must be the slope of V (checked
    away from the kinks at the seal knee and the clearance threshold)."""
    q = build_model(params, "full").q
    fn = K.node_volume if law == "node" else K.group_volume
    for p in (0.3e5, 0.6e5, 3e5, 20e5, 80e5, 200e5):
        for index in (0, 1):
            v_lo, _ = fn(q, index, p * (1 - 1e-6))
            v_hi, _ = fn(q, index, p * (1 + 1e-6))
            _, dv = fn(q, index, p)
            slope = (v_hi - v_lo) / (2e-6 * p)
            assert dv == pytest.approx(slope, rel=1e-6, abs=0.0), (law, index, p)


def test_plunger_stroke_is_the_static_law(params):
    q = build_model(params, "full").q
    b = resolve(params).booster
    # through rest (22.5 N), the poppet seating (30 N), lap (70 N) and the stop (77.5 N)
    G = np.linspace(-20.0, 900.0, 921)
    expected = static.plunger_stroke(G, b.threshold_force, b.vacuum_valve_spring_preload,
                                     b.air_valve_spring_rate, b.vacuum_valve_spring_rate,
                                     b.vacuum_valve_clearance, b.air_valve_clearance)
    got = np.array([K.plunger_stroke(q, x) for x in G])
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-18)
    assert got.max() > q[K.B_SVV] + q[K.B_SAV]  # the grid reaches the stop
    assert (got == q[K.B_SVV]).sum() > 30  # and the dead band at the lap point


def booster_models(params):
    """Boosted parameter vectors: the thesis car, its rounded plunger (a gradual jump-in), a
    jump-in below the threshold's B F_th, and no jump-in."""
    return {"thesis": build_model(params, "full").q,
            "rounded": build_model(params.with_values({"booster.plunger_end": "rounded"}),
                                   "full").q,
            "small_jump_in": build_model(params.with_values({"booster.reaction_disc_gap": 0.05}),
                                         "full").q,
            "no_jump_in": build_model(without(params, "booster_jump_in"), "full").q}


def test_lap_laws_are_inverse_and_the_output_law_increases(params):
    """lapped_output_force inverts lap_input_force at and above the threshold, and increases
    strictly everywhere: the pushrod chain's residual is monotone only then."""
    for name, q in booster_models(params).items():
        F_th = q[K.B_FTH]
        F_in = np.linspace(F_th, 6 * F_th, 500)
        out = np.array([K.lapped_output_force(q, x) for x in F_in])
        back = np.array([K.lap_input_force(q, x) for x in out])
        np.testing.assert_allclose(back, F_in, rtol=1e-12, err_msg=name)
        below = np.linspace(0.0, 6 * F_th, 500)
        assert np.all(np.diff([K.lapped_output_force(q, x) for x in below]) > 0), name


def test_lapped_output_is_the_static_booster_characteristic_below_the_knee(params):
    """The kernel's lap point is brakecalc.static.booster_output_force (no knee, no return
    spring) above the threshold, with the rubber's contact band and without it."""
    for name, q in booster_models(params).items():
        for band in (q[K.B_BAND], 0.0):
            q = q.copy()
            q[K.B_BAND] = band
            F_in = np.linspace(q[K.B_FTH], 8 * q[K.B_FTH], 300)
            expected = static.booster_output_force(F_in, q[K.B_B], q[K.B_FTH], q[K.B_FJI],
                                                   F_band=band)
            got = np.array([K.lapped_output_force(q, x) for x in F_in])
            np.testing.assert_allclose(got, expected, rtol=1e-12, err_msg=name)
            F_out = np.linspace(0.0, 8 * q[K.B_FJI] + 1.0, 300)
            expected = static.lap_input_force(F_out, q[K.B_B], q[K.B_FTH], q[K.B_FJI], band)
            got = np.array([K.lap_input_force(q, x) for x in F_out])
            np.testing.assert_allclose(got, expected, rtol=1e-12, err_msg=name)


@pytest.mark.parametrize("config", ["no_booster", "full"])
def test_the_pushrod_solve_satisfies_the_pedal_chain(params, config):
    """rod_solve's pushrod force obeys the pedal law (Eq. 3.34 with the return spring) under
    force control and puts the pedal where asked under travel control; without a booster it
    takes a closed form, which must be the same law."""
    q = build_model(params, config).q
    for x1 in (0.0, 2e-3, 8e-3, 15e-3):
        for D in ((0.0,) if config == "no_booster" else (-200.0, 300.0, 1500.0)):
            for F_pedal in (60.0, 200.0, 700.0):
                F_in, x_rel, x_in = K.rod_solve(q, x1, D, K.DRIVE_FORCE, F_pedal, 0.0, 0.0)
                F_law = K.pushrod_force(q, F_pedal, x_in)
                assert F_in == pytest.approx(F_law, rel=0.0, abs=1e-6)
                assert x_in == pytest.approx(x1 + x_rel + F_in / q[K.KPR], rel=0.0, abs=1e-15)
                # a pad damper (c / h = 4e4 N/m: 400 N·s/m over 10 ms) takes its force
                # c L_p (x_in - x_old) / h from the pad force, whichever way the rod moves
                for x_old in (x1 - 3e-3, x1 + 3e-3):
                    cd = 4e4
                    F_in, x_rel, x_in = K.rod_solve(q, x1, D, K.DRIVE_FORCE, F_pedal, cd, x_old)
                    F_pad = F_pedal - cd * q[K.L_P] * (x_in - x_old)
                    assert F_in == pytest.approx(max(K.pushrod_force(q, F_pad, x_in), 0.0),
                                                 rel=0.0, abs=1e-6)
            s_pedal = 0.06
            F_in, x_rel, x_in = K.rod_solve(q, x1, D, K.DRIVE_TRAVEL, s_pedal, 0.0, 0.0)
            assert F_in > 0
            assert x_in == pytest.approx(s_pedal / q[K.L_P], rel=0.0, abs=1e-12)
