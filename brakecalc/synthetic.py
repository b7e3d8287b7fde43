"""Simulated rig records: the packaged sample record, made by the dynamic model.

:func:`sample_rig_frame` simulates a pedal-force ramp, hold and release of the built-in thesis
car with two effects changed (:data:`SAMPLE_CHANGES`, so that a comparison shows errors) and
adds Gaussian sensor noise; :func:`write_sample_rig_data` writes it as the rig workbook that
the app's Compare and Diagnose pages and the tests use (:data:`SAMPLE_RIG_DATA`). Its metadata
says plainly that it is simulated. Regenerate it with::

    python -m brakecalc.synthetic --write-sample
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["SAMPLE_RIG_DATA", "SAMPLE_CHANGES", "SAMPLE_NOISE", "sample_rig_frame",
           "write_sample_rig_data"]

SAMPLE_RIG_DATA = Path(__file__).parent / "data" / "sample_rig_data.xlsx"

SAMPLE_NOTE = ("SIMULATED DATA, not a measurement: made by brakecalc.synthetic.sample_rig_frame "
               "from the dynamic model of the built-in thesis car ({changes}), with a time base "
               "and Gaussian sensor noise, for trying the comparison. Regenerate with "
               "`python -m brakecalc.synthetic --write-sample`.")

#: How the sample's "rig" differs from the default set, so that the comparison shows errors
#: (a 0.4 mm reaction-disc gap: a jump-in ≈ 4 bar below the default's)
SAMPLE_CHANGES = {"fluid.entrained_air": 0.4, "booster.reaction_disc_gap": 0.4}

#: Sensor noise of the sample (standard deviation, canonical units)
SAMPLE_NOISE = {"pedal_force_N": 1.0, "pedal_travel_mm": 0.2, "pressure_primary_bar": 0.3,
                "pressure_secondary_bar": 0.3, "deceleration_mps2": 0.05}


def sample_rig_frame(seed: int = 4, rate_hz: float = 200.0, peak_N: float = 300.0,
                     ramp_s: float = 2.0, hold_s: float = 1.0) -> tuple[pd.DataFrame, dict]:
    """A simulated rig record: pedal force ramp, hold and release, with sensor noise.

    Parameters
    ----------
    seed : int
        Seed of the noise [-]
    rate_hz : float
        Sample rate [Hz]
    peak_N : float
        Pedal force held [N]
    ramp_s, hold_s : float
        Duration of each ramp and of the hold [s]

    Returns
    -------
    (DataFrame, dict)
        Canonical channels, and the metadata (rig configuration, note that it is simulated).
    """
    from brakecalc.compare import predict_dynamic
    from brakecalc.params import default

    params = default().with_values(SAMPLE_CHANGES)
    changes = ", ".join(f"{k} = {v:g}" for k, v in SAMPLE_CHANGES.items())
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 2 * ramp_s + hold_s + 0.5, 1.0 / rate_hz)
    F = np.interp(t, [0, 0.25, 0.25 + ramp_s, 0.25 + ramp_s + hold_s, 0.25 + 2 * ramp_s + hold_s],
                  [0, 0, peak_N, peak_N, 0])
    pred = predict_dynamic(pd.DataFrame({"time_s": t, "pedal_force_N": F}), params, "full",
                           "pedal_force_N")
    out = {"time_s": t, "pedal_force_N": F + rng.normal(0, SAMPLE_NOISE["pedal_force_N"], t.size)}
    for name in ("pedal_travel_mm", "pressure_primary_bar", "pressure_secondary_bar",
                 "deceleration_mps2"):
        out[name] = pred[name].to_numpy(float) + rng.normal(0, SAMPLE_NOISE[name], t.size)
    meta = {
        "rig_configuration": "full",
        "vacuum_bar": params.booster.vacuum,
        "fluid_temperature_C": 20,
        "date": "simulated",
        "operator": "brakecalc",
        "notes": SAMPLE_NOTE.format(changes=changes),
        "simulated": True,
    }
    return pd.DataFrame(out).round(4), meta


def write_sample_rig_data(path=SAMPLE_RIG_DATA) -> Path:
    """Regenerate the packaged sample rig data (``brakecalc/data/sample_rig_data.xlsx``)."""
    from brakecalc.fileio.rigtemplate import write_rig_data

    data, meta = sample_rig_frame()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return write_rig_data(data, path, meta=meta)


if __name__ == "__main__":  # pragma: no cover
    if sys.argv[1:] == ["--write-sample"]:
        print(write_sample_rig_data())
    else:
        print("usage: python -m brakecalc.synthetic --write-sample")
