"""Study specs: what is read, and the message for what is not allowed."""

import json

import numpy as np
import openpyxl
import pytest

from brakecalc.errors import InputFileError, ParameterError
from brakecalc.params import default
from brakecalc.studies import parse_spec, read_spec, thesis_specs
from brakecalc.studies.sampling import check_designs, designs, run_count
from brakecalc.studies.spec import TOLERANCE_SIGMAS, default_tolerance

BASE = {"format": "brakecalc-study/1", "kind": "sweep", "model": "static",
        "parameters": {"master_cylinder.bore": {"values": [19.05, 20.64, 22.22]}}}


def spec(**changes):
    return parse_spec({**BASE, **changes})


@pytest.mark.parametrize("changes, message", [
    ({"format": "brakecalc-study/2"}, "'format' must be 'brakecalc-study/1'"),
    ({"kind": "factorial"}, "'kind' must be one of sweep, monte_carlo, sensitivity, lhs"),
    ({"model": "fem"}, "'model' must be one of static, dynamic"),
    ({"parameters": {}}, "'parameters' must be an object with at least one"),
    ({"parameters": {"master_cylinder.boar": {"values": [20]}}}, "master_cylinder.boar"),
    ({"parameters": {"master_cylinder.bore": {"values": [5.0]}}},
     r"value 5 mm is outside the allowed range"),
    ({"parameters": {"master_cylinder.bore": {"min": 22, "max": 20}}},
     r"min \(22\) must be below max \(20\)"),
    ({"parameters": {"master_cylinder.bore": {"values": [20], "min": 19, "max": 21}}},
     "needs exactly one of 'values', 'min'/'max' or 'distribution'"),
    ({"parameters": {"master_cylinder.bore": {"distribution": "normal", "tolerance": 0.1}}},
     "a sweep needs 'values' or 'min'/'max'/'n'"),
    ({"parameters": {"master_cylinder.type": {"values": [1]}}}, "is not a number"),
    ({"parameters": {"master_cylinder.bore": {"values": ["20"]}}}, "must be a finite number"),
    ({"outputs": ["pedal_force_at_0_9g"]}, "did you mean pedal_force_N_at_0_9g"),
    ({"samples": 10}, "'samples' belongs to monte_carlo and lhs studies"),
    ({"drive": {"force_ramp": {"peak_N": 100, "rate_N_per_s": 100}}},
     "'drive' belongs to dynamic studies"),
    ({"mode": "booster_dead"}, "'mode' must be one of normal, booster_failed"),
    ({"colour": "red"}, "unknown key 'colour'"),
    ({"changes": {"master_cylinder.bore": 20.0}}, "also varied"),
])
def test_bad_spec_says_what_and_what_is_allowed(changes, message):
    with pytest.raises(ParameterError, match=message):
        spec(**changes)


def test_monte_carlo_needs_samples_and_a_tolerance():
    mc = {**BASE, "kind": "monte_carlo",
          "parameters": {"pedal.return_spring_rate": {"distribution": "normal"}}}
    with pytest.raises(ParameterError, match="needs 'samples'"):
        parse_spec({**mc, "parameters": {"booster.boost_ratio": {"min": 5.0, "max": 7.0}}})
    with pytest.raises(ParameterError, match="no tolerance is known for this parameter"):
        parse_spec({**mc, "samples": 10})
    # the boost ratio has the refit band of the diagnosis catalogue
    assert default_tolerance("booster.boost_ratio") == pytest.approx(0.15)
    s = parse_spec({**mc, "samples": 10,
                    "parameters": {"booster.boost_ratio": {"distribution": "normal"}}})
    assert s.parameters[0].tolerance == pytest.approx(0.15)


def test_dynamic_spec_needs_a_drive_it_can_build():
    dyn = {**BASE, "model": "dynamic"}
    with pytest.raises(ParameterError, match="a dynamic study needs 'drive'"):
        parse_spec(dyn)
    with pytest.raises(ParameterError, match="needs peak_N and rate_N_per_s"):
        parse_spec({**dyn, "drive": {"force_ramp": {"peak_N": 100}}})
    with pytest.raises(ParameterError, match="drive:"):
        parse_spec({**dyn, "drive": {"force_ramp": {"peak_N": -5, "rate_N_per_s": 10}}})
    with pytest.raises(ParameterError, match="'config' must be one of"):
        parse_spec({**dyn, "config": "bicycle",
                    "drive": {"force_ramp": {"peak_N": 100, "rate_N_per_s": 100}}})


def test_too_many_runs_are_refused_before_anything_is_built():
    grid = {f"{g}.piston_diameter": {"min": 30, "max": 60, "n": 1000} for g in ("front", "rear")}
    grid["master_cylinder.bore"] = {"min": 18, "max": 24, "n": 100}
    with pytest.raises(ParameterError, match="asks for 100,000,000 runs"):
        spec(parameters=grid)


def test_sweep_is_the_full_grid_last_parameter_fastest():
    s = spec(parameters={"master_cylinder.bore": {"values": [19.05, 22.22]},
                         "booster.boost_ratio": {"min": 5.0, "max": 7.0, "n": 3}})
    table = designs(s, default())
    assert run_count(s) == len(table) == 6
    assert list(table["master_cylinder.bore"]) == [19.05] * 3 + [22.22] * 3
    assert list(table["booster.boost_ratio"]) == [5.0, 6.0, 7.0] * 2


def test_monte_carlo_draws_the_tolerance_as_three_sigma_and_is_seeded():
    s = parse_spec({**BASE, "kind": "monte_carlo", "samples": 20000, "seed": 4,
                    "parameters": {"master_cylinder.bore": {"distribution": "normal",
                                                            "tolerance": 0.03},
                                   "booster.boost_ratio": {"distribution": "uniform",
                                                           "tolerance": 0.1},
                                   "front.piston_diameter": {"values": [54.0, 57.0]}}})
    a, b = designs(s, default()), designs(s, default())
    assert a.equals(b)
    bore = a["master_cylinder.bore"]
    assert bore.mean() == pytest.approx(20.64, rel=1e-3)
    assert bore.std() == pytest.approx(20.64 * 0.03 / TOLERANCE_SIGMAS, rel=0.03)
    boost = a["booster.boost_ratio"]
    assert boost.min() >= 6.4 * 0.9 and boost.max() <= 6.4 * 1.1
    assert boost.std() == pytest.approx(2 * 0.64 / np.sqrt(12), rel=0.03)  # uniform ±10 %
    assert set(a["front.piston_diameter"]) == {54.0, 57.0}


def test_lhs_puts_one_sample_in_each_stratum():
    n = 50
    s = parse_spec({**BASE, "kind": "lhs", "samples": n, "seed": 2,
                    "parameters": {"master_cylinder.bore": {"min": 18.0, "max": 23.0},
                                   "booster.boost_ratio": {"min": 5.0, "max": 8.0}}})
    table = designs(s, default())
    for path, (lo, hi) in (("master_cylinder.bore", (18, 23)), ("booster.boost_ratio", (5, 8))):
        strata = np.floor((table[path] - lo) / (hi - lo) * n).astype(int)
        assert sorted(strata) == list(range(n))


def test_sensitivity_rows_move_one_parameter_at_a_time():
    s = spec(kind="sensitivity",
             parameters={"master_cylinder.bore": {"values": [19.05, 22.22]},
                         "lines.hose_expansion": {"distribution": "uniform", "tolerance": 0.2}})
    table = designs(s, default())
    assert list(table["varied"]) == ["nominal", "master_cylinder.bore", "master_cylinder.bore",
                                     "lines.hose_expansion", "lines.hose_expansion"]
    assert list(table["lines.hose_expansion"]) == [15.0, 15.0, 15.0, 12.0, 18.0]
    assert list(table["master_cylinder.bore"]) == [20.64, 19.05, 22.22, 20.64, 20.64]


def test_a_tolerance_that_leaves_the_allowed_range_is_refused():
    s = parse_spec({**BASE, "kind": "monte_carlo", "samples": 1000,
                    "parameters": {"fluid.entrained_air": {"distribution": "normal",
                                                           "tolerance": 0.9}}})
    with pytest.raises(ParameterError, match=r"fluid.entrained_air: \d+ of 1000 sampled values "
                                             r"lie outside the allowed range"):
        designs(s, default())


def test_invalid_combinations_are_found_by_row_and_by_box_corner():
    s = spec(parameters={"pedal.lever_pedal": {"values": [150.0, 300.0]},
                         "pedal.lever_pushrod": {"values": [100.0, 200.0]}})
    table = designs(s, default())
    with pytest.raises(ParameterError, match="run 1 is not a valid design: .*must be longer"):
        check_designs(table, default())
    with pytest.raises(ParameterError, match="ranges include designs that are not valid, e.g. "
                                             "pedal.lever_pedal = 150, pedal.lever_pushrod = 200"):
        check_designs(table, default(), exact_rows=0)
    ok = designs(spec(parameters={"pedal.lever_pedal": {"values": [250.0, 300.0]},
                                  "pedal.lever_pushrod": {"values": [100.0, 200.0]}}), default())
    check_designs(ok, default(), exact_rows=0)


def test_json_and_workbook_specs_read_the_same(tmp_path):
    doc = {"format": "brakecalc-study/1", "name": "wb", "kind": "sensitivity",
           "model": "dynamic", "config": "no_booster",
           "drive": {"force_ramp": {"peak_N": 300, "rate_N_per_s": 300}, "hold_s": 0.5},
           "parameters": {"master_cylinder.bore": {"values": [19.05, 22.22]},
                          "booster.boost_ratio": {"min": 5.0, "max": 7.0, "n": 3}},
           "outputs": ["peak_pressure_bar", "threshold_force_N"], "seed": 3}
    path = tmp_path / "s.json"
    path.write_text(json.dumps(doc))
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "study"
    for key in ("format", "name", "kind", "model", "config", "seed"):
        ws.append([key, doc[key]])
    ws.append(["drive", json.dumps(doc["drive"])])
    ws.append(["outputs", "peak_pressure_bar, threshold_force_N"])
    ps = wb.create_sheet("parameters")
    ps.append(["path", "values", "min", "max", "n", "distribution", "tolerance"])
    ps.append(["master_cylinder.bore", "19.05, 22.22"])
    ps.append(["booster.boost_ratio", None, 5.0, 7.0, 3])
    wb.save(tmp_path / "s.xlsx")
    from_json, from_xlsx = read_spec(path), read_spec(tmp_path / "s.xlsx")
    assert from_json == from_xlsx
    assert from_json.to_dict()["parameters"]["booster.boost_ratio"] == {"min": 5.0, "max": 7.0,
                                                                        "n": 3}


def test_unreadable_specs_name_the_file(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InputFileError, match="bad.json: not valid JSON"):
        read_spec(bad)
    with pytest.raises(InputFileError, match="use a .json file or an .xlsx workbook"):
        read_spec(tmp_path / "spec.yaml")
    wb = openpyxl.Workbook()
    wb.active.title = "study"
    wb.save(tmp_path / "half.xlsx")
    with pytest.raises(InputFileError, match="sheet 'parameters' is missing"):
        read_spec(tmp_path / "half.xlsx")


def test_every_ready_spec_is_valid():
    specs = thesis_specs()
    assert {"thesis_air_valve_spring", "thesis_booster_depression", "thesis_boost_ratio",
            "thesis_mc_spring_model", "tolerance_stack", "pedal_feel_sensitivity"} <= set(specs)
    for name, path in specs.items():
        s = read_spec(path)
        assert s.name == name and s.description
