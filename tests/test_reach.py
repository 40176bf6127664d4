"""How far a propeller model reaches (issue 31, item 2): every answer outside its data says so, and the band widens.

Known answers: a reach study of made-up errors growing at a known rate gives the rate back; the widening is the
shipped slope times the distance, the distance the log of the ratio to the data's end; inside the data nothing
changes. A measured propeller's band is its table's own scatter (before, it drew the paper's constants, which a
table does not use, and came out zero wide).
"""
import math

import numpy as np
import pytest

from validation.__main__ import main
from validation.design import propellers, uncertainty
from validation.readers import propeller_data
from validation.readers.propeller_data import DATABASE, INCH, read_calibration
from validation.readers.vehicles import VEHICLES, load_vehicle
from validation.render import notes, supply_voltage_notes

SWEEPS = VEHICLES.parent / "sweeps"


def test_the_reach_slopes_give_back_a_known_growth():
    rng = np.random.default_rng(3)
    split = np.repeat(np.arange(8), 50)
    d = rng.uniform(0.0, 1.5, split.size)
    exact = 0.12 + 0.2 * d
    noisy = exact + 0.02 * rng.standard_normal(split.size)
    study = {"diameter": (split, d, exact, noisy)}
    slopes = propellers.reach_slopes(study)["diameter"]
    assert slopes["thrust"][0] == pytest.approx(0.2, rel=1e-12) and slopes["thrust"][1] < 1e-12
    value, error = slopes["power"]
    assert 0 < error < 0.01 and abs(value - 0.2) <= 3 * error


def test_the_reach_study_measures_each_point_from_the_edge_of_the_fitted_ones():
    """Every predicted point lies beyond the fitted ones (distance > 0); along the Reynolds axis, where every point of
    3605 counts and they lie dense, each split's nearest one lies within 0.01 e-folds of the edge, from either end
    (an edge taken from the wrong end of each propeller's points put it 0.03 to 0.06 away when fitted on the high end)."""
    study = propellers.reach_study()
    for axis, (split, distance, _, _) in study.items():
        assert np.all(distance > 0), axis
    split, distance, _, _ = study["reynolds"]
    nearest = [distance[split == k].min() for k in np.unique(split)]
    assert len(nearest) == 2 * len(propellers.REACH_SHARES) and max(nearest) < 0.01


def test_the_shipped_reach_is_pinned_down_where_the_band_uses_it():
    """The two slopes that widen the most (C_P along the diameter and the Reynolds number) are each more than
    three standard errors above zero; the shipped file has a slope and its error for every axis."""
    reach = read_calibration()[DATABASE]["reach"]
    assert set(reach) == set(propeller_data.REACH_AXES)
    for axis in ("diameter", "reynolds"):
        assert reach[axis]["power_slope"] > 3 * reach[axis]["power_slope_error"] > 0, axis


def _big(tmp_path, diameter="26 in"):
    path = tmp_path / "big.toml"
    path.write_text((VEHICLES / "matrice100.toml").read_text().replace('diameter = "13 in"', f'diameter = "{diameter}"'))
    return load_vehicle(path)


def test_a_propeller_beyond_the_database_widens_its_band_by_the_slope_times_the_distance(tmp_path, monkeypatch):
    vehicle = _big(tmp_path)
    shipped = read_calibration()[DATABASE]
    summary, _, _, spread = uncertainty.band(vehicle, 3000, seed=0)
    beyond = math.log(26 / 21)  # e-folds past the database's largest propeller (21 in)
    assert spread.distance["diameter"] == pytest.approx(beyond, rel=1e-12)
    low = propeller_data.data_reach(DATABASE)["pitch_ratio"][0]  # ln 0.27: a pitch ratio of 4.5 / 26 = 0.17 is below
    assert spread.distance["pitch_ratio"] == pytest.approx(low - math.log(4.5 / 26), rel=1e-12)
    assert spread.distance["reynolds"] == 0.0
    reach = shipped["reach"]
    for k, (name, sigma) in enumerate((("thrust", spread.thrust), ("power", spread.power))):
        grown = math.hypot(*(max(reach[a][f"{name}_slope"], 0.0) * x for a, x in spread.distance.items()))
        assert sigma == pytest.approx(spread.inside[k] + grown * math.sqrt(math.pi / 2), rel=1e-12)
        assert spread.inside[k] == pytest.approx(shipped[f"held_out_{name}_error"] * math.sqrt(math.pi / 2))
    assert spread.power > spread.inside[1] * 1.2  # 0.21 e-folds in the diameter at C_P's +25 % per e-fold
    line = spread.line()
    assert line.startswith("the propeller model works outside its data (diameter 0.21, pitch ratio 0.45 e-folds "
                           "beyond the database model's data; nearest in the data: ")
    monkeypatch.setattr(uncertainty, "REACH_RESOLUTION", math.inf)  # the same vehicle, not widened
    inside = uncertainty.band(vehicle, 3000, seed=0)[0]
    for q in ("hover_power", "hover_endurance"):
        assert summary[q]["p95"] / summary[q]["p5"] > inside[q]["p95"] / inside[q]["p5"], q


def test_a_measured_propeller_draws_its_tables_scatter_and_widens_beyond_its_speeds():
    vehicle = load_vehicle("measured/table2_mas10x5")
    summary, _, drawn, spread = uncertainty.band(vehicle, 2000, seed=0)
    assert drawn == {} and spread.basis.startswith("the RMS of its table's points about a quadratic")
    s = summary["hover_power"]
    assert s["p5"] < s["nominal"] < s["p95"]  # a band, not the zero-wide one the paper's constants gave
    values = vehicle.all_parameters()
    top = values[f"propeller.table[{int(values['propeller.table_points'])}].speed"]
    full = summary["full_throttle_motor_speed"]["nominal"]
    assert full > top and spread.distance["reynolds"] == pytest.approx(math.log(full / top), rel=1e-9)
    assert f"beyond the table's {values['propeller.table[1].speed']:.0f} to {top:.0f} rpm" in spread.line()
    tested = load_vehicle("measured/table2_tested")
    _, _, _, spread = uncertainty.band(tested, 500, seed=0)
    points = tested.propulsion_test["fit"]["table"]
    rpm, ct = np.asarray(points["rpm"]), np.asarray(points["C_T"])
    line = np.polyval(np.polyfit(rpm, ct, 1), rpm)
    assert not spread.widened  # its full-throttle speed ends the table: inside
    assert spread.thrust == pytest.approx(math.sqrt(np.sum(np.log(ct / line) ** 2) / (len(rpm) - 2)), rel=1e-9)


def test_a_reynolds_number_outside_the_data_is_said_in_the_answer(tmp_path):
    d, h = 20 * INCH, 6 * INCH  # inside the database's diameters and pitch ratios
    assert propeller_data.reynolds_outside(DATABASE, d, h, [3000.0, 4000.0]) is None
    line = propeller_data.reynolds_outside(DATABASE, d, h, [3000.0, 7000.0])
    high = math.exp(propeller_data.data_reach(DATABASE)["reynolds"][1])
    assert line == (f"the propeller turns at n D^2 3 to 7 times 4000 rpm on a 10 in propeller, outside the "
                    f"{math.exp(propeller_data.data_reach(DATABASE)['reynolds'][0]):.3g} to {high:.3g} of the database "
                    f"propeller model's data: its C_T and C_P are extrapolated in the Reynolds number")
    vehicle = _big(tmp_path, "20 in")
    said = notes(vehicle, {"hover_motor_speed": 3000.0, "full_throttle_motor_speed": 7000.0}, 0.0, None)
    assert line in said
    assert not any("Reynolds" in n for n in notes(vehicle, {"hover_motor_speed": 3000.0,
                                                            "full_throttle_motor_speed": 4000.0}, 0.0, None))


def test_a_supply_voltage_beyond_the_tables_is_said():
    vehicle = load_vehicle("measured/table2_tested")
    low, high = vehicle.propulsion_test["voltages"]  # the table's supply: 11.4 to 12.0 V
    inside = {"hover_esc_voltage": 11.846, "full_throttle_esc_voltage": 11.345}  # `problems` on it, through the FMU
    assert supply_voltage_notes(vehicle, inside) == []
    said = supply_voltage_notes(vehicle, {**inside, "full_throttle_esc_voltage": 21.5})
    assert said == [f"for full throttle the ESC's supply is 21.5 V, outside the {low:.3g} to {high:.3g} V the test "
                    f"table was measured at: the motor's constants fitted there work beyond it"]
    assert supply_voltage_notes(load_vehicle("table2"), {"hover_esc_voltage": 21.5}) == []  # no test table


def _sweep(folder, test):
    for name in ("motors", "escs", "batteries"):
        (folder / f"{name}.csv").write_bytes((SWEEPS / f"{name}.csv").read_bytes())
    (folder / "props.csv").write_text("name,mass,diameter,pitch,blade_count,test\n"
                                      "APC 10x4.5 MR,0.020,0.2540,0.1143,2,\n"
                                      f"APC 10x4.5 tested,0.020,0.2540,0.1143,2,{test}\n")
    path = folder / "s.toml"
    path.write_text('name = "tested"\nbase = "table2"\nframe_mass = 0.45\nrotor_count = [4]\n[catalogues]\n'
                    'propeller = "props.csv"\nmotor = "motors.csv"\nesc = "escs.csv"\nbattery = "batteries.csv"\n')
    return path


def test_a_sweep_catalogue_row_flies_its_test_table(tmp_path, native_fmu, capsys):
    from validation.design.sweep import propeller_model_line
    from validation.readers.catalogues import SweepFileError, load_sweep

    table = VEHICLES / "measured" / "table2_test_table.csv"
    sweep = load_sweep(_sweep(tmp_path, table))
    catalogue = sweep.catalogues["propeller"]
    assert catalogue.models == ("paper", "test: table2_test_table.csv")
    own = load_vehicle("measured/table2_tested").propulsion_test["propeller"]  # the same table, diameter and air
    for name, value in own.items():
        assert catalogue.parameters[name][1] == value, name
    assert catalogue.parameters["propeller.table_points"][0] == 0
    assert "APC 10x4.5 tested: thrust-stand test (table2_test_table.csv)" in propeller_model_line(sweep)
    assert main(["sweep", str(tmp_path / "s.toml"), "--verify", "10", "--fmu", str(native_fmu)]) == 0
    assert "largest relative deviation 0;" in capsys.readouterr().out
    (tmp_path / "bad.csv").write_text("throttle (%),thrust (g)\n50,100\n")
    with pytest.raises(SweepFileError, match=r"props.csv: row 3 \(APC 10x4.5 tested\): test: .*bad.csv"):
        load_sweep(_sweep(tmp_path, "bad.csv"))
