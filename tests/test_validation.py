"""The harness against the published tables (validation/data/published.toml), and its command line."""
import json
import math

import pytest

from validation.paper import fmu_problems

from validation.paper import report
from validation.__main__ import main
from conftest import write_vehicle
from validation.readers.vehicles import VehicleFileError, load_vehicle, shipped_vehicles, vehicle_from_dict

PUBLISHED = report.load_published()
N_PROPOSED = len(PUBLISHED["value"])
N_FITTED = sum(bool(e.get("fitted")) for e in PUBLISHED["value"])  # the V_max that fix S
N_REFERENCE = sum(k in e for e in PUBLISHED["value"] for k in report.REFERENCES)  # eCalc, DJI, experiment


@pytest.fixture(scope="module")
def rows(fmu):
    return report.compare(fmu)


def _row_id(entry):
    return f"Table {entry['table']}-{entry['vehicle']}-{entry['quantity']}"


@pytest.mark.parametrize("index", range(len(PUBLISHED["value"])),
                         ids=[_row_id(e) for e in PUBLISHED["value"]])
def test_published_value_within_tolerance(rows, index):
    entry = PUBLISHED["value"][index]
    row = [r for r in rows if r.source == "Proposed"][index]
    assert (row.vehicle, row.quantity, row.published) == (entry["vehicle"], entry["quantity"], entry["proposed"])
    assert abs(row.error) <= row.tolerance, f"{row.cells()}"


def test_the_harness_table_passes(rows):
    assert report.failures(rows) == []
    assert sum(r.source == "Proposed" for r in rows) == N_PROPOSED
    assert sum(r.verdict == "fitted" for r in rows) == N_FITTED == 4  # Tables V and VII: four vehicles' V_max


def test_reference_columns_are_not_pass_fail(rows):
    refs = [r for r in rows if r.source != "Proposed"]
    assert {r.source for r in refs} == {"eCalc", "DJI", "Experiment"}
    assert all(r.verdict == "reference" for r in refs)
    # Table XI: the bench tests measured 12.4 and 12.3 min; the model says less (no I_control there).
    xi = [r for r in refs if r.source == "Experiment"]
    assert [round(r.published, 1) for r in xi] == [12.4, 12.3] and all(r.error < 0 for r in xi)


def test_a_wrong_model_fails_the_table(fmu):
    # The harness must be able to fail: a 10 % larger battery is out of Table II's 2 %.
    published = {**PUBLISHED, "value": [e for e in PUBLISHED["value"] if e["table"] == "II"]}
    published["value"] = [{**e, "parameters": {"battery.capacity": 5500.0}} for e in published["value"]]
    bad = report.failures(report.compare(fmu, published))
    assert [r.quantity for r in bad] == ["hover_endurance"]


@pytest.mark.parametrize("vehicle, max_speed", [("table2", 11.2), ("vehicle1", 10.2), ("vehicle2", 9.4),
                                                ("vehicle3", 13.7)])
def test_fitted_frontal_area_matches_the_vehicle_file(fmu, vehicle, max_speed):
    # Tables V and VII: S in the file is the fit to V_max, rounded to 4 digits.
    v = load_vehicle(vehicle)
    assert "vehicle.frontal_area" in v.fitted
    assert fmu_problems.fit_frontal_area(v, max_speed, fmu) == pytest.approx(v.parameters["vehicle.frontal_area"],
                                                                         rel=1e-3)


def test_problem_4_maxima_are_maxima(fmu):
    v = load_vehicle("table2")
    r = fmu_problems.forward_flight(v, fmu)
    theta_max = fmu_problems.max_load_and_pitch(v, fmu)["max_pitch"]
    assert r["max_speed_pitch"] == pytest.approx(theta_max, abs=1e-4)  # V rises up to theta_max
    assert 0 < r["max_distance_pitch"] < theta_max
    best = math.radians(r["max_distance_pitch"])
    narrower = fmu_problems.forward_flight(v, fmu, max_pitch=best - 0.01)
    assert narrower["max_distance"] < r["max_distance"]


def test_shipped_vehicles_all_load():
    vehicles = shipped_vehicles()
    assert set(vehicles) == {"table2", "vehicle1", "vehicle2", "vehicle3", "inspire1", "test1", "test2", "matrice100",
                             "matrice100_calibrated"}
    assert vehicles["test2"].parameters["propeller.diameter"] == pytest.approx(30 * 0.0254)


@pytest.mark.parametrize("data, message", [
    ({"weight": -1}, "weight = -1"),
    ({"weight": 14.7, "propeler": {"diameter": 0.25}}, r"\[propeler\]: no such table \(did you mean propeller\?\)"),
    ({"weight": 14.7, "motor": {"kv": "890"}}, r"\[motor\] kv = '890': a unit is required"),
    ({"weight": 14.7, "motor": {"kv": "890 m"}}, r"\[motor\] kv = '890 m': 'm' is not a unit of rpm/V"),
    ({"weight": 14.7, "vehicle": {"rotor_count": 6.9}}, r"\[vehicle\] rotor_count = 6.9: a whole number is required"),
])
def test_bad_vehicle_file_names_the_field(data, message):
    with pytest.raises(VehicleFileError, match=message):
        vehicle_from_dict(data, "bad.toml")


@pytest.mark.parametrize("data, message", [
    ({"weight": 14.7, "motor": {"kvv": 890}},
     r"\[motor\] kvv: no such parameter \(did you mean kv\?\); allowed in \[motor\]: kv, max_current, "
     r"no_load_current, no_load_voltage, resistance"),
    ({"weight": 14.7, "esc": {"loaded_supply": 1}}, r"\[esc\] loaded_supply = 1: true or false is required"),
    ({"weight": 14.7, "battery": {"voltage": True}}, r"\[battery\] voltage = True: a number \[V\]"),
    ({"weight": 14.7, "batery": {"voltage": 12}}, r"\[batery\]: no such table \(did you mean battery\?\)"),
])
def test_unknown_or_mistyped_key_is_refused_when_read(data, message):
    with pytest.raises(VehicleFileError, match=message):
        vehicle_from_dict(data, "bad.toml")


def test_cli_names_a_mistyped_key_before_loading_any_fmu(tmp_path, capsys):
    bad = tmp_path / "typo.toml"
    write_vehicle(bad, **{"motor.kvv": 890.0})
    # no FMU is needed to refuse the file: the FMU given does not even exist
    assert main(["problems", str(bad), "--fmu", str(tmp_path / "none.fmu")]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: [motor] kvv: no such parameter" in err and "did you mean kv?" in err


def test_cli_problems_json(fmu, capsys):
    assert main(["problems", "table2", "--json", "--fmu", str(fmu)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["hover_endurance"] == pytest.approx(15.8, rel=0.02)  # Table II
    assert out["max_pitch"] == pytest.approx(57.9, abs=0.5)  # Table IV


def test_cli_validate_writes_reports(fmu, tmp_path, capsys):
    assert main(["validate", "--fmu", str(fmu), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert f"{N_PROPOSED - N_FITTED} passed, 0 failed, {N_FITTED} fitted" in out
    assert (tmp_path / "validation.md").read_text().count("| Proposed |") == N_PROPOSED
    assert len((tmp_path / "validation.csv").read_text().splitlines()) == 1 + N_PROPOSED + N_REFERENCE


def test_cli_reports_a_bad_vehicle_file(fmu, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    write_vehicle(bad, **{"motor.kv": -5.0})
    assert main(["problems", str(bad), "--fmu", str(fmu)]) == 2
    assert "motor.kv = -5.0 rpm/V is out of range: allowed [1, 100000] rpm/V" in capsys.readouterr().err


def test_cli_without_an_fmu_says_how_to_build_it(tmp_path, capsys):
    assert main(["problems", "table2", "--fmu", str(tmp_path / "none.fmu")]) == 2
    assert "make fmu" in capsys.readouterr().err


def test_readme_shows_the_validation_table_of_this_code(rows):
    from validation.dev import docs, readme

    stale = readme.stale({"validation": docs.validation_block(rows)})
    assert stale is None, stale


def test_table2_vehicle_file_holds_the_fmu_defaults():
    # one source of every default: the FMU's start values (interface.py) are the vehicle of Tables II-V
    from multicopter import interface, powertrain

    table2 = load_vehicle("table2")
    starts = {v.name: v.start for v in interface.PARAMETERS + interface.INPUTS}
    assert table2.weight == starts["weight"]
    assert {k: starts[k] for k in table2.parameters} == table2.parameters
    missing = {v.name for v in interface.PARAMETERS} - set(table2.parameters)
    beyond = {v.name for v in interface.PARAMETERS if v.name.startswith(("battery.cell_", "battery.discharge",
                                                                        "vehicle.forward_inflow",
                                                                        "vehicle.inflow_factor"))}
    beyond |= {v.name for v in interface.PARAMETERS if v.name.startswith("propeller.") and (
        v.index is not None or "coefficient" in v.name or "reynolds" in v.name or "data_speed" in v.name
        or v.name == "propeller.table_points")}  # the paper: eq. (6), constant coefficients, no curve
    assert missing <= {"esc.loaded_supply"} | beyond, missing  # loaded_supply: set per problem
    default = powertrain.Propulsion()
    assert default.frontal_area == table2.parameters["vehicle.frontal_area"]  # chain's defaults are the FMU's


def test_the_published_units_are_the_problem_layers():
    # data/published.toml gives each quantity of the paper's tables its unit; the problem layer names the same
    from multicopter.problems import UNITS

    published = report.load_published()["units"]
    assert {k: UNITS[k] for k in published} == published
