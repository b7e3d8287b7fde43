"""Whether the dynamic model's kernels still have to be compiled, and the warm-up that does it.

numba compiles the kernels of :mod:`brakecalc.dynamic._kernels` on their first call (about
30 s) and keeps the machine code in its on-disk cache (``cache=True``: ``__pycache__`` next to
the module, or the folder ``NUMBA_CACHE_DIR`` names), so that later processes load it in about
a second. ``scripts/setup.sh`` runs the warm-up once; the CLI and the app ask
:func:`compilation_pending` before the first simulation of a process and show
:data:`COMPILE_MESSAGE` while the compilation runs.

Usage::

    from brakecalc.dynamic import compile as compilation
    if compilation.compilation_pending():
        print(compilation.COMPILE_MESSAGE)
    compilation.warm_up()

    python -m brakecalc.dynamic.compile     # from a shell, as setup.sh does
"""

from __future__ import annotations

import sys

#: what a front end shows while the kernels compile
COMPILE_MESSAGE = "compiling the dynamic model once (about 30 s)"


def _kernel_dispatchers() -> list:
    """The kernels numba compiles and caches on their own: not the small functions compiled
    into their callers (``inline="always"``), which have no machine code of their own."""
    from numba.core.dispatcher import Dispatcher

    from brakecalc.dynamic import _kernels

    return [f for f in vars(_kernels).values()
            if isinstance(f, Dispatcher) and f.targetoptions.get("inline") != "always"]


def _cached_for_this_machine(dispatcher) -> bool:
    """Whether numba's cache index of a kernel holds an entry this process can load: written by
    this numba version for the source file as it is now (numba's own stamp of the file), for
    this processor and this bytecode."""
    cache = dispatcher._cache
    codegen = dispatcher.targetctx.codegen()
    index = cache._cache_file._load_index()  # {} when missing, stale or of another version
    return any(cache._index_key(key[0], codegen) == key for key in index)


def compilation_pending() -> bool:
    """Whether the next simulation in this process compiles the dynamic model's kernels.

    False without numba (the pure-Python kernels need no compilation) and once the kernels are
    compiled or loaded in this process; otherwise True unless numba's on-disk cache holds every
    kernel for this machine. It reads numba's cache index files through numba's own (private)
    cache objects; if they are not as expected, the answer is True, so that a user is told
    rather than left waiting in silence.
    """
    from brakecalc.dynamic import _kernels

    if not _kernels.HAVE_NUMBA:
        return False
    try:
        return not all(d.signatures or _cached_for_this_machine(d)
                       for d in _kernel_dispatchers())
    except Exception:  # numba internals of another version: assume the worst
        return True


def warm_up() -> bool:
    """Compile the kernels (or load them from numba's cache) by one short simulation.

    Returns whether compilation was pending before the call.
    """
    from brakecalc.dynamic import force_ramp, simulate
    from brakecalc.params import default

    pending = compilation_pending()
    simulate(default(), "full", force_ramp(50.0, 500.0, 0.01))
    return pending


def main() -> int:
    """``python -m brakecalc.dynamic.compile``: compile now if needed, saying so on stderr."""
    if compilation_pending():
        print(f"{COMPILE_MESSAGE}…", file=sys.stderr, flush=True)
        warm_up()
    return 0


if __name__ == "__main__":
    sys.exit(main())
