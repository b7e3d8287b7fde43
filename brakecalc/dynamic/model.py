"""Component equations of the dynamic brake model, and the SI parameter vector they read.

The model is a chain of lumped components, each a short function here (SI in and out):

pedal (Eq. 3.34 of [1]_)
    pushrod force ``F_in = L_p (F_pedal - F_spring(s_pedal))``; a pushrod stiffness
    ``k_pr`` between the pedal lever and the booster input rod (or MC piston) makes force
    and travel control the same problem.
booster (section 3.2.3 of [1]_)
    massless valve body fixed to the output rod; output force
    ``F_out = F_in + Δp A_d - F_ret(x)`` (:func:`booster_output_force`). The control valve
    laps where the input force equals :func:`lap_input_force` of the output (threshold,
    reaction disc ratio B, jump-in from the plunger air gap); the plunger stroke
    :func:`plunger_stroke` measures the imbalance, and its position opens the air valve
    (fill) or, after the vacuum-valve clearance, the vacuum valve (exhaust).
    The assist pressure Δp is a state, :func:`assist_rate`.
tandem master cylinder (Eqs. 3.1-3.5, 3.35-3.40 of [1]_)
    massless primary and floating secondary pistons with springs, viscous damping and seal
    stick/slip friction (stiction F_s > Coulomb F_c), :func:`primary_piston_force`,
    :func:`secondary_piston_force`. Eq. 3.2 as printed omits the primary spring's push on the
    floating piston; with it, ``P2 - P1 = (F_k1 - F_k2 - F_f2) / A``, which is the thesis's
    observed P2 > P1 at low force (section 4.4.4: the primary spring preload, 70 N, is larger
    than the secondary's, 30 N).
hydraulics (Eqs. 3.20-3.27, 3.36-3.37 of [1]_)
    each circuit: the MC node (MC losses, MC seals, pipes, fluid, entrained air) and up to two
    caliper groups (front, rear: pad clearance, pad compression, caliper deformation, caliper
    seals, hoses) behind an optional laminar line restriction, so that front and rear can
    differ at high pedal speed. Volumes are those of :mod:`brakecalc.static`; the chamber
    pressure follows from the displaced volume (:func:`circuit_volume`).
calipers and vehicle
    brake force ``2 μ (p - p_th) A n r / R`` per wheel and deceleration limited by tyre-road
    adhesion (``vehicle.road_adhesion``) per axle and braked wheel, with the static module's
    functions (:func:`brakecalc.static.adhesion_limited_forces`).

What the model leaves out, and why, is in ``docs/design/numerics.md``.

The flat vector ``q`` (:func:`build_model`) feeds the compiled kernel
(:mod:`brakecalc.dynamic._kernels`), which implements the same equations, one function each.

References
----------
.. [1] H. P. Ho, "The influence of braking system component design parameters on pedal force
   and displacement characteristics", PhD thesis, University of Bradford, 2009.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from brakecalc import static
from brakecalc.dynamic import _kernels as K
from brakecalc.configs import Config, get_config
from brakecalc.effects import active, resolve
from brakecalc.params import BrakeSystem

#: contact stiffness of the rest stops (pistons at rest, the caged primary spring) [N/m]
STOP_STIFFNESS = 1e7
#: contact stiffness of the end stops (primary piston on the secondary, secondary at the end
#: of the bore): ten times the rest stops, about 15 times the stiffness of a closed MC
#: (≈ 6·10⁶ N/m at the pushrod) and 100 times the full system's, so that a pedal force
#: pressing the pistons onto them hardly raises the pressures [N/m]
END_STOP_STIFFNESS = 1e8
#: contact stiffness when the plunger bottoms on the valve body (knee, failed booster) [N/m]
PLUNGER_CONTACT_STIFFNESS = 1e6
#: the jump-in law's contact band, as a share of the jump-in force [-]
JUMP_IN_BAND = 0.1


# ---- pure component equations (documentation and tests; the kernel mirrors them) ----------

def pushrod_force(F_pedal, s_pedal, L_p, F_spring0, k_spring):
    r"""Pushrod force from the pedal force, Eq. 3.34 of [1]_ with the pedal return spring.

    .. math:: F_{in} = L_p \left(F_{pedal} - F_{s,0} - k_s s_{pedal}\right)

    Parameters
    ----------
    F_pedal : float or array
        Force on the pedal pad [N]
    s_pedal : float or array
        Pedal pad travel [m]
    L_p : float
        Pedal ratio [-]
    F_spring0 : float
        Pedal return spring preload at the pad [N]
    k_spring : float
        Pedal return spring rate at the pad [N/m]

    Returns
    -------
    float or array
        Pushrod force [N], not negative (the pushrod cannot pull)

    Examples
    --------
    >>> float(pushrod_force(100.0, 0.02, 2.6, 0.0, 1500.0))  # 2.6 × (100 - 30)
    182.0
    """
    return np.maximum(L_p * (np.asarray(F_pedal, float) - F_spring0 - k_spring * s_pedal), 0.0)


def booster_output_force(F_in, dp, A_d, x, F_ret0, k_ret):
    r"""Booster output-rod force: input plus assist minus return spring (massless body).

    .. math:: F_{out} = F_{in} + \Delta p \, A_d - (F_{r,0} + k_r x)

    Parameters
    ----------
    F_in : float or array
        Input-rod force [N]
    dp : float or array
        Assist pressure, vacuum-chamber to apply-chamber difference [Pa]
    A_d : float
        Effective diaphragm area [m²]
    x : float or array
        Output-rod (valve body) stroke [m]
    F_ret0 : float
        Return spring preload [N]
    k_ret : float
        Return spring rate [N/m]

    Returns
    -------
    float or array
        Output force on the MC primary piston [N]

    Examples
    --------
    >>> round(float(booster_output_force(100.0, 0.3e5, 0.047, 0.01, 200.0, 3456.0)), 1)
    1275.4
    """
    return F_in + np.multiply(dp, A_d) - (F_ret0 + np.multiply(k_ret, x))


def lap_input_force(F_out, B, F_th, F_ji, band=0.0):
    r"""Input force at which the booster control valve is lapped, for an output force.

    .. math:: F_{lap} = \begin{cases} F_{th} & F_{out} < F_{ji} \\
                          \max(F_{th}, F_{out}/B) & F_{out} \ge F_{ji} \end{cases}

    The inverse of the characteristic of :func:`brakecalc.static.booster_output_force`
    (thesis Fig 3.10): below the jump-in force the rubber has not yet closed the plunger air
    gap, so the plunger feels only the valve springs; above it the reaction disc gives the
    plunger 1/B of the output. ``band`` spreads the contact over ``[F_ji - band, F_ji]``.

    Parameters
    ----------
    F_out : float
        Output force [N]
    B : float
        Boost ratio, reaction disc area / plunger area [-]
    F_th : float
        Threshold input force [N]
    F_ji : float
        Jump-in output force [N]
    band : float
        Width of the rubber contact band [N]

    Returns
    -------
    float
        Input force at lap [N]

    Examples
    --------
    >>> lap_input_force(300.0, 6.0, 70.0, 500.0), lap_input_force(1200.0, 6.0, 70.0, 500.0)
    (70.0, 200.0)
    """
    if F_ji <= 0.0 or F_out >= F_ji:
        return max(F_th, F_out / B)
    if band <= 0.0 or F_out <= F_ji - band:
        return F_th
    at_ji = max(F_th, F_ji / B)
    return F_th + (at_ji - F_th) * (F_out - (F_ji - band)) / band


def plunger_stroke(F_in, F_lap, F_th, k_pl):
    r"""Plunger stroke relative to the valve body, from the force imbalance at the plunger.

    .. math:: x_{rel} = \max\!\left(0, \frac{F_{in} - F_{lap} + F_{th}}{k_{pl}}\right),
              \qquad u = x_{rel} - F_{th}/k_{pl}

    At lap the stroke is ``F_th / k_pl`` (the valve springs carry the threshold force);
    ``u > 0`` opens the air valve, ``u < -s_vv`` the vacuum valve.

    Parameters
    ----------
    F_in : float
        Input-rod force [N]
    F_lap : float
        Input force at lap, :func:`lap_input_force` [N]
    F_th : float
        Threshold force [N]
    k_pl : float
        Plunger stiffness (valve springs and the rubber under the plunger) [N/m]

    Returns
    -------
    float
        Plunger stroke [m]

    Examples
    --------
    >>> round(plunger_stroke(70.0, 70.0, 70.0, 17500.0) * 1e3, 3)  # at lap: 4 mm
    4.0
    """
    return max(0.0, (F_in - F_lap + F_th) / k_pl)


def assist_rate(a, b, dp, dp_max, tau_fill, tau_exhaust):
    r"""Rate of change of the booster assist pressure (apply-chamber filling), a state.

    .. math:: \dot{\Delta p} = a \frac{\Delta p_{max} - \Delta p}{\tau_f}
                             - b \frac{\Delta p}{\tau_e}

    Parameters
    ----------
    a, b : float
        Air-valve and vacuum-valve openings, 0 (closed) to 1 (open) [-]
    dp : float
        Assist pressure [Pa]
    dp_max : float
        Depression available (apply chamber at atmosphere) [Pa]
    tau_fill, tau_exhaust : float
        Time constants of the chamber through the fully open air / vacuum valve [s]

    Returns
    -------
    float
        d(Δp)/dt [Pa/s]

    Examples
    --------
    >>> round(assist_rate(1.0, 0.0, 0.0, 0.7e5, 0.035, 0.035) / 1e5, 6)  # 20 bar/s from rest
    20.0
    """
    return a * (dp_max - dp) / tau_fill - b * dp / tau_exhaust


def primary_piston_force(F_out, p1, A, F_k1, c1, v1):
    r"""Net force on the primary piston besides seal friction, Eq. 3.35 of [1]_ (massless).

    .. math:: N_1 = F_{out} - P_1 A - F_{k1} - c_1 \dot x_1

    The piston is stuck while :math:`|N_1| \le F_{s1}` and slides with
    :math:`N_1 = F_{c1}\,\mathrm{sign}(\dot x_1)` otherwise (Eqs. 3.6-3.8).

    Examples
    --------
    >>> round(primary_piston_force(500.0, 12e5, 3.346e-4, 90.0, 150.0, 0.01), 2)  # 500-401.5-90-1.5
    6.98
    """
    return F_out - p1 * A - F_k1 - c1 * v1


def secondary_piston_force(p1, p2, A, F_k1, F_k2, c2, v2):
    r"""Net force on the floating secondary piston besides seal friction, Eq. 3.38 corrected.

    .. math:: N_2 = P_1 A + F_{k1} - P_2 A - F_{k2} - c_2 \dot x_2

    The primary spring ``F_k1`` sits between the two pistons and pushes the floating piston
    forward; Eq. 3.2 of [1]_ leaves it out, which cannot give the measured P2 > P1.

    Examples
    --------
    >>> round(secondary_piston_force(12e5, 12.4e5, 3.346e-4, 90.0, 60.0, 0.0, 0.0), 3)
    16.616
    """
    return p1 * A + F_k1 - p2 * A - F_k2 - c2 * v2


def spring_force(F0, k, x):
    """Helical spring force with preload, Eqs. 3.3, 3.4, 3.9 of [1]_: ``F0 + k x`` [N]."""
    return F0 + np.multiply(k, x)


def circuit_volume(si: SimpleNamespace, wheels: tuple[int, int], p, plugged: bool = False):
    """Volume taken by one circuit at pressure p [Pa]: the static module's losses, per circuit.

    ``wheels`` = (front, rear) calipers on the circuit. Equal to half of
    :func:`brakecalc.static.volume_losses` (without the dead stroke) for a symmetric split.
    """
    n_total = 4.0
    share = (wheels[0] + wheels[1]) / n_total
    losses = static.volume_losses(si, p, static.Wheels(wheels[0], wheels[1]))
    # the master cylinder's own losses and seals are shared by the two circuits
    mc = si.master_cylinder
    losses["master_cylinder"] = static.proportional_loss(mc.compliance / 2, p)
    f, r = si.front, si.rear
    n_f, n_r = wheels[0] * f.pistons_per_caliper, wheels[1] * r.pistons_per_caliper
    losses["seal_deformation"] = (
        static.seal_deformation_loss(mc.seal_volume_initial, mc.seal_volume_rate, p,
                                     mc.seal_count / 2)
        + static.seal_deformation_loss(f.seal_volume_initial, f.seal_volume_rate, p, n_f)
        + static.seal_deformation_loss(r.seal_volume_initial, r.seal_volume_rate, p, n_r))
    del losses["dead_stroke"]
    del share
    return sum(losses.values())


# ---- the parameter vector -----------------------------------------------------------------

@dataclass
class Model:
    """SI parameter vector of one parameter set in one configuration, with what it means."""

    params: BrakeSystem
    config: Config
    si: SimpleNamespace
    q: np.ndarray
    effects: tuple[str, ...]
    #: per circuit and axle, calipers connected ((pf, pr), (sf, sr))
    wheels: tuple[tuple[int, int], tuple[int, int]]
    notes: list[str] = field(default_factory=list)

    @property
    def has_booster(self) -> bool:
        return self.q[K.B_ON] > 0


def _get(group: SimpleNamespace, name: str, default: float) -> float:
    """A parameter of the set, or the documented default while params.py lacks it."""
    return float(getattr(group, name, default))


def build_model(params: BrakeSystem, config: str | Config = "full") -> Model:
    """The SI parameter vector of ``params`` (effects resolved) in ``config``.

    Effects out of the model have their neutral values here already
    (:func:`brakecalc.effects.resolve`); the two MC-side terms that have no parameter of their
    own in the catalogue (booster jump-in, knee) are switched here the same way.
    """
    config = get_config(config)
    si = resolve(params)
    mc, b, ped, f, r, lines, fluid = (si.master_cylinder, si.booster, si.pedal, si.front,
                                      si.rear, si.lines, si.fluid)
    q = np.zeros(K.NQ)
    A = float(static.piston_area(mc.bore))
    q[K.A_MC] = A
    # dead stroke: the lost stroke of the primary piston (as in static.py), shared by the two
    # ports / centre valves: each chamber closes after half of it
    q[K.node_index(0, K.N_S0)] = q[K.node_index(1, K.N_S0)] = mc.dead_stroke / 2
    q[K.K1], q[K.F1] = mc.primary_spring_rate, mc.primary_spring_preload
    q[K.K2], q[K.F2] = mc.secondary_spring_rate, mc.secondary_spring_preload
    q[K.FS1], q[K.FC1] = mc.primary_stiction, mc.primary_coulomb
    q[K.FS2], q[K.FC2] = mc.secondary_stiction, mc.secondary_coulomb
    q[K.C1] = q[K.C2] = mc.damping
    # end stops: the primary piston bottoms on the secondary when its chamber is emptied, the
    # secondary at the end of the bore (docs/design/numerics.md, "End stops")
    q[K.X1MAX] = _get(mc, "primary_stroke", 18e-3)
    q[K.X2MAX] = _get(mc, "secondary_stroke", 18e-3)
    q[K.KSTOP] = STOP_STIFFNESS
    q[K.KEND] = END_STOP_STIFFNESS
    q[K.P_ATM] = b.atmospheric_pressure
    q[K.P_KNEE] = 1e5  # the seal tables' 1 bar point (static.seal_deformation_loss)

    wheels = config.wheel_counts(lines.split)
    n_connected = sum(wheels[0]) + sum(wheels[1])
    D_in = lines.pipe_outer_diameter - 2 * lines.pipe_wall
    K_pipe = float(static.pipe_loss_coefficient(D_in, lines.pipe_wall, lines.pipe_modulus))
    K_fluid = 1.0 / fluid.bulk_modulus
    for c in range(2):
        base = K.NODE0 + c * K.NODE_LEN
        share = (wheels[c][0] + wheels[c][1]) / 4.0  # of the lines and fluid (as static.py)
        q[base + K.N_K] = (mc.compliance / 2 + K_pipe * lines.pipe_length * share
                           + fluid.volume * share * K_fluid)
        if n_connected == 0:
            # outlets closed at the MC: the fluid in the two chambers only (≈ 5 cm³ each)
            q[base + K.N_K] += 5e-6 * K_fluid
        q[base + K.N_NSEAL] = mc.seal_count / 2
        q[base + K.N_V0], q[base + K.N_RATE] = mc.seal_volume_initial, mc.seal_volume_rate
        q[base + K.N_AIR] = fluid.entrained_air * (share if n_connected else 0.5 / 4)
        for axle, brake in enumerate((f, r)):
            g = 2 * c + axle
            gb = K.GRP0 + g * K.GRP_LEN
            n_cal = wheels[c][axle]
            if n_cal == 0:
                continue
            n_p = n_cal * brake.pistons_per_caliper
            q[gb + K.G_ON] = 1.0
            q[gb + K.G_NA] = n_p * float(static.piston_area(brake.piston_diameter))
            q[gb + K.G_CL] = brake.running_clearance
            # a zero threshold would make the clearance a volume step at 0 bar
            q[gb + K.G_PT] = max(brake.threshold_pressure, 0.05e5)
            q[gb + K.G_CP] = brake.pad_compressibility
            q[gb + K.G_K] = (n_cal * brake.caliper_compliance
                             + lines.hose_expansion * lines.hose_length * n_cal / 4.0)
            q[gb + K.G_NS] = n_p
            q[gb + K.G_V0], q[gb + K.G_RATE] = brake.seal_volume_initial, brake.seal_volume_rate
            # the restriction is per caliper line; n_cal lines in parallel
            q[gb + K.G_R] = _get(lines, "front_restriction" if axle == 0 else "rear_restriction",
                                 0.0) / n_cal
    if config.failed_circuit == "secondary":
        q[K.node_index(1, K.N_FAILED)] = 1.0

    q[K.L_P] = ped.ratio
    q[K.FPS0], q[K.KPS] = ped.return_spring_preload, ped.return_spring_rate
    q[K.KPR] = _get(ped, "pushrod_stiffness", 2e6)

    effects = active(params)
    if config.booster != "absent":
        q[K.B_ON] = 1.0
        q[K.B_B] = b.boost_ratio
        q[K.B_FTH] = b.threshold_force
        q[K.B_FJI] = b.jump_in_pressure * A / mc.efficiency
        q[K.B_BAND] = 0.0
        if q[K.B_FJI] > 0:
            # the band must keep the lap force rising slower than the input (monotone chain)
            q[K.B_BAND] = max(JUMP_IN_BAND * q[K.B_FJI],
                              2.0 * (q[K.B_FJI] / b.boost_ratio - b.threshold_force))
        area = math.pi / 4 * b.diaphragm_diameter ** 2 * b.diaphragm_area_factor
        q[K.B_AD] = area
        depression = b.vacuum if config.booster == "assisting" else 0.0
        q[K.B_KNEE] = 1.0 if (params.effects.booster_knee or depression == 0.0) else 0.0
        # without the knee effect the assist is not capped (a huge cap keeps the code uniform)
        q[K.B_DPMAX] = depression if q[K.B_KNEE] else 1e12
        q[K.B_DPREF] = max(b.vacuum, 1e3)
        q[K.B_FR0], q[K.B_KR] = b.return_spring_preload, b.return_spring_rate
        # the air-valve spring and the rest of the plunger's stiffness act in parallel
        q[K.B_KPL] = b.air_valve_spring_rate + _get(b, "plunger_stiffness", 16000.0)
        q[K.B_SAV] = b.air_valve_clearance
        q[K.B_SVV] = b.vacuum_valve_clearance
        q[K.B_TAUF] = _get(b, "fill_time_constant", 0.035)
        q[K.B_TAUE] = _get(b, "exhaust_time_constant", 0.035)
        q[K.B_SOPEN] = _get(b, "valve_opening_stroke", 0.5e-3)
        q[K.B_KC] = PLUNGER_CONTACT_STIFFNESS
    else:
        q[K.B_KPL] = 1.0  # unused; keeps divisions finite
        q[K.B_SOPEN] = 1.0
    return Model(params, config, si, q, effects, wheels)
