"""The time step of the dynamic model: its component equations on flat arrays, compiled by numba.

This module is the one copy of the dynamic model's physics. Each component is a small function
of the parameter vector ``q`` (SI values at the named indices below, filled by
:func:`brakecalc.dynamic.model.build_model`); :func:`evaluate` chains them for a trial state,
and :func:`step` advances the state vector ``s`` by one backward-Euler step with exact seal
stick/slip (``h = 0``: the quasi-static limit). :mod:`brakecalc.dynamic.solver` drives it.

Use::

    from brakecalc.dynamic import _kernels as K
    q = build_model(params, "no_booster").q
    s, s_new = np.zeros(K.NS), np.empty(K.NS)
    K.step(q, s, s_new, 0.0, K.DRIVE_FORCE, 300.0)  # 300 N on the pedal, quasi-static
    s_new[K.S_P1]  # primary chamber pressure [Pa]

Arrays, each with named slots:

``q`` parameters
    one block per component (master cylinder, hydraulic constants, the node of each circuit,
    the caliper group of each circuit and axle, booster, pedal), each with spare slots.
``s`` state
    piston travels, assist pressure, wheel pressures, seal and valve status, and the outputs
    of the step (``S_*``).
the step's work arrays
    ``ctx`` the step's inputs (``CTX_H`` step [s], ``CTX_TARGET`` drive value, ``CTX_DRIVE``);
    ``trial`` the trial status (``TRIAL_SEAL1``, ``TRIAL_SEAL2``: ``SEAL_*``; ``TRIAL_VALVE``:
    ``VALVE_*``); ``z`` the unknowns (``Z_X1``, ``Z_X2``, ``Z_DP``); ``out`` what
    :func:`evaluate` and :func:`_residual` compute (``OUT_*``).

The formulation and its reasons are in ``docs/design/numerics.md``. Set the environment
variable ``BRAKECALC_NO_NUMBA=1`` to run the same code as plain Python.

References
----------
.. [1] H. P. Ho, "The influence of braking system component design parameters on pedal force
   and displacement characteristics", PhD thesis, University of Bradford, 2009.
"""

from __future__ import annotations

import os

import numpy as np

try:  # numba is optional ("fast" extra); the same code runs as plain Python without it
    if os.environ.get("BRAKECALC_NO_NUMBA", "") not in ("", "0"):
        raise ImportError("disabled by BRAKECALC_NO_NUMBA")
    import numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised by the fallback test in a subprocess
    numba = None
    HAVE_NUMBA = False


def _jit(func):
    if HAVE_NUMBA:
        return numba.njit(cache=True, nogil=True)(func)
    return func


def _inline(func):
    """_jit for the small functions of the step's inner loops: numba compiles them into each
    caller, so that they cost no call (a compiled call passes every array as a struct and
    counts its references)."""
    if HAVE_NUMBA:
        return numba.njit(cache=True, nogil=True, inline="always")(func)
    return func


# ---- the parameter vector q: one block per component --------------------------------------
#: tandem master cylinder: area; spring rates and preloads; seal stiction and Coulomb force at
#: zero pressure; damping; the strokes at which the primary bottoms on the secondary and the
#: secondary on the bore's end; the stiffness of the rest stops and of the end stops; the
#: growth of each seal's friction with its chamber's pressure
MC0, MC_LEN = 0, 20
(A_MC, K1, F1, K2, F2, FS1, FC1, FS2, FC2, C1, C2, X1MAX, X2MAX, KSTOP,
 KEND, FP1, FP2) = range(MC0, MC0 + 17)
#: hydraulic constants: atmospheric pressure, the seal tables' knee pressure
HYD0, HYD_LEN = MC0 + MC_LEN, 4
P_ATM, P_KNEE = range(HYD0, HYD0 + 2)
#: the master-cylinder node of circuit c (0 primary, 1 secondary), at NODE0 + c * NODE_LEN:
#: lost stroke of its chamber, circuit failed flag, compliance dV/dp, MC seals, their volume
#: law, entrained air
NODE0, NODE_LEN = HYD0 + HYD_LEN, 10
N_S0, N_FAILED, N_K, N_NSEAL, N_V0, N_RATE, N_AIR = range(7)
#: caliper group g = 2 c + axle (axle 0 front, 1 rear), at GRP0 + g * GRP_LEN: piston area,
#: running clearance and threshold pressure, pad compressibility, caliper and hose compliance,
#: seals and their volume law, line restriction, connected flag
GRP0, GRP_LEN = NODE0 + 2 * NODE_LEN, 12
G_NA, G_CL, G_PT, G_CP, G_K, G_NS, G_V0, G_RATE, G_R, G_ON = range(10)
#: vacuum booster: present flag, boost ratio, threshold force, jump-in force and its contact
#: band, diaphragm area, depression available and knee flag, reference depression, return
#: spring; the valve chain: the plunger springs' net force at rest, their stiffness until the
#: vacuum valve seats (air- and vacuum-valve spring) and after it (air-valve spring), the
#: poppet spring's force at lap, the plunger's stroke to its lap point (the vacuum-valve
#: clearance) and on to its stop (the air-valve clearance), the stop's contact stiffness; fill
#: and exhaust time constants, valve opening stroke
BOOSTER0, BOOSTER_LEN = GRP0 + 4 * GRP_LEN, 30
(B_ON, B_B, B_FTH, B_FJI, B_BAND, B_AD, B_DPMAX, B_KNEE, B_DPREF, B_FR0, B_KR, B_G0, B_KAPP,
 B_KAV, B_FPP, B_SVV, B_SAV, B_KC, B_TAUF, B_TAUE, B_SOPEN) = range(BOOSTER0, BOOSTER0 + 21)
#: pedal: ratio, return spring preload and rate at the pad, pedal and pushrod stiffness, the
#: mechanical efficiency of the force chain to the master-cylinder piston; the friction at the
#: pad and its share of the pedal force (applied by the solver around the kernel:
#: :mod:`brakecalc.dynamic.pedal`); the damping at the pad (in the kernel under force drive,
#: added by the solver under travel drive)
PEDAL0, PEDAL_LEN = BOOSTER0 + BOOSTER_LEN, 10
L_P, FPS0, KPS, KPR, ETA, PF0, PFMU, CPD = range(PEDAL0, PEDAL0 + 8)
NQ = PEDAL0 + PEDAL_LEN

# ---- the state vector s -------------------------------------------------------------------
#: piston travels and assist pressure (the unknowns), wheel pressures of the groups, fluid
#: refilled per circuit, seal status, pushrod travel and force, chamber pressures, plunger
#: stroke, output force, valve mode, Newton iterations of the step
(S_X1, S_X2, S_DP, S_PW0, S_PW1, S_PW2, S_PW3, S_VOFF0, S_VOFF1, S_ST1, S_ST2, S_XIN, S_FIN,
 S_P1, S_P2, S_XREL, S_FOUT, S_VALVE, S_NIT) = range(19)
NS = 19

# ---- the step's work arrays ---------------------------------------------------------------
#: ctx: step [s] (0: quasi-static), drive value (pedal force [N] or travel [m]), drive kind;
#: then the last Newton Jacobian (3×3, row by row), whether it is held, and what it was taken
#: for: the step [s] and the trial status (seal 1, seal 2, valve), see :func:`_newton`
CTX_H, CTX_TARGET, CTX_DRIVE = range(3)
CTX_J = 3
CTX_J_HELD, CTX_J_H, CTX_J_SEAL1, CTX_J_SEAL2, CTX_J_VALVE = range(CTX_J + 9, CTX_J + 14)
NCTX = CTX_J + 14
DRIVE_FORCE, DRIVE_TRAVEL = 0, 1
#: trial (integers): the status of each seal and the booster valve's mode
TRIAL_SEAL1, TRIAL_SEAL2, TRIAL_VALVE = range(3)
NTRIAL = 3
#: a seal is stuck, or slides with its velocity's sign (forward: into the bore)
SEAL_STUCK, SEAL_SLIDING_FORWARD, SEAL_SLIDING_BACK = 0, 1, -1
#: booster valve modes of the quasi-static step (a dynamic step integrates the assist instead)
VALVE_LAPPED = 0  # both valves closed: the assist is held
VALVE_FILLING = 1  # air valve open: the assist rises to the lap point
VALVE_FILLING_GAP = 4  # the same with the reaction disc off the plunger (air gap)
VALVE_EXHAUSTING = -1  # vacuum valve open: the assist falls to the lap point
VALVE_EXHAUSTING_GAP = -2  # the same with the reaction disc off the plunger (air gap)
VALVE_SATURATED = 2  # apply chamber at atmosphere: the knee
VALVE_EMPTY = 3  # apply chamber at the vacuum: no assist
#: z: the unknowns, primary and secondary piston travel [m], assist pressure [Pa]
Z_X1, Z_X2, Z_DP = range(3)
#: out: the residual of z[j] at OUT_R + j, then forces, pressures and strokes at the trial z,
#: and the pressures of the four caliper groups from OUT_PW
OUT_R = 0
(OUT_N1, OUT_N2, OUT_P1, OUT_P2, OUT_F_IN, OUT_X_REL, OUT_X_IN, OUT_F_OUT, OUT_U,
 OUT_PW) = range(3, 13)
NOUT = OUT_PW + 4

#: :func:`_scalar_root` codes: no sign change found, a root, a jump of the law (a port edge)
ROOT_NONE, ROOT_FOUND, AT_JUMP = 0, 1, 2
#: a bracket narrower than this [m or Pa] whose residual is still above JUMP_RESIDUAL [N]
#: has closed on a jump of the law
JUMP_WIDTH = 1e-12
JUMP_RESIDUAL = 1e-6


@_inline
def node_index(c, field):
    """Index in ``q`` of ``field`` (``N_*``) of the MC node of circuit c."""
    return NODE0 + c * NODE_LEN + field


@_inline
def group_index(g, field):
    """Index in ``q`` of ``field`` (``G_*``) of caliper group g = 2 circuit + axle."""
    return GRP0 + g * GRP_LEN + field


# ---- volume laws (Eqs. 3.20-3.27 of [1]_, the losses of brakecalc.static) -----------------
@_jit
def _seal_volume(p, n, v0, rate, p_knee):
    """Volume [m³] that n seals take at pressure p [Pa] and its derivative [m³/Pa]: most of it
    (v0 per seal) by the knee pressure, then ``rate`` (thesis Table C1)."""
    if n == 0.0:
        return 0.0, 0.0
    if p < p_knee:
        return n * v0 * p / p_knee, n * v0 / p_knee
    return n * (v0 + rate * (p - p_knee)), n * rate


@_jit
def node_volume(q, c, p):
    r"""Volume taken at the master-cylinder node of circuit c: MC, pipes, fluid, air, MC seals.

    .. math:: V_n(p) = K_n p + V_{seal}(p)
              + V_{air} \left(1 - \frac{p_{atm}}{p_{atm} + p}\right)

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    c : int
        Circuit, 0 primary, 1 secondary [-]
    p : float
        Pressure at the node [Pa]

    Returns
    -------
    (float, float)
        Volume [m³] and its derivative dV/dp [m³/Pa]

    Examples
    --------
    >>> q = np.zeros(NQ); q[P_ATM], q[P_KNEE] = 1e5, 1e5
    >>> q[node_index(0, N_K)], q[node_index(0, N_AIR)] = 1e-13, 1e-7  # 10 mm³/bar, 100 mm³
    >>> v, dv = node_volume(q, 0, 1e5)  # at 1 bar: 10 mm³ + half of the air
    >>> round(v * 1e9, 6), round(dv * 1e14, 6)  # [mm³], [mm³/bar]: 10 + 100 / 4
    (60.0, 35.0)
    """
    b = node_index(c, 0)
    v = q[b + N_K] * p
    d = q[b + N_K]
    vs, ds = _seal_volume(p, q[b + N_NSEAL], q[b + N_V0], q[b + N_RATE], q[P_KNEE])
    pa = q[P_ATM]
    air = q[b + N_AIR]
    return v + vs + air * (1.0 - pa / (pa + p)), d + ds + air * pa / ((pa + p) * (pa + p))


@_jit
def group_volume(q, g, p):
    r"""Volume taken by caliper group g and its hoses: compliance, pads, clearance, seals.

    .. math:: V_g(p) = (K_g + n A C_{pad}) p + n A s_{cl} \min(p / p_{th}, 1) + V_{seal}(p)

    The pistons take up the running clearance up to the brake's threshold pressure and give
    it back on release (the seals' rollback).

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    g : int
        Caliper group, 2 circuit + axle (axle 0 front, 1 rear) [-]
    p : float
        Wheel pressure [Pa]

    Returns
    -------
    (float, float)
        Volume [m³] and its derivative dV/dp [m³/Pa]

    Examples
    --------
    >>> q = np.zeros(NQ); q[P_KNEE] = 1e5
    >>> q[group_index(0, G_NA)], q[group_index(0, G_CL)], q[group_index(0, G_PT)] = (
    ...     2e-3, 0.15e-3, 0.75e5)
    >>> round(group_volume(q, 0, 2e5)[0] * 1e9, 6)  # the clearance taken up: 20 cm² × 0.15 mm
    300.0
    """
    b = group_index(g, 0)
    na = q[b + G_NA]
    v = q[b + G_K] * p + na * q[b + G_CP] * p
    d = q[b + G_K] + na * q[b + G_CP]
    pt = q[b + G_PT]
    if p < pt:
        v += na * q[b + G_CL] * p / pt
        d += na * q[b + G_CL] / pt
    else:
        v += na * q[b + G_CL]
    vs, ds = _seal_volume(p, q[b + G_NS], q[b + G_V0], q[b + G_RATE], q[P_KNEE])
    return v + vs, d + ds


@_jit
def _wheel_old_volume(q, g, pw_old, h):
    """Volume [m³] group g held before the step, at its pressure pw_old [Pa], where
    :func:`_wheel_pressure` needs it (a line restriction and h > 0), else 0."""
    if q[group_index(g, G_R)] <= 0.0 or h <= 0.0:
        return 0.0
    v, _ = group_volume(q, g, pw_old)
    return v


@_jit
def _wheel_pressure(q, g, p_mc, pw_old, v_old, h):
    """Backward-Euler pressure in group g behind its laminar line restriction R, for the MC
    node at p_mc [Pa] (``V_g(p_w) - V_g(p_w,old) = h (p_mc - p_w) / R``; ``v_old`` is
    :func:`_wheel_old_volume`). Without a restriction, or quasi-statically (h = 0), the wheel
    is at the node pressure.

    Returns ``(p_w, dp_w/dp_mc, V_g(p_w), dV_g/dp_w)``."""
    b = group_index(g, 0)
    R = q[b + G_R]
    if R <= 0.0 or h <= 0.0:
        v, d = group_volume(q, g, p_mc)
        return p_mc, 1.0, v, d
    gam = h / R
    lo, hi = 0.0, max(p_mc, pw_old)
    pw = min(max(pw_old, lo), hi)
    v, d = 0.0, 0.0
    for _ in range(60):
        v, d = group_volume(q, g, pw)
        f = v + gam * pw - v_old - gam * p_mc
        step = f / (d + gam)
        if abs(step) < 1e-6:
            # converged (the laws are piecewise linear: Newton lands on the root exactly);
            # tested before the bracket update, or a zero residual would move the bracket's
            # end onto pw and the guard below would bisect away from the root. The volume
            # and slope are those of the last iterate, moved along its piece
            pw -= step
            v -= d * step
            break
        if f > 0.0:
            hi = pw
        else:
            lo = pw
        new = pw - step
        if new < lo - 1e-6 or new > hi + 1e-6:
            new = 0.5 * (lo + hi)
        else:  # the bounds are inclusive (a rigid group's root is p_mc, or 0): a step past
            new = min(max(new, lo), hi)  # one by rounding only lands on it
        pw = new
    return pw, gam / (d + gam), v, d


@_jit
def circuit_pressure(q, c, D, s, h, out):
    """Pressure at the MC node of circuit c for the displaced fluid volume D [m³].

    Solves V_node(p) + Σ V_group(p_w(p)) = D with p ≥ 0 (Newton with a bisection guard; all
    volume laws increase with pressure), the wheels starting from their pressures in the state
    ``s`` and the node from its chamber's pressure there. Writes the wheel pressures [Pa] into
    ``out[OUT_PW + 2 c + k]`` and returns ``(p, refill)``: ``refill`` > 0 is the volume [m³]
    the reservoir must add past the seal lip when the piston retracts faster than the wheels
    give fluid back (p held at 0).
    """
    g0 = 2 * c
    v_old0 = _wheel_old_volume(q, g0, s[S_PW0 + g0], h)
    v_old1 = _wheel_old_volume(q, g0 + 1, s[S_PW0 + g0 + 1], h)
    # volume taken at p = 0 (wheels draining through their restrictions)
    f0 = -D
    for k in range(2):
        g = g0 + k
        if q[group_index(g, G_ON)] > 0.0:
            pw, _, v, _ = _wheel_pressure(q, g, 0.0, s[S_PW0 + g], v_old0 if k == 0 else v_old1,
                                          h)
            out[OUT_PW + g] = pw
            f0 += v
        else:
            out[OUT_PW + g] = 0.0
    if f0 >= 0.0:
        return 0.0, f0
    lo, hi = 0.0, -1.0
    p = s[S_P1 + c] if s[S_P1 + c] > 0.0 else 1e5
    for _ in range(100):
        vn, dn = node_volume(q, c, p)
        f = vn - D
        dfdp = dn
        for k in range(2):
            g = g0 + k
            if q[group_index(g, G_ON)] > 0.0:
                pw, dpw, v, d = _wheel_pressure(q, g, p, s[S_PW0 + g],
                                                v_old0 if k == 0 else v_old1, h)
                out[OUT_PW + g] = pw
                f += v
                dfdp += d * dpw
        if abs(f) < 1e-16:
            break
        new = p - f / dfdp if dfdp > 0.0 else -1.0
        if abs(new - p) < 1e-4:
            # converged; tested before the guard (see _wheel_pressure)
            p = new
            break
        if f > 0.0:
            hi = p
        else:
            lo = p
        if hi < 0.0:
            if new <= lo:
                new = 2.0 * p
        elif new < lo or new > hi:
            new = 0.5 * (lo + hi)
        p = new
    return p, 0.0


@_inline
def chamber_pressure(q, s, c, stroke, h, out):
    """Pressure [Pa] in the MC chamber of circuit c at its piston stroke [m] (relative to the
    other piston for the primary): 0 while the compensation port (or centre valve) is open
    and with the circuit failed, else :func:`circuit_pressure` of the volume displaced since
    the port closed plus the fluid the reservoir has added (``s[S_VOFF0 + c]``)."""
    b = node_index(c, 0)
    if q[b + N_FAILED] == 0.0 and stroke >= q[b + N_S0]:
        p, _ = circuit_pressure(q, c, q[A_MC] * (stroke - q[b + N_S0]) + s[S_VOFF0 + c], s, h,
                                out)
        return p
    return 0.0


# ---- booster (section 3.2.3 of [1]_) -------------------------------------------------------
@_inline
def booster_assist_force(q, x, dp):
    r"""Force the booster adds on the output rod besides the input force: the assist less the
    diaphragm return spring (massless valve body and diaphragm).

    .. math:: F_{out} - F_{in} = \Delta p \, A_d - (F_{r,0} + k_r \max(x, 0))

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    x : float
        Output-rod (primary piston) travel [m]
    dp : float
        Assist pressure, vacuum-chamber to apply-chamber difference [Pa]

    Returns
    -------
    float
        Assist force less return spring force [N]

    Examples
    --------
    >>> q = np.zeros(NQ); q[B_AD], q[B_FR0], q[B_KR] = 0.047, 200.0, 3456.0
    >>> round(booster_assist_force(q, 0.01, 0.3e5), 2)  # 1410 - 200 - 34.56
    1175.44
    """
    return dp * q[B_AD] - (q[B_FR0] + q[B_KR] * max(x, 0.0))


@_jit
def lap_input_force(q, F_out):
    r"""Input-rod force at which the control valve laps, for an output force.

    .. math:: F_{lap} = \begin{cases} F_{th} & F_{out} \le F_{ji} - b \\
              F_{th} + (\max(F_{th}, F_{ji}/B) - F_{th}) \frac{F_{out} - F_{ji} + b}{b}
              & F_{ji} - b < F_{out} < F_{ji} \\
              \max(F_{th}, F_{out}/B) & F_{out} \ge F_{ji} \end{cases}

    The valve springs give the threshold F_th; the reaction disc gives the plunger F_out / B
    once its rubber has bulged across the plunger air gap, above the jump-in force F_ji
    (thesis Fig 3.10); over the band b below F_ji the rubber comes into contact gradually.
    The inverse of :func:`lapped_output_force`.

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    F_out : float
        Output force [N]

    Returns
    -------
    float
        Input force at lap [N]

    Examples
    --------
    >>> q = np.zeros(NQ); q[B_B], q[B_FTH], q[B_FJI], q[B_BAND] = 6.0, 70.0, 500.0, 50.0
    >>> lap_input_force(q, 300.0), lap_input_force(q, 1200.0)  # before the jump-in; 1200/6
    (70.0, 200.0)
    >>> round(lap_input_force(q, 475.0), 6)  # half-way through the band: (70 + 500/6) / 2
    76.666667
    """
    B, F_th, F_ji = q[B_B], q[B_FTH], q[B_FJI]
    reaction = F_out / B
    if F_ji <= 0.0:
        return max(F_th, reaction)
    band = q[B_BAND]
    lo = F_ji - band
    if F_out <= lo:
        return F_th
    at_ji = max(F_th, F_ji / B)
    if F_out < F_ji:
        return F_th + (at_ji - F_th) * (F_out - lo) / band
    return max(F_th, reaction)


@_jit
def lapped_output_force(q, F_in):
    r"""Output force at which the valve laps, for an input force: the booster characteristic.

    .. math:: F_{out} = \max(F_{ji}, B F_{in}) \quad (F_{in} \ge F_{th})

    with the contact band of :func:`lap_input_force`, whose inverse it is; below the threshold
    it is extended with slope B so that it increases strictly (the valve logic never uses that
    part as a lap point). This is ``brakecalc.static.booster_output_force`` below the knee.

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    F_in : float
        Input-rod force [N]

    Returns
    -------
    float
        Output force at lap [N]

    Examples
    --------
    >>> q = np.zeros(NQ); q[B_B], q[B_FTH], q[B_FJI], q[B_BAND] = 6.0, 70.0, 500.0, 50.0
    >>> lapped_output_force(q, 200.0), round(lapped_output_force(q, 76.666667), 3)
    (1200.0, 475.0)
    """
    B, F_th, F_ji = q[B_B], q[B_FTH], q[B_FJI]
    if F_ji <= 0.0:
        return B * F_in
    band = q[B_BAND]
    lo = F_ji - band
    at_ji = max(F_th, F_ji / B)
    if at_ji <= F_th:
        v_th = max(lo, B * F_th)
        if F_in >= F_th:
            return max(B * F_in, v_th)
        return v_th - B * (F_th - F_in)
    if F_in >= at_ji:
        return B * F_in
    if F_in >= F_th:
        return lo + band * (F_in - F_th) / (at_ji - F_th)
    return lo - B * (F_th - F_in)


@_jit
def plunger_stroke(q, G):
    r"""Plunger stroke relative to the valve body, for the force in the plunger springs.

    .. math:: x_{rel}(G) = \begin{cases}
              (G - G_0) / (k_{av} + k_{vv}) & G_0 < G < F_{th} - F_{pp} \\
              s_{vv} & F_{th} - F_{pp} \le G \le F_{th} \\
              s_{vv} + (G - F_{th}) / k_{av} & F_{th} < G \le F_{th} + k_{av} s_{av} \\
              x_{stop} + (G - G_{stop}) / k_c & \text{beyond}
              \end{cases}

    The valve chain of section 3.2.3.1 of [1]_: the plunger compresses the air-valve (input-
    rod return) spring k_av, and while the poppet follows it to the vacuum seat the poppet's
    spring k_vv pushes it forward; after the vacuum-valve clearance s_vv the poppet seats, its
    force F_pp moves to the valve body and the plunger stands at its lap point while the force
    rises by F_pp to the threshold F_th (both valves closed); beyond it the air valve opens,
    until the plunger stops on the valve body after the air-valve clearance s_av. Below the
    springs' net force at rest G_0 the plunger does not move. On release the same band holds
    the plunger at lap until the force has fallen by F_pp: then it lifts the poppet off the
    vacuum seat. The same law as ``brakecalc.static.plunger_stroke``.

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    G : float
        Force in the plunger springs, ``F_in - lap_input_force(F_out) + F_th`` [N]

    Returns
    -------
    float
        Plunger stroke [m], 0 for G ≤ G_0

    Examples
    --------
    >>> q = np.zeros(NQ); q[B_FTH], q[B_FPP], q[B_SVV], q[B_SAV] = 70.0, 40.0, 3e-3, 5e-3
    >>> q[B_KAV], q[B_KAPP], q[B_KC] = 1500.0, 2500.0, 1e6
    >>> q[B_G0] = 70.0 - 40.0 - 2500.0 * 3e-3  # 22.5 N at rest
    >>> [round(plunger_stroke(q, G) * 1e3, 6) for G in (10.0, 26.25, 50.0, 70.0, 77.5)]
    [0.0, 1.5, 3.0, 3.0, 8.0]
    """
    if G <= q[B_G0]:
        return 0.0
    seat = q[B_FTH] - q[B_FPP]
    if G < seat:
        return (G - q[B_G0]) / q[B_KAPP]
    if G <= q[B_FTH]:
        return q[B_SVV]
    G_stop = q[B_FTH] + q[B_KAV] * q[B_SAV]
    if G <= G_stop:
        return q[B_SVV] + (G - q[B_FTH]) / q[B_KAV]
    return q[B_SVV] + q[B_SAV] + (G - G_stop) / q[B_KC]


@_inline
def valve_travel(q, x_rel):
    """Plunger position beyond its lap point [m] for the plunger stroke x_rel [m]: above 0 the
    air valve opens, below 0 the plunger has lifted the poppet off the vacuum seat."""
    return x_rel - q[B_SVV]


@_jit
def valve_openings(q, u):
    """Air-valve and vacuum-valve openings (0-1) [-] at the plunger position u from the lap
    point [m]: each opens linearly over ``B_SOPEN``, the air valve ahead of the lap point, the
    vacuum valve behind it."""
    s_open = q[B_SOPEN]
    a = min(max(u / s_open, 0.0), 1.0)
    b = min(max(-u / s_open, 0.0), 1.0)
    return a, b


@_jit
def assist_rate(q, u, dp):
    r"""Rate of change of the assist pressure: the apply chamber filling and emptying.

    .. math:: \dot{\Delta p} = a(u) \frac{\Delta p_{max} - \Delta p}{\tau_f}
              - b(u) \frac{\Delta p}{\tau_e}

    a first-order exchange through each valve opening (:func:`valve_openings`); without the
    knee effect the air valve fills at the reference depression's rate, uncapped.

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    u : float
        Plunger position beyond the lap point, :func:`valve_travel` [m]
    dp : float
        Assist pressure [Pa]

    Returns
    -------
    float
        d(Δp)/dt [Pa/s]

    Examples
    --------
    >>> q = np.zeros(NQ); q[B_KNEE], q[B_DPMAX], q[B_TAUF], q[B_TAUE] = 1.0, 0.7e5, 0.035, 0.035
    >>> q[B_SOPEN] = 0.5e-3
    >>> round(assist_rate(q, 1e-3, 0.0) / 1e5, 6)  # air valve wide open, from rest: 20 bar/s
    20.0
    """
    a, b = valve_openings(q, u)
    if q[B_KNEE] > 0.0:
        fill = a * (q[B_DPMAX] - dp) / q[B_TAUF]
    else:
        fill = a * q[B_DPREF] / q[B_TAUF]
    return fill - b * dp / q[B_TAUE]


# ---- pedal and pushrod (Eq. 3.34 of [1]_) -------------------------------------------------
@_inline
def pushrod_force(q, F_pedal, x_in):
    r"""Pushrod force from the pedal force, Eq. 3.34 of [1]_ with the pedal return spring.

    .. math:: F_{in} = L_p \left(F_{pedal} - F_{s,0} - k_s L_p x_{in}\right)

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    F_pedal : float
        Force on the pedal pad [N]
    x_in : float
        Travel of the pushrod's pedal end [m] (the pad travels L_p x_in)

    Returns
    -------
    float
        Pushrod force [N]

    Examples
    --------
    >>> q = np.zeros(NQ); q[L_P], q[KPS] = 2.6, 1500.0
    >>> round(pushrod_force(q, 100.0, 0.02 / 2.6), 6)  # 2.6 × (100 - 1500 × 0.02)
    182.0
    """
    return q[L_P] * (F_pedal - (q[FPS0] + q[KPS] * q[L_P] * x_in))


@_jit
def _rod_residual(q, F_in, x1, D, mode, target, cd, x_old):
    """Residual of the pedal/pushrod chain for a trial pushrod force F_in [N], with the
    plunger stroke and the pushrod position it gives. ``cd`` is the pad damping over the
    step, ``c_pd / h`` [N/m] (0 in the quasi-static limit), ``x_old`` the pushrod position
    before the step [m]: under force drive the damper takes ``cd L_p (x_in - x_old)`` of the
    pad force (backward Euler)."""
    x_rel = 0.0
    if q[B_ON] > 0.0:
        G = F_in - lap_input_force(q, F_in + D) + q[B_FTH]
        x_rel = plunger_stroke(q, G)
    x_in = x1 + x_rel + F_in / q[KPR]
    if mode == DRIVE_TRAVEL:  # the pedal-side pushrod end is at target / L_p
        return x_in - target / q[L_P], x_rel, x_in
    F_pad = target - cd * q[L_P] * (x_in - x_old)
    return F_in - pushrod_force(q, F_pad, x_in), x_rel, x_in


@_jit
def rod_solve(q, x1, D, mode, target, cd, x_old):
    """Pushrod force F_in [N], plunger stroke [m] and pushrod position [m] for the primary
    piston at x1 [m].

    ``D`` is the booster's force on the output rod besides F_in (:func:`booster_assist_force`)
    [N]; ``mode`` is DRIVE_FORCE (``target`` the pedal force [N]) or DRIVE_TRAVEL (the pedal
    travel [m]); ``cd`` and ``x_old``: the pad damper under force drive
    (:func:`_rod_residual`). The residual increases with F_in, so a bracketed secant
    (Illinois) is safe.
    """
    # under force drive the damper acts as a spring cd from x_old: the pad force
    # target + cd L x_old against the return spring's rate plus cd
    T = target + cd * q[L_P] * x_old
    k_s = q[KPS] + cd
    if q[B_ON] <= 0.0:
        # no booster: the chain is linear in F_in (closed form)
        L, kpr = q[L_P], q[KPR]
        if mode == DRIVE_TRAVEL:
            F = kpr * (target / L - x1)
        else:
            F = L * (T - q[FPS0] - k_s * L * x1) / (1.0 + L * L * k_s / kpr)
        F = max(F, 0.0)
        return F, 0.0, x1 + F / kpr
    r0, xr0, xi0 = _rod_residual(q, 0.0, x1, D, mode, target, cd, x_old)
    if r0 >= 0.0:
        return 0.0, xr0, xi0
    lo, r_lo = 0.0, r0
    # an upper bound from the chain without the plunger (its stroke, never negative, only
    # adds travel: x_in >= x1)
    if mode == DRIVE_TRAVEL:
        hi = q[KPR] * (target / q[L_P] - x1) + 1.0
    else:
        hi = q[L_P] * (T - q[FPS0] - k_s * q[L_P] * x1) + 1.0
    hi = max(hi, 1.0)
    r_hi = 0.0
    for _ in range(80):
        r_hi, _, _ = _rod_residual(q, hi, x1, D, mode, target, cd, x_old)
        if r_hi > 0.0:
            break
        lo, r_lo = hi, r_hi
        hi *= 2.0
    F = hi
    side = 0
    for _ in range(200):
        # secant step inside the bracket, bisection when it would leave it
        F = lo - r_lo * (hi - lo) / (r_hi - r_lo)
        if not (lo < F < hi) or (hi - lo) < 1e-9:
            F = 0.5 * (lo + hi)
        r, _, _ = _rod_residual(q, F, x1, D, mode, target, cd, x_old)
        if abs(r) < 1e-12 or (hi - lo) < 1e-10 * (1.0 + hi):
            break
        # Illinois: the end kept twice in a row has its residual halved, so that the secant
        # does not stall on it; halving it at every step would make the secant a bisection
        if r > 0.0:
            hi, r_hi = F, r
            if side == 1:
                r_lo *= 0.5
            side = 1
        else:
            lo, r_lo = F, r
            if side == -1:
                r_hi *= 0.5
            side = -1
    r, x_rel, x_in = _rod_residual(q, F, x1, D, mode, target, cd, x_old)
    return F, x_rel, x_in


# ---- tandem master cylinder (Eqs. 3.1-3.5, 3.35-3.40 of [1]_) -----------------------------
@_inline
def mc_piston_drive(q, F_out):
    r"""Force that drives the primary piston: the booster output (or, without a booster, the
    pushrod force) less the losses of the mechanical efficiency η, Eq. 3.18 of [1]_.

    .. math:: F_{mc} = \eta F_{out}

    The static model's :func:`brakecalc.static.line_pressure` (``p A = η F_out - F_k``);
    the booster's valve laps on F_out itself.

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    F_out : float
        Booster output (or pushrod) force [N]

    Returns
    -------
    float
        Force on the primary piston [N]

    Examples
    --------
    >>> q = np.zeros(NQ); q[ETA] = 0.8
    >>> mc_piston_drive(q, 1000.0)
    800.0
    """
    return q[ETA] * F_out


@_inline
def primary_spring_force(q, s1):
    r"""Force of the primary spring between the pistons, at the primary chamber's stroke.

    .. math:: F_{k1} = F_1 + k_1 s_1 - k_{stop} \max(-s_1, 0) + k_{end} \max(s_1 - s_{1,max}, 0)

    Eq. 3.1 of [1]_; the spring is caged at its installed length (s1 < 0 meets the rest stop:
    its preload cannot push the pistons apart), and with the chamber emptied the primary
    piston bottoms on the secondary one (the end stop).

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    s1 : float
        Primary piston travel relative to the secondary piston [m]

    Returns
    -------
    float
        Spring force [N]

    Examples
    --------
    >>> q = np.zeros(NQ); q[F1], q[K1], q[X1MAX], q[KSTOP], q[KEND] = 70.0, 2400.0, 0.018, 1e7, 1e8
    >>> round(primary_spring_force(q, 8.7e-3), 6)  # 70 + 2400 × 8.7 mm
    90.88
    """
    return q[F1] + q[K1] * s1 - q[KSTOP] * max(-s1, 0.0) + q[KEND] * max(s1 - q[X1MAX], 0.0)


@_inline
def secondary_spring_force(q, s2):
    """Force of the secondary spring [N] at the secondary piston's travel s2 [m]: ``F2 + k2 s2``
    (Eq. 3.4 of [1]_)."""
    return q[F2] + q[K2] * s2


@_inline
def damping_force(c, h, dx):
    """Viscous force [N] of damping c [N·s/m] for the travel dx [m] over the step h [s]
    (backward Euler: velocity dx / h); none in the quasi-static limit (h = 0)."""
    return (c / h if h > 0.0 else 0.0) * dx


@_inline
def primary_piston_force(q, F_out, p1, F_k1, F_d1, x1):
    r"""Net force on the primary piston besides its seal friction, Eq. 3.35 of [1]_ (massless).

    .. math:: N_1 = F_{out} - P_1 A - F_{k1} - F_{d1} + k_{stop} \max(-x_1, 0)

    The seal is stuck while :math:`|N_1| \le F_{s1}` and slides with
    :math:`N_1 = \pm F_{c1}` otherwise (Eqs. 3.6-3.8).

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    F_out : float
        Force driving the piston, :func:`mc_piston_drive` of the booster output [N]
    p1 : float
        Primary chamber pressure [Pa]
    F_k1 : float
        Primary spring force, :func:`primary_spring_force` [N]
    F_d1 : float
        Damping force, :func:`damping_force` [N]
    x1 : float
        Primary piston travel [m] (below 0 it presses on its rest stop)

    Returns
    -------
    float
        Net force [N]

    Examples
    --------
    >>> q = np.zeros(NQ); q[A_MC] = 3.346e-4
    >>> round(primary_piston_force(q, 500.0, 12e5, 90.0, 1.5, 0.01), 2)  # 500-401.52-90-1.5
    6.98
    """
    return F_out - p1 * q[A_MC] - F_k1 - F_d1 + q[KSTOP] * max(-x1, 0.0)


@_inline
def secondary_piston_force(q, p1, p2, F_k1, F_k2, F_d2, x2):
    r"""Net force on the floating secondary piston besides its seal friction (Eq. 3.38 of
    [1]_, with the primary spring).

    .. math:: N_2 = P_1 A + F_{k1} - P_2 A - F_{k2} - F_{d2} + k_{stop} \max(-x_2, 0)
              - k_{end} \max(x_2 - x_{2,max}, 0)

    The primary spring sits between the two pistons and pushes the floating one forward;
    Eq. 3.2 of [1]_ leaves it out, which cannot give the measured P2 > P1 at low force
    (section 4.4.4: ``P2 - P1 = (F_k1 - F_k2 - F_f2) / A``).

    Parameters
    ----------
    q : array
        Parameter vector [SI]
    p1, p2 : float
        Primary and secondary chamber pressures [Pa]
    F_k1, F_k2 : float
        Primary and secondary spring forces [N]
    F_d2 : float
        Damping force, :func:`damping_force` [N]
    x2 : float
        Secondary piston travel [m] (its rest stop below 0, the bore's end at ``X2MAX``)

    Returns
    -------
    float
        Net force [N]

    Examples
    --------
    >>> q = np.zeros(NQ); q[A_MC], q[X2MAX] = 3.346e-4, 0.018
    >>> round(secondary_piston_force(q, 12e5, 12.4e5, 90.0, 60.0, 0.0, 0.005), 3)
    16.616
    """
    return (p1 * q[A_MC] + F_k1 - p2 * q[A_MC] - F_k2 - F_d2 + q[KSTOP] * max(-x2, 0.0)
            - q[KEND] * max(x2 - q[X2MAX], 0.0))


# ---- the equations of one step ------------------------------------------------------------
@_inline
def evaluate(q, s, ctx, z, out):
    """The component chain at the trial unknowns z (state s before the step, inputs ctx):
    writes the piston forces, chamber and wheel pressures, pushrod force and travel, plunger
    stroke and position, and output force into ``out`` (``OUT_N1`` ... ``OUT_PW``)."""
    h = ctx[CTX_H]
    x1, x2, dp = z[Z_X1], z[Z_X2], z[Z_DP]
    booster = q[B_ON] > 0.0
    D = booster_assist_force(q, x1, dp) if booster else 0.0
    cd = q[CPD] / h if h > 0.0 else 0.0  # the pad damper over the step (force drive)
    F_in, x_rel, x_in = rod_solve(q, x1, D, ctx[CTX_DRIVE], ctx[CTX_TARGET], cd, s[S_XIN])
    F_out = F_in + D
    s1, s2 = x1 - x2, x2
    F_mc = mc_piston_drive(q, F_out)
    p1 = chamber_pressure(q, s, 0, s1, h, out)
    p2 = chamber_pressure(q, s, 1, s2, h, out)
    F_k1 = primary_spring_force(q, s1)
    F_k2 = secondary_spring_force(q, s2)
    out[OUT_N1] = primary_piston_force(q, F_mc, p1, F_k1,
                                       damping_force(q[C1], h, x1 - s[S_X1]), x1)
    out[OUT_N2] = secondary_piston_force(q, p1, p2, F_k1, F_k2,
                                         damping_force(q[C2], h, x2 - s[S_X2]), x2)
    out[OUT_P1], out[OUT_P2] = p1, p2
    out[OUT_F_IN], out[OUT_X_REL], out[OUT_X_IN], out[OUT_F_OUT] = F_in, x_rel, x_in, F_out
    out[OUT_U] = valve_travel(q, x_rel) if booster else 0.0


@_inline
def seal_friction(F_0, rate, p):
    r"""Friction of a master-cylinder seal [N] at its chamber's pressure p [Pa].

    .. math:: F(p) = F_0 + f_p \max(p, 0)

    The cup seal's lip is pressed on the bore by the pressure behind it, so its friction grows
    with the pressure (thesis conclusion v, [1]_; the STMC rig's P2 - P1 narrowing with force,
    Fig 6.7): ``F_0`` [N] the friction at rest (stiction or Coulomb), ``rate`` f_p [N/Pa].

    Examples
    --------
    >>> seal_friction(38.0, 1.2e-5, 50e5)  # 1.2 N/bar at 50 bar: 60 N more
    98.0
    """
    return F_0 + rate * max(p, 0.0)


@_inline
def _seal_residual(status, dx, N, F_c):
    """A stuck piston does not move; a sliding one carries the Coulomb force [N or m]."""
    return dx if status == SEAL_STUCK else N - status * F_c


@_inline
def _assist_residual(q, s, h, valve, dp, out):
    """Residual of the assist pressure: backward Euler of :func:`assist_rate` in a dynamic
    step; in the quasi-static one, the condition of the valve mode [kPa or N]."""
    u, F_in, F_out = out[OUT_U], out[OUT_F_IN], out[OUT_F_OUT]
    if h > 0.0:
        return (dp - s[S_DP] - h * assist_rate(q, u, dp)) / 1e3
    if valve == VALVE_LAPPED:
        return (dp - s[S_DP]) / 1e3
    if valve == VALVE_FILLING:  # the assist rises until the plunger is back at the lap point
        return F_out - lapped_output_force(q, F_in)
    if valve == VALVE_FILLING_GAP:
        # the rubber is off the plunger: the air valve closes when the input has fallen back
        # to the valve springs' force at lap (the plunger springs' force G at F_th); written
        # with lap_input_force, so that it is the lap on the disc too once the output has
        # reached the jump-in
        return lap_input_force(q, F_out) - F_in
    if valve == VALVE_EXHAUSTING:  # the assist falls until the vacuum valve closes again:
        # the plunger back on the poppet at lap, the pedal side short of the lap by F_pp
        return F_out - lapped_output_force(q, F_in + q[B_FPP])
    if valve == VALVE_EXHAUSTING_GAP:
        # the rubber has left the plunger (air gap): only the pedal-side forces move the
        # plunger, so the lap is written in its stroke (the poppet's seat at u = 0)
        return u * q[B_KAPP]
    if valve == VALVE_SATURATED:
        return (dp - q[B_DPMAX]) / 1e3
    return dp / 1e3


@_jit
def _residual(q, s, ctx, trial, z, out):
    """:func:`evaluate`, and the residuals of the two pistons and the assist pressure for the
    trial status into ``out[OUT_R + j]``."""
    evaluate(q, s, ctx, z, out)
    out[OUT_R + Z_X1] = _seal_residual(trial[TRIAL_SEAL1], z[Z_X1] - s[S_X1], out[OUT_N1],
                                       seal_friction(q[FC1], q[FP1], out[OUT_P1]))
    out[OUT_R + Z_X2] = _seal_residual(trial[TRIAL_SEAL2], z[Z_X2] - s[S_X2], out[OUT_N2],
                                       seal_friction(q[FC2], q[FP2], out[OUT_P2]))
    if q[B_ON] > 0.0:
        out[OUT_R + Z_DP] = _assist_residual(q, s, ctx[CTX_H], trial[TRIAL_VALVE], z[Z_DP], out)
    else:
        out[OUT_R + Z_DP] = z[Z_DP]


@_inline
def _residual_norm(out):
    return abs(out[OUT_R]) + abs(out[OUT_R + 1]) + abs(out[OUT_R + 2])


# ---- solving one trial status -------------------------------------------------------------
#: a chord step (the held Jacobian) must shrink the residual norm to this share of itself,
#: else the next iteration takes a fresh Jacobian [-]
CHORD_CONTRACTION = 0.1


@_jit
def _solve3(J, r):
    """Solve J dz = -r (3×3, Gaussian elimination with partial pivoting); NaN if singular."""
    M = np.empty((3, 4))
    for i in range(3):
        for j in range(3):
            M[i, j] = J[i, j]
        M[i, 3] = -r[i]
    for k in range(3):
        piv = k
        for i in range(k + 1, 3):
            if abs(M[i, k]) > abs(M[piv, k]):
                piv = i
        if abs(M[piv, k]) < 1e-300:
            return np.array([np.nan, np.nan, np.nan])
        if piv != k:
            for j in range(4):
                M[k, j], M[piv, j] = M[piv, j], M[k, j]
        for i in range(k + 1, 3):
            f = M[i, k] / M[k, k]
            for j in range(k, 4):
                M[i, j] -= f * M[k, j]
    dz = np.empty(3)
    for i in range(2, -1, -1):
        acc = M[i, 3]
        for j in range(i + 1, 3):
            acc -= M[i, j] * dz[j]
        dz[i] = acc / M[i, i]
    return dz


@_inline
def _held_jacobian_fits(ctx, trial):
    """Whether ctx holds a Jacobian taken at this step size (to rounding: a record's times
    differ by their rounding) and trial status. Never in a quasi-static run: its points lie
    far apart, across the kinks of the laws that a time step smooths, and a held Jacobian
    there sends Newton more often to the slow fallback than it saves."""
    return (ctx[CTX_H] > 0.0 and ctx[CTX_J_HELD] > 0.0
            and abs(ctx[CTX_J_H] - ctx[CTX_H]) <= 1e-6 * ctx[CTX_H]
            and ctx[CTX_J_SEAL1] == trial[TRIAL_SEAL1]
            and ctx[CTX_J_SEAL2] == trial[TRIAL_SEAL2]
            and ctx[CTX_J_VALVE] == trial[TRIAL_VALVE])


@_jit
def _newton(q, s, ctx, trial, z, out):
    """Newton iterations on z: (iterations, converged).

    The Jacobian is taken by finite differences (three more residuals) and kept in ``ctx``
    with the step size and trial status it belongs to; the next solve of the same kind
    (usually the next step's: the laws change little in a millisecond) starts with it, a
    chord step, and takes a fresh one as soon as that step needs backtracking or contracts the
    residual by less than :data:`CHORD_CONTRACTION`. Only the path changes, not the solution:
    the convergence test is the same."""
    J = np.empty((3, 3))
    r = np.empty(3)
    probe = np.empty(NOUT)
    steps = np.array([1e-9, 1e-9, 1.0])
    booster = q[B_ON] > 0.0
    held = _held_jacobian_fits(ctx, trial)
    _residual(q, s, ctx, trial, z, out)
    for it in range(40):
        r[0], r[1], r[2] = out[OUT_R], out[OUT_R + 1], out[OUT_R + 2]
        norm = abs(r[0]) + abs(r[1]) + abs(r[2])
        if norm < 1e-7:
            return it, True
        if held:
            for i in range(3):
                for j in range(3):
                    J[i, j] = ctx[CTX_J + 3 * i + j]
        else:
            for j in range(3):
                if j == Z_DP and not booster:  # the residual is Δp itself: a unit column
                    J[0, 2], J[1, 2], J[2, 2] = 0.0, 0.0, 1.0
                    continue
                zj = z[j]
                z[j] = zj + steps[j]
                _residual(q, s, ctx, trial, z, probe)
                z[j] = zj
                for i in range(3):
                    J[i, j] = (probe[OUT_R + i] - r[i]) / steps[j]
            for i in range(3):
                for j in range(3):
                    ctx[CTX_J + 3 * i + j] = J[i, j]
            ctx[CTX_J_HELD], ctx[CTX_J_H] = 1.0, ctx[CTX_H]
            ctx[CTX_J_SEAL1], ctx[CTX_J_SEAL2] = trial[TRIAL_SEAL1], trial[TRIAL_SEAL2]
            ctx[CTX_J_VALVE] = trial[TRIAL_VALVE]
        dz = _solve3(J, r)
        if not np.isfinite(dz[0]):
            if held:  # a held Jacobian that no longer solves: take a fresh one
                held = False
                continue
            break
        if abs(dz[0]) < 1e-13 and abs(dz[1]) < 1e-13 and abs(dz[2]) < 1e-6:
            if held:  # judged with the exact slope only
                held = False
                continue
            # at a kink (an end stop, a port edge) the residual may not fall below the
            # tolerance although the state no longer moves: that is converged
            z += dz
            _residual(q, s, ctx, trial, z, out)
            return it + 1, _residual_norm(out) < 1e-2
        # backtracking: the laws are monotone but kinked (ports, stops, clearances)
        lam = 1.0
        z0 = z.copy()
        for _ in range(12):
            z[:] = z0 + lam * dz
            _residual(q, s, ctx, trial, z, out)
            if _residual_norm(out) < norm or lam < 1e-3:
                break
            lam *= 0.5
        if held and (lam < 1.0 or _residual_norm(out) > CHORD_CONTRACTION * norm):
            held = False
    _residual(q, s, ctx, trial, z, out)
    # Newton can cycle between the sides of several kinks at once (pistons at rest on their
    # stops); a force error of 0.01 N (3e-4 bar on the MC piston) is accepted there
    return 40, _residual_norm(out) < 1e-2


@_jit
def _scalar_root(q, s, ctx, trial, z, out, j, lo_hint, hi_hint, inner):
    """Bracketed secant/bisection on z[j] so that its residual ``out[OUT_R + j]`` is zero.

    With ``inner`` the secondary piston is re-solved (to its own equilibrium) at every trial
    of the primary one: the nested, monotone structure that makes the fallback safe.

    Returns ROOT_NONE if no sign change was found, ROOT_FOUND at a root, and AT_JUMP where
    the residual changes sign across a jump of the law: the compensation port (or centre
    valve) edge, where the chamber pressure switches between the reservoir's and that of the
    closed circuit. A monotone law with a jump is set-valued there (like an end stop), so the
    piston resting on the edge with the port throttling is the solution, not a failure; the
    state is left on the side with the smaller residual. With ``inner``, AT_JUMP also where
    the secondary piston ended on such an edge at the primary's root.
    """
    inner_code = np.ones(1, dtype=np.int64)  # the secondary's code at the last trial

    def res(val):
        z[j] = val
        if inner:
            inner_code[0] = _solve_secondary(q, s, ctx, trial, z, out)
        _residual(q, s, ctx, trial, z, out)
        return out[OUT_R + j]

    lo, hi = lo_hint, hi_hint
    r_lo, r_hi = res(lo), res(hi)
    width = hi - lo
    for _ in range(60):  # expand until the residual changes sign (all laws are monotone)
        if r_lo * r_hi <= 0.0:
            break
        width *= 2.0
        if abs(r_lo) < abs(r_hi):
            lo -= width
            r_lo = res(lo)
        else:
            hi += width
            r_hi = res(hi)
    if r_lo * r_hi > 0.0:
        return ROOT_NONE
    x = lo
    side = 0
    for _ in range(200):
        x = lo - r_lo * (hi - lo) / (r_hi - r_lo) if r_hi != r_lo else 0.5 * (lo + hi)
        if not (lo < x < hi):
            x = 0.5 * (lo + hi)
        r = res(x)
        if r == 0.0 or (hi - lo) < 1e-14 * (1.0 + abs(x)):
            break
        if (r < 0.0) == (r_lo < 0.0):
            lo, r_lo = x, r
            if side == -1:
                r_hi *= 0.5
            side = -1
        else:
            hi, r_hi = x, r
            if side == 1:
                r_lo *= 0.5
            side = 1
    r = res(x)
    if abs(r) < JUMP_RESIDUAL or (hi - lo) > JUMP_WIDTH:
        # a root of this piston; the inner one may have ended on a port edge there
        return AT_JUMP if inner_code[0] == AT_JUMP else ROOT_FOUND
    # the bracket has closed on a jump of the residual: stay on its smaller side
    r_lo, r_hi = res(lo), res(hi)
    res(lo if abs(r_lo) <= abs(r_hi) else hi)
    return AT_JUMP


@_jit
def _solve_secondary(q, s, ctx, trial, z, out):
    """Secondary piston for the given primary one; the code of :func:`_scalar_root`."""
    if trial[TRIAL_SEAL2] == SEAL_STUCK:
        z[Z_X2] = s[S_X2]
        return ROOT_FOUND
    return _scalar_root(q, s, ctx, trial, z, out, Z_X2, z[Z_X2] - 1e-4, z[Z_X2] + 1e-4, False)


@_jit
def _solve_mechanics(q, s, ctx, trial, z, out):
    """Pistons for a fixed assist pressure z[Z_DP], by nested monotone scalar solves; the
    code of :func:`_scalar_root`."""
    if trial[TRIAL_SEAL1] == SEAL_STUCK:
        z[Z_X1] = s[S_X1]
        code = _solve_secondary(q, s, ctx, trial, z, out)
    else:
        code = _scalar_root(q, s, ctx, trial, z, out, Z_X1, z[Z_X1] - 1e-4, z[Z_X1] + 1e-4,
                            True)
    _residual(q, s, ctx, trial, z, out)
    return code


@_inline
def _mech_ok(code, out):
    """Converged pistons: small force residuals, or a piston resting on a port edge."""
    return code == AT_JUMP or (code > 0 and abs(out[OUT_R]) + abs(out[OUT_R + 1]) < 1e-2)


@_jit
def _lapping_assist(q, s, ctx, trial, z, out):
    """The quasi-static assist pressure that laps an open valve, by a bracketed secant
    (Illinois) between the pressure before the step and the end of the valve's range, the
    pistons solved at every trial; the residual is monotone in the pressure, and the bracket
    is kept, so it converges where bisection would, in fewer trials (each a nested solve)."""
    if trial[TRIAL_VALVE] == VALVE_FILLING or trial[TRIAL_VALVE] == VALVE_FILLING_GAP:
        lo, hi = s[S_DP], q[B_DPMAX]
    else:
        lo, hi = 0.0, s[S_DP]
    if hi > 1e11:
        hi = max(lo, 1e5) * 10.0
    r = np.empty(2)
    for k in range(2):
        z[Z_DP] = lo if k == 0 else hi
        _solve_mechanics(q, s, ctx, trial, z, out)
        r[k] = out[OUT_R + Z_DP]
    if r[0] * r[1] > 0.0:
        z[Z_DP] = lo if abs(r[0]) < abs(r[1]) else hi
        return
    side = 0
    for _ in range(80):
        x = lo - r[0] * (hi - lo) / (r[1] - r[0]) if r[1] != r[0] else 0.5 * (lo + hi)
        if not (lo < x < hi):
            x = 0.5 * (lo + hi)
        z[Z_DP] = x
        _solve_mechanics(q, s, ctx, trial, z, out)
        rx = out[OUT_R + Z_DP]
        # a zero residual goes with the end it shares a sign class with, as in a bisection:
        # where the residual is zero over a band (the valve lapped), the solve ends at the
        # band's edge, not inside it (there the secant falls back to halving)
        if (rx < 0.0) == (r[0] < 0.0):
            lo, r[0] = x, rx
            if side == -1:
                r[1] *= 0.5
            side = -1
        else:
            hi, r[1] = x, rx
            if side == 1:
                r[0] *= 0.5
            side = 1
        if hi - lo < 1e-4:
            break


@_jit
def _nested_assist(q, s, ctx, trial, z, out):
    """The assist pressure of a dynamic step by a bracketed bisection of its residual, the
    pistons solved at every trial (the nested structure of :func:`_lapping_assist`); True if
    it converged."""
    lo, hi = s[S_DP] - 1e3, s[S_DP] + 1e3
    r = np.empty(2)
    for k in range(2):
        z[Z_DP] = lo if k == 0 else hi
        if _solve_mechanics(q, s, ctx, trial, z, out) == ROOT_NONE:
            return False
        r[k] = out[OUT_R + Z_DP]
    for _ in range(40):  # expand towards the smaller residual until it changes sign
        if r[0] * r[1] <= 0.0:
            break
        width = hi - lo
        k = 0 if abs(r[0]) < abs(r[1]) else 1
        if k == 0:
            lo -= width
        else:
            hi += width
        z[Z_DP] = lo if k == 0 else hi
        if _solve_mechanics(q, s, ctx, trial, z, out) == ROOT_NONE:
            return False
        r[k] = out[OUT_R + Z_DP]
    if r[0] * r[1] > 0.0:
        return False
    for _ in range(100):
        z[Z_DP] = 0.5 * (lo + hi)
        if _solve_mechanics(q, s, ctx, trial, z, out) == ROOT_NONE:
            return False
        if (out[OUT_R + Z_DP] < 0.0) == (r[0] < 0.0):
            lo = z[Z_DP]
        else:
            hi = z[Z_DP]
        if hi - lo < 1e-6:
            break
    code = _solve_mechanics(q, s, ctx, trial, z, out)
    return _mech_ok(code, out) and abs(out[OUT_R + Z_DP]) < 1e-2


@_jit
def _fallback(q, s, ctx, trial, z, out):
    """Slow but safe solve of a trial status where Newton failed (large jumps across kinks);
    True if it converged."""
    z[Z_X1], z[Z_X2], z[Z_DP] = s[S_X1], s[S_X2], s[S_DP]
    if q[B_ON] <= 0.0:
        z[Z_DP] = 0.0
        return _mech_ok(_solve_mechanics(q, s, ctx, trial, z, out), out)
    if ctx[CTX_H] > 0.0:
        # Gauss-Seidel between the pistons and the chamber (weakly coupled over one step)
        for _ in range(100):
            if _solve_mechanics(q, s, ctx, trial, z, out) == ROOT_NONE:
                return False
            old = z[Z_DP]
            if _scalar_root(q, s, ctx, trial, z, out, Z_DP, max(old - 1e3, 0.0), old + 1e3,
                            False) == ROOT_NONE:
                return False
            if abs(z[Z_DP] - old) < 1e-6:
                break
        code = _solve_mechanics(q, s, ctx, trial, z, out)
        if _mech_ok(code, out) and abs(out[OUT_R + Z_DP]) < 1e-2:
            return True
        # strongly coupled (a piston on its end stop under a fast valve): Gauss-Seidel
        # oscillates; the assist residual with the pistons solved is monotone
        return _nested_assist(q, s, ctx, trial, z, out)
    valve = trial[TRIAL_VALVE]
    if valve == VALVE_LAPPED:
        z[Z_DP] = s[S_DP]
    elif valve == VALVE_SATURATED:
        z[Z_DP] = q[B_DPMAX]
    elif valve == VALVE_EMPTY:
        z[Z_DP] = 0.0
    else:
        _lapping_assist(q, s, ctx, trial, z, out)
        return _mech_ok(_solve_mechanics(q, s, ctx, trial, z, out), out)
    code = _solve_mechanics(q, s, ctx, trial, z, out)
    return _mech_ok(code, out) and abs(out[OUT_R + Z_DP]) < 1e-2


# ---- the step: return mapping over the trial status ---------------------------------------
@_inline
def _seal_status(status, N, F_s, dx):
    """Return mapping of one seal: a stuck seal breaks away once the force on it exceeds the
    stiction force F_s [N]; a sliding one sticks when its travel dx [m] would change sign."""
    if status == SEAL_STUCK:
        if abs(N) > F_s + 1e-6:
            return SEAL_SLIDING_FORWARD if N > 0.0 else SEAL_SLIDING_BACK
        return SEAL_STUCK
    if status * dx <= 0.0:
        return SEAL_STUCK
    return status


@_inline
def _update_seals(q, s, z, out, trial):
    """The seals' status for the solved trial; True if either changed."""
    st1 = _seal_status(trial[TRIAL_SEAL1], out[OUT_N1],
                       seal_friction(q[FS1], q[FP1], out[OUT_P1]), z[Z_X1] - s[S_X1])
    st2 = _seal_status(trial[TRIAL_SEAL2], out[OUT_N2],
                       seal_friction(q[FS2], q[FP2], out[OUT_P2]), z[Z_X2] - s[S_X2])
    changed = st1 != trial[TRIAL_SEAL1] or st2 != trial[TRIAL_SEAL2]
    trial[TRIAL_SEAL1], trial[TRIAL_SEAL2] = st1, st2
    return changed


@_inline
def _valve_transition(q, s, z, out, valve):
    """The quasi-static booster valve's next mode, from the solved trial in mode ``valve``:
    the plunger position opens a valve, the assist reaching its bound or turning closes it."""
    dp, dp_old, dp_max, u = z[Z_DP], s[S_DP], q[B_DPMAX], out[OUT_U]
    if valve == VALVE_LAPPED:
        if u > 1e-12 and dp_old < dp_max:
            return VALVE_FILLING
        if u < -1e-12 and dp_old > 0.0:
            return VALVE_EXHAUSTING
    elif valve == VALVE_FILLING:
        if out[OUT_F_IN] < q[B_FTH] - 0.05:
            # no lap point on the reaction disc: the output moving forward lowers the input
            # (a stiff pedal return spring) below the threshold before the rubber meets the
            # plunger
            return VALVE_FILLING_GAP
        if dp > dp_max:
            return VALVE_SATURATED
        if dp < dp_old:
            return VALVE_LAPPED
    elif valve == VALVE_FILLING_GAP:
        if dp > dp_max:
            return VALVE_SATURATED
        if dp < dp_old:
            return VALVE_LAPPED
    elif valve == VALVE_EXHAUSTING:
        if dp < 0.0:
            return VALVE_EMPTY
        if out[OUT_F_IN] + q[B_FPP] < q[B_FTH] - 0.05:
            # no lap point on the reaction disc: the output falls below the jump-in
            return VALVE_EXHAUSTING_GAP
        if dp > dp_old:
            return VALVE_LAPPED
    elif valve == VALVE_EXHAUSTING_GAP:
        if dp < 0.0:
            return VALVE_EMPTY
        if dp > dp_old:
            return VALVE_LAPPED
        if out[OUT_F_IN] + q[B_FPP] > q[B_FTH] + 0.05:
            return VALVE_EXHAUSTING
    elif valve == VALVE_SATURATED:
        if u < 0.0:
            return VALVE_LAPPED if dp_old >= dp_max else VALVE_FILLING
    elif valve == VALVE_EMPTY:
        if dp_old <= 0.0:
            if u > -1e-6:
                return VALVE_LAPPED
        elif u > 1e-6:
            # emptied in this step past the lap point: the vacuum valve closes on the way down
            # (lapped would hold the assist from before the step)
            return VALVE_EXHAUSTING_GAP
    return valve


@_inline
def _relax_status(trial):
    """A trial status without a solution: the next one to try, or False if none is left.

    Nothing on the pedal side closing the vacuum valve means the chamber empties; a sliding
    seal without a solution is, in practice, a piston arriving at its stop or a port edge, so
    it is tried stuck (the return mapping breaks it away again if the force on it exceeds
    stiction; a cycle ends in an honest failure)."""
    if trial[TRIAL_VALVE] == VALVE_EXHAUSTING_GAP:
        trial[TRIAL_VALVE] = VALVE_EMPTY
        return True
    if trial[TRIAL_SEAL2] != SEAL_STUCK:
        trial[TRIAL_SEAL2] = SEAL_STUCK
        return True
    if trial[TRIAL_SEAL1] != SEAL_STUCK:
        trial[TRIAL_SEAL1] = SEAL_STUCK
        return True
    return False


@_inline
def _return_mapping(q, s, ctx, trial, z, out):
    """Solve the step for a trial status and switch the status until it is consistent.

    Returns the Newton iterations (a fallback solve counts 100), or -1 if no consistent
    status was found."""
    valve_logic = ctx[CTX_H] <= 0.0 and q[B_ON] > 0.0
    total = 0
    for _ in range(16):
        z[Z_X1], z[Z_X2], z[Z_DP] = s[S_X1], s[S_X2], s[S_DP]
        its, conv = _newton(q, s, ctx, trial, z, out)
        total += its
        if not conv:
            conv = _fallback(q, s, ctx, trial, z, out)
            total += 100
        if not conv:
            if _relax_status(trial):
                continue
            return -1
        changed = _update_seals(q, s, z, out, trial)
        if valve_logic:
            valve = _valve_transition(q, s, z, out, trial[TRIAL_VALVE])
            if valve != trial[TRIAL_VALVE]:
                trial[TRIAL_VALVE] = valve
                changed = True
        if not changed:
            return total
    return -1


@_inline
def _store_state(s, s_new, trial, z, out, total):
    """The solved step's unknowns, status and outputs into s_new (the rest as in s)."""
    s_new[:] = s
    s_new[S_X1], s_new[S_X2], s_new[S_DP] = z[Z_X1], z[Z_X2], z[Z_DP]
    s_new[S_ST1], s_new[S_ST2] = trial[TRIAL_SEAL1], trial[TRIAL_SEAL2]
    s_new[S_VALVE] = trial[TRIAL_VALVE]
    s_new[S_FIN], s_new[S_XREL] = out[OUT_F_IN], out[OUT_X_REL]
    s_new[S_XIN], s_new[S_FOUT] = out[OUT_X_IN], out[OUT_F_OUT]
    s_new[S_P1], s_new[S_P2] = out[OUT_P1], out[OUT_P2]
    s_new[S_NIT] = total


@_inline
def _update_fluid(q, s, s_new, ctx, z, out):
    """The wheel pressures and the fluid content of each circuit after the step.

    A closed chamber keeps what the reservoir has refilled; while its port is open, the MC
    node is at reservoir pressure and the wheels drain into it, and the fluid still in the
    wheels is the circuit's content when the port closes again."""
    h = ctx[CTX_H]
    x1, x2 = z[Z_X1], z[Z_X2]
    for c in range(2):
        pw = S_PW0 + 2 * c
        voff = S_VOFF0 + c
        stroke = x1 - x2 if c == 0 else x2
        if q[node_index(c, N_FAILED)] > 0.0:
            s_new[pw], s_new[pw + 1], s_new[voff] = 0.0, 0.0, 0.0
            continue
        s0 = q[node_index(c, N_S0)]
        if stroke >= s0:
            _, refill = circuit_pressure(q, c, q[A_MC] * (stroke - s0) + s[voff], s, h, out)
            s_new[pw], s_new[pw + 1] = out[OUT_PW + 2 * c], out[OUT_PW + 2 * c + 1]
            s_new[voff] = s[voff] + refill
            continue
        content = 0.0
        for k in range(2):
            g = 2 * c + k
            if q[group_index(g, G_ON)] > 0.0:
                p_w, _, v, _ = _wheel_pressure(q, g, 0.0, s[pw + k],
                                               _wheel_old_volume(q, g, s[pw + k], h), h)
                s_new[pw + k] = p_w
                content += v
            else:
                s_new[pw + k] = 0.0
        s_new[voff] = content


@_inline
def work_arrays(mode):
    """The step's work arrays ``(ctx, trial, z, out)`` for a drive of kind ``mode``
    (DRIVE_FORCE or DRIVE_TRAVEL); the step size and drive value are set per step."""
    ctx = np.zeros(NCTX)
    ctx[CTX_DRIVE] = mode
    return ctx, np.zeros(NTRIAL, dtype=np.int64), np.empty(3), np.empty(NOUT)


@_inline
def _advance(q, s, s_new, ctx, trial, z, out):
    """One step from s into s_new with the inputs ctx; Newton iterations, or -1."""
    trial[TRIAL_SEAL1], trial[TRIAL_SEAL2] = int(s[S_ST1]), int(s[S_ST2])
    trial[TRIAL_VALVE] = int(s[S_VALVE]) if ctx[CTX_H] <= 0.0 else VALVE_LAPPED
    total = _return_mapping(q, s, ctx, trial, z, out)
    if total < 0:
        return -1
    _store_state(s, s_new, trial, z, out, total)
    _update_fluid(q, s, s_new, ctx, z, out)
    return total


@_jit
def step(q, s, s_new, h, mode, target):
    """Advance the state ``s`` by one step of ``h`` [s] (``h = 0``: quasi-static) into s_new.

    ``mode`` is DRIVE_FORCE (``target`` the pedal force [N]) or DRIVE_TRAVEL (the pedal
    travel [m]). Returns the number of Newton iterations, or -1 if the step did not converge.
    """
    ctx, trial, z, out = work_arrays(mode)
    ctx[CTX_H], ctx[CTX_TARGET] = h, target
    return _advance(q, s, s_new, ctx, trial, z, out)


@_jit
def run(q, s0, times, mode, targets, h_qs_flag, states):
    """Integrate from ``s0`` over ``times`` [s] (the step is the difference of the times, or
    quasi-static if ``h_qs_flag``) with the drive ``targets`` of kind ``mode``.

    ``states`` (len(times) × NS) receives the state after each time; returns the index of the
    first failed step, or -1 if all converged.
    """
    s = s0.copy()
    s_new = np.empty_like(s)
    ctx, trial, z, out = work_arrays(mode)
    states[0, :] = s
    for i in range(1, len(times)):
        ctx[CTX_H] = 0.0 if h_qs_flag else times[i] - times[i - 1]
        ctx[CTX_TARGET] = targets[i]
        if _advance(q, s, s_new, ctx, trial, z, out) < 0:
            return i
        s[:] = s_new
        states[i, :] = s
    return -1
