"""The catalogue of switchable physical effects, as data.

Each effect is a named term of the static and dynamic models with the parameters it owns, the
value each parameter takes when the effect is *not* in the model (its neutral value), bounds
and a non-neutral start value for fitting (threshold-type terms have zero gradient at their
neutral value, so a fit must never start there), and the regions of the pedal-feel curve it
acts on. A parameter set records which effects are in the model (``params.effects``);
:func:`resolve` gives the SI numbers the physics sees, with every absent effect neutralised
in this one place.

An effect also names the few **base parameters it interacts with** (``base``): parameters of
the car that are always in the model but whose nominal value trades against the effect's mark
(a jump-in against the booster's threshold force, entrained air against the fluid's bulk
modulus). A diagnosis refits them, within a relative band around their nominal value, together
with the effect, so that an effect is not reported at a wrong size to make up for a base
parameter that is a few per cent off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Callable, Iterable

from brakecalc.errors import ParameterError
from brakecalc.params import EFFECT_IDS, SI_FACTOR, BrakeSystem, field_specs
from brakecalc.reaction_disc import jump_in_band

#: Regions of a pedal-feel record, shared with the comparison and the diagnosis.
REGIONS: tuple[str, ...] = ("threshold_jump_in", "below_10_bar", "10_40_bar", "above_40_bar",
                            "hold", "release")


@dataclass(frozen=True)
class EffectParameter:
    """One parameter owned by an effect, in the engineering unit of its field."""

    path: str
    #: value when the effect is out of the model (math.inf allowed); None: the parameter keeps
    #: its value and the term is switched off where it is computed (see resolve)
    neutral: float | None
    fit_low: float
    fit_high: float
    fit_start: float  # a non-neutral start for fits

    @property
    def unit(self) -> str:
        return field_specs()[self.path].unit


@dataclass(frozen=True)
class BaseParameter:
    """A base parameter an effect interacts with, refitted with it within ``± rel_bound``."""

    path: str
    rel_bound: float  # half-width of the fit band, a share of the nominal value [-]
    why: str  # the physical coupling, in a few words

    def bounds(self, nominal: float) -> tuple[float, float]:
        """Fit bounds around ``nominal``, within the field's allowed range."""
        spec = field_specs()[self.path]
        lo, hi = sorted((nominal * (1 - self.rel_bound), nominal * (1 + self.rel_bound)))
        if spec.ge is not None:
            lo = max(lo, spec.ge)
        if spec.le is not None:
            hi = min(hi, spec.le)
        return lo, hi


@dataclass(frozen=True)
class Effect:
    """A named physical effect: what it is, where it acts, which parameters it owns."""

    id: str
    title: str
    description: str
    regions: tuple[str, ...]
    parameters: tuple[EffectParameter, ...]
    #: parameters a diagnosis fits for this effect (the rest scale with the first, see notes)
    fit: tuple[str, ...]
    #: base parameters a diagnosis refits with this effect (0-2; they are not the effect's)
    base: tuple[BaseParameter, ...] = ()
    #: the effect's size in words, for a parameter set and configuration (see :func:`describe`)
    size: Callable[[BrakeSystem, str], str] | None = None


def _b(path: str, why: str, rel_bound: float = 0.15) -> BaseParameter:
    return BaseParameter(path, rel_bound, why)


def _p(path: str, neutral: float | None, low: float, high: float, start: float) -> EffectParameter:
    return EffectParameter(path, neutral, low, high, start)


# ---- the size of each effect in words (a diagnosis names what it fitted with these) -------

def _caliper_area_mm2(params: BrakeSystem, axle: str) -> float:
    g = params.get
    return math.pi / 4 * g(f"{axle}.piston_diameter") ** 2 * g(f"{axle}.pistons_per_caliper")


def _size_dead_travel(params: BrakeSystem, config: str) -> str:
    s = params.get("master_cylinder.dead_stroke")
    return (f"{s:.2g} mm of master-cylinder stroke (≈ {s * params.pedal.effective_ratio:.2g} mm "
            "of pedal travel) before any pressure builds")


def _size_pad_clearance(params: BrakeSystem, config: str) -> str:
    from brakecalc.configs import get_config

    cfg, g = get_config(config), params.get
    v = (cfg.front_wheels * _caliper_area_mm2(params, "front") * g("front.running_clearance")
         + cfg.rear_wheels * _caliper_area_mm2(params, "rear") * g("rear.running_clearance")) / 1e3
    return (f"the model needs {v:.2g} cm³ more fluid below 1 bar "
            f"({g('front.running_clearance'):.2g} mm front, "
            f"{g('rear.running_clearance'):.2g} mm rear per piston)")


def _size_seal_deformation(params: BrakeSystem, config: str) -> str:
    v0 = params.get("master_cylinder.seal_volume_initial")
    rate = params.get("master_cylinder.seal_volume_rate")
    return (f"the master-cylinder seals take {v0 + rate:.3g} mm³ of fluid by 1 bar and "
            f"{v0 + 50 * rate:.3g} mm³ by 50 bar")


def _size_residual_air(params: BrakeSystem, config: str) -> str:
    v = params.get("fluid.entrained_air")
    return (f"the model needs {v * 10 / 11:.2g} cm³ more fluid by 10 bar, half of it below 1 bar "
            f"({v:.2g} cm³ of air at atmospheric pressure)")


def _size_line_compliance(params: BrakeSystem, config: str) -> str:
    return ("hoses, pipes and calipers take more volume per bar (hose expansion "
            f"{params.get('lines.hose_expansion'):.3g} mm³/(bar·m)): pressure rises more slowly "
            "with pedal travel above 10 bar")


def _size_seal_friction(params: BrakeSystem, config: str) -> str:
    return (f"a friction force of {params.get('master_cylinder.primary_coulomb'):.3g} N at the "
            "primary piston that reverses on release (force hysteresis, also in a hold)")


def _size_viscous_damping(params: BrakeSystem, config: str) -> str:
    c = params.get("master_cylinder.damping")
    return (f"{c:.3g} N·s/m at the master-cylinder piston, "
            f"{c * 0.1 / params.pedal.effective_ratio:.2g} N at 100 mm/s pedal speed, gone in a "
            "hold")


def _size_booster_jump_in(params: BrakeSystem, config: str) -> str:
    b = params.booster
    _, full = jump_in_band(b.reaction_disc_gap, b.reaction_disc_law, b.plunger_end,
                           b.plunger_rounding, b.reaction_disc_bulge_ref,
                           b.reaction_disc_exponent)
    area = math.pi / 4 * (params.master_cylinder.bore * 1e-3) ** 2
    return (f"the rubber crosses the {b.reaction_disc_gap:.2g} mm gap to the plunger at "
            f"{full:.0f} N of output (≈ {full * params.master_cylinder.efficiency / area / 1e5:.3g}"
            " bar): the pressure jumps to it when the booster starts to assist")


def _size_booster_knee(params: BrakeSystem, config: str) -> str:
    return (f"the assist saturates at a depression of {params.get('booster.vacuum'):.2g} bar; "
            "above the knee the pressure rises with the foot force alone")


def _size_booster_hysteresis(params: BrakeSystem, config: str) -> str:
    return (f"on release the pedal side must drop by the poppet spring's "
            f"{params.get('booster.vacuum_valve_spring_preload'):.3g} N before the vacuum valve "
            "re-opens, so the release branch lags the apply branch")


def _size_pedal_damping(params: BrakeSystem, config: str) -> str:
    c = params.get("pedal.damping")
    return (f"{c:.3g} N·s/m at the pedal pad, {c * 0.1:.2g} N at 100 mm/s pedal speed, gone in a "
            "hold")


def _size_pedal_friction(params: BrakeSystem, config: str) -> str:
    return (f"a friction of {params.get('pedal.friction'):.3g} N + "
            f"{params.get('pedal.friction_share'):.2g} × the pedal force at the pedal pad, "
            "against its motion: the pedal force's hysteresis, with the pressure unchanged at a "
            "given pedal travel")


CATALOGUE: dict[str, Effect] = {e.id: e for e in (
    Effect("dead_travel", "master-cylinder dead stroke",
           "Stroke lost before the compensation port (standard tandem) or centre valve closes: "
           "pedal travel with no pressure.",
           ("threshold_jump_in", "below_10_bar"),
           (_p("master_cylinder.dead_stroke", 0.0, 0.0, 8.0, 1.0),),
           ("master_cylinder.dead_stroke",),
           size=_size_dead_travel),
    Effect("pad_clearance", "pad running clearance",
           "Fluid needed to move the caliper pistons across the pad-disc gap before the pads "
           "touch: travel at almost no pressure.",
           ("threshold_jump_in", "below_10_bar"),
           (_p("front.running_clearance", 0.0, 0.0, 1.0, 0.1),
            _p("rear.running_clearance", 0.0, 0.0, 1.0, 0.1)),
           # one parameter: in a diagonal split front and rear clearance only trade volume
           # against each other, and a fit of both wanders along that valley
           ("front.running_clearance",),
           size=_size_pad_clearance),
    Effect("seal_deformation", "seal deformation",
           "Volume taken by the elastic deformation of master-cylinder and caliper seals, mostly "
           "in the first bar (thesis Appendix C-1, Table C1).",
           ("below_10_bar", "10_40_bar"),
           (_p("master_cylinder.seal_volume_initial", 0.0, 0.0, 100.0, 8.0),
            _p("master_cylinder.seal_volume_rate", 0.0, 0.0, 5.0, 0.04),
            _p("front.seal_volume_initial", 0.0, 0.0, 100.0, 0.07),
            _p("front.seal_volume_rate", 0.0, 0.0, 5.0, 0.03),
            _p("rear.seal_volume_initial", 0.0, 0.0, 100.0, 0.07),
            _p("rear.seal_volume_rate", 0.0, 0.0, 5.0, 0.03)),
           ("master_cylinder.seal_volume_initial", "master_cylinder.seal_volume_rate"),
           size=_size_seal_deformation),
    Effect("residual_air", "entrained air",
           "Air left in the fluid: compresses isothermally, so it takes volume mostly at low "
           "pressure and makes the pedal spongy.",
           ("threshold_jump_in", "below_10_bar", "10_40_bar"),
           (_p("fluid.entrained_air", 0.0, 0.0, 10.0, 0.3),),
           ("fluid.entrained_air",),
           (_b("fluid.bulk_modulus", "both set the fluid volume the pedal travel must supply "
               "per bar"),),
           size=_size_residual_air),
    Effect("line_compliance", "line, caliper and pad compliance",
           "Volume taken in proportion to pressure by hose expansion, pipe expansion, caliper "
           "deformation and pad compression: sets the slope of pressure against travel.",
           ("10_40_bar", "above_40_bar"),
           (_p("lines.hose_expansion", 0.0, 0.0, 100.0, 15.0),
            _p("lines.pipe_modulus", math.inf, 50.0, 400.0, 207.0),
            _p("front.caliper_compliance", 0.0, 0.0, 100.0, 8.0),
            _p("rear.caliper_compliance", 0.0, 0.0, 100.0, 3.5),
            _p("front.pad_compressibility", 0.0, 0.0, 20.0, 1.8),
            _p("rear.pad_compressibility", 0.0, 0.0, 20.0, 1.8)),
           ("lines.hose_expansion",),
           size=_size_line_compliance),
    Effect("seal_friction", "seal friction",
           "Stiction and Coulomb friction of the master-cylinder piston seals, growing with "
           "the chamber pressure: a "
           "force offset that reverses on release (hysteresis in force), also in a hold.",
           ("threshold_jump_in", "hold", "release"),
           (_p("master_cylinder.primary_stiction", 0.0, 0.0, 300.0, 40.0),
            _p("master_cylinder.primary_coulomb", 0.0, 0.0, 300.0, 38.0),
            _p("master_cylinder.secondary_stiction", 0.0, 0.0, 300.0, 10.0),
            _p("master_cylinder.secondary_coulomb", 0.0, 0.0, 300.0, 8.0),
            _p("master_cylinder.primary_friction_rate", 0.0, 0.0, 20.0, 1.0),
            _p("master_cylinder.secondary_friction_rate", 0.0, 0.0, 20.0, 1.0)),
           ("master_cylinder.primary_coulomb",),
           (_b("master_cylinder.primary_spring_preload", "both are a force at the pushrod "
               "before pressure builds: the preload in apply and release alike, friction "
               "against the motion"),),
           size=_size_seal_friction),
    Effect("viscous_damping", "viscous damping",
           "Force proportional to piston speed: hysteresis that grows with pedal speed and "
           "vanishes in a hold.",
           ("release",),
           (_p("master_cylinder.damping", 0.0, 0.0, 3000.0, 150.0),),
           ("master_cylinder.damping",),
           size=_size_viscous_damping),
    Effect("booster_jump_in", "booster jump-in",
           "Pressure step when the booster starts to assist: the reaction disc's rubber must "
           "bulge across the air gap to the plunger before it pushes back on it.",
           ("threshold_jump_in",),
           (_p("booster.reaction_disc_gap", 0.0, 0.0, 1.5, 0.3),),
           ("booster.reaction_disc_gap",),
           (_b("booster.threshold_force", "the threshold force sets the pedal force at which "
               "the jump-in pressure appears"),),
           size=_size_booster_jump_in),
    Effect("booster_knee", "booster knee point",
           "Saturation of the assist when the apply chamber reaches atmospheric pressure: the "
           "maximum assist force is the depression times the diaphragm area.",
           ("above_40_bar",),
           (_p("booster.vacuum", None, 0.2, 0.95, 0.7),),
           ("booster.vacuum",),
           (_b("booster.boost_ratio", "the assist slope sets the pressure at which the knee "
               "is reached"),),
           size=_size_booster_knee),
    Effect("booster_hysteresis", "booster valve hysteresis",
           "On release the force on the plunger must fall by the poppet spring's force before "
           "the vacuum valve re-opens (both valves closed in between), and the return spring "
           "force drops the output: the release branch lies below the apply branch.",
           ("hold", "release"),
           # fit bound below the 62.5 N the default threshold force allows (threshold less the
           # valve springs over the clearance); a set with a lower threshold refuses the excess,
           # which the fit scores as a failed model
           (_p("booster.vacuum_valve_spring_preload", 0.0, 0.0, 60.0, 30.0),),
           ("booster.vacuum_valve_spring_preload",),
           size=_size_booster_hysteresis),
    Effect("pedal_friction", "pedal friction",
           "Friction between the pedal pad and its linkage (pivot bushing, booster input rod), "
           "growing with the pedal force: the pedal force is higher on apply and lower on "
           "release, by F_0 + μ_p × the pedal force on each, while the pressure at a given pedal "
           "travel is what it would be without it (the master-cylinder seals' friction moves the "
           "pressure too).",
           ("threshold_jump_in", "hold", "release"),
           (_p("pedal.friction", 0.0, 0.0, 100.0, 10.0),
            _p("pedal.friction_share", 0.0, 0.0, 0.3, 0.03)),
           ("pedal.friction", "pedal.friction_share"),
           size=_size_pedal_friction),
    Effect("pedal_damping", "pedal damping",
           "Force proportional to the pedal's speed between the pedal pad and its linkage "
           "(booster input-rod seal, a pedal damper, a rig's compliant force-cell mount): it "
           "grows with pedal speed and vanishes in a hold like the master cylinder's damping, "
           "but it reaches the pedal in full where the master cylinder's reaches it divided by "
           "the pedal ratio and the booster's multiplication, and the pressure at a given pedal "
           "travel is what it would be without it.",
           ("threshold_jump_in", "below_10_bar", "release"),
           (_p("pedal.damping", 0.0, 0.0, 3000.0, 300.0),),
           ("pedal.damping",),
           size=_size_pedal_damping),
)}

#: every base parameter some effect interacts with
BASE_PATHS: frozenset[str] = frozenset(b.path for e in CATALOGUE.values() for b in e.base)

if BASE_PATHS & {p.path for e in CATALOGUE.values() for p in e.parameters}:  # pragma: no cover
    raise RuntimeError("a base parameter of the effects catalogue is also an effect's parameter")

if tuple(CATALOGUE) != EFFECT_IDS:  # pragma: no cover - a programming error, caught at import
    raise RuntimeError("brakecalc.effects.CATALOGUE and brakecalc.params.EFFECT_IDS disagree")


#: Which measurement separates effects that leave the same mark: (effects, measurement)
SEPARATING_MEASUREMENTS: tuple[tuple[frozenset, str], ...] = (
    (frozenset({"seal_friction", "viscous_damping"}),
     "a hold phase (seal friction keeps its force offset in a hold, damping relaxes to zero)"),
    (frozenset({"viscous_damping", "residual_air"}),
     "applies at two pedal speeds (damping grows with speed, air compression does not)"),
    (frozenset({"dead_travel", "pad_clearance", "residual_air", "seal_deformation"}),
     "data from 0-5 bar at fine pressure resolution (dead stroke, clearance, air and seal "
     "deformation take their volume at different pressures)"),
    (frozenset({"pedal_friction", "seal_friction"}),
     "the pressure against the pedal travel on apply and release (friction at the pedal leaves "
     "it as it is, the master-cylinder seals' friction moves it by bars)"),
    (frozenset({"pedal_damping", "viscous_damping"}),
     "an apply beyond the booster's knee point (above it the master cylinder's damping reaches "
     "the pedal without the booster's multiplication, the pedal's own damping is unchanged)"),
    (frozenset({"pedal_damping", "pedal_friction"}),
     "applies at two pedal speeds (damping grows with speed, friction does not)"),
    (frozenset({"pedal_damping", "booster_hysteresis"}),
     "applies at two pedal speeds (damping grows with speed, the booster valve's dead band "
     "does not)"),
    (frozenset({"pedal_friction", "booster_hysteresis"}),
     "the apply branch (pedal friction raises it as much as it lowers the release, the booster "
     "valve's dead band lowers only the release)"),
    (frozenset({"booster_hysteresis", "seal_friction"}),
     "a force-controlled apply with a hold (seal friction also offsets the apply branch, the "
     "booster valve dead band only the release)"),
    (frozenset({"seal_deformation", "line_compliance"}),
     "a record in the mc_only configuration (master cylinder with its outlets closed: the seals "
     "still take their volume, the lines and calipers do not)"),
    (frozenset({"booster_jump_in", "dead_travel"}),
     "pedal force near the threshold at fine resolution (jump-in is a pressure step at the "
     "booster threshold force, dead stroke travel without force)"),
)


def describe(effect_id: str, params: BrakeSystem, config: str = "full") -> str:
    """The effect and its size in ``params`` in plain words, e.g. ``pad running clearance: the
    model needs 1.9 cm³ more fluid below 1 bar (...)``.

    Examples
    --------
    >>> from brakecalc.params import default
    >>> describe("dead_travel", default())
    'master-cylinder dead stroke: 2 mm of master-cylinder stroke (≈ 5.2 mm of pedal travel) before any pressure builds'
    """
    effect = CATALOGUE[effect_id]
    return f"{effect.title}: {effect.size(params, config)}" if effect.size else effect.title


def separating_measurement(a: str, b: str) -> str:
    """The measurement that would tell effect ``a`` from effect ``b``.

    Examples
    --------
    >>> separating_measurement("seal_friction", "viscous_damping")[:13]
    'a hold phase '
    """
    for group, text in SEPARATING_MEASUREMENTS:
        if a in group and b in group:
            return text
    ra, rb = set(CATALOGUE[a].regions), set(CATALOGUE[b].regions)
    differ = sorted((ra ^ rb) & set(REGIONS), key=REGIONS.index)
    if differ:
        return ("a record that resolves the " + ", ".join(r.replace("_", " ") for r in differ)
                + " region" + ("s" if len(differ) > 1 else "") + " well")
    return "a second record in another configuration (e.g. no_booster or mc_front)"


def parse_effect_ids(text: str | Iterable[str] | None) -> tuple[str, ...]:
    """Effect ids from ``"a,b"`` or a list, checked against the catalogue."""
    if text is None:
        return ()
    items = [t.strip() for t in (text.split(",") if isinstance(text, str) else text)]
    items = [t for t in items if t]
    unknown = [t for t in items if t not in CATALOGUE]
    if unknown:
        raise ParameterError(
            f"unknown effect {', '.join(repr(u) for u in unknown)}; the catalogue has: "
            f"{', '.join(CATALOGUE)} (see `brakecalc effects`)")
    return tuple(dict.fromkeys(items))


def without(params: BrakeSystem, ids: str | Iterable[str] | None) -> BrakeSystem:
    """A copy of ``params`` with the named effects taken out of the model."""
    ids = parse_effect_ids(ids)
    return params.with_values({f"effects.{i}": False for i in ids}) if ids else params


def with_effects(params: BrakeSystem, ids: str | Iterable[str]) -> BrakeSystem:
    """A copy of ``params`` with the named effects put (back) into the model."""
    ids = parse_effect_ids(ids)
    return params.with_values({f"effects.{i}": True for i in ids}) if ids else params


def active(params: BrakeSystem) -> tuple[str, ...]:
    """Ids of the effects in the model, in catalogue order."""
    return tuple(i for i in CATALOGUE if getattr(params.effects, i))


def resolve(params: BrakeSystem) -> SimpleNamespace:
    """SI parameters as the physics sees them: absent effects take their neutral values.

    Besides every field of :meth:`BrakeSystem.to_si`, the result carries
    ``si.booster.max_assist_force`` [N]: depression × effective diaphragm area, or ``inf``
    when the booster knee is out of the model.

    Examples
    --------
    >>> from brakecalc.params import default
    >>> si = resolve(without(default(), "pad_clearance"))
    >>> si.front.running_clearance, default().to_si().front.running_clearance
    (0.0, 0.00015)
    """
    si = params.to_si()
    specs = field_specs()
    for effect in CATALOGUE.values():
        if getattr(params.effects, effect.id):
            continue
        for par in effect.parameters:
            if par.neutral is None:
                continue
            group, name = par.path.split(".")
            unit = specs[par.path].unit
            setattr(getattr(si, group), name, par.neutral * SI_FACTOR[unit])
    b = si.booster
    area = math.pi / 4 * b.diaphragm_diameter ** 2 * b.diaphragm_area_factor
    b.max_assist_force = b.vacuum * area if params.effects.booster_knee else math.inf
    return si


def catalogue_table() -> list[dict]:
    """The catalogue as plain rows (for ``brakecalc effects --json`` and the app)."""
    specs = field_specs()
    return [{
        "id": e.id,
        "title": e.title,
        "description": e.description,
        "regions": list(e.regions),
        "parameters": [{"path": p.path, "unit": specs[p.path].unit,
                        "neutral": _neutral_text(p.neutral),
                        "fit_bounds": [p.fit_low, p.fit_high]} for p in e.parameters],
        "fit": list(e.fit),
        "base": [{"path": b.path, "unit": specs[b.path].unit, "rel_bound": b.rel_bound,
                  "why": b.why} for b in e.base],
    } for e in CATALOGUE.values()]


def _neutral_text(value: float | None) -> float | str:
    if value is None:
        return "term switched off (no saturation)"
    if math.isinf(value):
        return "infinite (rigid)"
    return value
