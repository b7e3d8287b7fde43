"""The brake-system parameter set: one typed, validated model, grouped, with units and sources.

Values are stored in the *engineering* unit of each field (mm, bar, N, N/m, mm³/bar, ...) so
that workbooks, messages and round trips show the numbers an engineer writes; the physics
works in SI and gets its numbers from :meth:`BrakeSystem.to_si`.

Every field carries, in its metadata, a unit, an allowed range (``ge``/``le``), a description
and the source of its default. The defaults are the thesis car (Honda Accord 1.8 diesel,
Tables 3.2 and 3.3 of [1]_) and the thesis rig (Tables 5.1-5.3), with the corrected loss
coefficients of ``shared/reference/coefficients.md`` instead of the unit-garbled printed ones.

References
----------
.. [1] H. P. Ho, "The influence of braking system component design parameters on pedal force
   and displacement characteristics", PhD thesis, University of Bradford, 2009.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from brakecalc.errors import ParameterError, shown

# SI factor of each unit used by a parameter field (value_SI = value * factor). The test suite
# checks every entry against pint through brakecalc.units, so this table cannot drift; it is
# kept here because to_si() runs inside fits thousands of times and must not call pint.
SI_FACTOR: dict[str, float] = {
    "-": 1.0,
    "N": 1.0,
    "N/m": 1.0,
    "N·s/m": 1.0,
    "kg": 1.0,
    "m": 1.0,
    "mm": 1e-3,
    "bar": 1e5,
    "GPa": 1e9,
    "cm³": 1e-6,
    "mm³": 1e-9,
    "mm³/bar": 1e-9 / 1e5,
    "mm³/(bar·m)": 1e-9 / 1e5,
    "µm/bar": 1e-6 / 1e5,
    "s": 1.0,
    "bar·s/cm³": 1e5 / 1e-6,
    "N/bar": 1.0 / 1e5,
}
# The SI unit each engineering unit converts to (for documentation and the pint cross-check).
SI_UNIT: dict[str, str] = {
    "-": "-", "N": "N", "N/m": "N/m", "N·s/m": "N·s/m", "kg": "kg", "m": "m", "mm": "m",
    "bar": "Pa", "GPa": "Pa", "cm³": "m³", "mm³": "m³", "mm³/bar": "m³/Pa",
    "mm³/(bar·m)": "m³/(Pa·m)", "µm/bar": "m/Pa", "s": "s",
    "bar·s/cm³": "Pa·s/m³", "N/bar": "N/Pa",
}

THESIS = "Ho 2009 thesis"
CORRECTED = "coefficients.md (corrected SI value)"


def P(default: Any, unit: str, ge: float | None, le: float | None, description: str,
      source: str, gt: float | None = None) -> Any:
    """Declare a parameter field: default, unit, allowed range, description and source."""
    if unit not in SI_FACTOR:
        raise KeyError(f"unit {unit!r} has no SI factor in brakecalc.params.SI_FACTOR")
    return Field(default, ge=ge, le=le, gt=gt, description=description,
                 json_schema_extra={"unit": unit, "source": source})


class Group(BaseModel):
    """Base of a parameter group: unknown names are refused, assignments validated."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, frozen=True,
                              allow_inf_nan=False)


class Vehicle(Group):
    front_axle_load: float = P(9205.0, "N", 500, 40000, "Static front axle load of the test mass",
                               f"{THESIS}, Table 3.2")
    rear_axle_load: float = P(7575.0, "N", 500, 40000, "Static rear axle load of the test mass",
                              f"{THESIS}, Table 3.2")
    wheelbase: float = P(2754.0, "mm", 1500, 4500, "Wheelbase", f"{THESIS}, Table 3.2")
    cg_height: float = P(450.0, "mm", 150, 1500, "Height of the centre of gravity above ground",
                         f"{THESIS}, Table 3.2")
    tyre_radius: float = P(307.0, "mm", 150, 550, "Effective (dynamic rolling) tyre radius",
                           f"{THESIS}, Table 3.2")
    road_adhesion: float = P(1.0, "-", 0.05, 1.5, "Tyre-road friction coefficient: an axle "
                             "cannot brake harder than this times its dynamic load",
                             "assumed: dry high-friction surface of the R13-H type-0 test")


class Pedal(Group):
    ratio: Optional[float] = P(None, "-", 1.5, 10.0,
                               "Pedal lever ratio; leave empty to take it from the lever lengths",
                               f"{THESIS}, Eq. 3.14 (levers give 2.60; Table 5.2 says 2.6; "
                               "dead weights gave 2.545, section 4.3.3)")
    lever_pedal: float = P(311.5, "mm", 50, 600, "Lever length, pivot to pedal pad (d_app)",
                           f"{THESIS}, section 3.3.1")
    lever_pushrod: float = P(119.7, "mm", 10, 300, "Lever length, pivot to pushrod (d_in)",
                             f"{THESIS}, section 3.3.1")
    return_spring_rate: float = P(222.0, "N/m", 0, 50000, "Pedal return spring rate, at the pad",
                                  f"{THESIS}, Table 5.2's 1500 N/m read as at the pushrod (the "
                                  "AMESim lever output), i.e. 1500/2.6² at the pad; 1500 N/m at "
                                  "the pad would take ≈ 97 N of the ≈ 150 N that gives 70 bar on "
                                  "the rig (Fig 6.4) and cannot be what was measured")
    return_spring_preload: float = P(0.0, "N", 0, 200, "Pedal return spring preload, at the pad",
                                     "assumed: not given in the thesis")
    pushrod_stiffness: float = P(2e6, "N/m", 1e4, 1e8,
                                 "Stiffness of pedal lever, pivot and pushrod, at the pushrod: "
                                 "its deflection under the pushrod force adds pedal travel",
                                 "assumed: 1 mm at 2 kN; the thesis gives no value")
    friction: float = P(5.0, "N", 0, 200,
                        "Coulomb friction at the pedal pad (pivot bushing, booster input), "
                        "against the pad's motion; acts with the pedal_friction effect",
                        "assumed: the thesis measured none (the effect is out of the default "
                        "model); a few newtons for a polymer-bushed pivot")
    friction_share: float = P(0.005, "-", 0, 0.5,
                              "Pedal friction that grows with the pedal force, per newton of "
                              "it (the pivot's pin load grows with the force); acts with the "
                              "pedal_friction effect",
                              "assumed: μ r_pin (i - 1) / L_pad (pad and pushrod on the same "
                              "side of the pivot: the pin carries (i - 1) × the pad force); "
                              "μ 0.05-0.3, r_pin 5-10 mm, i = 2.6, L_pad = 311.5 mm give "
                              "0.001-0.015")
    damping: float = P(300.0, "N·s/m", 0, 5000,
                       "Viscous damping at the pedal pad, between pad and linkage (booster "
                       "input-rod seal and air-valve silencer, a pedal damper, a rig's "
                       "compliant force-cell mount); acts with the pedal_damping effect",
                       "assumed: the thesis measured none at the pedal (its damping is at the "
                       "master-cylinder pistons; the effect is out of the default model); "
                       "300 N·s/m gives 15 N at the robot's 50 mm/s")

    @model_validator(mode="after")
    def _levers_make_a_lever(self) -> "Pedal":
        if self.lever_pedal <= self.lever_pushrod:
            raise ValueError(
                f"pedal.lever_pedal ({self.lever_pedal:g} mm) must be longer than "
                f"pedal.lever_pushrod ({self.lever_pushrod:g} mm): a brake pedal multiplies force")
        return self

    @property
    def effective_ratio(self) -> float:
        """Pedal ratio in use: the given ratio, else d_app / d_in (Eq. 3.14)."""
        return self.ratio if self.ratio is not None else self.lever_pedal / self.lever_pushrod


class Booster(Group):
    boost_ratio: float = P(6.4, "-", 1.0, 15.0,
                           "Boost ratio B: slope of output force over input force below the "
                           "knee (Eq. 3.15)",
                           f"{THESIS}, sections 4.5.4/6.2.3: the rig's 20 bar at 50 N and 70 bar "
                           "at 150 N pedal force give 0.5 bar/N, B = 6.4 with the 200 N return-"
                           "spring preload taken off the output (Fig 6.1 compares 4 and 6). The "
                           "reaction disc's area ratio, (Ø27/Ø10 mm)² = 7.29 (Table 5.3), is the "
                           "ratio of an ideal, fluid-like rubber; the rig's lower slope is the "
                           "share of the output the rubber carries in shear at the plunger "
                           "bore's edge, so the measured ratio is used")
    threshold_force: float = P(70.0, "N", 0, 500,
                               "Input (pushrod) force at which the booster starts to assist: the "
                               "air-valve spring's force when the plunger reaches its lap point",
                               f"{THESIS}, section 4.5.4: 25-30 N at the pedal × ratio 2.6")
    reaction_disc_gap: float = P(0.5, "mm", 0, 3,
                                 "Air gap between the plunger and the reaction disc at lap: the "
                                 "rubber must bulge across it before it pushes back on the "
                                 "plunger; until then the output jumps (the jump-in)",
                                 f"chosen: with the flat plunger's FEA law (booster.plunger_end) "
                                 f"the rubber closes it at ≈ 570 N of output, a jump-in of "
                                 f"≈ 14.5 bar on the 20.64 mm MC ({THESIS}, 4.5.4 and 6.2.3: "
                                 "12-18 bar); the thesis gives no gap")
    reaction_disc_law: Literal["fea", "linear", "power"] = Field(
        "fea", description="Force-deformation law of the reaction disc's rubber: 'fea' (the "
        "thesis's ABAQUS data for the plunger end), 'linear' (a straight line through its "
        "4000 N point, the AMESim model before the FEA data) or 'power' (reaction_disc_bulge_"
        "ref and reaction_disc_exponent: a measured table fitted with `brakecalc disc-law`)",
        json_schema_extra={"unit": "-", "source": f"{THESIS}, sections 5.7, 6.7, 6.8 (Figs "
                                                  "6.18-6.22)"})
    reaction_disc_bulge_ref: float = P(2.4, "mm", 0.01, 20,
                                       "Rubber bulge at 4000 N of output (power law "
                                       "b = b_ref (F / 4000 N)^n; reaction_disc_law 'power')",
                                       f"{THESIS}, 6.7: 2.4 mm under the flat plunger at 4000 N")
    reaction_disc_exponent: float = P(0.8, "-", 0.1, 3.0,
                                      "Exponent n of the power law (1: a linear rubber; below 1 "
                                      "the rubber stiffens as it bulges)",
                                      "chosen: the shape of the flat FEA table "
                                      "(brakecalc.reaction_disc.BULGE_LAWS)")
    plunger_end: Literal["flat", "rounded"] = Field(
        "flat", description="Shape of the plunger's end at the reaction disc: 'rounded' meets "
        "the rubber gradually (a gradual jump-in) and has its own FEA law",
        json_schema_extra={"unit": "-", "source": f"{THESIS}, sections 5.7.3, 6.7.1, 6.8.1 "
                                                  "(the rig's booster has a flat plunger)"})
    plunger_rounding: float = P(0.9, "mm", 0, 5,
                                "Height of a rounded plunger end (its centre to its rim): the "
                                "extra bulge over which the rubber's contact grows",
                                "assumed: a spherical end of radius 15 mm on the Ø10 mm plunger "
                                f"({THESIS}, Table 5.3); the thesis gives no radius")
    diaphragm_diameter: float = P(255.0, "mm", 100, 400, "Diaphragm diameter",
                                  f"{THESIS}, Table 5.3")
    diaphragm_area_factor: float = P(0.92, "-", 0.5, 1.0,
                                     "Effective pressure area / full diaphragm disc area",
                                     "chosen so that 0.7 bar gives the ≈3.3 kN maximum assist implied "
                                     "by the Fig 6.1 knee points (coefficients.md section 2)")
    vacuum: float = P(0.7, "bar", 0, 1.1, "Depression (vacuum below atmospheric) in the vacuum chamber",
                      f"{THESIS}, Table 5.3 (engine depression 0.7 bar)")
    atmospheric_pressure: float = P(1.0, "bar", 0.5, 1.1, "Atmospheric (absolute) pressure",
                                    f"{THESIS}, Table 5.3")
    return_spring_rate: float = P(3456.0, "N/m", 0, 50000, "Diaphragm return spring rate",
                                  f"{THESIS}, Table 5.3")
    return_spring_preload: float = P(200.0, "N", 0, 2000, "Diaphragm return spring preload",
                                     f"{THESIS}, Table 5.3")
    vacuum_valve_spring_rate: float = P(1000.0, "N/m", 0, 50000,
                                        "Vacuum valve (poppet) spring rate: while the poppet "
                                        "follows the plunger to the vacuum seat it pushes the "
                                        "plunger forward",
                                        f"{THESIS}, Table 5.3")
    vacuum_valve_spring_preload: float = P(40.0, "N", 0, 300,
                                           "Vacuum valve (poppet) spring force with the poppet on "
                                           "the vacuum seat (at lap): the force the pedal side "
                                           "must drop by before the plunger lifts the poppet and "
                                           "the vacuum valve re-opens on release",
                                           f"chosen: with the seal friction the rig's release "
                                           f"force drop before the pressure falls ({THESIS} "
                                           "6.6.1, Fig 6.14: 180 → 120 N); the thesis gives no "
                                           "preload")
    vacuum_valve_clearance: float = P(3.0, "mm", 0.1, 20,
                                      "Poppet travel from the released position to the vacuum "
                                      "seat: the plunger's stroke to its lap point (pedal travel "
                                      "the booster takes before it assists)",
                                      f"{THESIS}, Table 5.3")
    air_valve_spring_rate: float = P(1500.0, "N/m", 0, 50000,
                                     "Air valve (input-rod return) spring rate: the spring the "
                                     "plunger compresses, whose force at the lap point is the "
                                     "threshold force",
                                     f"{THESIS}, Table 5.3; section 6.6.1.1 studies 1000-1800 N/m")
    air_valve_clearance: float = P(5.0, "mm", 0, 20, "Air valve travel from closed to open: "
                                   "the plunger's travel beyond its lap point to its stop on "
                                   "the valve body", f"{THESIS}, Table 5.3")
    fill_time_constant: float = P(0.035, "s", 0.001, 1.0,
                                  "Apply-chamber filling time constant, air valve fully open "
                                  "(dynamic model)",
                                  "assumed: ≈ 0.5 l chamber through a ≈ 5 mm² poppet; the thesis "
                                  "notes the filling is felt at 100 mm/s pedal speed (6.10.1.1)")
    exhaust_time_constant: float = P(0.035, "s", 0.001, 1.0,
                                     "Apply-chamber exhaust time constant, vacuum valve fully "
                                     "open (dynamic model)", "assumed: as the filling")
    valve_opening_stroke: float = P(0.5, "mm", 0.01, 5.0,
                                    "Plunger stroke from a valve seat lifting to full flow "
                                    "(dynamic model)", "assumed")

    @model_validator(mode="after")
    def _vacuum_below_atmosphere(self) -> "Booster":
        if self.vacuum >= self.atmospheric_pressure:
            raise ValueError(
                f"booster.vacuum = {self.vacuum:g} bar must be below booster.atmospheric_pressure "
                f"= {self.atmospheric_pressure:g} bar (the depression cannot exceed the atmosphere)")
        springs = (self.air_valve_spring_rate + self.vacuum_valve_spring_rate) \
            * self.vacuum_valve_clearance * 1e-3
        if self.vacuum_valve_spring_preload + springs > self.threshold_force:
            raise ValueError(
                f"booster.vacuum_valve_spring_preload = {self.vacuum_valve_spring_preload:g} N "
                f"with the valve springs over the {self.vacuum_valve_clearance:g} mm clearance "
                f"({springs:.3g} N) exceeds booster.threshold_force = {self.threshold_force:g} N: "
                "the poppet spring would push the plunger open at rest; allowed: at most "
                f"{max(self.threshold_force - springs, 0.0):.3g} N")
        return self


class MasterCylinder(Group):
    type: Literal["centre_valve", "standard_tandem"] = Field(
        "centre_valve", description="Tandem master cylinder type: centre_valve or standard_tandem; the models "
                    "express the difference through master_cylinder.dead_stroke (the stroke "
                    "before the centre valve or the compensation port closes)",
        json_schema_extra={"unit": "-", "source": f"{THESIS}, section 4.5 (the full-system rig "
                                                  "used a centre-valve MC)"})
    bore: float = P(20.64, "mm", 10, 40, "Master cylinder bore",
                    f"{THESIS}, section 3.3.5 (13/16 in)")
    efficiency: float = P(1.0, "-", 0.5, 1.0, "Mechanical efficiency η of pedal, booster and MC",
                          f"{THESIS}, Eq. 3.18 (the spreadsheet assumes 100 %)")
    primary_spring_rate: float = P(2400.0, "N/m", 0, 50000, "Primary (chamber 1) spring rate",
                                   f"{THESIS}, Table 5.1")
    primary_spring_preload: float = P(70.0, "N", 0, 500, "Primary spring preload",
                                      f"{THESIS}, Table 5.1")
    secondary_spring_rate: float = P(2960.0, "N/m", 0, 50000, "Secondary (chamber 2) spring rate",
                                     f"{THESIS}, Table 5.1")
    secondary_spring_preload: float = P(30.0, "N", 0, 500, "Secondary spring preload",
                                        f"{THESIS}, Table 5.1")
    primary_stiction: float = P(40.0, "N", 0, 500, "Primary piston seal stiction (breakaway) force",
                                f"{THESIS}, Table 5.1")
    primary_coulomb: float = P(38.0, "N", 0, 500, "Primary piston seal Coulomb (sliding) force",
                               f"{THESIS}, Table 5.1")
    secondary_stiction: float = P(10.0, "N", 0, 500, "Secondary piston seal stiction force",
                                  f"{THESIS}, Table 5.1")
    secondary_coulomb: float = P(8.0, "N", 0, 500, "Secondary piston seal Coulomb force",
                                 f"{THESIS}, Table 5.1")
    primary_friction_rate: float = P(1.0, "N/bar", 0, 20,
                                     "Growth of the primary seal's friction (stiction and "
                                     "Coulomb) with its chamber's pressure: the cup's lip is "
                                     "pressed on the bore by the pressure behind it",
                                     f"estimated: μ = 0.1 ({THESIS} 5.4.1, the seal FEA) on a "
                                     "≈ 1.5 mm contact band of the Ø20.64 mm bore, μ p π d b = "
                                     "1.0 N/bar; the FEA found the contact growing with the "
                                     "pressure (6.11, conclusion v)")
    secondary_friction_rate: float = P(1.0, "N/bar", 0, 20,
                                       "Growth of the secondary seal's friction with its "
                                       "chamber's pressure (see primary_friction_rate)",
                                       "estimated: as primary_friction_rate")
    damping: float = P(16.0, "N·s/m", 0, 5000,
                       "Viscous damping of each piston's motion in its bore (seals, fluid in "
                       "the chambers); the lines' share is in lines.front/rear_restriction",
                       f"{THESIS}, Appendix C (Fig C1): 20 N·s/m at the pushrod for the MC "
                       "alone, which is 16 × (1 + 1/4) with the floating piston at half the "
                       "pushrod speed (dynamic.model.pushrod_damping); Table 5.1 and 5.5 give "
                       "150 N·s/m, which the same section contradicts (validation suite)")
    dead_stroke: float = P(2.0, "mm", 0, 10,
                           "Lost stroke before the compensation port / centre valve closes",
                           f"{CORRECTED}: s0 ≈ 1.5-3 mm")
    compliance: float = P(1.0, "mm³/bar", 0, 100, "Master cylinder volume loss coefficient K_mc",
                          f"{CORRECTED}: 0.5e-14 … 2e-14 m³/Pa (printed 1.82e-12 is garbled)")
    seal_count: int = Field(2, ge=0, le=4, description="Number of pressure seals in the MC",
                            json_schema_extra={"unit": "-", "source": f"{THESIS}, Appendix C-1"})
    seal_volume_initial: float = P(8.42, "mm³", 0, 100,
                                   "Seal deformation volume taken up to 1 bar, per seal",
                                   f"{THESIS}, Table C1 (FEA): 8.42 mm³ at 1 bar")
    seal_volume_rate: float = P(0.0425, "mm³/bar", 0, 10, "Seal deformation volume rate, per seal",
                                f"{THESIS}, Table C1: 8.42 mm³ at 1 bar to 10.52 mm³ at 50 bar")
    primary_stroke: float = P(18.0, "mm", 2, 40,
                              "Primary piston free travel until it meets the secondary piston "
                              "(reached when the primary circuit has failed)",
                              "assumed: half of a 36 mm tandem MC stroke")
    secondary_stroke: float = P(18.0, "mm", 2, 40,
                                "Secondary (floating) piston stroke to the bottom of the bore "
                                "(reached when the secondary circuit has failed)",
                                "assumed: half of a 36 mm tandem MC stroke")

    @model_validator(mode="after")
    def _coulomb_below_stiction(self) -> "MasterCylinder":
        for seal in ("primary", "secondary"):
            mu_s, mu_c = getattr(self, f"{seal}_stiction"), getattr(self, f"{seal}_coulomb")
            if mu_c > mu_s:
                raise ValueError(
                    f"master_cylinder.{seal}_coulomb = {mu_c:g} N must not exceed "
                    f"master_cylinder.{seal}_stiction = {mu_s:g} N (breakaway ≥ sliding friction)")
        return self


def _brake(axle: str, piston: float, mu: float, radius: float, threshold: float,
           k_caliper: float) -> type[Group]:
    """Build the front or rear brake group with the axle's defaults (Table 3.3)."""
    table = f"{THESIS}, Table 3.3 ({axle})"

    class Brake(Group):
        pistons_per_caliper: int = Field(1, ge=1, le=8, description="Pistons per caliper (one side "
                                         "for a floating caliper)",
                                         json_schema_extra={"unit": "-", "source": table})
        piston_diameter: float = P(piston, "mm", 15, 100, "Caliper piston diameter",
                                   f"{table}; chosen over Table 5.2's 32 mm (the single AMESim rig "
                                   "caliper) because 57/38 mm reproduce the car's 199.5/73.0 N/bar")
        pad_friction: float = P(mu, "-", 0.05, 1.0, "Pad-disc friction coefficient μ", table)
        effective_radius: float = P(radius, "mm", 50, 300, "Effective friction radius of the disc",
                                    table)
        threshold_pressure: float = P(threshold, "bar", 0, 20,
                                      "Pressure needed before the brake produces torque; it "
                                      "holds the caliper seal's friction too (13 N, Table 5.2, "
                                      "is 0.05 bar on a Ø57 mm piston, 0.11 bar on Ø38 mm)",
                                      table)
        running_clearance: float = P(0.15, "mm", 0, 3, "Pad-disc running clearance per piston",
                                     f"{CORRECTED}: 0.1-0.3 mm per piston is typical (the "
                                     "thesis AMESim 3 mm would swallow the whole pedal travel)")
        pad_compressibility: float = P(1.8, "µm/bar", 0, 20,
                                       "Pad compressibility C: piston travel per pressure",
                                       f"{CORRECTED}: 1.1-2.6 µm/bar; 44 MN/m on a 32 mm piston "
                                       f"(Table 5.2) is 1.8 µm/bar")
        caliper_compliance: float = P(k_caliper, "mm³/bar", 0, 100,
                                      "Caliper deformation volume loss coefficient K_c",
                                      f"{CORRECTED}: 57 mm piston 3.6-15 mm³/bar, 38 mm 1.5-6")
        seal_volume_initial: float = P(0.07, "mm³", 0, 100,
                                       "Caliper seal deformation volume up to 1 bar, per piston",
                                       f"{THESIS}, Table C1: 1.78 mm³ at 55 bar at 0.0316 mm³/bar")
        seal_volume_rate: float = P(0.0316, "mm³/bar", 0, 10,
                                    "Caliper seal deformation volume rate, per piston",
                                    f"{THESIS}, Table C1")
    Brake.__name__ = Brake.__qualname__ = f"{axle.capitalize()}Brake"
    return Brake


FrontBrake = _brake("front", 57.0, 0.40, 150.0, 0.75, 8.0)
RearBrake = _brake("rear", 38.0, 0.38, 130.0, 1.5, 3.5)


class Lines(Group):
    split: Literal["diagonal", "front_rear"] = Field(
        "diagonal", description="Circuit split: diagonal (X) or front_rear (II)",
        json_schema_extra={"unit": "-", "source": f"{THESIS}, section 2 (the diagonal split is "
                                                  "usual for passenger cars; the Accord's is not stated)"})
    pipe_outer_diameter: float = P(4.75, "mm", 2, 12, "Steel pipe outer diameter", CORRECTED)
    pipe_wall: float = P(0.7, "mm", 0.2, 3, "Steel pipe wall thickness", CORRECTED)
    pipe_length: float = P(7.5, "m", 0, 30, "Total steel pipe length", f"{CORRECTED}: 7-8 m")
    pipe_modulus: float = P(207.0, "GPa", 50, 400, "Pipe material elastic modulus", CORRECTED)
    hose_length: float = P(1.6, "m", 0, 10, "Total flexible hose length",
                           "assumed: typical passenger car, 4 hoses × 0.4 m")
    hose_expansion: float = P(15.0, "mm³/(bar·m)", 0, 100, "Hose volume expansion coefficient K_BH",
                              f"{CORRECTED}: 1e-13 … 4e-13 m³/(Pa·m); FMVSS 106 low-expansion "
                              "hose ≈ 16 mm³/(bar·m)")
    front_restriction: float = P(0.0040, "bar·s/cm³", 0, 100,
                                 "Laminar flow resistance of the line (hose, caliper inlet) to "
                                 "each front caliper: the damping the calipers add at the "
                                 "pushrod, A_mc² R (dynamic model; 0: none)",
                                 f"chosen: {THESIS} Appendix C, 52 N·s/m at the pushrod with "
                                 "one front caliper against 20 for the MC alone (Figs C1, C2; "
                                 "dynamic.model.pushrod_damping). Hagen-Poiseuille of a 0.3 m, "
                                 "Ø4 mm rig hose with brake fluid at ≈ 10 mPa·s gives 0.005")
    rear_restriction: float = P(0.0055, "bar·s/cm³", 0, 100,
                                "Laminar flow resistance of the line (hose, caliper inlet) to "
                                "each rear caliper (dynamic model; 0: none)",
                                f"chosen: {THESIS} Appendix C, 60 N·s/m with one rear caliper "
                                "(Fig C3); the two restrictions give 40 N·s/m with one front "
                                "and one rear caliper (thesis 42, Fig C4) and 31 with four "
                                "(thesis 30, section 5.5): validation suite")

    @model_validator(mode="after")
    def _wall_fits(self) -> "Lines":
        if 2 * self.pipe_wall >= self.pipe_outer_diameter:
            raise ValueError(
                f"lines.pipe_wall = {self.pipe_wall:g} mm leaves no bore in a pipe of "
                f"lines.pipe_outer_diameter = {self.pipe_outer_diameter:g} mm; allowed: less "
                f"than half the outer diameter, {self.pipe_outer_diameter / 2:g} mm")
        return self


class Fluid(Group):
    bulk_modulus: float = P(1.6, "GPa", 0.3, 3.0, "Brake fluid bulk modulus",
                            f"{CORRECTED}: C_FL = 6.3e-10 1/Pa (glycol fluid, cold)")
    volume: float = P(60.0, "cm³", 1, 1000, "Pressurised (active) fluid volume V_o",
                      "assumed: MC chambers, pipes and calipers of a compact car (Eq. 3.26)")
    entrained_air: float = P(0.1, "cm³", 0, 20, "Entrained air volume at atmospheric pressure",
                             "assumed: a well-bled system; the thesis gives no value")


EFFECT_IDS: tuple[str, ...] = (
    "dead_travel", "pad_clearance", "seal_deformation", "residual_air", "line_compliance",
    "seal_friction", "viscous_damping", "booster_jump_in", "booster_knee", "booster_hysteresis",
    "pedal_friction", "pedal_damping",
)


class Effects(Group):
    """Which physical effects are in the model (see brakecalc.effects for the catalogue)."""

    dead_travel: bool = Field(True, description="MC dead stroke before the port closes",
                              json_schema_extra={"unit": "-", "source": "catalogue default: on"})
    pad_clearance: bool = Field(True, description="Pad running clearance",
                                json_schema_extra={"unit": "-", "source": "catalogue default: on"})
    seal_deformation: bool = Field(True, description="MC and caliper seal deformation volume",
                                   json_schema_extra={"unit": "-", "source": "catalogue default: on"})
    residual_air: bool = Field(True, description="Entrained air in the fluid",
                               json_schema_extra={"unit": "-", "source": "catalogue default: on"})
    line_compliance: bool = Field(True, description="Hose, pipe, caliper and pad compliance",
                                  json_schema_extra={"unit": "-", "source": "catalogue default: on"})
    seal_friction: bool = Field(True, description="MC and caliper seal stiction/Coulomb friction",
                                json_schema_extra={"unit": "-", "source": "catalogue default: on"})
    viscous_damping: bool = Field(True, description="Viscous damping of the MC pistons",
                                  json_schema_extra={"unit": "-", "source": "catalogue default: on"})
    booster_jump_in: bool = Field(True, description="Booster jump-in (plunger air gap)",
                                  json_schema_extra={"unit": "-", "source": "catalogue default: on"})
    booster_knee: bool = Field(True, description="Booster saturation at the available depression",
                               json_schema_extra={"unit": "-", "source": "catalogue default: on"})
    booster_hysteresis: bool = Field(True, description="Booster valve re-opening and return spring",
                                     json_schema_extra={"unit": "-", "source": "catalogue default: on"})
    pedal_friction: bool = Field(False, description="Friction at the pedal pad (pivot, booster input)",
                                 json_schema_extra={"unit": "-", "source": "catalogue default: off "
                                                    "(the thesis measured no pedal friction)"})
    pedal_damping: bool = Field(False, description="Viscous damping at the pedal pad",
                                json_schema_extra={"unit": "-", "source": "catalogue default: off "
                                                   "(the thesis measured no pedal damping)"})


class BrakeSystem(BaseModel):
    """A complete passenger-car hydraulic brake system (the thesis car by default).

    Examples
    --------
    >>> p = BrakeSystem()
    >>> round(p.pedal.effective_ratio, 3)
    2.602
    >>> round(p.to_si().master_cylinder.bore, 9)  # SI: metres
    0.02064
    """

    model_config = ConfigDict(extra="forbid", validate_assignment=True, frozen=True,
                              allow_inf_nan=False)

    name: str = Field("Honda Accord 1.8 diesel (thesis car)", description="Name of this parameter set")
    vehicle: Vehicle = Vehicle()
    pedal: Pedal = Pedal()
    booster: Booster = Booster()
    master_cylinder: MasterCylinder = MasterCylinder()
    front: FrontBrake = FrontBrake()  # type: ignore[valid-type]
    rear: RearBrake = RearBrake()  # type: ignore[valid-type]
    lines: Lines = Lines()
    fluid: Fluid = Fluid()
    effects: Effects = Effects()

    def to_si(self) -> SimpleNamespace:
        """All numeric parameters converted to SI, as ``si.group.field`` floats.

        Non-numeric fields (type, split, effect flags) are passed through unchanged; the
        pedal ratio in use is ``si.pedal.ratio``.
        """
        groups = {}
        for group_name in GROUPS:
            group = getattr(self, group_name)
            values = {}
            for field_name, info in type(group).model_fields.items():
                value = getattr(group, field_name)
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    value = float(value) * SI_FACTOR[info.json_schema_extra["unit"]]
                values[field_name] = value
            groups[group_name] = SimpleNamespace(**values)
        groups["pedal"].ratio = self.pedal.effective_ratio
        return SimpleNamespace(name=self.name, **groups)

    def get(self, path: str) -> Any:
        """The value at ``group.field`` (engineering unit)."""
        group_name, field_name = _split_path(path)
        return getattr(getattr(self, group_name), field_name)

    def with_values(self, values: dict[str, Any]) -> "BrakeSystem":
        """A validated copy with ``{"group.field": value}`` replaced (engineering units)."""
        return build(_nested(self.model_dump(), values))


GROUPS: tuple[str, ...] = ("vehicle", "pedal", "booster", "master_cylinder", "front", "rear",
                           "lines", "fluid", "effects")


@dataclass(frozen=True)
class FieldSpec:
    """What the workbook, the app and error messages need to know about one parameter."""

    path: str
    group: str
    name: str
    unit: str
    ge: float | None
    le: float | None
    description: str
    source: str
    kind: str  # "float", "int", "optional_float", "bool" or "choice"
    choices: tuple[str, ...] = ()

    @property
    def allowed(self) -> str:
        """The allowed values in words, e.g. ``10 … 40 mm``."""
        if self.kind == "bool":
            return "true or false"
        if self.kind == "choice":
            return " or ".join(self.choices)
        unit = "" if self.unit == "-" else f" {self.unit}"
        text = f"{self.ge:g} … {self.le:g}{unit}"
        if self.kind == "int":
            text = f"a whole number {text}"
        return text + (" (or empty)" if self.kind == "optional_float" else "")


def _spec(group: str, name: str, info: Any) -> FieldSpec:
    extra = info.json_schema_extra or {}
    ge = le = None
    for meta in info.metadata:
        ge = getattr(meta, "ge", ge) if getattr(meta, "ge", None) is not None else ge
        ge = getattr(meta, "gt", ge) if getattr(meta, "gt", None) is not None else ge
        le = getattr(meta, "le", le) if getattr(meta, "le", None) is not None else le
    annotation = info.annotation
    choices: tuple[str, ...] = ()
    if annotation is bool:
        kind = "bool"
    elif annotation is int:
        kind = "int"
    elif annotation is float:
        kind = "float"
    elif getattr(annotation, "__origin__", None) is Literal:
        kind, choices = "choice", tuple(annotation.__args__)
    else:
        kind = "optional_float"
    return FieldSpec(f"{group}.{name}", group, name, extra.get("unit", "-"), ge, le,
                     info.description or "", extra.get("source", ""), kind, choices)


def _build_specs() -> dict[str, FieldSpec]:
    specs: dict[str, FieldSpec] = {}
    for group_name in GROUPS:
        model = BrakeSystem.model_fields[group_name].annotation
        for name, info in model.model_fields.items():
            specs[f"{group_name}.{name}"] = _spec(group_name, name, info)
    return specs


#: built once: the schema is fixed at import, and the model evaluations of a diagnosis
#: (thousands) read it through effects.resolve
_SPECS = _build_specs()


def field_specs() -> dict[str, FieldSpec]:
    """Every parameter of :class:`BrakeSystem`, keyed by path ``group.field``, in order
    (a copy: the specs themselves are frozen)."""
    return dict(_SPECS)


def _split_path(path: str) -> tuple[str, str]:
    if path.count(".") != 1 or path not in _SPECS:
        raise ParameterError(unknown_parameter_message(path))
    group_name, field_name = path.split(".")
    return group_name, field_name


def unknown_parameter_message(path: str) -> str:
    """'unknown parameter ...; did you mean ...?' with the closest known paths."""
    if len(path) > 100:  # no parameter path is this long: nothing close to suggest
        return (f"unknown parameter {shown(path)}; parameters are named group.field, e.g. "
                "'master_cylinder.bore'")
    name = path.rsplit(".", 1)[-1]
    close = difflib.get_close_matches(path, list(_SPECS), n=3, cutoff=0.6)
    if not close:
        by_name = {spec.name: p for p, spec in _SPECS.items()}
        close = [p for p, spec in _SPECS.items() if spec.name == name] or [
            by_name[n] for n in difflib.get_close_matches(name, list(by_name), n=3, cutoff=0.7)]
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else (
        "; parameters are named group.field, e.g. 'master_cylinder.bore' "
        "(run `brakecalc params --out params.xlsx` to see them all)")
    return f"unknown parameter {path!r}{hint}"


def _nested(base: dict[str, Any], values: dict[str, Any]) -> dict[str, Any]:
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    for path, value in values.items():
        if path == "name":
            data["name"] = value
            continue
        group_name, field_name = _split_path(path)
        data[group_name][field_name] = value
    return data


def _describe_error(err: dict[str, Any], locations: dict[str, str]) -> str:
    path = ".".join(str(part) for part in err.get("loc", ()))
    where = f" (at {locations[path]})" if path in locations else ""
    value = err.get("input")
    spec = _SPECS.get(path)
    if err.get("type") == "extra_forbidden":
        return unknown_parameter_message(path) + where
    if spec is None:
        # A cross-field check of a whole group: its message already names the fields.
        return str(err.get("msg", "invalid value")).removeprefix("Value error, ")
    unit = "" if spec.unit == "-" else f" {spec.unit}"
    if err.get("type", "").endswith("_parsing") or err.get("type", "").endswith("_type"):
        problem = (f"{path}{where} = {shown(value)} is not a "
                   f"{'number' if spec.kind != 'bool' else 'true/false'}")
    else:
        problem = f"{path}{where} = {shown(value)}{unit if not isinstance(value, str) else ''} is not allowed"
    return f"{problem} ({spec.description}); allowed: {spec.allowed}"


def validate(data: dict[str, Any], locations: dict[str, str] | None = None
             ) -> tuple[BrakeSystem | None, list[tuple[str, str]]]:
    """Validate nested parameter data: the parameter set, or ``None`` and every problem.

    Returns
    -------
    tuple
        ``(BrakeSystem, [])``, or ``(None, [(path, message), ...])`` with the parameter path
        (``group.field``, or the group for a cross-field rule) of each problem.
    """
    try:
        return BrakeSystem.model_validate(data), []
    except ValidationError as exc:
        return None, [(".".join(str(part) for part in e.get("loc", ())),
                       _describe_error(e, locations or {})) for e in exc.errors()]


def build(data: dict[str, Any], where: str = "",
          locations: dict[str, str] | None = None) -> BrakeSystem:
    """Validate nested parameter data into a :class:`BrakeSystem`, or raise ParameterError.

    Parameters
    ----------
    data : dict
        ``{"group": {"field": value}}`` in the engineering units of the fields.
    where : str
        Where the data came from (file name), put in front of every message.
    locations : dict, optional
        ``{"group.field": "parameters!C12"}``: the cell of each value, named in messages.
    """
    params, found = validate(data, locations)
    if params is None:
        problems = [message for _, message in found]
        prefix = f"{where}: " if where else ""
        if len(problems) == 1:
            raise ParameterError(prefix + problems[0]) from None
        raise ParameterError(prefix + f"{len(problems)} parameter problems:\n  - "
                             + "\n  - ".join(problems))
    return params


PRESETS: dict[str, dict[str, Any]] = {
    # The thesis car with its brake system: every default above.
    "thesis_car": {},
    # The Fig 6.1 spreadsheet study at boost ratio 4 (the thesis compares 4 and 6).
    "thesis_car_boost4": {"booster.boost_ratio": 4.0},
    # The standard-tandem MC rig of thesis section 4.4 (dead weights on the pedal, outlets
    # closed; use it with the dynamic configuration "mc_only"). Its bore is not given: the
    # measured slope, 12 bar for 600 - 100 N of pushrod force, needs ≈ 4 cm², i.e. a 7/8 in
    # (22.2 mm) bore, not the car's 20.64 mm; a compensation-port MC has a shorter lost stroke
    # than the centre-valve one (Fig 4.12: ≈ 4.8 mm of travel in all); the dead-weight test
    # measured the pedal ratio 2.545 (section 4.3.3).
    # The thesis car on the road (section 6.10): the test car's wheel masses (4.7: FL 510 +
    # FR 542 kg, RL 352 + RR 398 kg) and the restriction of the car's rear lines (their valve:
    # the rear lags the front at 100 mm/s pedal speed, 15 vs 10 bar, 6.10.1.1), which the rig's
    # single calipers on short hoses do not have (Appendix C). The car's force gain (0.8 bar/N
    # between 30 and 40 N against the rig's 0.5) is not in it: the thesis names no cause.
    "thesis_car_road": {"vehicle.front_axle_load": 10320.0, "vehicle.rear_axle_load": 7358.0,
                        "lines.rear_restriction": 2.0},
    "thesis_stmc_rig": {"master_cylinder.type": "standard_tandem",
                        "master_cylinder.bore": 22.22, "master_cylinder.dead_stroke": 1.5,
                        "pedal.ratio": 2.545},
}


def preset(name: str = "thesis_car") -> BrakeSystem:
    """A named parameter set (presets are data: overrides of the defaults)."""
    if name not in PRESETS:
        raise ParameterError(f"unknown preset {name!r}; available: {', '.join(PRESETS)}")
    return BrakeSystem().with_values(PRESETS[name]) if PRESETS[name] else BrakeSystem()


def default() -> BrakeSystem:
    """The built-in default vehicle: the thesis car."""
    return preset("thesis_car")


#: The end of a preset's name ("… (thesis car)"), which an edited copy no longer deserves
PRESET_NAME_MARK = " (thesis car)"
#: What marks the name of a parameter set whose values were edited
EDITED_MARK = ", edited"


def edited_name(name: str) -> str:
    """The name of a parameter set edited from one called ``name``: a preset's mark dropped,
    ``, edited`` added once.

    Examples
    --------
    >>> edited_name("Honda Accord 1.8 diesel (thesis car)")
    'Honda Accord 1.8 diesel, edited'
    >>> edited_name(edited_name("my car"))
    'my car, edited'
    """
    if name.endswith(PRESET_NAME_MARK):
        name = name[: -len(PRESET_NAME_MARK)]
    return name if name.endswith(EDITED_MARK) else f"{name}{EDITED_MARK}"
