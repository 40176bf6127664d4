"""A propulsion test table as a vehicle's data (issue 31): a thrust stand's export or a manufacturer's table, fitted.

Known answers: tables written from the model at known constants (a propeller whose C_T and C_P are linear in the
speed, the table2 vehicle's motor and ESC), whose fit must give the constants back: exactly from exact points, and
within three standard errors from points with seeded noise. Bad tables end in one line naming the file, the row and
the column.
"""
import json

import numpy as np
import pytest

from multicopter import flight, powertrain
from multicopter.constants import RPM
from validation.__main__ import main
from validation.readers.propulsion_fit import table_density
from validation.readers.propulsion_test import read_test
from validation.readers.vehicles import VEHICLES, VehicleFileError, load_vehicle

# The propeller the tables are written from: C_T and C_P linear in the speed between these points (the FMU's
# measured table), so that the fit's lines can give them back exactly.
TRUE_TABLE = "RPM CT CP\n3000 0.1050 0.0440\n9000 0.1150 0.0470\n"
# The table2 vehicle as a file of its own, without its paper propeller model: the tables replace it.
BASE = (VEHICLES / "table2.toml").read_text().replace('model = "paper"  # [1] eq. (6) with the constants below, as '
                                                     'the paper flies it', "")
KGF = 9.80665  # [N]: pint's kilogram-force, as the reader converts it


def _truth(folder):
    """The vehicle the tables are written from: table2 with the linear propeller table."""
    (folder / "true.txt").write_text(TRUE_TABLE)
    path = folder / "truth.toml"
    path.write_text(BASE.replace("[propeller]", '[propeller]\ndata = "true.txt"'))
    return load_vehicle(path)


def _points(vehicle, throttle):
    """The model's operating points at these throttles, per rotor (the thrust stand holds one)."""
    return powertrain.throttle_point(flight.propulsion(vehicle.all_parameters()), np.asarray(throttle), vehicle.weight)


def write_plain(path, vehicle, throttle=np.linspace(0.35, 1.0, 15), torque=True, noise=0.0, seed=0, extra=None):
    """A manufacturer's table of the model's points: throttle [%], voltage, current, thrust [g], speed [rpm] and,
    where asked, torque; ``noise``: a relative Gaussian error on each measured column (from ``seed``)."""
    pt = _points(vehicle, throttle)
    rng = np.random.default_rng(seed)

    def measured(x):
        return np.asarray(x) * (1 + noise * rng.standard_normal(len(throttle)))
    columns = {"throttle (%)": 100 * np.asarray(throttle), "voltage (V)": measured(pt.esc_voltage),
               "current (A)": measured(pt.esc_current), "thrust (g)": measured(pt.thrust) / KGF * 1000,
               "speed (rpm)": measured(pt.motor_speed) / RPM}
    if torque:
        columns["torque (N·m)"] = measured(pt.torque)
    columns.update(extra or {})
    path.write_text(",".join(columns) + "\n" + "".join(",".join(repr(float(c[k])) for c in columns.values()) + "\n"
                                                       for k in range(len(throttle))))
    return path


def write_stand(path, vehicle, throttle=np.linspace(0.35, 1.0, 8)):
    """A thrust stand's export of the model's points: steps of the ESC pulse with the motor stopped before and after,
    in its columns and units (kgf, N·m, the pulse in us) and some it has besides."""
    pulses = np.concatenate([[1000.0, 1000.0], 1000 + 1000 * np.asarray(throttle), [1000.0]])
    running = np.concatenate([[False, False], np.ones(len(throttle), bool), [False]])
    pt = _points(vehicle, np.clip((pulses - 1000) / 1000, 1e-9, 1))
    header = ["Time (s)", "ESC signal (µs)", "Servo 1 (µs)", "AccX (g)", "Torque (N·m)", "Thrust (kgf)",
              "Voltage (V)", "Current (A)", "Motor Electrical Speed (RPM)", "Motor Optical Speed (RPM)", "App message"]
    lines = [",".join(header) + ","]
    for k, pulse in enumerate(pulses):
        on = running[k]
        values = [0.1 * k, pulse, "", 0.01, pt.torque[k] if on else 0.0, pt.thrust[k] / KGF if on else 0.0,
                  pt.esc_voltage[k], pt.esc_current[k] if on else 0.05, 0, pt.motor_speed[k] / RPM if on else 0, ""]
        lines.append(",".join(v if isinstance(v, str) else repr(float(v)) for v in values) + ",")
    path.write_text("\n".join(lines) + "\n")
    return path


def _vehicle_with(folder, table, name="tested.toml", base=BASE):
    path = folder / name
    path.write_text(base + f'\n[propulsion]\ntest = "{table.name}"\n')
    return load_vehicle(path)


def _true_constants(truth):
    p = truth.all_parameters()
    return {"motor.kv": p["motor.kv"], "motor.resistance": p["motor.resistance"],
            "motor.no_load_current": p["motor.no_load_current"],
            "propeller.table[1].thrust_coefficient": 0.1050, "propeller.table[1].power_coefficient": 0.0440,
            "propeller.table[2].thrust_coefficient": 0.1150, "propeller.table[2].power_coefficient": 0.0470}


def _at_the_tables_speeds(truth, fit):
    """The true coefficients at the fitted table's two speeds (on the true line)."""
    ends = {}
    for k, rpm in enumerate(fit["speeds"], start=1):
        ct, cp = (float(np.interp(rpm, [3000.0, 9000.0], c)) for c in ((0.1050, 0.1150), (0.0440, 0.0470)))
        ends[f"propeller.table[{k}].thrust_coefficient"], ends[f"propeller.table[{k}].power_coefficient"] = ct, cp
    return {**_true_constants(truth), **ends}


@pytest.mark.parametrize("form", ["plain", "stand"])
def test_a_table_written_from_the_model_gives_its_constants_back(tmp_path, form):
    truth = _truth(tmp_path)
    table = (write_plain if form == "plain" else write_stand)(tmp_path / f"{form}.csv", truth)
    vehicle = _vehicle_with(tmp_path, table)
    fit = vehicle.propulsion_test["fit"]
    assert vehicle.propulsion_test["form"] == ("plain table" if form == "plain" else "thrust-stand export")
    assert fit["left"] == {} and fit["power_from"] == "torque" and vehicle.warnings == ()
    for name, value in _at_the_tables_speeds(truth, fit).items():
        assert fit["constants"][name][0] == pytest.approx(value, rel=1e-9), name
        assert vehicle.all_parameters()[name] == pytest.approx(value, rel=1e-9), name
    # the vehicle flies what its table says: the same hover as the vehicle it was written from
    hover = [powertrain.trim_point(flight.propulsion(v.all_parameters()), v.weight) for v in (truth, vehicle)]
    assert hover[1].battery_current == pytest.approx(hover[0].battery_current, rel=1e-9)
    assert hover[1].motor_speed == pytest.approx(hover[0].motor_speed, rel=1e-9)


def test_a_noisy_table_gives_each_constant_within_three_standard_errors(tmp_path):
    """Points with 0.5 % Gaussian noise (a fixed seed): each constant within 3 of its standard errors of the truth
    (a Gaussian error lies within 3 standard deviations 99.7 % of the time), and each error above 0."""
    truth = _truth(tmp_path)
    vehicle = _vehicle_with(tmp_path, write_plain(tmp_path / "noisy.csv", truth, throttle=np.linspace(0.35, 1, 40),
                                                  noise=0.005, seed=3))
    fit = vehicle.propulsion_test["fit"]
    for name, value in _at_the_tables_speeds(truth, fit).items():
        fitted, error, _, _ = fit["constants"][name]
        assert 0 < error and abs(fitted - value) <= 3 * error, (name, fitted, value, error)
    assert set(fit["residuals"]) == {"thrust [N]", "motor voltage [V]", "torque [N.m]"}
    assert all(r > 0 for r in fit["residuals"].values())


def test_without_a_torque_column_c_p_comes_from_the_current_and_i0_stays_the_datasheets(tmp_path):
    truth = _truth(tmp_path)
    vehicle = _vehicle_with(tmp_path, write_plain(tmp_path / "no_torque.csv", truth, torque=False))
    fit = vehicle.propulsion_test["fit"]
    assert fit["power_from"] == "current" and "motor.no_load_current" in fit["left"]
    assert fit["left"]["motor.no_load_current"].startswith("the table has no torque column")
    for name, value in _at_the_tables_speeds(truth, fit).items():
        if name != "motor.no_load_current":
            assert fit["constants"][name][0] == pytest.approx(value, rel=1e-9), name


def test_the_air_comes_from_the_tables_temperature_and_pressure_where_it_has_them(tmp_path):
    truth = _truth(tmp_path)
    n = 15
    table = write_plain(tmp_path / "air.csv", truth, extra={"temperature (°C)": np.full(n, 25.0),
                                                            "pressure (hPa)": np.full(n, 1000.0)})
    test = read_test(table)
    density, where = table_density(test, 10.0, 15.0)
    assert where == "the table's pressure (100000 Pa) and temperature (25.0 degC)"
    assert density == pytest.approx(1.293 * 100000 / 101325 * 273 / 298, rel=1e-12)  # [1] eq. (3) at p and T
    assert "temperature and pressure columns" in table_density(read_test(write_plain(tmp_path / "b.csv", truth)),
                                                              10.0, 25.0)[1]


BAD = [
    ("throttle (%),voltage (V),current (A),speed (rpm)\n30,12,2,3000\n", "missing column thrust"),
    ("throttle (%),thrust (V),speed (rpm)\n30,2,3000\n", "column thrust (V): 'V' is not a unit of thrust"),
    ("throttle (%),thrust (N),speed (rpm)\n30,120,3000\n50,400,5000\n70,800,7000\n",
     "column thrust (N) gives C_T ="),
    ("throttle (%),thrust (g),speed (rpm),torque (N·m)\n30,120,3000,0.01\n50,400,5000,0.03\n70,800,4000,0.06\n",
     "row 3, column speed (rpm): 4000 rpm at throttle 70 %, below the 5000 rpm of row 2"),
    ("throttle (%),thrust (g),speed (rpm),torque (N·m)\n30,120,3000,0.01\n\n70,800,7000,0.06\n",
     "row 2 (line 3) is blank"),
    ("throttle (%),thrust (g),speed (rpm),torque (N·m)\n30,120,3000,0.01\n50,abc,5000,0.03\n",
     "row 2 (line 3), column thrust (g): 'abc' is not a number"),
    ("throttle (%),thrust (g),speed (rpm)\n30,120,3000\n50,400,5000\n70,800,7000\n",
     "no torque column, and no voltage and current"),
]


@pytest.mark.parametrize("text,says", BAD)
def test_a_bad_table_is_one_line_naming_the_file_row_and_column(tmp_path, capsys, text, says):
    (tmp_path / "bad.csv").write_text(text)
    path = tmp_path / "v.toml"
    path.write_text(BASE + '\n[propulsion]\ntest = "bad.csv"\n')
    with pytest.raises(VehicleFileError, match="propulsion"):
        load_vehicle(path)
    assert main(["problems", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {path}: [propulsion] test: {tmp_path / 'bad.csv'}: ") and says in err, err
    assert "\n" not in err


def test_the_propeller_one_way_and_a_motor_unlike_its_datasheet_is_said(tmp_path, capsys):
    truth = _truth(tmp_path)
    table = write_plain(tmp_path / "t.csv", truth)
    with pytest.raises(VehicleFileError, match=r"\[propeller\] model = 'paper' and a measured table"):
        _vehicle_with(tmp_path, table, base=BASE.replace("[propeller]", '[propeller]\nmodel = "paper"'))
    with pytest.raises(VehicleFileError, match=r"\[propulsion\] = .*test = \"FILE.csv\""):
        path = tmp_path / "keys.toml"
        path.write_text(BASE + '\n[propulsion]\ntable = "t.csv"\n')
        load_vehicle(path)
    other = _vehicle_with(tmp_path, table, base=BASE.replace("kv = 890.0", "kv = 800.0"))
    assert other.warnings[-1].startswith("motor.kv: the test table gives 890 +- ") and "the datasheet 800" in \
        other.warnings[-1]


def test_a_tested_vehicle_runs_through_the_commands(tmp_path, native_fmu, capsys):
    """Item 4: problems, mission, uncertainty and parameters take a vehicle with a test table; propulsion-test shows
    the fit and draws it."""
    truth = _truth(tmp_path)
    path = tmp_path / "tested.toml"
    _vehicle_with(tmp_path, write_plain(tmp_path / "t.csv", truth))
    assert main(["problems", str(path), "--fmu", str(native_fmu)]) == 0
    out = capsys.readouterr().out
    assert "propeller model: thrust-stand test (t.csv)" in out
    assert main(["problems", str(tmp_path / "truth.toml"), "--fmu", str(native_fmu)]) == 0
    truth_out = capsys.readouterr().out
    for key in ("hover_endurance", "max_load", "max_distance"):  # the same answers as the vehicle it came from
        line = next(x for x in out.splitlines() if x.strip().startswith(key + " "))
        assert line in truth_out, key
    assert main(["parameters", str(path), "--json"]) == 0
    parameters = json.loads(capsys.readouterr().out)
    values = {p["name"]: p["value"] for p in parameters["parameters"]} if "parameters" in parameters else parameters
    assert values["propeller.table_points"] == 2
    assert main(["uncertainty", str(path), "--samples", "200", "--fmu", str(native_fmu)]) == 0
    capsys.readouterr()
    from validation.readers.mission_file import MISSIONS

    energies = []
    for vehicle in (path, tmp_path / "truth.toml"):  # the delivery on each: the same budget
        assert main(["mission", str(MISSIONS / "delivery.toml"), "--vehicle", str(vehicle), "--fmu", str(native_fmu),
                     "--json"]) == 0
        energies.append(json.loads(capsys.readouterr().out))
    assert energies[0]["feasible"] == energies[1]["feasible"]
    assert energies[0]["reserve_left_mAh"] == pytest.approx(energies[1]["reserve_left_mAh"], rel=1e-9)
    assert main(["propulsion-test", str(path), "--plot", str(tmp_path / "fit.png")]) == 0
    text = capsys.readouterr().out
    assert "plain table, 15 points with the motor running" in text and "motor.kv" in text
    assert (tmp_path / "fit.png").stat().st_size > 10000
    assert main(["propulsion-test", str(path), "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)
    assert answer["constants"]["motor.kv"]["value"] == pytest.approx(890.0, rel=1e-9)
    assert main(["propulsion-test", "table2"]) == 2
    assert "no [propulsion] test" in capsys.readouterr().err


def test_a_propeller_outside_the_database_models_data_is_said_naming_the_nearest(tmp_path):
    """Item 2: the database model's propellers span 2.2 to 21 in; a 24 in one is an extrapolation."""
    from validation.readers.propeller_data import geometry_span, outside_data

    (low, high), _, props = geometry_span("database")
    assert (low, high) == (min(p[1] for p in props), max(p[1] for p in props)) and high < 24
    line = outside_data("database", 24 * 0.0254, 8 * 0.0254)
    assert line.startswith("the propeller lies outside the data of the database propeller model: diameter 24 in "
                           f"(its {low:g} to {high:g} in)") and "nearest in the data: " in line
    assert outside_data("database", 10 * 0.0254, 4.5 * 0.0254) is None
    big = tmp_path / "big.toml"
    big.write_text((VEHICLES / "matrice100.toml").read_text().replace('diameter = "13 in"', 'diameter = "24 in"'))
    assert any(w.startswith("the propeller lies outside the data") for w in load_vehicle(big).warnings)
    assert not any("outside the data" in w for w in load_vehicle("matrice100").warnings)


def test_the_shipped_example_table_is_what_its_writer_writes_and_its_fit_holds_the_truth(tmp_path):
    from validation.dev.example_test_table import OUT, write

    again, shipped = (read_test(p) for p in (write(tmp_path / "again.csv"), OUT))
    for column in ("throttle", "thrust", "speed", "torque", "voltage", "current"):  # the file keeps 6 digits
        assert getattr(again, column) == pytest.approx(getattr(shipped, column), rel=1e-5), column
    vehicle = load_vehicle("measured/table2_tested")
    fit, truth = vehicle.propulsion_test["fit"], load_vehicle("table2").all_parameters()
    for name in ("motor.kv", "motor.resistance", "motor.no_load_current"):
        value, error, _, _ = fit["constants"][name]
        assert abs(value - truth[name]) <= 3 * error, name  # 1 % noise: within 3 standard errors


def test_a_calibrated_file_of_a_tested_vehicle_reads_back(tmp_path):
    """fit-vehicle writes a measured table's FMU parameters by name: "table[1].speed" is no bare TOML key."""
    import tomllib
    from dataclasses import replace
    from pathlib import Path

    from validation import logfit
    from validation.readers.vehicles import vehicle_from_dict

    vehicle = load_vehicle("measured/table2_tested")
    fit = {"rows": 1, "standard_errors": {}, "baseline": {"mean_power": 1.0, "recordings": ["a"]}}
    back = vehicle_from_dict(tomllib.loads(logfit.vehicle_toml(replace(vehicle, fitted={}), Path("x.toml"), fit)))
    for name in ("propeller.table_points", "propeller.table[2].thrust_coefficient", "motor.kv"):
        assert back.parameters[name] == vehicle.parameters[name], name
