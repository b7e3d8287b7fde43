"""What a page says when something fails: one plain message, never a traceback.

A :class:`~brakecalc.errors.BrakecalcError` already says what was wrong, where and what to do:
its message is shown as it is. Anything else is a fault brakecalc did not foresee: the user
gets a short box saying so, with a reference, and the traceback goes to the server's log under
that reference (logger ``brakecalc.app``), for whoever runs the server. Pages import this
module from app/, the folder of the router script, which Streamlit puts on ``sys.path``.
"""

from __future__ import annotations

import logging
import uuid

from brakecalc.errors import BrakecalcError

LOG = logging.getLogger("brakecalc.app")


def error_text(exc: Exception, doing: str) -> str:
    """The message of an error box for `exc`, raised while `doing` ("reading rig.xlsx").

    Examples
    --------
    >>> from brakecalc.errors import InputFileError
    >>> error_text(InputFileError("'rig.csv' line 3: ..."), "reading rig.csv")
    "'rig.csv' line 3: ..."
    """
    if isinstance(exc, BrakecalcError):
        return str(exc)
    reference = uuid.uuid4().hex[:8]
    LOG.error("unexpected error while %s (reference %s)", doing, reference, exc_info=exc)
    return (f"something unexpected went wrong while {doing} ({type(exc).__name__}): not a "
            "problem brakecalc knows how to explain. The details are in the server's log under "
            f"reference {reference}; please report it, with the file you used")
