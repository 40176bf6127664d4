"""Flight logs replayed through the FMU, the CMU Matrice 100 campaign, and the vehicle fitted to it (issue 15).

Known answers: a hand-built hover log whose current is the model's own hover current, integrals of logs whose
trapezoid is exact, Glauert's inflow against an independent root finder. Then the shipped campaign: the FMU's
replay equals the vectorised model's, both FMUs give the same replay, the shipped calibrated vehicle is what a
fresh fit writes, and bad logs end in one line naming the file, row and column.
"""
import json
import math
import tomllib

import numpy as np
import pytest
from scipy.optimize import brentq

from multicopter import airframe, battery, flight, powertrain, propeller
from validation import logfit, replay
from validation.readers import campaign
from validation.__main__ import main
from validation.readers.flightlog import read_log
from validation.readers.log_record import LogError
from validation.readers.vehicles import VEHICLES, load_vehicle, vehicle_from_dict

SHIPPED = campaign.SHIPPED
GOAL_MEAN, GOAL_WORST = logfit.GOAL_MEAN, logfit.GOAL_WORST  # issue 15's, stated once in logfit


@pytest.fixture(scope="module")
def recordings():
    return campaign.read_campaign(SHIPPED)


@pytest.fixture(scope="module")
def fresh_fit(recordings):
    """The specifications-only vehicle fitted to the shipped recordings: (vehicle, fit)."""
    return logfit.fit_vehicle(load_vehicle("matrice100"), recordings)


def write_plain(path, time, current, voltage, **columns):
    header = ["time", "battery_voltage", "battery_current", *columns]
    rows = zip(time, voltage, current, *columns.values())
    path.write_text(",".join(header) + "\n" + "".join(",".join(repr(float(x)) for x in row) + "\n" for row in rows))
    return path


def hover_log(tmp_path, vehicle, duration=60.0, step=0.2):
    """A hover at the model's own hover current and loaded voltage: the replay must predict exactly it."""
    point = powertrain.trim_point(flight.propulsion(vehicle.all_parameters()), vehicle.weight)  # [1] Problem 1's hover
    current, voltage = float(point.battery_current), float(point.esc_voltage)
    time = np.arange(0.0, duration + step / 2, step)
    n = len(time)
    return write_plain(tmp_path / "hover.csv", time, np.full(n, current), np.full(n, voltage),
                       vertical_speed=np.zeros(n), tilt=np.zeros(n), airborne=np.ones(n)), current, voltage


def test_a_constant_current_hover_is_replayed_to_its_known_answer(tmp_path, native_fmu):
    vehicle = load_vehicle("table2")
    path, current, voltage = hover_log(tmp_path, vehicle)
    report = replay.replay(read_log(path), vehicle, 0.0, native_fmu).report()
    assert report["measured_energy_Wh"] == pytest.approx(voltage * current * 60.0 / 3600, rel=1e-12)
    assert report["predicted_energy_Wh"] == pytest.approx(report["measured_energy_Wh"], rel=1e-9)
    assert report["predicted_charge_mAh"] == pytest.approx(current * 60.0 / 3.6, rel=1e-9)
    assert report["power_rms_error_W"] == pytest.approx(0.0, abs=1e-6)


def test_the_measured_integrals_are_the_trapezoid_rule(tmp_path, native_fmu):
    # a current rising linearly from 0 to 30 A over 100 s at 12 V (table2's 3-cell pack): the trapezoid is exact,
    # 1500 C and 18000 J
    time = np.linspace(0.0, 100.0, 51)
    path = write_plain(tmp_path / "ramp.csv", time, 0.3 * time, np.full(51, 12.0), altitude=np.zeros(51),
                       tilt=np.zeros(51))
    report = replay.replay(read_log(path), load_vehicle("table2"), 0.0, native_fmu).report()
    assert report["measured_charge_mAh"] == pytest.approx(1500.0 / 3.6, rel=1e-12)
    assert report["measured_energy_Wh"] == pytest.approx(18000.0 / 3600, rel=1e-12)


def test_motors_off_draw_the_controller_current_only(tmp_path, native_fmu):
    vehicle = load_vehicle("table2")
    n = 11
    path = write_plain(tmp_path / "ground.csv", np.arange(n, dtype=float), np.zeros(n), np.full(n, 12.0),
                       vertical_speed=np.zeros(n), tilt=np.zeros(n), airborne=np.zeros(n))
    replayed = replay.replay(read_log(path), vehicle, 0.0, native_fmu)
    assert np.all(replayed.predicted_current == vehicle.all_parameters()["vehicle.controller_current"])


def test_a_log_the_vehicle_cannot_fly_is_left_out_once_however_often_flown(recordings, native_fmu, monkeypatch):
    """A campaign flown by two vehicles (the specifications', the calibrated) names a log it leaves out once."""
    class Campaign(list):  # a campaign's recordings and its left_out
        pass

    def replay_or_refuse(log, vehicle, payload, fmu, unzipdir):
        if log is first.log:
            raise LogError("the pack's cells do not match the vehicle's")
        return "replayed"

    first, second = recordings[0], recordings[1]
    campaign_ = Campaign([first, second])
    campaign_.left_out = []
    monkeypatch.setattr(replay, "replay", replay_or_refuse)
    for vehicle in ("matrice100", "matrice100_calibrated"):
        assert replay.fly_campaign(campaign_, load_vehicle(vehicle), native_fmu) == [(second, "replayed")]
    assert campaign_.left_out == [(first.flight, "the pack's cells do not match the vehicle's")]


def test_pitch_from_airspeed_inverts_eq_37():
    speed = np.array([0.0, 2.0, 7.670686, 12.0])
    pitch = airframe.pitch_for_speed(speed, 14.7, 1.1831695, 0.1, 3, 1.5)
    assert pitch[0] == 0.0
    assert pitch[2] == pytest.approx(0.5, rel=1e-6)  # test_components' V(0.5) of eq. (37)
    assert airframe.forward_speed(14.7, pitch[1:], 1.1831695, 0.1, 3, 1.5) == pytest.approx(speed[1:], rel=1e-12)


def test_glauert_inflow_matches_an_independent_root():
    thrust, density, diameter = 9.0, 1.18, 0.3302
    v_h = math.sqrt(thrust / (2 * density * math.pi * diameter ** 2 / 4))
    assert propeller.forward_flight_power(thrust, 0.0, 0.0, density, diameter) == 0.0
    for speed, pitch in ((4.0, 0.03), (12.0, 0.09), (25.0, 0.3)):
        vx, vz = speed * math.cos(pitch), speed * math.sin(pitch)
        v_i = brentq(lambda v: v * math.sqrt(vx ** 2 + (vz + v) ** 2) - v_h ** 2, 0.0, v_h)
        expected = thrust * (vz + v_i - v_h)  # Leishman (2006) sec. 2.14
        assert propeller.forward_flight_power(thrust, speed, pitch, density, diameter) == pytest.approx(expected,
                                                                                                        rel=1e-12)
    # translational lift: at 12 m/s and 5 degrees an ideal rotor needs less than in the hover
    assert propeller.forward_flight_power(thrust, 12.0, 0.087, density, diameter) < 0


def test_the_state_of_charge_at_a_voltage_inverts_the_curve():
    curve = (4.173, 4.085, 0.0769, 3.462, 0.7692)
    drawn = np.array([0.0, 0.05, 0.3, 0.7, 0.9])
    voltage = battery.cell_voltage(drawn, *curve)
    assert battery.fraction_drawn_at(voltage[1:], *curve) == pytest.approx(drawn[1:], abs=1e-12)
    assert battery.fraction_drawn_at(4.3, *curve) == 0.0  # above a full cell: full


def test_the_fmu_replays_what_the_vectorised_model_predicts(recordings, native_fmu):
    some = [r for r in recordings if r.flight in ("8", "77", "155", "221")]
    for key, tolerance in (("matrice100", 1e-9), ("matrice100_calibrated", 1e-3)):
        vehicle = load_vehicle(key)
        vectorised = logfit.model_replay(some, vehicle)
        for (r, power, current), (_, fmu) in zip(vectorised, replay.fly_campaign(some, vehicle, native_fmu)):
            energy = np.trapezoid(power, r.log.time)
            assert fmu.energies()[1] == pytest.approx(energy, rel=tolerance), (key, r.flight)
            if tolerance == 1e-9:  # a constant voltage: the current too, row by row
                assert np.allclose(fmu.predicted_current, current, rtol=1e-9, atol=0), (key, r.flight)


def test_both_fmus_replay_a_flight_alike(recordings, python_fmu, native_fmu):
    flight = [r for r in recordings if r.flight == "155"]  # 500 g at 12 m/s, on the curve, with the forward inflow
    vehicle = load_vehicle("matrice100_calibrated").with_parameters(**{"vehicle.forward_inflow": True,
                                                                       "vehicle.inflow_factor": 1.0})
    (_, a), = replay.fly_campaign(flight, vehicle, python_fmu)
    (_, b), = replay.fly_campaign(flight, vehicle, native_fmu)
    assert np.allclose(a.predicted_power, b.predicted_power, rtol=1e-12, atol=0)
    assert np.allclose(a.predicted_current, b.predicted_current, rtol=1e-12, atol=0)


def test_the_calibrated_vehicle_meets_the_goal_on_the_shipped_recordings(recordings, native_fmu):
    rows = replay.flight_rows(replay.fly_campaign(recordings, load_vehicle("matrice100_calibrated"), native_fmu))
    summary = replay.error_summary(rows)["flying"]
    assert summary["recordings"] == 125  # 121 route flights and 4 hovers; the 9 ground recordings not counted
    assert summary["mean_abs_energy_error"] <= GOAL_MEAN
    assert abs(summary["worst_energy_error"]) <= GOAL_WORST
    assert summary["mean_abs_charge_error"] <= GOAL_MEAN  # the fitted discharge curve
    # the specs-only vehicle: with [1] eq. (6) the hover power 20 % high of issue 15's first try; with the database
    # model, its default, within issue 25's 10 % mean |energy error| (low by 7.9 %: docs/flights.md)
    def specs(model):
        data = tomllib.loads((VEHICLES / "matrice100.toml").read_text())
        data["propeller"]["model"] = model
        return replay.error_summary(replay.flight_rows(replay.fly_campaign(
            recordings, vehicle_from_dict(data, VEHICLES / "matrice100.toml"), native_fmu)))["flying"]

    assert 0.10 < specs("paper")["mean_energy_error"] < 0.25
    database = specs("database")
    assert database["mean_abs_energy_error"] <= 0.10 and database["mean_energy_error"] < 0
    assert load_vehicle("matrice100").propeller_model_name == "database"  # the default: the file names no model


@pytest.mark.kernels
def test_a_fresh_fit_reproduces_the_shipped_calibrated_vehicle(fresh_fit, recordings):
    fitted, fit = fresh_fit
    shipped = load_vehicle("matrice100_calibrated")
    problems, energy, constant = logfit.fit_check(fitted, fit, shipped, recordings)
    assert problems == [] and energy <= 1 and constant <= 1
    assert set(shipped.standard_errors) == set(shipped.fitted)
    for name, error in shipped.standard_errors.items():  # every fitted parameter determined by the logs
        assert 0 < error < abs(shipped.parameters[name]) / 10, name


@pytest.mark.kernels
def test_the_fit_check_fails_on_a_parameter_moved_by_its_error(fresh_fit, recordings):
    fitted, fit = fresh_fit
    shipped = load_vehicle("matrice100_calibrated")
    name = "propeller.power_coefficient"
    moved = shipped.with_parameters(**{name: shipped.parameters[name] + 1.5 * shipped.standard_errors[name]})
    problems, energy, constant = logfit.fit_check(fitted, fit, moved, recordings)
    assert constant == pytest.approx(1.5, rel=1e-3) and problems[0].startswith(f"{name}: fresh")
    # C_P 1e-3 higher, the calibrated vehicle's own standard error far exceeded: every flight's energy moves
    moved = shipped.with_parameters(**{name: shipped.parameters[name] * 1.001})
    problems, energy, _ = logfit.fit_check(fitted, fit, moved, recordings)
    assert energy > 1 and sum(p.startswith("flight ") for p in problems) == 125


@pytest.mark.kernels
def test_held_out_by_payload_the_calibrated_vehicle_meets_the_goal(recordings, fresh_fit):
    # each payload's recordings predicted by a fit to the other's (the 4 hovers are 0 g); make validate runs the
    # by-date split too
    cv = logfit.cross_validation(load_vehicle("matrice100"), recordings, ("by payload",),
                                 start=fresh_fit[1]["values"])["by payload"]
    assert len(cv["errors"]) == 125 and cv["folds"] == 2
    assert cv["mean_abs"] <= GOAL_MEAN and abs(cv["worst"]) <= GOAL_WORST, cv


def test_flights_json_has_the_fields_of_the_issue(capsys, native_fmu, tmp_path):
    assert main(["flights", str(SHIPPED), "--vehicle", "matrice100_calibrated", "--json", "--fmu", str(native_fmu),
                 "--out", str(tmp_path / "f.csv")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["flights"]) == 134
    assert {"flight", "route", "payload_g", "duration_s", "measured_energy_Wh", "predicted_energy_Wh",
            "measured_charge_mAh", "predicted_charge_mAh", "power_rms_error_W"} <= set(out["flights"][0])
    assert out["summary"]["flying"]["recordings"] == 125
    assert (tmp_path / "f.csv").read_text().count("\n") == 135


BAD_LOGS = [
    ("time,battery_voltage,battery_current,tilt\n0,22,1,0\n1,22,1,0\n", "missing column vertical_speed or altitude"),
    ("time,battery_voltage,battery_current,tilt,altitude\n0,22,1,0,5\n1,22,1,0,5\n0.5,22,1,0,5\n",
     "row 3, column time: 0.5 s after 1.0 s at row 2"),
    ("time,battery_voltage,battery_current,tilt,altitude\n0,22,1,0,5\n1,nan,1,0,5\n",
     "row 2 (line 3), column battery_voltage: 'nan' is not a finite number"),
    ("time,battery_voltage,battery_current,tilt,altitude\n0,22,1,0,5\n1,,1,0,5\n",
     "row 2 (line 3), column battery_voltage: '' is not a finite number"),
    ("", "empty file"),
    ("time,battery_voltage,battery_current,tilt,altitude\n", "no data rows"),
    ("time,battery_voltage,battery_current,tilt,altitude\n0,22,1,0,5\n", "one data row after the header"),
    ("time,battery_voltage,battery_current,tilt,altitude\n0,22,1,0\n1,22,1,0,5\n",
     "row 1 (line 2): 4 fields, the header has 5"),
    ("time,battery_voltage,battery_current,tilt,vertical_speed,airborne\n0,22,1,0,0,1\n1,22,1,0,0,2\n",
     "row 2, column airborne: 2.0: 0 or 1 is required"),
]


@pytest.mark.parametrize("text, says", BAD_LOGS)
def test_a_bad_log_is_one_line_naming_the_file_row_and_column(tmp_path, capsys, text, says):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    assert main(["flight-log", str(path), "--vehicle", "table2"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {path}: ") and says in err and "\n" not in err, err


def test_a_bad_gzip_log_and_a_campaign_without_parameters(tmp_path, capsys, native_fmu):
    (tmp_path / "bad.csv.gz").write_bytes(b"not gzip")
    assert main(["flight-log", str(tmp_path / "bad.csv.gz"), "--vehicle", "table2"]) == 2
    assert "not a gzip file" in capsys.readouterr().err
    # a directory of logs without parameters.csv is a campaign; with no log that reads, it says each one's reason
    assert main(["flights", str(tmp_path), "--vehicle", "table2", "--fmu", str(native_fmu)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0] == f"error: {tmp_path}: no log could be replayed (1 left out)", err
    assert err[1].startswith(f"  bad: {tmp_path / 'bad.csv.gz'}: not a gzip file") and len(err) == 2, err
    (tmp_path / "bad.csv.gz").unlink()
    assert main(["flights", str(tmp_path), "--vehicle", "table2", "--fmu", str(native_fmu)]) == 2
    assert "no parameters.csv and no logs" in capsys.readouterr().err
    with pytest.raises(LogError, match="no such file"):
        read_log(tmp_path / "none.csv")


def test_a_dataset_recording_replays_from_its_csv(tmp_path, recordings, capsys, native_fmu):
    # the dataset's own form, as `flight-log` reads it, written back from the shipped columns
    from validation.readers.cmu_dataset import DATASET_COLUMNS

    with np.load(SHIPPED / "flights.npz") as stored:
        columns = {c: stored[f"8/{c}"].astype(np.float64) for c in DATASET_COLUMNS}
    path = tmp_path / "8.csv"
    path.write_text(",".join(DATASET_COLUMNS) + "\n" + "".join(
        ",".join(repr(float(columns[c][k])) for c in DATASET_COLUMNS) + "\n" for k in range(len(columns["time"]))))
    assert main(["flight-log", str(path), "--vehicle", "matrice100_calibrated", "--json", "--fmu",
                 str(native_fmu), "--plot", str(tmp_path / "p.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    (_, shipped), = replay.fly_campaign([r for r in recordings if r.flight == "8"],
                                          load_vehicle("matrice100_calibrated"), native_fmu)
    assert out["predicted_energy_Wh"] == pytest.approx(shipped.energies()[1] / 3600, rel=1e-12)
    # the trapezoid of battery_voltage x battery_current read from the dataset's own 8.csv.gz
    assert out["measured_energy_Wh"] == pytest.approx(21.927314377487757, rel=1e-12)
    assert (tmp_path / "p.png").stat().st_size > 10000


def test_the_documents_show_the_matrice100_results_as_rendered(native_fmu, recordings, fresh_fit):
    # the README's energy errors and mission budgets, docs/flights.md's fitted parameters and extensions table;
    # the cross-validation block (18 fits) is rendered by make docs and printed by make validate
    from validation.dev import docs, readme

    stale = readme.stale(docs.m100_blocks(native_fmu, cross_validate=False, recordings=recordings, fitted=fresh_fit))
    assert stale is None, stale


def test_the_delivery_is_feasible_on_the_calibrated_vehicle_only(native_fmu):
    from validation.planning.mission import run_mission
    from validation.readers.mission_file import MISSIONS, MissionFileError, load_mission

    result = run_mission(load_mission(MISSIONS / "m100_delivery.toml"), native_fmu)
    assert result.feasible
    with pytest.raises(MissionFileError, match="cannot lift weight = 40.964 N"):  # 3.68 kg + 0.5 kg at 9.8 m/s2
        run_mission(load_mission(MISSIONS / "m100_delivery.toml", "matrice100"), native_fmu)


def test_a_campaign_with_altitude_sequences_counts_every_cruise_route(tmp_path):
    # the published parameters table writes a route that changes altitude as a sequence (R7: 25-50-100-25)
    (tmp_path / "flights.npz").symlink_to(SHIPPED / "flights.npz")
    lines = (SHIPPED / "parameters.csv").read_text().splitlines()
    header, rows = lines[0], [r.split(",") for r in lines[1:]]
    picked = [r for r in rows if r[6] == "R1"][:3] + [r for r in rows if r[6] == "A1"][:1]
    picked[1][3], picked[1][6] = "25-50-100-25", "R7"
    picked[2][6] = "R2"
    (tmp_path / "parameters.csv").write_text(header + "\n" + "\n".join(",".join(r) for r in picked) + "\n")
    recordings = campaign.read_campaign(tmp_path)
    assert [r.cruise_altitude for r in recordings][:2] == [float(picked[0][3]), "25-50-100-25"]
    rows = [{"flight": r.flight, "route": r.route, "payload_g": r.payload_g, "speed_m_s": r.speed,
             "altitude_m": r.cruise_altitude, "energy_error": 0.01 * k, "predicted_charge_mAh": 1.0,
             "measured_charge_mAh": 1.0, "power_rms_error_W": 1.0} for k, r in enumerate(recordings)]
    summary = replay.error_summary(rows)
    assert summary["flying"]["recordings"] == 3 and summary["not_counted"] == ["A1"]
    from validation.render import energy_summary_text

    text = energy_summary_text(summary)
    assert "flying (R1-R7, H)   3 recordings" in text and "not counted: route A1 (on the ground" in text
    (tmp_path / "parameters.csv").write_text(header + "\n" + ",".join(picked[0][:3] + ["high"] + picked[0][4:]) + "\n")
    with pytest.raises(LogError, match=r"row 1: altitude 'high' must be a number \[m\] or a sequence"):
        campaign.read_campaign(tmp_path)


def _plain_campaign(folder, recordings, airspeed=True):
    """The recordings as a user's campaign: parameters.csv with flight and payload only, and each log in the plain
    form, its columns what the dataset's give the replay (tilt in degrees, as the plain form has it)."""
    (folder / "flights").mkdir(parents=True)
    (folder / "parameters.csv").write_text("flight,payload\n" + "".join(f"{r.flight},{r.payload_g!r}\n"
                                                                        for r in recordings))
    for r in recordings:
        log = r.log
        columns = {"vertical_speed": log.vertical_speed, "altitude": log.altitude, "tilt": np.degrees(log.tilt),
                   "ground_speed": log.ground_speed, **({"airspeed": log.airspeed} if airspeed else {})}
        write_plain(folder / "flights" / f"{r.flight}.csv", log.time, log.battery_current, log.battery_voltage,
                    **columns)
    return folder


def test_a_vehicle_is_fitted_from_plain_logs_to_the_campaign_fit(tmp_path, recordings, fresh_fit):
    """Issue 25, item 6: the campaign's flying recordings written as plain logs with a parameters file of payloads
    give the campaign fit's constants, each within its stated standard error."""
    flying = [r for r in recordings if r.route in campaign.FLYING_ROUTES]
    plain = campaign.read_campaign(_plain_campaign(tmp_path / "mine", flying))
    assert [r.route for r in plain] == [""] * len(flying) and all(campaign.flies(r.route) for r in plain)
    _, fit = logfit.fit_vehicle(load_vehicle("matrice100"), plain)
    _, campaign_fit = fresh_fit
    assert list(fit["left"]) == ["propeller.thrust_coefficient"]  # no ESC telemetry in the dataset
    assert set(fit["values"]) == set(campaign_fit["values"])
    for name, value in campaign_fit["values"].items():
        assert abs(fit["values"][name] - value) <= campaign_fit["standard_errors"][name], name


def test_plain_logs_without_an_airspeed_leave_the_frontal_area_saying_why(tmp_path, recordings, capsys):
    hovers = [r for r in recordings if r.route == "H"][:4]
    folder = _plain_campaign(tmp_path / "hovers", hovers, airspeed=False)
    fitted, fit = logfit.fit_vehicle(load_vehicle("matrice100"), campaign.read_campaign(folder))
    assert list(fit["left"]) == ["vehicle.frontal_area", "propeller.thrust_coefficient"]
    assert fit["left"]["vehicle.frontal_area"].startswith("no airspeed column in 4 of the 4 logs")
    assert fit["left"]["propeller.thrust_coefficient"].startswith("no rotor speed in the logs (ESC telemetry)")
    assert "vehicle.frontal_area" not in fit["values"] and "propeller.power_coefficient" in fit["values"]
    assert fitted.all_parameters()["vehicle.frontal_area"] == load_vehicle("matrice100").all_parameters()[
        "vehicle.frontal_area"]
    assert main(["fit-vehicle", "matrice100", "--logs", str(folder), "--out", str(tmp_path / "mine.toml")]) == 0
    assert "vehicle.frontal_area             left at the specifications: no airspeed column" in capsys.readouterr().out
