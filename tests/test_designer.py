"""What a designer expects (issue 17): vehicle files that say everything, datasheet units, the figures
components are compared by, Problem 4 that never vanishes, a default experiment, a console command."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from multicopter import interface, motor, problems
from validation.__main__ import main
from validation.backend import FmuBackend
from validation.dev import docs, readme
from validation.paper import fmu_problems
from validation.readers.vehicles import REQUIRED, VEHICLES, VehicleFileError, load_vehicle, vehicle_from_dict

from conftest import write_vehicle

HEXACOPTER = VEHICLES / "datasheet" / "hexacopter_6s.toml"
# The hexacopter in the FMU's units, by hand: 1 in = 0.0254 m, a mass times the paper's g = 9.8 m/s2.
HEXACOPTER_SI = {"name": "6S hexacopter (SI)", "weight": 3.2 * 9.8,
                 "vehicle": {"rotor_count": 6, "frontal_area": 0.09},
                 "propeller": {"diameter": 13 * 0.0254, "pitch": 4.5 * 0.0254, "blade_count": 2},
                 "motor": {"kv": 350.0, "max_current": 20.0, "no_load_current": 0.3, "no_load_voltage": 10.0,
                           "resistance": 0.21},
                 "esc": {"max_current": 20.0, "resistance": 0.02},
                 "battery": {"capacity": 5700.0, "voltage": 22.2, "resistance": 0.12, "max_discharge_rate": 15.0}}


def test_a_vehicle_file_missing_specs_is_refused_naming_every_one(tmp_path):
    path = write_vehicle(tmp_path / "v.toml", **{"motor.kv": None, "battery.capacity": None, "weight": None})
    with pytest.raises(VehicleFileError) as err:
        load_vehicle(path)
    assert f"{path}: missing manufacturer specs: [motor] kv, [battery] capacity, weight" in str(err.value)
    with pytest.raises(VehicleFileError) as err:
        vehicle_from_dict({"name": "only a name", "weight": 14.7})
    assert all(f"[{n.split('.')[0]}] {n.split('.')[1]}" in str(err.value) for n in REQUIRED)


def test_datasheet_units_give_the_numbers_of_si(fmu):
    written, si = load_vehicle(HEXACOPTER), vehicle_from_dict(HEXACOPTER_SI)
    assert written.weight == pytest.approx(si.weight, rel=1e-15)
    for name, value in si.parameters.items():
        assert written.parameters[name] == pytest.approx(value, rel=1e-14), name
    a, b = fmu_problems.all_problems(written, fmu, speed=8.0), fmu_problems.all_problems(si, fmu, speed=8.0)
    for name, x in b.items():
        if isinstance(x, float):  # the pitch of a flat maximum moves with the inputs' last bits: to 1e-4 deg
            assert a[name] == (pytest.approx(x, abs=1e-4) if name == "max_distance_pitch" else
                               pytest.approx(x, rel=1e-12)), name


def test_a_unit_of_the_wrong_dimension_is_refused(tmp_path):
    with pytest.raises(VehicleFileError, match=r"\[propeller\] diameter = '13 kg': 'kg' is not a unit of m"):
        load_vehicle(write_vehicle(tmp_path / "v.toml", **{"propeller.diameter": "13 kg"}))
    with pytest.raises(VehicleFileError, match=r"weight = '3 m': 'm' is not a unit of N \(or a mass\)"):
        load_vehicle(write_vehicle(tmp_path / "w.toml", weight="3 m"))


def test_the_cell_count_follows_the_pack_or_must_agree_with_it(tmp_path):
    six = load_vehicle(write_vehicle(tmp_path / "six.toml", **{"battery.voltage": 22.2}))
    assert six.parameters["battery.cell_count"] == 6 and six.defaults["battery.cell_count"] == 6
    with pytest.raises(VehicleFileError, match=r"battery.voltage = 22.2 V and battery.cell_count = 3 disagree: "
                                               r"7.4 V a cell, allowed 3 to 4.35 V \(a 22.2 V pack has about 6"):
        load_vehicle(write_vehicle(tmp_path / "bad.toml", **{"battery.voltage": 22.2, "battery.cell_count": 3}))
    # the issue's case: a 6S pack on the discharge curve from full gives about 6 x 4.17 V, not 3 cells' 12.5 V
    curve = six.with_parameters(**{"battery.discharge_curve": True, "battery.initial_state_of_charge": 1.0})
    assert problems.Model(curve.all_parameters()).start(problems.HOVER, problems.inputs(six.weight, True))[
        "battery_voltage"] == pytest.approx(6 * 4.173, rel=1e-3)


def test_the_figures_designers_compare_by(fmu):
    v = load_vehicle("table2")
    r = fmu_problems.all_problems(v, fmu, speed=8.0)
    assert r["hover_power"] == pytest.approx(r["hover_battery_voltage"] * r["hover_battery_current"], rel=1e-12)
    assert r["hover_specific_thrust"] == pytest.approx(v.weight / 9.8 * 1000 / r["hover_power"], rel=1e-12)
    assert 0 < r["hover_shaft_power"] < r["hover_power"]
    with FmuBackend(v, fmu) as b:
        full = b.start(problems.THRUST, problems.inputs(v.weight, False, throttle=1.0))
        hover = b.start(problems.HOVER, problems.inputs(v.weight, True))
    assert r["full_throttle_thrust_to_weight"] == pytest.approx(full["total_thrust"] / v.weight, rel=1e-12)
    # the best-efficiency point is the maximum of the motor model's efficiency at the hover voltage
    u, i0, rm = hover["motor_voltage"], v.parameters["motor.no_load_current"], v.parameters["motor.resistance"]
    current = np.linspace(0.6, 20.0, 200001)
    eta = (current - i0) * (u - current * rm) / (u * current)
    assert r["motor_best_efficiency_current"] == pytest.approx(current[np.argmax(eta)], abs=2e-4)  # 2 grid steps
    assert r["motor_best_efficiency"] == pytest.approx(eta.max(), rel=1e-9)
    assert motor.best_efficiency(u, i0, rm) == r["motor_best_efficiency"]
    # at a chosen airspeed: V(theta) of that pitch is the speed, the range is speed x endurance
    with FmuBackend(v, fmu) as b:
        at = b.start(problems.HOVER, problems.inputs(v.weight, True, pitch=math.radians(r["cruise_pitch"])))
    assert at["forward_speed"] == pytest.approx(8.0, rel=1e-9)
    assert r["cruise_range"] == pytest.approx(8.0 * 60 * r["cruise_endurance"], rel=1e-12)


def test_problems_prints_the_figures_with_units_and_says_what_it_cannot(fmu, tmp_path, capsys):
    assert main(["problems", str(HEXACOPTER), "--json", "--speed", "8", "--fmu", str(fmu)]) == 0
    out = json.loads(capsys.readouterr().out)
    for name, unit in (("hover_power", "W"), ("hover_specific_thrust", "g/W"), ("full_throttle_thrust_to_weight",
                       "1"), ("motor_best_efficiency_current", "A"), ("cruise_range", "m"), ("hover_endurance", "min")):
        assert out["units"][name] == unit and isinstance(out[name], float), name
    # no propeller model named: the database model's constants, not defaults
    assert out["defaults"]["battery.cell_count"] == 6 and "propeller.aspect_ratio" not in out["defaults"]
    assert out["propeller_model"].startswith("database-calibrated (one set of constants for 224 UIUC propellers")
    # no frontal area: Problem 4 says so and how to get one, in JSON and text
    assert main(["problems", str(write_vehicle(tmp_path / "v.toml", **{"vehicle.frontal_area": None})),
                 "--head-wind", "3", "--fmu", str(fmu)]) == 0
    text = capsys.readouterr().out
    assert "NOTE: Problem 4 (maximum speed and distance) needs vehicle.frontal_area" in text and "fit-area" in text
    # a head wind above the top speed: no headway, never a negative distance
    assert main(["problems", "table2", "--json", "--head-wind", "50", "--speed", "8", "--fmu", str(fmu)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["max_distance"] is None and out["max_distance_no_headway"] is True and out["cruise_range"] is None
    assert any("makes no headway" in n for n in out["notes"])


def test_both_fmus_suggest_a_default_experiment(fmu):
    experiment = read_model_description(str(fmu)).defaultExperiment
    assert (float(experiment.startTime), float(experiment.stopTime), float(experiment.stepSize)) == (0.0, 1800.0, 1.0)
    assert interface.DEFAULT_EXPERIMENT == {"start_time": 0.0, "stop_time": 1800.0, "step_size": 1.0}


def test_the_console_command_is_the_command_line():
    script = Path(sys.executable).parent / "multicopter"
    done = subprocess.run([str(script), "parameters", "table2"], capture_output=True, text=True)
    assert done.returncode == 0 and json.loads(done.stdout)["battery.capacity"] == 5000.0


def test_the_tour_block_is_current(native_fmu):
    assert readme.stale({"hexacopter": docs.hexacopter_block(native_fmu)}) is None


def test_mission_and_sweep_files_take_units_too(fmu, tmp_path):
    from validation.readers.catalogues import load_sweep
    from validation.planning.mission import run_mission
    from validation.readers.mission_file import mission_from_dict

    def flown(**fields):
        segments = [{"action": "climb", "rate": fields["rate"], "height": fields["height"]},
                    {"action": "cruise", "speed": fields["speed"], "distance": fields["distance"]},
                    {"action": "payload", "weight_change": fields["drop"]},
                    {"action": "hover", "duration": fields["duration"]}]
        return run_mission(mission_from_dict({"name": "m", "vehicle": "table2", "segment": segments}), fmu)

    written = flown(rate="2 m/s", height="50 m", speed="36 km/h", distance="1 km", drop="-0.3 kg", duration="1 min")
    si = flown(rate=2.0, height=50.0, speed=10.0, distance=1000.0, drop=-0.3 * 9.8, duration=60.0)
    assert [s.charge for s in written.segments] == pytest.approx([s.charge for s in si.segments], rel=1e-12)
    (tmp_path / "s.toml").write_text('base = "table2"\nframe_mass = "1500 g"\npayload = ["0 g", "0.3 kg"]\n')
    sweep = load_sweep(tmp_path / "s.toml")
    assert list(sweep.frame_mass) == [1.5] and list(sweep.payloads) == [0.0, 0.3]


def test_the_fmu_driver_never_truncates_a_count(fmu):
    from validation.fmu import PropulsionFmu

    with pytest.raises(ValueError, match=r"vehicle.rotor_count = 6.9: a whole number is required"):
        PropulsionFmu({"vehicle.rotor_count": 6.9}, fmu)


@pytest.mark.kernels
def test_fit_area_reports_the_error_its_one_figure_leaves(fmu, capsys):
    assert main(["fit-area", "vehicle1", "10.2", "--fmu", str(fmu)]) == 0
    text = capsys.readouterr().out
    area, error = (float(x) for x in text.split("=")[1].split("#")[0].split("+-"))
    # 10.2 is rounded to 0.1 m/s: uniform within +-0.05, a standard error 0.05/sqrt(3); S ~ V^-2 doubles it
    assert error == pytest.approx(2 * 0.05 / 3 ** 0.5 / 10.2 * area, rel=2e-2)
    assert main(["fit-area", "vehicle1", "10.20", "--fmu", str(fmu)]) == 0  # one digit more: ten times less
    assert float(capsys.readouterr().out.split("+-")[1].split("#")[0]) == pytest.approx(error / 10, rel=2e-2)
