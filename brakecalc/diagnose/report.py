"""The diagnosis in words: the readable report ``brakecalc diagnose`` prints.

:func:`diagnosis_text` lists the noise estimate, where the starting model disagrees (score by
region), each step with its fitted parameters and its errors before and after, the backward
pass, what the record could not have shown, and the verdict. The workbook report is
:func:`brakecalc.fileio.reports.write_report`.
"""

from __future__ import annotations

from pathlib import Path

from brakecalc.effects import REGIONS

from .result import DiagnosisResult, ErrorBlock

__all__ = ["diagnosis_text"]


def _num(value, digits: int = 2) -> str:
    if value is None or value != value:
        return "—"
    return f"{value:.{digits}g}" if abs(value) < 1e-2 and value != 0 else f"{value:.{digits}f}"


def _error_line(label: str, err: ErrorBlock) -> str:
    from brakecalc.channels import CHANNELS

    rmse = ", ".join(f"{c} {_num(v, 3)} {CHANNELS[c].unit}" for c, v in err.rmse.items())
    return f"  {label:<22} score {_num(err.score)}   RMSE: {rmse}"


def diagnosis_text(result: DiagnosisResult) -> str:
    """The readable report of a diagnosis (plain text, one line per fact)."""
    meta = result.provenance
    name = Path(str(meta.get("file"))).name if meta.get("file") else "record"
    lines = [f"brakecalc diagnosis: {name} ({len(result.record.time)} samples, driven by "
             f"{result.input_channel}), configuration {result.config!r}",
             "  noise estimate: " + ", ".join(
                 f"{c} {_num(v, 3)}" for c, v in result.noise.items()),
             "", "Where the model disagrees (score = RMS residual / noise; 1 is at noise):",
             _error_line("overall", result.initial_error)]
    cal = result.calibration
    if cal is not None:
        lines[-2:-1] = [
            f"Calibrated first (score {_num(cal.initial_error.score)} → "
            f"{_num(cal.final_error.score)}): "
            + ", ".join(f"{p.path} {p.deviation:+.1%}"
                        + ("" if p.within_tolerance else " (outside tolerance)")
                        for p in cal.parameters.values()),
            "  sensors: " + ", ".join(
                f"{c} offset {_num(t.offset, 3)}" + ("" if t.driving else
                                                      f" gain {t.gain:.3f} delay "
                                                      f"{t.delay_s * 1e3:.1f} ms")
                for c, t in cal.sensors.items()),
            "", "Where the calibrated model disagrees (score = RMS residual / noise; 1 is at "
                "noise):"]
    for region in REGIONS:
        r = result.initial_error.regions.get(region)
        if r and r.score is not None:
            lines.append(f"    {region:<20} score {_num(r.score)}")
    for i, step in enumerate(result.steps, start=1):
        sign = "+" if step.direction == "added" else "−"
        lines += ["", f"Step {i}: {sign} {step.effect} ({step.direction}) — {step.description}"]
        if step.alternatives:
            lines.append(f"  ambiguous with {', '.join(step.alternatives)}: {step.separate_by} "
                         "would separate them")
        for path, p in step.parameters.items():
            flag = "  (at a fit bound)" if p.at_bound else ""
            lines.append(f"  {path} = {_num(p.value, 4)} ± {_num(p.stderr, 2)} {p.unit}{flag}")
        lines.append(f"  fixed most: {step.region}; ΔBIC {step.delta_bic:.1f}")
        lines.append(_error_line("before", step.error_before))
        lines.append(_error_line("after", step.error_after))
    for r in result.removed:
        lines.append(f"  backward pass: removed {r.effect} after step {r.after_step} "
                     f"(ΔBIC {r.delta_bic:.1f})")
    for u in result.not_identifiable:
        lines.append(f"  not identifiable from this record: {u.text()}")
    lines += [f"  note: {note}" for note in result.notes]
    lines += ["", _error_line("final", result.final_error), "", f"Verdict: {result.verdict}",
              f"({result.n_evaluations} model evaluations, {result.wall_time_s:.1f} s)"]
    return "\n".join(lines)
