"""The dynamic simulation: :func:`simulate`, :func:`quasi_static`, :func:`trajectory`.

Use::

    from brakecalc.dynamic import simulate, quasi_static, force_ramp
    result = simulate(params, "full", force_ramp(150.0, rate_N_per_s=100.0))
    result.to_frame()   # the channels (COLUMNS) at the output rate
    result.summary()    # key figures, from every integration step
    quasi_static(params, "full", drive, n_points=400)  # the rate-independent limit, faster

:func:`simulate` integrates the massless-piston model with fixed-step backward Euler (1 ms,
:data:`STEP_S`) and exact seal stick/slip by return mapping (:mod:`brakecalc.dynamic._kernels`);
:func:`quasi_static` evaluates the same step with zero step size at points along the drive;
:func:`trajectory` gives either one's channels as arrays for fit loops. Each returns a
:class:`DynamicResult` (or arrays) and raises :class:`~brakecalc.errors.SolverError` instead
of returning a step that did not converge, a NaN or a negative absolute pressure, and
:class:`DriveLimitError` for a travel drive past the master cylinder's end stops. The
formulation, the end stops and the reasons for both are in ``docs/design/numerics.md``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from brakecalc import static
from brakecalc.dynamic import _kernels as K
from brakecalc.configs import Config, get_config, not_applicable
from brakecalc.dynamic.inputs import MAX_PEDAL_FORCE_N, MAX_STEPS, Drive
from brakecalc.dynamic.model import Model, build_model
from brakecalc.dynamic.pedal import force_through_friction, friction_under_travel
from brakecalc.errors import BrakecalcError, ParameterError, SolverError
from brakecalc.params import BrakeSystem
from brakecalc.plausible import result_notes

BAR = 1e5
G = static.G
#: the production integration step, the longest allowed [s] (docs/design/numerics.md)
STEP_S = 1e-3
#: Step of :func:`simulate`'s second try when 1 ms steps do not converge [s]
RETRY_STEP_S = 0.25e-3
#: rows per call of the static adhesion limit (bounds its temporaries on long runs)
DECELERATION_CHUNK = 50_000

#: a piston is on its end stop once it presses on it with about 100 N (at the end-stop
#: stiffness of :data:`brakecalc.dynamic.model.END_STOP_STIFFNESS`) [m]
ON_STOP = 1e-6
#: a travel-controlled drive is refused once the bottomed pistons press on their stops with
#: about 1 kN: the travel then asks for more than the master cylinder's stroke [m]
INTO_STOP = 1e-5

#: canonical channels first, then the internal states with their units in the names
COLUMNS: tuple[str, ...] = (
    "time_s", "pedal_force_N", "pedal_travel_mm", "pushrod_force_N", "pressure_primary_bar",
    "pressure_secondary_bar", "pressure_front_bar", "pressure_rear_bar", "deceleration_mps2",
    "primary_piston_travel_mm", "secondary_piston_travel_mm", "booster_output_force_N",
    "booster_assist_pressure_bar", "plunger_stroke_mm", "pressure_primary_front_bar",
    "pressure_primary_rear_bar", "pressure_secondary_front_bar", "pressure_secondary_rear_bar",
    "primary_seal_state", "secondary_seal_state",
)


class DriveLimitError(SolverError, ParameterError):
    """A travel-controlled drive the brake system cannot follow: it pushes the master cylinder
    past its end stop or needs more than the largest pedal force a drive may use.

    A :class:`~brakecalc.errors.SolverError` (no result is returned, a fit treats the trial as
    failed) and a :class:`~brakecalc.errors.ParameterError` (the input asks too much).
    """


SEAL_STATES = ("primary_seal_state", "secondary_seal_state")
#: the channels :func:`summarize` reads
SUMMARY_COLUMNS = ("time_s", "pedal_force_N", "pedal_travel_mm", "pressure_primary_bar",
                   "pressure_secondary_bar", "deceleration_mps2")


@dataclass
class SolverInfo:
    """How a result was computed."""

    method: str
    wall_time_s: float  # the integration alone, without model building and output
    n_steps: int
    n_newton_iterations: int
    step_s: float
    compiled: bool

    def to_dict(self) -> dict:
        return {"method": self.method, "wall_time_s": self.wall_time_s, "n_steps": self.n_steps,
                "n_newton_iterations": self.n_newton_iterations, "step_s": self.step_s,
                "compiled": self.compiled}


@dataclass
class DynamicResult:
    """A simulated pedal apply: channels against time, key figures, solver information.

    ``effects`` are the effects in the model that act in this configuration; those in the
    parameter set that the configuration has no part for (the booster's without a booster,
    the lines' and pads' with the outlets closed) are in ``effects_not_applicable`` instead,
    with the missing part.
    """

    frame: pd.DataFrame
    solver: SolverInfo
    config: str
    effects: tuple[str, ...]
    drive: Drive
    notes: list[str] = field(default_factory=list)
    #: the channels at the integration's own resolution, for the key figures (None: the frame)
    summary_frame: pd.DataFrame | None = field(default=None, repr=False)
    #: effect id → the part the configuration lacks for it
    effects_not_applicable: dict[str, str] = field(default_factory=dict)
    #: the parameter set simulated (gives the features their boost ratio)
    params: BrakeSystem | None = field(default=None, repr=False)

    def to_frame(self) -> pd.DataFrame:
        """The channels (canonical names first), one row per output sample."""
        return self.frame

    def summary(self) -> dict:
        """Key figures with their units in the names (see :func:`summarize`), from every
        integration step rather than the output samples: they do not change with the
        output rate."""
        return summarize(self.frame if self.summary_frame is None else self.summary_frame,
                         self.params)

    def to_dict(self) -> dict:
        """JSON-ready: configuration, effects, summary, Brake Feel Index, solver block."""
        from brakecalc.feel import brake_feel_index
        from brakecalc.jsonable import clean

        summary = self.summary()
        return {"config": self.config, "effects": list(self.effects),
                "effects_not_applicable": list(self.effects_not_applicable),
                "drive": self.drive.description, "summary": summary,
                "brake_feel_index": clean(brake_feel_index(summary)),
                "solver": self.solver.to_dict(), "notes": self.notes}


# ---- running ------------------------------------------------------------------------------

def _result(frame: pd.DataFrame, info: SolverInfo, model: Model, drive: Drive,
            notes: list[str], summary_frame: pd.DataFrame | None = None) -> DynamicResult:
    """The result object, with the model's effects split into acting and not applicable."""
    missing = not_applicable(model.config, model.effects)
    notes = [*notes, *result_notes(frame if summary_frame is None else summary_frame)]
    return DynamicResult(frame, info, model.config.name,
                         tuple(e for e in model.effects if e not in missing), drive, notes,
                         summary_frame=summary_frame, effects_not_applicable=missing,
                         params=model.params)


def _targets(drive: Drive, times: np.ndarray) -> tuple[int, np.ndarray]:
    mode = K.DRIVE_FORCE if drive.kind == "force" else K.DRIVE_TRAVEL
    return mode, drive.at(times)


def _rest_state(model: Model, mode: int) -> np.ndarray:
    """State at rest (zero drive): pistons against their stops, valves at rest."""
    s = np.zeros(K.NS)  # both seals stuck (SEAL_STUCK), the valve lapped
    s_new = np.empty_like(s)
    if K.step(model.q, s, s_new, 0.0, mode, 0.0) < 0:
        raise SolverError(f"the model has no rest state in configuration "
                          f"{model.config.name!r}: check the spring preloads and stops")
    s_new[K.S_VALVE] = K.VALVE_LAPPED
    return s_new


def _pedal_friction(model: Model) -> tuple[float, float] | None:
    """The pedal friction's (F_0 [N], μ_p [-]), None where there is none."""
    F_0, mu_p = float(model.q[K.PF0]), float(model.q[K.PFMU])
    return (F_0, mu_p) if (F_0 > 0 or mu_p > 0) else None


def _integrate(model: Model, drive: Drive, times: np.ndarray, quasi: bool):
    """Run the kernel along the drive: (states, targets, wall time); the targets are the
    drive's own (the pad force or travel), whatever the pedal friction lets through."""
    mode, targets = _targets(drive, times)
    run_targets = targets
    friction = _pedal_friction(model)
    if friction is not None and mode == K.DRIVE_FORCE:
        run_targets = force_through_friction(targets, *friction)
    s0 = _rest_state(model, mode)
    states = np.zeros((len(times), K.NS))
    t0 = time.perf_counter()
    failed = K.run(model.q, s0, times, mode, run_targets, quasi, states)
    wall = time.perf_counter() - t0
    if failed >= 0:
        raise SolverError(
            f"the dynamic model did not converge at t = {times[failed]:.4f} s "
            f"(configuration {model.config.name!r}, drive {drive.description}"
            f"{'' if quasi else f', steps of {times[1] - times[0]:.3g} s'}); try a slower "
            f"drive (a lower apply rate or pedal speed), the rate-independent limit "
            f"(brakecalc simulate --quasi-static) or the static model, or check parameters "
            f"that make the system singular, such as a zero compliance with zero damping")
    return states, targets, wall


def _frame(model: Model, states: np.ndarray, times: np.ndarray, targets, kind: str,
           quasi: bool = False):
    # no consolidating copy: long runs stay small
    return pd.DataFrame(_columns(model, states, times, targets, kind, quasi),
                        columns=list(COLUMNS), copy=False)


def _pad_speed(s_pad: np.ndarray, times: np.ndarray) -> np.ndarray:
    """The pad's speed [m/s] by backward differences, as the kernel's backward Euler step sees
    it under force drive (0 at the first sample)."""
    v = np.zeros_like(s_pad)
    dt = np.diff(times)
    np.divide(np.diff(s_pad), dt, out=v[1:], where=dt > 0)
    return v


def _columns(model: Model, states: np.ndarray, times: np.ndarray, targets,
             kind: str, quasi: bool = False) -> dict[str, np.ndarray]:
    """The output channels (:data:`COLUMNS`) from the states, checked (:func:`_check`);
    ``quasi``: the states are of the rate-independent limit (no damping)."""
    q = model.q
    L_p = q[K.L_P]
    x_in = states[:, K.S_XIN]
    F_in = states[:, K.S_FIN].copy()  # a column of its own: the frame keeps no view of states
    if kind == "force":
        F_pedal = targets
        s_pedal = L_p * x_in
    else:
        # the robot sets the pad travel and feels the pushrod plus the pedal return spring
        s_pedal = np.asarray(targets, dtype=float)
        F_pedal = F_in / L_p + q[K.FPS0] + q[K.KPS] * s_pedal
        friction = _pedal_friction(model)
        if friction is not None:
            F_pedal = F_pedal + friction_under_travel(s_pedal, F_pedal, *friction)
        # the pad damper: under force drive it is in the kernel's pushrod chain
        if q[K.CPD] > 0 and not quasi:
            F_pedal = F_pedal + q[K.CPD] * _pad_speed(s_pedal, times)
        if friction is not None or q[K.CPD] > 0:
            # a fast release against the pedal's damping or friction would need the robot to
            # pull: the pad leaves its foot instead, whose force sensor reads nought
            F_pedal = np.maximum(F_pedal, 0.0)
    p1, p2 = states[:, K.S_P1], states[:, K.S_P2]
    pw = states[:, K.S_PW0:K.S_PW0 + 4]
    # the pressure at a front/rear transducer: the first circuit feeding that axle, else the
    # line pressure upstream of the closed valve (the MC pressure of the primary circuit)
    mc_of = (p1, p1, p2, p2)
    on = [q[K.group_index(g, K.G_ON)] > 0 for g in range(4)]
    groups = [pw[:, g] if on[g] else mc_of[g] for g in range(4)]
    front = groups[0] if on[0] else (groups[2] if on[2] else p1)
    rear = groups[1] if on[1] else (groups[3] if on[3] else (p2 if not on[0] else p1))
    decel = _deceleration(model, pw, on)
    columns = {
        "time_s": times,
        "pedal_force_N": F_pedal,
        "pedal_travel_mm": s_pedal * 1e3,
        "pushrod_force_N": F_in,
        "pressure_primary_bar": p1 / BAR,
        "pressure_secondary_bar": p2 / BAR,
        "pressure_front_bar": front / BAR,
        "pressure_rear_bar": rear / BAR,
        "deceleration_mps2": decel,
        "primary_piston_travel_mm": np.maximum(states[:, K.S_X1], 0.0) * 1e3,
        "secondary_piston_travel_mm": np.maximum(states[:, K.S_X2], 0.0) * 1e3,
        "booster_output_force_N": np.maximum(states[:, K.S_FOUT], 0.0),
        "booster_assist_pressure_bar": states[:, K.S_DP] / BAR,
        "plunger_stroke_mm": states[:, K.S_XREL] * 1e3,
        "pressure_primary_front_bar": groups[0] / BAR,
        "pressure_primary_rear_bar": groups[1] / BAR,
        "pressure_secondary_front_bar": groups[2] / BAR,
        "pressure_secondary_rear_bar": groups[3] / BAR,
        "primary_seal_state": states[:, K.S_ST1].astype(int),
        "secondary_seal_state": states[:, K.S_ST2].astype(int),
    }
    _check(columns, model)
    return columns


def _deceleration(model: Model, pw: np.ndarray, on) -> np.ndarray:
    """Deceleration [m/s²] the road gives at the wheel pressures [Pa], as in the static module.

    The brakes demand ``2 μ n A (p - p_th) r / R`` per caliper
    (:func:`brakecalc.static.brake_torque`); the road takes at most the tyre-road adhesion
    times each axle's dynamic load (:func:`brakecalc.static.adhesion_limited_forces`), shared
    by the axle's braked wheels: a wheel of a failed circuit (or one the configuration does
    not connect) does not brake, so one wheel of an axle gets half the axle's adhesion.
    A diagonal split's two front (rear) wheels are at the primary and secondary pressures,
    which differ by less than a bar; their sum is limited per axle, as in the static module.
    """
    si = model.si
    v = si.vehicle
    demand = [np.zeros(len(pw)), np.zeros(len(pw))]  # front, rear axle [N]
    braked = [0.0, 0.0]  # braked wheels per axle (of two)
    for c in range(2):
        circuit_failed = model.q[K.node_index(c, K.N_FAILED)] > 0
        for axle, brake in enumerate((si.front, si.rear)):
            g = 2 * c + axle
            n_cal = model.wheels[c][axle]
            if not on[g] or n_cal == 0 or circuit_failed:
                continue
            braked[axle] += n_cal
            T = static.brake_torque(pw[:, g], brake.threshold_pressure,
                                    static.piston_area(brake.piston_diameter),
                                    brake.pistons_per_caliper, brake.pad_friction,
                                    brake.effective_radius)
            demand[axle] = demand[axle] + n_cal * np.asarray(T) / v.tyre_radius
    W = v.front_axle_load + v.rear_axle_load
    decel = np.empty(len(pw))
    # in pieces: the static function's temporaries grow with the length of its input
    for i in range(0, len(pw), DECELERATION_CHUNK):
        part = slice(i, i + DECELERATION_CHUNK)
        F_f, F_r = static.adhesion_limited_forces(
            demand[0][part], demand[1][part], v.front_axle_load, v.rear_axle_load, v.cg_height,
            v.wheelbase, v.road_adhesion, braked_front=braked[0] / 2, braked_rear=braked[1] / 2)
        decel[part] = static.deceleration(np.add(F_f, F_r), W)
    return decel


def _check(columns: dict[str, np.ndarray], model: Model) -> None:
    """Refuse non-physical results instead of returning them."""
    bad = [c for c, v in columns.items() if not np.all(np.isfinite(np.asarray(v, float)))]
    if bad:
        raise SolverError(f"the dynamic model produced non-finite values in {', '.join(bad)} "
                          f"(configuration {model.config.name!r})")
    p_atm = model.q[K.P_ATM] / BAR
    for col in ("pressure_primary_bar", "pressure_secondary_bar", "pressure_front_bar",
                "pressure_rear_bar"):
        low = float(np.min(columns[col]))
        if low < -p_atm:
            raise SolverError(f"the dynamic model produced a negative absolute pressure in {col} "
                              f"({low:.3f} bar gauge) in configuration {model.config.name!r}")


def _first(mask: np.ndarray) -> int | None:
    hits = np.flatnonzero(mask)
    return int(hits[0]) if len(hits) else None


def _end_stops(model: Model, states: np.ndarray, frame, kind: str) -> list[str]:
    """Notes on the pistons reaching their end stops; refuse a travel drive beyond them.

    Raises
    ------
    DriveLimitError
        Under travel control, when the drive pushes both pistons into their end stops (the
        master cylinder's stroke is used up) or needs more than MAX_PEDAL_FORCE_N.
    """
    q = model.q
    x1, x2 = states[:, K.S_X1], states[:, K.S_X2]
    into_1 = (x1 - x2) - q[K.X1MAX]  # primary piston into the secondary one [m]
    into_2 = x2 - q[K.X2MAX]  # secondary piston into the bore's end [m]
    t = np.asarray(frame["time_s"])  # frame: a DataFrame or _columns' arrays
    F = np.asarray(frame["pedal_force_N"])
    s = np.asarray(frame["pedal_travel_mm"])
    p1 = np.asarray(frame["pressure_primary_bar"])
    stroke_mm = (q[K.X1MAX] + q[K.X2MAX]) * 1e3
    both = np.minimum(into_1, into_2)
    i_stop = _first(both > ON_STOP)
    if kind == "travel":
        i_into = _first(both > INTO_STOP)
        i_force = _first(F > MAX_PEDAL_FORCE_N)
        if i_into is not None and (i_force is None or i_into <= i_force):
            travel = s[i_stop] if i_stop is not None else s[i_into]
            raise DriveLimitError(
                f"the pedal travel of {s.max():.4g} mm drives the master cylinder to its end "
                f"stop at {stroke_mm:.4g} mm primary piston travel (t = {t[i_into]:.3f} s, "
                f"configuration {model.config.name!r}): no force could push it further. The "
                f"largest travel this system allows is about {travel:.0f} mm: ask for less "
                f"travel, or drive with a pedal force instead")
        if i_force is not None:
            raise DriveLimitError(
                f"the pedal travel of {s.max():.4g} mm needs a pedal force of {F.max():.0f} N "
                f"(configuration {model.config.name!r}); a drive may use at most "
                f"{MAX_PEDAL_FORCE_N:g} N. The largest travel this system allows is about "
                f"{s[i_force]:.0f} mm (where the force passes {MAX_PEDAL_FORCE_N:g} N)")
    notes = []
    if i_stop is not None:
        notes.append(
            f"the master cylinder reached its end stop (both pistons bottomed, "
            f"{stroke_mm:.4g} mm primary piston travel) at t = {t[i_stop]:.3f} s, pedal force "
            f"{F[i_stop]:.0f} N, {p1[i_stop]:.1f} bar: pedal force beyond that goes into the "
            f"housing, the pressures rise only with the stops' contact stiffness")
        return notes
    i_1, i_2 = _first(into_1 > ON_STOP), _first(into_2 > ON_STOP)
    if i_2 is not None:
        notes.append(
            f"the secondary piston bottomed at its {q[K.X2MAX] * 1e3:.4g} mm stroke at "
            f"t = {t[i_2]:.3f} s (pedal force {F[i_2]:.0f} N, pedal travel {s[i_2]:.1f} mm)")
    if i_1 is not None:
        notes.append(
            f"the primary piston bottomed on the secondary one (primary chamber emptied, "
            f"{q[K.X1MAX] * 1e3:.4g} mm) at t = {t[i_1]:.3f} s (pedal force {F[i_1]:.0f} N, "
            f"pedal travel {s[i_1]:.1f} mm)")
    return notes


def _check_size(n: int, what: str, advice: str) -> None:
    """Refuse a run whose state history would not fit in memory (see inputs.MAX_STEPS)."""
    if n > MAX_STEPS + 1:
        raise ParameterError(f"{what} would take {n} samples; at most {MAX_STEPS} are allowed "
                             f"(they keep a run below about 0.5 GB of memory): {advice}")


def _prepare(params: BrakeSystem | Model, config, drive: Drive) -> Model:
    if not isinstance(drive, Drive):
        raise ParameterError("drive must be a brakecalc.dynamic.inputs.Drive "
                             "(use force_ramp, travel_ramp, from_table or from_frame)")
    if isinstance(params, Model):
        if config is not None and get_config(config).name != params.config.name:
            raise ParameterError("a prebuilt Model carries its own configuration")
        return params
    return build_model(params, config or "full")


def simulate(params: BrakeSystem | Model, config: str | Config | None = "full",
             drive: Drive | None = None, rate_hz: float = 1000.0,
             step_s: float | None = None) -> DynamicResult:
    """Simulate a pedal apply with the dynamic model.

    Parameters
    ----------
    params : BrakeSystem or Model
        Parameter set (effects out of the model take their neutral values), or a Model from
        :func:`brakecalc.dynamic.model.build_model` to skip the set-up in a fit loop.
    config : str or Config
        Configuration name (see :data:`brakecalc.configs.CONFIGS`).
    drive : Drive
        Pedal force or travel against time (:mod:`brakecalc.dynamic.inputs`).
    rate_hz : float
        Output sample rate [Hz]
    step_s : float, optional
        Integration step [s], at most and by default :data:`STEP_S` (1 ms; where those steps
        do not converge, :data:`RETRY_STEP_S`), whatever the output rate: the output is sampled from the integration (interpolated between steps
        when ``rate_hz`` is above 1/step_s or off its grid), and :meth:`DynamicResult.summary`
        is computed from the integration itself, so neither depends on ``rate_hz``.

    Returns
    -------
    DynamicResult

    Raises
    ------
    SolverError
        The integration failed or gave a non-physical state.
    """
    if drive is None:
        raise ParameterError("simulate needs a drive (e.g. inputs.force_ramp(150.0))")
    if not (rate_hz > 0 and math.isfinite(rate_hz)) or rate_hz > 100_000:
        raise ParameterError(f"rate_hz must be between 0 and 100000 Hz, not {rate_hz!r}")
    model = _prepare(params, config, drive)
    n_out = int(math.floor(drive.duration * rate_hz + 1e-9)) + 1
    _check_size(n_out, f"the output at {rate_hz:g} Hz over {drive.duration:g} s",
                "lower --rate-hz (rate_hz) or shorten the drive")
    h, times, states, targets, wall = _run_steps_or_finer(model, drive, step_s)
    full = _frame(model, states, times, targets, drive.kind)
    notes = _end_stops(model, states, full, drive.kind)
    info = SolverInfo("implicit_euler_return_mapping", wall, len(times) - 1,
                      int(states[:, K.S_NIT].sum()), h, K.HAVE_NUMBA)
    del states
    frame = _sample(full, np.arange(n_out) / rate_hz)
    return _result(frame, info, model, drive, notes, _summary_columns(full, frame))


def _run_steps_or_finer(model: Model, drive: Drive, step_s: float | None):
    """:func:`_run_steps`; without ``step_s``, a run whose 1 ms steps do not converge is run
    again at :data:`RETRY_STEP_S` (a stiff moment often converges at a finer step); if that
    fails as well, or would be too large, the first failure is raised."""
    if step_s is not None:
        return _run_steps(model, drive, step_s)
    try:
        return _run_steps(model, drive, None)
    except DriveLimitError:
        raise
    except SolverError as first:
        try:
            return _run_steps(model, drive, RETRY_STEP_S)
        except BrakecalcError:
            raise first from None


def _run_steps(model: Model, drive: Drive, step_s: float | None):
    """The time-stepping run of :func:`simulate`: (h, times, states, targets, wall time)."""
    h = STEP_S if step_s is None else step_s
    if not (0 < h <= STEP_S):
        raise ParameterError(f"step_s must be a positive step of at most {STEP_S:g} s, "
                             f"not {step_s!r}")
    _check_size(int(drive.duration / h) + 2, f"the integration at {h * 1e3:g} ms steps over "
                f"{drive.duration:g} s", "use a longer step or shorten the drive")
    times = _time_grid(drive.duration, h)
    return (h, times, *_integrate(model, drive, times, quasi=False))


def _run_points(model: Model, drive: Drive, n_points: int):
    """The quasi-static run of :func:`quasi_static`: (times, states, targets, wall time)."""
    _check_size(int(n_points), f"the quasi-static evaluation at n_points = {n_points}",
                "use fewer points")
    times = np.union1d(np.linspace(0.0, drive.duration, max(int(n_points), 2)), drive.time)
    _check_size(len(times), f"the quasi-static evaluation at {n_points} points and the "
                f"drive's {len(drive.time)} table rows", "resample the drive table")
    return (times, *_integrate(model, drive, times, quasi=True))


def trajectory(params: BrakeSystem | Model, config: str | Config | None = "full",
               drive: Drive | None = None, quasi: bool = False, n_points: int = 400,
               step_s: float | None = None) -> dict[str, np.ndarray]:
    """The channels of :func:`simulate` (or, ``quasi``, of :func:`quasi_static` at
    ``n_points``) as arrays at the integration's own times, ``time_s`` among them.

    For fit loops that need thousands of runs: the same integration, checks and drive limits
    (:class:`SolverError`, :class:`DriveLimitError`), without the result frame, the output
    sampling, the key figures and the end-stop notes.
    """
    if drive is None:
        raise ParameterError("trajectory needs a drive (e.g. inputs.force_ramp(150.0))")
    model = _prepare(params, config, drive)
    if quasi:
        times, states, targets, _ = _run_points(model, drive, n_points)
    else:
        _, times, states, targets, _ = _run_steps(model, drive, step_s)
    columns = _columns(model, states, times, targets, drive.kind, quasi)
    _end_stops(model, states, columns, drive.kind)
    return columns


def _time_grid(duration: float, h: float) -> np.ndarray:
    """Integration times: steps of h [s] from 0, the last one shortened to end at the drive's
    end (a remainder below 10⁻⁶ h is absorbed by the step before)."""
    n = int(math.floor(duration / h + 1e-6))
    times = np.arange(n + 1) * h
    if duration - times[-1] > 1e-6 * h:
        return np.append(times, duration)
    if n > 0:
        times[-1] = duration
    return times


def _sample(full: pd.DataFrame, t_out: np.ndarray) -> pd.DataFrame:
    """The output frame at times t_out [s]: rows of the integration where t_out lies on its
    grid (sub-sampling), else linear interpolation between steps (seal states: the step at
    or before)."""
    t = full["time_s"].to_numpy()
    tol = 1e-9 * max(float(t[-1]), 1.0)
    idx = np.minimum(np.searchsorted(t, t_out - tol), len(t) - 1)
    if np.all(np.abs(t[idx] - t_out) <= tol):
        if len(idx) == len(t):
            return full  # every step is an output sample (1 kHz output of the 1 ms step)
        frame = full.iloc[idx].reset_index(drop=True)
    else:
        before = np.maximum(np.searchsorted(t, t_out + tol, side="right") - 1, 0)
        frame = pd.DataFrame({
            c: (full[c].to_numpy()[before] if c in SEAL_STATES
                else np.interp(t_out, t, full[c].to_numpy())) for c in full.columns})
    frame["time_s"] = t_out
    return frame


def _summary_columns(full: pd.DataFrame, frame: pd.DataFrame) -> pd.DataFrame:
    """What :func:`summarize` reads, at the integration's resolution (no copy if the output
    frame is the full one)."""
    return full if frame is full else full[list(SUMMARY_COLUMNS)]


def quasi_static(params: BrakeSystem | Model, config: str | Config | None = "full",
                 drive: Drive | None = None, n_points: int = 400,
                 rate_hz: float | None = None) -> DynamicResult:
    """The massless, rate-independent limit of the model along a drive, much faster.

    No damping, no line flow lag, booster valve at its lap point; seal stick/slip and the
    booster valve's release dead band are kept (they are rate-independent hysteresis).

    Parameters
    ----------
    params, config, drive
        As :func:`simulate`.
    n_points : int
        Points along the drive (its corners are always included) [-]
    rate_hz : float, optional
        Resample the result to this rate [Hz] (linear interpolation); default: the points.

    Returns
    -------
    DynamicResult
    """
    if drive is None:
        raise ParameterError("quasi_static needs a drive (e.g. inputs.force_ramp(150.0))")
    if rate_hz:
        _check_size(int(math.floor(drive.duration * rate_hz + 1e-9)) + 1,
                    f"the output at {rate_hz:g} Hz over {drive.duration:g} s",
                    "lower rate_hz or shorten the drive")
    model = _prepare(params, config, drive)
    times, states, targets, wall = _run_points(model, drive, n_points)
    points = _frame(model, states, times, targets, drive.kind, quasi=True)
    notes = _end_stops(model, states, points, drive.kind)
    frame = points
    if rate_hz:
        t_out = np.arange(int(math.floor(drive.duration * rate_hz + 1e-9)) + 1) / rate_hz
        frame = pd.DataFrame({c: np.interp(t_out, points["time_s"], points[c])
                              for c in points.columns})
        for c in SEAL_STATES:
            frame[c] = np.rint(frame[c]).astype(int)
    info = SolverInfo("quasi_static_return_mapping", wall, len(times) - 1,
                      int(states[:, K.S_NIT].sum()), 0.0, K.HAVE_NUMBA)
    return _result(frame, info, model, drive, notes, _summary_columns(points, frame))


# ---- key figures --------------------------------------------------------------------------

def summarize(frame: pd.DataFrame, params: BrakeSystem | None = None) -> dict:
    """Key figures of a simulated (or measured) apply-release record: the peaks, the duration,
    and the pedal-feel features of :func:`brakecalc.features.extract_features` (the same
    definitions as ``calc`` and ``compare``; ``params`` turns the boost slope into a boost
    ratio)."""
    from brakecalc.features import extract_features

    out = {
        "peak_pressure_bar": float(frame["pressure_primary_bar"].max()),
        "peak_pressure_secondary_bar": float(frame["pressure_secondary_bar"].max()),
        "peak_pedal_force_N": float(frame["pedal_force_N"].max()),
        "peak_pedal_travel_mm": float(frame["pedal_travel_mm"].max()),
        "peak_deceleration_mps2": float(frame["deceleration_mps2"].max()),
        "duration_s": float(frame["time_s"].to_numpy()[-1]),
    }
    return {**out, **extract_features(frame, params=params)}
