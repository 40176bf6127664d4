"""The 6-DOF example: the rotor-level FMU (``MulticopterRotors``) flown closed loop by a flight controller on a rigid
body, as an SSP 1.0 package (``validation/systems/quadrotor.ssp``) that ``validation system`` runs.

The paper's vehicle (Tables II-V) takes off, climbs to 10 m, hovers, flies a square of 20 m sides at 4 m/s, turns
90 degrees at its third corner, flies back to the start and lands (the plan: ``fmu_src/fmu_examples/flightcontrol.c``;
``plan`` below gives its timeline). ``summary`` says how well it tracked the plan and what it drew from the pack;
``checks`` holds it to the rest of the project: its settled hover against Problem 1 through ``MulticopterPropulsion``
with the same settings, its energy against ``mission`` flying the same timeline quasi-steadily.
"""
import math
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
from fmpy import read_model_description
from fmpy.ssp.ssd import read_ssd

import fmu_examples
from multicopter import flight, interface, problems

from ..fmu import PropulsionFmu
from ..readers.mission_file import mission_from_dict
from ..readers.vehicles import load_vehicle
from ..ssp.master import bound_parameters
from . import write_example

ROOT = Path(__file__).resolve().parent.parent.parent
PACKAGE = ROOT / "validation" / "systems" / "quadrotor.ssp"
VEHICLE = "table2"
STOP_TIME = 80.0  # [s]: the plan lands at about 75 s (``plan``)
N = 4  # rotors
STATE = fmu_examples.STATE
CONNECTIONS = [("rigid_body", name, "controller", name) for name in STATE]
CONNECTIONS += [("controller", f"rotor[{k}].throttle", "rotors", f"rotor[{k}].throttle") for k in range(1, N + 1)]
CONNECTIONS += [("rigid_body", f"rotor[{k}].{what}_speed", "rotors", f"rotor[{k}].{what}_speed")
                for k in range(1, N + 1) for what in ("axial", "edgewise")]
CONNECTIONS += [("rotors", f"rotor[{k}].{what}", "rigid_body", f"rotor[{k}].{what}") for k in range(1, N + 1)
                for what in ("thrust", "torque")]
RECORDED = {"rotors": [f"rotor[{k}].speed" for k in range(1, N + 1)] + ["battery_current", "battery_voltage",
                                                                       "esc_voltage", "state_of_charge",
                                                                       "charge_drawn"],
            "rigid_body": ["pitch", "yaw", "on_ground", "ground_speed"],
            "controller": ["x_setpoint", "y_setpoint", "altitude_setpoint", "yaw_setpoint"]}
# How close the loop's settled hover comes to Problem 1's: the last two seconds of the hover after the climb (six
# seconds after the climb ends, the altitude within 3 cm of the plan's and closing). Seen on the shipped package: the
# mean rotor speed 1.5e-5 and the pack current 5.2e-5 of themselves from Problem 1's (the residual of the settling:
# the vehicle still sinks back from the climb's overshoot, a few mm/s); held to about six times that.
HOVER_TOLERANCE = {"speed": 1e-4, "current": 3e-4}  # relative
HOVER_WINDOW = 2.0  # [s]: the end of the hover after the climb


def _settings(vehicle):
    """The components' parameters: the rotors fly the vehicle (its .ssv); the body and the controller its weight, its
    drag ([1] eq. (37)'s S, C_1, C_2 at the model's air density) and its hover (Problem 1's duty cycle and thrust per
    rotor, the rotor's torque per thrust, from the model)."""
    model = problems.Model(vehicle.all_parameters())
    inputs = {v.name: v.start for v in interface.INPUTS} | {"trim": True, "weight": vehicle.weight}
    hover = model.start({}, inputs)
    values = model.values
    density = flight.propulsion(values).density
    body = {"weight": vehicle.weight, "air_density": float(density), "frontal_area": values["vehicle.frontal_area"],
            "drag_c1": values["vehicle.drag_c1"], "drag_c2": values["vehicle.drag_c2"], "rotor_count": N}
    controller = {"weight": vehicle.weight, "rotor_count": N, "hover_throttle": float(hover["duty_cycle"]),
                  "hover_thrust": float(hover["thrust"]),
                  "torque_per_thrust": float(hover["torque"]) / float(hover["thrust"])}
    return body, controller


def write_package(rotors_fmu, dest=PACKAGE, vehicle_name=VEHICLE, plan_changes=None):
    """Write quadrotor.ssp at ``dest`` with ``rotors_fmu`` and the rigid-body and controller FMUs built now;
    ``plan_changes`` (controller parameters: another side, speed ...) replace the plan's defaults."""
    vehicle = load_vehicle(vehicle_name)
    if int(vehicle.all_parameters().get("vehicle.rotor_count", N)) != N:
        raise ValueError(f"{vehicle.key}: the 6-DOF example flies a quadrotor (vehicle.rotor_count = {N})")
    if vehicle.frontal_area_missing("the rigid body's drag"):
        raise ValueError(vehicle.frontal_area_missing("the rigid body's drag"))
    body, controller = _settings(vehicle)
    controller.update(plan_changes or {})
    text = (f"{vehicle.key}: take off, climb to 10 m, a square of 20 m sides at 4 m/s, a 90 degree turn, back to the "
            "start, land; the rotor-level FMU on a rigid body, flown by a cascaded flight controller")
    return write_example(dest, "quadrotor", text, vehicle, "rotors", rotors_fmu,
                         {"rigid_body": "RigidBody", "controller": "FlightController"},
                         {"rigid_body": body, "controller": controller}, CONNECTIONS, RECORDED, STOP_TIME, rotors=True)


def is_quadrotor(result):
    return "rigid_body.x" in result.dtype.names


def _trapezoid(distance, top, accel):
    """flightcontrol.c's profile: (its duration, the time at top speed) [s]."""
    ramp = top / accel
    if distance <= top * ramp:
        return 2 * math.sqrt(distance / accel), 0.0
    cruise = (distance - top * ramp) / top
    return 2 * ramp + cruise, cruise


def plan(p):
    """The controller's plan (flightcontrol.c: reference) as quasi-steady segments: [(action, duration [s], speed or
    rate [m/s])], each move's time at its top speed flown at that speed and its accelerations as hovers. ``p``: the
    controller's parameters."""
    def move(action, distance, top, sign=1.0):
        total, cruise = _trapezoid(distance, top, p["accel"])
        return [(action, cruise, sign * top), ("hover", total - cruise, 0.0)]

    segments = move("climb", p["cruise_altitude"], p["climb_rate"]) + [("hover", p["hover_time"], 0.0)]
    for leg in range(4):
        if leg == 3:
            segments.append(("hover", _trapezoid(abs(p["yaw_angle"]), p["yaw_rate_max"], p["yaw_accel"])[0]
                             + p["dwell_time"], 0.0))
        segments += move("cruise", p["side"], p["cruise_speed"]) + [("hover", p["dwell_time"], 0.0)]
    return segments + move("climb", p["cruise_altitude"], p["descent_rate"], -1.0)


def _element(ssd, name):
    return next(e for e in ssd.system.elements if e.name == name)


def controller_parameters(package):
    """The flight controller's parameters as the package sets them (its start values, then the package's)."""
    ssd = read_ssd(str(package))
    element = _element(ssd, "controller")
    with tempfile.TemporaryDirectory(prefix="mcquad_") as tmp:
        with zipfile.ZipFile(package) as z:
            z.extract(element.source, tmp)
        md = read_model_description(str(Path(tmp) / element.source))
    return {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"} | \
        {name: float(value) for name, value in bound_parameters(element).items()}


def package_vehicle(package):
    """The vehicle the package's rotors fly: the stem its parameter set (resources/rotors.ssv) is named after."""
    with zipfile.ZipFile(package) as z:
        return load_vehicle(ET.fromstring(z.read("resources/rotors.ssv")).get("name"))


def climbed_at(p):
    """When the plan's climb ends [s] (``p``: the controller's parameters)."""
    return p["takeoff_time"] + _trapezoid(p["cruise_altitude"], p["climb_rate"], p["accel"])[0]


def summary(result):
    """What the loop flew: its tracking of the plan, the energy and charge drawn, the landing. [SI units]"""
    t = result["time"]
    step = t[1] - t[0]
    flown = np.stack([result[f"rigid_body.{n}"] for n in ("x", "y", "altitude")])
    planned = np.stack([result[f"controller.{n}_setpoint"] for n in ("x", "y", "altitude")])
    error = np.linalg.norm(flown - planned, axis=0)
    airborne = ~result["rigid_body.on_ground"]
    power = result["rotors.battery_voltage"] * result["rotors.battery_current"]
    landed = np.flatnonzero(result["rigid_body.on_ground"] & (t > t[np.flatnonzero(airborne)[0]]))
    return {"max_tracking_error": float(np.max(error[airborne])), "mean_tracking_error": float(np.mean(error[airborne])),
            "max_altitude": float(np.max(flown[2])), "max_yaw": float(np.max(result["rigid_body.yaw"])),
            "energy": float(np.sum(power[:-1]) * step),  # [J], the rectangle rule of the FMUs' steps
            "charge_drawn": float(result["rotors.charge_drawn"][-1]),
            "final_state_of_charge": float(result["rotors.state_of_charge"][-1]),
            "took_off_at": float(t[np.flatnonzero(airborne)[0]]),
            "landed_at": float(t[landed[0]]) if landed.size else float("nan"),
            "landed_from_start": float(np.hypot(flown[0, -1], flown[1, -1]))}


def _hover_window(result, p):
    """The last HOVER_WINDOW seconds of the hover after the climb."""
    end = climbed_at(p) + p["hover_time"]
    return (result["time"] >= end - HOVER_WINDOW) & (result["time"] < end)


def checks(result, package, propulsion_fmu):
    """The loop against the rest of the project: its settled hover against Problem 1 through the propulsion FMU
    (``propulsion_fmu``) with the package's vehicle, and its energy against ``mission`` flying the same plan
    quasi-steadily. Returns {name: figures}."""
    from ..planning.mission import run_mission

    p = controller_parameters(package)
    vehicle = package_vehicle(package)
    with PropulsionFmu(vehicle.start_values(trim=True), propulsion_fmu) as fmu:
        hover = fmu.get(["motor_speed", "battery_current"])
    window = _hover_window(result, p)
    speeds = np.concatenate([result[f"rotors.rotor[{k}].speed"][window] for k in range(1, N + 1)])
    speed, current = float(np.mean(speeds)), float(np.mean(result["rotors.battery_current"][window]))
    segments = [{"name": f"{action} {i + 1}", "action": action, "duration": duration,
                 **({"rate": value} if action == "climb" else {"speed": value} if action == "cruise" else {})}
                for i, (action, duration, value) in enumerate(plan(p)) if duration > 0]
    mission = mission_from_dict({"name": "quadrotor.ssp's plan", "vehicle": vehicle.key, "step": 0.01,
                                 "segment": segments})
    flown = run_mission(mission, propulsion_fmu)
    quasi_steady = sum(s.energy for s in flown.segments) * 3600  # [J]
    airborne = _airborne_energy(result, p)
    by_action, start = {}, p["takeoff_time"]
    for segment, report in zip(segments, flown.segments):  # each segment's window of the loop's timeline
        loop = _airborne_energy(result, p, start, start + segment["duration"])
        shares = by_action.setdefault(segment["action"], [0.0, 0.0])
        shares[0] += loop
        shares[1] += report.energy * 3600
        start += segment["duration"]
    return {"hover": {"loop_speed": speed, "problem1_speed": hover["motor_speed"], "loop_current": current,
                      "problem1_current": hover["battery_current"],
                      "speed_difference": speed / hover["motor_speed"] - 1,
                      "current_difference": current / hover["battery_current"] - 1,
                      "within": abs(speed / hover["motor_speed"] - 1) <= HOVER_TOLERANCE["speed"]
                      and abs(current / hover["battery_current"] - 1) <= HOVER_TOLERANCE["current"]},
            "energy": {"loop": airborne, "mission": quasi_steady, "difference": airborne / quasi_steady - 1,
                       "mission_duration": sum(s.duration for s in flown.segments),
                       "by_action": {a: {"loop": x, "mission": y, "difference": x / y - 1}
                                     for a, (x, y) in by_action.items()}}}


def _airborne_energy(result, p, start=None, end=None):
    """The loop's energy over the plan's timeline (take-off to the end of the descent; or from start to end) [J]:
    what ``mission`` flies."""
    t = result["time"]
    start = p["takeoff_time"] if start is None else start
    end = p["takeoff_time"] + sum(duration for _, duration, _ in plan(p)) if end is None else end
    inside = (t >= start - 1e-9) & (t < end - 1e-9)
    power = result["rotors.battery_voltage"] * result["rotors.battery_current"]
    return float(np.sum(power[inside]) * (t[1] - t[0]))


def plot(result, path):
    """The track (plan and flight), the altitude, the rotors' speeds, the pack's voltage and state of charge."""
    from ..plots import plt, save

    t = result["time"]
    fig = plt.figure(figsize=(10, 8))
    track = fig.add_subplot(2, 2, 1)
    track.plot(result["controller.x_setpoint"], result["controller.y_setpoint"], "--", label="plan")
    track.plot(result["rigid_body.x"], result["rigid_body.y"], label="flown")
    track.set_xlabel("x [m]")
    track.set_ylabel("y [m]")
    track.set_aspect("equal")
    track.legend()
    altitude = fig.add_subplot(2, 2, 2)
    altitude.plot(t, result["controller.altitude_setpoint"], "--", label="plan")
    altitude.plot(t, result["rigid_body.altitude"], label="flown")
    altitude.set_ylabel("altitude [m]")
    altitude.legend()
    speeds = fig.add_subplot(2, 2, 3)
    for k in range(1, N + 1):
        speeds.plot(t, result[f"rotors.rotor[{k}].speed"], label=f"rotor {k}")
    speeds.set_ylabel("rotor speed [rpm]")
    speeds.set_xlabel("time [s]")
    speeds.legend()
    pack = fig.add_subplot(2, 2, 4)
    pack.plot(t, result["rotors.battery_voltage"], label="battery U_b")
    pack.plot(t, result["rotors.esc_voltage"], label="under load U_e")
    pack.set_xlabel("time [s]")
    pack.set_ylabel("pack voltage [V]")
    pack.legend(loc="lower left")
    soc = pack.twinx()
    soc.plot(t, result["rotors.state_of_charge"], color="C2")
    soc.set_ylabel("state of charge [1]")
    fig.suptitle("quadrotor.ssp: rotor-level FMU, rigid body, flight controller")
    return save(fig, path)
