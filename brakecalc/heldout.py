"""Held-out rig records: made by laws the diagnosis does not fit, with a known answer.

The diagnosis and calibration are tuned on records the dynamic model made; this generator
makes records they have not seen. A record is the model's simulation of a car **without**
the effect under test, transformed by the effect's own physical law, which is none of the
catalogue's:

* a volume taken by the brakes adds pedal travel ``ratio × V(p) / A_mc`` at the pressure it is
  taken at (the massless limit: exact for the travel-controlled robot): a clearance taken up
  smoothly over a 0-1 bar band, a compliance not linear in pressure (``V ∝ p^0.6``),
  air compressed adiabatically, a dead stroke taken with the first 0.05 bar;
* a force at the pedal ``± (F0 + k p)`` against the motion: friction that grows with
  pressure, at the pedal (the pressure at a given travel is unchanged, so its answer is the
  catalogue's pedal friction: the master-cylinder seals' friction moves the pressure by bars
  under the travel robot); ``c ṡ``: a damper at the pedal (the catalogue's pedal damping: the
  master cylinder's damping reaches the pedal divided by the pedal ratio and the booster's
  multiplication); ``k ṡ |ṡ|``: an orifice damper at the pedal, quadratic in speed, which no
  catalogue law is;
* base parameters off their design values, within and beyond tolerance;
* sensor zero offsets, gains and pure delays;
* noise of 0.1 bar, 1 N and 0.05 mm at 100 Hz to 2 kHz.

:data:`CASES` lists them with the answer (:class:`Case`); :func:`make_record` builds one,
:func:`score_case` grades a diagnosis of it (right, in the alternatives, wrong, nothing).
``benchmarks/bench_heldout.py`` runs them all and prints the confusion matrix.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

__all__ = ["Case", "CASES", "make_record", "score_case", "start_model", "NOISE"]

#: Sensor noise of the records (standard deviation, canonical units)
NOISE = {"pedal_travel_mm": 0.05, "pedal_force_N": 1.0, "pressure_primary_bar": 0.1,
         "pressure_secondary_bar": 0.1}

#: The laws that act as a force at the pedal (the others take a volume), and the effects a
#: starting model for any of them lacks: the hysteresis and rate effects of the catalogue
_FORCE_LAWS = ("pressure_friction", "damper", "orifice_damper")
_FORCE_LOOK_ALIKES = ("seal_friction", "viscous_damping", "booster_hysteresis", "pedal_friction")
#: The effects a starting model lacks for each law, with its look-alikes (as the tests do)
_REMOVED = {
    "clearance_band": ("pad_clearance", "residual_air", "seal_deformation"),
    "power_compliance": ("line_compliance", "residual_air", "seal_deformation"),
    "adiabatic_air": ("residual_air", "seal_deformation", "pad_clearance"),
    "dead_stroke": ("dead_travel", "pad_clearance", "residual_air"),
    **{law: _FORCE_LOOK_ALIKES for law in _FORCE_LAWS},
}
#: The catalogue effects that name each law correctly
ANSWER = {"clearance_band": {"pad_clearance"}, "power_compliance": {"line_compliance"},
          "adiabatic_air": {"residual_air"}, "dead_stroke": {"dead_travel"},
          "pressure_friction": {"pedal_friction"}, "damper": {"pedal_damping"},
          "orifice_damper": {"pedal_damping"}}


@dataclass(frozen=True)
class Case:
    """One held-out record: the laws in it, the base and sensor changes, the answer."""

    name: str
    laws: dict = field(default_factory=dict)  # law -> size
    base: dict = field(default_factory=dict)  # parameter path -> factor on its design value
    sensors: dict = field(default_factory=dict)  # channel -> {"offset", "gain", "delay_s"}
    rate_hz: float = 200.0
    drive: str = "travel"  # "force": the case is driven by its force (--drive force)
    seed: int = 1
    peak_mm: float = 70.0

    @property
    def expected(self) -> set:
        """The catalogue effects a right answer names (empty: nothing is missing)."""
        return set().union(*(ANSWER[law] for law in self.laws)) if self.laws else set()

    @property
    def removed(self) -> tuple:
        """Effects out of the starting model (and of the simulated car)."""
        out = []
        for law in self.laws:
            out += [e for e in _REMOVED[law] if e not in out]
        return tuple(out)


def start_model(case: Case):
    """The design car without the case's effects and their look-alikes."""
    from brakecalc.effects import without
    from brakecalc.params import default

    return without(default(), case.removed)


def robot_drive(peak_mm: float, speeds=(50.0, 100.0), hold_s=0.8, rest_s=0.3,
                label: str = "held-out robot drive"):
    """The brake robot's travel ramps at each speed [mm/s], each to ``peak_mm`` [mm] with a
    hold of ``hold_s`` [s] and a rest of ``rest_s`` [s] before it, in one drive."""
    from brakecalc.dynamic import inputs

    t, s = [0.0], [0.0]
    for v in speeds:
        ramp = peak_mm / v
        for dt, value in ((rest_s, 0.0), (ramp, peak_mm), (hold_s, peak_mm), (ramp, 0.0)):
            t.append(t[-1] + dt)
            s.append(value)
    t.append(t[-1] + rest_s)
    s.append(0.0)
    return inputs.from_table(np.array(t), np.array(s), "travel", label)


def _volume_mm3(law: str, size: float, p_bar: np.ndarray, params) -> np.ndarray:
    """Fluid volume the law takes at a pressure [mm³]."""
    p = np.clip(p_bar, 0.0, None)
    if law == "clearance_band":  # size: clearance per piston [mm], taken over 0-1 bar
        area = 0.0
        for axle in ("front", "rear"):
            d = params.get(f"{axle}.piston_diameter")
            area += 2 * math.pi / 4 * d ** 2 * params.get(f"{axle}.pistons_per_caliper")
        u = np.clip(p / 1.0, 0.0, 1.0)
        return size * area * u * u * (3 - 2 * u)
    if law == "power_compliance":  # size: volume at 50 bar [mm³], V ∝ p^0.6
        return size * (p / 50.0) ** 0.6
    if law == "adiabatic_air":  # size: air at atmospheric pressure [mm³], γ = 1.4
        return size * (1.0 - (1.0 / (1.0 + p)) ** (1 / 1.4))
    if law == "dead_stroke":  # size: master-cylinder stroke [mm], taken by 0.05 bar
        bore = params.get("master_cylinder.bore")
        return size * math.pi / 4 * bore ** 2 * (1.0 - np.exp(-p / 0.05))
    raise KeyError(law)


def make_record(case: Case):
    """The case's record as a :class:`~brakecalc.fileio.rigdata.RigData` (canonical
    channels, noise added), and the simulated car's parameter set."""
    from brakecalc.dynamic import simulate
    from brakecalc.fileio.rigdata import RigData

    car = start_model(case)
    if case.base:
        car = car.with_values({p: car.get(p) * f for p, f in case.base.items()})
    frame = simulate(car, "full", robot_drive(case.peak_mm), rate_hz=case.rate_hz).to_frame()
    t = frame["time_s"].to_numpy(float)
    s = frame["pedal_travel_mm"].to_numpy(float)
    F = frame["pedal_force_N"].to_numpy(float)
    p = frame["pressure_primary_bar"].to_numpy(float)
    ratio = car.pedal.effective_ratio
    a_mc = math.pi / 4 * car.get("master_cylinder.bore") ** 2
    speed = np.gradient(s, t)  # [mm/s]
    if case.drive == "force":
        # the robot model's force at zero travel is the linkage's preload (the booster's input
        # springs, 8.7 N at the pad), which a rig does not read: the pad rests on its stop and
        # nothing pushes it. Driven by its force, the record would show it as a force-sensor
        # offset. (Driven by its travel, the model has the same preload, so those records keep it)
        F = np.where(s > 0.0, F, 0.0)
    for law, size in case.laws.items():
        if law in _FORCE_LAWS:
            continue
        s = s + ratio * _volume_mm3(law, size, p, car) / a_mc
    for law, size in case.laws.items():
        if law == "pressure_friction":  # size: F0 [N]; grows by size/100 N per bar
            F = F + np.tanh(speed / 2.0) * (size + size / 100.0 * np.clip(p, 0, None))
        elif law == "damper":  # size: N per mm/s at the pedal
            F = F + size * speed
        elif law == "orifice_damper":  # size: N at 100 mm/s, quadratic in the speed
            F = F + size * (speed / 100.0) * np.abs(speed / 100.0)
    # a foot's force sensor reads no pull: on a fast release against a damper the pad leaves it
    F = np.maximum(F, 0.0)
    out = {"time_s": t, "pedal_travel_mm": s, "pedal_force_N": F,
           "pressure_primary_bar": p,
           "pressure_secondary_bar": frame["pressure_secondary_bar"].to_numpy(float)}
    rng = np.random.default_rng(case.seed)
    for c, sigma in NOISE.items():
        out[c] = out[c] + rng.normal(0.0, sigma, t.size)
    for c, terms in case.sensors.items():
        x = out[c]
        if terms.get("delay_s"):
            x = np.interp(t - terms["delay_s"], t, x)
        out[c] = terms.get("gain", 1.0) * x + terms.get("offset", 0.0)
    data = pd.DataFrame(out)
    return RigData(data=data, meta={"file": None, "sheet": case.name, "n_rows": len(data)}), car


def score_case(case: Case, result) -> dict:
    """Grade a diagnosis of a case: ``right`` (the best candidate is the answer; for a record
    with nothing missing: nothing added), ``alternatives`` (the answer among the
    alternatives), ``wrong``, ``nothing`` (nothing added where something is missing); and the
    share of the excess score removed, ``(s0 - s1) / (s0 - 1)``."""
    kept = [s for s in result.steps if s.direction == "added" and s.effect in result.found]
    named = {s.effect for s in kept}
    alts = set().union(*({*s.alternatives} for s in kept)) if kept else set()
    expected = case.expected
    if not expected:
        grade = "right" if not named else "wrong"
    elif not named:
        grade = "nothing"
    elif expected <= named:
        grade = "right"
    elif expected <= named | alts:
        grade = "alternatives"
    else:
        grade = "wrong"
    s0, s1 = result.initial_error.score, result.final_error.score
    removed = (s0 - s1) / (s0 - 1.0) if s0 and s0 > 1.0 else None
    return {"case": case.name, "grade": grade, "expected": sorted(expected),
            "named": sorted(named), "alternatives": sorted(alts), "score_before": s0,
            "score_after": s1, "excess_removed": removed,
            "findings": result.calibration.findings() if result.calibration else []}


def _cases() -> list[Case]:
    off = {"pressure_primary_bar": {"offset": 0.3}, "pedal_force_N": {"offset": 4.0},
           "pedal_travel_mm": {"offset": 0.4}}
    gain = {"pressure_primary_bar": {"gain": 1.03}, "pressure_secondary_bar": {"gain": 0.98}}
    delay = {"pressure_primary_bar": {"delay_s": 0.015},
             "pressure_secondary_bar": {"delay_s": 0.015}}
    within = {"booster.boost_ratio": 0.94, "master_cylinder.bore": 1.003,
              "fluid.bulk_modulus": 0.85}
    beyond = {"booster.boost_ratio": 0.85}
    out = []
    for i, rate in enumerate((100.0, 200.0, 1000.0, 2000.0)):
        out.append(Case(f"clean_{rate:.0f}Hz", rate_hz=rate, seed=i + 1))
    for i, rate in enumerate((200.0, 1000.0)):
        out.append(Case(f"base_within_{rate:.0f}Hz", base=within, rate_hz=rate, seed=i + 5))
        out.append(Case(f"base_beyond_{rate:.0f}Hz", base=beyond, rate_hz=rate, seed=i + 7))
    out += [Case("offsets", sensors=off, seed=9), Case("gains", sensors=gain, seed=10),
            Case("delays", sensors=delay, seed=11),
            Case("sensors_all_1000Hz", sensors={**off, **delay}, rate_hz=1000.0, seed=12)]
    shapes = {"clearance_band": (0.1, 0.2), "power_compliance": (1200.0, 2400.0),
              "adiabatic_air": (300.0, 600.0), "dead_stroke": (1.5, 3.0),
              "pressure_friction": (25.0, 50.0), "damper": (0.3, 0.6),
              "orifice_damper": (20.0, 40.0)}
    peaks = {"power_compliance": 45.0}
    for law, sizes in shapes.items():
        for j, size in enumerate(sizes):
            rate = 1000.0 if law == "damper" or j else 200.0
            out.append(Case(f"{law}_{size:g}_{rate:.0f}Hz", laws={law: size}, rate_hz=rate,
                            seed=20 + j, peak_mm=peaks.get(law, 70.0)))
    out += [
        Case("clearance_band+pressure_friction", laws={"clearance_band": 0.15,
                                                       "pressure_friction": 40.0}, seed=40),
        Case("adiabatic_air+pressure_friction", laws={"adiabatic_air": 500.0,
                                                      "pressure_friction": 40.0}, seed=41),
        Case("force_clean", drive="force", seed=42),
        Case("force_pressure_friction", laws={"pressure_friction": 40.0}, drive="force",
             seed=43),
        Case("force_clearance_band", laws={"clearance_band": 0.15}, drive="force", seed=44),
        Case("force_base_beyond", base=beyond, drive="force", seed=45),
        Case("clearance_band+base+offsets", laws={"clearance_band": 0.15},
             base={"booster.boost_ratio": 0.95}, sensors=off, seed=46),
        Case("pressure_friction+gains", laws={"pressure_friction": 40.0}, sensors=gain,
             seed=47),
        Case("dead_stroke+delays_2000Hz", laws={"dead_stroke": 2.0}, sensors=delay,
             rate_hz=2000.0, seed=48),
        Case("adiabatic_air+beyond", laws={"adiabatic_air": 400.0}, base=beyond, seed=49),
        Case("clean_500Hz", rate_hz=500.0, seed=50),
        Case("force_base_within", base=within, drive="force", seed=51),
        Case("force_adiabatic_air", laws={"adiabatic_air": 500.0}, drive="force", seed=52),
        Case("force_dead_stroke", laws={"dead_stroke": 2.0}, drive="force", seed=53),
        Case("force_damper_1000Hz", laws={"damper": 0.5}, drive="force", rate_hz=1000.0,
             seed=54),
        Case("force_power_compliance", laws={"power_compliance": 1800.0}, drive="force",
             peak_mm=45.0, seed=55),
        Case("clearance_band_0.15_2000Hz", laws={"clearance_band": 0.15}, rate_hz=2000.0,
             seed=56),
        Case("pressure_friction_40_100Hz", laws={"pressure_friction": 40.0}, rate_hz=100.0,
             seed=57),
    ]
    return out


#: The held-out cases
CASES: list[Case] = _cases()
