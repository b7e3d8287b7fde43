"""Tests of brakecalc.static: every equation against a hand calculation, the thesis's sound
numbers, the degraded modes, the volume budget, and properties with hypothesis.

Hand calculations are written out in the comments; the numbers in them are the ones the
asserts use, so a reader can check the arithmetic with a pocket calculator. References:
thesis = Ho 2009 (shared/reference), coefficients.md = shared/reference/coefficients.md.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from brakecalc import static
from brakecalc.effects import without
from brakecalc.errors import ParameterError
from brakecalc.params import default
from brakecalc.static import (
    BAR,
    G,
    LOSS_NAMES,
    StaticModel,
    Wheels,
    adhesion_utilisation,
    air_compression_loss,
    axle_brake_force,
    booster_assist_force,
    booster_input_force,
    booster_output_force,
    brake_torque,
    braking_efficiency,
    clearance_loss,
    deceleration,
    dynamic_axle_loads,
    fluid_compression_loss,
    knee_point,
    line_pressure,
    max_assist_force,
    pad_compression_loss,
    pedal_ratio,
    pedal_travel,
    pipe_loss_coefficient,
    piston_area,
    proportional_loss,
    pushrod_force,
    seal_deformation_loss,
    static_characteristics,
    volume_losses,
    working_wheels,
)

# The thesis car in numbers used throughout (Tables 3.2, 3.3, section 3.3):
# A_mc = π/4 · 20.64² mm² = 0.785398 · 426.0096 = 334.587 mm²
A_MC = 334.587e-6  # [m²]
# L_p = 311.5 / 119.7 = 2.60234
L_P = 2.60234
# W = 9205 + 7575 = 16 780 N
W = 16780.0

SETTINGS = settings(max_examples=60, deadline=None)


@pytest.fixture(scope="module")
def normal():
    return static_characteristics(default())


# ------------------------------------------------------------------------------------------
# Pedal and booster, Eqs. 3.13-3.19
# ------------------------------------------------------------------------------------------

def test_pedal_ratio_eq_3_14():
    # L_p = d_app / d_in = 311.5 mm / 119.7 mm = 2.60234
    assert pedal_ratio(0.3115, 0.1197) == pytest.approx(2.60234, rel=1e-5)


def test_pushrod_force_eq_3_13():
    # F_in = L_p · F_app = 2.6 · 100 N = 260 N
    assert pushrod_force(100.0, 2.6) == pytest.approx(260.0)


def test_booster_assist_force_eq_3_16():
    # F_boost = F_in·B − F_in = 100·6 − 100 = 500 N; at B = 1 no assist
    assert booster_assist_force(100.0, 6.0) == pytest.approx(500.0)
    assert booster_assist_force(100.0, 1.0) == 0.0


def test_max_assist_force_thesis_booster():
    # full disc π/4 · 0.255² = 0.785398 · 0.065025 = 0.0510705 m²
    # effective 0.92 · 0.0510705 = 0.0469849 m²; 0.7 bar = 70 000 Pa → 70 000 · 0.0469849 = 3288.9 N
    assert max_assist_force(0.7e5, 0.255, 0.92) == pytest.approx(3288.9, rel=1e-4)
    # full disc: 70 000 · 0.0510705 = 3574.9 N
    assert max_assist_force(0.7e5, 0.255) == pytest.approx(3574.9, rel=1e-4)


def test_piston_area():
    # π/4 · 57² mm² = 0.785398 · 3249 = 2551.76 mm²;  π/4 · 20.64² = 334.587 mm²
    assert piston_area(0.057) == pytest.approx(2551.76e-6, rel=1e-5)
    assert piston_area(0.02064) == pytest.approx(A_MC, rel=1e-5)


def test_line_pressure_eq_3_18_3_19():
    # 1000 N / 334.587 mm² = 2.98876 N/mm² = 29.89 bar
    assert line_pressure(1000.0, A_MC) / BAR == pytest.approx(29.8876, rel=1e-4)
    # with η = 0.9: 0.9 · 29.8876 = 26.899 bar
    assert line_pressure(1000.0, A_MC, 0.9) / BAR == pytest.approx(26.899, rel=1e-4)


def test_booster_output_force_branches():
    # B = 6, threshold 70 N, jump-in 500 N, F_max 3300 N
    F = booster_output_force([50.0, 70.0, 80.0, 100.0, 660.0, 1000.0], 6.0, 70.0, 500.0, 3300.0)
    # 50 N < threshold → 0; 70 N: max(500, 420) = 500 (jump-in); 80 N: max(500, 480) = 500;
    # 100 N: 600; 660 N: min(3960, 660 + 3300 = 3960) = 3960 (the knee); 1000 N: 1000 + 3300 = 4300
    assert_allclose(F, [0.0, 500.0, 500.0, 600.0, 3960.0, 4300.0])


def test_booster_input_force_hand_values():
    # inverse of the above: 600 N → 600/6 = 100 N; 4300 N → 4300 − 3300 = 1000 N;
    # anything up to the jump-in (≤ 500 N) is reached at the threshold, 70 N; 0 N → 0 N
    F = booster_input_force([0.0, 300.0, 500.0, 600.0, 4300.0], 6.0, 70.0, 500.0, 3300.0)
    assert_allclose(F, [0.0, 70.0, 70.0, 100.0, 1000.0])


def test_knee_point_formula():
    # F_in,knee = F_max/(B − 1) = 3288.9/5 = 657.79 N
    # p_knee = B·F_knee/A_mc = 6 · 657.79 / 334.587e-6 = 3946.7 / 334.587e-6 = 117.96 bar
    F, p = knee_point(3288.9, 6.0, A_MC)
    assert F == pytest.approx(657.79, rel=1e-4)
    assert p / BAR == pytest.approx(117.96, rel=1e-4)
    # η = 0.8 scales the pressure only: 0.8 · 117.96 = 94.37 bar
    F, p = knee_point(3288.9, 6.0, A_MC, 0.8)
    assert F == pytest.approx(657.79, rel=1e-4)
    assert p / BAR == pytest.approx(94.37, rel=1e-4)
    # knee pressure = F_max·B/((B − 1)·A_mc) (coefficients.md section 2)
    assert p == pytest.approx(0.8 * 3288.9 * 6 / (5 * A_MC))


def test_knee_point_without_assist_is_infinite():
    F, p = knee_point(3288.9, 1.0, A_MC)
    assert math.isinf(F) and math.isinf(p)


# ------------------------------------------------------------------------------------------
# Brakes and vehicle
# ------------------------------------------------------------------------------------------

def test_brake_torque_two_faces():
    # T = 2·μ·n·A·(p − p_th)·r = 2 · 0.4 · 1 · 2551.76e-6 m² · (11 − 1)e5 Pa · 0.15 m
    #   = 0.8 · 2551.76e-6 · 1e6 · 0.15 = 0.8 · 2551.76 · 0.15 = 306.21 N·m
    assert brake_torque(11e5, 1e5, 2551.76e-6, 1, 0.4, 0.15) == pytest.approx(306.21, rel=1e-4)
    # below the threshold there is no torque (not negative torque)
    assert brake_torque(0.5e5, 1e5, 2551.76e-6, 1, 0.4, 0.15) == 0.0
    # two pistons: twice the torque
    assert brake_torque(11e5, 1e5, 2551.76e-6, 2, 0.4, 0.15) == pytest.approx(612.42, rel=1e-4)


def test_axle_brake_force_table_3_2_front_and_rear():
    # front per bar: 2 · 0.40 · 2551.76e-6 · 1e5 · 0.150 = 30.621 N·m; axle 2 · 30.621 / 0.307 = 199.49 N
    T_f = brake_torque(1e5, 0.0, piston_area(0.057), 1, 0.40, 0.150)
    assert T_f == pytest.approx(30.621, rel=1e-4)
    assert axle_brake_force(T_f, 0.307) == pytest.approx(199.5, abs=0.1)
    # rear: π/4·38² = 1134.115 mm²; 2 · 0.38 · 1134.115e-6 · 1e5 · 0.130 = 11.205 N·m;
    # axle 2 · 11.205 / 0.307 = 72.997 N
    T_r = brake_torque(1e5, 0.0, piston_area(0.038), 1, 0.38, 0.130)
    assert T_r == pytest.approx(11.205, rel=1e-4)
    assert axle_brake_force(T_r, 0.307) == pytest.approx(73.0, abs=0.1)


def test_deceleration():
    # a = F·g/W: 0.9 · 16 780 N braking force on a 16 780 N car → 0.9 g = 8.826 m/s²
    assert deceleration(0.9 * W, W) == pytest.approx(0.9 * 9.80665)
    assert G == 9.80665


def test_dynamic_axle_loads():
    # transfer = z·W·h/L = 0.9 · 16 780 · 0.45 / 2.754 = 15 102 · 0.163399 = 2467.6 N
    # front 9205 + 2467.6 = 11 672.6 N; rear 7575 − 2467.6 = 5107.4 N
    W_f, W_r = dynamic_axle_loads(9205.0, 7575.0, 0.9, 0.45, 2.754)
    assert W_f == pytest.approx(11672.6, abs=0.1)
    assert W_r == pytest.approx(5107.4, abs=0.1)
    assert W_f + W_r == pytest.approx(W)  # load transfer conserves the weight


def test_adhesion_utilisation_and_braking_efficiency():
    # f = F/W_dyn = 4000/5000 = 0.8; a lifted axle (W ≤ 0) needs infinite friction
    assert adhesion_utilisation(4000.0, 5000.0) == pytest.approx(0.8)
    assert np.isinf(adhesion_utilisation(100.0, 0.0))
    # η_b = z / max(f_f, f_r) = 0.8 / 0.85 = 0.94118
    assert braking_efficiency(0.8, 0.85, 0.7) == pytest.approx(0.94118, rel=1e-4)
    # ideal distribution: both axles use z → efficiency 1
    assert braking_efficiency(0.7, 0.7, 0.7) == pytest.approx(1.0)


# ------------------------------------------------------------------------------------------
# Volume losses, Eqs. 3.20-3.27, and pedal travel, Eq. 3.28
# ------------------------------------------------------------------------------------------

def test_pipe_loss_coefficient_eq_3_21():
    # inner diameter 4.75 − 2·0.7 = 3.35 mm; D³ = (3.35e-3)³ = 3.7595e-8 m³
    # K_BL = 0.79 · 3.7595e-8 / (0.7e-3 · 207e9) = 2.9700e-8 / 1.449e8 = 2.0497e-16 m³/(Pa·m)
    assert pipe_loss_coefficient(3.35e-3, 0.7e-3, 207e9) == pytest.approx(2.0497e-16, rel=1e-4)


def test_proportional_loss_hose_eq_3_22():
    # 1.5e-13 m³/(Pa·m) · 100e5 Pa · 1.6 m = 2.4e-6 m³ = 2.4 cm³
    assert proportional_loss(1.5e-13, 100e5, 1.6) == pytest.approx(2.4e-6)
    # lumped (length 1): K_mc = 1e-14 m³/Pa · 50e5 Pa = 5e-8 m³ = 50 mm³
    assert proportional_loss(1e-14, 50e5) == pytest.approx(5e-8)


def test_pad_compression_loss_eq_3_25():
    # n·A·C·p = 1 · 2551.76e-6 m² · 1.8e-11 m/Pa · 100e5 Pa = 4.5932e-7 m³ = 0.459 cm³
    assert pad_compression_loss(2551.76e-6, 1, 1.8e-11, 100e5) == pytest.approx(4.5932e-7, rel=1e-4)


def test_fluid_compression_loss_eq_3_27():
    # V·p/K = 60e-6 m³ · 100e5 Pa / 1.6e9 Pa = 3.75e-7 m³
    assert fluid_compression_loss(60e-6, 1.6e9, 100e5) == pytest.approx(3.75e-7)


def test_air_compression_loss_isothermal():
    # V0·(1 − p_atm/(p_atm + p)): 1 bar gauge halves the air, 9 bar gauge leaves a tenth
    assert air_compression_loss(1e-6, 1e5) == pytest.approx(0.5e-6)
    assert air_compression_loss(1e-6, 9e5) == pytest.approx(0.9e-6)
    assert air_compression_loss(1e-6, -1e5) == 0.0  # suction does not create volume


def test_seal_deformation_loss_table_c1():
    # 8.42 mm³ up to 1 bar, then 0.0425 mm³/bar: at 50 bar 8.42 + 0.0425 · 49 = 10.5025 mm³
    # (Table C1: 10.52 mm³ at 50 bar)
    assert seal_deformation_loss(8.42e-9, 0.0425e-14, 50e5) == pytest.approx(10.5025e-9)
    # at 0.5 bar half the initial volume: 4.21 mm³; two seals double it
    assert seal_deformation_loss(8.42e-9, 0.0425e-14, 0.5e5) == pytest.approx(4.21e-9)
    assert seal_deformation_loss(8.42e-9, 0.0425e-14, 50e5, 2) == pytest.approx(21.005e-9)


def test_clearance_loss():
    # full clearance above the threshold: 1 · 2551.76e-6 m² · 0.15e-3 m = 3.8276e-7 m³
    assert clearance_loss(2551.76e-6, 1, 0.15e-3, 2e5, 0.75e5) == pytest.approx(3.8276e-7, rel=1e-4)
    # half the threshold pressure (0.375 bar) takes half: 1.9138e-7 m³
    assert clearance_loss(2551.76e-6, 1, 0.15e-3, 0.375e5, 0.75e5) == pytest.approx(1.9138e-7,
                                                                                    rel=1e-4)
    assert clearance_loss(2551.76e-6, 1, 0.15e-3, 0.0, 0.75e5) == 0.0


def test_clearance_loss_at_a_vanishing_threshold_is_the_whole_clearance_without_a_warning():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # p / p_th overflowing to inf is min(inf, 1) = 1
        v = clearance_loss(2551.76e-6, 1, 0.15e-3, np.array([200e5, 0.0]), 1e-310)
    assert v.tolist() == pytest.approx([3.8276e-7, 0.0], rel=1e-4)


def test_pedal_travel_eq_3_28_fig_6_2():
    # coefficients.md: 4.76 cm³ / 334.587 mm² = 14.226 mm of MC stroke; × 2.6 = 36.99 mm (Fig 6.2)
    assert pedal_travel(4.76e-6, A_MC, 0.0, 2.6) == pytest.approx(36.99e-3, rel=1e-3)
    # the dead stroke adds L_p·s0: 2.6 · (14.226 + 2) mm = 42.19 mm
    assert pedal_travel(4.76e-6, A_MC, 2e-3, 2.6) == pytest.approx(42.19e-3, rel=1e-3)


# ------------------------------------------------------------------------------------------
# Strokes at the pushrod: booster input rod (plunger) and pedal deflection
# ------------------------------------------------------------------------------------------
# Thesis booster (Table 5.3 and params.py): threshold F_th = 70 N, B = 6.4, air-valve spring
# k_av = 1500 N/m, vacuum-valve (poppet) spring k_vv = 1000 N/m with 40 N at lap, vacuum-valve
# clearance (stroke to lap) 3 mm, air-valve clearance 5 mm, F_max = 3289 N, return spring
# 200 N; a jump-in output F_ji = 501.88 N (15 bar · 334.587 mm²) for the spring-force branches.
# Springs at rest G_0 = 70 − 40 − 2500 · 3e-3 = 22.5 N; the poppet seats at 70 − 40 = 30 N;
# stop after 3 + 5 = 8 mm at G_stop = 70 + 1500 · 5e-3 = 77.5 N.
F_TH, F_PP, K_AV, K_VV, S_VV, S_AV, F_JI, F_MAX = 70.0, 40.0, 1500.0, 1000.0, 3e-3, 5e-3, \
    501.88, 3289.0


def test_plunger_spring_force_branches():
    f = static.plunger_spring_force
    # at lap (between threshold and knee) the springs hold the threshold force
    assert float(f(1673.0, F_TH, 6.4, F_JI, F_MAX, 200.0)) == 70.0
    assert float(f(300.0, F_TH, 6.4, F_JI, F_MAX, 200.0)) == 70.0  # below the jump-in
    # above the knee: input F_out − F_max + F_ret, the disc returns F_out/B:
    # 4000 − 3289 + 200 − 4000/6.4 = 911 − 625 = 286 N more, G = 356 N
    assert float(f(4000.0, F_TH, 6.4, F_JI, F_MAX, 200.0)) == pytest.approx(356.0)
    # booster failed (F_max = 0), output below the jump-in: the rubber has not reached the
    # plunger, all of the input 334.6 + 200 = 534.6 N is on the springs
    assert float(f(334.6, F_TH, 6.4, F_JI, 0.0, 200.0)) == pytest.approx(534.6)
    # ... above it the disc returns 1000/6.4 = 156.25 N: G = 70 + 1200 − 156.25 = 1113.75 N
    assert float(f(1000.0, F_TH, 6.4, F_JI, 0.0, 200.0)) == pytest.approx(1113.75)
    # without a knee the valve always laps
    assert float(f(1e5, F_TH, 6.4, F_JI, np.inf, 200.0)) == 70.0


def test_plunger_stroke_rest_lap_and_stop():
    def x(G):
        return float(static.plunger_stroke(G, F_TH, F_PP, K_AV, K_VV, S_VV, S_AV))

    assert x(-5.0) == 0.0 and x(22.5) == 0.0  # the springs' preload holds the plunger
    # on both springs: (26.25 − 22.5) N / 2500 N/m = 1.5 mm
    assert x(26.25) == pytest.approx(1.5e-3)
    # at lap from the poppet seating (30 N) to the threshold (70 N): the 40 N dead band
    assert x(30.0) == pytest.approx(3e-3) and x(50.0) == pytest.approx(3e-3)
    assert x(70.0) == pytest.approx(3e-3)
    # on the air-valve spring alone: 3 mm + (73.75 − 70)/1500 = 5.5 mm; stop at 8 mm
    assert x(73.75) == pytest.approx(5.5e-3)
    assert x(77.5) == pytest.approx(8e-3)
    # on the stop: 8 mm + (534.6 − 77.5) N / 1e6 N/m = 8.4571 mm
    assert x(534.6) == pytest.approx(8.4571e-3)


def test_pedal_deflection():
    # 1761 N on the 2e6 N/m pedal and pushrod: 0.8805 mm (no booster, 50 bar)
    assert float(static.pedal_deflection(1761.0, 2e6)) == pytest.approx(0.8805e-3)


def test_static_contact_stiffness_is_the_dynamic_models():
    from brakecalc.dynamic import model

    assert static.PLUNGER_CONTACT_STIFFNESS == model.PLUNGER_CONTACT_STIFFNESS


def test_booster_failed_travel_by_hand():
    # booster failed at 10 bar: MC stroke Σ V / A_mc = 7.5813 mm, so
    #   primary spring (Eq. 3.1) at half of it: 70 + 2400 · 3.7906e-3 = 79.098 N
    #   F_out = 10e5 · 334.587e-6 + 79.098 = 413.685 N
    #   return spring at the MC stroke: 200 + 3456 · 7.5813e-3 = 226.201 N
    #   F_in = 413.685 + 226.201 = 639.886 N
    #   plunger on its stop: 8 mm + (639.886 − 77.5)/1e6 = 8.5624 mm
    #   pedal deflection 639.886/2e6 = 0.31994 mm
    m = StaticModel(default(), "booster_failed")
    assert float(m.mc_stroke(10e5)) == pytest.approx(7.5813e-3, rel=1e-4)
    assert float(m.mc_spring_force(10e5)) == pytest.approx(79.098, abs=1e-3)
    assert float(m.return_spring_force(10e5)) == pytest.approx(226.201, abs=1e-3)
    assert float(m.pushrod_force_for(10e5)) == pytest.approx(639.886, abs=1e-3)
    strokes = {k: float(v) for k, v in m.strokes(10e5).items()}
    assert strokes["booster_plunger"] == pytest.approx(8.5624e-3, rel=1e-5)
    assert strokes["pedal_deflection"] == pytest.approx(0.31994e-3, rel=1e-4)
    # against normal operation (plunger at lap, 3 mm; F_out = 413.685 N is below the jump-in
    # 566.77 N less its 56.68 N contact band, so F_in = F_th = 70 N, 0.035 mm):
    # 2.60234 · (8.5624 − 3.0 + 0.31994 − 0.035) mm = 2.60234 · 5.8473 = 15.217 mm more pedal
    normal = StaticModel(default())
    assert float(m.travel(10e5) - normal.travel(10e5)) * 1e3 == pytest.approx(15.217, abs=0.01)



def test_volume_losses_thesis_car_by_hand():
    """Every row of the volume loss at 50 bar, normal mode, by hand (mm³ in the comments)."""
    si = StaticModel(default()).si
    V = {k: float(v) * 1e9 for k, v in volume_losses(si, 50e5).items()}  # [mm³]
    expected = {
        # 2 mm dead stroke × 334.587 mm² = 669.17 mm³
        "dead_stroke": 2.0 * 334.587,
        # 2 front pistons · 2551.76 mm² · 0.15 mm + 2 rear · 1134.115 · 0.15 = 765.53 + 340.23
        "pad_clearance": 2 * 2551.76 * 0.15 + 2 * 1134.115 * 0.15,
        # MC 2 seals · (8.42 + 0.0425·49) + 4 caliper pistons · (0.07 + 0.0316·49)
        #   = 2 · 10.5025 + 4 · 1.6184 = 21.005 + 6.4736 = 27.479
        "seal_deformation": 2 * (8.42 + 0.0425 * 49) + 4 * (0.07 + 0.0316 * 49),
        # 100 mm³ air at 1 bar abs · (1 − 1/51) = 98.039 mm³
        "entrained_air": 100.0 * (1 - 1 / 51),
        # K_mc 1 mm³/bar · 50 bar
        "master_cylinder": 1.0 * 50,
        # 2.0497e-16 m³/(Pa·m) · 7.5 m · 50e5 Pa = 7.686e-9 m³ = 7.686 mm³
        "pipes": 2.0497e-16 * 7.5 * 50e5 * 1e9,
        # 15 mm³/(bar·m) · 1.6 m · 50 bar = 1200 mm³
        "hoses": 15 * 1.6 * 50,
        # (2 · 8 + 2 · 3.5) mm³/bar · 50 bar = 23 · 50 = 1150 mm³
        "calipers": (2 * 8 + 2 * 3.5) * 50,
        # 1.8 µm/bar = 1.8e-3 mm/bar; (2 · 2551.76 + 2 · 1134.115) · 1.8e-3 · 50 = 7371.75 · 0.09
        "pads": (2 * 2551.76 + 2 * 1134.115) * 1.8e-3 * 50,
        # 60 000 mm³ · 50e5 / 1.6e9 = 187.5 mm³
        "fluid": 60000 * 50e5 / 1.6e9,
        # no circuit failed: no free piston stroke
        "failed_chamber": 0.0,
    }
    assert set(V) == set(expected) == set(LOSS_NAMES) - set(static.STROKES)
    for name, value in expected.items():
        assert V[name] == pytest.approx(value, rel=1e-4), name


# ------------------------------------------------------------------------------------------
# The thesis's sound numbers and the design goals of the default car
# ------------------------------------------------------------------------------------------

#: the thesis's spreadsheet force chain: no spring between pedal force and line pressure
SPRINGLESS = {"booster.return_spring_preload": 0.0, "booster.return_spring_rate": 0.0,
              "master_cylinder.primary_spring_preload": 0.0,
              "master_cylinder.primary_spring_rate": 0.0, "pedal.return_spring_rate": 0.0}


def test_default_knee_point_by_hand(normal):
    # the knee: B F_in = F_in + F_max − F_ret(x_mc), the MC spring F_k1 at half the stroke
    # (fixed point of the static model, at 103.24 bar: MC stroke 25.83 mm):
    #   F_ret = 200 + 3456 · 25.83e-3 = 289.25 N → F_in = (3288.94 − 289.25)/5.4 = 555.50 N
    #   F_k1 = 70 + 2400 · 12.91e-3 = 100.99 N → p = (6.4 · 555.50 − 100.99)/334.587 mm²
    #   = 3454.20/334.587 = 103.24 bar
    # (without the springs 609.06 N and 110.52 bar); checked against the two balances:
    knee = normal.summary["knee_point"]
    m = StaticModel(default())
    p = knee["pressure_bar"] * BAR
    F_in = float((m.F_max - m.return_spring_force(p)) / (m.B - 1))
    assert knee["pushrod_force_N"] == pytest.approx(F_in, rel=1e-6)
    assert p == pytest.approx((m.B * F_in - float(m.mc_spring_force(p))) / m.A_mc, rel=1e-6)
    assert knee["pressure_bar"] == pytest.approx(103.24, abs=0.01)  # 110.52 without springs
    # pedal: 555.50/2.60234 = 213.46 N + the pedal return spring 222 N/m · 75.74 mm = 16.81 N
    assert knee["pedal_force_N"] == pytest.approx(230.27, abs=0.01)


@pytest.mark.parametrize("B, p_knee_bar, F_knee_N", [(4.0, 130.0, 1100.0), (6.0, 120.0, 650.0)])
def test_fig_6_1_knee_points_from_3_3_kN(B, p_knee_bar, F_knee_N):
    # F_max = 3289 N (0.7 bar on 0.92 of Ø255 mm). B = 4: 3289/3 = 1096 N, 4·1096/334.587 mm²
    # = 131.1 bar; B = 6: 3289/5 = 658 N, 117.96 bar (Fig 6.1: ≈ 1100 N/130 bar, ≈ 650 N/120 bar)
    # Fig 6.1 is the thesis's spreadsheet, which leaves the springs out (section 3.3.2): the
    # diaphragm return spring, the MC primary spring (Eq. 3.1) and the pedal return spring;
    # reproduce it under that assumption.
    spreadsheet = {"booster.boost_ratio": B, **SPRINGLESS}
    knee = static_characteristics(default().with_values(spreadsheet)).summary["knee_point"]
    assert knee["pushrod_force_N"] == pytest.approx(F_knee_N, rel=0.10)
    assert knee["pressure_bar"] == pytest.approx(p_knee_bar, rel=0.10)
    # the knee pressure is F_max·B/((B − 1)·A_mc), exactly
    assert knee["pressure_bar"] == pytest.approx(3288.94 * B / ((B - 1) * A_MC) / BAR, rel=1e-4)
    # Fig 6.1's x-axis is the pushrod force; the pedal force is that over L_p
    assert knee["pedal_force_N"] == pytest.approx(knee["pushrod_force_N"] / L_P, rel=1e-5)


def test_brake_gains_tables_3_2_3_3(normal):
    assert normal.summary["brake_gain_front_N_per_bar"] == pytest.approx(199.5, abs=0.1)
    assert normal.summary["brake_gain_rear_N_per_bar"] == pytest.approx(73.0, abs=0.1)
    # distribution: 73.0/272.5 = 0.2679 to the rear
    assert normal.summary["brake_force_distribution_rear"] == pytest.approx(0.2679, abs=1e-3)


def test_0_9_g_needs_55_bar_plus_thresholds(normal):
    # 0.9 · 16 780 N = 15 102 N; above both thresholds F = 199.49·(p − 0.75) + 72.997·(p − 1.5)
    # → p = (15 102 + 199.49·0.75 + 72.997·1.5) / 272.48 = (15 102 + 149.6 + 109.5)/272.48
    #     = 56.37 bar (55.4 bar of pressure that brakes + the thresholds)
    p = normal.summary["pressure_bar_at_0_9g"]
    assert p == pytest.approx(56.37, abs=0.02)
    assert 15102 / 272.48 == pytest.approx(55.4, abs=0.05)
    # and that pressure does give 0.9 g
    assert float(StaticModel(default()).deceleration(p * BAR)) == pytest.approx(0.9 * G, rel=1e-9)


@pytest.mark.parametrize("F_pedal, p_measured_bar", [(50.0, 20.0), (150.0, 70.0)])
def test_rig_pressures_with_booster(F_pedal, p_measured_bar):
    # thesis 4.5.4 / 6.2.3: 20 bar at 50 N and 70 bar at ≈ 150 N pedal force (0.7 bar vacuum).
    # model: p = B·L_p·F/A_mc = 6 · 2.60234 · F / 334.587e-6:
    #   50 N → 780.70 N / 334.587 mm² = 23.33 bar (+16.7 %);  150 N → 70.00 bar
    p = float(StaticModel(default()).pressure(F_pedal)) / BAR
    assert p == pytest.approx(p_measured_bar, rel=0.15)


def test_default_car_meets_the_design_goals(normal):
    s = normal.summary
    assert s["pedal_ratio"] == pytest.approx(2.6, abs=0.05)
    assert 50.0 <= s["pressure_bar_at_0_9g"] <= 60.0
    # pedal force for 0.9 g: within the R13-H service-brake window 65-500 N
    assert 65.0 <= s["pedal_force_N_at_0_9g"] <= 500.0
    assert 20.0 <= s["pedal_travel_mm_at_0_9g"] <= 90.0
    assert s["knee_point"]["pressure_bar"] >= 80.0


def test_pedal_force_at_0_9_g_by_hand(normal):
    # 56.374 bar · 334.587 mm² = 1886.2 N on the MC piston, plus the primary spring (Eq. 3.1)
    # at half the 16.666 mm MC stroke: 70 + 2400 · 8.333e-3 = 90.0 N → F_out = 1976.2 N;
    # below the knee the assist balances the return spring: F_in = 1976.2/6.4 = 308.78 N;
    # pedal 308.78/2.60234 = 118.66 N + pedal return spring 222 N/m · 51.58 mm = 11.45 N
    # = 130.11 N (125.26 N without the springs: F_in = (1886.2 + 200)/6.4)
    assert normal.summary["pedal_force_N_at_0_9g"] == pytest.approx(130.11, abs=0.02)


def test_boost_start_and_jump_in(normal):
    # threshold 70 N pushrod / 2.60234 = 26.90 N, plus the pedal return spring over the travel
    # to the lap point, 222 N/m · 2.60234 · (3.000 mm plunger + 0.035 mm deflection) = 1.75 N:
    # 28.65 N at the pedal (thesis: 25-30 N)
    assert normal.summary["boost_start_pedal_force_N"] == pytest.approx(28.65, abs=0.01)
    m = StaticModel(default())
    # the pressure rises once the pedal has also taken the dead stroke (travel 13.10 mm, the
    # return spring 1.16 N more): from 29.81 N
    F_0 = float(m.pedal_force_for(0.0))
    assert F_0 == pytest.approx(29.81, abs=0.01)
    assert float(m.pressure(F_0 - 0.01)) == 0.0
    # the jump-in: the rubber crosses the 0.5 mm gap at 566.77 N of output (flat plunger, FEA
    # law; its contact grows over the 10 % below it, from 510.09 N); less the primary spring at
    # half the 8.477 mm MC stroke there, 70 + 2400 · 4.239e-3 = 80.17 N: (566.77 − 80.17)/
    # 334.587 mm² = 14.54 bar at the end of the contact band
    assert m.F_jump == pytest.approx(566.77, abs=0.01)
    assert m.F_band == pytest.approx(56.68, abs=0.01)
    # the jump-in pressure is the feature's (brakecalc.features.jump_in_pressure): the pressure
    # 3 N past the threshold force (1 bar, 31.75 N), 13.18 bar, inside the band
    assert float(m.pedal_force_for(BAR)) == pytest.approx(31.75, abs=0.01)
    assert normal.summary["jump_in_pressure_bar"] == pytest.approx(13.18, abs=0.01)
    assert float(m.pressure(31.75 + 3.0)) / BAR == pytest.approx(13.18, abs=0.01)
    # the jump-in is an output force: with η = 0.8 the same 566.77 N gives less pressure
    # (10.15 bar), and so does a bigger bore (23.81 mm: 10.08 bar)
    eta = static_characteristics(default().with_values({"master_cylinder.efficiency": 0.8}))
    assert eta.summary["jump_in_pressure_bar"] == pytest.approx(10.15, abs=0.01)
    bigger = static_characteristics(default().with_values({"master_cylinder.bore": 23.81}))
    assert bigger.summary["jump_in_pressure_bar"] == pytest.approx(10.08, abs=0.01)
    # at 100 N with η = 0.8 (33.76 bar: MC stroke 12.24 mm, travel 39.97 mm)
    # F_in = (100 − 222 · 39.97e-3) · 2.60234 = 237.14 N, F_out = 6.4 · 237.14 = 1517.70 N,
    # p = (0.8 · 1517.70 − (70 + 2400 · 6.12e-3)) / 334.587 mm² = (1214.16 − 84.69)/334.587
    # = 33.76 bar
    m = StaticModel(default().with_values({"master_cylinder.efficiency": 0.8}))
    assert float(m.pressure(100.0)) / BAR == pytest.approx(33.76, abs=0.01)


def test_curve_columns_and_ranges():
    r = static_characteristics(default(), n_points=11, pedal_force_max=200.0)
    c = r.to_frame()
    for col in ("pedal_force_N", "pushrod_force_N", "pressure_bar", "deceleration_mps2",
                "pedal_travel_mm"):
        assert col in c.columns
    assert len(c) == 11
    assert c["pedal_force_N"].iloc[-1] == 200.0
    # the pushrod force is the pedal's less the pedal return spring at the travel (Eq. 3.13)
    assert_allclose(c["pushrod_force_N"],
                    (c["pedal_force_N"] - 222.0 * c["pedal_travel_mm"] * 1e-3) * L_P,
                    rtol=1e-5)  # L_P to 6 digits
    # at 89.07 bar (below the 103.2 bar knee): travel 68.44 mm, MC stroke 23.06 mm, so
    # F_in = (200 − 222 · 68.44e-3) · 2.60234 = 480.97 N, F_out = 6.4 · 480.97 = 3078.19 N,
    # p = (3078.19 − (70 + 2400 · 11.53e-3)) N / 334.587 mm² = 2980.52/334.587 = 89.08 bar
    # (93.58 bar without the springs: (6.4 · 200 · 2.60234 − 200)/334.587 mm²)
    assert c["pressure_bar"].iloc[-1] == pytest.approx(89.07, abs=0.01)


def test_unknown_mode_is_refused():
    with pytest.raises(ParameterError, match="booster_failed"):
        static_characteristics(default(), mode="brakes_on_fire")


# ------------------------------------------------------------------------------------------
# Degraded modes
# ------------------------------------------------------------------------------------------

def test_booster_failed_has_no_assist():
    r = static_characteristics(default(), mode="booster_failed")
    m = StaticModel(default(), "booster_failed")
    # p = (L_p·(F_app − F_ps) − F_ret − F_k1)/A_mc: the input still compresses the return
    # spring; at 500 N (28.32 bar): travel 54.43 mm, MC stroke 11.18 mm, so
    # F_in = (500 − 222 · 54.43e-3) · 2.60234 = 1269.73 N, F_ret = 200 + 3456 · 11.18e-3
    # = 238.63 N, F_k1 = 70 + 2400 · 5.589e-3 = 83.41 N:
    # (1269.73 − 238.63 − 83.41) N / 334.587 mm² = 947.69/334.587 = 28.32 bar
    # (32.91 bar without the springs: (500 · 2.60234 − 200)/334.587 mm²)
    assert float(m.pressure(500.0)) / BAR == pytest.approx(28.32, abs=0.01)
    c = r.curve
    on = c["pressure_bar"] > 0
    assert_allclose(m.pedal_force_for(c["pressure_bar"][on].to_numpy() * BAR),
                    c["pedal_force_N"][on], rtol=1e-9)
    assert r.summary["knee_point"]["pressure_bar"] is None
    assert r.summary["jump_in_pressure_bar"] == 0.0
    # 0.9 g still needs 56.37 bar, now (1886.2 N + F_k1 90.00 N + F_ret 257.60 N)/2.60234
    # + 222 N/m · 74.48 mm = 858.39 + 16.53 = 874.92 N (801.7 N before the springs)
    assert r.summary["pressure_bar_at_0_9g"] == pytest.approx(56.37, abs=0.02)
    assert r.summary["pedal_force_N_at_0_9g"] == pytest.approx(874.39, abs=0.2)


# Adhesion ceilings of the failed modes on μ = 1, h/L = 0.45/2.754 = 0.163399, W = 16 780 N:
#   diagonal, one front + one rear wheel: each wheel ≤ μ·W_axle,dyn/2 → z ≤ μ/2 = 0.5
#   rear axle only: z·W = μ·(W_r − z·W·h/L) → z = μW_r/(W(1 + μh/L)) = 7575/19 521.8 = 0.38803
#   front axle only: z = μW_f/(W(1 − μh/L)) = 9205/14 038.2 = 0.65571
@pytest.mark.parametrize("mode", ["primary_failed", "secondary_failed"])
def test_diagonal_split_one_circuit_halves_each_axle(mode):
    r = static_characteristics(default().with_values({"lines.split": "diagonal"}), mode=mode)
    # one front and one rear wheel left: 199.49/2 = 99.74, 72.997/2 = 36.50 N/bar
    assert r.summary["brake_gain_front_N_per_bar"] == pytest.approx(99.74, abs=0.01)
    assert r.summary["brake_gain_rear_N_per_bar"] == pytest.approx(36.50, abs=0.01)
    m = StaticModel(default(), mode)
    # 0.9 g demands (15 102 + 99.74·0.75 + 36.50·1.5)/136.24 = (15 102 + 74.8 + 54.7)/136.24
    # = 111.80 bar, but two wheels on μ = 1 give at most 0.5 g: not reachable
    assert float(m.pressure_for(0.9 * G)) / BAR == pytest.approx(111.80, abs=0.02)
    assert r.summary["pressure_bar_at_0_9g"] is None
    assert r.summary["max_deceleration_mps2"] == pytest.approx(0.5 * G, rel=1e-6)
    # 0.3 g is within reach: (5034 + 74.8 + 54.7)/136.24 = 37.90 bar
    p = float(m.pressure_for(0.3 * G))
    assert p / BAR == pytest.approx(37.90, abs=0.02)
    assert float(m.deceleration(p)) == pytest.approx(0.3 * G, rel=1e-9)
    # same bore, booster still works: the force that holds a pressure is the same but for the
    # springs, which the failed piston's free stroke (18 mm, 46.8 mm of pedal travel, 10.4 N
    # of pedal return spring) compresses further: less pressure at the same pedal force
    p_normal = float(StaticModel(default()).pressure(100.0))
    assert 0.85 * p_normal < float(m.pressure(100.0)) < p_normal


@pytest.mark.parametrize("mode, front, rear, p_09, z_max", [
    # rear only: 15 102 / 72.997 + 1.5 = 206.89 + 1.5 = 208.39 bar demanded
    ("primary_failed", 0.0, 73.0, 208.39, 0.38803),
    # front only: 15 102 / 199.49 + 0.75 = 75.70 + 0.75 = 76.45 bar demanded
    ("secondary_failed", 199.5, 0.0, 76.45, 0.65571),
])
def test_front_rear_split_one_axle_gone(mode, front, rear, p_09, z_max):
    params = default().with_values({"lines.split": "front_rear"})
    r = static_characteristics(params, mode=mode)
    assert r.summary["brake_gain_front_N_per_bar"] == pytest.approx(front, abs=0.1)
    assert r.summary["brake_gain_rear_N_per_bar"] == pytest.approx(rear, abs=0.1)
    c = r.curve
    gone, left = (("front", "rear") if front == 0.0 else ("rear", "front"))
    assert (c[f"brake_force_{gone}_N"] == 0).all() and (c[f"brake_force_{left}_N"] > 0).any()
    m = StaticModel(params, mode)
    assert float(m.pressure_for(0.9 * G)) / BAR == pytest.approx(p_09, abs=0.05)
    # one axle on μ = 1 cannot give 0.9 g: reported as not reachable, capped at the ceiling
    assert r.summary["pressure_bar_at_0_9g"] is None
    assert r.summary["max_deceleration_mps2"] / G == pytest.approx(z_max, abs=1e-4)


def test_adhesion_limited_forces_by_hand():
    # thesis car: W = 16 780 N, χ = h/L = 0.45/2.754 = 0.163399, W·χ = 2741.8 N per unit z
    # both axles locked on μ = 1: z = 1, transfer 2741.8 N
    # → front 9205 + 2741.8 = 11 946.8 N, rear 7575 − 2741.8 = 4833.2 N
    F_f, F_r = static.adhesion_limited_forces(30000.0, 5000.0, 9205, 7575, 0.45, 2.754, 1.0)
    assert float(F_f) == pytest.approx(11946.8, abs=0.2)
    assert float(F_r) == pytest.approx(4833.2, abs=0.2)
    # nothing locks at 0.9 g with the thesis distribution: the demand passes unchanged
    # (front 0.9·16 780·0.7321 = 11 056 N < μ·W_f,dyn(0.9) = 11 672.6 N)
    F_f, F_r = static.adhesion_limited_forces(11056.0, 4046.0, 9205, 7575, 0.45, 2.754, 1.0)
    assert (float(F_f), float(F_r)) == pytest.approx((11056.0, 4046.0), rel=1e-12)
    # front locked, rear below its limit: z = (μW_f + F_r)/(W(1 − μχ))
    # = (9205 + 1000)/(16 780 · 0.836601) = 10 205/14 038.2 = 0.726947
    # front μ(9205 + 0.726947·2741.8) = 11 198.2 N < 15 000 (locked), rear 1000 N passes
    F_f, F_r = static.adhesion_limited_forces(15000.0, 1000.0, 9205, 7575, 0.45, 2.754, 1.0)
    assert float(F_f + F_r) / W == pytest.approx(0.726947, abs=1e-6)
    assert float(F_f) == pytest.approx(11198.2, abs=0.2) and float(F_r) == 1000.0
    # rear locked, front below: z = (F_f + μW_r)/(W(1 + μχ)) = 15 575/19 521.8 = 0.797825
    # rear μ(7575 − 0.797825·2741.8) = 5387.5 N < 6000 (locked), front 8000 N passes
    F_f, F_r = static.adhesion_limited_forces(8000.0, 6000.0, 9205, 7575, 0.45, 2.754, 1.0)
    assert float(F_f + F_r) / W == pytest.approx(0.797825, abs=1e-6)
    assert float(F_f) == 8000.0 and float(F_r) == pytest.approx(5387.5, abs=0.2)


def test_adhesion_limit_of_a_tall_short_car_is_the_rear_lift_off():
    # A high case, CG height 1400 mm on a 1500 mm wheelbase (both inside the allowed
    # ranges): χ = 1400/1500 = 0.933333, W·χ = 15 661.3 N per unit z. The rear axle is
    # unloaded at z_lift = W_r/(Wχ) = 7575/15 661.3 = 0.483675; above it the car pitches over
    # the front axle (the front braking force acts below the CG), so no steady deceleration
    # is higher: with demands of 19 800 / 7190 N the front holds z_lift·W = 8116.1 N, rear 0.
    # The fixed-point iteration this replaces gave 15.21 m/s² = 1.55 g on μ = 1: it let the
    # front axle carry more than the car's weight.
    assert float(static.lift_off_braking_rate(9205, 7575, 1.4, 1.5)) == pytest.approx(
        0.483675, abs=1e-6)
    F_f, F_r = static.adhesion_limited_forces(19800.0, 7190.0, 9205, 7575, 1.4, 1.5, 1.0)
    assert float(F_f) == pytest.approx(8116.1, abs=0.1) and float(F_r) == 0.0
    # μχ ≥ 1 (h = L = 1.5 m, μ = 1.5): a locked front gains load faster than z rises (a
    # fixed-point iteration would not converge); here z_lift = 7575/16 780 = 0.451430
    F_f, F_r = static.adhesion_limited_forces(14000.0, 0.0, 9205, 7575, 1.5, 1.5, 1.5)
    assert float(F_f) / W == pytest.approx(0.451430, abs=1e-6) and float(F_r) == 0.0
    # loads stay between 0 and the weight: at z = 0.9 all of it is on the front
    assert [float(w) for w in dynamic_axle_loads(9205.0, 7575.0, 0.9, 1.4, 1.5)] == [W, 0.0]

    r = static_characteristics(default().with_values({"vehicle.cg_height": 1400.0,
                                                      "vehicle.wheelbase": 1500.0}))
    s = r.summary
    # 0.483675 · 9.80665 = 4.7432 m/s² at most, well below μg
    assert s["max_deceleration_mps2"] == pytest.approx(4.7432, abs=1e-4)
    assert r.curve["deceleration_mps2"].max() <= 0.483675 * G * (1 + 1e-6)
    assert s["pressure_bar_at_0_9g"] is None and s["pedal_force_N_at_0_9g"] is None
    assert s["pedal_travel_mm_at_0_9g"] is None


def test_0_9_g_with_the_front_locked_is_reached_at_a_higher_pressure():
    # μ = 0.92: the front needs 11 056/11 672.6 = 0.947 at 0.9 g and locks first, but the
    # rear can still add what is missing. Front locked: z·W = μ(W_f + zWχ) + F_r, so 0.9 g
    # needs F_r = 0.9·16 780·(1 − 0.92·0.163399) − 0.92·9205 = 12 831.8 − 8468.6 = 4363.2 N
    # (rear capacity 0.92·(7575 − 0.9·2741.8) = 4698.8 N: not locked) at
    # p = 4363.2/72.997 + 1.5 = 61.27 bar, above the 56.37 bar the brakes' demand gives.
    # 0.9 g is reachable: the curve goes on to 0.92 g.
    m = StaticModel(default().with_values({"vehicle.road_adhesion": 0.92}))
    assert float(m.pressure_for(0.9 * G)) / BAR == pytest.approx(56.37, abs=0.01)
    p = float(m.pressure_to_reach(0.9 * G))
    assert p / BAR == pytest.approx(61.27, abs=0.01)
    assert float(m.deceleration(p)) == pytest.approx(0.9 * G, rel=1e-9)
    assert float(m.deceleration(p - 0.01 * BAR)) < 0.9 * G
    s = static_characteristics(m.params).summary
    assert s["pressure_bar_at_0_9g"] == pytest.approx(61.27, abs=0.01)
    assert s["max_deceleration_mps2"] >= 0.9 * G


def test_deceleration_never_exceeds_road_adhesion():
    for mu in (0.3, 0.7, 1.0):
        r = static_characteristics(default().with_values({"vehicle.road_adhesion": mu}))
        assert r.curve["deceleration_mps2"].max() <= mu * G * (1 + 1e-9)
    # μ = 0.8 cannot give 0.9 g
    r = static_characteristics(default().with_values({"vehicle.road_adhesion": 0.8}))
    assert r.summary["pressure_bar_at_0_9g"] is None


vehicles = st.fixed_dictionaries({
    "vehicle.front_axle_load": st.floats(500.0, 40000.0),
    "vehicle.rear_axle_load": st.floats(500.0, 40000.0),
    "vehicle.wheelbase": st.floats(1500.0, 4500.0),
    "vehicle.cg_height": st.floats(150.0, 1500.0),
    "vehicle.road_adhesion": st.floats(0.05, 1.5),
    "front.threshold_pressure": st.floats(0.0, 5.0, allow_subnormal=False),
    "rear.threshold_pressure": st.floats(0.0, 5.0, allow_subnormal=False),
    "rear.piston_diameter": st.floats(20.0, 60.0),
    "lines.split": st.sampled_from(["diagonal", "front_rear"]),
})


@SETTINGS
@given(values=vehicles, mode=st.sampled_from(static.MODES),
       pressures=st.lists(st.floats(0.0, 300e5), min_size=1, max_size=30))
def test_deceleration_at_most_mu_g_for_any_parameters_in_range(values, mode, pressures):
    params = default().with_values(values)
    m = StaticModel(params, mode)
    v = params.vehicle
    p = np.sort(np.asarray(pressures))
    a = m.deceleration(p)
    z_lift = v.rear_axle_load / (v.front_axle_load + v.rear_axle_load) * v.wheelbase / v.cg_height
    assert np.all(a <= v.road_adhesion * G * (1 + 1e-12))
    assert np.all(a <= z_lift * G * (1 + 1e-12))
    assert np.all(a >= 0) and np.all(np.diff(a) >= -1e-9)  # never falls with pressure
    assert np.all(a <= sum(m.brake_forces(p)) * G / m.W * (1 + 1e-12))  # never above demand
    # the summary agrees with the curve: 0.9 g has a pressure exactly when it is reached
    r = static_characteristics(params, mode, n_points=41)
    s = r.summary
    assert s["max_deceleration_mps2"] <= v.road_adhesion * G * (1 + 1e-12)
    p_09 = s["pressure_bar_at_0_9g"]
    if s["max_deceleration_mps2"] >= 0.9 * G * (1 + 1e-9):
        assert p_09 is not None and p_09 <= r.curve["pressure_bar"].max() * (1 + 1e-9)
    if p_09 is not None:
        assert float(m.deceleration(p_09 * BAR)) == pytest.approx(0.9 * G, rel=1e-6)
        assert float(m.deceleration(p_09 * BAR * (1 - 1e-6) - 1.0)) < 0.9 * G
        assert s["pedal_force_N_at_0_9g"] is not None and s["pedal_travel_mm_at_0_9g"] > 0


def test_working_wheels_table():
    assert working_wheels("diagonal", "normal") == Wheels(2, 2)
    assert working_wheels("front_rear", "booster_failed") == Wheels(2, 2)
    assert working_wheels("diagonal", "primary_failed") == Wheels(1, 1)
    assert working_wheels("diagonal", "secondary_failed") == Wheels(1, 1)
    assert working_wheels("front_rear", "primary_failed") == Wheels(0, 2)
    assert working_wheels("front_rear", "secondary_failed") == Wheels(2, 0)


def test_failed_circuit_losses_are_those_of_the_working_circuit():
    si = StaticModel(default()).si
    full = volume_losses(si, 50e5, Wheels(2, 2))
    half = volume_losses(si, 50e5, Wheels(1, 1))
    # the wheel-end and line losses halve; the MC's own losses and dead stroke do not
    for name in ("pad_clearance", "hoses", "pipes", "calipers", "pads", "fluid", "entrained_air"):
        assert float(half[name]) == pytest.approx(float(full[name]) / 2, rel=1e-12), name
    for name in ("dead_stroke", "master_cylinder"):
        assert float(half[name]) == pytest.approx(float(full[name])), name


@pytest.mark.parametrize("mode", ["primary_failed", "secondary_failed"])
def test_failed_circuit_pedal_travel_is_not_shorter(mode):
    # With one circuit of a tandem MC failed, the failed chamber's piston strokes freely
    # (primary until it touches the secondary, secondary to the bore end: 18 mm each by
    # default) before the working chamber builds pressure, so the pedal goes further.
    p = 56e5
    failed, normal = StaticModel(default(), mode), StaticModel(default())
    # the free stroke adds L_p · 18 mm = 46.84 mm; the working circuit's losses are about half
    half_losses = L_P * sum(float(v) for k, v in normal.losses(p).items()
                            if k not in ("dead_stroke", "master_cylinder", "seal_deformation")) / 2
    assert float(failed.travel(p)) == pytest.approx(
        float(normal.travel(p)) + L_P * 18e-3 - half_losses / A_MC, rel=0.02)
    assert float(StaticModel(default(), mode).travel(p)) >= float(StaticModel(default()).travel(p))


# ------------------------------------------------------------------------------------------
# Volume budget
# ------------------------------------------------------------------------------------------

def test_volume_budget_rows_sum_to_total_and_travel(normal):
    b, s = normal.volume_budget, normal.summary
    assert list(b["loss"]) == list(LOSS_NAMES)
    assert b["volume_cm3"].sum() == pytest.approx(s["total_volume_cm3"], rel=1e-12)
    assert b["share_percent"].sum() == pytest.approx(100.0, rel=1e-12)
    # budget at the 0.9 g pressure, 56.3745 bar, where the travel is L_p·(ΣV/A_mc + strokes):
    #   volumes   ΣV/A_mc = 5576.1 mm³ / 334.587 mm² = 16.666 mm of MC stroke
    #   plunger   at lap, after the vacuum-valve clearance (the poppet on its seat): 3.000 mm
    #   pedal     F_in = (56.3745 bar · 334.587 mm² + F_k1)/6.4, the primary spring at half
    #             the MC stroke 70 + 2400 · 8.333e-3 = 90.00 N: (1886.2 + 90.0)/6.4
    #             = 308.78 N, / 2e6 N/m = 0.154 mm
    #   travel    2.60234 · (16.666 + 3.000 + 0.154) = 2.60234 · 19.820 mm = 51.58 mm
    # (43.37 mm before the two strokes were counted)
    assert s["volume_budget_pressure_bar"] == pytest.approx(s["pressure_bar_at_0_9g"])
    assert b["pedal_travel_mm"].sum() == pytest.approx(s["pedal_travel_mm_at_0_9g"], rel=1e-12)
    assert s["total_volume_cm3"] == pytest.approx(5.5761, abs=2e-4)
    assert s["pedal_travel_mm_at_0_9g"] == pytest.approx(51.58, abs=0.01)
    rows = b.set_index("loss")
    assert rows.loc["booster_plunger", "pedal_travel_mm"] == pytest.approx(L_P * 3.0, rel=1e-5)
    assert rows.loc["pedal_deflection", "pedal_travel_mm"] == pytest.approx(
        L_P * 0.15439, rel=1e-4)
    # the strokes take travel, not fluid: their volume and MC stroke are 0
    assert (rows.loc[list(static.STROKES), ["volume_cm3", "mc_stroke_mm"]] == 0).all().all()
    volumes = rows.drop(index=list(static.STROKES))
    assert_allclose(volumes["pedal_travel_mm"], volumes["mc_stroke_mm"] * L_P, rtol=1e-5)
    assert_allclose(volumes["mc_stroke_mm"], volumes["volume_cm3"] * 1e3 / 334.587, rtol=1e-5)
    # the share is of the pedal travel: 7.807 mm of 51.578 mm = 15.14 %
    assert rows.loc["booster_plunger", "share_percent"] == pytest.approx(15.14, abs=0.01)


def test_volume_budget_at_a_given_pressure():
    r = static_characteristics(default(), budget_pressure_bar=50.0)
    b = r.volume_budget.set_index("loss")
    assert r.summary["volume_budget_pressure_bar"] == pytest.approx(50.0)
    # hoses at 50 bar: 15 · 1.6 · 50 = 1200 mm³ = 1.2 cm³
    assert b.loc["hoses", "volume_cm3"] == pytest.approx(1.2)
    travel = float(StaticModel(default()).travel(50e5)) * 1e3
    assert b["pedal_travel_mm"].sum() == pytest.approx(travel, rel=1e-12)


@pytest.mark.parametrize("effect, rows", [
    ("pad_clearance", ["pad_clearance"]),
    ("dead_travel", ["dead_stroke"]),
    ("line_compliance", ["hoses", "pipes", "calipers", "pads"]),
    ("seal_deformation", ["seal_deformation"]),
    ("residual_air", ["entrained_air"]),
])
def test_removing_an_effect_removes_exactly_its_budget_rows(normal, effect, rows):
    reduced = static_characteristics(without(default(), effect))
    b = normal.volume_budget.set_index("loss")
    taken = b.loc[rows, "pedal_travel_mm"].sum()
    assert taken > 0
    # the budget pressure (0.9 g) does not depend on the losses, so the travels compare
    assert reduced.summary["pressure_bar_at_0_9g"] == pytest.approx(
        normal.summary["pressure_bar_at_0_9g"])
    # the travel falls by its rows, and by the small change of the pedal deflection: the
    # primary spring, which the pushrod holds, is compressed by half the MC stroke
    deflection = (b.loc["pedal_deflection", "pedal_travel_mm"]
                  - reduced.volume_budget.set_index("loss").loc["pedal_deflection",
                                                                "pedal_travel_mm"])
    assert 0 <= deflection < 1e-3 * taken
    assert normal.summary["pedal_travel_mm_at_0_9g"] - reduced.summary[
        "pedal_travel_mm_at_0_9g"] == pytest.approx(taken + deflection, rel=1e-9)
    rb = reduced.volume_budget.set_index("loss")
    assert (rb.loc[rows, "volume_cm3"] == 0).all()
    others = [k for k in LOSS_NAMES if k not in rows]
    assert_allclose(rb.loc[others, "volume_cm3"], b.loc[others, "volume_cm3"], rtol=1e-12)


@pytest.mark.parametrize("effect", ["seal_friction", "viscous_damping", "booster_hysteresis"])
def test_dynamic_only_effects_leave_the_static_curve_alone(normal, effect):
    reduced = static_characteristics(without(default(), effect))
    assert_allclose(reduced.curve["pressure_bar"], normal.curve["pressure_bar"])
    # below the pressure start the travel is the booster's valve chain, whose poppet-spring
    # preload is booster_hysteresis's parameter: compared where the pressure has started
    on = normal.curve["pressure_bar"] > 0
    assert_allclose(reduced.curve["pedal_travel_mm"][on], normal.curve["pedal_travel_mm"][on])


def test_without_booster_knee_the_assist_never_saturates():
    m = StaticModel(without(default(), "booster_knee"))
    # 1000 N at the pedal (463.35 bar, no knee): travel 261.34 mm, MC stroke 96.20 mm, so
    # F_in = (1000 − 222 · 261.34e-3) · 2.60234 = 2451.35 N, F_out = 6.4 · 2451.35
    # = 15 688.64 N, p = (15 688.64 − (70 + 2400 · 48.10e-3)) N / 334.587 mm² = 463.35 bar
    # (491.80 bar without the springs: (6.4 · 2602.34 − 200)/334.587 mm²)
    assert float(m.pressure(1000.0)) / BAR == pytest.approx(463.35, abs=0.01)
    assert m.knee()["pressure_bar"] is None


def test_without_jump_in_the_boost_starts_at_b_times_threshold():
    m = StaticModel(without(default(), "booster_jump_in"))
    # at 35 N (11.88 bar, not the 14.5 bar jump-in; travel 28.60 mm, MC stroke 7.95 mm):
    # F_in = (35 − 222 · 28.60e-3) · 2.60234 = 74.56 N, just above the 70 N threshold,
    # p = (6.4 · 74.56 − (70 + 2400 · 3.977e-3)) N / 334.587 mm² = (477.18 − 79.54)/334.587
    # = 11.88 bar
    assert float(m.pressure(35.0)) / BAR == pytest.approx(11.88, abs=0.01)
    assert m.jump_in_pressure() == 0.0


# ------------------------------------------------------------------------------------------
# Properties
# ------------------------------------------------------------------------------------------

@st.composite
def designs(draw):
    """In-range booster/MC designs; the poppet spring's preload at most the threshold force less
    the valve springs over the vacuum-valve clearance (2500 N/m · 3 mm = 7.5 N)."""
    threshold = draw(st.floats(7.5, 200.0))
    return {
        "booster.boost_ratio": draw(st.floats(1.5, 10.0)),
        "master_cylinder.bore": draw(st.floats(15.0, 30.0)),
        "master_cylinder.efficiency": draw(st.floats(0.7, 1.0)),
        "booster.threshold_force": threshold,
        "booster.vacuum_valve_spring_preload": draw(st.floats(0.0, 1.0)) * (threshold - 7.5),
        "booster.reaction_disc_gap": draw(st.floats(0.0, 1.2)),
        "booster.plunger_end": draw(st.sampled_from(["flat", "rounded"])),
        "booster.vacuum": draw(st.floats(0.3, 0.9)),
        "pedal.ratio": draw(st.floats(2.0, 5.0)),
    }


@SETTINGS
@given(values=designs(), u=st.floats(0.0, 1.0), v=st.floats(0.0, 1.0))
def test_pressure_linear_between_jump_in_and_knee(values, u, v):
    # the spreadsheet's chain (no springs): p linear in F between the jump-in and the knee
    m = StaticModel(default().with_values({**values, **SPRINGLESS}))
    # pedal force where B·F_in takes over; one part in 1e12 inside, since (F_th/L_p)·L_p can
    # round one ulp below F_th, where the booster has not started
    F_start = max(m.F_th, m.F_jump / m.B) / m.L_p * (1 + 1e-9)
    F_knee = m.F_max / (m.B - 1) / m.L_p
    if F_knee <= F_start * 1.001:
        return  # jump-in above the knee: no linear range to test
    F1, F2 = F_start + u * (F_knee - F_start), F_start + v * (F_knee - F_start)
    dp = float(m.pressure(F1)) - float(m.pressure(F2))
    expected = m.B * m.L_p * (F1 - F2) * m.eta / m.A_mc
    assert dp == pytest.approx(expected, rel=1e-9, abs=1e-3)


@SETTINGS
@given(values=designs(), forces=st.lists(st.floats(0.0, 3000.0), min_size=2, max_size=50),
       mode=st.sampled_from(static.MODES))
def test_pressure_monotonic_in_force(values, forces, mode):
    m = StaticModel(default().with_values(values), mode)
    F = np.sort(np.asarray(forces))
    p = m.pressure(F)
    assert np.all(np.diff(p) >= 0)
    assert np.all(p >= 0)


# loss coefficients that, increased, add compliance (bulk and pipe modulus: decreased)
MORE_COMPLIANCE = {
    "lines.hose_expansion": (15.0, 100.0),
    "lines.hose_length": (1.6, 10.0),
    "lines.pipe_length": (7.5, 30.0),
    "lines.pipe_modulus": (207.0, 50.0),
    "lines.pipe_wall": (0.7, 0.2),
    "front.caliper_compliance": (8.0, 100.0),
    "rear.caliper_compliance": (3.5, 100.0),
    "front.pad_compressibility": (1.8, 20.0),
    "rear.pad_compressibility": (1.8, 20.0),
    "front.running_clearance": (0.15, 3.0),
    "rear.running_clearance": (0.15, 3.0),
    "master_cylinder.compliance": (1.0, 100.0),
    "master_cylinder.dead_stroke": (2.0, 10.0),
    "master_cylinder.seal_volume_initial": (8.42, 100.0),
    "master_cylinder.seal_volume_rate": (0.0425, 10.0),
    "front.seal_volume_initial": (0.07, 100.0),
    "rear.seal_volume_rate": (0.0316, 10.0),
    "fluid.entrained_air": (0.1, 20.0),
    "fluid.volume": (60.0, 1000.0),
    "fluid.bulk_modulus": (1.6, 0.3),
}


@SETTINGS
@given(path=st.sampled_from(sorted(MORE_COMPLIANCE)), t=st.floats(0.0, 1.0),
       pressures=st.lists(st.floats(0.0, 250e5), min_size=1, max_size=20),
       mode=st.sampled_from(static.MODES))
def test_more_compliance_never_shortens_travel(path, t, pressures, mode):
    base, extreme = MORE_COMPLIANCE[path]
    softer = default().with_values({path: base + t * (extreme - base)})
    p = np.asarray(pressures)
    s0 = StaticModel(default(), mode).travel(p)
    s1 = StaticModel(softer, mode).travel(p)
    assert np.all(s1 >= s0 * (1 - 1e-12))


@SETTINGS
@given(pressures=st.lists(st.floats(0.0, 250e5), min_size=2, max_size=30))
def test_travel_monotonic_in_pressure(pressures):
    p = np.sort(np.asarray(pressures))
    s = StaticModel(default()).travel(p)
    assert np.all(np.diff(s) >= -1e-15)


@SETTINGS
@given(values=designs(), p_bar=st.floats(0.0, 200.0),
       mode=st.sampled_from(static.MODES), split=st.sampled_from(["diagonal", "front_rear"]))
def test_volume_budget_sums_to_total(values, p_bar, mode, split):
    params = default().with_values({**values, "lines.split": split})
    r = static_characteristics(params, mode=mode, n_points=5, budget_pressure_bar=p_bar)
    b, s = r.volume_budget, r.summary
    assert b["volume_cm3"].sum() == pytest.approx(s["total_volume_cm3"], rel=1e-12)
    m = StaticModel(params, mode)
    travel_mm = float(m.travel(p_bar * BAR)) * 1e3
    # pedal travel = L_p·(ΣV/A_mc + strokes); at 0 the travel at which the pressure starts,
    # the limit p → 0+ (1 Pa) (the free stroke of a failed circuit's piston is a row of the
    # budget too)
    p_eval = max(p_bar * BAR, 1.0)
    strokes = sum(float(x) for x in m.strokes(p_eval).values())
    V = sum(float(v) for v in m.losses(p_eval).values())
    expected = m.L_p * (V / m.A_mc + strokes) * 1e3
    assert travel_mm == pytest.approx(expected, rel=1e-12, abs=1e-12)
    if p_bar * BAR >= 1.0:
        assert V * 1e6 == pytest.approx(s["total_volume_cm3"], rel=1e-12)
        assert b["pedal_travel_mm"].sum() == pytest.approx(travel_mm, rel=1e-12)


@SETTINGS
@given(B=st.floats(1.0, 15.0), F_th=st.floats(0.0, 300.0), F_jump=st.floats(0.0, 3000.0),
       band_share=st.floats(0.0, 1.0),
       F_max=st.one_of(st.floats(0.0, 8000.0), st.just(np.inf)), F_in=st.floats(0.0, 5000.0))
def test_booster_input_force_inverts_output_above_jump_in(B, F_th, F_jump, band_share, F_max,
                                                          F_in):
    F_band = band_share * F_jump
    F_out = float(booster_output_force(F_in, B, F_th, F_jump, F_max, F_band=F_band))
    back = float(booster_input_force(F_out, B, F_th, F_jump, F_max, F_band=F_band))
    step = max(F_jump - F_band, B * F_th)  # the output reached at the threshold
    if F_in >= F_th and F_out > step * (1 + 1e-9) and F_out > B * F_th * (1 + 1e-9):
        # above the step the output is one-to-one (in a contact band too): the input comes back
        assert back == pytest.approx(F_in, rel=1e-9, abs=1e-6)
    # and in any case the force found reproduces the output (above the step)
    again = float(booster_output_force(back, B, F_th, F_jump, F_max, F_band=F_band))
    if F_out > step:
        assert again == pytest.approx(F_out, rel=1e-9, abs=1e-6)


@SETTINGS
@given(values=designs(), a=st.floats(0.5, 10.0))
def test_pedal_force_for_inverts_pressure(values, a):
    m = StaticModel(default().with_values(values))
    p = float(m.pressure_for(a))
    # the pressure the brakes demand for a (before the road's adhesion limit)
    assert sum(m.brake_forces(p)) * G / m.W == pytest.approx(a, rel=1e-9)
    F = float(m.pedal_force_for(p))
    # with the pedal return spring the pedal force rises with every pressure (the travel
    # does), so the inverse is exact everywhere, the jump-in included
    assert float(m.pressure(F)) == pytest.approx(p, rel=1e-9)
    # without springs pressures up to the jump-in's step (the jump-in less its contact band)
    # are all reached at the threshold force
    m = StaticModel(default().with_values({**values, **SPRINGLESS}))
    F = float(m.pedal_force_for(p))
    step = m.F_jump - m.F_band if m.F_jump > m.B * m.F_th else m.B * m.F_th  # at F_th
    p_jump = step * m.eta / m.A_mc
    if p > p_jump * (1 + 1e-9):
        assert float(m.pressure(F)) == pytest.approx(p, rel=1e-9)
    else:
        assert F == pytest.approx(m.F_th / m.L_p)


arrays = st.lists(st.floats(0.0, 1e3, allow_subnormal=False), min_size=1, max_size=12)


def _elementwise(f, *columns):
    """f called once per row of scalars, stacked like the vectorised call's output."""
    rows = np.array([np.asarray(f(*row), dtype=float) for row in zip(*columns)])
    return rows.T  # a tuple-valued f gives shape (n_outputs, n), like np.asarray(f(arrays))


@SETTINGS
@given(x=arrays, data=st.data())
def test_vectorised_equals_elementwise(x, data):
    n = len(x)
    # no subnormal floats: 1e3 / 5e-324 overflows, which says nothing about vectorisation
    def col(lo, hi):
        values = st.floats(lo, hi, allow_subnormal=False)
        return np.array(data.draw(st.lists(values, min_size=n, max_size=n)))

    F = np.asarray(x)
    B, th, jump, fmax = col(1.0, 10.0), col(0.0, 200.0), col(0.0, 2000.0), col(0.0, 5000.0)
    d, p, p_th = col(0.015, 0.06), col(0.0, 200e5), col(0.0, 2e5)
    # zero, or at least 1 Pa / 1 N: p/1e-300 overflows, which is not about vectorisation
    p_th = np.where(p_th < 1.0, 0.0, p_th)
    W_axle = col(0.0, 1e4)
    W_axle = np.where(W_axle < 1.0, 0.0, W_axle)
    mu, r, C = col(0.1, 0.6), col(0.08, 0.2), col(0.0, 3e-11)
    cases = [
        (pedal_ratio, (col(0.2, 0.4), col(0.08, 0.15))),
        (pushrod_force, (F, col(1.5, 6.0))),
        (booster_assist_force, (F, B)),
        (max_assist_force, (col(0.0, 1e5), col(0.1, 0.4), col(0.5, 1.0))),
        (booster_output_force, (F, B, th, jump, fmax, col(0.0, 300.0), jump * 0.3)),
        (booster_input_force, (F * 10, B, th, jump, fmax, col(0.0, 300.0), jump * 0.3)),
        (static.lap_input_force, (F * 10, B, th, jump, jump * 0.3)),
        (line_pressure, (F, d, col(0.5, 1.0))),
        (piston_area, (d,)),
        (brake_torque, (p, p_th, d, col(1, 4), mu, r)),
        (axle_brake_force, (F, col(0.2, 0.4))),
        (static.adhesion_limited_forces, (F * 20, F * 10, col(2e3, 2e4), col(2e3, 2e4),
                                          col(0.3, 0.8), col(2.0, 3.5), col(0.1, 1.5))),
        (deceleration, (F, col(5e3, 3e4))),
        (adhesion_utilisation, (F, W_axle)),
        (pipe_loss_coefficient, (col(2e-3, 6e-3), col(0.3e-3, 1e-3), col(50e9, 300e9))),
        (proportional_loss, (C, p, col(0.0, 10.0))),
        (pad_compression_loss, (d, col(1, 4), C, p)),
        (fluid_compression_loss, (col(1e-6, 1e-3), col(0.3e9, 3e9), p)),
        (air_compression_loss, (col(0.0, 1e-5), p, col(0.5e5, 1.1e5))),
        (seal_deformation_loss, (col(0.0, 1e-8), C, p, col(0, 4))),
        (clearance_loss, (d, col(1, 4), col(0.0, 3e-4), p, p_th)),
        (pedal_travel, (col(0.0, 1e-5), d, col(0.0, 5e-3), col(1.5, 6.0))),
        (static.plunger_spring_force, (F * 5, th, B, jump, fmax, col(0.0, 500.0), jump * 0.3)),
        (static.plunger_stroke, (F, th, col(0.0, 50.0), col(1e3, 5e4), col(0.0, 5e4),
                                 col(1e-4, 1e-2), col(0.0, 1e-2))),
        (static.pedal_deflection, (F, col(1e4, 1e8))),
        (knee_point, (fmax, B + 0.1, d)),
        (dynamic_axle_loads, (F, F, col(0.0, 1.2), col(0.3, 0.8), col(2.0, 3.5))),
    ]
    for f, args in cases:
        vectorised = np.asarray(f(*args), dtype=float)
        assert vectorised.shape[-1] == n, f.__name__
        assert_allclose(vectorised, _elementwise(f, *args), rtol=1e-12, err_msg=f.__name__)


@SETTINGS
@given(forces=st.lists(st.floats(0.0, 1500.0), min_size=1, max_size=20),
       mode=st.sampled_from(static.MODES))
def test_model_vectorised_equals_scalar(forces, mode):
    m = StaticModel(default(), mode)
    F = np.asarray(forces)
    p = m.pressure(F)
    assert_allclose(p, [float(m.pressure(f)) for f in forces], rtol=1e-12)
    assert_allclose(m.travel(p), [float(m.travel(x)) for x in p], rtol=1e-12)
    assert_allclose(m.deceleration(p), [float(m.deceleration(x)) for x in p], rtol=1e-12)


# ------------------------------------------------------------------------------------------
# Below the pressure start, and the pushrod force on the curve
# ------------------------------------------------------------------------------------------

def test_pushrod_force_subtracts_the_pedal_return_spring(normal):
    # at 157.5 N: the pressure calculation's F_in, (F_app − F_ps(S_p))·L_p, not 157.5 · 2.602
    m = StaticModel(default())
    op = m.operating_point(157.5)
    S = float(op.travel)
    assert float(op.pushrod_force) == pytest.approx((157.5 - 222.0 * S) * L_P, rel=1e-5)
    assert float(op.pushrod_force) == pytest.approx(float(m.pushrod_force_for(op.pressure)),
                                                    rel=1e-9)
    assert float(op.pushrod_force) < 157.5 * L_P - 20.0  # 409.9 N without the spring
    c = normal.curve
    # where the pressure rises with the pushrod force (on the jump-in's plateau, F_in from the
    # 70 N threshold to F_jump/B = 78.4 N, one pressure has many pushrod forces)
    on = c["pushrod_force_N"] > m.F_jump / m.B
    assert on.sum() > 150
    assert_allclose(c["pushrod_force_N"][on],
                    m.pushrod_force_for(c["pressure_bar"][on].to_numpy() * BAR), rtol=1e-6)


def test_travel_below_the_boost_threshold_is_what_the_springs_allow():
    m = StaticModel(default())
    # the valve chain (plunger_stroke): the plunger moves once the pushrod force passes the
    # springs' net preload G_0 = 70 − 40 − (1500 + 1000)·3e-3 = 22.5 N, at 2500 N/m, to its
    # lap point (3 mm) at 30 N; the pushrod (2e6 N/m) deflects; F_in = (F − 222 S)·L_p.
    # 10 N at the pedal: S = L_p (10 L_p c − G_0/2500)/(1 + 222 L_p² c), c = 1/2500 + 1/2e6,
    # = 2.310 mm (F_in = 24.69 N, inside 22.5 … 30 N)
    c = 1 / 2500 + 1 / 2e6
    S_hand = L_P * (10.0 * L_P * c - 22.5 / 2500) / (1 + 222.0 * L_P * L_P * c)
    op = m.operating_point(10.0)
    assert float(op.pressure) == 0.0
    assert float(op.travel) == pytest.approx(S_hand, rel=1e-5)
    assert float(op.travel) == pytest.approx(2.310e-3, abs=0.001e-3)
    # 20 N: F_in = 40.9 N, past the lap point, in the dead band up to the 70 N threshold:
    # S = L_p (3e-3 + 20 L_p/2e6)/(1 + 222 L_p²/2e6) = 7.869 mm
    S_band = L_P * (3e-3 + 20.0 * L_P / 2e6) / (1 + 222.0 * L_P * L_P / 2e6)
    assert float(m.operating_point(20.0).travel) == pytest.approx(S_band, rel=1e-5)
    # a 5 N preload holds the pedal up to 5 N
    held = StaticModel(default().with_values({"pedal.return_spring_preload": 5.0}))
    assert float(held.operating_point(4.9).travel) == 0.0
    assert float(held.operating_point(5.5).travel) > 0.0
    # travel rises with force and meets the pressure start without a jump
    F = np.linspace(0.0, 40.0, 4001)
    S = m.operating_point(F).travel * 1e3
    assert np.all(np.diff(S) >= -1e-9)
    assert np.max(np.diff(S)) < 1.0  # mm per 0.01 N step: no 0 ↔ 16 mm jump
    F_0 = float(m.pedal_force_for(0.0))
    assert float(m.operating_point(F_0 - 1e-6).travel) == pytest.approx(
        float(m.travel(0.0)), abs=1e-6)


@pytest.mark.parametrize("mode", ["normal", "booster_failed", "primary_failed",
                                  "secondary_failed"])
def test_travel_drive_inverts_the_force_drive_in_every_mode(mode):
    m = StaticModel(default(), mode)
    F = np.linspace(0.0, 400.0, 801)
    op = m.operating_point(F)
    p, F_back = m.pressure_at_travel(op.travel)
    moved = op.travel > 0
    # where the travel rises with the force, the force is recovered; on the jump-in's plateau
    # only the pushrod's deflection moves (L_p²/k_pr = 0.0034 mm/N), and one travel has a
    # range of forces
    rising = np.diff(op.travel) > 1e-5
    steep = np.r_[False, rising] & np.r_[rising, False] & moved
    assert_allclose(F_back[steep], F[steep], rtol=1e-3, atol=0.05)
    assert np.all(np.diff(F_back) >= -1e-9)


def test_curve_travel_starts_before_the_pressure(normal):
    c = normal.curve
    below = (c["pressure_bar"] == 0) & (c["pedal_force_N"] > 5.0)
    assert below.any() and (c.loc[below, "pedal_travel_mm"] > 0).all()
