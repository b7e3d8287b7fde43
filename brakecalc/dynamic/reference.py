"""Reference formulation: the same model as an event-based ODE for ``scipy.integrate.solve_ivp``.

Independent of the production time stepping (:mod:`brakecalc.dynamic._kernels`) in the part
that matters: the seals' stick/slip is handled by **events** and exact mode switching
(stuck: ``dx/dt = 0`` until ``|N| = F_s``; sliding: ``c dx/dt = N - σ F_c`` until the velocity
crosses zero), the time integration is adaptive (LSODA by default) instead of fixed-step
backward Euler, and the booster assist pressure is integrated as a continuous ODE. The
algebraic equations are the kernel's own (:func:`brakecalc.dynamic._kernels.evaluate`: the
volumes, the pedal/pushrod chain, the springs and piston forces, the valve openings), so a
difference between the two measures the numerics alone.

It needs viscous damping (``dx/dt`` is defined by it) and no line restrictions, and it is
meant for tests: it is one to two orders of magnitude slower than the production step.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from brakecalc.dynamic import _kernels as K
from brakecalc.dynamic.inputs import Drive
from brakecalc.dynamic.model import Model, build_model
from brakecalc.dynamic.solver import (DynamicResult, SolverInfo, _frame, _pedal_friction,
                                      _rest_state, _result)
from brakecalc.errors import ParameterError, SolverError


class _System:
    """Right-hand side and event functions for one friction mode (σ1, σ2)."""

    def __init__(self, model: Model, drive: Drive):
        self.q = model.q
        self.drive = drive
        # the kernel's equations at h = 0 (no damping: the velocities follow from N / c here)
        # and from a state with nothing refilled: the volumes are those displaced
        self.ctx, _, self.z, self.out = K.work_arrays(
            K.DRIVE_FORCE if drive.kind == "force" else K.DRIVE_TRAVEL)
        self.s = np.zeros(K.NS)
        self.n_rhs = 0

    def algebraic(self, t, y):
        """Forces, pressures and plunger position at state y = (x1, x2, Δp), from the
        kernel's component chain (:func:`brakecalc.dynamic._kernels.evaluate`)."""
        self.ctx[K.CTX_TARGET] = float(self.drive.at(t))
        self.z[:] = y
        K.evaluate(self.q, self.s, self.ctx, self.z, self.out)
        out = self.out
        return (out[K.OUT_N1], out[K.OUT_N2], out[K.OUT_U], out[K.OUT_F_IN], out[K.OUT_X_REL],
                out[K.OUT_X_IN], out[K.OUT_F_OUT], out[K.OUT_P1], out[K.OUT_P2])

    def rhs(self, t, y, s1, s2):
        self.n_rhs += 1
        q = self.q
        N1, N2, u, _, _, _, _, p1, p2 = self.algebraic(t, y)
        v1 = 0.0 if s1 == K.SEAL_STUCK else (N1 - s1 * self.friction(0, "coulomb", p1)) / q[K.C1]
        v2 = 0.0 if s2 == K.SEAL_STUCK else (N2 - s2 * self.friction(1, "coulomb", p2)) / q[K.C2]
        ddp = K.assist_rate(q, u, y[2]) if q[K.B_ON] > 0 else 0.0
        return [v1, v2, ddp]

    def friction(self, i, kind, p):
        """Seal i's stiction or Coulomb force [N] at its chamber's pressure p [Pa]
        (:func:`brakecalc.dynamic._kernels.seal_friction`)."""
        q = self.q
        F_0 = q[(K.FS1, K.FS2)[i]] if kind == "stiction" else q[(K.FC1, K.FC2)[i]]
        return K.seal_friction(F_0, q[(K.FP1, K.FP2)[i]], p)

    def events(self, s1, s2):
        def piston(i, status):
            if status == K.SEAL_STUCK:
                def ev(t, y, *_):  # breakaway
                    a = self.algebraic(t, y)
                    return abs(a[i]) - self.friction(i, "stiction", a[7 + i])
            else:
                def ev(t, y, *_):  # velocity reaches zero
                    a = self.algebraic(t, y)
                    return status * (a[i] - status * self.friction(i, "coulomb", a[7 + i]))
            ev.terminal = True
            ev.direction = 1 if status == K.SEAL_STUCK else -1
            return ev

        return [piston(0, s1), piston(1, s2)]


def _new_status(system: _System, t, y, status, i) -> int:
    a = system.algebraic(t, y)
    N = a[i]
    F_s = system.friction(i, "stiction", a[7 + i])
    sliding = K.SEAL_SLIDING_FORWARD if N > 0 else K.SEAL_SLIDING_BACK
    if status == K.SEAL_STUCK:
        return sliding
    # a sliding seal stops; if the force still exceeds stiction it slides back at once
    return K.SEAL_STUCK if abs(N) <= F_s + 1e-9 else sliding


def simulate_reference(params, config="no_booster", drive: Drive | None = None,
                       rate_hz: float = 1000.0, method: str = "LSODA", rtol: float = 1e-8,
                       atol: float | None = None) -> DynamicResult:
    """Integrate the model with solve_ivp and friction events (see the module docstring).

    Parameters
    ----------
    params : BrakeSystem or Model
        Parameter set or prebuilt model; needs damping > 0 and no line restrictions.
    config : str
        Configuration name.
    drive : Drive
        Pedal force or travel against time.
    rate_hz : float
        Output sample rate [Hz]
    method : str
        solve_ivp method (LSODA, Radau or BDF).
    rtol, atol : float
        Tolerances [-, state units]

    Returns
    -------
    DynamicResult
    """
    if drive is None:
        raise ParameterError("simulate_reference needs a drive")
    model = params if isinstance(params, Model) else build_model(params, config)
    q = model.q
    if q[K.C1] <= 0 or q[K.C2] <= 0:
        raise ParameterError("the reference formulation needs viscous damping (dx/dt = N/c)")
    if _pedal_friction(model) is not None:
        raise ParameterError("the reference formulation has no pedal friction: take the "
                             "pedal_friction effect out of the model (brakecalc.effects.without)")
    if q[K.CPD] > 0:
        raise ParameterError("the reference formulation has no pedal damping: take the "
                             "pedal_damping effect out of the model (brakecalc.effects.without)")
    restriction = [K.group_index(g, K.G_R) for g in range(4)]
    if any(q[i] > 0 for i in restriction):
        q = q.copy()
        q[restriction] = 0.0
        model = Model(model.params, model.config, model.si, q, model.effects, model.wheels,
                      ["line restrictions removed for the reference"])
    mode = K.DRIVE_FORCE if drive.kind == "force" else K.DRIVE_TRAVEL
    s0 = _rest_state(model, mode)
    system = _System(model, drive)
    n_out = int(np.floor(drive.duration * rate_hz + 1e-9)) + 1
    t_out = np.arange(n_out) / rate_hz
    atol = np.array([1e-10, 1e-10, 1e-2]) if atol is None else atol
    y = np.array([s0[K.S_X1], s0[K.S_X2], s0[K.S_DP]])
    status = [K.SEAL_STUCK, K.SEAL_STUCK]  # at rest
    ts, ys, sts = [], [], []
    t = 0.0
    n_events = 0
    t0 = time.perf_counter()
    # corners of the drive are integration boundaries (the input's slope jumps there)
    corners = list(drive.time[1:])
    while t < drive.duration - 1e-12:
        t_end = next(c for c in corners if c > t + 1e-12)
        mask = (t_out >= t) & (t_out <= t_end)
        for max_step in (5e-3, 1e-3, 2e-4, 5e-5):
            try:
                sol = solve_ivp(system.rhs, (t, t_end), y, method=method, t_eval=t_out[mask],
                                events=system.events(*status), args=tuple(status), rtol=rtol,
                                atol=atol, max_step=max_step)
                break
            except ValueError:
                # scipy's event root bracket can miss when the event is ~0 at a step end
                # (dense output and step value disagree by round-off): retry finer
                continue
        else:
            raise SolverError(f"reference: event location failed repeatedly at t = {t:.4f} s")
        if sol.status < 0:
            raise SolverError(f"reference solve_ivp failed at t = {t:.4f} s: {sol.message}")
        ts.append(np.asarray(sol.t, float))
        ys.append(np.asarray(sol.y, float).reshape(3, -1).T)
        sts.append(np.tile(status, (len(sol.t), 1)))
        if sol.status == 1:  # an event: switch the seal that triggered it
            n_events += 1
            for i, te in enumerate(sol.t_events):
                if len(te):
                    t = float(te[0])
                    y = sol.y_events[i][0]
                    status[i] = _new_status(system, t, y, status[i], i)
                    break
            # drop output samples past the event (they belong to the next segment)
            keep = ts[-1] <= t
            ts[-1], ys[-1], sts[-1] = ts[-1][keep], ys[-1][keep], sts[-1][keep]
            if n_events > 100000:
                raise SolverError("reference: too many friction events (chattering)")
        else:
            t, y = t_end, sol.y[:, -1]
    wall = time.perf_counter() - t0
    T = np.concatenate(ts)
    Y = np.concatenate(ys)
    S = np.concatenate(sts)
    T, idx = np.unique(T, return_index=True)
    Y, S = Y[idx], S[idx]
    if len(T) != n_out:
        raise SolverError(f"reference: got {len(T)} output samples, expected {n_out}")
    states = np.zeros((len(T), K.NS))
    for k in range(len(T)):
        N1, N2, u, F_in, x_rel, x_in, F_out, p1, p2 = system.algebraic(T[k], Y[k])
        states[k, [K.S_X1, K.S_X2, K.S_DP]] = Y[k]
        states[k, [K.S_FIN, K.S_XREL, K.S_XIN, K.S_FOUT, K.S_P1, K.S_P2]] = (
            F_in, x_rel, x_in, F_out, p1, p2)
        states[k, K.S_PW0:K.S_PW0 + 2] = p1
        states[k, K.S_PW2:K.S_PW2 + 2] = p2
        states[k, [K.S_ST1, K.S_ST2]] = S[k]
    frame = _frame(model, states, T, drive.at(T), drive.kind)
    info = SolverInfo(f"solve_ivp_{method}_friction_events", wall, n_events, system.n_rhs,
                      0.0, K.HAVE_NUMBA)
    return _result(frame, info, model, drive, list(model.notes))
