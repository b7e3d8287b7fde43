"""Plotly figure builders shared by the app and the reports (the only module that plots).

Every builder returns a :class:`plotly.graph_objects.Figure` with axes titled with units, a
legend when there is more than one trace, hover values with units, and one clean engineering
look (:func:`style`: plotly's ``simple_white`` template with a light grid).

Curves are passed as one DataFrame in canonical channels, or as ``{label: DataFrame}`` to
overlay several (two parameter sets, measured and predicted, ...).
"""

from __future__ import annotations

import math
from typing import Iterable, Mapping

import numpy as np
import pandas as pd
import plotly.graph_objects as go

from brakecalc.channels import CHANNELS
from brakecalc.effects import REGIONS

__all__ = [
    "COLORS", "axis_title", "style", "characteristic", "pressure_vs_pedal_force",
    "pressure_vs_pedal_travel", "deceleration_vs_pedal_travel", "pedal_force_vs_travel",
    "volume_budget", "time_series", "overlay", "metrics_by_region", "REGION_LABELS",
    "diagnosis_overlay", "diagnosis_scores", "reference_marks", "log_ticks", "three_quadrant",
    "feel_index", "study_tornado", "study_histogram", "study_scatter", "study_parallel",
    "validation_study", "validation_counts",
]

#: Colour of each source; further labels cycle through PALETTE.
COLORS: dict[str, str] = {"measured": "#222222", "static": "#1f77b4", "dynamic": "#d62728",
                          "original model": "#7f7f7f"}
PALETTE: tuple[str, ...] = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")

_NAMES: dict[str, str] = {
    "time_s": "Time", "pedal_force_N": "Pedal force", "pedal_travel_mm": "Pedal travel",
    "pushrod_force_N": "Pushrod force", "pressure_primary_bar": "Primary pressure",
    "pressure_secondary_bar": "Secondary pressure", "pressure_front_bar": "Front pressure",
    "pressure_rear_bar": "Rear pressure", "deceleration_mps2": "Deceleration",
    "pressure_bar": "Line pressure",
}
_UNITS: dict[str, str] = {**{n: c.unit for n, c in CHANNELS.items()}, "pressure_bar": "bar"}
#: Plain words for the regions of a pedal-feel record (brakecalc.effects.REGIONS), overall first.
_REGION_WORDS: dict[str, str] = {
    "overall": "overall", "threshold_jump_in": "threshold and jump-in",
    "below_10_bar": "below 10 bar", "10_40_bar": "10-40 bar", "above_40_bar": "above 40 bar",
    "hold": "hold", "release": "release",
}
#: Region id → words, in the order of :data:`brakecalc.effects.REGIONS` after "overall" (a
#: region without words fails here, at import)
REGION_LABELS: dict[str, str] = {r: _REGION_WORDS[r] for r in ("overall", *REGIONS)}


def axis_title(channel: str) -> str:
    """``Pedal force [N]`` for ``pedal_force_N``; unknown names are returned as they are."""
    if channel not in _NAMES:
        return channel
    return f"{_NAMES[channel]} [{_UNITS[channel]}]"


#: plotly's ``simple_white`` look, written out: the template given by name (or as an object)
#: is validated and copied into every figure, 0.1 s each, more than all the rest of a chart
_LAYOUT = dict(
    autotypenumbers="strict", font=dict(color="rgb(36,36,36)"), hoverlabel=dict(align="left"),
    paper_bgcolor="white", plot_bgcolor="white", title=dict(x=0.05),
    colorway=["#1F77B4", "#FF7F0E", "#2CA02C", "#D62728", "#9467BD", "#8C564B", "#E377C2",
              "#7F7F7F", "#BCBD22", "#17BECF"],
    annotationdefaults=dict(arrowhead=0, arrowwidth=1),
)
#: The axes of the house look: simple_white's with a light grid, ticks outside, a frame
_AXIS = dict(gridcolor="#e6e6e6", linecolor="rgb(36,36,36)", showgrid=True, showline=True,
             ticks="outside", title=dict(standoff=15), zerolinecolor="rgb(36,36,36)",
             automargin=True, zeroline=False, mirror=True)


_BASE_LAYOUT: go.Layout | None = None


def _base_layout() -> go.Layout:
    """The house layout, validated once (assigning a built layout is 10 ms; setting the same
    properties on each figure, 60 ms)."""
    global _BASE_LAYOUT
    if _BASE_LAYOUT is None:
        _BASE_LAYOUT = go.Layout(
            _LAYOUT, template="none", height=380, margin=dict(l=60, r=20, t=60, b=50),
            legend=dict(orientation="h", yref="container", yanchor="bottom", y=0.0,
                        xanchor="left", x=0.0),
            hovermode="closest", xaxis=_AXIS, yaxis=_AXIS)
    return _BASE_LAYOUT


def style(fig: go.Figure, title: str | None = None, height: int = 380) -> go.Figure:
    """The house look: simple_white, light grid, compact margins, the legend at the foot of
    the figure, under the x-axis title, where it can wrap to more rows without running into
    the title (plotly widens the bottom margin for it). What the builder set on the layout
    (axis titles and ranges, shapes, bar mode, ...) stays."""
    own = fig.layout.to_plotly_json()
    own.pop("template", None)
    subplots = any(k.startswith(("xaxis", "yaxis")) and k[5:].isdigit() for k in own)
    # the legend at the foot takes height from the plot: give it back, a row per two entries
    shown = [t for t in fig.data if getattr(t, "showlegend", None) is not False
             and getattr(t, "name", None)]
    if own.get("showlegend", True) and len(shown) > 2:
        height += 22 * (math.ceil(len(shown) / 2) - 1)
    fig.layout = _base_layout()
    fig.update_layout(own, title=dict(text=title, x=0.05), height=height,
                      margin_t=60 if title else 30)
    if subplots:  # every axis of the subplots
        fig.update_xaxes(**_AXIS)
        fig.update_yaxes(**_AXIS)
    return fig


def _as_curves(curves: pd.DataFrame | Mapping[str, pd.DataFrame], label: str) -> dict:
    return {label: curves} if isinstance(curves, pd.DataFrame) else dict(curves)


def _color(label: str, i: int) -> str:
    return COLORS.get(label, PALETTE[i % len(PALETTE)])


def _hover(x: str, y: str) -> str:
    return (f"{_NAMES.get(x, x)}: %{{x:.3g}} {_UNITS.get(x, '')}<br>"
            f"{_NAMES.get(y, y)}: %{{y:.3g}} {_UNITS.get(y, '')}<extra>%{{fullData.name}}</extra>")


def characteristic(curves, x: str, y: str, title: str | None = None,
                   label: str = "model", dash: Mapping[str, str] | None = None,
                   branches: str | None = None, summary: Mapping | None = None,
                   degraded: bool = False, marks: bool = False) -> go.Figure:
    """``y`` against ``x`` for one curve or several (``{label: frame}``), as lines.

    A curve lacking either column is left out. Measured data is drawn as small markers.
    ``branches`` names the input channel of records with a release (a hysteresis loop): each
    curve is split by :func:`brakecalc.signals.split_branches` into its apply (with the hold,
    solid) and its release (dotted, the same colour). ``marks`` adds the reference marks
    (:func:`reference_marks`), with the points of a static ``summary`` and, with ``degraded``,
    the degraded modes' limits.
    """
    fig = go.Figure()
    for i, (name, frame) in enumerate(_as_curves(curves, label).items()):
        if frame is None or x not in frame.columns or y not in frame.columns:
            continue
        measured = name == "measured"
        parts = _branches(frame, branches) if branches else {None: frame}
        for branch, part in parts.items():
            line_dash = "dot" if branch == "release" else (dash or {}).get(name, "solid")
            fig.add_trace(go.Scatter(
                x=part[x], y=part[y], name=name if branch is None else f"{name}: {branch}",
                legendgroup=name, mode="markers" if measured else "lines",
                marker=dict(size=3, color=_color(name, i),
                            symbol="circle-open" if branch == "release" else "circle")
                if measured else None,
                line=None if measured else dict(color=_color(name, i), width=2,
                                                dash=line_dash),
                hovertemplate=_hover(x, y)))
    fig.update_xaxes(title_text=axis_title(x))
    fig.update_yaxes(title_text=axis_title(y))
    fig.update_layout(showlegend=len(fig.data) > 1)
    if marks:
        reference_marks(fig, x, y, summary, degraded)
    return style(fig, title)


def _branches(frame: pd.DataFrame, channel: str) -> dict[str, pd.DataFrame]:
    """A record's apply (hold included) and release samples; the release starts at the last
    sample before it, so that the two lines meet. One part when there is no release."""
    from brakecalc.signals import split_branches

    if channel not in frame.columns or len(frame) < 3:
        return {None: frame}
    branch = np.asarray(split_branches(frame[channel].to_numpy(float)))
    release = branch == "release"
    if not release.any():
        return {None: frame}
    first = int(np.argmax(release))
    keep_release = release.copy()
    keep_release[max(first - 1, 0)] = True
    return {"apply": frame[~release], "release": frame[keep_release]}


#: Reference marks of the characteristics, from the checks (brakecalc.checks.CRITERIA)
_MARK_STYLE = dict(color="#555555", width=1, dash="dash")


def reference_marks(fig: go.Figure, x: str, y: str, summary: Mapping | None = None,
                    degraded: bool = False) -> go.Figure:
    """The marks engineers read a characteristic against, on the axes that carry them.

    Lines (those within 1.15 times the curves' reach on their axis): the 500 N pedal force of
    UN R13-H on a pedal-force axis; the 90 mm pedal travel
    guideline (Limpert) on a travel axis; 0.9 g and the R13-H decelerations (type-0 6.43
    m/s², and with ``degraded`` the assistance failure 2.44 and circuit failure 3.86 m/s²) on
    a deceleration axis. Points, from a static ``summary``: the knee point on pressure against
    pedal force, and the 0.9 g point on every chart whose axes it has.
    """
    from brakecalc.checks import CRITERIA, PEDAL_FORCE_LIMIT_N
    from brakecalc.static import G

    limit = {c.id: c for c in CRITERIA}
    reach = {axis: max((float(np.nanmax(np.asarray(getattr(t, axis), float)))
                        for t in fig.data if getattr(t, axis) is not None
                        and len(getattr(t, axis))), default=0.0) for axis in ("x", "y")}

    shapes, notes = [], []

    def vline(channel, value, text):
        # a line far beyond the curves would squeeze them: only within 1.15 × their reach
        if channel not in (x, y) or value > 1.15 * reach["x" if channel == x else "y"]:
            return
        # as add_vline / add_hline draw them, in one layout update (each of those is 40 ms)
        if channel == x:
            shapes.append(dict(type="line", xref="x", yref="y domain", x0=value, x1=value,
                               y0=0, y1=1, line=_MARK_STYLE))
            notes.append(dict(text=text, xref="x", yref="y domain", x=value, y=1,
                              xanchor="right", yanchor="top", showarrow=False,
                              font=dict(size=10)))
        else:
            shapes.append(dict(type="line", xref="x domain", yref="y", x0=0, x1=1,
                               y0=value, y1=value, line=_MARK_STYLE))
            notes.append(dict(text=text, xref="x domain", yref="y", x=0, y=value,
                              xanchor="left", yanchor="bottom", showarrow=False,
                              font=dict(size=10)))

    vline("pedal_force_N", PEDAL_FORCE_LIMIT_N, "500 N (R13-H)")
    vline("pedal_travel_mm", limit["limpert_pedal_travel"].limit, "90 mm guideline")
    if "deceleration_mps2" in (x, y):
        vline("deceleration_mps2", 0.9 * G, "0.9 g")
        vline("deceleration_mps2", limit["r13h_type0"].limit, "R13-H type-0 6.43 m/s²")
        if degraded:
            vline("deceleration_mps2", limit["r13h_assistance_failure"].limit,
                  "R13-H assistance failure 2.44")
            vline("deceleration_mps2", limit["r13h_circuit_failure"].limit,
                  "R13-H circuit failure 3.86")
    if shapes:
        fig.update_layout(shapes=[*fig.layout.shapes, *shapes],
                          annotations=[*fig.layout.annotations, *notes])
    if summary:
        knee = summary.get("knee_point") or {}
        at_09g = {"pedal_force_N": summary.get("pedal_force_N_at_0_9g"),
                  "pedal_travel_mm": summary.get("pedal_travel_mm_at_0_9g"),
                  "deceleration_mps2": 0.9 * G,
                  "pressure_bar": summary.get("pressure_bar_at_0_9g")}
        at_09g["pressure_primary_bar"] = at_09g["pressure_bar"]
        at_knee = {"pedal_force_N": knee.get("pedal_force_N"),
                   "pressure_bar": knee.get("pressure_bar")}
        at_knee["pressure_primary_bar"] = at_knee["pressure_bar"]
        for name, point, symbol in (("knee point", at_knee, "diamond"),
                                    ("0.9 g", at_09g, "x")):
            px, py = point.get(x), point.get(y)
            if px is None or py is None:
                continue
            fig.add_trace(go.Scatter(
                x=[px], y=[py], name=name, mode="markers+text", text=[name],
                textposition="bottom right", textfont=dict(size=10),
                marker=dict(symbol=symbol, size=9, color="#111111"),
                hovertemplate=f"{name}<br>" + _hover(x, y).replace(
                    "<extra>%{fullData.name}</extra>", "<extra></extra>")))
        fig.update_layout(showlegend=True)
    return fig


def _pressure(frame_or_curves) -> str:
    frames = _as_curves(frame_or_curves, "model").values()
    for frame in frames:
        for name in ("pressure_bar", "pressure_primary_bar", "pressure_front_bar",
                     "pressure_secondary_bar", "pressure_rear_bar"):
            if frame is not None and name in frame.columns:
                return name
    return "pressure_bar"


def pressure_vs_pedal_force(curves, title: str = "Pressure against pedal force",
                            **marks) -> go.Figure:
    """Line pressure against pedal force (``marks``: ``marks``, ``summary``, ``degraded``,
    ``branches`` of :func:`characteristic`)."""
    return characteristic(curves, "pedal_force_N", _pressure(curves), title, **marks)


def pressure_vs_pedal_travel(curves, title: str = "Pressure against pedal travel",
                             **marks) -> go.Figure:
    """Line pressure against pedal travel."""
    return characteristic(curves, "pedal_travel_mm", _pressure(curves), title, **marks)


def deceleration_vs_pedal_travel(curves, title: str = "Deceleration against pedal travel",
                                 **marks) -> go.Figure:
    """Vehicle deceleration against pedal travel."""
    return characteristic(curves, "pedal_travel_mm", "deceleration_mps2", title, **marks)


def pedal_force_vs_travel(curves, title: str = "Pedal force against pedal travel",
                          **marks) -> go.Figure:
    """Pedal force against pedal travel (the pedal feel; a loop when there is hysteresis:
    ``branches`` draws its release dotted)."""
    return characteristic(curves, "pedal_travel_mm", "pedal_force_N", title, **marks)


def volume_budget(budget: pd.DataFrame, title: str | None = None) -> go.Figure:
    """Horizontal bars of the pedal travel each volume loss takes (``StaticResult.volume_budget``)."""
    frame = budget.sort_values("pedal_travel_mm")
    if "loss" in frame.columns:  # a failed circuit's free stroke only where a circuit failed
        frame = frame[(frame["loss"] != "failed_chamber") | (frame["pedal_travel_mm"] > 0)]
    fig = go.Figure(go.Bar(
        x=frame["pedal_travel_mm"], y=frame["description"], orientation="h",
        marker_color=PALETTE[0],
        customdata=frame[["volume_cm3", "share_percent"]].to_numpy(),
        text=[f"{v:.1f} mm" for v in frame["pedal_travel_mm"]], textposition="outside",
        cliponaxis=False,
        hovertemplate="%{y}<br>pedal travel: %{x:.2f} mm<br>volume: %{customdata[0]:.3f} cm³"
                      "<br>share: %{customdata[1]:.1f} %<extra></extra>"))
    # room right of the longest bar for its label ("10.5 mm")
    longest = float(frame["pedal_travel_mm"].max()) if len(frame) else 0.0
    fig.update_xaxes(title_text="Pedal travel taken [mm]", range=[0.0, 1.2 * longest or 1.0])
    fig.update_yaxes(title_text=None, showgrid=False)
    fig.update_layout(showlegend=False)
    return style(fig, title or "Volume budget: pedal travel taken by each loss",
                 height=60 + 32 * len(frame))


def time_series(frames, channels: Iterable[str] | None = None,
                title: str | None = None) -> go.Figure:
    """Channels against time, one panel per channel, for one frame or ``{label: frame}``."""
    from plotly.subplots import make_subplots

    curves = _as_curves(frames, "model")
    if channels is None:
        present = set().union(*(f.columns for f in curves.values()))
        channels = [c for c in CHANNELS if c != "time_s" and c in present]
    channels = list(channels)
    fig = make_subplots(rows=len(channels), cols=1, shared_xaxes=True, vertical_spacing=0.04)
    for row, channel in enumerate(channels, start=1):
        for i, (name, frame) in enumerate(curves.items()):
            if channel not in frame.columns or "time_s" not in frame.columns:
                continue
            fig.add_trace(go.Scatter(
                x=frame["time_s"], y=frame[channel], name=name, legendgroup=name,
                showlegend=row == 1, mode="lines",
                line=dict(color=_color(name, i), width=1.5 if name == "measured" else 2),
                hovertemplate=_hover("time_s", channel)), row=row, col=1)
        fig.update_yaxes(title_text=axis_title(channel), row=row, col=1)
    fig.update_xaxes(title_text=axis_title("time_s"), row=len(channels), col=1)
    fig.update_layout(showlegend=len(curves) > 1)
    return style(fig, title, height=120 + 170 * len(channels))


def overlay(result, x: str, y: str, title: str | None = None) -> go.Figure:
    """Measured, static and dynamic ``y`` against ``x`` from a ComparisonResult."""
    curves = {"measured": result.measured, **result.predictions}
    return characteristic(curves, x, y, title or f"{_NAMES.get(y, y)} against "
                                                 f"{_NAMES.get(x, x).lower()}")


def metrics_by_region(metrics: pd.DataFrame, channel: str, value: str = "rmse",
                      title: str | None = None) -> go.Figure:
    """Bars of an error metric per region, one bar group per model.

    ``metrics`` is :meth:`ComparisonResult.metrics_frame`.
    """
    rows = metrics[metrics["channel"] == channel]
    unit = rows["unit"].iloc[0] if len(rows) else _UNITS.get(channel, "")
    fig = go.Figure()
    for i, (model, part) in enumerate(rows.groupby("model", sort=False)):
        fig.add_trace(go.Bar(
            x=[REGION_LABELS.get(r, r) for r in part["region"]], y=part[value], name=model,
            marker_color=_color(model, i),
            customdata=part[["n"]].to_numpy(),
            hovertemplate=f"%{{x}}<br>{value}: %{{y:.3g}} {unit}<br>samples: %{{customdata[0]}}"
                          "<extra>%{fullData.name}</extra>"))
    label = {"rmse": "RMS error", "max_error": "Largest error", "bias": "Mean error"}.get(value, value)
    fig.update_yaxes(title_text=f"{label} [{unit}]")
    fig.update_xaxes(title_text="Region")
    fig.update_layout(barmode="group", showlegend=len(fig.data) > 1)
    return style(fig, title or f"{label} of {_NAMES.get(channel, channel).lower()} by region")


def log_ticks(lo: float, hi: float, max_ticks: int = 8) -> list[float]:
    """Ticks of a log axis from ``lo`` to ``hi`` (> 0), labelled in full: 1-2-5 per decade
    while that gives at most ``max_ticks`` ticks, else 1 per decade, else every n-th decade.

    Examples
    --------
    >>> log_ticks(0.8, 30)
    [1.0, 2.0, 5.0, 10.0, 20.0]
    >>> log_ticks(0.5, 4000)
    [1.0, 10.0, 100.0, 1000.0]
    """

    lo, hi = max(float(lo), 1e-12), max(float(hi), float(lo) * 1.0001, 1e-12)
    first, last = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
    for mantissas in ((1, 2, 5), (1,)):
        ticks = [m * 10.0 ** e for e in range(first, last + 1) for m in mantissas]
        ticks = [t for t in ticks if lo <= t <= hi]
        if len(ticks) <= max_ticks:
            return ticks
    step = math.ceil((last - first + 1) / max_ticks)
    return [10.0 ** e for e in range(first, last + 1, step) if lo <= 10.0 ** e <= hi]


def _diagnosis_models(result) -> list[tuple[str, pd.DataFrame, object]]:
    """(label, prediction at the record's times, error) of the original model, each step and,
    when the backward pass dropped an effect after the last step, the final model."""
    models = [("original model", result.initial_prediction, result.initial_error)]
    models += [(f"step {i}: +{s.effect}", s.prediction, s.error_after)
               for i, s in enumerate(result.steps, start=1)]
    if result.removed and result.removed[-1].after_step == len(result.steps):
        models.append(("final model", result.final_prediction, result.final_error))
    return models


def diagnosis_overlay(result, y: str, x: str = "time_s", title: str | None = None) -> go.Figure:
    """Measurement, original model and each step's model of a diagnosis: ``y`` against ``x``.

    ``result`` is a :class:`brakecalc.diagnose.DiagnosisResult`; ``x`` is ``time_s`` or the
    record's input channel (the model is driven by it, so every curve shares its values), ``y``
    one of the channels compared. The original model is dashed, the steps solid.
    """
    record = result.record
    if x not in ("time_s", record.input_channel):
        raise ValueError(f"x must be time_s or the record's input {record.input_channel}, "
                         f"not {x!r}")
    base = {"time_s": record.time,
            record.input_channel: record.data[record.input_channel].to_numpy(float)}
    curves = {"measured": pd.DataFrame({**base, y: record.y[y]})}
    for label, prediction, _ in _diagnosis_models(result):
        curves[label] = pd.DataFrame({**base, y: prediction[y].to_numpy(float)})
    fig = characteristic(curves, x, y, dash={"original model": "dash"})
    if x == "time_s":  # a time series reads better as a line than as a cloud of markers
        fig.update_traces(mode="lines", line=dict(color=COLORS["measured"], width=1),
                          selector=dict(name="measured"))
    # the legend of the steps at the foot of the figure, as every figure has it (style)
    return style(fig, title or f"{_NAMES.get(y, y)} against {_NAMES.get(x, x).lower()}",
                 height=440)


def diagnosis_scores(result, title: str | None = None) -> go.Figure:
    """Grouped bars of a diagnosis's error score per region, one group per model.

    The score is the RMS of the residual divided by the sensor noise over all channels compared
    (1 is at noise), so the bars of the original model and of each step show the gap shrink;
    the hover gives the RMSE of each channel with its unit. Log axis: the first step often cuts
    the score tenfold.
    """
    fig = go.Figure()
    for i, (label, _, error) in enumerate(_diagnosis_models(result)):
        parts = {"overall": error, **error.regions}
        regions = [r for r in REGION_LABELS if r in parts and parts[r].score is not None]
        hover = ["<br>".join(f"RMSE {_NAMES.get(c, c).lower()}: {v:.3g} {_UNITS.get(c, '')}"
                             for c, v in parts[r].rmse.items() if v is not None)
                 for r in regions]
        fig.add_trace(go.Bar(
            x=[REGION_LABELS[r] for r in regions], y=[parts[r].score for r in regions],
            # i + 1: the same colour as the label's curve in diagnosis_overlay (measured first)
            name=label, marker_color=_color(label, i + 1), customdata=hover,
            hovertemplate="%{x}<br>score: %{y:.3g}<br>%{customdata}"
                          "<extra>%{fullData.name}</extra>"))
    fig.add_hline(y=1.0, line=dict(color="#444444", width=1, dash="dot"))
    # placed by hand: add_hline's annotation misses the line on a log axis (y in log10 units)
    fig.add_annotation(text="noise level", xref="paper", x=1.0, yref="y", y=0.0,
                       xanchor="right", yanchor="bottom", showarrow=False,
                       font=dict(size=11, color="#444444"))
    scores = [s for t in fig.data for s in t.y if s is not None and s > 0] or [1.0]
    ticks = log_ticks(min(min(scores), 1.0) / 1.3, max(scores) * 1.3)  # the noise line too
    fig.update_yaxes(title_text="Error score [-] (RMS residual / noise)", type="log",
                     tickvals=ticks, ticktext=[f"{v:g}" for v in ticks])
    fig.update_xaxes(title_text="Region")
    fig.update_layout(barmode="group", showlegend=True)
    return style(fig, title or "Error score by region: original model and each step")


def three_quadrant(curves, title: str = "Three-quadrant diagram") -> go.Figure:
    """The pedal-feel diagram: line pressure against pedal force (upper right), against pedal
    travel (upper left, travel to the left) and deceleration against pedal force (lower right,
    deceleration downwards), sharing the pressure and force axes, for one curve or several."""
    from plotly.subplots import make_subplots

    p = _pressure(curves)
    fig = make_subplots(rows=2, cols=2, shared_xaxes="columns", shared_yaxes="rows",
                        horizontal_spacing=0.04, vertical_spacing=0.05)
    panels = (("pedal_force_N", p, 1, 2), ("pedal_travel_mm", p, 1, 1),
              ("pedal_force_N", "deceleration_mps2", 2, 2))
    for i, (name, frame) in enumerate(_as_curves(curves, "model").items()):
        for k, (x, y, row, col) in enumerate(panels):
            if frame is None or x not in frame.columns or y not in frame.columns:
                continue
            fig.add_trace(go.Scatter(x=frame[x], y=frame[y], name=name, legendgroup=name,
                                     showlegend=k == 0, mode="lines",
                                     line=dict(color=_color(name, i), width=2),
                                     hovertemplate=_hover(x, y)), row=row, col=col)
    fig.update_xaxes(title_text=axis_title("pedal_travel_mm"), autorange="reversed",
                     row=1, col=1, side="top", showticklabels=True)
    fig.update_xaxes(title_text=axis_title("pedal_force_N"), row=2, col=2)
    fig.update_yaxes(title_text=axis_title(p), row=1, col=1)
    fig.update_yaxes(title_text=axis_title("deceleration_mps2"), autorange="reversed",
                     row=2, col=2, side="right", showticklabels=True)
    fig.update_xaxes(visible=False, row=2, col=1)
    fig.update_yaxes(visible=False, row=2, col=1)
    fig.update_layout(showlegend=len(fig.data) > 3)
    return style(fig, title, height=640)


def feel_index(bfi: dict, title: str | None = None) -> go.Figure:
    """The Brake Feel Index item by item: points scored against the item's weight [points]."""
    items = bfi["items"]
    labels = [i["description"] for i in items]
    fig = go.Figure()
    fig.add_trace(go.Bar(y=labels, x=[i["weight"] for i in items], orientation="h",
                         name="weight", marker_color="#d9d9d9",
                         hovertemplate="%{y}: weight %{x:.3g} points<extra></extra>"))
    fig.add_trace(go.Bar(y=labels, x=[i["score"] or 0.0 for i in items], orientation="h",
                         name="scored", marker_color=PALETTE[0],
                         hovertemplate="%{y}: %{x:.3g} points<extra></extra>"))
    index = bfi.get("index")
    text = (f"Brake Feel Index {index:.1f} / 100" if index is not None else
            f"Brake Feel Index: {bfi['points_scored']:.1f} of the {bfi['points_available']:g} "
            f"points with a measure (missing: {', '.join(bfi['missing'])})")
    fig.update_layout(barmode="overlay", yaxis=dict(autorange="reversed"))
    fig.update_xaxes(title_text="Index points [-]", range=[0, 32])
    return style(fig, title or text, height=360)


def study_tornado(ranking: list[dict], output: str, unit: str,
                  title: str | None = None) -> go.Figure:
    """A sensitivity study's tornado: the output at each parameter's low and high value
    against the nominal, largest swing on top."""
    base = ranking[0]["nominal_output"] if ranking else 0.0
    names = [e["parameter"] for e in ranking]
    fig = go.Figure()
    for key, label, color in (("output_at_low", "parameter low", PALETTE[0]),
                              ("output_at_high", "parameter high", PALETTE[1])):
        fig.add_trace(go.Bar(y=names, x=[e[key] - base for e in ranking], base=base,
                             orientation="h", name=label, marker_color=color,
                             customdata=[[e["low" if key == "output_at_low" else "high"], e[key]]
                                         for e in ranking],
                             hovertemplate=f"%{{y}} = %{{customdata[0]:.4g}}: "
                                           f"%{{customdata[1]:.4g}} {unit}<extra></extra>"))
    fig.update_layout(barmode="overlay", yaxis=dict(autorange="reversed"))
    fig.update_xaxes(title_text=f"{output} [{unit}]")
    return style(fig, title or f"Tornado of {output}", height=160 + 40 * len(names))


def study_histogram(values, output: str, unit: str, limits: Mapping[str, float] | None = None,
                    title: str | None = None) -> go.Figure:
    """Histogram of one output over a study's runs, with regulation or design limits as
    vertical lines (``{"UN R13-H type-0 ≥ 6.43": 6.43}``)."""
    fig = go.Figure(go.Histogram(x=values, name=output, marker_color=PALETTE[0],
                                 hovertemplate=f"%{{x}} {unit}: %{{y}} runs<extra></extra>"))
    for label, limit in (limits or {}).items():
        fig.add_vline(x=limit, line=dict(color="#d62728", dash="dash"),
                      annotation_text=label, annotation_position="top")
    fig.update_xaxes(title_text=f"{output} [{unit}]")
    fig.update_yaxes(title_text="Runs [-]")
    return style(fig, title or f"Distribution of {output}")


def study_scatter(table: pd.DataFrame, x: str, y: str, x_unit: str, y_unit: str,
                  title: str | None = None) -> go.Figure:
    """One output (or parameter) of a study's runs against another, one marker per run."""
    fig = go.Figure(go.Scattergl(x=table[x], y=table[y], mode="markers",
                                 marker=dict(size=4, color=PALETTE[0], opacity=0.6),
                                 hovertemplate=f"{x}: %{{x:.4g}} {x_unit}<br>{y}: "
                                               f"%{{y:.4g}} {y_unit}<extra></extra>"))
    fig.update_xaxes(title_text=f"{x} [{x_unit}]")
    fig.update_yaxes(title_text=f"{y} [{y_unit}]")
    return style(fig, title)


def study_parallel(table: pd.DataFrame, columns: list[str], units: Mapping[str, str],
                   color_by: str | None = None, title: str | None = None) -> go.Figure:
    """Parallel coordinates of a study's runs: one axis per parameter or output (with its
    unit), one line per run, coloured by ``color_by``."""
    dims = [dict(label=f"{c} [{units.get(c, '-')}]", values=table[c]) for c in columns]
    line = dict(color=table[color_by], colorscale="Viridis", showscale=True,
                colorbar=dict(title=f"{color_by} [{units.get(color_by, '-')}]")) \
        if color_by else dict(color=PALETTE[0])
    fig = go.Figure(go.Parcoords(dimensions=dims, line=line))
    return style(fig, title or "Runs in parallel coordinates", height=460)
# ---------------------------------------------------------------------------- validation

#: most points of a model curve drawn in a validation figure [-]
VALIDATION_CURVE_POINTS = 1500


def _quantity_title(name: str, unit: str) -> str:
    """``Pedal travel [mm]`` for a channel, ``name [unit]`` for anything else."""
    return axis_title(name) if name in _NAMES else f"{name.replace('_', ' ')} [{unit}]"


def _changes_text(changes: dict) -> str:
    return ", ".join(f"{k} = {v:g}" if isinstance(v, (int, float)) else f"{k} = {v}"
                     for k, v in changes.items()) or "default set"


def _thesis_points(fig, rows, x_of, unit_of_rows: str, legend: bool,
                   color: str | None = None) -> None:
    """The thesis's values (pass bands as error bars, open diamonds) and the model's (static:
    open circles, dynamic: crosses) at ``x_of(row)``; in ``color``, or black, blue and red."""
    from brakecalc.validation.suite import parse_band

    valued = [r for r in rows if r.value is not None]
    if valued:
        fig.add_trace(go.Scatter(
            x=[x_of(r) for r in valued], y=[r.value for r in valued], name="thesis",
            mode="markers", showlegend=legend,
            marker=dict(size=10, color=color or COLORS["measured"], symbol="diamond-open",
                        line=dict(width=2)),
            error_y=dict(type="data", array=[parse_band(r.band, r.unit).half_width(r.value)
                                             or 0.0 for r in valued], thickness=1.2, width=6),
            text=[f"{r.id} ({r.source}, {r.section} {r.figure}); band {r.band}"
                  for r in valued],
            hovertemplate=f"%{{text}}<br>thesis: %{{y:.4g}} {unit_of_rows}<extra></extra>"))
    for kind, symbol in (("static", "circle-open"), ("dynamic", "x")):
        got = [r for r in rows if getattr(r, f"{kind}_value") is not None]
        if got:
            fig.add_trace(go.Scatter(
                x=[x_of(r) for r in got], y=[getattr(r, f"{kind}_value") for r in got],
                name=f"{kind} model", mode="markers", showlegend=legend,
                marker=dict(size=9, color=color or COLORS[kind], symbol=symbol,
                            line=dict(width=2, color=color or COLORS[kind])),
                text=[r.id for r in got],
                hovertemplate=f"%{{text}}<br>{kind} model: %{{y:.4g}} {unit_of_rows}"
                              "<extra></extra>"))


def _marker_keys(fig) -> None:
    """Legend entries saying what the markers of a curve figure are."""
    for name, symbol in (("thesis value, band as error bar", "diamond-open"),
                         ("static model at the level", "circle-open"),
                         ("dynamic model at the level", "x")):
        fig.add_trace(go.Scatter(x=[None], y=[None], name=name, mode="markers",
                                 marker=dict(size=9, color=COLORS["measured"], symbol=symbol,
                                             line=dict(width=2, color=COLORS["measured"])),
                                 hoverinfo="skip"))


def _legend_below(fig) -> go.Figure:
    """A validation figure's legend under the plot (its run labels are long)."""
    fig.update_layout(height=460, legend=dict(orientation="h", yanchor="top", y=-0.22,
                                              xanchor="left", x=0.0),
                      margin=dict(b=40))
    return fig


def validation_study(result, study: str) -> list[go.Figure]:
    """The figures of one study of a :class:`~brakecalc.validation.ValidationResult`.

    Rows that read a channel where another reaches a level (``pedal_travel_mm@pedal_force_N=
    150``) share a figure per pair of channels and branch: the model's curves of every run the
    rows read, the thesis's values at their levels with the pass band as an error bar, and the
    model's values there. Every other row (features, ratios, component quantities) is a point
    per row, one figure per unit: the thesis's value and band, and the model's value(s).
    """
    from brakecalc.validation.measures import parse_measure

    rows = [r for r in result.rows if r.study == study]
    curves: dict[tuple[str, str, str], list] = {}
    points: dict[str, list] = {}
    for r in rows:
        m = parse_measure(r.measure)
        if m.kind == "channel" and m.condition and m.level is not None:
            curves.setdefault((m.condition, m.quantity, m.branch), []).append((r, m))
        else:
            points.setdefault(r.unit, []).append(r)
    figures = []
    for (x, y, branch), group in curves.items():
        fig = go.Figure()
        several_configs = len({r.config for r, _ in group}) > 1
        colors: dict[int, str] = {}  # a run's record → its colour
        for r, m in group:
            for kind in ("static", "dynamic"):
                record = result.records.get((r.id, kind))
                if record is None or id(record) in colors:
                    continue
                colors[id(record)] = PALETTE[len(colors) % len(PALETTE)]
                label = f"{kind}, {_changes_text(r.changes)}" + (
                    f" ({r.config})" if several_configs else "")
                part = record.frame.iloc[record.branch(branch)]
                step = max(1, len(part) // VALIDATION_CURVE_POINTS)
                fig.add_trace(go.Scatter(
                    x=part[x].iloc[::step], y=part[y].iloc[::step], name=label, mode="lines",
                    line=dict(color=colors[id(record)], width=2,
                              dash="dot" if kind == "static" else "solid"),
                    hovertemplate=_hover(x, y)))
        for r, m in group:  # each row in the colour of the run its model value comes from
            record = result.records.get((r.id, "dynamic")) or result.records.get((r.id, "static"))
            color = colors.get(id(record), COLORS["measured"])
            _thesis_points(fig, [r], lambda _: m.level, r.unit, False,
                           color=color)
        _marker_keys(fig)
        fig.update_xaxes(title_text=_quantity_title(x, _UNITS.get(x, "")))
        fig.update_yaxes(title_text=_quantity_title(y, group[0][0].unit))
        where = "" if branch == "apply" else f" ({branch})"
        figures.append(_legend_below(style(fig, f"{study}: {_NAMES.get(y, y)} against "
                                                f"{_NAMES.get(x, x).lower()}{where}")))
    for unit, group in points.items():
        fig = go.Figure()
        _thesis_points(fig, group, lambda r: r.id, unit, True)
        fig.update_xaxes(title_text="thesis result (row of the suite)", type="category")
        fig.update_yaxes(title_text=f"value [{unit}]")
        what = "dimensionless results" if unit == "-" else f"results in {unit}"
        figures.append(style(fig, f"{study}: {what}", height=420))
    return figures


def validation_counts(table: pd.DataFrame, first: str = "kind") -> go.Figure:
    """Bars per kind (or chapter) of a :func:`brakecalc.validation.counts.kind_table`: rows,
    expressible rows passed, and rows within ±10 % of the thesis's value."""
    table = table[table[first] != "all"]
    fig = go.Figure()
    for i, (column, name) in enumerate([("rows", "rows"), ("passed", "passed"),
                                        ("within_10_percent", "within ±10 %")]):
        fig.add_trace(go.Bar(x=table[first], y=table[column], name=name,
                             marker_color=PALETTE[i],
                             hovertemplate=f"%{{x}}: %{{y}} rows {name}<extra></extra>"))
    fig.update_layout(barmode="group")
    fig.update_xaxes(title_text=first)
    fig.update_yaxes(title_text="rows [-]")
    return style(fig, f"Thesis results per {first}")
