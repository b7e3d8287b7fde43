"""Vehicle stops: kinematics, R13-H figures and checks, the thesis car tests, brakecalc stop."""

import json

import numpy as np
import pytest

from brakecalc.cli import main
from brakecalc.errors import ParameterError
from brakecalc.params import default
from brakecalc.static import G
from brakecalc.stop import mfdd, stop_kinematics, thesis_car_test, vehicle_stop


def test_constant_deceleration_stops_where_the_formula_says():
    t = np.linspace(0.0, 5.0, 5001)
    v, s, t_stop = stop_kinematics(t, np.full_like(t, 8.0), 25.0)
    assert t_stop == pytest.approx(25.0 / 8.0, abs=1e-9)
    assert s[-1] == pytest.approx(25.0 ** 2 / 16.0, rel=1e-6)  # v0²/(2a) [m]
    assert v[-1] == 0.0 and np.all(np.diff(s) >= 0)


def test_mfdd_of_a_constant_deceleration_is_that_deceleration():
    v0 = 80 / 3.6
    s = lambda v: (v0 ** 2 - v ** 2) / (2 * 5.0)  # noqa: E731
    assert mfdd(80.0, s(0.8 * v0), s(0.1 * v0)) == pytest.approx(5.0)


def test_hard_stop_is_adhesion_limited_and_passes_type_0():
    v0 = 100 / 3.6
    r = vehicle_stop(default(), 100.0, force_ramp={"peak_N": 300, "rate_N_per_s": 1000})
    f = r.summary()
    ideal = v0 ** 2 / (2 * G)  # μ = 1 from the first instant [m]
    assert ideal < f["stopping_distance_m"] < ideal + v0 * f["build_up_time_s"]
    assert f["mfdd_mps2"] == pytest.approx(G, rel=1e-3)  # fully developed: μ g
    assert 0.05 < f["build_up_time_s"] < 0.5  # [s]
    checks = r.checks().set_index("id")
    assert checks.loc["r13h_type0_mfdd", "passed"] and checks.loc[
        "r13h_type0_stopping_distance", "limit"] == pytest.approx(70.0, abs=0.01)
    low = vehicle_stop(default().with_values({"vehicle.road_adhesion": 0.5}), 100.0,
                       force_ramp={"peak_N": 300, "rate_N_per_s": 1000})
    assert low.summary()["mfdd_mps2"] == pytest.approx(0.5 * G, rel=0.02)
    assert low.summary()["stopping_distance_m"] > 1.9 * f["stopping_distance_m"] - 10


def test_degraded_stop_is_held_to_its_own_limit_and_a_weak_one_fails():
    r = vehicle_stop(default(), 100.0, "booster_failed",
                     force_ramp={"peak_N": 500, "rate_N_per_s": 1000})
    checks = r.checks().set_index("id")
    assert checks.loc["r13h_assistance_failure_mfdd", "limit"] == 2.44
    assert checks.loc["r13h_assistance_failure_mfdd", "passed"]
    weak = vehicle_stop(default(), 100.0, "booster_failed",
                        force_ramp={"peak_N": 120, "rate_N_per_s": 1000})
    assert not weak.checks().set_index("id").loc["r13h_assistance_failure_mfdd", "passed"]
    too_hard = vehicle_stop(default(), 50.0, force_ramp={"peak_N": 700, "rate_N_per_s": 2000})
    assert not too_hard.checks().set_index("id").loc["r13h_pedal_force", "passed"]


def test_a_car_that_does_not_stop_says_so():
    r = vehicle_stop(default(), 100.0, force_ramp={"peak_N": 20, "rate_N_per_s": 100})
    f = r.summary()
    assert f["stopping_distance_m"] is None and f["mfdd_mps2"] is None
    assert any("has not stopped" in n for n in r.notes)
    assert r.checks().set_index("id").loc["r13h_type0_stopping_distance", "passed"] is False


def test_thesis_car_tests_run_with_the_measured_loads():
    r = thesis_car_test("thesis_robot_50kmh")
    assert r.v0_kmh == 50.0 and "27 mm" in r.drive
    assert r.summary()["peak_pedal_travel_mm"] == pytest.approx(27.0)
    assert r.notes[0].startswith("the thesis measured: brake robot")
    with pytest.raises(ParameterError, match="unknown car test"):
        thesis_car_test("thesis_robot_30kmh")


def test_bad_stop_inputs_are_refused():
    with pytest.raises(ParameterError, match="one drive"):
        vehicle_stop(default(), 100.0)
    with pytest.raises(ParameterError, match="car configuration"):
        vehicle_stop(default(), 100.0, "mc_only", force_ramp={"peak_N": 100,
                                                              "rate_N_per_s": 100})


def test_cli_stop(capsys, tmp_path):
    code = main(["stop", "--v0", "80", "--force-ramp", "250", "--json",
                 "--out", str(tmp_path / "stop.csv")])
    out, err = capsys.readouterr()
    assert code == 0, err
    doc = json.loads(out)
    assert doc["format"] == "brakecalc-stop/1" and doc["v0_kmh"] == 80.0
    assert doc["summary"]["stopping_distance_m"] > 0
    assert {c["id"] for c in doc["checks"]} == {"r13h_type0_mfdd",
                                                 "r13h_type0_stopping_distance",
                                                 "r13h_pedal_force"}
    header = (tmp_path / "stop.csv").read_text().splitlines()[0]
    assert header.startswith("time_s,speed_mps,distance_m")
    code = main(["stop", "--example", "thesis_human_80kmh"])
    out, _ = capsys.readouterr()
    assert code == 0 and "from 80 km/h" in out and "human driver" in out
    code = main(["stop", "--v0", "80"])
    _, err = capsys.readouterr()
    assert code == 2 and "needs one drive" in err
