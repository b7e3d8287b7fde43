"""Pedal feel as one report: the features that judge it and the Brake Feel Index.

The Brake Feel Index (BFI) of Ebert and Kaatz [1]_ (thesis Table A1 [2]_) scores a brake out of
100 points from seven objective measures, each against a target: the item's weight, less a
penalty for each unit the measure lies over its target (none below it), never below zero.
:data:`BFI_ITEMS` holds the weights and penalties as published (per lb and inch; converted
here, 1 lb = 4.448 N, 1 in = 25.4 mm); :class:`FeelTargets` the targets, which the method
leaves to the user. Their defaults: the 22 N that should start the boost (thesis §3.2.3, the
preload force) and, for the rest, the thesis car as brakecalc models it (static model for the
forces and travels at 0.3, 0.5 and 0.8 g, a 150 N force step on the dynamic model for the
response time), so that a design scores 100 where it feels no worse than that car.

:func:`feel_report` makes the report of a static characteristic, a simulation or a rig record
alike: the features of :mod:`brakecalc.features` (one definition each), the index, and the
curve for the three-quadrant diagram (:func:`brakecalc.plots.three_quadrant`).

References
----------
.. [1] E. Ebert and R. Kaatz, "Objective characterization of vehicle brake feel", SAE
   940331, 1994.
.. [2] H. P. Ho, PhD thesis, University of Bradford, 2009, Appendix A, Table A1.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields

import pandas as pd

from brakecalc.errors import ParameterError

LBF = 4.4482216152605  # one pound-force [N]
INCH = 25.4  # [mm]


@dataclass(frozen=True)
class BFIItem:
    """One item of the index: its measure, weight and penalty per unit over target."""

    id: str
    description: str
    feature: str  # the feature (brakecalc.features.FEATURES) it scores
    target: str  # the FeelTargets field
    weight: float  # [index points]
    penalty: float  # [index points] per `per` over target
    per: float  # [the feature's unit]
    per_text: str  # the unit step as published


BFI_ITEMS: tuple[BFIItem, ...] = (
    BFIItem("preload_force", "Preload force (pedal force that starts the pressure)",
            "threshold_force_N", "preload_force_N", 5.0, 1.5, LBF, "lb"),
    BFIItem("low_decel_force", "Low-deceleration (0.3 g) pedal force",
            "pedal_force_at_0_3g_N", "low_decel_force_N", 5.0, 1.0, LBF, "lb"),
    BFIItem("low_decel_travel", "Low-deceleration (0.3 g) pedal travel",
            "pedal_travel_at_0_3g_mm", "low_decel_travel_mm", 20.0, 1.0, INCH, "inch"),
    BFIItem("moderate_decel_force", "Moderate-deceleration (0.5 g) pedal force",
            "pedal_force_at_0_5g_N", "moderate_decel_force_N", 10.0, 1.0, LBF, "lb"),
    BFIItem("moderate_decel_travel", "Moderate-deceleration (0.5 g) pedal travel",
            "pedal_travel_at_0_5g_mm", "moderate_decel_travel_mm", 10.0, 1.0, 2 * INCH,
            "2 inch"),
    BFIItem("high_decel_force", "High-deceleration (0.8 g) pedal force",
            "pedal_force_at_0_8g_N", "high_decel_force_N", 20.0, 1.0, LBF, "lb"),
    BFIItem("response_time", "Response time (step apply to 90 % of the deceleration)",
            "response_time_s", "response_time_s", 30.0, 1.5, 0.01, "0.01 s"),
)

THESIS_CAR = "the thesis car as brakecalc models it (defaults, rounded)"


@dataclass(frozen=True)
class FeelTargets:
    """Targets of the Brake Feel Index [N, mm, s]; see the module doc for the defaults."""

    preload_force_N: float = 22.0
    low_decel_force_N: float = 51.0
    low_decel_travel_mm: float = 33.0
    moderate_decel_force_N: float = 78.0
    moderate_decel_travel_mm: float = 39.0
    high_decel_force_N: float = 117.0
    response_time_s: float = 0.035
    sources: dict = field(default_factory=lambda: {
        "preload_force_N": "thesis §3.2.3: ≈ 22 N should start the boost (after Day & "
                           "Shilton 2008, Limpert 1999)",
        **{name: THESIS_CAR for name in ("low_decel_force_N", "low_decel_travel_mm",
                                         "moderate_decel_force_N", "moderate_decel_travel_mm",
                                         "high_decel_force_N")},
        "response_time_s": "the thesis car's dynamic model on a 150 N step (10 kN/s): 33 ms, "
                           "rounded up to 35 ms",
    }, compare=False)

    @classmethod
    def from_dict(cls, values: dict, where: str = "") -> "FeelTargets":
        """Targets from ``{"preload_force_N": 25, ...}``; the rest keep their defaults."""
        names = [f.name for f in fields(cls) if f.name != "sources"]
        prefix = f"{where}: " if where else ""
        for key, value in values.items():
            if key not in names:
                raise ParameterError(f"{prefix}unknown feel target {key!r}; allowed: "
                                     f"{', '.join(names)}")
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                raise ParameterError(f"{prefix}feel target {key} must be a positive number, "
                                     f"not {value!r}")
        given = {k: float(v) for k, v in values.items()}
        default = cls()
        sources = {k: ("given" if k in given else s) for k, s in default.sources.items()}
        return cls(**{**{n: getattr(default, n) for n in names}, **given}, sources=sources)

    def to_dict(self) -> dict:
        out = asdict(self)
        sources = out.pop("sources")
        return {"values": out, "sources": sources}


def brake_feel_index(features: dict, targets: FeelTargets | None = None) -> dict:
    """The Brake Feel Index of a record's features.

    Returns
    -------
    dict
        ``index`` (the points scored [0-100], ``None`` unless every item has its measure),
        ``points_available`` (the weights of the items that have one), ``points_scored``
        (their scores), ``items[]`` (id, description, feature, value, target, weight,
        penalty_per_unit, score; score ``None`` without the measure) and ``missing`` (the
        items without one: a static curve has no response time).
    """
    targets = targets or FeelTargets()
    items, missing = [], []
    for item in BFI_ITEMS:
        value = features.get(item.feature)
        target = getattr(targets, item.target)
        score = None
        if value is not None:
            excess = max(float(value) - target, 0.0) / item.per
            score = max(item.weight - item.penalty * excess, 0.0)
        else:
            missing.append(item.id)
        items.append({"id": item.id, "description": item.description, "feature": item.feature,
                      "value": value, "target": target, "weight": item.weight,
                      "penalty": f"{item.penalty:g} points per {item.per_text} over target",
                      "score": score})
    scored = [i for i in items if i["score"] is not None]
    points = sum(i["score"] for i in scored)
    return {"index": points if not missing else None,
            "points_scored": points, "points_available": sum(i["weight"] for i in scored),
            "items": items, "missing": missing, "targets": targets.to_dict()}


@dataclass
class FeelReport:
    """The pedal feel of one source: features, Brake Feel Index and the curves behind them."""

    source: str  # "static", "dynamic" or "rig"
    name: str
    features: dict
    bfi: dict
    curve: pd.DataFrame  # pedal_force_N, pressure, pedal_travel_mm, deceleration_mps2[, time_s]
    step: pd.DataFrame | None = None  # the step apply of the response time, if one was run
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        from brakecalc.features import FEATURES
        from brakecalc.jsonable import clean

        return {"format": "brakecalc-feel/1", "source": self.source, "name": self.name,
                "features": clean(self.features),
                "feature_units": {k: u for k, (u, _) in FEATURES.items()},
                "brake_feel_index": clean(self.bfi), "notes": list(self.notes)}

    def figures(self) -> dict:
        """The report's plotly figures by title (three-quadrant, loops, BFI, step)."""
        from brakecalc import plots

        figs = {"Three-quadrant diagram": plots.three_quadrant(self.curve),
                "Pedal force against travel": plots.pedal_force_vs_travel(self.curve),
                "Brake Feel Index": plots.feel_index(self.bfi)}
        if self.step is not None:
            figs["Step apply: deceleration against time"] = plots.time_series(
                self.step, ["deceleration_mps2"], title="Step apply")
        return figs


#: the dynamic report's drives: a slow apply for the curves and loops, a step for the time
SLOW_APPLY = {"peak_N": 150.0, "rate_N_per_s": 100.0, "hold_s": 1.0}
STEP_APPLY = {"peak_N": 150.0, "rate_N_per_s": 10_000.0, "hold_s": 1.0}


def feel_report(params=None, source: str = "dynamic", rig=None, config: str = "full",
                targets: FeelTargets | None = None) -> FeelReport:
    """The pedal-feel report of the static model, the dynamic model or a rig record.

    Parameters
    ----------
    params : BrakeSystem
        Parameter set (default: the thesis car); the rig record's boost ratio uses it too.
    source : str
        ``static``, ``dynamic`` or ``rig`` (with ``rig``, a :class:`~brakecalc.fileio.RigData`).
    config : str
        Configuration of the dynamic model.
    targets : FeelTargets, optional
        Targets of the Brake Feel Index.
    """
    from brakecalc.features import extract_features
    from brakecalc.params import default

    params = params or default()
    notes: list[str] = []
    step = None
    if source == "static":
        from brakecalc.static import static_characteristics

        result = static_characteristics(params)
        curve, features = result.curve, dict(result.features)
        notes.append("the static model has no time: no response time, so no complete index")
    elif source == "dynamic":
        from brakecalc.dynamic import force_ramp, simulate

        slow = simulate(params, config, force_ramp(**SLOW_APPLY), rate_hz=200.0)
        curve, features = slow.to_frame(), slow.summary()
        stepped = simulate(params, config, force_ramp(**STEP_APPLY), rate_hz=1000.0)
        step = stepped.to_frame()
        features["response_time_s"] = stepped.summary()["response_time_s"]
        notes.append(f"curves and loops: {slow.drive.description}; response time: "
                     f"{stepped.drive.description}")
    elif source == "rig":
        if rig is None:
            raise ParameterError("a rig report needs the record (--data RIG.xlsx)")
        curve = rig.data
        features = extract_features(curve, rig.input_channel, params)
        notes.append("response time read from the record: meaningful on a step apply")
    else:
        raise ParameterError(f"unknown feel source {source!r}; allowed: static, dynamic, rig")
    return FeelReport(source, params.name, features, brake_feel_index(features, targets),
                      curve, step, notes)
