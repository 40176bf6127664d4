"""Answers that warn (issue 25, items 2-4): a problem the vehicle cannot do is said, not computed at a saturated
throttle; specs outside what a multicopter has are warned about, naming the likely unit, and datasheet spellings are
read; flight logs in another unit are refused naming the column.

The trial's cases: the paper's bench-test vehicle (Table X's test 1, 1.47 kg) loaded to 6 kg, a propeller given as
``diameter = 10`` (metres), ``kv = "920 KV"``, ``max_discharge_rate = "25C"``, ``capacity = "5000 mah"``, a log in
mA.
"""
import json
import tomllib

import numpy as np
import pytest

from multicopter import problems
from validation.__main__ import main
from validation.log_inputs import fmu_inputs
from validation.readers.flightlog import read_log
from validation.readers.log_record import LogError
from validation.readers.mission_file import mission_from_dict
from validation.readers.vehicles import VEHICLES, VehicleFileError, load_vehicle, vehicle_from_dict
from validation.units import in_unit


def _file(tmp_path, name, changes, source="test1"):
    """A shipped vehicle file with ``changes`` {section or None: {key: value}}, written to tmp_path."""
    data = tomllib.loads((VEHICLES / f"{source}.toml").read_text())
    for section, values in changes.items():
        (data if section is None else data[section]).update(values)
    lines = []
    for key, value in data.items():
        if not isinstance(value, dict):
            lines.append(f"{key} = {json.dumps(value)}")
    for section, table in data.items():
        if isinstance(table, dict):
            lines.append(f"[{section}]")
            lines += [f"{key} = {json.dumps(value)}" for key, value in table.items()]
    path = tmp_path / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def heavy(tmp_path_factory):
    return _file(tmp_path_factory.mktemp("heavy"), "heavy", {None: {"weight": "6 kg"}})


def test_a_vehicle_that_cannot_hover_is_told_so_with_no_hover_figures(heavy, native_fmu, capsys):
    assert main(["problems", str(heavy), "--fmu", str(native_fmu), "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)
    # the thrust fraction and the load short are the answer's own full_throttle_thrust_to_weight and max_load
    lift, short = answer["full_throttle_thrust_to_weight"], -answer["max_load"]
    assert 0 < lift < 1 and short > 0  # 6 kg on a 1.47 kg bench vehicle: full throttle lifts less than the weight
    assert answer["not_possible"]["hover"] == (f"the trim needs more than full throttle: at a duty cycle of 1 the "
                                               f"rotors lift {lift:.3g} of the weight (Problem 2): no hover figures")
    assert answer["hover_endurance"] is None and answer["hover_motor_speed"] is None
    assert answer["hover_throttle_saturated"] is True and answer["hover_motor_overcurrent"] is False
    # the figures that stay are the problem layer's, as on any vehicle
    weight = load_vehicle(heavy).weight
    full = problems.full_throttle(problems.Model(load_vehicle(heavy).all_parameters()), weight)
    assert answer["full_throttle_motor_speed"] == pytest.approx(float(full["full_throttle_motor_speed"]), rel=1e-9)
    assert main(["problems", str(heavy), "--fmu", str(native_fmu)]) == 0  # an answer: status 0
    text = capsys.readouterr().out
    assert f"hover: not possible, {answer['not_possible']['hover']}" in text
    assert (f"maximum load: not possible, at a duty cycle of 0.8 the rotors lift {short:.4g} kg less than the "
            "weight") in text
    rows = {line.split()[0]: line.split()[1] for line in text.splitlines() if line.startswith("  hover_")}
    assert rows["hover_endurance"] == "n/a" and rows["hover_motor_speed"] == "n/a"
    assert "hover         motor" not in text and "at hover the motor draws" not in text  # no hover ratings


@pytest.mark.parametrize("vehicle, model", [
    ("table2", "[1] eq. (6) from the geometry"),
    ("measured/table2_mas10x5", "measured (mas_10x5_static.txt)"),
    ("matrice100", "database-calibrated (one set of constants for 224 UIUC propellers; whole families left out, 13 % "
                   "in C_T and 15 % in C_P, 3000-6000 rpm)"),
    ("matrice100_calibrated", "database-calibrated (one set of constants for 224 UIUC propellers; whole families left "
                              "out, 13 % in C_T and 15 % in C_P, 3000-6000 rpm), C_P as the file gives it "
                              "(propeller.power_coefficient)"),
])
def test_every_answer_names_the_propeller_model_it_flew(vehicle, model, native_fmu, capsys):
    assert main(["problems", vehicle, "--fmu", str(native_fmu)]) == 0
    assert f"  propeller model: {model}" in capsys.readouterr().out
    assert main(["problems", vehicle, "--fmu", str(native_fmu), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["propeller_model"] == model


def test_the_problems_layer_leaves_a_saturated_hover_out_for_every_back_end():
    """Vectorised: of two weights the one the vehicle cannot lift has nan figures and no overcurrent flag."""
    values = load_vehicle("test1").all_parameters()
    out = problems.hover(problems.Model(values), np.array([14.7, 58.8]))
    assert list(out["hover_throttle_saturated"]) == [False, True]
    assert np.isfinite(out["hover_endurance"][0]) and np.isnan(out["hover_endurance"][1])
    assert np.isnan(out["hover_motor_speed"][1]) and not out["hover_motor_overcurrent"][1]
    assert problems.not_possible({**problems.all_problems(problems.Model(values), 14.7, False)}) == {}


def test_a_hover_faster_than_full_throttle_is_said_with_why():
    result = {"hover_motor_speed": 9157.4, "full_throttle_motor_speed": 8423.3}
    said = problems.contradictions(result)
    assert said and "the hover speed 9157.4 rpm is above the full-throttle speed 8423.3 rpm" in said[0]
    assert problems.contradictions({"hover_motor_speed": 5000.0, "full_throttle_motor_speed": 8423.3}) == []


def test_the_mission_verdict_says_the_same(heavy, native_fmu):
    from validation.planning.mission import run_mission

    r = run_mission(mission_from_dict({"name": "lift", "vehicle": str(heavy),
                                       "segment": [{"action": "hover", "duration": 10}]}), native_fmu)
    assert not r.feasible and r.verdict.startswith("infeasible: the trim needs more than full throttle")


@pytest.mark.parametrize("text, unit, expected", [
    ("920 KV", "rpm/V", 920.0), ("920KV", "rpm/V", 920.0), ("920 kv", "rpm/V", 920.0),
    ("25C", "1/h", 25.0), ("25 C", "1/h", 25.0), ("5000 mah", "mAh", 5000.0), ("5 Ah", "mAh", 5000.0),
    ("5 ah", "mAh", 5000.0), ("20 mOhm", "Ohm", 0.02),
    ("20 MOhm", "Ohm", 2e7),  # a prefix's case is never folded: MOhm is megaohm (and then implausible)
])
def test_datasheet_spellings_are_read_as_meant(text, unit, expected):
    assert in_unit(text, unit, "x") == pytest.approx(expected, rel=1e-12)


def test_a_refused_unit_gets_the_spellings_accepted_and_is_not_called_missing(tmp_path):
    path = _file(tmp_path, "mega", {"battery": {"capacity": "5000 MAH"}})
    with pytest.raises(VehicleFileError) as refused:
        load_vehicle(path)
    message = str(refused.value)
    assert "[battery] capacity = '5000 MAH': 'MAH' is no unit pint knows; accepted: 'mAh', 'mah'" in message
    assert "missing manufacturer spec" not in message
    with pytest.raises(ValueError, match=r"'C' is not a unit of V; accepted: 'V'"):
        in_unit("25C", "V", "[battery] voltage")  # a C-rating only where the unit is a rate


def test_an_implausible_spec_is_warned_about_naming_the_likely_unit(tmp_path, native_fmu, capsys):
    path = _file(tmp_path, "ten", {"propeller": {"diameter": 10}})
    vehicle = load_vehicle(path)
    assert vehicle.warnings == ('propeller.diameter = 10 m is outside what a multicopter has (0.02 to 2 m): did '
                                'you mean "10 in" or "10 cm"?',)
    assert main(["problems", str(path), "--fmu", str(native_fmu), "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["warnings"] == list(vehicle.warnings)
    assert f"warning: {vehicle.warnings[0]}" in captured.err
    assert load_vehicle("test1").warnings == ()  # the paper's vehicles are plausible
    unrated = vehicle_from_dict({**tomllib.loads((VEHICLES / "test1.toml").read_text()),
                                 "battery": {**tomllib.loads((VEHICLES / "test1.toml").read_text())["battery"],
                                             "max_discharge_rate": 0.0}})
    assert unrated.warnings == ()  # 0 = not rated: a datasheet without a C-rating


def test_a_spec_no_multicopter_can_have_is_refused_naming_the_likely_unit(tmp_path):
    # the FMU's own range, [0.01, 10] m, refuses it when the file is read, before any FMU is looked at
    with pytest.raises(VehicleFileError, match=r'propeller.diameter = 20 m is out of range: allowed \[0.01, 10\] m: '
                                               r'did you mean "20 in" or "20 cm" or "20 mm"\?'):
        load_vehicle(_file(tmp_path, "twenty", {"propeller": {"diameter": 20}}))


def _log(tmp_path, name, volts, amps):
    rows = ["time,battery_voltage,battery_current,altitude,tilt"] + [f"{k},{volts},{amps},10.0,0" for k in range(61)]
    (tmp_path / f"{name}.csv").write_text("\n".join(rows) + "\n")
    return read_log(tmp_path / f"{name}.csv")


def test_a_log_in_another_unit_is_refused_naming_the_column(tmp_path):
    vehicle = load_vehicle("matrice100")  # 6 cells, motors rated 4 x 20 A
    weight = 36.0
    assert fmu_inputs(_log(tmp_path, "good", 22.8, 20.0), weight, vehicle.parameters)["trim"].all()
    with pytest.raises(LogError, match=r"battery_current reaches 2e\+04 A, 250 times what the vehicle's pack and "
                                       r"motors are rated for \(80 A\): the column is in A \(in mA\?"):
        fmu_inputs(_log(tmp_path, "milliamps", 22.8, 20000.0), weight, vehicle.parameters)
    with pytest.raises(LogError, match=r"battery_voltage is 2.28e\+04 V \(median\), outside the 15 to 27 V of the "
                                       r"vehicle's 6-cell pack: the column is in V \(in mV\?"):
        fmu_inputs(_log(tmp_path, "millivolts", 22800.0, 20.0), weight, vehicle.parameters)
    with pytest.raises(LogError, match=r"a cell's voltage, not the pack's\?"):
        fmu_inputs(_log(tmp_path, "cell", 3.8, 20.0), weight, vehicle.parameters)


def test_the_propeller_model_a_vehicle_file_names(tmp_path):
    """No model: the database model (its constants set, none of them a default taken); model = "paper": [1] eq. (6);
    a family by name; the paper's constants imply the paper's model; a clash or an unknown model is refused."""
    from validation.readers.propeller_data import DATABASE, family_parameters

    specs = {"propeller": {k: v for k, v in tomllib.loads((VEHICLES / "test1.toml").read_text())["propeller"].items()
                           if k in ("diameter", "pitch", "blade_count")}}

    def vehicle(name, **propeller):
        data = tomllib.loads((VEHICLES / "test1.toml").read_text())
        data["propeller"] = {**specs["propeller"], **propeller}
        return vehicle_from_dict(data, tmp_path / f"{name}.toml")

    default = vehicle("default")
    assert default.propeller_model_name == DATABASE and "propeller.oswald_factor" not in default.defaults
    assert default.parameters["propeller.oswald_factor"] == family_parameters(DATABASE)["propeller.oswald_factor"]
    assert vehicle("paper", model="paper").propeller_model == "[1] eq. (6) from the geometry"
    assert vehicle("family", model="apcsf").propeller_model == "calibrated family apcsf"
    assert vehicle("constants", oswald_factor=0.8).propeller_model_name == "paper"
    with pytest.raises(VehicleFileError, match=r"\[propeller\] model = 'database' and propeller.oswald_factor: the "
                                               r"model has its own constants"):
        vehicle("clash", model="database", oswald_factor=0.8)
    with pytest.raises(VehicleFileError, match=r"\[propeller\] model = 'geometry': allowed \"paper\" \(\[1\] eq. \(6\)\), "
                                               r"\"database\" \(the default"):
        vehicle("unknown", model="geometry")
