"""A flight log as the FMU's inputs: when the motors ran (the log's own record, else the measured current), the log
checked against its vehicle, the pitch from the tilt or the airspeed, the climb and the head wind; the replay
(``replay``) and the fits (``logfit``) fly every log through these."""
import numpy as np

from multicopter import airframe, atmosphere, constants, interface
from multicopter.constants import G

from .readers.log_record import MOTORS_ON_CURRENT, LogError

# A log's current and voltage as its vehicle can have them: the current at most CURRENT_FACTOR times the pack's rating
# (or the motors' ratings together, for a pack without one), the voltage within CELL_VOLTS a cell of the pack's cell
# count (a LiPo cell is 4.2 V full, 4.35 V for LiHV, and sags to about 3 V under load; 2.5 V is empty). Beyond them
# the column is in another unit: a log in mA gives a thousand times the current.
CURRENT_FACTOR = 3.0
CELL_VOLTS = (2.5, 4.5)  # [V]
PITCH_RANGE = (0.0, constants.PITCH_MAX)  # [rad]: the FMU's pitch input
CLIMB_RANGE = (-constants.CLIMB_RATE_MAX, constants.CLIMB_RATE_MAX)  # [m/s]: the FMU's climb_rate input


def motors_on(log):
    """Where the motors fly the vehicle: the log's ``airborne``, else the current above MOTORS_ON_CURRENT."""
    return log.airborne if log.airborne is not None else log.battery_current > MOTORS_ON_CURRENT


def unit_problem(log, parameters):
    """Why the log's battery current or voltage cannot be its vehicle's (``parameters``: its FMU parameters), naming
    the column and the unit it is likely in; None when both fit the pack."""
    p = {v.name: v.start for v in interface.PARAMETERS} | dict(parameters)
    ratings = [p["battery.capacity"] * constants.MAH / 3600 * p["battery.max_discharge_rate"],
               p["vehicle.rotor_count"] * p["motor.max_current"]]  # [A]
    rating = max(ratings)
    peak = float(np.max(np.abs(log.battery_current)))
    if rating > 0 and peak > CURRENT_FACTOR * rating:
        likely = " (in mA? a thousandth of it fits)" if peak / 1000 <= CURRENT_FACTOR * rating else ""
        return (f"{log.path}: battery_current reaches {peak:.4g} A, {peak / rating:.3g} times what the vehicle's pack "
                f"and motors are rated for ({rating:.4g} A): the column is in A{likely}")
    cells = p["battery.cell_count"]
    low, high = cells * CELL_VOLTS[0], cells * CELL_VOLTS[1]
    volts = float(np.median(log.battery_voltage))
    if not low <= volts <= high:
        likely = " (in mV? a thousandth of it fits)" if low <= volts / 1000 <= high else \
            " (a cell's voltage, not the pack's?)" if CELL_VOLTS[0] <= volts <= CELL_VOLTS[1] else ""
        return (f"{log.path}: battery_voltage is {volts:.4g} V (median), outside the {low:g} to {high:g} V of the "
                f"vehicle's {cells}-cell pack: the column is in V{likely}")
    return None


def fmu_inputs(log, weight, vehicle_parameters=None):
    """The FMU's inputs for every row of a log.

    Parameters
    ----------
    log : validation.readers.log_record.FlightLog
        The recording.
    weight : float
        Total weight G with the payload. [N]
    vehicle_parameters : dict, optional
        The vehicle's FMU parameters (frontal area, drag, conditions), for a log with an airspeed and no tilt.

    Returns
    -------
    dict
        FMU input name -> array over the rows: where the motors fly the vehicle, ``trim`` with the tilt as
        ``pitch`` (or the pitch of [1] eq. (37) at the airspeed), the vertical speed as ``climb_rate``, and the
        airspeed less the ground speed as ``head_wind`` (0 without both); elsewhere the motors are off:
        ``trim`` false at ``throttle`` 0, where the FMU draws the controller current only.

    Raises
    ------
    LogError
        Where the log's current or voltage cannot be the vehicle's (``unit_problem``).
    """
    problem = unit_problem(log, vehicle_parameters) if vehicle_parameters is not None else None
    if problem:
        raise LogError(problem)
    on = motors_on(log)
    n = len(log.time)
    if log.tilt is not None:
        pitch = log.tilt
    else:
        pitch = pitch_from_airspeed(log.airspeed, weight, vehicle_parameters or {})
    wind = (log.airspeed - log.ground_speed) if log.airspeed is not None and log.ground_speed is not None \
        else np.zeros(n)
    return {"trim": on, "throttle": np.zeros(n), "weight": np.full(n, float(weight)),
            "pitch": np.where(on, np.clip(pitch, *PITCH_RANGE), 0.0),
            "climb_rate": np.where(on, np.clip(log.vertical_speed, *CLIMB_RANGE), 0.0),
            "head_wind": np.where(on, wind, 0.0)}


def pitch_from_airspeed(airspeed, weight, parameters):
    """The pitch at which [1] eq. (37) gives the airspeed (the vehicle's frontal area and drag parameters)."""
    def value(name):
        return parameters.get(name, interface.BY_NAME[name].start)

    if "vehicle.frontal_area" not in parameters:  # no start value stands for a vehicle's own S
        raise LogError("the log has an airspeed and no tilt: its pitch is [1] eq. (37)'s at the airspeed, which needs "
                       "vehicle.frontal_area, and the vehicle file gives none")
    density = atmosphere.air_density(value("environment.altitude"), value("environment.temperature"))
    return airframe.pitch_for_speed(np.asarray(airspeed, float), weight, density, value("vehicle.frontal_area"),
                                    value("vehicle.drag_c1"), value("vehicle.drag_c2"))


def vehicle_weight(vehicle, payload):
    """The vehicle's weight with a payload [kg] (g as units.G). [N]"""
    return vehicle.weight + payload * G
