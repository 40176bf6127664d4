"""Measured propellers: coefficient overrides in both FMUs, measured data, the calibration and its CLI."""
import json
import math

import numpy as np
import pytest

from multicopter import constants, powertrain, problems
from validation.paper import fmu_problems
from validation.readers import propeller_data
from validation.design import calibration as calibration_report, propellers
from validation.__main__ import main
from validation.fmu import PropulsionFmu
from validation.readers.vehicles import VEHICLES, load_vehicle

MEASURED = VEHICLES / "measured" / "table2_mas10x5.toml"


def test_given_coefficients_replace_eq_6_exactly(fmu):
    ct, cp = 0.11, 0.045
    with PropulsionFmu({"esc.loaded_supply": False, "weight": 14.7, "trim": False, "throttle": 0.7,
                        "propeller.thrust_coefficient": ct, "propeller.power_coefficient": cp}, fmu) as p:
        out = p.get()
    n = out["motor_speed"] / 60  # [rev/s]
    rho, d = powertrain.Propulsion().density, 0.254
    assert out["thrust"] == pytest.approx(ct * rho * n ** 2 * d ** 4, rel=1e-12)  # T = C_T rho n^2 D^4
    assert out["torque"] == pytest.approx(cp / (2 * math.pi) * rho * n ** 2 * d ** 5, rel=1e-12)  # M = C_P/2pi ..


def test_zero_coefficients_are_the_papers_model(fmu):
    with PropulsionFmu({"esc.loaded_supply": False}, fmu) as a, \
            PropulsionFmu({"esc.loaded_supply": False, "propeller.thrust_coefficient": 0.0,
                           "propeller.power_coefficient": 0.0}, fmu) as b:
        assert a.get() == b.get()


def at(data, rpm):
    """(C_T, C_P, extrapolated) of measured data at one speed, as the FMU's table evaluates it."""
    ct, cp, out = propeller_data.coefficients_at(propeller_data.table_parameters(data), [rpm])
    return float(ct[0]), float(cp[0]), bool(out[0])


def test_static_data_is_read_and_interpolated(tmp_path):
    data = propeller_data.read_static(MEASURED.parent / "mas_10x5_static.txt")  # UIUC format
    assert data.rpm[0] == 2389 and at(data, 2389) == pytest.approx((0.0789, 0.0464, False), rel=1e-14)
    mid = (data.rpm[0] + data.rpm[1]) / 2
    assert at(data, mid)[0] == pytest.approx((data.ct[0] + data.ct[1]) / 2, rel=1e-12)
    assert at(data, 100.0) == (data.ct[0], data.cp[0], True) and at(data, 1e5)[2]  # held at the ends, flagged
    assert np.allclose(propeller_data.coefficients_at(propeller_data.table_parameters(data), data.rpm)[0], data.ct, rtol=1e-14)
    (tmp_path / "p.csv").write_text("rpm,ct,cp\n3000,0.1,0.05\n5000,0.12,0.055\n")
    assert at(propeller_data.read_static(tmp_path / "p.csv"), 4000)[:2] == pytest.approx((0.11, 0.0525), rel=1e-12)
    (tmp_path / "bad.txt").write_text("RPM CT CP\n3000 0.1\n")
    with pytest.raises(propeller_data.PropellerDataError, match=r"bad.txt: line 2: '3000 0.1': three numbers"):
        propeller_data.read_static(tmp_path / "bad.txt")


def test_the_fmu_settles_at_the_measured_coefficients_of_its_own_speed(fmu):
    vehicle = load_vehicle(MEASURED)
    data = propeller_data.read_static(MEASURED.parent / "mas_10x5_static.txt")
    hover = fmu_problems.hover(vehicle, fmu)
    ct, cp, outside = at(data, hover["hover_motor_speed"])
    n, rho, d = hover["hover_motor_speed"] / 60, powertrain.Propulsion().density, 0.254
    assert ct * rho * n ** 2 * d ** 4 == pytest.approx(vehicle.weight / 4, rel=1e-12)  # the hover thrust, [1] eq. (24)
    assert not outside and hover["hover_propeller_extrapolated"] is False
    full = fmu_problems.full_throttle(vehicle, fmu)
    assert full["full_throttle_propeller_extrapolated"] == (full["full_throttle_motor_speed"] > data.rpm[-1])
    # at full throttle the torque is the table's C_P at the settled speed: M = C_P / (2 pi) rho n^2 D^5
    with PropulsionFmu(vehicle.start_values(problems.THRUST, trim=False, throttle=1.0), fmu) as p:
        out = p.get()
    n = out["motor_speed"] / 60
    _, cp, _ = at(data, out["motor_speed"])
    assert out["torque"] == pytest.approx(cp / (2 * math.pi) * rho * n ** 2 * d ** 5, rel=1e-12)


def test_a_calibrated_family_is_the_fmus_model(fmu):
    vehicle = load_vehicle("table2").with_propeller_family("apcsf")
    with PropulsionFmu(vehicle.start_values(problems.HOVER, trim=True), fmu) as p:
        out = p.get()
    ct, _ = propeller_data.predict(propeller_data.family_constants("apcsf"), 0.254, 0.1143, 2, out["motor_speed"])
    n, rho = out["motor_speed"] / 60, powertrain.Propulsion().density
    assert out["thrust"] == pytest.approx(ct * rho * n ** 2 * 0.254 ** 4, rel=1e-12)


def test_bad_data_file_in_a_vehicle_is_named(tmp_path):
    (tmp_path / "v.toml").write_text('weight = 14.7\n[propeller]\ndata = "nothere.txt"\n')
    with pytest.raises(Exception, match=r"\[propeller\] data: .*nothere.txt"):
        load_vehicle(tmp_path / "v.toml")


@pytest.fixture(scope="module")
def calibration():
    return propellers.calibrate()


@pytest.fixture(scope="module")
def database():
    return propellers.database_report()


@pytest.mark.kernels
def test_a_fresh_clone_reproduces_the_shipped_calibration(calibration, database):
    found, prediction, constant = propellers.calibration_check(calibration + [database])
    assert found == [] and prediction <= 1 and constant <= 1
    shipped = propeller_data.read_calibration()
    assert {r.family for r in calibration} | {propeller_data.DATABASE} == set(shipped)
    assert all(r.propellers >= propellers.MIN_PROPELLERS for r in calibration)


def test_the_database_model_beats_the_generic_one_on_families_it_never_saw(database):
    """Issue 25: one set of constants for every propeller, each family predicted by a fit without it. Its figures are
    the shipped calibration's (what `propeller` and every answer report), and they more than halve the generic
    model's errors; the issue's goal of 10 % each is not met (13.1 % and 15.4 %, docs/validation.md)."""
    ct, _, cp, _ = database.figures("calibrated", propellers.BAND)
    generic_ct, _, generic_cp, _ = database.figures("generic", propellers.BAND)
    assert ct < generic_ct / 2 and cp < generic_cp / 2
    shipped = propeller_data.read_calibration()[propeller_data.DATABASE]
    assert shipped["propellers"] == database.propellers == sum(len(v) for v in propeller_data.load_database()[0].values())
    assert (shipped["held_out_thrust_error"], shipped["held_out_power_error"]) == pytest.approx((ct, cp), rel=1e-6)


def _planted(tmp_path, family, constant, sigmas):
    """The shipped calibration with one constant moved by ``sigmas`` of its standard error."""
    text = propeller_data.CALIBRATION.read_text()
    shipped = propeller_data.read_calibration()[family]
    old = f"[{family}]\n"
    head, tail = text.split(old)
    line = f"{constant} = {shipped[constant]!r}\n"
    moved = shipped[constant] + sigmas * shipped["standard_error"][constant]
    path = tmp_path / "calibration.toml"
    path.write_text(head + old + tail.replace(line, f"{constant} = {moved!r}\n", 1))
    return path


@pytest.mark.kernels
def test_the_reproduction_check_fails_on_a_constant_moved_by_its_error(calibration, database, tmp_path):
    found, _, constant = propellers.calibration_check(calibration + [database],
                                                      _planted(tmp_path, "apcsf", "area_correction", 1.5))
    assert constant == pytest.approx(1.5, rel=1e-6)
    assert any(p.startswith("apcsf.area_correction: fresh") for p in found)
    # a third of its error: the constant passes, but C_T, C_P at the data move far more than a refit may (by hand:
    # 0.3 x 0.012 on lambda = 0.72 moves C_T by ~5e-3 in log, against a refit tolerance of ~5e-7)
    found, prediction, _ = propellers.calibration_check(calibration + [database],
                                                        _planted(tmp_path, "apcsf", "area_correction", 0.3))
    assert prediction > 1e3 and found == [p for p in found if p.startswith("apcsf: log C_T, C_P at the data")]
    assert len(found) == 1


@pytest.mark.kernels
def test_every_constant_reported_is_determined_by_its_data(calibration):
    for r in calibration:
        for k, v in r.constants.items():
            error = r.fit.errors[k]
            assert error != error or error < abs(v), (r.family, k)  # nan: held at its bound
        # C_T, C_P of eq. (6) do not change along a curve of the downwash factor and the others: one is held
        assert "downwash_factor" in r.fit.fixed or r.constants["downwash_factor"] == propeller_data.FITTED["downwash_factor"][1]
    da4022 = next(r for r in calibration if r.family == "da4022")  # one pitch ratio (0.75) in all six propellers
    assert {"downwash_factor", "oswald_factor"} <= set(da4022.fit.fixed)


@pytest.mark.kernels
def test_calibrated_beats_generic_on_propellers_left_out(calibration):
    generic, calibrated = (propellers.pooled(calibration, level, propellers.BAND) for level in ("generic", "calibrated"))
    assert calibrated[0] < generic[0] / 3 and calibrated[2] < generic[2] / 3  # mean |C_T|, |C_P| errors
    better = sum(r.figures("calibrated", propellers.BAND)[0] < r.figures("generic", propellers.BAND)[0] for r in calibration)
    assert better >= len(calibration) - 2


def test_the_report_prints_its_own_numbers(calibration, database, tmp_path, capsys, monkeypatch):
    # the command on this module's fits (the same functions; a third calibration would add half a minute)
    monkeypatch.setattr(propellers, "calibrate", lambda: calibration)
    monkeypatch.setattr(propellers, "database_report", lambda: database)
    assert main(["calibrate", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    for level, label in (("generic", "generic model"), ("calibrated", "(calibrated)")):
        mean_ct, _, mean_cp, _ = propellers.pooled(calibration, level, propellers.BAND)
        line = next(x for x in text.splitlines() if label in x)
        assert f"mean |C_T error| {100 * mean_ct:.1f} %, |C_P error| {100 * mean_cp:.1f} %" in line
    rows = {r[0]: r for r in calibration_report.report_rows(calibration, propellers.BAND)}
    assert f"{100 * calibration[0].figures('calibrated', propellers.BAND)[0]:.1f}" == rows[calibration[0].family][8]
    assert (tmp_path / "calibration.md").read_text().count("| apcsf |") == 3  # two error tables, the constants
    from validation.dev import docs, readme

    stale = readme.stale({"calibration": docs.calibration_block(calibration)})
    assert stale is None, stale
    assert (tmp_path / "plots" / "calibration.png").read_bytes()[:4] == b"\x89PNG"


def test_cli_propeller_without_a_family_is_the_database_model_with_its_band(capsys):
    """Issue 25's first check: `propeller --diameter D --pitch H --rpm N --json` with no family."""
    assert main(["propeller", "--diameter", "13", "--pitch", "4.5", "--rpm", "3000", "--json"]) == 0
    row = json.loads(capsys.readouterr().out)[0]
    shipped = propeller_data.read_calibration()[propeller_data.DATABASE]
    expected = propeller_data.predict(propeller_data.family_constants(propeller_data.DATABASE), 13 * propeller_data.INCH, 4.5 * propeller_data.INCH, 2, np.array([3000.0]))
    assert row["propeller.thrust_coefficient"] == pytest.approx(float(expected[0][0]), rel=1e-14)
    low, high = row["band"]["propeller.power_coefficient"]
    assert (low, high) == pytest.approx((row["propeller.power_coefficient"] * (1 - shipped["held_out_power_error"]),
                                         row["propeller.power_coefficient"] * (1 + shipped["held_out_power_error"])))


def test_cli_propeller(tmp_path, capsys):
    assert main(["propeller", "--family", "apcsf", "--diameter", "10", "--pitch", "4.7", "--rpm", "3000", "6000",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    expected = propeller_data.predict(propeller_data.family_constants("apcsf"), 10 * propeller_data.INCH, 4.7 * propeller_data.INCH, 2, np.array([3000.0, 6000.0]))
    assert [r["rpm"] for r in out] == [3000.0, 6000.0]
    assert [r["propeller.thrust_coefficient"] for r in out] == pytest.approx(list(expected[0]), rel=1e-14)
    assert out[1]["propeller.thrust_coefficient"] > out[0]["propeller.thrust_coefficient"]  # Reynolds: C_T rises
    assert main(["propeller", "--data", str(MEASURED.parent / "mas_10x5_static.txt"), "--rpm", "2389", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)[0]["propeller.power_coefficient"] == 0.0464
    assert main(["propeller", "--family", "apcxx", "--diameter", "10", "--pitch", "4.7", "--rpm", "3000"]) == 2
    err = capsys.readouterr().err
    assert "propeller family 'apcxx' is not calibrated: known families are" in err and "apcsf (APC Slow Flyer)" in err
    assert main(["propeller", "--family", "apcsf", "--diameter", "10", "--pitch", "4.7", "--rpm", "4000", "--plot",
                 "--out", str(tmp_path)]) == 0
    assert list((tmp_path / "plots").glob("propeller_apcsf_*.png"))


def test_problems_with_a_propeller_family(fmu, capsys):
    assert main(["problems", "table2", "--propeller-family", "apcsf", "--json", "--fmu", str(fmu)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["hover_propeller_extrapolated"] is False
    assert main(["problems", "table2", "--json", "--fmu", str(fmu)]) == 0
    generic = json.loads(capsys.readouterr().out)
    assert out["hover_endurance"] != generic["hover_endurance"]
    assert "hover_propeller_extrapolated" not in generic


def test_a_host_given_the_vehicles_parameters_reproduces_problems(fmu, tmp_path, capsys):
    """`parameters VEHICLE --problem hover --json` (and --ssv) hands the measured vehicle, and what Problem 1 flies, to
    a plain fmpy run: no harness in between, the hover current of Problem 1 to 1e-9."""
    from fmpy import simulate_fmu
    from fmpy.ssp.ssd import read_ssv

    assert main(["parameters", str(MEASURED), "--problem", "hover", "--json", "--ssv", str(tmp_path / "v.ssv")]) == 0
    captured = capsys.readouterr()
    assert "note: Problem hover's settings and inputs: esc.loaded_supply = false, trim = true" in captured.err
    values = json.loads(captured.out)
    assert values["propeller.table_points"] == 16 and values["propeller.table[16].speed"] == 6617.0
    expected = fmu_problems.hover(load_vehicle(MEASURED), fmu)["hover_battery_current"]
    ssv = {p.name: (float(p.value) if p.type == "Real" else int(p.value) if p.type == "Integer" else
                    p.value == "true") for p in read_ssv(str(tmp_path / "v.ssv")).parameters}  # validated on reading
    assert ssv == values
    for start in (values, ssv):
        result = simulate_fmu(str(fmu), start_values=start, stop_time=1.0, output_interval=1.0,
                              output=["battery_current"])
        assert result["battery_current"][0] == pytest.approx(expected, rel=1e-9)
    # the measured propeller's current, not eq. (6)'s: Table II's hover battery current is 15.2 A
    assert abs(expected - 15.2) > 1.0


@pytest.mark.parametrize("problem", problems.FLOWN)
def test_parameters_of_a_problem_fly_what_problems_reports(fmu, problem, capsys):
    from fmpy import simulate_fmu

    assert main(["parameters", "table2", "--problem", problem, "--fmu", str(fmu)]) == 0
    values = json.loads(capsys.readouterr().out)
    out = simulate_fmu(str(fmu), start_values=values, stop_time=1.0, output_interval=1.0)[0]
    vehicle = load_vehicle("table2")
    answer = fmu_problems.all_problems(vehicle, fmu)
    got, want = {"hover": (out["battery_current"], answer["hover_battery_current"]),
                 "full_throttle": (out["battery_current"], answer["full_throttle_battery_current"]),
                 "max_load": ((out["total_thrust"] - vehicle.weight) / constants.G, answer["max_load"]),  # [1] eq. (35)
                 "max_speed": (out["forward_speed"], answer["max_speed"]),
                 "max_range": (out["ground_speed"] * 60 * out["remaining_endurance"], answer["max_distance"]),
                 }[problem]  # Z = V T, [1] eq. (41)
    assert got == pytest.approx(want, rel=1e-9)


def test_parameters_without_a_problem_say_which_settings_they_carry(capsys):
    assert main(["parameters", "table2"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["esc.loaded_supply"] is True
    assert "the FMU's own settings (esc.loaded_supply = true, vehicle.controller_current = 1)" in captured.err
    assert "--problem hover|full_throttle|max_load|max_speed|max_range" in captured.err
