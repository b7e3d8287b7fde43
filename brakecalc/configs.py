"""Rig and car configurations of the models, as data.

A configuration says which components of the parameter set are in the hydraulic and mechanical
chain: the booster (present, assisting or failed), which calipers the two master-cylinder
circuits feed (the thesis rig closed calipers off with line valves, [1]_ section 4.5), and
whether a circuit has failed (a leak: that circuit cannot hold pressure).

Calipers are counted per circuit and axle. How the four wheels are distributed over the two
circuits follows ``lines.split`` of the parameter set: in a diagonal split each circuit feeds one
front and one rear wheel, in a front/rear split the primary circuit feeds the front axle.

References
----------
.. [1] H. P. Ho, "The influence of braking system component design parameters on pedal force
   and displacement characteristics", PhD thesis, University of Bradford, 2009.
"""

from __future__ import annotations

from dataclasses import dataclass

from brakecalc.errors import ParameterError


@dataclass(frozen=True)
class Config:
    """One configuration: which components are connected."""

    name: str
    description: str
    #: wheels connected, per axle: how many front and how many rear calipers take fluid
    front_wheels: int
    rear_wheels: int
    #: "assisting", "failed" (no depression; the mechanics stay) or "absent" (pushrod on the MC)
    booster: str
    #: None, or "secondary": the secondary circuit leaks (cannot hold pressure)
    failed_circuit: str | None
    #: where the thesis measured it
    source: str
    #: a single front and a single rear caliper on different circuits (the rig's "1 front and
    #: 1 rear"): the front goes on the primary circuit, the rear on the secondary
    one_per_circuit: bool = False
    #: the mode of the static model that stands for it (``brakecalc.static.working_wheels``);
    #: None: the static model cannot represent it (outlets closed, or part of the calipers)
    static_mode: str | None = "normal"

    @property
    def parts(self) -> frozenset[str]:
        """The parts an effect may need (:data:`EFFECT_PARTS`) that this configuration has."""
        parts = {"master cylinder"}
        if self.front_wheels + self.rear_wheels > 0:
            parts.add("calipers")
        if self.booster != "absent":
            parts.add("booster valve")  # the plunger's valve chain, assisting or not
        if self.booster == "assisting":
            parts.add("booster assist")
        return frozenset(parts)

    def wheel_counts(self, split: str) -> tuple[tuple[int, int], tuple[int, int]]:
        """Calipers ``((primary_front, primary_rear), (secondary_front, secondary_rear))``."""
        if self.one_per_circuit:
            return (self.front_wheels, 0), (0, self.rear_wheels)
        if split == "front_rear":
            return (self.front_wheels, 0), (0, self.rear_wheels)
        # diagonal: wheel i of an axle goes to circuit i (FL+RR primary, FR+RL secondary)
        prim = (min(self.front_wheels, 1), min(self.rear_wheels, 1))
        sec = (self.front_wheels - prim[0], self.rear_wheels - prim[1])
        return prim, sec


#: The part of the system each catalogue effect acts through, where not every configuration
#: has it (the rest act in the master cylinder, which all have). The lines' compliance is that
#: of the hoses, pipes, calipers and pads: with the outlets closed at the master cylinder
#: (``mc_only``) none of it is connected. A failed booster has no depression, so nothing
#: assists, jumps in, saturates or re-opens.
EFFECT_PARTS: dict[str, str] = {
    "pad_clearance": "calipers",
    "line_compliance": "calipers",
    "booster_jump_in": "booster assist",
    "booster_knee": "booster assist",
    # the poppet spring's dead band also shapes a failed booster's plunger stroke
    "booster_hysteresis": "booster valve",
}


#: Why the thesis's caliper rigs are taken as one caliper each
RIG_CALIPERS = ("thesis 4.5.4, Fig 4.17; one caliper: the text lists 'front calipers' and 'rear "
                "calipers', but Fig 6.11 puts the rig with 1 front and 1 rear caliper above the "
                "front one in pedal travel, which only one front caliper gives (57² < 57² + 38² "
                "mm² of piston), and the AMESim rig model has a single caliper (Table 5.2)")

CONFIGS: dict[str, Config] = {c.name: c for c in (
    Config("mc_only", "Master cylinder alone, outlets closed, no booster",
           0, 0, "absent", None, "thesis 4.5.4, Fig 4.17 (≈ 10 mm pedal travel)",
           static_mode=None),
    Config("mc_front", "Master cylinder with one front caliper, no booster",
           1, 0, "absent", None, RIG_CALIPERS, static_mode=None),
    Config("mc_rear", "Master cylinder with one rear caliper, no booster",
           0, 1, "absent", None, RIG_CALIPERS, static_mode=None),
    Config("mc_front_rear", "Master cylinder with one front and one rear caliper, no booster",
           1, 1, "absent", None, "thesis 4.5.4, Fig 4.17", one_per_circuit=True,
           static_mode=None),
    Config("no_booster", "Full hydraulic system (four calipers), pushrod directly on the MC",
           2, 2, "absent", None, "thesis 4.5.4, Figs 4.17, 4.18 (58 bar at 800 N, ≈ 52 mm)",
           static_mode="booster_failed"),
    Config("full", "Full system with the vacuum booster",
           2, 2, "assisting", None, "thesis 4.5.4, 6.2.3, 6.6.2 (Figs 4.19, 4.20, 6.16)"),
    Config("booster_failed", "Full system, booster without depression (mechanics remain)",
           2, 2, "failed", None, "UN R13-H failure of energy assistance",
           static_mode="booster_failed"),
    Config("circuit_failed", "Full system with booster, secondary circuit leaking",
           2, 2, "assisting", "secondary", "UN R13-H failure of one circuit",
           static_mode="secondary_failed"),
)}


def not_applicable(config: str | Config, effects) -> dict[str, str]:
    """Effects among ``effects`` that ``config`` has no part for: id → the missing part.

    Such an effect is in the parameter set but changes nothing in that configuration.

    Examples
    --------
    >>> not_applicable("no_booster", ["dead_travel", "booster_knee"])
    {'booster_knee': 'booster assist'}
    """
    parts = get_config(config).parts
    return {e: EFFECT_PARTS[e] for e in effects
            if e in EFFECT_PARTS and EFFECT_PARTS[e] not in parts}


def get_config(name: str | Config) -> Config:
    """The configuration of that name (or the Config itself)."""
    if isinstance(name, Config):
        return name
    try:
        return CONFIGS[name]
    except KeyError:
        raise ParameterError(
            f"unknown configuration {name!r}; available: {', '.join(CONFIGS)}") from None
