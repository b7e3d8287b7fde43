"""The dynamic brake model: booster, tandem master cylinder, lines and calipers over time.

Public API::

    from brakecalc.dynamic import simulate, quasi_static, inputs, CONFIGS
    result = simulate(params, "full", inputs.force_ramp(150.0, rate_N_per_s=100.0))
    result.to_frame(); result.summary(); result.solver

The equations are in :mod:`brakecalc.dynamic._kernels` (one function each), the parameter
vector in :mod:`brakecalc.dynamic.model`, the numerics decision in ``docs/design/numerics.md``.
The names below are imported on first use, so that ``brakecalc.dynamic.limits`` and
``brakecalc.dynamic.compile`` can be imported without numpy and numba.
"""

import importlib
import importlib.util

#: public name → the module that defines it
_SOURCES = {
    **dict.fromkeys(["CONFIGS", "Config", "get_config"], "brakecalc.configs"),
    **dict.fromkeys(["Drive", "force_ramp", "from_frame", "from_table", "travel_ramp"],
                    "brakecalc.dynamic.inputs"),
    **dict.fromkeys(["Model", "build_model"], "brakecalc.dynamic.model"),
    **dict.fromkeys(["COLUMNS", "DriveLimitError", "DynamicResult", "SolverInfo",
                     "quasi_static", "simulate", "summarize"], "brakecalc.dynamic.solver"),
}

__all__ = [
    "inputs", "CONFIGS", "Config", "get_config", "Drive", "force_ramp", "travel_ramp",
    "from_table", "from_frame", "Model", "build_model", "COLUMNS", "DynamicResult",
    "SolverInfo", "DriveLimitError", "simulate", "quasi_static", "summarize",
]


def __getattr__(name):
    if name in _SOURCES:
        value = getattr(importlib.import_module(_SOURCES[name]), name)
    elif not name.startswith("__") and importlib.util.find_spec(f"{__name__}.{name}"):
        value = importlib.import_module(f"{__name__}.{name}")  # a submodule, such as inputs
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted({*globals(), *__all__})
