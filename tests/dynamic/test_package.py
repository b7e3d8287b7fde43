"""The brakecalc.dynamic package imports its public names on first use."""

import subprocess
import sys

import pytest


def test_the_package_and_its_drive_limits_import_without_numpy_or_numba():
    code = ("import sys, brakecalc.dynamic, brakecalc.dynamic.limits\n"
            "print(sorted({'numpy', 'numba'} & {m.split('.')[0] for m in sys.modules}))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_public_names_and_submodules_resolve_on_first_use():
    import brakecalc.dynamic as dynamic
    from brakecalc.dynamic import inputs, limits, solver

    assert dynamic.simulate is solver.simulate and dynamic.Drive is inputs.Drive
    assert dynamic.inputs is inputs
    assert inputs.MAX_PEDAL_FORCE_N == limits.MAX_PEDAL_FORCE_N
    assert set(dynamic.__all__) <= set(dir(dynamic))
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        dynamic.no_such_name
