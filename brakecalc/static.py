"""Closed-form (Limpert-style) static brake-system equations and the static characteristic.

Pure functions in SI (floats or numpy arrays, vectorised), one per published equation, then
:func:`static_characteristics`, the orchestrator that evaluates them for one parameter set
and returns a :class:`StaticResult`.

The model follows the spreadsheet model of [1]_ section 3.3 (after Limpert [2]_), with the
corrections of ``shared/reference/coefficients.md``: loss coefficients of plausible size,
two pad faces per disc, a booster with threshold, jump-in and a knee at the maximum assist the
depression can give, the master-cylinder dead stroke, the pad running clearance, seal
deformation (thesis Table C1) and entrained air; and, besides the volumes, the strokes at the
pushrod that the dynamic model has in its quasi-static limit: the booster's input rod moving
relative to its output rod (the plunger) and the deflection of pedal and pushrod.

References
----------
.. [1] H. P. Ho, "The influence of braking system component design parameters on pedal force
   and displacement characteristics", PhD thesis, University of Bradford, 2009.
.. [2] R. Limpert, *Brake Design and Safety*, 2nd ed., SAE, 1999.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Literal

import numpy as np
import pandas as pd

from brakecalc.effects import resolve
from brakecalc.jsonable import clean, records
from brakecalc.params import BrakeSystem
from brakecalc.reaction_disc import band_of_jump_in, jump_in_of

G = 9.80665  # standard gravity [m/s²]
BAR = 1e5  # [Pa]

Mode = Literal["normal", "booster_failed", "primary_failed", "secondary_failed"]
MODES: tuple[str, ...] = ("normal", "booster_failed", "primary_failed", "secondary_failed")


# --------------------------------------------------------------------------------------------
# Pedal and booster (Eqs. 3.13-3.19)
# --------------------------------------------------------------------------------------------

def pedal_ratio(d_app, d_in):
    r"""Pedal lever ratio, Eq. 3.14 of [1]_.

    .. math:: L_p = d_{app} / d_{in}

    Parameters
    ----------
    d_app : float or array
        Lever length from the pivot to the pedal pad [m]
    d_in : float or array
        Lever length from the pivot to the pushrod [m]

    Returns
    -------
    float or array
        Pedal ratio [-]

    Examples
    --------
    >>> round(pedal_ratio(0.3115, 0.1197), 3)  # the thesis pedal
    2.602
    """
    return np.divide(d_app, d_in)


def pushrod_force(F_app, L_p):
    r"""Pushrod (booster input) force from the pedal force, Eq. 3.13 of [1]_.

    .. math:: F_{in} = L_p F_{app}

    Parameters
    ----------
    F_app : float or array
        Force applied to the pedal pad [N]
    L_p : float or array
        Pedal ratio [-]

    Returns
    -------
    float or array
        Pushrod force [N]

    Examples
    --------
    >>> pushrod_force(100.0, 2.6)
    260.0
    """
    return np.multiply(F_app, L_p)


def booster_assist_force(F_in, B):
    r"""Booster (assist) force below the knee, Eq. 3.16 of [1]_.

    .. math:: F_{boost} = F_{in} B - F_{in}

    Parameters
    ----------
    F_in : float or array
        Booster input (pushrod) force [N]
    B : float or array
        Boost ratio, Eq. 3.15 [-]

    Returns
    -------
    float or array
        Assist force [N]

    Examples
    --------
    >>> booster_assist_force(100.0, 6.0)
    500.0
    """
    return np.multiply(F_in, np.subtract(B, 1.0))


def max_assist_force(p_vac, D_diaphragm, area_factor=1.0):
    r"""Largest assist force the depression can give: the booster knee, after Eq. 3.17 of [1]_.

    .. math:: F_{max} = p_{vac} \, k_A \, \pi D^2 / 4

    Parameters
    ----------
    p_vac : float or array
        Depression below atmospheric pressure in the vacuum chamber [Pa]
    D_diaphragm : float or array
        Diaphragm diameter [m]
    area_factor : float or array
        Effective pressure area over the full disc area of the diaphragm [-]

    Returns
    -------
    float or array
        Maximum assist force [N]

    Examples
    --------
    >>> round(float(max_assist_force(0.7e5, 0.255, 0.92)))  # ≈ 3.3 kN (coefficients.md §2)
    3289
    """
    return np.multiply(p_vac, np.pi / 4 * np.square(D_diaphragm) * area_factor)


def lap_input_force(F_out, B, F_threshold=0.0, F_jump=0.0, F_band=0.0):
    r"""Input force at which the booster's control valve laps, for an output force.

    .. math::
        F_{lap} = \begin{cases} F_{th} & F_{out} \le F_{jump} - b \\
            F_{th} + \left(\max(F_{th}, F_{jump}/B) - F_{th}\right)
                \dfrac{F_{out} - F_{jump} + b}{b} & F_{jump} - b < F_{out} < F_{jump} \\
            \max(F_{th},\, F_{out}/B) & F_{out} \ge F_{jump} \end{cases}

    The valve springs hold the plunger with the threshold force; the reaction disc returns
    :math:`F_{out}/B` to it once its rubber has bulged across the air gap, at the jump-in force
    (:func:`brakecalc.reaction_disc.jump_in_band`; [1]_ section 3.2.3, Fig 3.10). Over the band
    ``b`` below it the rubber comes into contact gradually: a rounded plunger end ([1]_ section
    6.8.1), or a narrow band for a flat one. The dynamic model's law
    (``brakecalc.dynamic._kernels.lap_input_force``).

    Parameters
    ----------
    F_out : float or array
        Booster output force [N]
    B : float or array
        Boost ratio [-]
    F_threshold : float or array
        Input force at which the boost starts [N]
    F_jump : float or array
        Output force at which the rubber bears on all of the plunger (end of the jump-in) [N]
    F_band : float or array
        Output-force band over which the rubber's contact grows, ≤ ``F_jump`` [N]

    Returns
    -------
    float or array
        Input force at lap [N]

    Examples
    --------
    >>> lap_input_force([300.0, 475.0, 1200.0], 6.0, 70.0, 500.0, 50.0).round(4).tolist()
    [70.0, 76.6667, 200.0]
    """
    F_out = np.asarray(F_out, dtype=float)
    on_disc = np.maximum(F_threshold, np.divide(F_out, B))
    at_jump = np.maximum(F_threshold, np.divide(F_jump, B))
    lo = np.subtract(F_jump, F_band)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        share = np.clip(np.where(np.greater(F_band, 0.0), (F_out - lo) / F_band, 0.0), 0.0, 1.0)
    in_band = F_threshold + (at_jump - F_threshold) * share
    return np.where(F_out > F_jump, on_disc, np.where(F_out > lo, in_band, F_threshold))


def booster_output_force(F_in, B, F_threshold=0.0, F_jump=0.0, F_max=np.inf, F_return=0.0,
                         F_band=0.0):
    r"""Booster output (master-cylinder pushrod) force, with threshold, jump-in, knee and return spring.

    .. math::
        F_{out} = \begin{cases}
            0 & F_{in} < F_{th} \\
            \max\left(0,\ \min\left(\max(F_{jump},\, B F_{in}),\;
                    F_{in} + F_{max} - F_{ret}\right)\right) & F_{in} \ge F_{th}
        \end{cases}

    Below the threshold the valve springs take the input and nothing reaches the master
    cylinder; at the threshold the output jumps to ``F_jump`` (the jump-in: the output at which
    the reaction disc's rubber meets the plunger, :func:`brakecalc.reaction_disc.jump_in_band`),
    then follows the boost ratio (Eq. 3.15): the control valve laps when the reaction disc
    returns :math:`F_{out}/B` to the plunger, so the assist pressure rises until it has
    balanced the diaphragm return spring ``F_ret`` as well, and the spring does not show in the
    output. With a contact band ``F_band`` (a rounded plunger) the output jumps only to
    ``F_jump - F_band`` and rises to ``F_jump`` as the input grows to ``F_jump / B``
    (:func:`lap_input_force` inverted). Once the assist is saturated (the knee, ``F_max``) the
    output rises only by the input force and the return spring is felt; with the booster
    failed (B = 1, ``F_max`` = 0) the input must compress it. This is the dynamic model's
    booster in its quasi-static limit (``brakecalc.dynamic._kernels.lapped_output_force`` and
    the saturated branch ``F_in + Δp_max A_d − F_ret(x)``). The offset of the rig's line
    (20 bar at 50 N and 70 bar at 150 N pedal force, slope B, not through zero, [1]_ section
    4.5.4) comes from the master-cylinder and pedal return springs (:func:`spring_force`,
    :meth:`StaticModel.pedal_force_for`).

    Parameters
    ----------
    F_in : float or array
        Booster input (pushrod) force [N]
    B : float or array
        Boost ratio below the knee [-]
    F_threshold : float or array
        Input force at which the boost starts [N]
    F_jump : float or array
        Output force at the end of the jump-in [N]
    F_max : float or array
        Maximum assist force, :func:`max_assist_force` [N]
    F_return : float or array
        Diaphragm return-spring preload [N]
    F_band : float or array
        Output-force band over which the jump-in is gradual, :func:`lap_input_force` [N]

    Returns
    -------
    float or array
        Booster output force [N]

    Examples
    --------
    >>> booster_output_force([50.0, 100.0, 1000.0], 6.0, 70.0, 500.0, 3300.0).tolist()
    [0.0, 600.0, 4300.0]
    >>> booster_output_force([100.0, 1000.0], 6.0, 70.0, 500.0, 3300.0, 200.0).tolist()
    [600.0, 4100.0]
    >>> booster_output_force([70.0, 76.6667], 6.0, 70.0, 500.0, F_band=50.0).round(1).tolist()
    [450.0, 475.0]
    """
    F_in = np.asarray(F_in, dtype=float)
    at_jump = np.maximum(F_threshold, np.divide(F_jump, B))
    lo = np.subtract(F_jump, F_band)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        share = np.clip((F_in - F_threshold) / (at_jump - F_threshold), 0.0, 1.0)
    # below at_jump the input is in [F_th, F_jump/B): the jump-in and its band
    lapped = np.where(F_in >= at_jump, np.multiply(B, F_in), lo + np.multiply(F_band, share))
    boosted = np.minimum(lapped, F_in + F_max - F_return)
    return np.where(F_in < F_threshold, 0.0, np.maximum(boosted, 0.0))


def booster_input_force(F_out, B, F_threshold=0.0, F_jump=0.0, F_max=np.inf, F_return=0.0,
                        F_band=0.0):
    """Input force that gives an output force: the inverse of :func:`booster_output_force`.

    Output forces up to the jump-in (less its band) are all reached at the threshold force.

    Parameters
    ----------
    F_out : float or array
        Booster output force [N]
    B : float or array
        Boost ratio below the knee [-]
    F_threshold : float or array
        Input force at which the boost starts [N]
    F_jump : float or array
        Output force at the end of the jump-in [N]
    F_max : float or array
        Maximum assist force [N]
    F_return : float or array
        Diaphragm return-spring preload [N]
    F_band : float or array
        Output-force band over which the jump-in is gradual [N]

    Returns
    -------
    float or array
        Booster input (pushrod) force [N]

    Examples
    --------
    >>> booster_input_force([300.0, 600.0, 4300.0], 6.0, 70.0, 500.0, 3300.0).tolist()
    [70.0, 100.0, 1000.0]
    >>> booster_input_force([500.0, 4100.0], 6.0, 70.0, 400.0, 3300.0, 200.0).tolist()
    [83.33333333333333, 1000.0]
    """
    F_out = np.asarray(F_out, dtype=float)
    below_knee = lap_input_force(F_out, B, F_threshold, F_jump, F_band)
    above_knee = F_out + F_return - F_max
    F_in = np.maximum(below_knee, above_knee)
    return np.where(F_out <= 0.0, 0.0, F_in)


def knee_point(F_max, B, A_mc, eta=1.0, F_return=0.0, F_spring=0.0):
    r"""Input force and line pressure at the booster knee point.

    .. math:: F_{in,knee} = \frac{F_{max} - F_{ret}}{B - 1}, \qquad
              p_{knee} = \frac{\eta B F_{in,knee} - F_k}{A_{mc}}

    The knee is where the lapped output :math:`B F_{in}` meets the saturated one
    :math:`F_{in} + F_{max} - F_{ret}` (:func:`booster_output_force`); the pressure follows
    from :func:`line_pressure` with the master-cylinder spring force :math:`F_k` there.

    Parameters
    ----------
    F_max : float or array
        Maximum assist force [N]
    B : float or array
        Boost ratio [-]; at B = 1 there is no knee (infinite)
    A_mc : float or array
        Master cylinder piston area [m²]
    eta : float or array
        Mechanical efficiency [-]
    F_return : float or array
        Diaphragm return-spring force at the knee [N]
    F_spring : float or array
        Master-cylinder spring force at the knee, :func:`spring_force` [N]

    Returns
    -------
    tuple of (float or array, float or array)
        Input force at the knee [N], line pressure at the knee [Pa]

    Examples
    --------
    >>> F, p = knee_point(3300.0, 6.0, math.pi / 4 * 0.02064**2)
    >>> round(float(F)), round(float(p) / 1e5, 1)  # ≈ 650 N, ≈ 120 bar (Fig 6.1, ratio 6)
    (660, 118.4)
    """
    with np.errstate(divide="ignore"):
        F_knee = np.divide(np.subtract(F_max, F_return), np.subtract(B, 1.0))
    return F_knee, line_pressure(np.multiply(B, F_knee), A_mc, eta, F_spring)


def line_pressure(F_out, A_mc, eta=1.0, F_spring=0.0):
    r"""Master-cylinder line pressure, Eqs. 3.18 (with booster) and 3.19 (without) of [1]_,
    with the master-cylinder spring of Eq. 3.1.

    .. math:: p_{line} = \frac{\eta \, F_{out} - F_k}{A_{mc}}

    The force balance of the piston the pushrod drives: the pushrod force, less the losses
    of the mechanical efficiency, holds the chamber pressure and the piston's return spring
    :math:`F_k` (:func:`spring_force`). The thesis's spreadsheet leaves the spring out
    (:math:`F_k = 0`, Eqs. 3.18/3.19 as printed); its dynamic model has it (Eq. 3.1).

    Parameters
    ----------
    F_out : float or array
        Force on the master-cylinder piston: booster output, or pushrod force without a
        booster [N]
    A_mc : float or array
        Master cylinder piston area [m²]
    eta : float or array
        Mechanical efficiency [-]
    F_spring : float or array
        Force of the master-cylinder spring on that piston, :func:`spring_force` [N]

    Returns
    -------
    float or array
        Line pressure (gauge) [Pa]; negative where the force does not overcome the spring

    Examples
    --------
    >>> round(float(line_pressure(1000.0, math.pi / 4 * 0.02064**2)) / 1e5, 2)
    29.89
    >>> round(float(line_pressure(1000.0, math.pi / 4 * 0.02064**2, 1.0, 70.0)) / 1e5, 2)
    27.8
    """
    return (np.multiply(eta, F_out) - F_spring) / A_mc


def spring_force(F_0, k, x):
    r"""Force of a preloaded linear spring, Eq. 3.1 of [1]_ (the master-cylinder springs).

    .. math:: F_k = F_0 + k \max(x, 0)

    The same law serves the pedal and diaphragm return springs.

    Parameters
    ----------
    F_0 : float or array
        Installed preload [N]
    k : float or array
        Spring rate [N/m]
    x : float or array
        Compression from the installed length [m]

    Returns
    -------
    float or array
        Spring force [N]

    Examples
    --------
    >>> round(float(spring_force(70.0, 2400.0, 8.7e-3)), 2)  # primary spring, 8.7 mm
    90.88
    """
    return np.add(F_0, np.multiply(k, np.maximum(x, 0.0)))


def piston_area(d):
    """Area of a circular piston.

    Parameters
    ----------
    d : float or array
        Diameter [m]

    Returns
    -------
    float or array
        Area [m²]

    Examples
    --------
    >>> round(piston_area(0.057) * 1e6, 1)
    2551.8
    """
    return np.pi / 4 * np.square(d)


# --------------------------------------------------------------------------------------------
# Brakes and vehicle
# --------------------------------------------------------------------------------------------

def brake_torque(p, p_threshold, A_piston, n_pistons, mu, r_eff):
    r"""Brake torque of one disc brake, both pad faces working.

    .. math:: T = 2 \mu \, n \, A_{wc} \max(p - p_{th}, 0) \, r_{eff}

    The clamp force of ``n`` pistons of area ``A_wc`` acts on two friction faces
    (coefficients.md section 2: the thesis's "0.9 g at 32 mm" left the factor 2 out).

    Parameters
    ----------
    p : float or array
        Line pressure at the caliper [Pa]
    p_threshold : float or array
        Pressure needed before the pads produce torque [Pa]
    A_piston : float or array
        Area of one caliper piston [m²]
    n_pistons : float or array
        Pistons per caliper (pushing side) [-]
    mu : float or array
        Pad friction coefficient [-]
    r_eff : float or array
        Effective friction radius [m]

    Returns
    -------
    float or array
        Brake torque [N·m]

    Examples
    --------
    >>> round(float(brake_torque(11e5, 1e5, piston_area(0.057), 1, 0.4, 0.15)), 1)
    306.2
    """
    return 2.0 * np.multiply(mu, n_pistons) * A_piston * np.maximum(
        np.subtract(p, p_threshold), 0.0) * r_eff


def axle_brake_force(T_wheel, R_tyre, n_wheels=2):
    """Braking force at the road of one axle.

    Parameters
    ----------
    T_wheel : float or array
        Brake torque of one wheel [N·m]
    R_tyre : float or array
        Effective tyre radius [m]
    n_wheels : float or array
        Braked wheels on the axle [-]

    Returns
    -------
    float or array
        Axle braking force [N]

    Examples
    --------
    >>> round(float(axle_brake_force(30.62, 0.307)), 1)  # thesis front axle: 199.5 N per bar
    199.5
    """
    return np.multiply(n_wheels, T_wheel) / R_tyre


def deceleration(F_brake, W_total):
    r"""Vehicle deceleration from the total braking force (no rolling or air resistance).

    .. math:: a = F_{brake} \, g / W

    Parameters
    ----------
    F_brake : float or array
        Total braking force [N]
    W_total : float or array
        Vehicle weight (sum of the static axle loads) [N]

    Returns
    -------
    float or array
        Deceleration [m/s²]

    Examples
    --------
    >>> round(float(deceleration(16780 * 0.9, 16780)) / G, 3)
    0.9
    """
    return np.multiply(F_brake, G) / W_total


def lift_off_braking_rate(W_front, W_rear, h_cg, wheelbase):
    r"""Braking rate at which the load transfer takes the whole rear axle load (pitch-over).

    .. math:: z_{lift} = \frac{W_r}{W} \frac{L}{h}

    Above it the rear wheels leave the road and the braking force on the front wheels, acting
    below the centre of gravity, turns the car over the front axle: there is no steady state,
    so a quasi-static model cannot give a higher deceleration.

    Parameters
    ----------
    W_front, W_rear : float or array
        Static axle loads [N]
    h_cg : float or array
        Centre-of-gravity height [m]
    wheelbase : float or array
        Wheelbase [m]

    Returns
    -------
    float or array
        Braking rate at rear-wheel lift-off [-]

    Examples
    --------
    >>> round(float(lift_off_braking_rate(9205, 7575, 0.45, 2.754)), 3)  # the thesis car
    2.763
    >>> round(float(lift_off_braking_rate(9205, 7575, 1.4, 1.5)), 4)  # a very tall short car
    0.4837
    """
    return np.divide(W_rear, np.add(W_front, W_rear)) * np.divide(wheelbase, h_cg)


def dynamic_axle_loads(W_front, W_rear, z, h_cg, wheelbase):
    r"""Axle loads while braking at braking rate ``z`` (load transfer to the front).

    .. math:: \Delta W = \min\left(z W h / L,\; W_r\right), \qquad
              W_{f,dyn} = W_f + \Delta W, \qquad W_{r,dyn} = W_r - \Delta W

    The transfer is capped at the rear axle load: beyond :func:`lift_off_braking_rate` the
    rear axle carries nothing and the front the whole weight.

    Parameters
    ----------
    W_front, W_rear : float or array
        Static axle loads [N]
    z : float or array
        Braking rate, deceleration / g [-]
    h_cg : float or array
        Centre-of-gravity height [m]
    wheelbase : float or array
        Wheelbase [m]

    Returns
    -------
    tuple of (float or array, float or array)
        Dynamic front and rear axle loads [N], each between 0 and the vehicle weight

    Examples
    --------
    >>> [round(float(w)) for w in dynamic_axle_loads(9205, 7575, 0.9, 0.45, 2.754)]
    [11673, 5107]
    >>> [round(float(w)) for w in dynamic_axle_loads(9205, 7575, 0.9, 1.4, 1.5)]  # lifted off
    [16780, 0]
    """
    transfer = np.minimum(np.multiply(z, np.add(W_front, W_rear)) * np.divide(h_cg, wheelbase),
                          W_rear)
    return np.add(W_front, transfer), np.subtract(W_rear, transfer)


def adhesion_limited_forces(F_front, F_rear, W_front, W_rear, h_cg, wheelbase, mu_road,
                            braked_front=1.0, braked_rear=1.0):
    r"""Axle braking forces the road can take: each axle at most μ times its dynamic load.

    With :math:`\chi = h/L`, the braked share :math:`\beta_i` of each axle's wheels and the
    demanded forces :math:`F_i`, the achieved braking rate :math:`z` solves

    .. math:: z W = \min\left(F_f,\; \beta_f \mu (W_f + z W \chi)\right)
                  + \min\left(F_r,\; \beta_r \mu (W_r - z W \chi)\right)

    (a locked axle slides and still brakes with μ times its load). The right-hand side is
    piecewise linear in :math:`z`, so the solution is exact on the piece where it lies, one
    closed form per case:

    * nothing locked: :math:`z = (F_f + F_r)/W`;
    * front locked, rear below its limit: :math:`z = (\beta_f \mu W_f + F_r) /
      (W (1 - \beta_f \mu \chi))`;
    * rear locked, front below its limit: :math:`z = (F_f + \beta_r \mu W_r) /
      (W (1 + \beta_r \mu \chi))`;
    * both locked: :math:`z = \mu (\beta_f W_f + \beta_r W_r) /
      (W (1 - (\beta_f - \beta_r) \mu \chi))`, i.e. :math:`z = \beta \mu` with equal shares;
    * the rear wheels lifting off first: :math:`z` = :func:`lift_off_braking_rate`, the front
      brake holding the car at the pitch-over point (front force :math:`z W`, rear 0).

    The front axle locks for :math:`z < (F_f / (\beta_f \mu) - W_f)/(W\chi)` and the rear for
    :math:`z > (W_r - F_r/(\beta_r \mu))/(W\chi)`, so these two lock points, 0 and
    :math:`\min(z_{demand}, z_{lift})` cut the axis into pieces on which the residual is linear;
    the solution is the first zero of the residual (unique: it can rise only while the front is
    locked, which it stays only up to its lock point). Hence :math:`z \le \mu`, and
    :math:`z \le \max(\beta_f, \beta_r)\,\mu`, for any parameters.

    Parameters
    ----------
    F_front, F_rear : float or array
        Braking forces the brakes demand [N]
    W_front, W_rear : float or array
        Static axle loads [N]
    h_cg : float or array
        Centre-of-gravity height [m]
    wheelbase : float or array
        Wheelbase [m]
    mu_road : float or array
        Tyre-road friction coefficient [-]
    braked_front, braked_rear : float or array
        Share of each axle's wheels that are braked (0.5 with one wheel of a failed
        diagonal circuit) [-]

    Returns
    -------
    tuple of (float or array, float or array)
        Front and rear braking forces achieved [N]

    Examples
    --------
    >>> F_f, F_r = adhesion_limited_forces(30000.0, 5000.0, 9205, 7575, 0.45, 2.754, 1.0)
    >>> round(float(F_f)), round(float(F_r)), round(float(F_f + F_r) / 16780, 3)  # both locked: z = μ
    (11947, 4833, 1.0)
    >>> F_f, F_r = adhesion_limited_forces(19800.0, 7190.0, 9205, 7575, 1.4, 1.5, 1.0)
    >>> round(float(F_f)), round(float(F_r)), round(float(F_f + F_r) / 16780, 4)  # lift-off
    (8116, 0, 0.4837)
    """
    F_f, F_r, W_f, W_r, h, L, mu, b_f, b_r = np.broadcast_arrays(*(
        np.asarray(x, dtype=float) for x in (F_front, F_rear, W_front, W_rear, h_cg, wheelbase,
                                             mu_road, braked_front, braked_rear)))
    W = W_f + W_r
    transfer_per_z = W * h / L  # W χ [N]
    cap_f, cap_r = b_f * mu, b_r * mu  # braking force per newton of axle load [-]
    z_lift = lift_off_braking_rate(W_f, W_r, h, L)
    z_top = np.minimum((F_f + F_r) / W, z_lift)
    with np.errstate(divide="ignore", invalid="ignore"):
        z_front_locks = np.where(cap_f > 0, (F_f / cap_f - W_f) / transfer_per_z, 0.0)
        z_rear_locks = np.where(cap_r > 0, (W_r - F_r / cap_r) / transfer_per_z, 0.0)
    knots = np.sort(np.stack([np.zeros_like(z_top), np.clip(z_front_locks, 0.0, z_top),
                              np.clip(z_rear_locks, 0.0, z_top), z_top], axis=-1), axis=-1)

    def achieved(z):  # axle forces at braking rates z (knots on the last axis)
        col = lambda x: x[..., None]  # noqa: E731
        return (np.minimum(col(F_f), col(cap_f) * (col(W_f) + z * col(transfer_per_z))),
                np.minimum(col(F_r), col(cap_r) * np.maximum(col(W_r) - z * col(transfer_per_z),
                                                             0.0)))

    F_f_k, F_r_k = achieved(knots)
    residual = (F_f_k + F_r_k) / W[..., None] - knots  # ≥ 0 before the solution, < 0 after
    # first knot where the residual is no longer positive; past the last one: lift-off
    below = residual <= 1e-12 * np.maximum(z_top, 1.0)[..., None]
    k = np.where(below.any(axis=-1), np.argmax(below, axis=-1), knots.shape[-1])
    i_hi = np.minimum(k, knots.shape[-1] - 1)[..., None]
    i_lo = np.maximum(i_hi - 1, 0)
    z_lo, z_hi = (np.take_along_axis(knots, i, axis=-1)[..., 0] for i in (i_lo, i_hi))
    r_lo, r_hi = (np.take_along_axis(residual, i, axis=-1)[..., 0] for i in (i_lo, i_hi))
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(r_lo > r_hi, z_lo + r_lo * (z_hi - z_lo) / (r_lo - r_hi), z_hi)
    z = np.where(k == 0, 0.0, np.clip(z, z_lo, z_hi))
    lifted = k == knots.shape[-1]
    z = np.where(lifted, z_top, z)
    F_f_out, F_r_out = (x[..., 0] for x in achieved(z[..., None]))
    F_f_out = np.where(lifted, z * W - F_r_out, F_f_out)
    return F_f_out[()], F_r_out[()]


def pressure_for_braking_force(F_target, gain_front, p_th_front, cap_front, gain_rear, p_th_rear,
                               cap_rear):
    r"""Smallest line pressure at which the two axles, each capped, brake with ``F_target``.

    .. math:: F(p) = \min\left(G_f (p - p_{th,f})^+,\; C_f\right)
                   + \min\left(G_r (p - p_{th,r})^+,\; C_r\right) = F_{target}

    :math:`F(p)` is piecewise linear and does not fall with pressure, with kinks at the two
    thresholds and where each axle reaches its cap, so the pressure is exact on the piece where
    it lies. With the caps at μ times the dynamic axle loads of the target braking rate this
    inverts :func:`adhesion_limited_forces`: the pressure at which the road-limited
    deceleration first reaches a target.

    Parameters
    ----------
    F_target : float or array
        Total braking force to reach [N]
    gain_front, gain_rear : float or array
        Axle braking force per pressure above the threshold [N/Pa]
    p_th_front, p_th_rear : float or array
        Threshold pressures [Pa]
    cap_front, cap_rear : float or array
        Largest braking force of each axle [N]

    Returns
    -------
    float or array
        Line pressure [Pa]; ``nan`` where the caps add up to less than ``F_target``

    Examples
    --------
    >>> # thesis car, 0.9 g = 15 102 N: nothing locks, (15 102 + 149.6 + 109.5)/272.49 = 56.37 bar
    >>> round(float(pressure_for_braking_force(15102.0, 199.49e-5, 0.75e5, 1e9, 72.997e-5,
    ...                                        1.5e5, 1e9)) / 1e5, 2)
    56.37
    >>> # rear capped at 3000 N: the front brakes the rest, 12 102/199.49 + 0.75 = 61.41 bar
    >>> round(float(pressure_for_braking_force(15102.0, 199.49e-5, 0.75e5, 1e9, 72.997e-5,
    ...                                        1.5e5, 3000.0)) / 1e5, 2)
    61.41
    """
    F_t, G_f, p_f, C_f, G_r, p_r, C_r = np.broadcast_arrays(*(
        np.asarray(x, dtype=float) for x in (F_target, gain_front, p_th_front, cap_front,
                                             gain_rear, p_th_rear, cap_rear)))
    C_f = np.where(G_f > 0, np.maximum(C_f, 0.0), 0.0)
    C_r = np.where(G_r > 0, np.maximum(C_r, 0.0), 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        p_cap_f = np.where(G_f > 0, p_f + C_f / G_f, p_f)
        p_cap_r = np.where(G_r > 0, p_r + C_r / G_r, p_r)
    knots = np.sort(np.stack([p_f, p_r, p_cap_f, p_cap_r], axis=-1), axis=-1)
    col = lambda x: x[..., None]  # noqa: E731
    F_k = (np.minimum(col(G_f) * np.maximum(knots - col(p_f), 0.0), col(C_f))
           + np.minimum(col(G_r) * np.maximum(knots - col(p_r), 0.0), col(C_r)))
    reached = F_k >= col(F_t)
    k = np.argmax(reached, axis=-1)[..., None]
    p_hi = np.take_along_axis(knots, k, axis=-1)[..., 0]
    F_hi = np.take_along_axis(F_k, k, axis=-1)[..., 0]
    p_lo = np.take_along_axis(knots, np.maximum(k - 1, 0), axis=-1)[..., 0]
    F_lo = np.take_along_axis(F_k, np.maximum(k - 1, 0), axis=-1)[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(F_hi > F_lo, p_lo + (F_t - F_lo) * (p_hi - p_lo) / (F_hi - F_lo), p_hi)
    p = np.where(reached.any(axis=-1), p, np.nan)
    return np.where(F_t <= 0.0, 0.0, p)[()]


def adhesion_utilisation(F_axle, W_axle_dyn):
    """Friction coefficient an axle needs: its braking force over its dynamic load.

    Parameters
    ----------
    F_axle : float or array
        Axle braking force [N]
    W_axle_dyn : float or array
        Dynamic axle load [N]

    Returns
    -------
    float or array
        Adhesion utilisation [-]; ``inf`` where the axle is lifted off

    Examples
    --------
    >>> round(float(adhesion_utilisation(4000.0, 5000.0)), 2)
    0.8
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.asarray(W_axle_dyn) > 0, np.divide(F_axle, W_axle_dyn), np.inf)


def braking_efficiency(z, f_front, f_rear):
    """Braking efficiency: braking rate over the highest adhesion utilisation of the axles.

    Parameters
    ----------
    z : float or array
        Braking rate [-]
    f_front, f_rear : float or array
        Adhesion utilisation of front and rear axle [-]

    Returns
    -------
    float or array
        Braking efficiency [-] (1 where both axles use the same friction; nan at z = 0)

    Examples
    --------
    >>> round(float(braking_efficiency(0.8, 0.85, 0.7)), 3)
    0.941
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.divide(z, np.maximum(f_front, f_rear))


# --------------------------------------------------------------------------------------------
# Volume losses (Eqs. 3.20-3.27) and pedal travel (Eq. 3.28)
# --------------------------------------------------------------------------------------------

def pipe_loss_coefficient(D_inner, t, E):
    r"""Volume loss coefficient of a steel brake pipe per metre, Eq. 3.21 of [1]_.

    .. math:: K_{BL} = 0.79 D^3 / (t E)

    Parameters
    ----------
    D_inner : float or array
        Pipe inner diameter [m] (coefficients.md: use the inner diameter)
    t : float or array
        Wall thickness [m]
    E : float or array
        Elastic modulus of the pipe material [Pa]

    Returns
    -------
    float or array
        Volume loss per pressure and length [m³/(Pa·m)]

    Examples
    --------
    >>> f"{pipe_loss_coefficient(3.35e-3, 0.7e-3, 207e9):.2e}"  # ≈ 2e-16 (coefficients.md)
    '2.05e-16'
    """
    return 0.79 * np.power(D_inner, 3) / (np.multiply(t, E))


def proportional_loss(K, p, length=1.0):
    """A volume loss proportional to pressure: pipes (3.20), hoses (3.22), MC (3.23), caliper (3.24).

    Parameters
    ----------
    K : float or array
        Loss coefficient [m³/Pa], or [m³/(Pa·m)] with ``length``
    p : float or array
        Line pressure [Pa]
    length : float or array
        Length of pipe or hose, 1 for lumped components [m]

    Returns
    -------
    float or array
        Volume loss [m³]

    Examples
    --------
    >>> round(proportional_loss(1.5e-13, 100e5, 1.6) * 1e6, 2)  # hoses at 100 bar [cm³]
    2.4
    """
    return np.multiply(K, p) * length


def pad_compression_loss(A_piston, n_pistons, C, p):
    """Volume taken by pad compression of one caliper, after Eq. 3.25 of [1]_.

    Parameters
    ----------
    A_piston : float or array
        Area of one caliper piston [m²]
    n_pistons : float or array
        Pistons per caliper [-]
    C : float or array
        Pad compressibility: piston travel per pressure [m/Pa]
    p : float or array
        Line pressure [Pa]

    Returns
    -------
    float or array
        Volume loss [m³]

    Examples
    --------
    >>> round(pad_compression_loss(piston_area(0.057), 1, 1.8e-11, 100e5) * 1e6, 3)
    0.459
    """
    return np.multiply(n_pistons, A_piston) * np.multiply(C, p)


def fluid_compression_loss(V_active, K_fluid, p):
    r"""Volume loss by compression of the fluid, Eq. 3.27 of [1]_.

    .. math:: V_{FL} = V_A \, p / K_{fluid}

    Parameters
    ----------
    V_active : float or array
        Pressurised fluid volume, Eq. 3.26 [m³]
    K_fluid : float or array
        Fluid bulk modulus [Pa] (the thesis's C_FL is its inverse)
    p : float or array
        Line pressure [Pa]

    Returns
    -------
    float or array
        Volume loss [m³]

    Examples
    --------
    >>> round(fluid_compression_loss(60e-6, 1.6e9, 100e5) * 1e6, 3)
    0.375
    """
    return np.multiply(V_active, p) / K_fluid


def air_compression_loss(V_air, p, p_atm=1e5):
    r"""Volume lost to isothermal compression of entrained air.

    .. math:: V_{air,loss} = V_{air,0} \left(1 - \frac{p_{atm}}{p_{atm} + p}\right)

    Parameters
    ----------
    V_air : float or array
        Air volume at atmospheric pressure [m³]
    p : float or array
        Line pressure (gauge) [Pa]
    p_atm : float or array
        Atmospheric pressure [Pa]

    Returns
    -------
    float or array
        Volume loss [m³]

    Examples
    --------
    >>> air_compression_loss(1e-6, 1e5) * 1e6  # half the air volume at 1 bar gauge
    0.5
    """
    p = np.maximum(p, 0.0)
    return np.multiply(V_air, 1.0 - p_atm / (p_atm + p))


def seal_deformation_loss(V_initial, rate, p, n_seals=1, p_knee=1e5):
    """Volume taken by seal deformation, the linear fit to thesis Table C1.

    The table (FEA of [1]_, Appendix C-1) shows most of the volume taken in the first bar
    (``V_initial``), then a linear rise (``rate``).

    Parameters
    ----------
    V_initial : float or array
        Volume taken up to ``p_knee`` by one seal [m³]
    rate : float or array
        Volume per pressure above ``p_knee``, one seal [m³/Pa]
    p : float or array
        Line pressure [Pa]
    n_seals : float or array
        Number of seals [-]
    p_knee : float
        Pressure at which the initial volume is taken [Pa]

    Returns
    -------
    float or array
        Volume loss [m³]

    Examples
    --------
    >>> round(seal_deformation_loss(8.42e-9, 0.0425e-14, 50e5) * 1e9, 2)  # Table C1: 10.52
    10.5
    """
    p = np.maximum(p, 0.0)
    return np.multiply(n_seals, np.multiply(V_initial, np.minimum(p / p_knee, 1.0))
                       + np.multiply(rate, np.maximum(p - p_knee, 0.0)))


def clearance_loss(A_piston, n_pistons, clearance, p, p_threshold):
    """Volume to close the pad running clearance of one caliper.

    The clearance is taken up while the pressure rises to the brake's threshold pressure (the
    pressure that moves the pistons to contact), linearly; above it all of it.

    Parameters
    ----------
    A_piston : float or array
        Area of one caliper piston [m²]
    n_pistons : float or array
        Pistons per caliper [-]
    clearance : float or array
        Running clearance per piston [m]
    p : float or array
        Line pressure [Pa]
    p_threshold : float or array
        Threshold pressure of the brake [Pa]

    Returns
    -------
    float or array
        Volume loss [m³]

    Examples
    --------
    >>> round(clearance_loss(piston_area(0.057), 1, 0.15e-3, 2e5, 0.75e5) * 1e6, 3)
    0.383
    """
    p = np.maximum(p, 0.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # min(inf, 1) = 1
        share = np.where(np.asarray(p_threshold) > 0, np.minimum(p / p_threshold, 1.0),
                         np.where(p > 0, 1.0, 0.0))
    return np.multiply(n_pistons, A_piston) * np.multiply(clearance, share)


def pedal_travel(V_total, A_mc, s0, L_p):
    r"""Pedal travel from the total volume loss and the pushrod-side strokes, Eq. 3.28 of [1]_.

    .. math:: S_p = L_p \left(\frac{\sum V}{A_{mc}} + s_0\right)

    Parameters
    ----------
    V_total : float or array
        Total volume loss of the circuits the master cylinder feeds [m³]
    A_mc : float or array
        Master cylinder piston area [m²]
    s0 : float or array
        Stroke at the pushrod besides the master-cylinder displacement [m]: the dead stroke
        when it is not counted as a volume, the booster's input-rod stroke
        (:func:`plunger_stroke`), the pedal deflection (:func:`pedal_deflection`)
    L_p : float or array
        Pedal ratio [-]

    Returns
    -------
    float or array
        Pedal travel [m]

    Examples
    --------
    >>> round(pedal_travel(4.76e-6, math.pi / 4 * 0.02064**2, 0.0, 2.6) * 1e3, 1)  # Fig 6.2
    37.0
    """
    return np.multiply(L_p, np.divide(V_total, A_mc) + s0)


# --------------------------------------------------------------------------------------------
# Pedal-side strokes: the booster's input rod and the pedal's deflection
# --------------------------------------------------------------------------------------------

#: Contact stiffness once the booster plunger bottoms on the valve body (the key) [N/m]; the
#: value of the dynamic model (``brakecalc.dynamic.model.PLUNGER_CONTACT_STIFFNESS``).
PLUNGER_CONTACT_STIFFNESS = 1e6


def plunger_spring_force(F_out, F_th, B, F_ji, F_max=np.inf, F_return=0.0, F_band=0.0):
    r"""Force in the booster plunger's springs at a steady output force (quasi-static).

    .. math::
        G = F_{th} + \max\left(0,\; F_{out} - F_{max} + F_{ret} - F_{lap}(F_{out})\right)

    The plunger (the end of the input rod) sits in the valve body, which is fixed to the
    output rod, on its valve springs; the input force it does not pass on to the reaction disc
    compresses them: :math:`G = F_{in} - F_{lap} + F_{th}`, :math:`F_{lap}` being the input
    force at which the control valve laps (:func:`lap_input_force`). While the assist can
    follow, the valve laps (:math:`F_{in} = F_{lap}`) and the springs carry the threshold force;
    once the assist is saturated — above the knee, and from the start with the booster failed
    (:math:`F_{max} = 0`) — the input is :math:`F_{out} - F_{max} + F_{ret}` and the springs
    take what the reaction disc does not return.

    This is the quasi-static limit of the dynamic model's booster ([1]_ section 3.2.3;
    ``brakecalc.dynamic._kernels.lap_input_force`` and ``_rod_residual``: the plunger force
    ``G = F_in - lap_input_force(F_out) + F_th``).

    Parameters
    ----------
    F_out : float or array
        Booster output force [N]
    F_th : float or array
        Threshold input force (valve-spring force at lap) [N]
    B : float or array
        Boost ratio [-]
    F_ji : float or array
        Output force at the end of the jump-in, where the rubber bears on the plunger [N]
    F_max : float or array
        Maximum assist force [N]; 0 with the booster failed, ``inf`` without a knee
    F_return : float or array
        Diaphragm return-spring preload [N]
    F_band : float or array
        Output-force band of a gradual jump-in [N]

    Returns
    -------
    float or array
        Force in the plunger springs [N]

    Examples
    --------
    >>> float(plunger_spring_force(1673.0, 70.0, 6.4, 502.0, 3289.0, 200.0))  # 50 bar: at lap
    70.0
    >>> round(float(plunger_spring_force(334.6, 70.0, 6.4, 502.0, 0.0, 200.0)), 1)  # failed
    534.6
    """
    F_out = np.asarray(F_out, dtype=float)
    F_lap = lap_input_force(F_out, B, F_th, F_ji, F_band)
    with np.errstate(invalid="ignore"):  # inf - inf cannot occur: F_max is finite or F_out is
        saturated_input = F_out - F_max + F_return
    return F_th + np.maximum(saturated_input - F_lap, 0.0)


def plunger_stroke(G, F_th, F_pp, k_av, k_vv, s_vv, s_av, k_contact=PLUNGER_CONTACT_STIFFNESS):
    r"""Stroke of the booster's input rod relative to its output rod: the plunger travel.

    .. math::
        x_{pl}(G) = \begin{cases}
            0 & G \le G_0 \\
            (G - G_0) / (k_{av} + k_{vv}) & G_0 < G < F_{th} - F_{pp} \\
            s_{vv} & F_{th} - F_{pp} \le G \le F_{th} \\
            s_{vv} + (G - F_{th}) / k_{av} & F_{th} < G \le G_{stop} \\
            s_{vv} + s_{av} + (G - G_{stop}) / k_c & G > G_{stop}
        \end{cases}

    with :math:`G_0 = F_{th} - F_{pp} - (k_{av} + k_{vv}) s_{vv}` (the springs' net force at
    rest) and :math:`G_{stop} = F_{th} + k_{av} s_{av}`. The valve chain of [1]_ section
    3.2.3.1: the plunger compresses the air-valve spring, helped forward by the poppet
    (vacuum-valve) spring while the poppet follows it to the vacuum seat; after the vacuum-valve
    clearance :math:`s_{vv}` the poppet seats, its force :math:`F_{pp}` moves to the valve body
    and the plunger stands at its lap point while the force rises by :math:`F_{pp}` to the
    threshold (both valves closed: the booster's dead band). Beyond it the air valve opens,
    until the plunger stops on the valve body after the air-valve clearance :math:`s_{av}`; from
    there the input goes on mechanically through the contact stiffness :math:`k_c`. At lap the
    stroke is :math:`s_{vv}`: pedal travel the booster takes before it assists ([1]_ Fig 6.2,
    ≈ 8 mm of pedal travel to initiate the booster). The dynamic model's law
    (``brakecalc.dynamic._kernels.plunger_stroke``).

    Parameters
    ----------
    G : float or array
        Force in the plunger springs, :func:`plunger_spring_force` [N]
    F_th : float or array
        Threshold force (the springs' force at the lap point) [N]
    F_pp : float or array
        Poppet spring force at lap (the dead band) [N]
    k_av : float or array
        Air-valve spring rate [N/m]
    k_vv : float or array
        Vacuum-valve (poppet) spring rate [N/m]
    s_vv : float or array
        Vacuum-valve clearance: plunger stroke from rest to the lap point [m]
    s_av : float or array
        Air-valve clearance, plunger travel from the lap point to the stop [m]
    k_contact : float or array
        Contact stiffness at the stop [N/m]

    Returns
    -------
    float or array
        Plunger stroke [m]

    Examples
    --------
    >>> [round(float(plunger_stroke(G, 70.0, 40.0, 1500.0, 1000.0, 3e-3, 5e-3)) * 1e3, 3)
    ...  for G in (10.0, 26.25, 50.0, 70.0, 77.5)]  # at rest, half-way, lap, lap, stop
    [0.0, 1.5, 3.0, 3.0, 8.0]
    """
    G = np.asarray(G, dtype=float)
    k_app = np.add(k_av, k_vv)
    seat = np.subtract(F_th, F_pp)
    G_0 = seat - k_app * s_vv
    G_stop = F_th + np.multiply(k_av, s_av)
    with np.errstate(invalid="ignore", divide="ignore"):
        x = np.where(G < seat, (G - G_0) / k_app,
                     np.where(G <= F_th, s_vv,
                              np.where(G <= G_stop, s_vv + (G - F_th) / k_av,
                                       np.add(s_vv, s_av) + (G - G_stop) / k_contact)))
    return np.where(G <= G_0, 0.0, x)


def pedal_deflection(F_in, k_pr):
    r"""Deflection of the pedal lever, pivot and pushrod under the pushrod force.

    .. math:: x_{pr} = F_{in} / k_{pr}

    The dynamic model's pushrod spring (``brakecalc.dynamic._kernels._rod_residual``:
    ``x_in = x_1 + x_rel + F_in / k_pr``), referred to the pushrod.

    Parameters
    ----------
    F_in : float or array
        Pushrod force [N]
    k_pr : float or array
        Stiffness of pedal lever, pivot and pushrod at the pushrod [N/m]

    Returns
    -------
    float or array
        Deflection at the pushrod [m]

    Examples
    --------
    >>> round(float(pedal_deflection(1761.0, 2e6)) * 1e3, 4)  # no booster, 50 bar
    0.8805
    """
    return np.divide(F_in, k_pr)


# --------------------------------------------------------------------------------------------
# The orchestrator
# --------------------------------------------------------------------------------------------

#: Halvings of the bracket in which :meth:`StaticModel.pressure` inverts the pedal force.
PRESSURE_BISECTIONS = 48
#: Pedal force up to which :meth:`StaticModel.pressure` brackets every force alike [N]
PRESSURE_BRACKET_FORCE = 5000.0
#: Strokes at the pushrod that take pedal travel but no fluid (:meth:`StaticModel.strokes`).
STROKES: tuple[str, ...] = ("pedal_deflection", "booster_plunger")
#: Rows of the volume budget: the two strokes at the pushrod (no volume, travel only), then the
#: volume losses in the order of :func:`volume_losses`.
LOSS_NAMES: dict[str, str] = {
    "pedal_deflection": "pedal lever and pushrod deflection",
    "booster_plunger": "booster input-rod stroke (plunger)",
    "dead_stroke": "master-cylinder dead stroke",
    "pad_clearance": "pad running clearance",
    "seal_deformation": "seal deformation (MC and calipers)",
    "entrained_air": "entrained air",
    "master_cylinder": "master-cylinder losses",
    "pipes": "steel pipe expansion",
    "hoses": "hose expansion",
    "calipers": "caliper deformation",
    "pads": "pad compression",
    "fluid": "fluid compression",
    "failed_chamber": "free stroke of the failed circuit's piston",
}


def _largest_below(f, target, lo, hi, halvings=PRESSURE_BISECTIONS):
    """Largest ``x`` in [lo, hi] with ``f(x) <= target``, elementwise, for ``f`` that does not
    fall with ``x``: ``halvings`` bisections of the bracket (vectorised)."""
    lo, hi = np.broadcast_arrays(np.asarray(lo, dtype=float), np.asarray(hi, dtype=float))
    for _ in range(halvings):
        mid = 0.5 * (lo + hi)
        below = f(mid) <= target
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return lo


@dataclass(frozen=True)
class Wheels:
    """Which wheels a mode brakes: counts of working front and rear brakes (0-2 each)."""

    front: float
    rear: float


def working_wheels(split: str, mode: str) -> Wheels:
    """Wheels still braked in a mode: a failed circuit takes two wheels out.

    In a front/rear split the primary circuit feeds the front axle; in a diagonal split each
    circuit feeds one front and the diagonally opposite rear wheel.
    """
    if mode in ("normal", "booster_failed"):
        return Wheels(2, 2)
    if split == "diagonal":
        return Wheels(1, 1)
    return Wheels(0, 2) if mode == "primary_failed" else Wheels(2, 0)


def volume_losses(si: SimpleNamespace, p, wheels: Wheels = Wheels(2, 2),
                  free_stroke: float = 0.0) -> dict[str, np.ndarray]:
    """Every volume loss [m³] of the circuits still working, at line pressure ``p`` [Pa].

    ``si`` is :func:`brakecalc.effects.resolve` output, so effects out of the model already
    carry their neutral values. The dead stroke and, with a circuit failed, the free stroke of
    its piston [m] are given as their equivalent volumes (stroke × MC area), so that the
    entries add up to the MC displacement.
    """
    p = np.asarray(p, dtype=float)
    mc, f, r, lines, fluid = si.master_cylinder, si.front, si.rear, si.lines, si.fluid
    A_mc = piston_area(mc.bore)
    A_f, A_r = piston_area(f.piston_diameter), piston_area(r.piston_diameter)
    n_f, n_r = wheels.front * f.pistons_per_caliper, wheels.rear * r.pistons_per_caliper
    share = (wheels.front + wheels.rear) / 4.0  # lines and fluid of the working circuits
    D_in = lines.pipe_outer_diameter - 2 * lines.pipe_wall
    K_pipe = pipe_loss_coefficient(D_in, lines.pipe_wall, lines.pipe_modulus)
    zero = np.zeros_like(p)
    return {
        "dead_stroke": zero + mc.dead_stroke * A_mc,
        "pad_clearance": clearance_loss(A_f, n_f, f.running_clearance, p, f.threshold_pressure)
        + clearance_loss(A_r, n_r, r.running_clearance, p, r.threshold_pressure),
        "seal_deformation": seal_deformation_loss(mc.seal_volume_initial, mc.seal_volume_rate, p,
                                                  mc.seal_count)
        + seal_deformation_loss(f.seal_volume_initial, f.seal_volume_rate, p, n_f)
        + seal_deformation_loss(r.seal_volume_initial, r.seal_volume_rate, p, n_r),
        "entrained_air": air_compression_loss(fluid.entrained_air * share, p,
                                              si.booster.atmospheric_pressure),
        "master_cylinder": proportional_loss(mc.compliance, p),
        "pipes": proportional_loss(K_pipe, p, lines.pipe_length * share),
        "hoses": proportional_loss(lines.hose_expansion, p, lines.hose_length * share),
        "calipers": proportional_loss(wheels.front * f.caliper_compliance
                                      + wheels.rear * r.caliper_compliance, p),
        "pads": pad_compression_loss(A_f, n_f, f.pad_compressibility, p)
        + pad_compression_loss(A_r, n_r, r.pad_compressibility, p),
        "fluid": fluid_compression_loss(fluid.volume * share, fluid.bulk_modulus, p),
        "failed_chamber": zero + free_stroke * A_mc,
    }


@dataclass
class StaticResult:
    """The static characteristic of one brake system in one mode."""

    params: BrakeSystem
    mode: str
    curve: pd.DataFrame
    summary: dict
    volume_budget: pd.DataFrame
    degraded: dict = field(default_factory=dict)
    #: pedal-feel features of the curve (:func:`brakecalc.features.extract_features`)
    features: dict = field(default_factory=dict)

    def to_frame(self) -> pd.DataFrame:
        """The characteristic curve, one row per pedal force, canonical column names."""
        return self.curve

    def to_dict(self) -> dict:
        """JSON-ready: summary, curve points and the volume budget."""
        return {
            "mode": self.mode,
            "summary": clean(self.summary),
            "curve": records(self.curve),
            "volume_budget": records(self.volume_budget),
            "degraded": self.degraded,
            "features": clean(self.features),
        }


class StaticModel:
    r"""The closed-form model of one parameter set: small object over the pure functions.

    The force chain, pedal to line pressure, with every spring the pistons and rods compress
    (the quasi-static limit of the dynamic model, ``brakecalc.dynamic._kernels._residual``):

    .. math::
        F_{in} = L_p \left(F_{app} - F_{ps}(S_p)\right), \qquad
        p A_{mc} = \eta F_{out}(F_{in}) - F_{k}(s_k)

    with the pedal return spring :math:`F_{ps}` at the pedal travel :math:`S_p` (Eq. 3.28),
    the booster output :func:`booster_output_force` (the diaphragm return spring at the MC
    stroke where it is felt) and the MC spring :math:`F_k` (Eq. 3.1, :func:`spring_force`).
    The spring strokes come from the volume losses: the MC stroke is
    :math:`x_{mc} = \sum V(p) / A_{mc}` (dead stroke and failed circuit's free stroke
    included, as in :meth:`travel`), so every term is a closed form in the pressure and
    :meth:`pedal_force_for` is explicit; :meth:`pressure` inverts it (it rises with p).

    Tandem MC: the pushrod drives the primary piston, :math:`F_{out} = p_1 A + F_{k1}`, and
    the floating piston :math:`p_1 A + F_{k1} = p_2 A + F_{k2}`. The model has one pressure;
    it reports the pressure of the chamber the pushrod drives: the primary :math:`p_1`, with
    the primary spring at :math:`s_1 = x_{mc}/2` (both chambers take about half the stroke:
    the dynamic model gives 3.80 of 7.72 mm at 10 bar). The secondary chamber is
    :math:`(F_{k1} - F_{k2})/A_{mc}` ≈ 1.1 bar higher (default springs), which the volume
    losses and the brake forces leave out. With the primary circuit failed the primary piston
    bears on the floating one and the pushrod holds :math:`p_2 A + F_{k2}`, the secondary
    spring at the stroke beyond the free stroke; with the secondary failed the floating piston
    bottoms and the primary spring takes all the stroke beyond the free one.
    """

    def __init__(self, params: BrakeSystem, mode: str = "normal"):
        if mode not in MODES:
            from brakecalc.errors import ParameterError

            raise ParameterError(f"unknown static mode {mode!r}; allowed: {', '.join(MODES)}")
        self.params = params
        self.mode = mode
        self.si = si = resolve(params)
        b, mc = si.booster, si.master_cylinder
        self.L_p = si.pedal.ratio
        self.A_mc = float(piston_area(mc.bore))
        self.eta = mc.efficiency
        self.wheels = working_wheels(si.lines.split, mode)
        self.boosted = mode != "booster_failed"
        self.B = b.boost_ratio if self.boosted else 1.0
        self.F_th = b.threshold_force if self.boosted else 0.0
        # the output at which the reaction disc's rubber meets the plunger (the jump-in); the
        # plunger's springs and the disc stay with the booster failed too
        start, full = jump_in_of(b)
        self.F_ji_rubber = full
        self.F_band_rubber = band_of_jump_in(start, full, b.boost_ratio, b.threshold_force)
        self.F_jump = full if self.boosted else 0.0
        self.F_band = self.F_band_rubber if self.boosted else 0.0
        self.F_max = b.max_assist_force if self.boosted else 0.0
        self.F_return = b.return_spring_preload  # also to be compressed with the booster failed
        # With a circuit failed its chamber gives no pressure: the piston first travels freely
        # until it bottoms (secondary) or meets the secondary piston (primary).
        self.free_stroke = {"primary_failed": mc.primary_stroke,
                            "secondary_failed": mc.secondary_stroke}.get(mode, 0.0)
        f, r, R = si.front, si.rear, si.vehicle.tyre_radius
        # Axle braking force per pascal above the threshold: working wheels × 2 μ n A r / R.
        self.gain_front = self.wheels.front * float(
            brake_torque(1.0, 0.0, piston_area(f.piston_diameter), f.pistons_per_caliper,
                         f.pad_friction, f.effective_radius)) / R
        self.gain_rear = self.wheels.rear * float(
            brake_torque(1.0, 0.0, piston_area(r.piston_diameter), r.pistons_per_caliper,
                         r.pad_friction, r.effective_radius)) / R
        self.W = si.vehicle.front_axle_load + si.vehicle.rear_axle_load
        # the springs of the force chain (see the class docstring)
        self.F_ps0, self.k_ps = si.pedal.return_spring_preload, si.pedal.return_spring_rate
        self.k_return = b.return_spring_rate
        if mode == "primary_failed":  # the primary piston on the floating one: secondary spring
            self.F_k0, self.k_k, self.spring_share = (mc.secondary_spring_preload,
                                                      mc.secondary_spring_rate, 1.0)
        else:
            self.F_k0, self.k_k = mc.primary_spring_preload, mc.primary_spring_rate
            self.spring_share = 1.0 if mode == "secondary_failed" else 0.5

    # the force chain at line pressure p [Pa], the volume losses evaluated once per call
    def chain(self, p, x=None) -> SimpleNamespace:
        """Forces [N] and strokes [m] of the chain at line pressure ``p`` [Pa].

        ``x`` is the MC stroke [m]; by default the stroke the volume losses at ``p`` give
        (:meth:`mc_stroke`, the losses evaluated once). Below the pressure start it is given
        (the MC moving through its dead stroke at p = 0). Attributes: ``x_mc``,
        ``mc_spring`` (:meth:`mc_spring_force`), ``return_spring``
        (:meth:`return_spring_force`), ``output`` (:meth:`output_force_for`), ``pushrod``
        (:meth:`pushrod_force_for`), ``strokes`` (:meth:`strokes`), ``travel`` (the pedal
        travel, :func:`pedal_travel`).
        """
        p = np.asarray(p, dtype=float)
        x = self.mc_stroke(p) if x is None else np.asarray(x, dtype=float)
        b = self.si.booster
        F_k = spring_force(self.F_k0, self.k_k, self.spring_share * (x - self.free_stroke))
        F_ret = spring_force(self.F_return, self.k_return, x)
        F_out = (p * self.A_mc + F_k) / self.eta
        F_in = booster_input_force(F_out, self.B, self.F_th, self.F_jump, self.F_max, F_ret,
                                   self.F_band)
        G = plunger_spring_force(F_out, b.threshold_force, b.boost_ratio, self.F_ji_rubber,
                                 self.F_max, F_ret, self.F_band_rubber)
        strokes = {
            "pedal_deflection": pedal_deflection(F_in, self.si.pedal.pushrod_stiffness),
            "booster_plunger": self.plunger_stroke(G),
        }
        S_p = pedal_travel(x * self.A_mc, self.A_mc, sum(strokes.values()), self.L_p)
        return SimpleNamespace(x_mc=x, mc_spring=F_k, return_spring=F_ret, output=F_out,
                               pushrod=F_in, strokes=strokes, travel=S_p)

    def mc_stroke(self, p):
        """Stroke of the pushrod-driven (primary) piston [m] at line pressure [Pa]: the volume
        losses over the MC area, dead stroke and a failed circuit's free stroke included."""
        return self.total_volume(p) / self.A_mc

    @functools.cached_property
    def _volume_terms(self) -> SimpleNamespace:
        """The constants of :func:`volume_losses` in this mode, gathered by how they depend on
        the pressure (:meth:`total_volume`)."""
        si, w = self.si, self.wheels
        mc, f, r, lines, fluid = si.master_cylinder, si.front, si.rear, si.lines, si.fluid
        A_f, A_r = piston_area(f.piston_diameter), piston_area(r.piston_diameter)
        n_f, n_r = w.front * f.pistons_per_caliper, w.rear * r.pistons_per_caliper
        share = (w.front + w.rear) / 4.0
        D_in = lines.pipe_outer_diameter - 2 * lines.pipe_wall
        K_pipe = pipe_loss_coefficient(D_in, lines.pipe_wall, lines.pipe_modulus)
        return SimpleNamespace(
            fixed=mc.dead_stroke * self.A_mc + self.free_stroke * self.A_mc,
            linear=(mc.compliance + K_pipe * lines.pipe_length * share
                    + lines.hose_expansion * lines.hose_length * share
                    + w.front * f.caliper_compliance + w.rear * r.caliper_compliance
                    + n_f * A_f * f.pad_compressibility + n_r * A_r * r.pad_compressibility
                    + fluid.volume * share / fluid.bulk_modulus),
            clearances=((n_f * A_f * f.running_clearance, f.threshold_pressure),
                        (n_r * A_r * r.running_clearance, r.threshold_pressure)),
            seal_initial=(mc.seal_count * mc.seal_volume_initial
                          + n_f * f.seal_volume_initial + n_r * r.seal_volume_initial),
            seal_rate=(mc.seal_count * mc.seal_volume_rate + n_f * f.seal_volume_rate
                       + n_r * r.seal_volume_rate),
            air=fluid.entrained_air * share, p_atm=si.booster.atmospheric_pressure)

    def total_volume(self, p):
        """The sum of :meth:`losses` [m³] at line pressure [Pa], with the constants gathered
        once (:meth:`_volume_terms`): the equations of :func:`volume_losses`, a few array
        operations instead of some sixty, as the force chain needs it at every pressure.
        The constants may be arrays over designs (a study's batch model)."""
        c = self._volume_terms
        p = np.asarray(p, dtype=float)
        p_pos = np.maximum(p, 0.0)
        V = c.fixed + c.linear * p
        for volume, p_threshold in c.clearances:
            if np.any(volume):
                V = V + clearance_loss(1.0, 1.0, volume, p_pos, p_threshold)
        V = V + seal_deformation_loss(c.seal_initial, c.seal_rate, p_pos)
        return V + air_compression_loss(c.air, p_pos, c.p_atm)

    def mc_spring_force(self, p):
        """Force of the MC spring the pushrod holds [N] at line pressure [Pa] (Eq. 3.1): the
        primary spring at half the MC stroke, or with a circuit failed the working circuit's
        spring at the stroke beyond the failed piston's free travel."""
        x = self.mc_stroke(p) - self.free_stroke
        return spring_force(self.F_k0, self.k_k, self.spring_share * x)

    def return_spring_force(self, p):
        """Diaphragm return-spring force [N] at line pressure [Pa]: preload and rate at the MC
        stroke (the output rod moves with the primary piston)."""
        return spring_force(self.F_return, self.k_return, self.mc_stroke(p))

    def output_force_for(self, p):
        """Force on the MC pushrod (booster output) [N] that holds line pressure [Pa] against
        the MC spring: :func:`line_pressure` solved for the force."""
        return self.chain(p).output

    def pushrod_force_for(self, p):
        """Pushrod (booster input) force [N] that gives line pressure [Pa]."""
        return self.chain(p).pushrod

    # forward: pedal force → everything
    def pressure(self, F_pedal):
        r"""Line pressure [Pa] at pedal force [N]: :meth:`pedal_force_for` inverted.

        The pedal force does not fall with the pressure (it is flat over the jump-in where
        the pedal return spring is 0), so the pressure is the largest one whose pedal force
        does not exceed ``F_pedal``, found by bisection, elementwise (vectorised), between 0
        and the spring-free pressure :math:`\eta \max(F_{jump}, B L_p F_{app}) / A_{mc}`,
        an upper bound (the output is at most that, :func:`booster_output_force`), with
        :math:`F_{app}` at least ``PRESSURE_BRACKET_FORCE``; ``PRESSURE_BISECTIONS`` halvings
        leave ≈ 1e-14 of it. Forces up to that share one bracket, so that forces on one step of
        the curve get one pressure, whether alone or in an array. Below the force that starts
        the pressure (springs, threshold) it is 0.
        """
        F = np.asarray(F_pedal, dtype=float)
        F_app = np.maximum(F, PRESSURE_BRACKET_FORCE)
        F_out_max = np.maximum(self.F_jump, max(self.B, 1.0) * self.L_p * F_app)
        hi = 1.01 * self.eta * F_out_max / self.A_mc + 1e3
        lo = _largest_below(self.pedal_force_for, F, np.zeros_like(F), hi)
        return np.where(self.pedal_force_for(lo) <= F, lo, 0.0)[()]

    def operating_point(self, F_pedal) -> SimpleNamespace:
        """Line pressure [Pa], pedal travel [m] and pushrod force [N] at pedal force [N].

        Above the force that starts the pressure (:meth:`pedal_force_for` at 0) the chain at
        :meth:`pressure`; below it the pressure is 0 and the pedal has moved as far as its
        return spring, the plunger springs, the pushrod's stiffness and, once the booster
        output overcomes the MC and diaphragm springs, the MC's dead stroke let it
        (:meth:`pre_pressure`). The pushrod force is the pedal force less the pedal return
        spring at that travel, times the pedal ratio (Eq. 3.13), as in the pressure.
        """
        F = np.asarray(F_pedal, dtype=float)
        p = np.asarray(self.pressure(F), dtype=float)
        S = np.array(self.chain(np.maximum(p, 1.0)).travel, dtype=float, ndmin=1)
        pre = np.broadcast_to(p <= 0.0, np.shape(F)).reshape(S.shape)
        if np.any(pre):
            F_pre = np.broadcast_to(F, np.shape(p)).reshape(S.shape)[pre]
            u = _largest_below(lambda u_: self.pre_pressure(u_)[0], F_pre, np.zeros_like(F_pre),
                               np.full_like(F_pre, 2.0))
            S[pre] = self.pre_pressure(u)[1]
        S = S.reshape(np.shape(p))
        F_in = np.maximum(self.L_p * (F - spring_force(self.F_ps0, self.k_ps, S)), 0.0)
        return SimpleNamespace(pressure=p[()], travel=S[()], pushrod_force=F_in[()])

    def pressure_at_travel(self, S_pedal):
        """Line pressure [Pa] and pedal force [N] at pedal travel [m]: the largest pressure
        whose travel does not exceed ``S_pedal``; below the travel at which the pressure
        starts, 0 and the force :meth:`pre_pressure` gives for that travel."""
        S = np.asarray(S_pedal, dtype=float)
        S_start = float(self.chain(1.0).travel)
        p = _largest_below(lambda p_: self.chain(np.maximum(p_, 1.0)).travel, S,
                           np.zeros_like(S), np.full_like(S, 400.0 * BAR))
        p = np.where(S > S_start, p, 0.0)
        F = np.array(self.pedal_force_for(p), dtype=float, ndmin=1)
        pre = np.array(S <= S_start, ndmin=1)
        if np.any(pre):
            S_pre = np.array(S, ndmin=1)[pre]
            u = _largest_below(lambda u_: self.pre_pressure(u_)[1], S_pre,
                               np.zeros_like(S_pre), np.full_like(S_pre, 2.0))
            F[pre] = self.pre_pressure(u)[0]
        return p[()], F.reshape(np.shape(S))[()]

    @functools.cached_property
    def _pre_pressure_ends(self) -> tuple[float, float]:
        """Pushrod force [N] that starts the MC moving, and the MC stroke [m] at which the
        pressure starts (:meth:`pre_pressure`)."""
        return float(self.chain(0.0, 0.0).pushrod), float(self.mc_stroke(1.0))

    def pre_pressure(self, u):
        """Pedal force [N] and travel [m] before the pressure starts, along ``u`` in [0, 2].

        ``u`` ≤ 1: the pushrod force rises to ``u`` times the force that starts the MC
        (``F_1``, the chain at p = 0 and MC stroke 0), the MC standing: the plunger springs
        take it all (the booster's valve springs up to its lap point; with the booster
        failed up to the plunger's stop and beyond through its contact) and the pedal and
        pushrod deflect. ``u`` > 1: the MC moves through ``(u - 1)`` of the stroke at which
        the pressure starts (dead stroke; with a circuit failed, the free stroke of its
        piston) at p = 0, against the MC and diaphragm springs. Both rise with ``u``; at
        ``u`` = 2 they meet :meth:`pedal_force_for` and :meth:`travel` at p → 0+.
        """
        u = np.asarray(u, dtype=float)
        b = self.si.booster
        F_1, x_start = self._pre_pressure_ends
        F_in = np.minimum(u, 1.0) * F_1
        standing = pedal_travel(0.0, self.A_mc,
                                self.plunger_stroke(F_in)
                                + pedal_deflection(F_in, self.si.pedal.pushrod_stiffness),
                                self.L_p)
        moving = self.chain(0.0, (np.clip(u, 1.0, 2.0) - 1.0) * x_start)
        S = np.where(u <= 1.0, standing, moving.travel)
        F_in = np.where(u <= 1.0, F_in, moving.pushrod)
        return F_in / self.L_p + spring_force(self.F_ps0, self.k_ps, S), S

    def brake_forces(self, p):
        """Front and rear axle braking forces [N] at line pressure [Pa]."""
        f, r = self.si.front, self.si.rear
        return (self.gain_front * np.maximum(p - f.threshold_pressure, 0.0),
                self.gain_rear * np.maximum(p - r.threshold_pressure, 0.0))

    def deceleration(self, p):
        """Vehicle deceleration [m/s²] at line pressure [Pa], limited by tyre-road adhesion."""
        v = self.si.vehicle
        F_f, F_r = adhesion_limited_forces(*self.brake_forces(p), v.front_axle_load,
                                           v.rear_axle_load, v.cg_height, v.wheelbase,
                                           v.road_adhesion, self.wheels.front / 2,
                                           self.wheels.rear / 2)
        return deceleration(F_f + F_r, self.W)

    def travel(self, p):
        """Pedal travel [m] at line pressure [Pa]: the volume losses (dead stroke included as a
        volume) and the strokes at the pushrod. At 0 it is the travel at which the pressure
        starts; below that, at a given pedal force, see :meth:`operating_point`."""
        return self.chain(np.maximum(np.asarray(p, dtype=float), 1.0)).travel

    def losses(self, p) -> dict[str, np.ndarray]:
        """The volume losses [m³] at line pressure [Pa] in this mode (see volume_losses)."""
        return volume_losses(self.si, p, self.wheels, self.free_stroke)

    def strokes(self, p) -> dict[str, np.ndarray]:
        """Strokes at the pushrod [m] besides the MC displacement, at line pressure [Pa]: the
        pedal deflection and the booster's input-rod (plunger) stroke relative to its output
        rod (:func:`plunger_spring_force`, :func:`plunger_stroke`; booster failed: all of the
        input through the plunger to its stop)."""
        return self.chain(p).strokes

    def plunger_stroke(self, G):
        """:func:`plunger_stroke` of this booster's valve chain [m] at plunger-spring force [N]."""
        b = self.si.booster
        return plunger_stroke(G, b.threshold_force, b.vacuum_valve_spring_preload,
                              b.air_valve_spring_rate, b.vacuum_valve_spring_rate,
                              b.vacuum_valve_clearance, b.air_valve_clearance)

    # inverse: what it takes to reach a deceleration
    def pressure_to_reach(self, a):
        """Smallest line pressure [Pa] at which the road-limited deceleration reaches ``a``
        [m/s²]: the inverse of :meth:`deceleration`; ``nan`` where the road's adhesion (or the
        rear wheels lifting off) does not allow it."""
        v, f, r = self.si.vehicle, self.si.front, self.si.rear
        z = np.asarray(a, dtype=float) / G
        W_fd, W_rd = dynamic_axle_loads(v.front_axle_load, v.rear_axle_load, z, v.cg_height,
                                        v.wheelbase)
        mu = v.road_adhesion
        p = pressure_for_braking_force(z * self.W, self.gain_front, f.threshold_pressure,
                                       self.wheels.front / 2 * mu * W_fd, self.gain_rear,
                                       r.threshold_pressure, self.wheels.rear / 2 * mu * W_rd)
        z_lift = lift_off_braking_rate(v.front_axle_load, v.rear_axle_load, v.cg_height,
                                       v.wheelbase)
        return np.where(z <= z_lift, p, np.nan)[()]

    def pressure_for(self, a):
        """Line pressure [Pa] the brakes demand for deceleration [m/s²], before the road's
        adhesion limit (see :meth:`pressure_to_reach`); ``nan`` if no pressure brakes at all.

        :func:`pressure_for_braking_force` with each axle capped at the target force itself,
        which no axle exceeds before the two together reach it: no cap acts."""
        f, r = self.si.front, self.si.rear
        F_needed = np.asarray(a, dtype=float) * self.W / G
        return pressure_for_braking_force(F_needed, self.gain_front, f.threshold_pressure,
                                          F_needed, self.gain_rear, r.threshold_pressure,
                                          F_needed)

    def pedal_force_for(self, p):
        """Pedal force [N] that gives line pressure [Pa]: the pushrod force over the pedal
        ratio (Eq. 3.13) plus the pedal return spring at the pedal travel (:meth:`travel`).

        At p = 0 it is the force at which the pressure starts to rise: the limit p → 0+, the
        pedal having taken the dead stroke and the plunger's lap stroke.
        """
        p = np.asarray(p, dtype=float)
        c = self.chain(p)
        S = np.array(c.travel, dtype=float, ndmin=1)
        small = np.broadcast_to(p, np.shape(c.travel)).reshape(S.shape) < 1.0
        if np.any(small):  # the travel at 1 Pa: the limit p → 0+
            S[small] = self.chain(np.full(int(small.sum()), 1.0)).travel
        S = S.reshape(np.shape(c.travel))
        return c.pushrod / self.L_p + spring_force(self.F_ps0, self.k_ps, S)

    def boost_start_pedal_force(self) -> float:
        """Pedal force [N] at which the booster starts: the threshold force at the pushrod
        and the pedal return spring at the travel to the lap point (plunger stroke
        to its lap point and the pedal deflection; the master cylinder has not moved)."""
        s_lap = (self.plunger_stroke(self.F_th)
                 + pedal_deflection(self.F_th, self.si.pedal.pushrod_stiffness))
        return float(self.F_th / self.L_p + spring_force(self.F_ps0, self.k_ps,
                                                         self.L_p * s_lap))

    def jump_in_pressure(self) -> float:
        """Line pressure [Pa] the jump-in reaches: :func:`brakecalc.features.jump_in_pressure`
        of this model's curve: the pressure :data:`~brakecalc.features.JUMP_WINDOW_N` past
        the threshold force (where the pressure reaches
        :data:`~brakecalc.features.APPLIED_PRESSURE_BAR`; the curve rises monotonically); 0
        without a jump-in."""
        from brakecalc.features import APPLIED_PRESSURE_BAR, JUMP_WINDOW_N

        if self.F_jump <= 0.0:
            return 0.0
        F_th = float(self.pedal_force_for(APPLIED_PRESSURE_BAR * BAR))
        return float(self.pressure(F_th + JUMP_WINDOW_N))

    def knee(self) -> dict:
        """Knee point: pushrod and pedal force [N], pressure [bar], deceleration [m/s²]."""
        if not self.boosted or not math.isfinite(self.F_max) or self.B <= 1.0:
            return {"pushrod_force_N": None, "pedal_force_N": None, "pressure_bar": None,
                    "deceleration_mps2": None}
        # the return and MC springs at the knee depend on its pressure: fixed point (each
        # changes by k dx/dp, a few N/bar, against A_mc = 33 N/bar)
        p = 0.0
        for _ in range(12):
            F_in, p = knee_point(self.F_max, self.B, self.A_mc, self.eta,
                                 self.return_spring_force(p), self.mc_spring_force(p))
            p = max(float(p), 0.0)
        F_in = max(float(F_in), self.F_th)
        F_pedal = float(self.pedal_force_for(p))
        return {"pushrod_force_N": F_in, "pedal_force_N": F_pedal,
                "pressure_bar": p / BAR, "deceleration_mps2": float(self.deceleration(p))}


def static_characteristics(params: BrakeSystem, mode: str = "normal", n_points: int = 201,
                           pedal_force_max: float | None = None,
                           budget_pressure_bar: float | None = None,
                           with_features: bool = True) -> StaticResult:
    """The static characteristic of a brake system: curve, key figures and volume budget.

    Parameters
    ----------
    params : BrakeSystem
        Parameter set (effects out of the model take their neutral values).
    mode : str
        ``normal``, ``booster_failed``, ``primary_failed`` or ``secondary_failed``.
    n_points : int
        Points of the curve [-]
    pedal_force_max : float, optional
        Largest pedal force of the curve [N]; default the larger of 500 N and 1.3 × the
        knee-point pedal force.
    budget_pressure_bar : float, optional
        Pressure of the volume budget [bar]; default the pressure for 0.9 g, else the
        highest pressure of the curve.
    with_features : bool
        Read the pedal-feel features from a fine curve (:func:`curve_features`, about half
        the time of the call); without, ``features`` is empty.

    Returns
    -------
    StaticResult
    """
    model = StaticModel(params, mode)
    knee = model.knee()
    if pedal_force_max is None:
        pedal_force_max = max(500.0, 1.3 * (knee["pedal_force_N"] or 0.0))
    F_pedal = np.linspace(0.0, pedal_force_max, int(n_points))
    # the regulation's 500 N in the same solve as the curve's forces (one bisection, not two)
    op_all = model.operating_point(np.r_[F_pedal, 500.0])
    op = SimpleNamespace(**{k: v[:-1] for k, v in vars(op_all).items()})
    at_500 = SimpleNamespace(**{k: float(v[-1]) for k, v in vars(op_all).items()})
    p = op.pressure
    F_f, F_r = model.brake_forces(p)
    a = model.deceleration(p)
    z = np.add(F_f, F_r) / model.W  # the braking rate the brakes demand
    v = model.si.vehicle
    W_fd, W_rd = dynamic_axle_loads(v.front_axle_load, v.rear_axle_load, z, v.cg_height, v.wheelbase)
    f_front, f_rear = adhesion_utilisation(F_f, W_fd), adhesion_utilisation(F_r, W_rd)
    curve = pd.DataFrame({
        "pedal_force_N": F_pedal,
        "pushrod_force_N": op.pushrod_force,
        "pressure_bar": p / BAR,
        "deceleration_mps2": a,
        "pedal_travel_mm": op.travel * 1e3,
        "brake_force_front_N": F_f,
        "brake_force_rear_N": F_r,
        "braking_rate_demand": z,
        "adhesion_front": f_front,
        "adhesion_rear": f_rear,
    })

    # 0.9 g is reachable where the road takes it (with an axle locked, perhaps, at a higher
    # pressure than the brakes' demand); some pedal force then always gives that pressure
    p_09 = float(model.pressure_to_reach(0.9 * G))
    reachable = math.isfinite(p_09)
    F_09 = float(model.pedal_force_for(p_09)) if reachable else math.nan
    travel_09 = float(model.travel(p_09)) * 1e3 if reachable else None
    budget_p = (budget_pressure_bar * BAR if budget_pressure_bar is not None
                else (p_09 if reachable else float(p.max())))
    losses = {k: float(v_) for k, v_ in model.losses(budget_p).items()}
    total = sum(losses.values())
    # The pushrod-side strokes take pedal travel but no fluid: their rows have volume and MC
    # stroke 0, so every column adds up (volume to the total volume, MC stroke to the MC
    # stroke, pedal travel to the pedal travel); the share is of the pedal travel.
    strokes = {k: float(v_) for k, v_ in model.strokes(budget_p).items()}
    rows = {**{k: (0.0, s_) for k, s_ in strokes.items()},
            **{k: (vol, vol / model.A_mc) for k, vol in losses.items()}}
    travel_total = sum(s_ for _, s_ in rows.values()) * model.L_p
    budget = pd.DataFrame([{
        "loss": name, "description": LOSS_NAMES[name],
        "volume_cm3": vol * 1e6,
        "mc_stroke_mm": vol / model.A_mc * 1e3,
        "pedal_travel_mm": stroke * model.L_p * 1e3,
        "share_percent": 100 * stroke * model.L_p / travel_total if travel_total > 0 else 0.0,
    } for name, (vol, stroke) in rows.items()])
    compliance = (sum(model.losses(budget_p + 1e5).values()) - total) / 1e5
    summary = {
        "name": params.name,
        "mode": mode,
        "pedal_ratio": model.L_p,
        "boost_ratio": model.B,
        "master_cylinder_area_mm2": model.A_mc * 1e6,
        "max_assist_force_N": model.F_max if math.isfinite(model.F_max) else None,
        "boost_start_pedal_force_N": model.boost_start_pedal_force() if model.boosted else None,
        "jump_in_pressure_bar": model.jump_in_pressure() / BAR,
        "knee_point": knee,
        "brake_gain_front_N_per_bar": model.gain_front * BAR,
        "brake_gain_rear_N_per_bar": model.gain_rear * BAR,
        "brake_force_distribution_rear": model.gain_rear / (model.gain_front + model.gain_rear)
        if (model.gain_front + model.gain_rear) > 0 else None,
        "pressure_bar_at_0_9g": p_09 / BAR if reachable else None,
        "pedal_force_N_at_0_9g": F_09 if reachable else None,
        "pedal_travel_mm_at_0_9g": travel_09,
        "max_deceleration_mps2": float(a.max()),
        "deceleration_mps2_at_500N": float(model.deceleration(at_500.pressure)),
        "pedal_travel_mm_at_500N": float(at_500.travel) * 1e3,
        "volume_budget_pressure_bar": budget_p / BAR,
        "system_compliance_mm3_per_bar": compliance * 1e9 * 1e5,
        "total_volume_cm3": total * 1e6,
    }
    return StaticResult(params, mode, curve, summary, budget,
                        features=curve_features(model, pedal_force_max) if with_features
                        else {})


#: Points of the fine curve the features of a static characteristic are read from [-]
FEATURE_POINTS = 2001


def curve_features(model: StaticModel, pedal_force_max: float) -> dict:
    """Pedal-feel features of the static characteristic from 0 to ``pedal_force_max`` [N],
    read by :func:`brakecalc.features.extract_features` from a curve of
    :data:`FEATURE_POINTS` points (an apply branch: the static model has no hysteresis)."""
    from brakecalc.features import extract_features

    F = np.linspace(0.0, pedal_force_max, FEATURE_POINTS)
    op = model.operating_point(F)
    p = op.pressure
    fine = pd.DataFrame({"pedal_force_N": F, "pressure_primary_bar": p / BAR,
                         "pedal_travel_mm": op.travel * 1e3,
                         "deceleration_mps2": model.deceleration(p), "branch": "apply"})
    return extract_features(fine, params=model.params)
