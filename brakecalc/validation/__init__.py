"""The thesis's evidence as data, and the models held against it.

``thesis_results.csv`` holds one row per quantitative result of the thesis [1]_ — measured,
AMESim, spreadsheet, FEA or a statement — with the configuration, drive and parameter change
that reproduce it, the measure read, the value and its pass band, and flags where the thesis
contradicts itself. :func:`load_suite` reads and checks it, :func:`run` evaluates it::

    from brakecalc.validation import load_suite, run
    result = run()                      # every expressible row through its model
    result.summary()                    # counts: within ±10 %, trends, expressible
    result.to_frame()                   # one row per suite row

:mod:`brakecalc.validation.counts` makes its tables (verdicts, counts per kind and chapter, the
changes against the thesis's, the README block); ``brakecalc validate`` (or ``python -m
brakecalc.validation``) prints them. The measure grammar is in
:mod:`brakecalc.validation.measures`; the studies, the model's gaps and the counts are in
``docs/validation/thesis_studies.md``.

References
----------
.. [1] H. P. Ho, "The influence of braking system component design parameters on pedal force
   and displacement characteristics", PhD thesis, University of Bradford, 2009.
"""

from brakecalc.validation.measures import Measure, MeasureError, Record, parse_measure
from brakecalc.validation.runner import RowResult, ValidationResult, run, unevaluated
from brakecalc.validation.suite import SUITE_PATH, Row, Suite, SuiteError, load_suite

__all__ = ["load_suite", "run", "unevaluated", "Suite", "Row", "SuiteError", "SUITE_PATH", "ValidationResult",
           "RowResult", "Measure", "MeasureError", "Record", "parse_measure"]
