"""The 6-DOF example (validation/systems/quadrotor.ssp): the rotor-level FMU on a rigid body, flown by the flight
controller through the plan; built here from this checkout's sources and run by `validation system`'s master."""
import json
import math
import zipfile

import fmpy.validation
import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd

from validation.closed_loop import quadrotor
from validation.ssp import master
from validation.__main__ import main

# How closely the loop flies the plan: the flown position against the plan's at each communication point while
# airborne. The controller's lag at the legs' ends (accelerations of 2 m/s2 that the tilt takes a few tenths of a second
# to reach) makes most of it: 0.25 m seen; held to 0.4 m. Landed within 0.1 m of the start.
TRACK_TOLERANCE = 0.4  # [m]
LANDING_TOLERANCE = 0.1  # [m]


@pytest.fixture(scope="module")
def package(rotors_fmu, tmp_path_factory):
    return quadrotor.write_package(rotors_fmu, tmp_path_factory.mktemp("quad") / "quadrotor.ssp")


@pytest.fixture(scope="module")
def run(package):
    return master.simulate(package)


def test_the_package_holds_the_three_fmus_each_valid(package, tmp_path):
    ssd = read_ssd(str(package), validate=True)
    assert [e.name for e in ssd.system.elements] == ["rotors", "rigid_body", "controller"]
    assert len(ssd.system.connections) == len(quadrotor.CONNECTIONS) == 13 + 4 + 8 + 8
    with zipfile.ZipFile(package) as z:
        for name in ("MulticopterRotors.fmu", "RigidBody.fmu", "FlightController.fmu"):
            (tmp_path / name).write_bytes(z.read(f"resources/{name}"))
            assert fmpy.validation.validate_fmu(str(tmp_path / name)) == [], name
        # the rotors fly the vehicle file's parameters, and no weight: the rigid body has it
        assert b'name="weight"' not in z.read("resources/rotors.ssv")


def test_the_loop_flies_the_square_turns_and_lands_at_the_start(run):
    result, messages = run
    s = quadrotor.summary(result)
    assert messages == []
    assert s["max_tracking_error"] <= TRACK_TOLERANCE
    assert s["max_altitude"] == pytest.approx(10.0, abs=TRACK_TOLERANCE)
    assert math.degrees(s["max_yaw"]) == pytest.approx(90.0, abs=2.0)
    assert s["landed_from_start"] <= LANDING_TOLERANCE and result["rigid_body.on_ground"][-1]
    x, y = result["rigid_body.x"], result["rigid_body.y"]
    for corner in ((20, 0), (20, 20), (0, 20)):  # each corner of the square reached
        assert np.min(np.hypot(x - corner[0], y - corner[1])) <= TRACK_TOLERANCE, corner
    # the motors stop once landed: the rotors spin down to rest
    assert all(result[f"rotors.rotor[{k}].speed"][-1] == 0 for k in range(1, 5))


def test_the_python_plan_is_the_controllers(package, run):
    """quadrotor.plan mirrors flightcontrol.c's reference: the plan's setpoint leaves the ground at take-off and
    arrives back at the end of the last segment, as plan's timeline says."""
    result, _ = run
    p = quadrotor.controller_parameters(package)
    end = p["takeoff_time"] + sum(d for _, d, _ in quadrotor.plan(p))
    t, z = result["time"], result["controller.altitude_setpoint"]
    assert t[np.flatnonzero(z > 0)[0]] == pytest.approx(p["takeoff_time"], abs=0.02)
    assert t[np.flatnonzero(z > 1e-9)[-1]] == pytest.approx(end, abs=0.02)


def test_the_settled_hover_is_problem_1s_and_the_energy_near_the_missions(package, run, native_fmu):
    result, _ = run
    checks = quadrotor.checks(result, package, native_fmu)
    hover = checks["hover"]
    assert abs(hover["speed_difference"]) <= quadrotor.HOVER_TOLERANCE["speed"]
    assert abs(hover["current_difference"]) <= quadrotor.HOVER_TOLERANCE["current"]
    # the loop flies accelerations and corrections the quasi-steady plan does not: more energy, by a few per cent
    # (seen: +4.2 %; by segment +2.7 % to +6.5 %, as `validation system` prints it), never less, and not by a tenth
    assert 0.0 < checks["energy"]["difference"] < 0.1


def test_the_command_flies_it_and_says_so(package, native_fmu, capsys, tmp_path):
    assert main(["system", str(package), "--propulsion-fmu", str(native_fmu), "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)
    assert answer["checks"]["hover"]["within"] and answer["summary"]["landed_at"] > 60
    assert main(["system", str(package), "--propulsion-fmu", str(native_fmu), "--plot",
                 str(tmp_path / "q.png")]) == 0
    out = capsys.readouterr().out
    assert "tracking error" in out and "against Problem 1" in out and "-> match" in out
    assert (tmp_path / "q.png").stat().st_size > 10000


def test_the_body_cruises_at_the_pitch_of_eq_37(rotors_fmu, native_fmu, tmp_path):
    """The rigid body's drag is [1] eq. (67) at the angle between the air's velocity and its plane: on a long leg's
    steady part (120 m at 4 m/s along x) its pitch is the one at which the propulsion FMU's level flight ([1] eq.
    (37)) is its speed. Seen: 8e-6 apart (the loop's last corrections); held to 1e-4."""
    from validation.fmu import PropulsionFmu
    from validation.readers.vehicles import load_vehicle

    package = quadrotor.write_package(rotors_fmu, tmp_path / "long.ssp", plan_changes={"side": 120.0})
    p = quadrotor.controller_parameters(package)
    start = quadrotor.climbed_at(p) + p["hover_time"] + p["cruise_speed"] / p["accel"]  # the first leg's top speed
    result, _ = master.simulate(package, stop_time=start + 25.0)
    t = result["time"]
    steady = (t >= start + 15.0) & (t < start + 25.0)
    speed = float(np.mean(result["rigid_body.ground_speed"][steady]))
    pitch = float(np.mean(result["rigid_body.pitch"][steady]))
    assert speed == pytest.approx(p["cruise_speed"], rel=0.01) and pitch > 0  # nose down, forward
    with PropulsionFmu(load_vehicle("table2").start_values(trim=True, pitch=pitch), native_fmu) as fmu:
        assert fmu.get(["forward_speed"])["forward_speed"] == pytest.approx(speed, rel=1e-4)
