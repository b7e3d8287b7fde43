"""The dynamic model's one-time compilation, shown while it runs.

Pages that run the dynamic model call :func:`warm_up_dynamic_model` before their first
simulation; it returns at once when numba's cache already holds the compiled kernels.
"""

import streamlit as st

from brakecalc.dynamic import compile as compilation

COMPILED_LABEL = "The dynamic model is compiled (once for this installation)"


def warm_up_dynamic_model() -> None:
    """Compile the dynamic model's kernels under a status box, if that is still to be done."""
    if compilation.compilation_pending():
        with st.status(f"{compilation.COMPILE_MESSAGE}…") as status:
            compilation.warm_up()
            status.update(label=COMPILED_LABEL, state="complete")
