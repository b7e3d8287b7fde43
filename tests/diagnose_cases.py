"""Synthetic rig records for the diagnosis tests and benchmark: an effect hidden in the data.

The "measurement" is the dynamic model (:func:`brakecalc.dynamic.simulate`) with the effect on at
a realistic size, driven like the thesis's brake robot (pedal travel ramps at 50 and 100 mm/s,
each with a hold), sampled at a rig rate and given Gaussian sensor noise of the sizes the issue
names (0.1 bar, 0.05 mm, 1 N). The diagnosis starts from the parameters with the effect and its
look-alikes removed, so that it has to choose among several candidates.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from brakecalc.dynamic import inputs, simulate
from brakecalc.effects import without
from brakecalc.fileio.rigdata import RigData
from brakecalc.params import BrakeSystem, default

#: Sensor noise (standard deviation) per channel, canonical units
NOISE = {"pedal_travel_mm": 0.05, "pedal_force_N": 1.0, "pressure_primary_bar": 0.1,
         "pressure_secondary_bar": 0.1}

#: Effects that leave similar marks on a record: removed together so that the diagnosis must
#: choose among them
LOOK_ALIKES = {
    # (the dynamic model of 96e5d3a does not converge with dead stroke and pad clearance both
    # out together with air or seal deformation, so the low-pressure groups hold three)
    "dead_travel": ("dead_travel", "residual_air", "seal_deformation"),
    "pad_clearance": ("pad_clearance", "residual_air", "seal_deformation"),
    "residual_air": ("residual_air", "dead_travel", "seal_deformation"),
    "seal_deformation": ("seal_deformation", "residual_air", "pad_clearance"),
    "line_compliance": ("line_compliance", "residual_air", "seal_deformation"),
    "seal_friction": ("seal_friction", "viscous_damping", "booster_hysteresis"),
    "viscous_damping": ("seal_friction", "viscous_damping", "booster_hysteresis"),
    "booster_hysteresis": ("seal_friction", "viscous_damping", "booster_hysteresis"),
    "booster_jump_in": ("booster_jump_in", "dead_travel", "booster_knee"),
    "booster_knee": ("booster_knee", "line_compliance", "booster_jump_in"),
}

#: Realistic sizes of each effect in the hidden-effect data (issue 5 ranges; thesis values)
REALISTIC = {
    "dead_travel": {"master_cylinder.dead_stroke": 2.0},
    "pad_clearance": {"front.running_clearance": 0.2, "rear.running_clearance": 0.2},
    "residual_air": {"fluid.entrained_air": 0.4},
    "seal_deformation": {},  # the thesis FEA tables (the defaults)
    "line_compliance": {"lines.hose_expansion": 30.0},
    "seal_friction": {"master_cylinder.primary_stiction": 60.0,
                      "master_cylinder.primary_coulomb": 55.0},
    "viscous_damping": {"master_cylinder.damping": 600.0},
    "booster_jump_in": {"booster.jump_in_pressure": 12.0},
    "booster_knee": {"booster.vacuum": 0.6},
    "booster_hysteresis": {"booster.vacuum_valve_clearance": 3.0},
}


def robot_drive(peak_mm: float = 70.0, speeds=(50.0, 100.0), hold_s: float = 0.8,
                rest_s: float = 0.3):
    """Travel ramps at each speed, each to ``peak_mm`` with a hold, in one record."""
    t, s = [0.0], [0.0]
    for v in speeds:
        ramp = peak_mm / v
        for dt, value in ((rest_s, 0.0), (ramp, peak_mm), (hold_s, peak_mm), (ramp, 0.0)):
            t.append(t[-1] + dt)
            s.append(value)
    t.append(t[-1] + rest_s)
    s.append(0.0)
    return inputs.from_table(np.array(t), np.array(s), "travel", "robot travel ramps")


def hidden_truth(effects: tuple[str, ...] = (), scale: float = 1.0,
                 off: tuple[str, ...] = ()) -> BrakeSystem:
    """The default car with the given effects at ``scale`` × their realistic size and
    the ``off`` effects out of the model."""
    params = without(default(), [e for e in off if e not in effects])
    values = {}
    for effect in effects:
        for path, value in REALISTIC[effect].items():
            values[path] = value * scale if effect != "booster_knee" else value
    if scale != 1.0:
        from brakecalc.effects import CATALOGUE

        for effect in effects:
            for par in CATALOGUE[effect].parameters:
                if par.path not in values and par.neutral == 0.0:
                    values[par.path] = params.get(par.path) * scale
    return params.with_values(values) if values else params


def rig_frame(truth: BrakeSystem, config: str = "full", rate_hz: float = 200.0, seed: int = 1,
              noise: dict | None = None, drive=None) -> pd.DataFrame:
    """Simulated rig record in canonical channels with sensor noise."""
    drive = drive or robot_drive()
    frame = simulate(truth, config, drive, rate_hz=rate_hz).to_frame()
    rng = np.random.default_rng(seed)
    noise = NOISE if noise is None else noise
    out = {"time_s": frame["time_s"].to_numpy()}
    for name, sigma in NOISE.items():
        values = frame[name].to_numpy(float)
        out[name] = values + rng.normal(0.0, noise.get(name, 0.0), values.size)
    return pd.DataFrame(out)


def rig(truth: BrakeSystem, **kwargs) -> RigData:
    """:func:`rig_frame` as a RigData, as read_rig_data would give it."""
    data = rig_frame(truth, **kwargs)
    return RigData(data=data, meta={"file": None, "sheet": "synthetic", "n_rows": len(data)})


def start_params(effect_ids) -> BrakeSystem:
    """The default car with these effects (and nothing else) removed."""
    return without(default(), effect_ids)
