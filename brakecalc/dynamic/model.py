"""The SI parameter vector of the dynamic model: :func:`build_model` and :class:`Model`.

:func:`build_model` turns a parameter set (effects resolved, :func:`brakecalc.effects.resolve`)
and a configuration (:mod:`brakecalc.configs`) into the flat vector ``q`` that the component
equations of :mod:`brakecalc.dynamic._kernels` read, and says which effects are in the model::

    model = build_model(params, "full")
    simulate(model, None, drive)  # a prebuilt model skips this set-up in a fit loop

The model is a chain of lumped components, each a function of the kernels: pedal and pushrod
(``pushrod_force``, ``rod_solve``), vacuum booster (``booster_assist_force``,
``lap_input_force``, ``plunger_stroke``, ``assist_rate``), tandem master cylinder with seal
stick/slip (``primary_spring_force``, ``primary_piston_force``, ``secondary_piston_force``),
two hydraulic circuits with their calipers behind optional line restrictions
(``node_volume``, ``group_volume``, ``circuit_pressure``). The vehicle's deceleration uses the
static module's functions. What the model leaves out, and why, is in
``docs/design/numerics.md``.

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
from brakecalc.reaction_disc import band_of_jump_in, jump_in_of

#: contact stiffness of the rest stops (pistons at rest, the caged primary spring) [N/m]
STOP_STIFFNESS = 1e7
#: contact stiffness of the end stops (primary piston on the secondary, secondary at the end
#: of the bore): ten times the rest stops, about 15 times the stiffness of a closed MC
#: (≈ 6·10⁶ N/m at the pushrod) and 100 times the full system's, so that a pedal force
#: pressing the pistons onto them hardly raises the pressures [N/m]
END_STOP_STIFFNESS = 1e8
#: contact stiffness when the plunger bottoms on the valve body (knee, failed booster) [N/m]
PLUNGER_CONTACT_STIFFNESS = 1e6
#: fluid in each chamber of a master cylinder with its outlets closed (the mc_only rig) [m³]
CLOSED_CHAMBER_FLUID = 5e-6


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
        """The configuration has a booster (assisting or failed) between pushrod and MC."""
        return self.q[K.B_ON] > 0


def build_model(params: BrakeSystem, config: str | Config = "full") -> Model:
    """The SI parameter vector of ``params`` (effects resolved) in ``config``.

    Effects out of the model have their neutral values here already
    (:func:`brakecalc.effects.resolve`); the booster knee, whose depression has no neutral
    value, is switched here: without it the assist is not capped.

    Examples
    --------
    >>> from brakecalc.params import default
    >>> model = build_model(default(), "no_booster")
    >>> model.has_booster, round(model.q[K.A_MC] * 1e6, 1)  # a 20.64 mm bore: 334.6 mm²
    (False, 334.6)
    """
    config = get_config(config)
    si = resolve(params)
    q = np.zeros(K.NQ)
    _master_cylinder(q, si)
    wheels = config.wheel_counts(si.lines.split)
    _circuits(q, si, wheels, config.failed_circuit)
    _pedal(q, si)
    if config.booster != "absent":
        _booster(q, si, config.booster, params.effects.booster_knee)
    else:
        q[K.B_KAV] = q[K.B_KAPP] = 1.0  # unused; keeps divisions finite
        q[K.B_SOPEN] = 1.0
    return Model(params, config, si, q, active(params), wheels)


def _master_cylinder(q: np.ndarray, si: SimpleNamespace) -> None:
    """The master-cylinder block and the hydraulic constants."""
    mc = si.master_cylinder
    q[K.A_MC] = float(static.piston_area(mc.bore))
    q[K.K1], q[K.F1] = mc.primary_spring_rate, mc.primary_spring_preload
    q[K.K2], q[K.F2] = mc.secondary_spring_rate, mc.secondary_spring_preload
    q[K.FS1], q[K.FC1] = mc.primary_stiction, mc.primary_coulomb
    q[K.FS2], q[K.FC2] = mc.secondary_stiction, mc.secondary_coulomb
    q[K.FP1], q[K.FP2] = mc.primary_friction_rate, mc.secondary_friction_rate
    q[K.C1] = q[K.C2] = mc.damping
    # end stops: the primary piston bottoms on the secondary when its chamber is emptied, the
    # secondary at the end of the bore (docs/design/numerics.md, "End stops")
    q[K.X1MAX] = mc.primary_stroke
    q[K.X2MAX] = mc.secondary_stroke
    q[K.KSTOP] = STOP_STIFFNESS
    q[K.KEND] = END_STOP_STIFFNESS
    q[K.P_ATM] = si.booster.atmospheric_pressure
    q[K.P_KNEE] = 1e5  # the seal tables' 1 bar point (static.seal_deformation_loss)


def _circuits(q: np.ndarray, si: SimpleNamespace, wheels, failed_circuit: str | None) -> None:
    """The node block of each circuit and its caliper groups, for the calipers ``wheels``
    connected ((primary front, primary rear), (secondary front, secondary rear))."""
    mc, lines, fluid = si.master_cylinder, si.lines, si.fluid
    n_connected = sum(wheels[0]) + sum(wheels[1])
    D_in = lines.pipe_outer_diameter - 2 * lines.pipe_wall
    K_pipe = float(static.pipe_loss_coefficient(D_in, lines.pipe_wall, lines.pipe_modulus))
    K_fluid = 1.0 / fluid.bulk_modulus
    for c in range(2):
        n = K.node_index(c, 0)
        # the lost stroke of the primary piston (as in static.py) is shared by the two
        # ports / centre valves: each chamber closes after half of it
        q[n + K.N_S0] = mc.dead_stroke / 2
        share = (wheels[c][0] + wheels[c][1]) / 4.0  # of the lines and fluid (as static.py)
        q[n + K.N_K] = (mc.compliance / 2 + K_pipe * lines.pipe_length * share
                        + fluid.volume * share * K_fluid)
        if n_connected == 0:
            # outlets closed at the MC: the fluid in the two chambers only
            q[n + K.N_K] += CLOSED_CHAMBER_FLUID * K_fluid
        q[n + K.N_NSEAL] = mc.seal_count / 2
        q[n + K.N_V0], q[n + K.N_RATE] = mc.seal_volume_initial, mc.seal_volume_rate
        q[n + K.N_AIR] = fluid.entrained_air * (share if n_connected else 0.5 / 4)
        for axle, brake in enumerate((si.front, si.rear)):
            n_cal = wheels[c][axle]
            if n_cal:
                restriction = lines.front_restriction if axle == 0 else lines.rear_restriction
                _caliper_group(q, 2 * c + axle, brake, n_cal, lines, restriction)
    if failed_circuit == "secondary":
        q[K.node_index(1, K.N_FAILED)] = 1.0


def _caliper_group(q: np.ndarray, g: int, brake: SimpleNamespace, n_cal: int,
                   lines: SimpleNamespace, restriction: float) -> None:
    """The block of caliper group g: n_cal calipers of ``brake`` with their hoses."""
    b = K.group_index(g, 0)
    n_p = n_cal * brake.pistons_per_caliper
    q[b + K.G_ON] = 1.0
    q[b + K.G_NA] = n_p * float(static.piston_area(brake.piston_diameter))
    q[b + K.G_CL] = brake.running_clearance
    # a zero threshold would make the clearance a volume step at 0 bar
    q[b + K.G_PT] = max(brake.threshold_pressure, 0.05e5)
    q[b + K.G_CP] = brake.pad_compressibility
    q[b + K.G_K] = (n_cal * brake.caliper_compliance
                       + lines.hose_expansion * lines.hose_length * n_cal / 4.0)
    q[b + K.G_NS] = n_p
    q[b + K.G_V0], q[b + K.G_RATE] = brake.seal_volume_initial, brake.seal_volume_rate
    # the restriction is per caliper line; n_cal lines in parallel
    q[b + K.G_R] = restriction / n_cal


def _pedal(q: np.ndarray, si: SimpleNamespace) -> None:
    """The pedal block."""
    ped = si.pedal
    q[K.L_P] = ped.ratio
    q[K.FPS0], q[K.KPS] = ped.return_spring_preload, ped.return_spring_rate
    q[K.KPR] = ped.pushrod_stiffness
    # η (master_cylinder.efficiency) is "of pedal, booster and MC" (Eq. 3.18): the whole
    # force chain to the MC piston, kept with the pedal's force-chain constants
    q[K.ETA] = si.master_cylinder.efficiency
    q[K.PF0], q[K.PFMU] = ped.friction, ped.friction_share
    q[K.CPD] = ped.damping


def _booster(q: np.ndarray, si: SimpleNamespace, state: str, knee: bool) -> None:
    """The booster block of a booster that is ``state`` ("assisting" or "failed"); ``knee``:
    the booster-knee effect is in the model."""
    b, mc = si.booster, si.master_cylinder
    q[K.B_ON] = 1.0
    q[K.B_B] = b.boost_ratio
    q[K.B_FTH] = b.threshold_force
    start, full = jump_in_of(b)  # the reaction disc meets the plunger
    q[K.B_FJI] = full
    q[K.B_BAND] = band_of_jump_in(start, full, b.boost_ratio, b.threshold_force)
    q[K.B_AD] = math.pi / 4 * b.diaphragm_diameter ** 2 * b.diaphragm_area_factor
    depression = b.vacuum if state == "assisting" else 0.0
    q[K.B_KNEE] = 1.0 if (knee or depression == 0.0) else 0.0
    # without the knee effect the assist is not capped (a huge cap keeps the code uniform)
    q[K.B_DPMAX] = depression if q[K.B_KNEE] else 1e12
    q[K.B_DPREF] = max(b.vacuum, 1e3)
    q[K.B_FR0], q[K.B_KR] = b.return_spring_preload, b.return_spring_rate
    # the valve chain (_kernels.plunger_stroke): air-valve spring, poppet spring until the
    # vacuum valve seats after its clearance, then the poppet's force on the valve body
    k_av, k_vv, s_vv = b.air_valve_spring_rate, b.vacuum_valve_spring_rate, b.vacuum_valve_clearance
    q[K.B_KAV], q[K.B_KAPP] = k_av, k_av + k_vv
    q[K.B_FPP], q[K.B_SVV], q[K.B_SAV] = b.vacuum_valve_spring_preload, s_vv, b.air_valve_clearance
    q[K.B_G0] = b.threshold_force - b.vacuum_valve_spring_preload - (k_av + k_vv) * s_vv
    q[K.B_TAUF] = b.fill_time_constant
    q[K.B_TAUE] = b.exhaust_time_constant
    q[K.B_SOPEN] = b.valve_opening_stroke
    q[K.B_KC] = PLUNGER_CONTACT_STIFFNESS


def pushrod_damping(params: BrakeSystem, config: str | Config = "full",
                    pressure_bar: float = 20.0) -> float:
    r"""Viscous damping at the pushrod [N·s/m] (its force on the primary piston against the
    piston's speed): the master-cylinder pistons' damping and the caliper lines' laminar
    restrictions as one equivalent coefficient.

    .. math:: c = c_1 + c_2 r^2 + A_{mc}^2 \sum_g R_g \left(\phi_g s_{c(g)}\right)^2

    The power a steady apply at pushrod speed v dissipates, over v². The floating piston moves
    at r v, r = C_2 / (C_1 + C_2) the secondary circuit's share of the two circuits'
    compliances C_c (node and calipers, at ``pressure_bar`` [bar]); circuit c takes the flow
    A_mc s_c v (s_1 = 1 - r, s_2 = r) and its caliper group g the share φ_g of it that its
    compliance has, through the group's restriction R_g. This is the single damping
    coefficient the thesis's AMESim rig models fit per configuration (Appendix C: 20, 52, 60 and
    42 N·s/m for the MC alone, one front, one rear, one front and one rear caliper [1]_).

    Examples
    --------
    >>> from brakecalc.params import default
    >>> [round(pushrod_damping(default(), c)) for c in ("mc_only", "mc_front", "mc_rear")]
    [20, 52, 60]
    """
    model = build_model(params, config)
    q = model.q
    p = pressure_bar * 1e5
    circuit, groups = [0.0, 0.0], {}
    for c in range(2):
        if q[K.node_index(c, K.N_FAILED)] > 0.0:
            continue
        circuit[c] = K.node_volume(q, c, p)[1]
        for g in (2 * c, 2 * c + 1):
            if q[K.group_index(g, K.G_ON)] > 0.0:
                groups[g] = K.group_volume(q, g, p)[1]
                circuit[c] += groups[g]
    total = circuit[0] + circuit[1]
    r = circuit[1] / total if total > 0.0 else 0.0
    share = (1.0 - r, r)
    c_eq = q[K.C1] + q[K.C2] * r ** 2
    for g, compliance in groups.items():
        c = g // 2
        phi = compliance / circuit[c]
        c_eq += q[K.A_MC] ** 2 * q[K.group_index(g, K.G_R)] * (phi * share[c]) ** 2
    return float(c_eq)
