"""The altitude-hold example: the propulsion FMU beside a vertical-dynamics FMU and an altitude controller, as an
SSP 1.0 package (``validation/systems/altitude_hold.ssp``), run by ``validation.ssp.master``.

``write_package`` builds the package; ``summary`` and ``plot`` say what a run of it did.
"""
from pathlib import Path

import numpy as np

from multicopter import problems

from ..readers.vehicles import load_vehicle
from . import write_example

ROOT = Path(__file__).resolve().parent.parent.parent
PACKAGE = ROOT / "validation" / "systems" / "altitude_hold.ssp"
VEHICLE = "table2"  # the paper's vehicle (Tables II-V)
STOP_TIME = 70.0  # [s]: take-off at 1 s, climb to 10 m at 1 m/s, 30 s hold, descent at 0.5 m/s: landed at about 61 s
# the connections: (from component, its output) -> (to component, its input)
CONNECTIONS = [("vertical", "altitude", "controller", "altitude"),
               ("vertical", "vertical_speed", "controller", "vertical_speed"),
               ("controller", "throttle", "propulsion", "throttle"),
               ("propulsion", "total_thrust", "vertical", "thrust")]
RECORDED = {"propulsion": ["battery_current", "battery_voltage", "state_of_charge", "total_thrust", "charge_drawn",
                           "throttle_saturated"],
            "vertical": ["altitude", "vertical_speed", "on_ground"],
            "controller": ["throttle", "altitude_setpoint", "clamped"]}


def write_package(propulsion_fmu, dest=PACKAGE, vehicle_name=VEHICLE):
    """Write the altitude-hold SSP package at ``dest``, with ``propulsion_fmu`` and the two small FMUs built now.

    ``SystemStructure.ssd`` holds the three components and their connections; ``resources/`` the three FMUs and the
    propulsion's parameter set ``resources/propulsion.ssv`` (``python -m validation parameters table2 --ssv``: the
    paper's vehicle); the SSD the other two components' parameters (the vehicle's weight, the controller's hover
    throttle: Problem 1's duty cycle for the vehicle, from the model).
    """
    vehicle = load_vehicle(vehicle_name)
    hover = problems.hover(problems.Model(vehicle.all_parameters()), vehicle.weight)
    hover_throttle = float(hover["hover_duty_cycle"]) / 100
    inline = {"propulsion": {"trim": False},  # throttle mode: the controller's throttle drives the chain
              "vertical": {"weight": vehicle.weight},
              "controller": {"hover_throttle": hover_throttle}}
    text = (f"{vehicle.key}: take off, climb to the controller's target altitude, hold it, descend and land; the "
            "propulsion FMU in throttle mode")
    return write_example(dest, "altitude_hold", text, vehicle, "propulsion", propulsion_fmu,
                         {"vertical": "VerticalDynamics", "controller": "AltitudeController"}, inline, CONNECTIONS,
                         RECORDED, STOP_TIME)


def summary(result, tolerance=0.5):
    """What the run did: hold error, settling time, energy, charge, landing. [SI units]"""
    t, z, r = result["time"], result["vertical.altitude"], result["controller.altitude_setpoint"]
    target = float(np.max(r))
    reached = np.flatnonzero(r >= target)  # the commanded hold
    hold_start, hold_end = t[reached[0]], t[reached[-1]]
    off = np.abs(z - target) > tolerance
    inside = (t >= hold_start) & (t <= hold_end)
    late = np.flatnonzero(off & inside)
    settled = hold_start if late.size == 0 else t[late[-1]] + (t[1] - t[0])
    step = t[1] - t[0]
    power = result["propulsion.battery_voltage"] * result["propulsion.battery_current"]
    energy = float(np.sum(power[:-1]) * step)  # the rectangle rule of the FMU's own Euler steps [J]
    return {"target_altitude": target, "hold_start": hold_start, "hold_end": hold_end,
            "settling_time": settled - hold_start,
            "hold_error": float(np.max(np.abs(z[(t >= settled) & (t <= hold_end)] - target))),
            "max_altitude": float(np.max(z)), "energy": energy,
            "charge_drawn": float(result["propulsion.charge_drawn"][-1]),
            "final_state_of_charge": float(result["propulsion.state_of_charge"][-1]),
            "landed_at": float(t[np.flatnonzero(result["vertical.on_ground"] & (t > hold_end))[0]])
            if np.any(result["vertical.on_ground"] & (t > hold_end)) else float("nan")}


def plot(result, path):
    """Altitude, throttle, battery current and state of charge over time."""
    from ..plots import plt, save

    t = result["time"]
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 8))
    axes[0].plot(t, result["controller.altitude_setpoint"], "--", label="commanded")
    axes[0].plot(t, result["vertical.altitude"], label="flown")
    axes[0].set_ylabel("altitude [m]")
    axes[0].legend()
    axes[1].plot(t, result["controller.throttle"])
    axes[1].set_ylabel("throttle [1]")
    axes[2].plot(t, result["propulsion.battery_current"])
    axes[2].set_ylabel("battery current [A]")
    axes[3].plot(t, result["propulsion.state_of_charge"])
    axes[3].set_ylabel("state of charge [1]")
    axes[3].set_xlabel("time [s]")
    fig.suptitle("altitude_hold.ssp: propulsion FMU, vertical dynamics, altitude controller")
    return save(fig, path)
