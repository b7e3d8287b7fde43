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
from brakecalc.heldout import NOISE as HELDOUT_NOISE
from brakecalc.heldout import robot_drive as heldout_robot_drive
from brakecalc.params import BrakeSystem, default

#: Sensor noise (standard deviation) per channel, canonical units: the held-out generator's
NOISE = HELDOUT_NOISE

#: Effects that leave similar marks on a record: removed together so that the diagnosis must
#: choose among them
LOOK_ALIKES = {
    # the low-pressure look-alikes: travel taken at (almost) no pressure (with the dead stroke
    # out together with air or clearance a piston rests on the port edge:
    # tests/dynamic/test_robustness.py)
    "dead_travel": ("dead_travel", "pad_clearance", "residual_air"),
    "pad_clearance": ("pad_clearance", "residual_air", "seal_deformation"),
    "residual_air": ("residual_air", "seal_deformation", "pad_clearance"),
    "seal_deformation": ("seal_deformation", "residual_air", "pad_clearance"),
    "line_compliance": ("line_compliance", "residual_air", "seal_deformation"),
    "seal_friction": ("seal_friction", "viscous_damping", "booster_hysteresis"),
    "viscous_damping": ("seal_friction", "viscous_damping", "booster_hysteresis"),
    "booster_hysteresis": ("seal_friction", "viscous_damping", "booster_hysteresis"),
    "booster_jump_in": ("booster_jump_in", "booster_knee", "pad_clearance"),
    "booster_knee": ("booster_knee", "line_compliance", "booster_jump_in"),
    "pedal_friction": ("pedal_friction", "seal_friction", "booster_hysteresis"),
    "pedal_damping": ("pedal_damping", "viscous_damping", "booster_hysteresis"),
}

#: Realistic size of each effect in the hidden-effect data: the value of its first fitted
#: parameter; the effect's other parameters scale with it as in the diagnosis
#: (brakecalc.diagnose.fitting.effect_values). Realistic ranges and thesis values.
REALISTIC = {
    "dead_travel": 2.0,         # mm of master-cylinder stroke
    "pad_clearance": 0.2,       # mm per piston (front; rear scales: 0.2 mm)
    "residual_air": 0.4,        # cm³ of air at atmospheric pressure
    "seal_deformation": 8.42,   # mm³, the thesis FEA tables (the defaults)
    "line_compliance": 10.0,    # mm³/(bar·m) of hose, with caliper and pad compliance scaled:
                                # 0.04 cm³/bar in all
    "seal_friction": 55.0,      # N Coulomb friction at the primary piston
    "viscous_damping": 600.0,   # N·s/m at the pushrod / primary piston
    "booster_jump_in": 0.6,     # mm reaction-disc gap: ≈ 715 N of output, ≈ 19 bar, the top
                                # of the realistic range; below ≈ 0.4 mm (≈ 450 N) the
                                # booster's own output at its threshold force (B · F_th) is
                                # above the jump-in: invisible
    "booster_knee": 0.6,        # bar depression
    "booster_hysteresis": 20.0,  # N poppet-spring preload: half the default 40 N, so that the
                                 # hidden size is none of the fit's starting points (30, 9 and
                                 # 90 N)
    "pedal_friction": 10.0,     # N Coulomb friction at the pedal pad, with 0.01 × the pedal
                                # force (the share scales with it from the default 5 N, 0.005)
    "pedal_damping": 400.0,     # N·s/m at the pedal pad: 20 N at the robot's 50 mm/s
}


def robot_drive(peak_mm: float = 70.0, speeds=(50.0, 100.0), hold_s: float = 0.8,
                rest_s: float = 0.3):
    """Travel ramps at each speed, each to ``peak_mm`` with a hold, in one record."""
    return heldout_robot_drive(peak_mm, speeds, hold_s, rest_s, "robot travel ramps")


#: Peak pedal travel of the robot drive for a hidden effect, where not 70 mm. Line compliance
#: is out of the starting model in both cases, so the lines and calipers are rigid: to follow
#: 70 mm of travel that model needs 2615 N (277 bar) of pedal force, more than the 2500 N a
#: travel drive may ask of the dynamic model; with the knee hidden the truth itself is rigid
#: and saturated (2364 N at 68 mm). At 65 mm: 2196 N (line-compliance start) and 2115 N (knee
#: truth). (The line-compliance truth, 0.04 cm³/bar, needs 256 N at 70 mm.)
PEAK_MM = {"line_compliance": 65.0, "booster_knee": 65.0}


def case_drive(effect: str):
    """The robot drive for the record in which ``effect`` is hidden."""
    return robot_drive(peak_mm=PEAK_MM.get(effect, 70.0))


def hidden_truth(effects: tuple[str, ...] = (), scale: float = 1.0,
                 off: tuple[str, ...] = ()) -> BrakeSystem:
    """The default car with the given effects at ``scale`` × their realistic size and
    the ``off`` effects out of the model."""
    from brakecalc.diagnose.fitting import effect_values as _effect_values
    from brakecalc.effects import CATALOGUE, with_effects

    reference = default()
    params = with_effects(without(reference, [e for e in off if e not in effects]), effects)
    values = {}
    for effect in effects:
        first = CATALOGUE[effect].fit[0]
        size = REALISTIC[effect] * (scale if effect != "booster_knee" else 1.0)
        values.update(_effect_values(effect, {first: size}, reference))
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
