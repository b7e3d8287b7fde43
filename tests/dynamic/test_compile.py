"""brakecalc.dynamic.compile: whether the kernels still have to be compiled, and the warm-up."""

import os
import subprocess
import sys

import pytest

from brakecalc.dynamic import _kernels
from brakecalc.dynamic import compile as compilation

needs_numba = pytest.mark.skipif(not _kernels.HAVE_NUMBA, reason="numba is not installed")


def pending_in_a_fresh_process(**env) -> bool:
    code = ("from brakecalc.dynamic.compile import compilation_pending\n"
            "print('pending' if compilation_pending() else 'ready')")
    done = subprocess.run([sys.executable, "-c", code], env={**os.environ, **env},
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() in ("pending", "ready"), done.stdout
    return done.stdout.strip() == "pending"


@needs_numba
def test_an_empty_numba_cache_means_compilation_is_pending(tmp_path):
    assert pending_in_a_fresh_process(NUMBA_CACHE_DIR=str(tmp_path))


@needs_numba
def test_after_the_warm_up_a_new_process_loads_the_kernels_from_the_cache():
    compilation.warm_up()  # compiles and writes numba's cache if it was cold
    assert not compilation.compilation_pending()
    assert not pending_in_a_fresh_process()


def test_the_pure_python_kernels_need_no_compilation():
    assert not pending_in_a_fresh_process(BRAKECALC_NO_NUMBA="1")


@pytest.mark.parametrize("pending", [True, False])
def test_the_command_compiles_only_when_pending_and_says_so(monkeypatch, capsys, pending):
    warmed = []
    monkeypatch.setattr(compilation, "compilation_pending", lambda: pending)
    monkeypatch.setattr(compilation, "warm_up", lambda: warmed.append(True) or pending)
    assert compilation.main() == 0
    err = capsys.readouterr().err
    assert (compilation.COMPILE_MESSAGE in err) is pending
    assert bool(warmed) is pending
