"""A vehicle stop in the time domain: the dynamic model's deceleration from a speed to rest.

:func:`vehicle_stop` drives the dynamic model with a human force ramp or a robot travel ramp
that is then held, integrates the vehicle's speed and distance from the deceleration it gives
(the adhesion-limited deceleration of :mod:`brakecalc.static` at the simulated wheel
pressures; rolling and air resistance left out, as the regulation's figures leave them), and
reads the stop as UN R13-H does: stopping distance from the first pedal movement, the mean
fully developed deceleration between 0.8 v₀ and 0.1 v₀ (:func:`mfdd`, Annex 4) and the
build-up time (:func:`brakecalc.features.response_time`: from the pedal input leaving rest to
90 % of the peak deceleration). :meth:`StopResult.checks` evaluates the R13-H limits of
:mod:`brakecalc.checks` on the simulated stop: the type-0 MFDD and stopping distance in normal
operation, the assistance-failure and circuit-failure limits in the degraded configurations,
each with the pedal force the regulation allows (≤ 500 N).

:data:`THESIS_CAR_TESTS` are the thesis's car tests (section 4.7 and 6.10: the brake robot at
27 mm and 50 mm/s and a human driver, from 50 and 80 km/h, with the car's measured axle loads)
as ready examples, each with what the thesis measured.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from brakecalc.errors import ParameterError

KMH = 1 / 3.6  # [m/s per km/h]
#: the MFDD's speed window, shares of the initial speed (UN R13-H Annex 4)
MFDD_FROM, MFDD_TO = 0.8, 0.1
#: a stop's drive is held this long at most [s]; a car that has not stopped by then has not
#: stopped (a few m/s² of deceleration stop any car within it)
MAX_HOLD_S = 120.0
#: configurations → the R13-H criterion their stop is held to
CRITERION_OF = {"full": "r13h_type0", "booster_failed": "r13h_assistance_failure",
                "circuit_failed": "r13h_circuit_failure"}

#: the car's measured axle loads at the thesis's car tests (thesis 4.7) [N]
CAR_TEST_LOADS = {"vehicle.front_axle_load": 10320.0, "vehicle.rear_axle_load": 7358.0}
#: the thesis car tests (4.7.2, 6.10) as examples: drive and what the thesis measured
THESIS_CAR_TESTS = {
    "thesis_robot_50kmh": {"v0_kmh": 50.0,
                           "drive": {"travel_ramp": {"peak_mm": 27.0, "speed_mm_per_s": 50.0}},
                           "thesis": "brake robot to 27 mm at 50 mm/s: about 20 bar at the "
                                     "front, 2.5 m/s² reached after about 3 s (6.10)"},
    "thesis_robot_80kmh": {"v0_kmh": 80.0,
                           "drive": {"travel_ramp": {"peak_mm": 27.0, "speed_mm_per_s": 50.0}},
                           "thesis": "brake robot to 27 mm at 50 mm/s from 80 km/h: 15 bar at "
                                     "28 N, the deceleration rising quickly after 1 s (6.10)"},
    "thesis_human_50kmh": {"v0_kmh": 50.0,
                           "drive": {"force_ramp": {"peak_N": 30.0, "rate_N_per_s": 30.0}},
                           "thesis": "human driver: about 20 bar with 30 N to stop from "
                                     "50 km/h (6.10)"},
    "thesis_human_80kmh": {"v0_kmh": 80.0,
                           "drive": {"force_ramp": {"peak_N": 40.0, "rate_N_per_s": 30.0}},
                           "thesis": "human driver: about 28 bar with 40 N to stop from "
                                     "80 km/h (6.10)"},
}


def mfdd(v0_kmh, s_b, s_e):
    r"""Mean fully developed deceleration, UN R13-H Annex 4.

    .. math:: d_m = \frac{v_b^2 - v_e^2}{25.92\,(s_e - s_b)}, \quad v_b = 0.8 v_0,\;
              v_e = 0.1 v_0

    Parameters
    ----------
    v0_kmh : float or array
        Initial speed [km/h]
    s_b, s_e : float or array
        Distances travelled when the speed is 0.8 v₀ and 0.1 v₀ [m]

    Returns
    -------
    float or array
        MFDD [m/s²]

    Examples
    --------
    >>> # a constant 6.43 m/s² from 100 km/h: s = (v0² − v²)/(2 a) in m/s
    >>> a, v0 = 6.43, 100 / 3.6
    >>> s_b, s_e = (v0**2 - (0.8 * v0)**2) / (2 * a), (v0**2 - (0.1 * v0)**2) / (2 * a)
    >>> round(mfdd(100.0, s_b, s_e), 4)
    6.43
    """
    v_b, v_e = MFDD_FROM * np.asarray(v0_kmh, float), MFDD_TO * np.asarray(v0_kmh, float)
    return (v_b ** 2 - v_e ** 2) / (25.92 * (np.asarray(s_e, float) - np.asarray(s_b, float)))


def stop_kinematics(t, a, v0_mps):
    """Speed [m/s] and distance [m] at times ``t`` [s] of a car decelerating at ``a`` [m/s²]
    from ``v0_mps``, trapezoidal in time, the speed held at zero once reached; and the time
    the car stops [s] (``None`` if it does not)."""
    t, a = np.asarray(t, float), np.asarray(a, float)
    dv = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
    v_raw = v0_mps - dv
    stopped = np.flatnonzero(v_raw <= 0.0)
    t_stop = None
    if stopped.size:
        i = int(stopped[0])
        t_stop = float(t[i]) if i == 0 else float(
            t[i - 1] + v_raw[i - 1] / (v_raw[i - 1] - v_raw[i]) * (t[i] - t[i - 1]))
    v = np.maximum(v_raw, 0.0)
    if t_stop is not None:
        v = np.where(t >= t_stop, 0.0, v)
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    if t_stop is not None:  # the last piece to the stop is a triangle, not a trapezoid
        i = int(np.searchsorted(t, t_stop))
        if 0 < i < len(t):
            s_stop = s[i - 1] + 0.5 * v[i - 1] * (t_stop - t[i - 1])
            s = np.where(t >= t_stop, s_stop, s)
    return v, s, t_stop


def _distance_at_speed(v, s, level):
    """Distance [m] where the (falling) speed first reaches ``level`` [m/s]."""
    from brakecalc.signals import first_crossing

    return first_crossing(s, -np.asarray(v, float), -level)


@dataclass
class StopResult:
    """A simulated stop: channels against time, its figures, and the R13-H checks."""

    v0_kmh: float
    config: str
    drive: str
    frame: pd.DataFrame  # time_s, speed_mps, distance_m and the model's channels
    figures: dict
    notes: list[str] = field(default_factory=list)

    def to_frame(self) -> pd.DataFrame:
        return self.frame

    def summary(self) -> dict:
        return dict(self.figures)

    def checks(self) -> pd.DataFrame:
        """The R13-H criterion of the configuration evaluated on the simulated stop: the MFDD
        and the stopping distance against their limits at this speed, and the pedal force
        the regulation allows (≤ 500 N)."""
        from brakecalc.checks import stop_checks

        f = self.figures
        return stop_checks(self.v0_kmh, CRITERION_OF[self.config], f["mfdd_mps2"],
                           f["stopping_distance_m"], f["peak_pedal_force_N"])

    def to_dict(self) -> dict:
        from brakecalc.jsonable import clean, records

        return {"format": "brakecalc-stop/1", "v0_kmh": self.v0_kmh, "config": self.config,
                "drive": self.drive, "summary": clean(self.figures),
                "checks": records(self.checks()), "notes": list(self.notes)}


def _hold_for(v0_mps: float, ramp_s: float) -> float:
    # long enough for 2 m/s² once applied; extended if the car has not stopped
    return min(ramp_s + v0_mps / 2.0 + 1.0, MAX_HOLD_S)


def vehicle_stop(params, v0_kmh: float, config: str = "full", force_ramp: dict | None = None,
                 travel_ramp: dict | None = None) -> StopResult:
    """Simulate a stop from ``v0_kmh`` [km/h].

    Parameters
    ----------
    params : BrakeSystem
        Parameter set (the vehicle's axle loads and adhesion set the deceleration).
    v0_kmh : float
        Initial speed [km/h]
    config : str
        Configuration: ``full``, ``booster_failed`` or ``circuit_failed`` (a car test).
    force_ramp : dict, optional
        Human drive: ``{"peak_N": 300, "rate_N_per_s": 600}``, held.
    travel_ramp : dict, optional
        Robot drive: ``{"peak_mm": 27, "speed_mm_per_s": 50}``, held.
    """
    from brakecalc.dynamic import inputs
    from brakecalc.dynamic.solver import trajectory
    from brakecalc.features import response_time

    if not (isinstance(v0_kmh, (int, float)) and math.isfinite(v0_kmh) and 0 < v0_kmh <= 300):
        raise ParameterError(f"the initial speed must be between 0 and 300 km/h, not {v0_kmh!r}")
    if config not in CRITERION_OF:
        raise ParameterError(f"a vehicle stop needs a car configuration: "
                             f"{', '.join(CRITERION_OF)}, not {config!r}")
    if (force_ramp is None) == (travel_ramp is None):
        raise ParameterError("a stop needs one drive: a force ramp (human) or a travel ramp "
                             "(robot)")
    v0 = v0_kmh * KMH
    if force_ramp is not None:
        peak, rate = float(force_ramp["peak_N"]), float(force_ramp["rate_N_per_s"])
        ramp_s, what = peak / rate, f"force ramp to {peak:g} N at {rate:g} N/s, held"

        def make(hold):
            return inputs.from_table([0.0, ramp_s, ramp_s + hold], [0.0, peak, peak], "force",
                                     what)
    else:
        peak, speed = float(travel_ramp["peak_mm"]), float(travel_ramp["speed_mm_per_s"])
        ramp_s, what = peak / speed, f"travel ramp to {peak:g} mm at {speed:g} mm/s, held"

        def make(hold):
            return inputs.from_table([0.0, ramp_s, ramp_s + hold], [0.0, peak, peak], "travel",
                                     what)
    notes = []
    hold = _hold_for(v0, ramp_s)
    while True:
        cols = trajectory(params, config, make(hold))
        t, a = cols["time_s"], cols["deceleration_mps2"]
        v, s, t_stop = stop_kinematics(t, a, v0)
        if t_stop is not None or hold >= MAX_HOLD_S:
            break
        hold = min(4 * hold, MAX_HOLD_S)
    keep = t <= (t_stop if t_stop is not None else t[-1]) + 0.1
    frame = pd.DataFrame({"time_s": t, "speed_mps": v, "distance_m": s,
                          **{c: cols[c] for c in ("pedal_force_N", "pedal_travel_mm",
                                                  "pressure_primary_bar", "pressure_front_bar",
                                                  "pressure_rear_bar", "deceleration_mps2")}
                          })[keep].reset_index(drop=True)
    s_b = _distance_at_speed(v, s, MFDD_FROM * v0)
    s_e = _distance_at_speed(v, s, MFDD_TO * v0)
    figures = {
        "v0_kmh": v0_kmh,
        "stopping_distance_m": float(s[-1]) if t_stop is not None else None,
        "stopping_time_s": t_stop,
        "mfdd_mps2": float(mfdd(v0_kmh, s_b, s_e)) if s_e is not None else None,
        "build_up_time_s": response_time(frame["time_s"], frame[
            "pedal_force_N" if force_ramp is not None else "pedal_travel_mm"],
            frame["deceleration_mps2"]),
        "peak_deceleration_mps2": float(frame["deceleration_mps2"].max()),
        "peak_pedal_force_N": float(frame["pedal_force_N"].max()),
        "peak_pedal_travel_mm": float(frame["pedal_travel_mm"].max()),
        "peak_pressure_bar": float(frame["pressure_primary_bar"].max()),
        "distance_at_0_8_v0_m": s_b, "distance_at_0_1_v0_m": s_e,
    }
    if t_stop is None:
        notes.append(f"the car has not stopped within {t[-1]:.0f} s of holding the pedal: the "
                     f"deceleration ({figures['peak_deceleration_mps2']:.2f} m/s² at most) is "
                     f"too small")
    notes.append("rolling and air resistance are left out; the deceleration is the brakes', "
                 "limited by the road's adhesion (vehicle.road_adhesion)")
    return StopResult(float(v0_kmh), config, what, frame, figures, notes)


def thesis_car_test(name: str, params=None) -> StopResult:
    """One of :data:`THESIS_CAR_TESTS` on ``params`` (default: the thesis car)."""
    from brakecalc.params import default

    if name not in THESIS_CAR_TESTS:
        raise ParameterError(f"unknown car test {name!r}; available: "
                             f"{', '.join(THESIS_CAR_TESTS)}")
    test = THESIS_CAR_TESTS[name]
    params = (params or default()).with_values(CAR_TEST_LOADS)
    result = vehicle_stop(params, test["v0_kmh"], **test["drive"])
    result.notes.insert(0, f"the thesis measured: {test['thesis']}")
    return result
