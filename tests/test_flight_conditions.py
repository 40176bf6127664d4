"""A battery whose voltage follows its charge, climb and descent, and wind: equations, FMUs, missions, CLI."""
import csv
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from multicopter import airframe, battery, constants, flight, interface, powertrain, problems, propeller
from validation.dev import examples
from validation.paper import fmu_problems
from validation.__main__ import main
from validation.fmu import PropulsionFmu
from validation.planning.mission import run_mission
from validation.readers.mission_file import MISSIONS, MissionFileError, load_mission, mission_from_dict
from validation.readers.vehicles import load_vehicle

from conftest import write_vehicle

ROOT = Path(__file__).resolve().parent.parent
CELL = {k: interface.BY_NAME[f"battery.cell_{k}"].start for k in
        ("full_voltage", "exponential_voltage", "exponential_charge", "nominal_voltage", "nominal_charge")}
CURVE = {"esc.loaded_supply": False, "battery.discharge_curve": True}


def _cell(x):
    return battery.cell_voltage(x, CELL["full_voltage"], CELL["exponential_voltage"], CELL["exponential_charge"],
                                CELL["nominal_voltage"], CELL["nominal_charge"])


def test_the_curve_passes_its_two_anchor_points():
    assert _cell(0.0) == pytest.approx(CELL["full_voltage"], rel=1e-15, abs=0)  # E(0) = V_full
    assert _cell(CELL["nominal_charge"]) == pytest.approx(CELL["nominal_voltage"], rel=1e-15, abs=0)  # E(f_nom Q)
    assert _cell(1.0) == -math.inf


def test_the_curve_is_tremblay_dessaints_equation_in_ampere_hours():
    # The equation as the issue writes it, in q and Q [Ah], for a 5 Ah pack at q = 2.5 Ah:
    # A = 4.173 - 4.085 = 0.088 V, B = 3 / (0.0769 * 5) = 7.80234 1/Ah, E0 = 4.085 V,
    # K = (E0 + A exp(-B 0.7692 * 5) - 3.462) (5 - 3.846) / (5 * 3.846) = 0.0373865 V/Ah,
    # E = E0 - K Q / (Q - q) q + A exp(-B q) = 4.085 - 0.0934662 + 0.0000007 = 3.898068 V.
    assert _cell(0.5) == pytest.approx(3.898068, abs=1e-6)
    x = np.linspace(0.0, 0.95, 200)
    assert np.all(np.diff(_cell(x)) < 0)  # a discharging cell only loses voltage


def test_the_default_cell_is_three_rows_of_the_shipped_lipo_table():
    with open(ROOT / "validation" / "data" / "lipo_cell_voltage.csv") as f:
        rows = {float(r["state_of_charge_percent"]): float(r["cell_voltage_V"])
                for r in csv.DictReader(line for line in f if not line.startswith("#"))}
    assert rows[100] == CELL["full_voltage"]
    assert rows[round(100 * (1 - CELL["exponential_charge"]), 2)] == CELL["exponential_voltage"]
    assert rows[round(100 * (1 - CELL["nominal_charge"]), 2)] == CELL["nominal_voltage"]
    # The three-point curve against the whole table down to the nominal point: at most 0.16 V high in
    # mid-discharge (the table falls more linearly than the model's form can), never more than 0.02 V low.
    gaps = [_cell(1 - soc / 100) - v for soc, v in rows.items() if 1 - soc / 100 <= CELL["nominal_charge"]]
    assert -0.02 < min(gaps) and max(gaps) < 0.16


def test_battery_voltage_follows_the_charge_drawn_from_the_initial_state():
    spec = flight.propulsion({v.name: v.start for v in interface.PARAMETERS} | {"battery.discharge_curve": True,
                                                                                 "battery.initial_state_of_charge": 0.5})
    state = flight.FlightState(used_charge=0.1 * spec.capacity)  # 50 % + 10 % drawn
    assert flight.battery_voltage(spec, state) == pytest.approx(3 * _cell(0.6), rel=1e-15)
    empty = flight.FlightState(used_charge=0.5 * spec.capacity)
    assert flight.battery_voltage(spec, empty) == 0.0  # no negative voltage
    assert flight.battery_voltage(powertrain.Propulsion(), empty) == 12.0  # the paper's constant U_b without the curve


def test_climb_power_against_hand_values():
    # T = 3.675 N (Table II hover), rho = 1.1831695 kg/m3, D = 0.254 m: v_h = sqrt(T / (2 rho pi D^2 / 4))
    # = 5.536197 m/s; at v_c = 2 m/s, Delta P = T (1 + sqrt(1 + v_h^2) - v_h) = 4.004243 W.
    assert propeller.climb_power(3.675, 2.0, 1.1831695, 0.254) == pytest.approx(4.004243, rel=1e-6)
    assert propeller.climb_power(3.675, -3.0, 1.1831695, 0.254) == 0.0  # descent: hover power
    assert propeller.climb_power(3.675, 0.0, 1.1831695, 0.254) == 0.0
    assert airframe.ground_speed(8.0, 3.0) == 5.0 and airframe.ground_speed(8.0, -2.0) == 10.0


def test_the_fmu_flies_the_climb_at_its_momentum_theory_power(fmu):
    settings = {"esc.loaded_supply": False, "weight": 14.7, "trim": True}
    with PropulsionFmu(settings, fmu) as p:
        hover = p.get()
        p.set(climb_rate=2.0)
        climb = p.get()
    speed = climb["motor_speed"] * constants.RPM  # [rad/s]
    assert climb["motor_speed"] == hover["motor_speed"] and climb["thrust"] == hover["thrust"]  # thrust kept
    rho = powertrain.Propulsion().density
    expected = float(propeller.climb_power(hover["thrust"], 2.0, rho, 0.254))  # [W] per rotor
    assert (climb["torque"] - hover["torque"]) * speed == pytest.approx(expected, rel=1e-12)
    assert climb["battery_current"] > hover["battery_current"]


def test_a_hover_with_the_curve_loses_voltage_and_gains_duty_cycle(fmu):
    with PropulsionFmu({**CURVE, "weight": 14.7, "trim": True}, fmu) as p:
        rows = [p.get()]
        integral = 0.0
        while not rows[-1]["reserve_reached"]:
            integral += rows[-1]["battery_current"] * 5.0 / 3.6  # [mAh] at the step's start: explicit Euler
            p.step(5.0)
            rows.append(p.get())
    voltage = [r["battery_voltage"] for r in rows]
    duty = [r["duty_cycle"] for r in rows]
    assert voltage[0] == pytest.approx(3 * CELL["full_voltage"], rel=1e-12)
    assert all(b < a for a, b in zip(voltage, voltage[1:])) and all(b > a for a, b in zip(duty, duty[1:]))
    assert rows[0]["remaining_capacity"] - rows[-1]["remaining_capacity"] == pytest.approx(integral, rel=1e-12)


def test_the_co_simulated_hover_is_the_ode_of_the_charge(fmu):
    # dq/dt = I_b(U_b(q)) from full to the reserve, solved by scipy, against the FMU flown at 1 s steps
    vehicle = load_vehicle("table2").with_parameters(**{"battery.discharge_curve": True})
    spec = flight.propulsion({v.name: v.start for v in interface.PARAMETERS} |
                             vehicle.start_values(problems.HOVER))

    def current(t, q):
        state = flight.FlightState(used_charge=float(q[0]))
        point = flight.operating_point(spec, state, {"trim": True, "throttle": 0.5, "weight": vehicle.weight,
                                                     "pitch": 0.0, "climb_rate": 0.0, "head_wind": 0.0})
        return [point.battery_current]

    def reserve(t, q):
        return flight.remaining_charge(spec, flight.FlightState(used_charge=float(q[0]))) - flight.reserve_charge(spec)
    reserve.terminal = True
    ode = solve_ivp(current, (0.0, 3600.0), [0.0], events=reserve, rtol=1e-10, atol=1e-6)
    flown = fmu_problems.hover(vehicle, fmu)["hover_endurance"] * 60  # [s]
    assert flown == pytest.approx(ode.t_events[0][0], rel=1e-3)


def test_ground_speed_and_distance_in_a_head_wind(fmu):
    with PropulsionFmu({"esc.loaded_supply": False, "weight": 14.7, "trim": True, "pitch": 0.3,
                        "head_wind": 3.0}, fmu) as p:
        out = p.get()
        for _ in range(10):
            p.step(2.0)
        assert out["ground_speed"] == out["forward_speed"] - 3.0
        assert p.get(["distance"])["distance"] == pytest.approx(20.0 * out["ground_speed"], rel=1e-12)


def test_paper_defaults_are_unchanged_by_the_new_variables(fmu):
    with PropulsionFmu({"esc.loaded_supply": False, "weight": 14.7}, fmu) as p:
        out = p.get()
    assert out["battery_voltage"] == 12.0 and out["ground_speed"] == out["forward_speed"]
    assert out["remaining_endurance"] == pytest.approx(15.72, abs=0.005)  # Table II: 15.8 min, ours 15.72


@pytest.mark.parametrize("others, message", [
    ({"battery.cell_nominal_voltage": 4.1},
     r"battery.cell_full_voltage = 4.173 V, battery.cell_exponential_voltage = 4.085 V, "
     r"battery.cell_nominal_voltage = 4.1 V are out of order: allowed V_full > V_exp > V_nom > 0"),
    ({"battery.cell_exponential_charge": 0.9},
     r"battery.cell_exponential_charge = 0.9, battery.cell_nominal_charge = 0.7692 are out of order"),
])
def test_bad_datasheet_points_are_refused_by_name(others, message):
    values = {v.name: v.start for v in interface.PARAMETERS} | {"battery.discharge_curve": True} | others
    spec, problems_ = flight.checked_propulsion(values)
    assert spec is None and any(re.search(message, p) for p in problems_), problems_
    values["battery.discharge_curve"] = False  # the points are not used: nothing to refuse
    assert flight.checked_propulsion(values)[1] == []


def test_problems_at_a_state_of_charge(fmu, capsys):
    assert main(["problems", "table2", "--state-of-charge", "0.3", "--json", "--fmu", str(fmu)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["state_of_charge"] == 0.3 and out["hover_battery_voltage"] == pytest.approx(3 * _cell(0.7), rel=1e-12)
    # from 30 % to the 20 % reserve, 500 mAh: less time than at the starting current (16.6 A), since the
    # current rises as the voltage falls, but not 10 % less
    at_start = 500 * 3.6 / out["hover_battery_current"] / 60  # [min]
    assert 0.9 * at_start < out["hover_endurance"] < at_start
    assert main(["problems", "table2", "--json", "--fmu", str(fmu)]) == 0
    full = json.loads(capsys.readouterr().out)
    assert out["full_throttle_motor_speed"] < full["full_throttle_motor_speed"]  # 10.9 V instead of 12 V
    with pytest.raises(SystemExit) as exc:
        main(["problems", "table2", "--state-of-charge", "0", "--fmu", str(fmu)])
    assert exc.value.code == 2 and "--state-of-charge: 0: allowed (0, 1]" in capsys.readouterr().err


def test_problem_4_over_the_ground_in_a_head_wind(fmu):
    vehicle = load_vehicle("table2")
    still, windy = (fmu_problems.forward_flight(vehicle, fmu, head_wind=w) for w in (0.0, 5.0))
    assert windy["max_speed"] == still["max_speed"]  # through the air
    assert windy["max_distance"] < still["max_distance"] and windy["max_distance_pitch"] > still["max_distance_pitch"]
    z = fmu_problems.flight_sweep(vehicle, [math.radians(windy["max_distance_pitch"])], fmu, head_wind=5.0)["distance"]
    assert windy["max_distance"] == pytest.approx(z[0], rel=1e-9)


def test_ratings_are_reported_and_exceeded_ones_warned(fmu, tmp_path, capsys):
    weak = tmp_path / "weak.toml"  # the case: a motor rated 15 A, a 10 C pack
    write_vehicle(weak, **{"motor.max_current": 15.0, "battery.max_discharge_rate": 10.0})
    assert main(["problems", str(weak), "--fmu", str(fmu)]) == 0
    text = capsys.readouterr().out
    assert "WARNING: at full throttle the motor draws 16.57 A, over its rating of 15 A by 1.57 A" in text
    assert "WARNING: at full throttle the battery draws 66.28 A, over its rating of 50 A by 16.28 A" in text
    assert "ESC draws" not in text and "at hover" not in text
    assert main(["problems", str(weak), "--json", "--fmu", str(fmu)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["full_throttle_motor_overcurrent"] and out["full_throttle_battery_overcurrent"]
    assert not (out["full_throttle_esc_overcurrent"] or out["hover_motor_overcurrent"])
    assert out["battery_max_current"] == pytest.approx(50.0) and out["motor_max_current"] == 15.0
    assert out["full_throttle_battery_margin"] == pytest.approx(50.0 - out["full_throttle_battery_current"])


def test_a_climb_segment_moves_the_altitude_and_costs_power(fmu):
    m = mission_from_dict({"name": "up", "vehicle": "table2", "segment": [
        {"action": "hover", "duration": 10.0},
        {"action": "climb", "rate": 5.0, "height": 2000.0},
        {"action": "hover", "duration": 10.0},
        {"action": "climb", "rate": -2.0, "duration": 100.0}]})
    r = run_mission(m, fmu)
    hover, climb, high, down = r.segments
    assert climb.duration == pytest.approx(400.0) and climb.end_altitude == pytest.approx(2010.0)
    assert down.end_altitude == pytest.approx(1810.0)
    assert climb.mean_current > high.mean_current > hover.mean_current  # climb power; thinner air up there
    rec = [x for x in r.records if x["segment"] == 1]
    assert rec[-1]["battery_current"] > rec[0]["battery_current"]  # the density followed the altitude


def test_the_inspection_mission_budget(fmu):
    r = run_mission(load_mission(MISSIONS / "inspection.toml"), fmu)
    assert r.feasible
    out, back = r.segments[1], r.segments[3]
    assert out.distance == pytest.approx(800.0) and back.distance == pytest.approx(800.0)
    assert out.duration == pytest.approx(800.0 / 4.0) and back.duration == pytest.approx(800.0 / 12.0)
    ends = [s.end_voltage for s in r.segments]
    assert all(b < a for a, b in zip(ends, ends[1:]))  # the curve: voltage falls segment by segment
    t, u, i = r.series("time"), r.series("battery_voltage"), r.series("battery_current")
    assert sum(s.energy for s in r.segments) == pytest.approx(np.sum(u[:-1] * i[:-1] * np.diff(t)) / 3600, rel=1e-12)


@pytest.mark.parametrize("segment, message", [
    ({"action": "climb", "height": 10.0}, "a climb needs rate"),
    ({"action": "climb", "rate": 1.0, "height": 10.0, "duration": 5.0}, "exactly one of height"),
    ({"action": "climb", "rate": 0.0, "height": 10.0}, r"rate = 0.0: allowed a number in \[-50, 50\] m/s, not 0"),
    ({"action": "hover", "duration": 5.0, "head_wind": 2.0}, "only a cruise segment takes head_wind"),
    ({"action": "cruise", "speed": 5.0, "head_wind": 6.0, "distance": 100.0}, "never covers a distance"),
    ({"action": "climb", "rate": 10.0, "height": 20000.0}, r"ends at altitude 20010 m: allowed \[-500, 11000\]"),
])
def test_bad_climb_and_wind_segments(fmu, segment, message):
    with pytest.raises(MissionFileError, match=message):
        run_mission(mission_from_dict({"vehicle": "table2", "segment": [segment]}), fmu)


def test_example_hover_until_reserve_with_the_curve(fmu):
    from validation.dev import docs, readme

    flown = examples.hover_until_reserve(fmu)
    assert flown["constant"][1] == 12.0 and flown["curve"][1] < 3 * CELL["nominal_voltage"]
    assert flown["curve"][0] < flown["constant"][0]
    stale = readme.stale({"hover-until-reserve": docs.hover_block(flown)})
    assert stale is None, stale
