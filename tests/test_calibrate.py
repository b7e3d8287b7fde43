"""Tests of brakecalc.calibrate: base parameters within tolerances and sensor terms.

The records are made by the dynamic model of the thesis car with base parameters off their
design values, on the brake robot's drive (tests/diagnose_cases.py), with Gaussian sensor
noise, and then given sensor errors by laws the calibration does not fit: a zero offset, a
gain, and a *first-order lag* (not the pure delay the calibration models) on the pressures.
"""

from __future__ import annotations

import io
import json
import sys
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from diagnose_cases import rig_frame  # noqa: E402

from brakecalc.calibrate import calibrate, calibration_text, rest_rows  # noqa: E402
from brakecalc.errors import BrakecalcError, InputFileError, ParameterError  # noqa: E402
from brakecalc.fileio.params_io import (read_params, read_tolerances,  # noqa: E402
                                        write_params)
from brakecalc.fileio.rigdata import RigData  # noqa: E402
from brakecalc.params import default  # noqa: E402
from brakecalc.tolerances import TOLERANCES, free_paths, tolerances_for  # noqa: E402

_CACHE: dict = {}
PRESSURES = ("pressure_primary_bar", "pressure_secondary_bar")


def _lag(t: np.ndarray, x: np.ndarray, tau_s: float) -> np.ndarray:
    """A first-order sensor lag (exact discretisation of dx/dt = (u - x) / τ)."""
    out = np.empty_like(x)
    out[0] = x[0]
    for i in range(1, len(x)):
        a = np.exp(-(t[i] - t[i - 1]) / tau_s)
        out[i] = a * out[i - 1] + (1 - a) * x[i]
    return out


def _record(changes: dict, offsets: dict | None = None, gains: dict | None = None,
            lag_s: float = 0.0, seed: int = 3):
    truth = default().with_values(changes)
    frame = rig_frame(truth, rate_hz=200.0, seed=seed)
    t = frame["time_s"].to_numpy()
    for c in PRESSURES:
        if lag_s:
            frame[c] = _lag(t, frame[c].to_numpy(), lag_s)
    for c, g in (gains or {}).items():
        frame[c] = frame[c] * g
    for c, o in (offsets or {}).items():
        frame[c] = frame[c] + o
    return RigData(data=frame, meta={"file": None, "sheet": "synthetic", "n_rows": len(frame)})


def _calibrated(name: str):
    cases = {
        # boost ratio beyond its ±10 % tolerance, bore within; offsets on three channels
        "boost_low": dict(changes={"booster.boost_ratio": 6.4 * 0.85,
                                   "master_cylinder.bore": 20.64 * 1.004},
                          offsets={"pressure_primary_bar": 0.3, "pedal_force_N": 4.0,
                                   "pedal_travel_mm": 0.4}),
        # the car at its design values, sensors perfect
        "clean": dict(changes={}),
        # a 12 ms first-order lag on both pressure sensors and a 3 % gain on the secondary
        "lag": dict(changes={}, gains={"pressure_secondary_bar": 1.03}, lag_s=0.012),
    }
    if name not in _CACHE:
        rig = _record(**cases[name])
        _CACHE[name] = calibrate(rig, default(), workers=2), rig
    return _CACHE[name]


@pytest.mark.heavy
def test_a_base_parameter_beyond_its_tolerance_is_a_finding_and_the_offsets_come_back():
    res, _ = _calibrated("boost_low")
    boost = res.parameters["booster.boost_ratio"]
    assert not boost.within_tolerance
    assert boost.deviation < -0.10
    # the pressure gain trades with the assist (group of pressure gains): within 4 % of truth
    assert boost.value == pytest.approx(6.4 * 0.85, rel=0.04)
    assert "boost ratio" in res.verdict and "below its design value" in res.verdict
    assert res.sensors["pressure_primary_bar"].offset == pytest.approx(0.3, abs=0.05)
    assert res.sensors["pressure_secondary_bar"].offset == pytest.approx(0.0, abs=0.05)
    assert res.sensors["pedal_force_N"].offset == pytest.approx(4.0, abs=0.6)
    travel = res.sensors["pedal_travel_mm"]
    assert travel.driving and travel.from_rest
    assert travel.offset == pytest.approx(0.4, abs=0.03)
    assert res.initial_error.score > 5.0
    assert res.final_error.score < 1.2
    for p in res.parameters.values():
        if p.path != "booster.boost_ratio" and p.group is None:
            assert p.within_tolerance, p


@pytest.mark.heavy
def test_a_car_at_its_design_values_has_no_finding():
    res, _ = _calibrated("clean")
    assert res.findings() == []
    assert all(p.within_tolerance for p in res.parameters.values())
    assert res.final_error.score < 1.1
    for c, s in res.sensors.items():
        assert abs(s.gain - 1.0) < 0.02, c
    assert "Outside tolerance" not in res.verdict


@pytest.mark.heavy
def test_a_sensor_lag_is_found_as_a_delay_and_a_gain_error_as_a_gain():
    res, _ = _calibrated("lag")
    for c in PRESSURES:
        # a first-order lag of 12 ms delays a ramp by 12 ms
        assert res.sensors[c].delay_s == pytest.approx(0.012, abs=0.004), c
    ratio = res.sensors["pressure_secondary_bar"].gain / res.sensors["pressure_primary_bar"].gain
    assert ratio == pytest.approx(1.03, abs=0.01)
    # the lag smooths the sensor noise too, so the noise estimate (second differences) falls
    # to a third and the score is no measure here: the pressure misfit is at the record's
    # 0.1 bar noise, from 0.8 bar with no delay
    assert res.initial_error.score > 10 * res.final_error.score
    for c in PRESSURES:
        assert res.final_error.rmse[c] < 0.12, c
    assert "delay" in res.verdict


@pytest.mark.heavy
def test_terms_the_record_cannot_separate_are_a_group():
    res, _ = _calibrated("clean")
    members = [set(g["members"]) for g in res.groups]
    # both are volume per bar: a travel-pressure record cannot tell the fluid from the caliper
    assert {"fluid.bulk_modulus", "front.caliper_compliance"} in [
        m & {"fluid.bulk_modulus", "front.caliper_compliance"} for m in members]
    assert res.parameters["fluid.bulk_modulus"].group is not None
    assert all(abs(g["correlation"]) >= 0.95 for g in res.groups)


@pytest.mark.heavy
def test_json_contract():
    res, _ = _calibrated("boost_low")
    doc = json.loads(json.dumps(res.to_dict()))
    assert doc["format"] == "brakecalc-calibrate/1"
    assert doc["initial_error"]["score"] > doc["final_error"]["score"]
    assert set(doc["initial_error"]) == {"score", "rmse", "regions"}
    p = doc["parameters"]["booster.boost_ratio"]
    assert set(p) >= {"value", "nominal", "unit", "stderr", "tolerance", "within_tolerance"}
    assert p["within_tolerance"] is False and p["tolerance"] == 0.10
    s = doc["sensors"]["pressure_primary_bar"]
    assert s["offset"]["unit"] == "bar" and s["offset"]["stderr"] > 0
    assert set(s["gain"]) == {"value", "stderr"} and "delay_s" in s
    assert isinstance(doc["groups"], list) and doc["verdict"]
    assert "Base parameters" in calibration_text(res)


@pytest.mark.heavy
def test_the_calibrated_file_reads_back_with_its_tolerances_and_sensors(tmp_path):
    res, rig = _calibrated("boost_low")
    for suffix in (".json", ".xlsx"):
        out = tmp_path / f"calibrated{suffix}"
        res.write(out)
        back = read_params(out)
        assert back.get("booster.boost_ratio") == pytest.approx(
            res.parameters["booster.boost_ratio"].value)
        assert read_tolerances(out)["booster.boost_ratio"] == 0.10
    doc = json.loads((tmp_path / "calibrated.json").read_text())
    assert doc["sensors"]["pressure_primary_bar"]["offset"]["value"] == pytest.approx(
        res.sensors["pressure_primary_bar"].offset)
    import openpyxl

    wb = openpyxl.load_workbook(tmp_path / "calibrated.xlsx")
    assert "sensors" in wb.sheetnames
    rows = list(wb["sensors"].values)
    assert rows[0][0] == "channel" and {r[0] for r in rows[1:]} >= set(PRESSURES)
    # the corrected record is what the calibrated model explains: offsets gone
    fixed = res.corrected(rig)
    assert float(np.median(fixed.data["pressure_primary_bar"][:40])) == pytest.approx(0, abs=0.05)


def test_tolerances_are_data_with_sources_and_existing_paths():
    from brakecalc.params import field_specs

    specs = field_specs()
    for path, t in TOLERANCES.items():
        assert path in specs and specs[path].kind == "float"
        assert 0 < t.share < 1 and t.source
    assert TOLERANCES["master_cylinder.bore"].share == 0.005
    assert TOLERANCES["booster.boost_ratio"].share == 0.10
    assert TOLERANCES["fluid.bulk_modulus"].share == 0.25
    table = tolerances_for({"booster.boost_ratio": 0.05, "lines.pipe_length": 0.02})
    assert table["booster.boost_ratio"].share == 0.05
    assert "default 0.1" in table["booster.boost_ratio"].source
    assert free_paths(table, "master_cylinder.bore, lines.pipe_length") == [
        "master_cylinder.bore", "lines.pipe_length"]
    with pytest.raises(ParameterError, match="no tolerance"):
        free_paths(table, "front.threshold_pressure")
    with pytest.raises(ParameterError, match="between 0 and 1"):
        tolerances_for({"master_cylinder.bore": 1.5})
    with pytest.raises(ParameterError, match="not a number a calibration can fit"):
        tolerances_for({"master_cylinder.seal_count": 0.1})
    with pytest.raises(ParameterError):
        tolerances_for({"master_cylinder.boer": 0.1})


def test_the_parameter_file_tolerance_column_is_read(tmp_path):
    import openpyxl

    path = tmp_path / "p.xlsx"
    write_params(default(), path)
    assert read_tolerances(path)["master_cylinder.bore"] == 0.005
    wb = openpyxl.load_workbook(path)
    ws = wb["parameters"]
    header = [c.value for c in ws[1]]
    col = header.index("tolerance") + 1
    for row in ws.iter_rows(min_row=2):
        if row[0].value == "booster" and row[1].value == "boost_ratio":
            ws.cell(row[0].row, col, "4 %")
        if row[0].value == "master_cylinder" and row[1].value == "bore":
            ws.cell(row[0].row, col, "tight")
            bad = row[0].row
    wb.save(path)
    with pytest.raises(InputFileError, match=f"parameters!I{bad}"):
        read_tolerances(path)
    ws.cell(bad, col).value = None
    wb.save(path)
    got = read_tolerances(path)
    assert got["booster.boost_ratio"] == pytest.approx(0.04)
    assert "master_cylinder.bore" not in got
    read_params(path)  # the tolerance column does not disturb the parameters


def test_rest_rows_counts_the_leading_rest():
    x = np.r_[np.full(30, 0.5), np.linspace(0.5, 60, 100)]
    assert 28 <= rest_rows(x, 0.05) <= 31
    assert rest_rows(np.linspace(0, 60, 100), 0.05) == 0


def test_bad_input_is_a_brakecalc_error():
    rig = _record({})
    with pytest.raises(ParameterError, match="no tolerance"):
        calibrate(rig, default(), free="pedal.return_spring_preload")
    zero = default().with_values({"lines.front_restriction": 0.0})
    with pytest.raises(ParameterError, match="other than 0"):
        calibrate(rig, zero, free=["lines.front_restriction"],
                  tolerances={"lines.front_restriction": 0.1})
    with pytest.raises(BrakecalcError):
        calibrate(RigData(data=rig.data[["time_s", "pedal_travel_mm"]], meta={}), default())


@pytest.mark.heavy
def test_cli_calibrate_json_out_and_params_round_trip(tmp_path):
    from brakecalc.cli import main
    from brakecalc.fileio.rigtemplate import write_rig_data

    rig = _record({"booster.boost_ratio": 6.4 * 0.92})
    data = tmp_path / "rig.csv"
    write_rig_data(rig.data, data)
    out = tmp_path / "cal.json"
    stdout, stderr = io.StringIO(), io.StringIO()
    with redirect_stdout(stdout), redirect_stderr(stderr):
        code = main(["calibrate", "--data", str(data), "--free",
                     "booster.boost_ratio,master_cylinder.bore", "--out", str(out), "--json",
                     "--workers", "2"])
    assert code == 0, stderr.getvalue()
    doc = json.loads(stdout.getvalue())
    assert list(doc["parameters"]) == ["booster.boost_ratio", "master_cylinder.bore"]
    assert doc["parameters"]["booster.boost_ratio"]["value"] == pytest.approx(6.4 * 0.92,
                                                                              rel=0.03)
    assert read_params(out).get("booster.boost_ratio") == pytest.approx(
        doc["parameters"]["booster.boost_ratio"]["value"])
    with redirect_stdout(io.StringIO()), redirect_stderr(stderr := io.StringIO()):
        code = main(["calibrate", "--data", str(data), "--free", "front.nonsense"])
    assert code == 2 and "no tolerance" in stderr.getvalue()
    with redirect_stdout(io.StringIO()), redirect_stderr(stderr := io.StringIO()):
        code = main(["calibrate", "--data", str(data), "--out", str(tmp_path / "x.txt")])
    assert code == 2 and ".xlsx or .json" in stderr.getvalue()


def test_sensors_at_rest_read_each_offset_from_the_record_and_fit_nothing():
    # the calibration the diagnosis falls back on (sensors="rest"): one simulation, the offsets
    # taken from the samples before the drive starts, the base parameters left at design
    offsets = {"pressure_primary_bar": 0.3, "pedal_force_N": 4.0}
    rig = _record({}, offsets=offsets)
    res = calibrate(rig, default(), sensors="rest")
    assert res.parameters == {} and res.groups == []
    assert res.params == default()
    for channel, offset in offsets.items():
        terms = res.sensors[channel]
        # the standard error of a mean over the rest: noise / √(rest samples), a dozen or more
        assert 0 < terms.offset_stderr < res.noise[channel] / np.sqrt(12), channel
        assert terms.offset == pytest.approx(offset, abs=4 * terms.offset_stderr), channel
    assert res.sensors["pressure_secondary_bar"].offset == pytest.approx(
        0.0, abs=4 * res.sensors["pressure_secondary_bar"].offset_stderr)
    assert res.final_error.score < res.initial_error.score
    assert res.verdict and res.n_evaluations >= 1


@pytest.mark.parametrize("per_sample", [False, True], ids=["one_sigma", "effective_noise"])
def test_the_start_scans_sensor_fit_is_the_least_squares_gain_and_offset_with_the_prior(
        per_sample):
    """:func:`brakecalc.calibrate._sensor_fit` against a least-squares solve of the same
    system: the reading g p + o, and the gain's prior row 2 (g - 1) / tolerance; with one
    noise per channel, and with a noise per sample (a force drive's effective noise)."""
    from types import SimpleNamespace

    from brakecalc.calibrate import PRIOR_SIGMAS, _Layout, _Problem, _sensor_fit
    from brakecalc.tolerances import SENSOR_GAIN_TOLERANCE

    c, sigma = "pressure_primary_bar", 0.1
    t = np.linspace(0.0, 2.0, 400)
    p = 60.0 * np.sin(1.5 * t) ** 2  # the model's pressure [bar]
    y = 1.03 * p + 0.4 + np.random.default_rng(0).normal(0.0, sigma, t.size)
    y[7] = np.nan  # a missing sample is left out
    scale = sigma * (1.0 + 4.0 * np.cos(3.0 * t) ** 2) if per_sample else sigma
    record = SimpleNamespace(time=t, y={c: y}, sigma={c: sigma}, channels=(c,), n=t.size,
                             scale=lambda channel: scale)
    layout = _Layout((), np.array([]), np.array([]), (c,), np.array([sigma]))
    problem = _Problem(record, default(), "full", layout, workers=1)
    problem._cache[()] = {c: p}  # the model run at the (empty) base values
    bound = np.full(3, 1e3)
    cost, u = _sensor_fit(problem, {c: p}, np.zeros(3), -bound, bound)

    ok = np.isfinite(y)
    w = PRIOR_SIGMAS / SENSOR_GAIN_TOLERANCE
    s_ok = np.broadcast_to(scale, t.shape)[ok][:, None]
    A = np.r_[np.c_[p[ok], np.ones(ok.sum())] / s_ok, [[w, 0.0]]]
    b = np.r_[y[ok] / s_ok[:, 0], w]
    (g, o), *_ = np.linalg.lstsq(A, b, rcond=None)
    _, offsets, gains, _ = layout.split(u)
    assert gains[0] == pytest.approx(g, rel=1e-10)
    assert offsets[0] == pytest.approx(o, rel=1e-8)
    assert 1.02 < g < 1.04 and 0.3 < o < 0.5  # and near what the record was made with
    assert cost == pytest.approx(float(np.sum((A @ [g, o] - b) ** 2)), rel=1e-9)
