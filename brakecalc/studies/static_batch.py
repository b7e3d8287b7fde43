"""The static model over many designs at once: numpy arrays through :mod:`brakecalc.static`.

:func:`batch_si` puts the varied parameters, as arrays, into the SI namespace the static
model reads (:func:`brakecalc.effects.resolve` of the nominal set), and
:class:`BatchStaticModel` is :class:`brakecalc.static.StaticModel` with array-valued
attributes: the same pure functions and the same methods, the few that reduce to Python
floats written elementwise. :data:`BATCH_OUTPUTS` are the key figures of ``brakecalc calc``
that it computes for a whole chunk of designs in one call; a test holds every one of them to
:func:`brakecalc.calc.calculate` on random designs.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from brakecalc.effects import CATALOGUE, resolve
from brakecalc.errors import ParameterError
from brakecalc.features import APPLIED_PRESSURE_BAR, DECELERATION_LEVELS_G, TRAVEL_LEVELS_BAR
from brakecalc.params import SI_FACTOR, BrakeSystem, field_specs
from brakecalc.reaction_disc import band_of_jump_in, jump_in_band
from brakecalc.static import (
    BAR, G, StaticModel, brake_torque, knee_point, pedal_deflection, pedal_travel,
    piston_area, spring_force, working_wheels)


def _elementwise(fn, *args, outputs: int = 1):
    """``fn`` of scalars, called once when every argument is a scalar, else design by design
    over the broadcast arguments (for the few functions of the model that take scalars)."""
    if all(np.ndim(a) == 0 for a in args):
        return fn(*args)
    return np.vectorize(fn, otypes=[float] * outputs)(*args)


def _effect_of(path: str) -> str | None:
    """The catalogue effect that owns a parameter (its neutral value replaces it when off)."""
    return next((e.id for e in CATALOGUE.values() for p in e.parameters
                 if p.path == path and p.neutral is not None), None)


def batch_si(params: BrakeSystem, values: dict[str, np.ndarray]):
    """The SI namespace of ``params`` with ``values`` (path → array, engineering units) in
    place, as :func:`brakecalc.effects.resolve` would give for each design.

    Raises
    ------
    ParameterError
        A varied parameter belongs to an effect that the parameter set switches off, so
        varying it would change nothing.
    """
    si = resolve(params)
    specs = field_specs()
    for path, array in values.items():
        effect = _effect_of(path)
        if effect is not None and not getattr(params.effects, effect):
            raise ParameterError(f"parameters.{path} belongs to the effect {effect!r}, which the "
                                 f"parameter set switches off: varying it changes nothing "
                                 f"(switch the effect on, or leave the parameter out)")
        group, name = path.split(".")
        setattr(getattr(si, group), name,
                np.asarray(array, dtype=float) * SI_FACTOR[specs[path].unit])
    if "pedal.ratio" not in values and params.pedal.ratio is None:
        si.pedal.ratio = si.pedal.lever_pedal / si.pedal.lever_pushrod
    b = si.booster
    if params.effects.booster_knee:
        b.max_assist_force = b.vacuum * (math.pi / 4 * b.diaphragm_diameter ** 2
                                         * b.diaphragm_area_factor)
    return si


#: the bracket of :meth:`BatchStaticModel.pressure` is narrowed to this [Pa] (1e-7 bar)
PRESSURE_TOLERANCE_PA = 1e-2
#: ... or until the pedal force is met to this [N]
PEDAL_FORCE_TOLERANCE_N = 1e-9
#: at most this many narrowing steps (Illinois converges in about twelve)
PRESSURE_ITERATIONS = 40


class BatchStaticModel(StaticModel):
    """:class:`~brakecalc.static.StaticModel` of many designs: attributes are arrays over
    the designs (or scalars where a parameter is not varied), and so is every result."""

    def __init__(self, params: BrakeSystem, si, mode: str = "normal"):
        if mode not in ("normal", "booster_failed", "primary_failed", "secondary_failed"):
            raise ParameterError(f"unknown static mode {mode!r}")
        self.params, self.mode, self.si = params, mode, si
        b, mc = si.booster, si.master_cylinder
        self.L_p = si.pedal.ratio
        self.A_mc = piston_area(mc.bore)
        self.eta = mc.efficiency
        self.wheels = working_wheels(si.lines.split, mode)
        self.boosted = mode != "booster_failed"
        self.B = b.boost_ratio if self.boosted else 1.0
        self.F_th = b.threshold_force if self.boosted else 0.0
        # the reaction disc's jump-in (brakecalc.reaction_disc), design by design where its
        # parameters are varied: those functions take scalars
        start, full = _elementwise(lambda *a: jump_in_band(*a), b.reaction_disc_gap * 1e3,
                                   b.reaction_disc_law, b.plunger_end,
                                   b.plunger_rounding * 1e3, b.reaction_disc_bulge_ref * 1e3,
                                   b.reaction_disc_exponent, outputs=2)
        self.F_ji_rubber = full
        self.F_band_rubber = band_of_jump_in(start, full, b.boost_ratio, b.threshold_force)
        self.F_jump = full if self.boosted else 0.0
        self.F_band = self.F_band_rubber if self.boosted else 0.0
        self.F_max = b.max_assist_force if self.boosted else 0.0
        self.F_return = b.return_spring_preload
        self.free_stroke = {"primary_failed": mc.primary_stroke,
                            "secondary_failed": mc.secondary_stroke}.get(mode, 0.0)
        f, r, R = si.front, si.rear, si.vehicle.tyre_radius
        self.gain_front = self.wheels.front * brake_torque(
            1.0, 0.0, piston_area(f.piston_diameter), f.pistons_per_caliper, f.pad_friction,
            f.effective_radius) / R
        self.gain_rear = self.wheels.rear * brake_torque(
            1.0, 0.0, piston_area(r.piston_diameter), r.pistons_per_caliper, r.pad_friction,
            r.effective_radius) / R
        self.W = si.vehicle.front_axle_load + si.vehicle.rear_axle_load
        self.F_ps0, self.k_ps = si.pedal.return_spring_preload, si.pedal.return_spring_rate
        self.k_return = b.return_spring_rate
        if mode == "primary_failed":
            self.F_k0, self.k_k, self.spring_share = (mc.secondary_spring_preload,
                                                      mc.secondary_spring_rate, 1.0)
        else:
            self.F_k0, self.k_k = mc.primary_spring_preload, mc.primary_spring_rate
            self.spring_share = 1.0 if mode == "secondary_failed" else 0.5

    def _volume(self, p):
        """:meth:`StaticModel.total_volume` [m³] at line pressure [Pa], kept for the last two
        pressure arrays: one evaluation of the force chain reads it three times."""
        cache = self.__dict__.setdefault("_volume_cache", [])
        for entry in cache:
            if entry[0] is p:
                return entry[1]
        entry = (p, self.total_volume(p))
        cache.insert(0, entry)
        del cache[2:]
        return entry[1]

    def mc_stroke(self, p):
        """:meth:`StaticModel.mc_stroke`, from the kept volume."""
        return self._volume(p) / self.A_mc

    def pedal_force_for(self, p):
        """:meth:`StaticModel.pedal_force_for`: the pushrod force and the travel from one
        evaluation of the force chain where every pressure is at least the 1 Pa of the travel's
        p → 0+ limit (the common case), else the travel from a second one at max(p, 1 Pa)."""
        p = np.asarray(p, dtype=float)
        c = self.chain(p)
        S_p = c.travel if np.all(p >= 1.0) else self.chain(np.maximum(p, 1.0)).travel
        return c.pushrod / self.L_p + spring_force(self.F_ps0, self.k_ps, S_p)

    def travel(self, p):
        """:meth:`StaticModel.travel`, from the kept volume."""
        p = np.asarray(p, dtype=float)
        s = sum(self.strokes(p).values())
        return pedal_travel(self._volume(p), self.A_mc, s, self.L_p) * np.where(p > 0, 1.0, 0.0)

    def pressure(self, F_pedal, kinks=()):
        """Line pressure [Pa] at pedal force [N]: the largest pressure whose pedal force
        (:meth:`pedal_force_for`, which does not fall with the pressure) does not exceed
        ``F_pedal``, elementwise.

        :meth:`StaticModel.pressure` bisects 48 times; here the bracket [0, spring-free
        bound] is narrowed by the Illinois variant of regula falsi, which converges
        superlinearly on the smooth pieces and keeps the bracket over the kinks (knee,
        end of a flat jump-in), to :data:`PRESSURE_TOLERANCE_PA`. ``kinks`` are pressures
        [Pa] (arrays, NaN for none) where the force chain is known to kink, such as the knee:
        the bracket starts on the piece that holds the solution, which saves evaluations.
        """
        F = np.asarray(F_pedal, dtype=float)
        F_out_max = np.maximum(self.F_jump,
                               np.maximum(self.B, 1.0) * self.L_p * np.maximum(F, 0.0))
        hi = 1.01 * self.eta * F_out_max / self.A_mc + 1e3
        lo = np.zeros_like(hi)
        F = np.broadcast_to(F, hi.shape)
        g_lo = self.pedal_force_for(lo) - F
        g_hi = self.pedal_force_for(hi) - F
        for kink in kinks:
            kink = np.broadcast_to(np.nan_to_num(kink, nan=-1.0), hi.shape)
            inside = (kink > lo) & (kink < hi)
            if not inside.any():
                continue
            g_k = self.pedal_force_for(np.where(inside, kink, lo)) - F
            up, down = inside & (g_k <= 0), inside & (g_k > 0)
            lo, g_lo = np.where(up, kink, lo), np.where(up, g_k, g_lo)
            hi, g_hi = np.where(down, kink, hi), np.where(down, g_k, g_hi)
        side = np.zeros(hi.shape, dtype=np.int8)  # which end stayed last time: -1 lo, +1 hi
        active = (g_lo <= 0) & (g_hi > 0)
        for _ in range(PRESSURE_ITERATIONS):
            if not active.any():
                break
            with np.errstate(invalid="ignore", divide="ignore"):
                p = hi - g_hi * (hi - lo) / (g_hi - g_lo)
            p = np.where(np.isfinite(p) & (p > lo) & (p < hi), p, 0.5 * (lo + hi))
            g = self.pedal_force_for(p) - F
            below = g <= 0
            lo = np.where(active & below, p, lo)
            g_lo = np.where(active & below, g, g_lo)
            hi = np.where(active & ~below, p, hi)
            g_hi = np.where(active & ~below, g, g_hi)
            # Illinois: an end kept twice in a row has its value halved
            g_hi = np.where(active & below & (side == 1), 0.5 * g_hi, g_hi)
            g_lo = np.where(active & ~below & (side == -1), 0.5 * g_lo, g_lo)
            side = np.where(below, 1, -1).astype(np.int8)
            active &= ((hi - lo) > PRESSURE_TOLERANCE_PA) & (np.abs(g) > PEDAL_FORCE_TOLERANCE_N)
        # a last secant step inside the bracket (lo alone lags the solution by a step)
        with np.errstate(invalid="ignore", divide="ignore"):
            p = lo - g_lo * (hi - lo) / (g_hi - g_lo)
        p = np.where(np.isfinite(p) & (p >= lo) & (p <= hi), p, lo)
        return np.where(g_lo <= 0, p, 0.0)

    def boost_start_pedal_force(self):
        """Pedal force [N] that starts the boost (:meth:`StaticModel.boost_start_pedal_force`)."""
        s_lap = (self.plunger_stroke(self.F_th)
                 + pedal_deflection(self.F_th, self.si.pedal.pushrod_stiffness))
        return self.F_th / self.L_p + spring_force(self.F_ps0, self.k_ps, self.L_p * s_lap)

    def jump_in_pressure(self):
        """Line pressure [Pa] the jump-in reaches (:meth:`StaticModel.jump_in_pressure`: the
        pressure :data:`~brakecalc.features.JUMP_WINDOW_N` past the threshold force)."""
        from brakecalc.features import JUMP_WINDOW_N

        F_th = self.pedal_force_for(np.full(np.shape(self.A_mc), APPLIED_PRESSURE_BAR * BAR))
        return np.where(np.asarray(self.F_jump) > 0.0, self.pressure(F_th + JUMP_WINDOW_N), 0.0)

    def knee_pressure(self):
        """Pushrod force [N] and line pressure [Pa] at the knee, and where a design has one
        (:meth:`StaticModel.knee`'s fixed point, stopped once it no longer moves)."""
        n = np.shape(self.A_mc)
        if not self.boosted:
            return np.full(n, np.nan), np.full(n, np.nan), np.zeros(n, dtype=bool)
        p = 0.0
        for _ in range(12):
            F_in, p_new = knee_point(self.F_max, self.B, self.A_mc, self.eta,
                                     self.return_spring_force(p), self.mc_spring_force(p))
            p_new = np.maximum(p_new, 0.0)
            settled = np.all(np.abs(np.nan_to_num(p_new - p)) <= 1e-9 * np.abs(
                np.nan_to_num(p_new)))
            p = p_new
            if settled:
                break
        has = np.isfinite(self.F_max) & (np.asarray(self.B) > 1.0)
        return np.maximum(F_in, self.F_th), np.where(has, p, 0.0), has

    def knee(self) -> dict:
        """Knee point arrays (:meth:`StaticModel.knee`); NaN where a design has no knee."""
        F_in, p, has = self.knee_pressure()
        return {"pushrod_force_N": np.where(has, F_in, np.nan),
                "pedal_force_N": np.where(has, self.pedal_force_for(p), np.nan),
                "pressure_bar": np.where(has, p / BAR, np.nan),
                "deceleration_mps2": np.where(has, self.deceleration(p), np.nan)}


class _Chunk:
    """One chunk's models, by mode, and the pressures several outputs share, computed once."""

    def __init__(self, params: BrakeSystem, si, n: int, mode: str):
        self.params, self.si, self.n, self.mode = params, si, n, mode
        self._models: dict[str, BatchStaticModel] = {}
        self._memo: dict = {}

    def model(self, mode: str | None = None) -> BatchStaticModel:
        mode = mode or self.mode
        if mode not in self._models:
            self._models[mode] = BatchStaticModel(self.params, self.si, mode)
        return self._models[mode]

    def memo(self, key, compute: Callable):
        if key not in self._memo:
            self._memo[key] = compute()
        return self._memo[key]

    def full(self, value) -> np.ndarray:
        return np.broadcast_to(np.asarray(value, dtype=float), (self.n,)).copy()

    def p_at_decel(self, a_mps2: float, mode=None):
        m = self.model(mode)
        return self.memo(("p_a", a_mps2, m.mode), lambda: self.full(m.pressure_to_reach(a_mps2)))

    def p_at_force(self, F_N: float, mode=None):
        m = self.model(mode)
        # the knee, where it is known already, starts the bracket on the right piece
        knee = self._memo.get(("knee", m.mode))
        kinks = () if knee is None else (np.where(knee[2], knee[1], np.nan),)
        return self.memo(("p_F", F_N, m.mode), lambda: self.full(m.pressure(F_N, kinks)))

    def knee(self, key: str):
        """One figure of the knee point; the pedal force and deceleration only when asked."""
        m = self.model()
        F_in, p, has = self.memo(("knee", self.mode), m.knee_pressure)
        compute = {"pushrod_force_N": lambda: F_in, "pressure_bar": lambda: p / BAR,
                   "pedal_force_N": lambda: m.pedal_force_for(p),
                   "deceleration_mps2": lambda: m.deceleration(p)}[key]
        return np.where(has, self.memo(("knee", key, self.mode), compute), np.nan)


def _at_decel(a_g: float, what: str, mode=None):
    def compute(c: _Chunk):
        p = c.p_at_decel(a_g * G, mode)
        m = c.model(mode)
        with np.errstate(invalid="ignore"):
            value = m.pedal_force_for(p) if what == "force" else m.travel(p) * 1e3
        return np.where(np.isfinite(p), value, np.nan)
    return compute


def _at_500(what: str, mode=None):
    def compute(c: _Chunk):
        p, m = c.p_at_force(500.0, mode), c.model(mode)
        return m.deceleration(p) if what == "decel" else m.travel(p) * 1e3
    return compute


def _knee(key: str):
    return lambda c: c.knee(key)


def _finite_or_nan(x):
    x = np.asarray(x, dtype=float)
    return np.where(np.isfinite(x), x, np.nan)


def _distribution(c: _Chunk):
    m = c.model()
    total = m.gain_front + m.gain_rear
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, m.gain_rear / total, np.nan)


#: output name → computation on a chunk (the names and meaning of ``brakecalc calc``'s
#: summary, features and degraded figures)
BATCH_OUTPUTS: dict[str, Callable[[_Chunk], np.ndarray]] = {
    "pedal_ratio": lambda c: c.model().L_p,
    "boost_ratio": lambda c: c.model().B,
    "master_cylinder_area_mm2": lambda c: c.model().A_mc * 1e6,
    "max_assist_force_N": lambda c: _finite_or_nan(c.model().F_max),
    "boost_start_pedal_force_N": lambda c: (c.model().boost_start_pedal_force()
                                            if c.model().boosted else np.nan),
    "jump_in_pressure_bar": lambda c: c.model().jump_in_pressure() / BAR,
    "knee_point.pushrod_force_N": _knee("pushrod_force_N"),
    "knee_point.pedal_force_N": _knee("pedal_force_N"),
    "knee_point.pressure_bar": _knee("pressure_bar"),
    "knee_point.deceleration_mps2": _knee("deceleration_mps2"),
    "brake_gain_front_N_per_bar": lambda c: c.model().gain_front * BAR,
    "brake_gain_rear_N_per_bar": lambda c: c.model().gain_rear * BAR,
    "brake_force_distribution_rear": _distribution,
    "pressure_bar_at_0_9g": lambda c: c.p_at_decel(0.9 * G) / BAR,
    "pedal_force_N_at_0_9g": _at_decel(0.9, "force"),
    "pedal_travel_mm_at_0_9g": _at_decel(0.9, "travel"),
    "deceleration_mps2_at_500N": _at_500("decel"),
    "pedal_travel_mm_at_500N": _at_500("travel"),
}
for _level in DECELERATION_LEVELS_G:
    _tag = f"{_level:g}".replace(".", "_")
    BATCH_OUTPUTS[f"pedal_force_at_{_tag}g_N"] = _at_decel(_level, "force")
    BATCH_OUTPUTS[f"pedal_travel_at_{_tag}g_mm"] = _at_decel(_level, "travel")
# the static curve does not fall, so a feature read where it first reaches a level is the
# model's exact inverse there (the features read it between the points of a fine curve)
BATCH_OUTPUTS["threshold_force_N"] = (
    lambda c: c.full(c.model().pedal_force_for(APPLIED_PRESSURE_BAR * BAR)))
for _level in TRAVEL_LEVELS_BAR:
    BATCH_OUTPUTS[f"travel_at_{_level:g}_bar_mm"] = (
        lambda c, p=_level * BAR: c.full(c.model().travel(p) * 1e3))
for _mode in ("booster_failed", "primary_failed", "secondary_failed"):
    BATCH_OUTPUTS[f"degraded.{_mode}.deceleration_mps2_at_500N"] = _at_500("decel", _mode)
    BATCH_OUTPUTS[f"degraded.{_mode}.pedal_travel_mm_at_500N"] = _at_500("travel", _mode)
    BATCH_OUTPUTS[f"degraded.{_mode}.pressure_bar_at_0_9g"] = (
        lambda c, m=_mode: c.p_at_decel(0.9 * G, m) / BAR)
    BATCH_OUTPUTS[f"degraded.{_mode}.pedal_force_N_at_0_9g"] = _at_decel(0.9, "force", _mode)
    BATCH_OUTPUTS[f"degraded.{_mode}.pedal_travel_mm_at_0_9g"] = _at_decel(0.9, "travel", _mode)



def _travel_at_09g_or_max(c: _Chunk):
    """Pedal travel [mm] at 0.9 g, or at the end of calc's curve where 0.9 g is not reached
    (the check ``limpert_pedal_travel``)."""
    m = c.model()
    p_09 = c.p_at_decel(0.9 * G)
    knee_force = np.nan_to_num(c.knee("pedal_force_N"), nan=0.0)
    p_end = m.pressure(np.maximum(500.0, 1.3 * knee_force))
    return np.where(np.isfinite(p_09), m.travel(np.nan_to_num(p_09)), m.travel(p_end)) * 1e3


def _stopping_distance(c: _Chunk):
    from brakecalc.checks import stopping_distance_m

    a = BATCH_OUTPUTS["deceleration_mps2_at_500N"](c)
    return np.vectorize(stopping_distance_m, otypes=[float])(100.0, a)  # its one definition


#: the checks' values (brakecalc.checks.CRITERIA) but the adhesion one, which reads a curve
BATCH_OUTPUTS.update({
    "checks.r13h_type0": BATCH_OUTPUTS["deceleration_mps2_at_500N"],
    "checks.r13h_type0_stopping_distance": _stopping_distance,
    "checks.r13h_assistance_failure":
        BATCH_OUTPUTS["degraded.booster_failed.deceleration_mps2_at_500N"],
    "checks.r13h_circuit_failure": lambda c: np.minimum(
        BATCH_OUTPUTS["degraded.primary_failed.deceleration_mps2_at_500N"](c),
        BATCH_OUTPUTS["degraded.secondary_failed.deceleration_mps2_at_500N"](c)),
    "checks.limpert_pedal_travel": _travel_at_09g_or_max,
    "checks.knee_point_pressure": BATCH_OUTPUTS["knee_point.pressure_bar"],
    "checks.booster_sensitivity": BATCH_OUTPUTS["boost_start_pedal_force_N"],
})


def batch_outputs(params: BrakeSystem, values: dict[str, np.ndarray], outputs,
                  mode: str = "normal") -> dict[str, np.ndarray]:
    """The :data:`BATCH_OUTPUTS` named in ``outputs`` for designs ``values`` (path → array in
    engineering units, all of one length), each an array over the designs; NaN where a figure
    does not exist for a design (0.9 g out of the road's reach, no knee)."""
    n = len(next(iter(values.values())))
    chunk = _Chunk(params, batch_si(params, values), n, mode)
    # the knee first: the pressure at a pedal force brackets its solution with it
    order = sorted(outputs, key=lambda name: not name.startswith("knee_point."))
    with np.errstate(invalid="ignore", divide="ignore"):
        values = {name: chunk.full(BATCH_OUTPUTS[name](chunk)) for name in order}
    return {name: values[name] for name in outputs}
