"""ArduPilot DataFlash and PX4 ULog logs wherever logs are read (issue 30).

Known answers: the two real logs of tests/data/autopilot-logs (their README: what each holds), a CMU Matrice 100
flight written as a DataFlash log and as a ULog file (tests/autopilot_writers.py) whose replay must equal its CSV
form's, hover logs written from the model at known constants whose fit must give them back, and bad logs that must
each end in one line while `flights` goes on with the rest.
"""
import json
from pathlib import Path

import numpy as np
import pytest

from autopilot_writers import float32, write_dataflash, write_ulog
from scipy.integrate import cumulative_trapezoid

from multicopter import battery, flight, powertrain
from multicopter.atmosphere import air_pressure, altitude_at_pressure, air_density
from multicopter.constants import MAH, RPM
from validation import logfit, replay
from validation.__main__ import main
from validation.readers import campaign
from validation.readers.flightlog import read_log
from validation.readers.log_record import LogError
from validation.readers.vehicles import CHEMISTRIES, load_vehicle
DATA = Path(__file__).resolve().parent / "data" / "autopilot-logs"
ARDUPILOT = DATA / "ardupilot-copter-log171.bin"
PX4 = DATA / "px4-sample_log_small.ulg"
SOLO = DATA / "solo.toml"
# float32 storage: a value written by the autopilot and read back is within this of the float64 it came from
FLOAT32 = 2.0 ** -24


def test_the_pressure_altitude_inverts_eq_4_and_gives_the_density_at_the_pressure():
    h = np.array([0.0, 300.0, 2500.0])
    assert altitude_at_pressure(air_pressure(h, 15.0), 15.0) == pytest.approx(h, abs=1e-9)
    # [1] eq. (3) at that altitude: rho_0 (p / p_0) 273 / (273 + T), the gas law at the measured pressure
    assert air_density(altitude_at_pressure(95000.0, 25.0), 25.0) == pytest.approx(
        1.293 * 95000.0 / 101325.0 * 273.0 / 298.0, rel=1e-12)


def test_the_real_ardupilot_log_reads_as_its_readme_describes():
    log = read_log(ARDUPILOT)
    assert log.notes[0] == "battery: CURR instance 0"
    assert log.notes[1].startswith("CURR instance 0: gap of 2.1 s at 61.1 s (samples every 0.1 s); replayed 63.2")
    assert log.notes[2] == "airborne: EV NOT_LANDED / LAND_COMPLETE (the autopilot's land detector)"
    # ArduCopter 3.3 writes CURR's voltage and current in hundredths (no unit records): a 4S pack, about 15 A
    assert 4 * 3.5 < np.median(log.battery_voltage) < 4 * 4.2
    on = log.airborne
    assert 13.0 < np.mean(log.battery_current[on]) < 16.0
    assert log.time[np.argmax(on)] == pytest.approx(82.9, abs=0.1)  # take-off at about 83 s
    assert np.sum(np.gradient(log.time)[on]) == pytest.approx(171.2, abs=0.5)  # about 170 s airborne
    assert 10.0 < np.max(log.altitude) < 12.0 and 11.0 < np.max(log.ground_speed) < 13.0
    assert 90000 < np.median(log.pressure) < 100000 and not log.altitude_above_sea_level
    assert log.rotor_speed is None  # no ESC telemetry


def test_the_real_px4_log_reads_each_battery_instance_and_refuses_one_it_lacks(capsys):
    log = read_log(PX4)
    assert log.notes[0] == "battery: battery_status instance 0 (of 2: 0, 1; --battery N takes another)"
    assert log.time[0] == pytest.approx(20.63, abs=0.01) and log.time[-1] == pytest.approx(26.63, abs=0.01)
    assert read_log(PX4, battery=1).notes[0].startswith("battery: battery_status instance 1")
    with pytest.raises(LogError, match=r"battery instance 5 is not in the log \(it has 0, 1\)"):
        read_log(PX4, battery=5)
    assert main(["flight-log", str(PX4), "--vehicle", str(SOLO), "--battery", "5"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {PX4}: battery instance 5") and "\n" not in err


def test_the_real_ardupilot_log_replays_through_flight_log(native_fmu, capsys):
    assert main(["flight-log", str(ARDUPILOT), "--vehicle", str(SOLO), "--fmu", str(native_fmu), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    log = read_log(ARDUPILOT)
    # the measured side is the log's own: the trapezoid of U I over the replayed part
    assert out["measured_energy_Wh"] == pytest.approx(np.trapezoid(log.measured_power(), log.time) / 3600, rel=1e-12)
    assert out["motors_on_s"] == pytest.approx(171.2, abs=0.5) and out["notes"] == list(log.notes)
    assert -0.5 < out["energy_error"] < 0.5  # a vehicle from its class's specifications, not calibrated


def test_a_log_that_holds_no_flight_of_the_vehicle_is_said(native_fmu, capsys):
    """The PX4 sample's 6 s of battery record draw 0.28 A while its land detector says airborne (a VTOL on a bench, or
    gliding): its power is a 79th of what a Matrice 100 would draw, which no model error explains. The real ArduPilot
    flight (+7 % in energy) and a factor inside MISMATCH_FACTOR get no such line."""
    assert main(["flight-log", str(PX4), "--vehicle", "matrice100", "--fmu", str(native_fmu)]) == 0
    out = capsys.readouterr().out
    assert "  WARNING: the measured power with the motors on (5.267 W) is 1/79.3 of what the vehicle would draw " \
           "flying so (417.8 W): no model error is that large;" in out
    assert main(["flight-log", str(ARDUPILOT), "--vehicle", str(SOLO), "--fmu", str(native_fmu), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["mismatch"] is None
    assert replay.power_mismatch(100.0, 299.0) is None and replay.power_mismatch(299.0, 100.0) is None
    assert replay.power_mismatch(300.0, 100.0).startswith("the measured power with the motors on (300 W) is 3 times ")
    assert replay.power_mismatch(float("nan"), 100.0) is None


def _cmu_flight(flight="77"):
    """A shipped CMU recording as an autopilot would store it: time in whole microseconds, float32 values."""
    r = campaign.read_campaign(campaign.SHIPPED, flights=[flight])[0]
    log = r.log
    us = np.round((log.time - log.time[0]) * 1e6).astype(np.int64) + 1_000_000
    pitch = float32(np.degrees(log.tilt))
    tilt = np.arccos(np.clip(np.cos(np.radians(pitch)), -1, 1))  # as ATT's roll 0 and pitch give it
    signals = {"us": us, "time": us.astype(float) * 1e-6, "voltage": float32(log.battery_voltage),
               "current": float32(log.battery_current), "pitch": pitch, "tilt": tilt,
               "north": float32(log.ground_speed), "down": float32(-log.vertical_speed),
               "altitude": float32(log.altitude), "pressure": float32(air_pressure(log.altitude, 25.0)),
               "airspeed": float32(log.airspeed)}
    signals["airborne"] = signals["current"] > 5.0
    return r, signals


def _write_plain(path, s):
    columns = {"time": s["time"], "battery_voltage": s["voltage"], "battery_current": s["current"],
               "vertical_speed": -s["down"], "tilt": np.degrees(s["tilt"]), "airspeed": s["airspeed"],
               "ground_speed": s["north"], "altitude": s["altitude"], "airborne": s["airborne"].astype(float),
               "pressure": s["pressure"]}
    path.write_text(",".join(columns) + "\n" + "".join(",".join(repr(float(c[k])) for c in columns.values()) + "\n"
                                                       for k in range(len(s["time"]))))
    return path


def _write_ulog(path, s, **more):
    half = s["tilt"] / 2
    q = float32(np.column_stack([np.cos(half), np.sin(half), np.zeros_like(half), np.zeros_like(half)]))
    return write_ulog(path, s["us"], s["voltage"], s["current"], q, s["north"], s["down"], -s["altitude"],
                      s["pressure"], s["airborne"], airspeed=s["airspeed"], **more)


def _write_dataflash(path, s, **more):
    return write_dataflash(path, s["us"], s["voltage"], s["current"], s["pitch"], s["north"], s["down"],
                           s["altitude"], s["pressure"], s["airborne"], **more)


def test_a_cmu_flight_as_dataflash_and_as_ulog_replays_as_its_csv(tmp_path, native_fmu):
    """Item 6: the same flight in three forms gives the same replay figures to 1e-9."""
    r, s = _cmu_flight()
    vehicle = load_vehicle("matrice100_calibrated")
    forms = {"csv": _write_plain(tmp_path / "f.csv", s), "bin": _write_dataflash(tmp_path / "f.bin", s),
             "ulg": _write_ulog(tmp_path / "f.ulg", s)}
    reports = {k: replay.replay(read_log(p), vehicle, r.payload_g / 1000, native_fmu).report()
               for k, p in forms.items()}
    csv = reports["csv"]
    assert csv["motors_on_s"] > 60 and csv["measured_energy_Wh"] > 5
    for form in ("bin", "ulg"):
        for key, value in csv.items():
            if key.endswith("rotor_speed_rpm"):
                assert np.isnan(reports[form][key]), (form, key)
            elif key == "energy_error":
                assert reports[form][key] == pytest.approx(value, abs=1e-9), form
            else:
                assert reports[form][key] == pytest.approx(value, rel=1e-9), (form, key)


def test_a_dataflash_log_in_ma_reads_in_amperes_and_an_unknown_unit_is_named(tmp_path):
    _, s = _cmu_flight()
    amperes = read_log(_write_dataflash(tmp_path / "a.bin", s))
    milli = read_log(_write_dataflash(tmp_path / "m.bin", s, current_unit="mA"))
    assert milli.battery_current == pytest.approx(amperes.battery_current, rel=4 * FLOAT32)
    with pytest.raises(LogError, match=r"BAT\.Curr is in 'Ah', not a unit of current this reader knows \(A, cA, mA\)"):
        read_log(_write_dataflash(tmp_path / "ah.bin", s, current_unit="Ah"))


def _bad_logs(folder):
    """A directory of logs as they come: one good, each of the rest wrong in one way: {stem: what the line says}."""
    _, s = _cmu_flight()
    _write_dataflash(folder / "good.bin", s)
    (folder / "junk.bin").write_bytes(b"not a log")
    gap = {**s, "voltage": s["voltage"].copy()}
    middle = len(s["time"]) // 2
    gap["voltage"][middle:middle + 40] = np.nan  # 40 samples lost while airborne
    _write_ulog(folder / "gap.ulg", gap)
    _write_dataflash(folder / "nocurrent.bin", {**s, "current": np.zeros_like(s["current"])})
    _write_ulog(folder / "ground.ulg", {**s, "airborne": np.zeros_like(s["airborne"])})
    whole = _write_dataflash(folder / "cut.bin", s).read_bytes()
    (folder / "cut.bin").write_bytes(whole[:len(whole) * 2 // 3 + 5])
    return {"junk": "not an ArduPilot DataFlash log", "gap": "has a gap of", "nocurrent": "no battery current",
            "ground": "never airborne"}


def test_bad_logs_each_get_one_line_and_flights_goes_on(tmp_path, native_fmu, capsys):
    """Item 2: drop-outs, a gap while airborne, no current, a ground run, a log cut mid-record."""
    expected = _bad_logs(tmp_path)
    for stem, says in expected.items():
        path = next(tmp_path.glob(f"{stem}.*"))
        assert main(["flight-log", str(path), "--vehicle", "matrice100", "--fmu", str(native_fmu)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(f"error: {path}: ") and says in err and "\n" not in err, err
    cut = read_log(tmp_path / "cut.bin")
    assert "the log ends mid-record" in cut.notes[1]
    assert main(["flights", str(tmp_path), "--vehicle", "matrice100", "--fmu", str(native_fmu), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r["flight"] for r in out["flights"]] == ["cut", "good"]
    left = {x["flight"]: x["why"] for x in out["summary"]["left_out"]}
    assert set(left) == set(expected) and all(says in left[k] for k, says in expected.items())
    assert main(["flights", str(tmp_path), "--vehicle", "matrice100", "--fmu", str(native_fmu)]) == 0
    text = capsys.readouterr().out
    assert "flying (R1-R7, H)   2 recordings" in text and text.count("  not counted: log ") == 4


def test_a_campaign_of_autopilot_logs_with_parameters_csv_takes_its_payloads(tmp_path, native_fmu, capsys):
    r, s = _cmu_flight()
    _write_ulog(tmp_path / "a.ulg", s)
    _write_dataflash(tmp_path / "b.bin", s)
    (tmp_path / "parameters.csv").write_text(f"flight,payload\na,{r.payload_g}\nb,{r.payload_g}\n")
    recordings = campaign.read_campaign(tmp_path)
    assert [x.flight for x in recordings] == ["a", "b"] and [x.payload_g for x in recordings] == [r.payload_g] * 2
    assert main(["flights", str(tmp_path), "--vehicle", "matrice100_calibrated", "--fmu", str(native_fmu),
                 "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["flights"]
    assert rows[0]["measured_energy_Wh"] == pytest.approx(rows[1]["measured_energy_Wh"], rel=1e-12)
    assert rows[0]["energy_error"] == pytest.approx(rows[1]["energy_error"], abs=1e-9)


# The constants a campaign of hover logs is written with (the model at these, the fit from the specifications).
TRUE_THRUST, TRUE_POWER = 0.12, 0.045


def _hover_campaign(folder, vehicle, payloads=(0.0, 0.3, 0.6), chemistry=None, n=600, cells=None):
    """Hover logs of the model at known C_T and C_P, with the ESCs' rotor speed: a campaign directory. With a
    ``chemistry``, the pack's voltage is that chemistry's curve (vehicles.CHEMISTRIES) under the current, from full,
    for ``cells`` cells (default: the vehicle's)."""
    truth = vehicle.with_parameters(**{"propeller.thrust_coefficient": TRUE_THRUST,
                                       "propeller.power_coefficient": TRUE_POWER})
    p = truth.all_parameters()
    spec = flight.propulsion(p)
    lines = ["flight,payload"]
    for k, payload in enumerate(payloads):
        us = 1_000_000 + np.arange(n) * 100_000
        air = (np.arange(n) > 50) & (np.arange(n) < n - 50)
        hover = powertrain.trim_point(spec, truth.weight + payload * 9.8)
        off = powertrain.throttle_point(spec, 0.0, 1.0)
        current = np.where(air, float(hover.battery_current), float(off.battery_current))
        voltage = np.where(air, float(hover.esc_voltage), float(off.esc_voltage))
        if chemistry:
            drawn = cumulative_trapezoid(current, us * 1e-6, initial=0.0) / (p["battery.capacity"] * MAH)
            voltage = (cells or p["battery.cell_count"]) * battery.cell_voltage(drawn, *CHEMISTRIES[chemistry]) - \
                current * p["battery.resistance"]
        rpm = np.where(air, float(hover.motor_speed) / RPM, 0.0)
        zero = np.zeros(n)
        pressure = np.full(n, float(air_pressure(p["environment.altitude"], p["environment.temperature"])))
        write_dataflash(folder / f"h{k}.bin", us, float32(voltage), float32(current), zero, zero, zero, zero,
                        float32(pressure), air, rpm=float32(rpm))
        lines.append(f"h{k},{payload * 1000:g}")
    (folder / "parameters.csv").write_text("\n".join(lines) + "\n")
    return folder


def test_the_rotor_speed_is_compared_and_the_fit_takes_c_t_from_it_and_c_p_from_the_power(tmp_path, native_fmu,
                                                                                          capsys):
    """Items 3 and 4: C_T from the ESCs' rotor speed at the weight, C_P from the power: each given back."""
    vehicle = load_vehicle("matrice100")
    folder = _hover_campaign(tmp_path, vehicle)
    assert main(["flights", str(folder), "--vehicle", "matrice100", "--fmu", str(native_fmu), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    row = out["flights"][0]
    assert row["measured_rotor_speed_rpm"] > 0 and row["predicted_rotor_speed_rpm"] > 0
    truth = vehicle.with_parameters(**{"propeller.thrust_coefficient": TRUE_THRUST})
    hover = powertrain.trim_point(flight.propulsion(truth.all_parameters()), truth.weight)
    assert row["measured_rotor_speed_rpm"] == pytest.approx(float(hover.motor_speed) / RPM, rel=4 * FLOAT32)
    assert out["summary"]["rotor_speed"]["recordings"] == 3
    _, fit = logfit.fit_vehicle(vehicle, campaign.read_campaign(folder), extensions=())
    # float32 storage of the rotor speed and the power: the constants back to a few float32 steps
    assert fit["values"]["propeller.thrust_coefficient"] == pytest.approx(TRUE_THRUST, rel=16 * FLOAT32)
    assert fit["values"]["propeller.power_coefficient"] == pytest.approx(TRUE_POWER, rel=16 * FLOAT32)
    assert "propeller.thrust_coefficient" not in fit["left"] and fit["rotor_speed_rms_rpm"] < 0.01
    assert main(["flight-log", str(folder / "h0.bin"), "--vehicle", "matrice100", "--fmu", str(native_fmu)]) == 0
    assert "rotor speed, airborne [rpm]" in capsys.readouterr().out


def test_a_fit_at_a_bound_says_so_and_writes_no_nan(tmp_path, capsys):
    """Item 4: a 7-cell pack's logs fitted as the 6-cell pack the file says: the cell voltages run to their bounds,
    and the answer and the file say so instead of a standard error."""
    folder = tmp_path / "logs"
    folder.mkdir()
    _hover_campaign(folder, load_vehicle("matrice100"), chemistry="LiPo", n=3000, cells=7)
    out = tmp_path / "fitted.toml"
    assert main(["fit-vehicle", "matrice100", "--logs", str(folder), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "nan" not in text and "nan" not in out.read_text()
    line = next(x for x in text.splitlines() if x.strip().startswith("battery.cell_full_voltage"))
    assert " 4.5 at a bound  V " in line and "at its upper bound 4.5 V: the data would take it past" in line, line
    assert "battery.cell_full_voltage" not in load_vehicle(out).standard_errors


def test_a_lihv_pack_is_fitted_from_its_chemistry_and_within_bounds_moved_with_it(tmp_path):
    vehicle = load_vehicle("matrice100")
    lihv = tmp_path / "lihv.toml"
    lihv.write_text(vehicle.path.read_text().replace("[battery]", '[battery]\nchemistry = "LiHV"'))
    parameters = load_vehicle(lihv).all_parameters()
    assert parameters["battery.cell_full_voltage"] == CHEMISTRIES["LiHV"][0]
    low, high = logfit.battery_bounds(parameters)
    lipo = logfit.battery_bounds(vehicle.all_parameters())
    assert np.allclose(np.subtract(low, lipo[0])[:3], 0.15) and np.allclose(np.subtract(high, lipo[1])[:3], 0.15)
    folder = tmp_path / "logs"
    folder.mkdir()
    _hover_campaign(folder, vehicle, chemistry="LiHV", n=3000)
    fitted, fit = logfit.fit_vehicle(load_vehicle(lihv), campaign.read_campaign(folder))
    assert not fit["at_bound"], fit["at_bound"]
    # the curve the logs were written with, to the float32 storage of the voltage (f_exp, f_nom are not fitted)
    assert fitted.parameters["battery.cell_full_voltage"] == pytest.approx(CHEMISTRIES["LiHV"][0], abs=1e-3)
    written = tmp_path / "lihv_calibrated.toml"
    assert main(["fit-vehicle", str(lihv), "--logs", str(folder), "--out", str(written)]) == 0
    assert 'chemistry = "LiHV"' in written.read_text() and load_vehicle(written).chemistry == "LiHV"


def test_flights_with_a_calibrated_vehicle_sets_the_naive_baseline_beside_it(tmp_path, native_fmu, capsys):
    """Item 5: the calibrated file names its fit's recordings and baseline power; `flights` prints both."""
    shipped = load_vehicle("matrice100_calibrated")
    assert shipped.baseline["mean_power"] > 0 and len(shipped.baseline["recordings"]) == 125
    r, s = _cmu_flight()
    _write_dataflash(tmp_path / "mine.bin", s)
    (tmp_path / "parameters.csv").write_text(f"flight,payload\nmine,{r.payload_g}\n")
    assert main(["flights", str(tmp_path), "--vehicle", "matrice100_calibrated", "--fmu", str(native_fmu),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    base, row = out["summary"]["baseline"], out["flights"][0]
    assert base["held_out"] and not row["fitted_to"]
    motors_on = row["motors_on_s"]
    assert row["baseline_energy_error"] == pytest.approx(
        (shipped.baseline["mean_power"] * motors_on - row["measured_energy_Wh"] * 3600) /
        (row["measured_energy_Wh"] * 3600), rel=1e-12)
    assert base["beats"] == (abs(row["energy_error"]) < abs(row["baseline_energy_error"]))
    assert main(["flights", str(tmp_path), "--vehicle", "matrice100_calibrated", "--fmu", str(native_fmu)]) == 0
    assert "naive baseline (" in capsys.readouterr().out
