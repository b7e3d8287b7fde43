"""Model predictions at a record's samples, and the residual a fit minimises.

:class:`Evaluator` runs a parameter set along the record's drive, either with the full
simulation (1 ms steps) or with the quasi-static surrogate (the same kernel with no time step,
at a few hundred points, interpolated), counts the evaluations, and turns a prediction into the
normalised residual ``(predicted - measured) / noise`` of every compared channel. It is shared
by the threads that fit a step's candidates; :attr:`Evaluator.stop` ends them all.
"""

from __future__ import annotations

import os
import threading

import numpy as np

from brakecalc.errors import SolverError
from brakecalc.params import BrakeSystem

__all__ = ["Evaluator", "Stopped", "default_workers", "effect_visibility", "MAX_WORKERS"]

#: Most threads a diagnosis uses by default (a step has at most 10 candidates) [-]
MAX_WORKERS = 4
#: Step of the retry when a full simulation does not converge at the default 1 ms [s]
RETRY_STEP_S = 0.25e-3


def default_workers() -> int:
    """The processor cores this process may use, at most :data:`MAX_WORKERS`; 1 without
    numba (the pure-Python kernels hold the GIL: threads would only add overhead)."""
    from brakecalc.dynamic._kernels import HAVE_NUMBA

    if not HAVE_NUMBA:
        return 1
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on every platform
        cores = os.cpu_count() or 1
    return max(1, min(cores, MAX_WORKERS))


class Stopped(Exception):
    """A model evaluation asked for after the diagnosis was given up (not a BrakecalcError:
    no fit may take it for a failed trial)."""


class Evaluator:
    """Model predictions at the record's samples: full simulation or quasi-static surrogate."""

    def __init__(self, record, config: str):
        self.record = record
        self.config = config
        self.n_full = 0
        self.n_qs = 0
        self._lock = threading.Lock()
        #: set when the diagnosis is given up (an error, an interrupt): every evaluation
        #: after it raises Stopped, so that the other threads' fits end at once
        self.stop = threading.Event()

    @property
    def n_evaluations(self) -> int:
        return self.n_full + self.n_qs

    def _count(self, kind: str) -> None:
        if self.stop.is_set():
            raise Stopped()
        with self._lock:
            setattr(self, kind, getattr(self, kind) + 1)

    def _at_record(self, columns: dict) -> dict:
        t_sim = columns["time_s"]
        return {c: np.interp(self.record.time, t_sim, columns[c], right=np.nan)
                for c in self.record.channels}

    def full(self, params: BrakeSystem) -> dict:
        """The full simulation (1 ms steps) at the record's samples."""
        from brakecalc.dynamic.solver import DriveLimitError, trajectory

        self._count("n_full")
        try:
            columns = trajectory(params, self.config, self.record.drive)
        except DriveLimitError:
            raise  # the system cannot follow the drive: no step would change that
        except SolverError:
            # a step that does not converge at 1 ms often does at a finer one
            self._count("n_full")
            columns = trajectory(params, self.config, self.record.drive, step_s=RETRY_STEP_S)
        return self._at_record(columns)

    def qs(self, params: BrakeSystem) -> dict:
        """The quasi-static surrogate at the record's samples (linear between its points)."""
        from brakecalc.dynamic.solver import DriveLimitError, trajectory

        self._count("n_qs")
        drive = self.record.qs_drive
        try:
            columns = trajectory(params, self.config, drive, quasi=True, n_points=2)
        except DriveLimitError:
            raise  # more than the largest pedal force, or the end stop: so is the full model
        except SolverError:
            # the return mapping can miss at one point set; a denser one usually does not
            try:
                columns = trajectory(params, self.config, drive, quasi=True,
                                     n_points=len(drive.time) + 7)
            except SolverError:
                return self.full(params)
        return self._at_record(columns)

    def residual(self, prediction: dict) -> np.ndarray:
        """Normalised residual (predicted - measured) / noise (:meth:`Record.scale`), channels
        concatenated."""
        rec = self.record
        parts = []
        for c in rec.channels:
            r = (prediction[c] - rec.y[c]) / rec.scale(c)
            parts.append(np.nan_to_num(r, nan=0.0))
        return np.concatenate(parts)


def effect_visibility(params: BrakeSystem, effect_id: str, values: dict, config: str,
                      drive, noise: dict, rate_hz: float = 200.0) -> float:
    """How strongly a record would show an effect: the χ² its removal leaves against the noise.

    The model with the effect at ``values`` and without it, noise-free, driven by ``drive``;
    the squared difference of every channel in ``noise``, normalised by that channel's noise,
    summed. Below about ``SIGNIFICANCE + k ln n``, or below ``MIN_GAIN n`` (n samples of all
    channels), the effect cannot be resolved from such a record whatever the fit does (plan a
    test with it).

    Parameters
    ----------
    params : BrakeSystem
        The car
    effect_id : str
        Catalogue effect
    values : dict
        Parameter path → value of the effect's size (may be empty: the set's own)
    config : str
        Configuration
    drive : Drive
        The planned test's drive
    noise : dict
        Channel → sensor noise (standard deviation) [channel unit]
    rate_hz : float
        Sample rate of the planned record [Hz]

    Returns
    -------
    float
        χ² of the difference [-]
    """
    from brakecalc.dynamic import simulate
    from brakecalc.effects import with_effects, without

    on = with_effects(params, [effect_id])
    if values:
        on = on.with_values(values)
    off = without(on, [effect_id])
    a = simulate(on, config, drive, rate_hz=rate_hz).to_frame()
    b = simulate(off, config, drive, rate_hz=rate_hz).to_frame()
    return float(sum(np.sum(((a[c] - b[c]) / s) ** 2) for c, s in noise.items()
                     if c in a.columns and s > 0))
