"""Diagnosis: where model and measurement disagree, which missing effect explains it, how sure.

:func:`diagnose` drives the dynamic model with a rig record's own input, measures the residual
by channel and region against the sensor noise estimated from the record, and searches the
effect catalogue (:data:`brakecalc.effects.CATALOGUE`) for what is missing: greedy forward
selection by a BIC with an autocorrelation-corrected sample count, each candidate fitted with
the base parameters it interacts with, a backward pass, ambiguity named with the measurement
that would separate the look-alikes. It returns a :class:`DiagnosisResult`.

Usage::

    from brakecalc.diagnose import diagnose
    result = diagnose(read_rig_data("rig.xlsx"), without(default(), "pad_clearance"))
    result.verdict; result.to_dict()   # the JSON of `brakecalc diagnose --json`

The package's modules are the steps, in the order they run:

``record``      the record prepared: channels, regions, cycles, the de-noised drives
``evaluation``  the model along the record (full or quasi-static) and the residual
``fitting``     a candidate fitted with its base parameters (multi-start least squares)
``scoring``     n_eff, BIC, significance, ambiguity, dominance, bounds
``search``      the greedy forward selection and backward pass: :func:`diagnose`
``result``      typed results and the verdict
``report``      the readable text report

The method, its constants and measured figures are in ``docs/design/diagnosis.md``.
"""

from .evaluation import effect_visibility
from .record import Record, prepare_record
from .report import diagnosis_text
from .result import (DiagnosisResult, ErrorBlock, FittedParameter, RegionError, Removal, Step,
                     Unidentifiable)
from .scoring import AMBIGUITY, AT_NOISE, MIN_GAIN, NEAR_NOISE, SIGNIFICANCE
from .search import diagnose

__all__ = ["diagnose", "DiagnosisResult", "Step", "ErrorBlock", "RegionError", "FittedParameter",
           "Removal", "Unidentifiable", "Record", "prepare_record", "effect_visibility",
           "diagnosis_text", "SIGNIFICANCE", "MIN_GAIN", "AMBIGUITY", "AT_NOISE", "NEAR_NOISE"]
