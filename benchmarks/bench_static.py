"""Speed of the static calculator: one characteristic, and a design sweep vectorised vs looped.

Run: ``python benchmarks/bench_static.py [--designs 100000] [--loop-designs 2000]``

1. ``static_characteristics(default(), n_points=1000)``: the whole orchestrator (model set-up,
   1000-point curve, 0.9 g figures, volume budget, summary).
2. A sweep over random designs (MC bore, boost ratio, caliper piston diameters, pedal ratio and
   the compliance coefficients, each uniform within its parameter range): line pressure at
   0.9 g, the pedal force and the pedal travel there (volume losses, booster input-rod stroke
   and pedal deflection), computed with the pure functions of
   brakecalc.static, once on arrays and once per design in a Python loop over a subset
   (extrapolated to the full count). The same function does both, so the speed-up is the
   vectorisation alone; the loop's results are checked equal to the sweep's.

Timings are the median of ``--repeats`` runs of ``time.perf_counter``. This is not a test: it
asserts only that the sweep computes the same numbers as ``static_characteristics``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from brakecalc.effects import resolve
from brakecalc.params import SI_FACTOR, default, field_specs
from brakecalc.reaction_disc import band_of_jump_in, jump_in_of
from brakecalc.static import (
    BAR,
    G,
    StaticModel,
    air_compression_loss,
    axle_brake_force,
    booster_input_force,
    brake_torque,
    clearance_loss,
    fluid_compression_loss,
    pad_compression_loss,
    pedal_deflection,
    pedal_travel,
    pipe_loss_coefficient,
    piston_area,
    plunger_spring_force,
    plunger_stroke,
    proportional_loss,
    seal_deformation_loss,
    spring_force,
    static_characteristics,
)

#: the swept parameters; everything else stays at the thesis-car defaults
SWEPT = (
    "master_cylinder.bore", "booster.boost_ratio", "front.piston_diameter",
    "rear.piston_diameter", "pedal.ratio", "lines.hose_expansion", "master_cylinder.compliance",
    "front.caliper_compliance", "rear.caliper_compliance", "front.pad_compressibility",
    "rear.pad_compressibility",
)


def random_designs(n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """``n`` designs, each swept parameter uniform in its allowed range, in SI."""
    specs = field_specs()
    return {path: rng.uniform(specs[path].ge, specs[path].le, n) * SI_FACTOR[specs[path].unit]
            for path in SWEPT}


def at_0_9_g(d: dict, si) -> tuple:
    """Line pressure [Pa], pedal force [N] and pedal travel [m] at 0.9 g for designs ``d``.

    ``d`` holds the swept parameters (SI, scalars or arrays), ``si`` the rest
    (:func:`brakecalc.effects.resolve` of the defaults). Normal mode, all four wheels.
    """
    v, b, mc, f, r, lines, fluid = (si.vehicle, si.booster, si.master_cylinder, si.front,
                                    si.rear, si.lines, si.fluid)
    A_mc = piston_area(d["master_cylinder.bore"])
    A_f, A_r = piston_area(d["front.piston_diameter"]), piston_area(d["rear.piston_diameter"])
    n_f, n_r = 2 * f.pistons_per_caliper, 2 * r.pistons_per_caliper
    # axle brake gains [N/Pa], both pad faces, two wheels per axle
    G_f = axle_brake_force(brake_torque(1.0, 0.0, A_f, f.pistons_per_caliper, f.pad_friction,
                                        f.effective_radius), v.tyre_radius)
    G_r = axle_brake_force(brake_torque(1.0, 0.0, A_r, r.pistons_per_caliper, r.pad_friction,
                                        r.effective_radius), v.tyre_radius)
    # 0.9 g: braking force 0.9·W, above both thresholds
    F_brake = 0.9 * (v.front_axle_load + v.rear_axle_load)
    p = (F_brake + G_f * f.threshold_pressure + G_r * r.threshold_pressure) / (G_f + G_r)
    # volume losses [m³]: the MC stroke, which the springs of the force chain follow
    K_pipe = pipe_loss_coefficient(lines.pipe_outer_diameter - 2 * lines.pipe_wall,
                                   lines.pipe_wall, lines.pipe_modulus)
    V = (mc.dead_stroke * A_mc
         + clearance_loss(A_f, n_f, f.running_clearance, p, f.threshold_pressure)
         + clearance_loss(A_r, n_r, r.running_clearance, p, r.threshold_pressure)
         + seal_deformation_loss(mc.seal_volume_initial, mc.seal_volume_rate, p, mc.seal_count)
         + seal_deformation_loss(f.seal_volume_initial, f.seal_volume_rate, p, n_f)
         + seal_deformation_loss(r.seal_volume_initial, r.seal_volume_rate, p, n_r)
         + air_compression_loss(fluid.entrained_air, p, b.atmospheric_pressure)
         + proportional_loss(d["master_cylinder.compliance"], p)
         + proportional_loss(K_pipe, p, lines.pipe_length)
         + proportional_loss(d["lines.hose_expansion"], p, lines.hose_length)
         + proportional_loss(2 * d["front.caliper_compliance"] + 2 * d["rear.caliper_compliance"], p)
         + pad_compression_loss(A_f, n_f, d["front.pad_compressibility"], p)
         + pad_compression_loss(A_r, n_r, d["rear.pad_compressibility"], p)
         + fluid_compression_loss(fluid.volume, fluid.bulk_modulus, p))
    x_mc = V / A_mc
    # booster and pedal (StaticModel's force chain): the MC primary spring at half the MC
    # stroke (Eq. 3.1) on the output, the diaphragm return spring at the MC stroke
    B, eta, L_p = d["booster.boost_ratio"], mc.efficiency, d["pedal.ratio"]
    F_out = (p * A_mc + spring_force(mc.primary_spring_preload, mc.primary_spring_rate,
                                     0.5 * x_mc)) / eta
    # the jump-in: the output at which the reaction disc's rubber meets the plunger (one
    # booster in the sweep, so its disc law is evaluated once)
    start, F_ji = jump_in_of(b)
    F_band = band_of_jump_in(start, F_ji, b.boost_ratio, b.threshold_force)
    F_ret = spring_force(b.return_spring_preload, b.return_spring_rate, x_mc)
    F_in = booster_input_force(F_out, B, b.threshold_force, F_ji, b.max_assist_force, F_ret,
                               F_band)
    # strokes at the pushrod: pedal deflection and the booster's input rod (plunger)
    G = plunger_spring_force(F_out, b.threshold_force, B, F_ji, b.max_assist_force, F_ret,
                             F_band)
    s_rod = (pedal_deflection(F_in, si.pedal.pushrod_stiffness)
             + plunger_stroke(G, b.threshold_force, b.vacuum_valve_spring_preload,
                              b.air_valve_spring_rate, b.vacuum_valve_spring_rate,
                              b.vacuum_valve_clearance, b.air_valve_clearance))
    S_p = pedal_travel(V, A_mc, s_rod, L_p)
    # the pedal force: the pushrod's over the ratio, and the pedal return spring at the travel
    F_pedal = F_in / L_p + spring_force(si.pedal.return_spring_preload,
                                        si.pedal.return_spring_rate, S_p)
    return p, F_pedal, S_p


def check_against_orchestrator(si) -> None:
    """The sweep function must give static_characteristics' 0.9 g figures for the defaults."""
    params = default()
    plain = params.to_si()
    d = {path: getattr(getattr(plain, path.split(".")[0]), path.split(".")[1]) for path in SWEPT}
    d["pedal.ratio"] = plain.pedal.ratio
    p, F, s = at_0_9_g(d, si)
    summary = static_characteristics(params).summary
    assert math.isclose(p / BAR, summary["pressure_bar_at_0_9g"], rel_tol=1e-12)
    assert math.isclose(F, summary["pedal_force_N_at_0_9g"], rel_tol=1e-12)
    assert math.isclose(s * 1e3, summary["pedal_travel_mm_at_0_9g"], rel_tol=1e-12)
    assert math.isclose(float(StaticModel(params).deceleration(p)), 0.9 * G, rel_tol=1e-9)


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--designs", type=int, default=100_000)
    ap.add_argument("--loop-designs", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--seed", type=int, default=20090101)
    args = ap.parse_args(argv)

    si = resolve(default())
    check_against_orchestrator(si)
    rng = np.random.default_rng(args.seed)
    designs = random_designs(args.designs, rng)

    # 1. one 1000-point characteristic
    t_char = median_time(lambda: static_characteristics(default(), n_points=1000), args.repeats)

    # 2a. the vectorised sweep
    t_vec = median_time(lambda: at_0_9_g(designs, si), args.repeats)
    p, F, s = at_0_9_g(designs, si)

    # 2b. the same function, one design at a time, on a subset
    m = min(args.loop_designs, args.designs)
    rows = [{k: float(v[i]) for k, v in designs.items()} for i in range(m)]

    def loop():
        return [at_0_9_g(row, si) for row in rows]

    t_loop = median_time(loop, max(5, args.repeats // 2))
    looped = np.array(loop(), dtype=float).T
    assert np.allclose(looped, np.array([p[:m], F[:m], s[:m]]), rtol=1e-12, equal_nan=True)
    t_loop_full = t_loop / m * args.designs

    speedup = t_loop_full / t_vec
    print(f"static_characteristics(default(), n_points=1000): {t_char * 1e3:8.2f} ms (median)")
    print(f"vectorised sweep, {args.designs:,} designs:          {t_vec * 1e3:8.2f} ms (median)"
          f"  = {t_vec / args.designs * 1e9:.0f} ns per design")
    print(f"per-design loop, {m:,} designs:                  {t_loop * 1e3:8.2f} ms (median)"
          f"  = {t_loop / m * 1e6:.1f} µs per design")
    print(f"  extrapolated to {args.designs:,} designs:          {t_loop_full:8.2f} s")
    print(f"speed-up of the vectorised sweep:                {speedup:8.0f} ×")
    print(f"sweep results: p(0.9 g) {np.percentile(p / BAR, 5):.0f}-"
          f"{np.percentile(p / BAR, 95):.0f} bar, pedal force {np.nanpercentile(F, 5):.0f}-"
          f"{np.nanpercentile(F, 95):.0f} N, travel {np.percentile(s * 1e3, 5):.0f}-"
          f"{np.percentile(s * 1e3, 95):.0f} mm (5-95 %)")
    print("target: the 10^5 sweep well under 1 s:", "met" if t_vec < 0.5 else "NOT met")
    return {"characteristic_s": t_char, "sweep_s": t_vec, "loop_s_per_design": t_loop / m,
            "speedup": speedup}


if __name__ == "__main__":
    main()
