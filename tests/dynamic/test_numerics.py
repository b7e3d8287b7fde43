"""Numerics: production (implicit Euler + return mapping) against the event-based reference,
solver failures, the pure-Python fallback."""

import os
import subprocess
import sys

import numpy as np
import pytest

from brakecalc.dynamic import _kernels as K
from brakecalc.dynamic import force_ramp, simulate, travel_ramp
from brakecalc.dynamic import solver as solver_module
from brakecalc.dynamic.reference import simulate_reference
from brakecalc.errors import ParameterError, SolverError


@pytest.fixture(scope="module")
def unrestricted(params):
    # the reference has no line restrictions; compare both without them
    return params.with_values({"lines.front_restriction": 0.0, "lines.rear_restriction": 0.0})


@pytest.mark.parametrize("config,drive,primary_bar", [
    ("no_booster", force_ramp(500.0, 500.0, 0.5), 0.1),
    ("no_booster", travel_ramp(45.0, 35.0, 0.5), 0.1),
    # on release the primary seal breaks away and the pressure then falls 0.7 bar/ms (the
    # pistons' 16 N·s/m): the return mapping places the breakaway within one step of the
    # event, 0.27 bar at 1 ms (first order: test_release_breakaway_is_first_order_in_the_step)
    ("full", travel_ramp(55.0, 50.0, 0.5), 0.3),
], ids=["no_booster-force", "no_booster-travel", "full-robot"])
def test_production_agrees_with_event_based_reference(unrestricted, config, drive, primary_bar):
    ref = simulate_reference(unrestricted, config, drive).to_frame()
    prod = simulate(unrestricted, config, drive).to_frame()
    # both circuits within 0.1 bar wherever there is pressure (above 1 bar), but for the
    # release breakaway of the robot case
    tolerance = {"pressure_primary_bar": primary_bar, "pressure_secondary_bar": 0.1}
    for col in ("pressure_primary_bar", "pressure_secondary_bar"):
        loaded = (ref[col] > 1.0).to_numpy()
        assert np.max(np.abs(ref[col] - prod[col]).to_numpy()[loaded]) < tolerance[col], col
    # during the take-up of the robot case the secondary chamber's port closes while its seal
    # breaks away: the event-located reference and the 1 ms return mapping put that kink up to
    # 0.5 mm of secondary-piston stroke apart, 0.23 bar below 1 bar
    assert np.max(np.abs(ref["pressure_primary_bar"] - prod["pressure_primary_bar"])) < \
        primary_bar
    assert np.max(np.abs(ref["pressure_secondary_bar"] - prod["pressure_secondary_bar"])) < 0.25
    assert np.max(np.abs(ref["pedal_travel_mm"] - prod["pedal_travel_mm"])) < 0.2


def test_release_breakaway_is_first_order_in_the_step(unrestricted):
    drive = travel_ramp(55.0, 50.0, 0.5)
    ref = simulate_reference(unrestricted, "full", drive).to_frame()["pressure_primary_bar"]
    errors = [np.abs(simulate(unrestricted, "full", drive, step_s=h).to_frame()[
        "pressure_primary_bar"] - ref).max() for h in (1e-3, 2.5e-4)]
    assert errors[1] < 0.5 * errors[0]
    assert errors[1] < 0.1


def test_force_driven_jump_in_is_first_order_in_the_step(unrestricted):
    """A force-driven booster's transients — the jump-in, and on release the collapse where
    the reaction disc leaves the plunger — are where the first-order backward Euler lags the
    reference visibly. Away from them the two agree to 0.01 bar; with pressure (above 1 bar)
    the error falls with the step. Below 1 bar, in the dead-stroke take-up at the threshold (the
    primary piston crosses its 2 mm in ≈ 5 ms behind a short air-valve pulse), the two stay
    within 0.25 bar."""
    drive = force_ramp(120.0, 120.0, 0.5)
    ref = simulate_reference(unrestricted, "full", drive).to_frame()["pressure_primary_bar"]
    loaded = (ref > 1.0).to_numpy()
    errors = []
    for h in (1e-3, 2.5e-4):
        prod = simulate(unrestricted, "full", drive, step_s=h).to_frame()["pressure_primary_bar"]
        err = np.abs(prod - ref).to_numpy()
        assert np.percentile(err, 95) < 0.01
        assert err.max() < 0.25
        errors.append(err[loaded].max())
    assert errors[0] < 2.0
    assert errors[1] < 0.5 * errors[0]


def test_a_failed_step_raises_solver_error(params, monkeypatch):
    monkeypatch.setattr(solver_module.K, "run", lambda *args: 5)
    with pytest.raises(SolverError, match="did not converge at t = 0.0050 s"):
        simulate(params, "full", force_ramp(100.0))


def test_non_physical_results_are_refused(params, monkeypatch):
    real_run = K.run

    def negative_pressure(q, s0, times, mode, targets, flag, states):
        out = real_run(q, s0, times, mode, targets, flag, states)
        states[3, K.S_P1] = -2e5  # -2 bar gauge: below absolute zero
        return out

    monkeypatch.setattr(solver_module.K, "run", negative_pressure)
    with pytest.raises(SolverError, match="negative absolute pressure"):
        simulate(params, "no_booster", force_ramp(100.0))

    def nan_state(q, s0, times, mode, targets, flag, states):
        out = real_run(q, s0, times, mode, targets, flag, states)
        states[7, K.S_X1] = np.nan
        return out

    monkeypatch.setattr(solver_module.K, "run", nan_state)
    with pytest.raises(SolverError, match="non-finite"):
        simulate(params, "no_booster", force_ramp(100.0))


def test_bad_requests_are_parameter_errors(params):
    with pytest.raises(ParameterError, match="needs a drive"):
        simulate(params, "full")
    with pytest.raises(ParameterError, match="rate_hz"):
        simulate(params, "full", force_ramp(100.0), rate_hz=0.0)
    with pytest.raises(ParameterError, match="unknown configuration 'fulll'"):
        simulate(params, "fulll", force_ramp(100.0))


def test_stiff_corner_cases_converge(params):
    """Kinks everywhere at once: no line or caliper compliance, no damping, a fast snap of the
    booster on release. The nested fallback solve must carry these."""
    from brakecalc.effects import without

    p = without(params, "line_compliance,viscous_damping,residual_air")
    for config in ("full", "no_booster", "circuit_failed", "mc_only"):
        result = simulate(p, config, force_ramp(250.0, 500.0, 0.1), rate_hz=500.0)
        assert result.to_frame()["pressure_primary_bar"].max() > 5.0


def test_pure_python_fallback_gives_the_same_result():
    """The kernel without numba (BRAKECALC_NO_NUMBA=1) is the same code: same numbers."""
    code = ("from brakecalc.dynamic import simulate, force_ramp, _kernels;"
            "from brakecalc.params import default;"
            "r = simulate(default(), 'full', force_ramp(80.0, 400.0, 0.05));"
            "print(_kernels.HAVE_NUMBA, r.to_frame()['pressure_primary_bar'].max())")
    env = {**os.environ, "BRAKECALC_NO_NUMBA": "1"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True, timeout=300).stdout.split()
    assert out[0] == "False"
    compiled = simulate(__import__("brakecalc.params").params.default(), "full",
                        force_ramp(80.0, 400.0, 0.05)).to_frame()["pressure_primary_bar"].max()
    assert float(out[1]) == pytest.approx(compiled, abs=1e-6)


def test_the_pushrod_solve_converges_superlinearly(params, monkeypatch):
    # rod_solve's Illinois step halves the kept end's residual only when that end was kept
    # twice in a row; halved at every step, the secant becomes a bisection: 35 residuals per
    # solve where 5-10 do. Counted on the plain-Python function, whose calls to
    # _rod_residual go through the module (the compiled one would bind them).
    from brakecalc.dynamic.model import build_model

    model = build_model(params, "full")
    calls = []
    plain = getattr(K._rod_residual, "py_func", K._rod_residual)

    def counted(*args):
        calls.append(1)
        return plain(*args)

    monkeypatch.setattr(K, "_rod_residual", counted)
    monkeypatch.setattr(K, "lap_input_force", getattr(K.lap_input_force, "py_func",
                                                      K.lap_input_force))
    monkeypatch.setattr(K, "plunger_stroke", getattr(K.plunger_stroke, "py_func",
                                                     K.plunger_stroke))
    solve = getattr(K.rod_solve, "py_func", K.rod_solve)
    counts = []
    for x1_mm, D, target_mm in ((5.0, 800.0, 40.0), (10.0, 1500.0, 55.0), (2.0, 100.0, 20.0)):
        calls.clear()
        F, _, x_in = solve(model.q, x1_mm * 1e-3, D, K.DRIVE_TRAVEL, target_mm * 1e-3,
                         0.0, 0.0)
        assert F > 0.0
        assert x_in == pytest.approx(target_mm * 1e-3 / model.q[K.L_P], abs=1e-9)
        counts.append(len(calls))
    assert max(counts) <= 20, counts


def test_a_failed_run_advises_only_options_that_exist(params, monkeypatch):
    from brakecalc.cli.commands_dynamic import simulate as simulate_command

    monkeypatch.setattr(solver_module.K, "run", lambda *args: 5)
    with pytest.raises(SolverError) as info:
        simulate(params, "full", force_ramp(100.0))
    message = str(info.value)
    options = {o for p in simulate_command.params for o in p.opts}
    advised = {w.strip("(),;") for w in message.split() if w.startswith(("--", "(--"))}
    assert advised and advised <= options, advised - options
    assert "--rate-hz" not in message  # the output rate: it does not change the step


def test_a_run_that_fails_at_1_ms_is_run_again_at_a_finer_step(params, monkeypatch):
    real_run = K.run
    calls = []

    def first_fails(q, s0, times, *rest):
        calls.append(times[1] - times[0])
        if len(calls) == 1:
            return 5
        return real_run(q, s0, times, *rest)

    monkeypatch.setattr(solver_module.K, "run", first_fails)
    result = simulate(params, "full", force_ramp(100.0, 200.0, 0.1))
    assert calls == pytest.approx([1e-3, solver_module.RETRY_STEP_S])
    assert result.solver.step_s == pytest.approx(solver_module.RETRY_STEP_S)


@pytest.mark.parametrize("config,drive", [
    ("full", force_ramp(150.0, 100.0, 0.5)),
    ("full", travel_ramp(55.0, 50.0, 0.3)),
    ("no_booster", force_ramp(500.0, 500.0, 0.3)),
], ids=["full-force", "full-robot", "no_booster-force"])
def test_the_held_jacobian_changes_the_path_not_the_solution(params, config, drive):
    # K.run keeps each Newton Jacobian for the next step (chord steps); K.step starts every
    # step afresh (a finite-difference Jacobian at each iteration): the same states to the
    # Newton tolerance, wherever the seals' status agrees (it may switch one step apart where
    # a piston comes to rest, with the same forces on either side of the switch)
    model = solver_module._prepare(params, config, drive)
    times = solver_module._time_grid(drive.duration, 1e-3)
    mode, targets = solver_module._targets(drive, times)
    s0 = solver_module._rest_state(model, mode)
    held = np.zeros((len(times), K.NS))
    assert K.run(model.q, s0, times, mode, targets, False, held) == -1
    fresh = np.zeros_like(held)
    fresh[0] = s0
    for i in range(1, len(times)):
        assert K.step(model.q, fresh[i - 1], fresh[i], times[i] - times[i - 1], mode,
                      targets[i]) >= 0, i
    for col, tol in ((K.S_P1, 10.0), (K.S_P2, 10.0), (K.S_X1, 1e-8), (K.S_FIN, 1e-3)):
        np.testing.assert_allclose(held[:, col], fresh[:, col], rtol=0, atol=tol,
                                   err_msg=str(col))
    assert np.mean(held[:, K.S_ST1] == fresh[:, K.S_ST1]) > 0.97
