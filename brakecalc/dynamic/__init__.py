"""The dynamic brake model: booster, tandem master cylinder, lines and calipers over time.

Public API::

    from brakecalc.dynamic import simulate, quasi_static, inputs, CONFIGS
    result = simulate(params, "full", inputs.force_ramp(150.0, rate_N_per_s=100.0))
    result.to_frame(); result.summary(); result.solver

See :mod:`brakecalc.dynamic.solver` for the numerics decision and
:mod:`brakecalc.dynamic.model` for the equations.
"""

from brakecalc.dynamic import inputs
from brakecalc.configs import CONFIGS, Config, get_config
from brakecalc.dynamic.inputs import Drive, force_ramp, from_frame, from_table, travel_ramp
from brakecalc.dynamic.model import Model, build_model
from brakecalc.dynamic.solver import (COLUMNS, DriveLimitError, DynamicResult, SolverInfo,
                                      quasi_static, simulate, summarize)

__all__ = [
    "inputs", "CONFIGS", "Config", "get_config", "Drive", "force_ramp", "travel_ramp",
    "from_table", "from_frame", "Model", "build_model", "COLUMNS", "DynamicResult",
    "SolverInfo", "DriveLimitError", "simulate", "quasi_static", "summarize",
]
