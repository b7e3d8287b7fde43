"""The time-step kernel of the production formulation (numba-compiled when available).

Everything here works on flat float arrays so that numba can compile it: ``q`` holds the SI
parameters at the indices below (filled by :func:`brakecalc.dynamic.model.build_model`),
``s`` the state. The physics of each term is documented in :mod:`brakecalc.dynamic.model`,
which holds the same equations as readable, vectorised functions; the test suite checks that
the two agree.

Formulation (``docs/design/numerics.md`` says why): massless pistons with viscous
damping, backward (implicit) Euler in time, exact stick/slip by an active set per piston
(return mapping), the booster assist pressure as a state with the valve openings driving it.
The same step with ``h = 0`` is the quasi-static (rate-independent) evaluation: no damping, no
line flow lag, and the booster valve at its lap point instead of a filling time constant.

Set the environment variable ``BRAKECALC_NO_NUMBA=1`` to run the pure-Python fallback.
"""

from __future__ import annotations

import math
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


# ---- parameter vector layout --------------------------------------------------------------
A_MC, S0P, S0S, K1, F1, K2, F2, FS1, FC1, FS2, FC2, C1, C2, X2MAX, KSTOP, P_ATM, P_KNEE = range(17)
X1MAX = 17  # primary chamber length: the primary piston bottoms on the secondary there
KEND = 18  # contact stiffness of the two end stops [N/m]
NODE0, NODE_LEN = 20, 5  # per circuit c: base NODE0 + c * NODE_LEN
N_K, N_NSEAL, N_V0, N_RATE, N_AIR = range(5)
GRP0, GRP_LEN = 30, 10  # per group g = 2 * circuit + axle (axle 0 front, 1 rear)
G_NA, G_CL, G_PT, G_CP, G_K, G_NS, G_V0, G_RATE, G_R, G_ON = range(10)
CFAIL0 = 70  # circuit failed flags at 70, 71
(B_ON, B_B, B_FTH, B_FJI, B_AD, B_DPMAX, B_KNEE, B_FR0, B_KR, B_KPL, B_SAV, B_SVV, B_TAUF,
 B_TAUE, B_DPREF, B_KC, B_SOPEN, B_BAND) = range(80, 98)
L_P, FPS0, KPS, KPR = range(100, 104)
NQ = 110

# ---- state vector layout ------------------------------------------------------------------
(S_X1, S_X2, S_DP, S_PW0, S_PW1, S_PW2, S_PW3, S_VOFF0, S_VOFF1, S_ST1, S_ST2, S_XIN, S_FIN,
 S_P1, S_P2, S_XREL, S_FOUT, S_VALVE, S_NIT) = range(19)
NS = 19

_BIG = 1e300
#: :func:`_scalar_root` code: the residual changes sign across a jump (a port edge)
AT_JUMP = 2
#: a bracket narrower than this [m or Pa] whose residual is still above JUMP_RESIDUAL [N]
#: has closed on a jump of the law
JUMP_WIDTH = 1e-12
JUMP_RESIDUAL = 1e-6


# ---- volume laws (Eqs. 3.20-3.27 of the thesis, as in brakecalc.static) -------------------
@_jit
def _seal(p, n, v0, rate, p_knee):
    if n == 0.0:
        return 0.0, 0.0
    if p < p_knee:
        return n * v0 * p / p_knee, n * v0 / p_knee
    return n * (v0 + rate * (p - p_knee)), n * rate


@_jit
def node_volume(q, c, p):
    """Volume [m³] taken at the master-cylinder node of circuit c and dV/dp [m³/Pa]."""
    b = NODE0 + c * NODE_LEN
    v = q[b + N_K] * p
    d = q[b + N_K]
    vs, ds = _seal(p, q[b + N_NSEAL], q[b + N_V0], q[b + N_RATE], q[P_KNEE])
    pa = q[P_ATM]
    air = q[b + N_AIR]
    return v + vs + air * (1.0 - pa / (pa + p)), d + ds + air * pa / ((pa + p) * (pa + p))


@_jit
def group_volume(q, g, p):
    """Volume [m³] taken by caliper group g (and its hoses) and dV/dp [m³/Pa]."""
    b = GRP0 + g * GRP_LEN
    na = q[b + G_NA]
    v = q[b + G_K] * p + na * q[b + G_CP] * p
    d = q[b + G_K] + na * q[b + G_CP]
    pt = q[b + G_PT]
    if p < pt:
        v += na * q[b + G_CL] * p / pt
        d += na * q[b + G_CL] / pt
    else:
        v += na * q[b + G_CL]
    vs, ds = _seal(p, q[b + G_NS], q[b + G_V0], q[b + G_RATE], q[P_KNEE])
    return v + vs, d + ds


@_jit
def _wheel_pressure(q, g, p_mc, pw_old, h):
    """Implicit-Euler wheel pressure behind the line restriction, and d p_w / d p_mc."""
    b = GRP0 + g * GRP_LEN
    R = q[b + G_R]
    if R <= 0.0 or h <= 0.0:
        return p_mc, 1.0
    gam = h / R
    v_old, _ = group_volume(q, g, pw_old)
    lo, hi = 0.0, max(p_mc, pw_old)
    pw = min(max(pw_old, lo), hi)
    for _ in range(60):
        v, d = group_volume(q, g, pw)
        f = v + gam * pw - v_old - gam * p_mc
        if f > 0.0:
            hi = pw
        else:
            lo = pw
        step = f / (d + gam)
        new = pw - step
        if new <= lo or new >= hi:
            new = 0.5 * (lo + hi)
        if abs(new - pw) < 1e-6:
            pw = new
            break
        pw = new
    v, d = group_volume(q, g, pw)
    return pw, gam / (d + gam)


@_jit
def circuit_pressure(q, c, D, pw_old, h, pw_out):
    """Pressure at the MC node of circuit c for displaced fluid volume D [m³].

    Solves V_node(p) + Σ V_group(p_w(p)) = D with p ≥ 0 (Newton with a bisection guard; all
    volume laws increase with pressure). Writes the wheel pressures into ``pw_out`` and returns
    ``(p, dp/dD, refill)``; ``refill`` > 0 is the volume the reservoir must add past the seal
    lip when the piston retracts faster than the wheels give fluid back (pressure held at 0).
    """
    g0 = 2 * c
    # volume taken at p = 0 (wheels draining through their restrictions)
    f0 = -D
    for k in range(2):
        g = g0 + k
        if q[GRP0 + g * GRP_LEN + G_ON] > 0.0:
            pw, _ = _wheel_pressure(q, g, 0.0, pw_old[k], h)
            pw_out[k] = pw
            v, _ = group_volume(q, g, pw)
            f0 += v
        else:
            pw_out[k] = 0.0
    if f0 >= 0.0:
        return 0.0, 0.0, f0
    lo, hi = 0.0, -1.0
    p = 1e5
    dfdp = 1.0
    for _ in range(100):
        vn, dn = node_volume(q, c, p)
        f = vn - D
        dfdp = dn
        for k in range(2):
            g = g0 + k
            if q[GRP0 + g * GRP_LEN + G_ON] > 0.0:
                pw, dpw = _wheel_pressure(q, g, p, pw_old[k], h)
                pw_out[k] = pw
                v, d = group_volume(q, g, pw)
                f += v
                dfdp += d * dpw
        if f > 0.0:
            hi = p
        else:
            lo = p
        if abs(f) < 1e-16:
            break
        new = p - f / dfdp if dfdp > 0.0 else -1.0
        if hi < 0.0:
            if new <= lo:
                new = 2.0 * p
        elif new <= lo or new >= hi:
            new = 0.5 * (lo + hi)
        if abs(new - p) < 1e-4:
            p = new
            break
        p = new
    return p, (1.0 / dfdp if dfdp > 0.0 else 0.0), 0.0


# ---- booster and pushrod ------------------------------------------------------------------
@_jit
def lap_input_force(q, F_out):
    """Input-rod force at which the control valve laps for a given output force [N].

    Inverse of the booster characteristic of ``brakecalc.static.booster_output_force``: the
    valve springs give the threshold F_th; the reaction disc gives F_out / B once the rubber
    has bulged across the plunger air gap, i.e. above the jump-in force F_ji (a band of
    width ``B_BAND`` models the gradual contact of the rubber).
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
    """Output force at which the valve laps for input force F_in [N]: inverse of
    :func:`lap_input_force`, i.e. the static characteristic max(F_ji, B F_in) above the
    threshold (with the contact band), extended below the threshold with slope B so that it
    increases strictly (the valve logic never uses that part as a lap point)."""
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
    """Plunger stroke relative to the valve body [m] for the plunger spring force G [N]."""
    if G <= 0.0:
        return 0.0
    k = q[B_KPL]
    x_stop = q[B_FTH] / k + q[B_SAV]
    if G <= k * x_stop:
        return G / k
    return x_stop + (G - k * x_stop) / q[B_KC]


@_jit
def _rod_residual(q, F_in, x1, D, mode, target):
    """Residual of the pedal/pushrod chain for a trial pushrod force F_in [N]."""
    x_rel = 0.0
    if q[B_ON] > 0.0:
        G = F_in - lap_input_force(q, F_in + D) + q[B_FTH]
        x_rel = plunger_stroke(q, G)
    x_in = x1 + x_rel + F_in / q[KPR]
    if mode == 1:  # travel control: the pedal-side pushrod end is at target/L_p
        return x_in - target / q[L_P], x_rel, x_in
    # force control: pushrod force = L_p (pedal force - pedal return spring force at the pad)
    F_spring = q[FPS0] + q[KPS] * q[L_P] * x_in
    return F_in - q[L_P] * (target - F_spring), x_rel, x_in


@_jit
def rod_solve(q, x1, D, mode, target):
    """Pushrod force F_in, plunger stroke and pushrod position for primary piston at x1.

    ``D`` is the booster's force on the output rod besides F_in (assist minus return spring)
    [N]; ``mode`` 0 drives with pedal force ``target`` [N], 1 with pedal travel [m]. The
    residual increases with F_in, so a bracketed secant/bisection is safe.
    """
    if q[B_ON] <= 0.0:
        # no booster: the chain is linear in F_in (closed form)
        L, kpr = q[L_P], q[KPR]
        if mode == 1:
            F = kpr * (target / L - x1)
        else:
            F = L * (target - q[FPS0] - q[KPS] * L * x1) / (1.0 + L * L * q[KPS] / kpr)
        F = max(F, 0.0)
        return F, 0.0, x1 + F / kpr
    r0, xr0, xi0 = _rod_residual(q, 0.0, x1, D, mode, target)
    if r0 >= 0.0:
        return 0.0, xr0, xi0
    lo, r_lo = 0.0, r0
    # an upper bound from the chain without the plunger (its stroke only adds travel)
    if mode == 1:
        hi = q[KPR] * (target / q[L_P] - x1) + 1.0
    else:
        hi = q[L_P] * (target - q[FPS0] - q[KPS] * q[L_P] * min(x1, 0.0)) + 1.0
    hi = max(hi, 1.0)
    r_hi = 0.0
    for _ in range(80):
        r_hi, _, _ = _rod_residual(q, hi, x1, D, mode, target)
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
        r, _, _ = _rod_residual(q, F, x1, D, mode, target)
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
    r, x_rel, x_in = _rod_residual(q, F, x1, D, mode, target)
    return F, x_rel, x_in


@_jit
def valve_openings(q, u):
    """Air-valve and vacuum-valve openings (0-1) at plunger position u from the lap point [m]."""
    s_open = q[B_SOPEN]
    a = min(max(u / s_open, 0.0), 1.0)
    b = min(max((-u - q[B_SVV]) / s_open, 0.0), 1.0)
    return a, b


@_jit
def assist_rate(q, u, dp):
    """d(Δp)/dt [Pa/s] of the apply chamber: filling through the air valve, emptying through
    the vacuum valve, each a first-order exchange with its time constant."""
    a, b = valve_openings(q, u)
    if q[B_KNEE] > 0.0:
        fill = a * (q[B_DPMAX] - dp) / q[B_TAUF]
    else:
        fill = a * q[B_DPREF] / q[B_TAUF]
    return fill - b * dp / q[B_TAUE]


# ---- one step -----------------------------------------------------------------------------
@_jit
def _residual(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf):
    """Residuals of the primary, secondary piston and booster equations at trial z."""
    x1, x2, dp = z[0], z[1], z[2]
    A = q[A_MC]
    booster = q[B_ON] > 0.0
    D = 0.0
    if booster:
        D = dp * q[B_AD] - (q[B_FR0] + q[B_KR] * max(x1, 0.0))
    F_in, x_rel, x_in = rod_solve(q, x1, D, mode, target)
    F_out = F_in + D
    # chamber pressures from the displaced volumes (compensation port / centre valve closed
    # after the dead stroke; the reservoir feeds the chamber while it is open)
    s1, s2 = x1 - x2, x2
    p1 = 0.0
    p2 = 0.0
    dp1 = 0.0
    dp2 = 0.0
    if q[CFAIL0] == 0.0 and s1 >= q[S0P]:
        p1, dp1, _ = circuit_pressure(q, 0, A * (s1 - q[S0P]) + s[S_VOFF0], s[S_PW0:S_PW0 + 2],
                                      h, pw_buf[0:2])
    if q[CFAIL0 + 1] == 0.0 and s2 >= q[S0S]:
        p2, dp2, _ = circuit_pressure(q, 1, A * (s2 - q[S0S]) + s[S_VOFF1], s[S_PW2:S_PW2 + 2],
                                      h, pw_buf[2:4])
    ks = q[KSTOP]
    # the primary spring is caged at its installed length: it cannot push the pistons apart
    # beyond it (otherwise its 70 N preload would pressurise the secondary chamber at rest);
    # with the primary chamber emptied the primary piston bottoms on the secondary one
    Fk1 = q[F1] + q[K1] * s1 - ks * max(-s1, 0.0) + q[KEND] * max(s1 - q[X1MAX], 0.0)
    Fk2 = q[F2] + q[K2] * s2
    c1 = q[C1] / h if h > 0.0 else 0.0
    c2 = q[C2] / h if h > 0.0 else 0.0
    N1 = F_out - p1 * A - Fk1 - c1 * (x1 - s[S_X1]) + ks * max(-x1, 0.0)
    N2 = (p1 * A + Fk1 - p2 * A - Fk2 - c2 * (x2 - s[S_X2]) + ks * max(-x2, 0.0)
          - q[KEND] * max(x2 - q[X2MAX], 0.0))
    r1 = x1 - s[S_X1] if st1 == 0 else N1 - st1 * q[FC1]
    r2 = x2 - s[S_X2] if st2 == 0 else N2 - st2 * q[FC2]
    u = x_rel - q[B_FTH] / q[B_KPL] if booster else 0.0
    if not booster:
        r3 = dp
    elif h > 0.0:
        r3 = (dp - s[S_DP] - h * assist_rate(q, u, dp)) / 1e3
    elif valve == 0:  # lapped: assist held
        r3 = (dp - s[S_DP]) / 1e3
    elif valve == 1:  # air valve open: assist rises until the plunger is back at the lap point
        r3 = F_out - lapped_output_force(q, F_in)
    elif valve == -1:  # vacuum valve open: assist falls until it closes again
        r3 = F_out - lapped_output_force(q, F_in + q[B_KPL] * q[B_SVV])
    elif valve == -2:  # the same, where the rubber has left the plunger (air gap): only the
        # pedal-side forces move the plunger, so the lap is written in its stroke
        r3 = (u + q[B_SVV]) * q[B_KPL]
    elif valve == 2:  # saturated (knee): apply chamber at atmospheric pressure
        r3 = (dp - q[B_DPMAX]) / 1e3
    else:  # empty: no assist
        r3 = dp / 1e3
    out[0], out[1], out[2] = r1, r2, r3
    out[3], out[4], out[5], out[6] = N1, N2, p1, p2
    out[7], out[8], out[9], out[10] = F_in, x_rel, x_in, F_out
    out[11], out[12], out[13] = u, dp1, dp2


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


@_jit
def _newton(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf):
    """Newton iterations on z = (x1, x2, Δp) with a finite-difference Jacobian."""
    J = np.empty((3, 3))
    r = np.empty(3)
    tmp = np.empty(14)
    pw_tmp = np.empty(4)
    steps = np.array([1e-9, 1e-9, 1.0])
    booster = q[B_ON] > 0.0
    _residual(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
    for it in range(40):
        r[0], r[1], r[2] = out[0], out[1], out[2]
        norm = abs(r[0]) + abs(r[1]) + abs(r[2])
        if norm < 1e-7:
            return it, True
        for j in range(3):
            if j == 2 and not booster:  # r3 = Δp: a unit column
                J[0, 2], J[1, 2], J[2, 2] = 0.0, 0.0, 1.0
                continue
            zj = z[j]
            z[j] = zj + steps[j]
            _residual(q, s, z, st1, st2, valve, h, mode, target, tmp, pw_tmp)
            z[j] = zj
            for i in range(3):
                J[i, j] = (tmp[i] - r[i]) / steps[j]
        dz = _solve3(J, r)
        if not np.isfinite(dz[0]):
            break
        if abs(dz[0]) < 1e-13 and abs(dz[1]) < 1e-13 and abs(dz[2]) < 1e-6:
            # at a kink (an end stop, a port edge) the residual may not fall below the
            # tolerance although the state no longer moves: that is converged
            z += dz
            _residual(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
            return it + 1, abs(out[0]) + abs(out[1]) + abs(out[2]) < 1e-2
        # backtracking: the laws are monotone but kinked (ports, stops, clearances)
        lam = 1.0
        z0 = z.copy()
        for _ in range(12):
            z[:] = z0 + lam * dz
            _residual(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
            if abs(out[0]) + abs(out[1]) + abs(out[2]) < norm or lam < 1e-3:
                break
            lam *= 0.5
    _residual(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
    # Newton can cycle between the sides of several kinks at once (pistons at rest on their
    # stops); a force error of 0.01 N (3e-4 bar on the MC piston) is accepted there
    return 40, abs(out[0]) + abs(out[1]) + abs(out[2]) < 1e-2


@_jit
def _scalar_root(q, s, z, j, target_r, st1, st2, valve, h, mode, target, out, pw_buf, lo_hint,
                 hi_hint, inner):
    """Bracketed secant/bisection on z[j] so that residual component ``target_r`` is zero.

    With ``inner`` the secondary piston is re-solved (to its own equilibrium) at every trial
    of the primary one: the nested, monotone structure that makes the fallback safe.

    Returns 0 if no sign change was found, 1 at a root, and :data:`AT_JUMP` where the residual
    changes sign across a jump of the law: the compensation port (or centre valve) edge, where
    the chamber pressure switches between the reservoir's and that of the closed circuit. A
    monotone law with a jump is set-valued there (like an end stop), so the piston resting on
    the edge with the port throttling is the solution, not a failure; the state is left on
    the side with the smaller residual. With ``inner``, AT_JUMP also where the secondary
    piston ended on such an edge at the primary's root.
    """
    inner_code = np.ones(1, dtype=np.int64)  # the secondary's code at the last trial

    def res(val):
        z[j] = val
        if inner:
            inner_code[0] = _solve_secondary(q, s, z, st1, st2, valve, h, mode, target, out,
                                             pw_buf)
        _residual(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
        return out[target_r]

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
        return 0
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
        return AT_JUMP if inner_code[0] == AT_JUMP else 1
    # the bracket has closed on a jump of the residual: stay on its smaller side
    r_lo, r_hi = res(lo), res(hi)
    res(lo if abs(r_lo) <= abs(r_hi) else hi)
    return AT_JUMP


@_jit
def _solve_secondary(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf):
    """Secondary piston for the given primary one; the code of :func:`_scalar_root`."""
    if st2 == 0:
        z[1] = s[S_X2]
        return 1
    return _scalar_root(q, s, z, 1, 1, st1, st2, valve, h, mode, target, out, pw_buf,
                        z[1] - 1e-4, z[1] + 1e-4, False)


@_jit
def _solve_mechanics(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf):
    """Pistons for a fixed assist pressure z[2], by nested monotone scalar solves.

    Returns the code of :func:`_scalar_root` (0 failed, 1 root, AT_JUMP on a port edge)."""
    if st1 == 0:
        z[0] = s[S_X1]
        code = _solve_secondary(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
    else:
        code = _scalar_root(q, s, z, 0, 0, st1, st2, valve, h, mode, target, out, pw_buf,
                            z[0] - 1e-4, z[0] + 1e-4, True)
    _residual(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
    return code


@_jit
def _mech_ok(code, out):
    """Converged pistons: small force residuals, or a piston resting on a port edge."""
    return code == AT_JUMP or (code > 0 and abs(out[0]) + abs(out[1]) < 1e-2)


@_jit
def _fallback(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf):
    """Slow but safe solve of a step where Newton failed (large jumps across kinks)."""
    booster = q[B_ON] > 0.0
    z[0], z[1], z[2] = s[S_X1], s[S_X2], s[S_DP]
    if not booster:
        z[2] = 0.0
        code = _solve_mechanics(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
        return _mech_ok(code, out)
    if h > 0.0:
        # Gauss-Seidel between the pistons and the chamber (weakly coupled over one step)
        for _ in range(100):
            if _solve_mechanics(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf) == 0:
                return False
            old = z[2]
            if _scalar_root(q, s, z, 2, 2, st1, st2, valve, h, mode, target, out, pw_buf,
                            max(old - 1e3, 0.0), old + 1e3, False) == 0:
                return False
            if abs(z[2] - old) < 1e-6:
                break
        code = _solve_mechanics(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
        return _mech_ok(code, out) and abs(out[2]) < 1e-2
    if valve == 0:
        z[2] = s[S_DP]
    elif valve == 2:
        z[2] = q[B_DPMAX]
    elif valve == 3:
        z[2] = 0.0
    else:
        # valve open in the quasi-static limit: the assist that laps the valve, bracketed
        lo, hi = (s[S_DP], q[B_DPMAX]) if valve == 1 else (0.0, s[S_DP])
        if hi > 1e11:
            hi = max(lo, 1e5) * 10.0
        r = np.empty(2)
        for k in range(2):
            z[2] = lo if k == 0 else hi
            _solve_mechanics(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
            r[k] = out[2]
        if r[0] * r[1] > 0.0:
            z[2] = lo if abs(r[0]) < abs(r[1]) else hi
        else:
            for _ in range(80):
                z[2] = 0.5 * (lo + hi)
                _solve_mechanics(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
                if (out[2] < 0.0) == (r[0] < 0.0):
                    lo = z[2]
                else:
                    hi = z[2]
                if hi - lo < 1e-4:
                    break
        code = _solve_mechanics(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
        return _mech_ok(code, out)
    code = _solve_mechanics(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
    return _mech_ok(code, out) and abs(out[2]) < 1e-2


@_jit
def step(q, s, s_new, h, mode, target):
    """Advance the state ``s`` by one step of ``h`` [s] (``h = 0``: quasi-static) into s_new.

    Returns the number of Newton iterations, or -1 if the step did not converge.
    """
    out = np.empty(14)
    pw_buf = np.empty(4)
    z = np.array([s[S_X1], s[S_X2], s[S_DP]])
    st1, st2 = int(s[S_ST1]), int(s[S_ST2])
    valve = int(s[S_VALVE]) if h <= 0.0 else 0
    dp_max = q[B_DPMAX]
    total = 0
    ok = False
    for _ in range(16):
        z[0], z[1], z[2] = s[S_X1], s[S_X2], s[S_DP]
        its, conv = _newton(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
        total += its
        if not conv:
            conv = _fallback(q, s, z, st1, st2, valve, h, mode, target, out, pw_buf)
            total += 100
        if not conv:
            if valve == -2:
                # nothing on the pedal side closes the vacuum valve: the chamber empties
                valve = 3
                continue
            # a sliding seal whose step has no solution is, in practice, a piston arriving
            # at its stop or a port edge: try it stuck (the check below breaks it away again
            # if the force on it exceeds stiction; a cycle ends in an honest failure)
            if st2 != 0:
                st2 = 0
                continue
            if st1 != 0:
                st1 = 0
                continue
            ok = False
            break
        N1, N2, u = out[3], out[4], out[11]
        changed = False
        # stick/slip return mapping: a stuck seal breaks away once the force on it exceeds
        # the stiction force; a sliding one sticks when its velocity would change sign
        if st1 == 0:
            if abs(N1) > q[FS1] + 1e-6:
                st1 = 1 if N1 > 0.0 else -1
                changed = True
        elif st1 * (z[0] - s[S_X1]) <= 0.0:
            st1 = 0
            changed = True
        if st2 == 0:
            if abs(N2) > q[FS2] + 1e-6:
                st2 = 1 if N2 > 0.0 else -1
                changed = True
        elif st2 * (z[1] - s[S_X2]) <= 0.0:
            st2 = 0
            changed = True
        if h <= 0.0 and q[B_ON] > 0.0:
            dp = z[2]
            new = valve
            if valve == 0:
                if u > 1e-12 and s[S_DP] < dp_max:
                    new = 1
                elif u < -q[B_SVV] - 1e-12 and s[S_DP] > 0.0:
                    new = -1
            elif valve == 1:
                if dp > dp_max:
                    new = 2
                elif dp < s[S_DP]:
                    new = 0
            elif valve == -1:
                if dp < 0.0:
                    new = 3
                elif out[7] + q[B_KPL] * q[B_SVV] < q[B_FTH] - 0.05:
                    # no lap point on the reaction disc: the output falls below the jump-in
                    new = -2
                elif dp > s[S_DP]:
                    new = 0
            elif valve == -2:
                if dp < 0.0:
                    new = 3
                elif dp > s[S_DP]:
                    new = 0
                elif out[7] + q[B_KPL] * q[B_SVV] > q[B_FTH] + 0.05:
                    new = -1
            elif valve == 2:
                if u < 0.0:
                    new = 0 if s[S_DP] >= dp_max else 1
            elif valve == 3:
                if u > -q[B_SVV] + 1e-6:
                    new = 0
            if new != valve:
                valve = new
                changed = True
        if not changed:
            ok = True
            break
    if not ok:
        return -1
    A = q[A_MC]
    s_new[:] = s
    s_new[S_X1], s_new[S_X2], s_new[S_DP] = z[0], z[1], z[2]
    s_new[S_ST1], s_new[S_ST2] = st1, st2
    s_new[S_VALVE] = valve if h <= 0.0 else 0
    s_new[S_FIN], s_new[S_XREL], s_new[S_XIN], s_new[S_FOUT] = out[7], out[8], out[9], out[10]
    s_new[S_P1], s_new[S_P2] = out[5], out[6]
    s_new[S_NIT] = total
    # wheel pressures and the fluid bookkeeping of each circuit
    x1, x2 = z[0], z[1]
    strokes = (x1 - x2, x2)
    for c in range(2):
        b = S_PW0 + 2 * c
        voff = S_VOFF0 + c
        s0 = q[S0P] if c == 0 else q[S0S]
        if q[CFAIL0 + c] > 0.0:
            s_new[b], s_new[b + 1], s_new[voff] = 0.0, 0.0, 0.0
            continue
        if strokes[c] >= s0:
            p, _, refill = circuit_pressure(q, c, A * (strokes[c] - s0) + s[voff], s[b:b + 2],
                                            h, pw_buf[0:2])
            s_new[b], s_new[b + 1] = pw_buf[0], pw_buf[1]
            s_new[voff] = s[voff] + refill
        else:
            # port open: the MC node is at reservoir pressure and the wheels drain into it;
            # the fluid still in the wheels is the circuit's content when the port closes
            vsum = 0.0
            for k in range(2):
                g = 2 * c + k
                if q[GRP0 + g * GRP_LEN + G_ON] > 0.0:
                    pw, _ = _wheel_pressure(q, g, 0.0, s[b + k], h)
                    v, _ = group_volume(q, g, pw)
                    s_new[b + k] = pw
                    vsum += v
                else:
                    s_new[b + k] = 0.0
            s_new[voff] = vsum
    return total


@_jit
def run(q, s0, times, mode, targets, h_qs_flag, states):
    """Integrate over ``times`` (step h = difference of times; quasi-static if flag set).

    ``states`` (len(times) × NS) receives the state after each time; returns the index of the
    first failed step, or -1 if all converged.
    """
    s = s0.copy()
    s_new = np.empty_like(s)
    states[0, :] = s
    for i in range(1, len(times)):
        h = 0.0 if h_qs_flag else times[i] - times[i - 1]
        n = step(q, s, s_new, h, mode, targets[i])
        if n < 0:
            return i
        s[:] = s_new
        states[i, :] = s
    return -1
