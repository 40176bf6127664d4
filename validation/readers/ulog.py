"""PX4's ULog logs (``.ulg``), read with pyulog; into a ``FlightLog`` (README, "Flight logs").

What is taken, each on the battery record's time line (``timestamp`` [us] of each topic):

* the battery: ``battery_status`` (its instance by the topic's multi-instance index), ``voltage_v`` and
  ``current_a`` (PX4 writes -1 where the current is not measured: such samples are drop-outs);
* airborne: ``vehicle_land_detected`` ``landed`` (the autopilot's land detector); without it, the current threshold
  of ``log_inputs``;
* the tilt from ``vehicle_attitude`` ``q[0..3]`` (w, x, y, z; body to NED); the altitude, vertical and ground
  speed from ``vehicle_local_position`` (``z``, ``vz``, ``vx``, ``vy``; NED, so up is -z); the static pressure from
  ``vehicle_air_data`` ``baro_pressure_pa``; the airspeed from ``airspeed_validated`` ``true_airspeed_m_s`` where
  logged;
* the rotors: ``esc_status`` ``esc[k].esc_rpm`` for k below ``esc_count``, their mean.

ULog's message formats carry no units: uORB names each field by its unit (``_v``, ``_a``, ``_m_s``, ``_pa``), and
the fields read here are the ones of those names (an older log that names them otherwise is refused, naming the
field). ``validation.log_inputs.unit_problem`` checks the current and voltage against the vehicle.
"""
from pathlib import Path

import numpy as np

from .log_record import FlightLog, LogError, check_airborne, check_start, chosen_battery, held, on_time

MAGIC = b"ULog\x01\x12\x35"  # a ULog file's first bytes
RPM = 2 * np.pi / 60  # [rad/s] per rpm
TOPICS = ("battery_status", "vehicle_land_detected", "vehicle_attitude", "vehicle_local_position",
          "vehicle_air_data", "airspeed_validated", "esc_status")


def read_ulog(path, battery=None):
    """A FlightLog from a PX4 ULog file (module docstring).

    Parameters
    ----------
    path : path
        The ``.ulg`` file.
    battery : int, optional
        The ``battery_status`` instance to take (default: the first that measures a current).

    Raises
    ------
    LogError
        Not a ULog file, no battery record (or not the instance asked for), a battery record with a gap or with no
        current, no attitude or local position, a ground run: one line naming the file.
    """
    path = Path(path)
    topics, notes = _topics(path)
    flying, source = _land_detector(topics)
    time, voltage, current, which, more = _battery(path, topics, battery, flying)
    notes += more
    airborne = flying(time) if flying is not None else None
    check_airborne(path, airborne, source)
    w, x, y, z = (on_time(path, f"vehicle_attitude q[{k}]", time, *_field(path, topics, "vehicle_attitude", f"q[{k}]"))
                  for k in range(4))
    norm = w * w + x * x + y * y + z * z
    tilt = np.arccos(np.clip(1 - 2 * (x * x + y * y) / np.where(norm > 0, norm, 1.0), -1.0, 1.0))
    position = {f: on_time(path, f"vehicle_local_position {f}", time,
                           *_field(path, topics, "vehicle_local_position", f)) for f in ("z", "vz", "vx", "vy")}
    pressure = on_time(path, "vehicle_air_data baro_pressure_pa", time,
                       *_field(path, topics, "vehicle_air_data", "baro_pressure_pa")) \
        if "vehicle_air_data" in topics else None
    airspeed = on_time(path, "airspeed_validated true_airspeed_m_s", time,
                       *_field(path, topics, "airspeed_validated", "true_airspeed_m_s")) \
        if "airspeed_validated" in topics else None
    return FlightLog(path=str(path), time=time, battery_voltage=voltage, battery_current=current,
                     vertical_speed=-position["vz"], tilt=tilt, airspeed=airspeed,
                     ground_speed=np.hypot(position["vx"], position["vy"]), altitude=-position["z"],
                     airborne=airborne, rotor_speed=_rotor_speed(path, topics, time), pressure=pressure,
                     altitude_above_sea_level=False,
                     notes=(f"battery: {which}", *notes, f"airborne: {source}"))


def _topics(path):
    """{topic: {instance: data}} of TOPICS, and a note where pyulog found the file damaged."""
    from pyulog import ULog

    check_start(path, MAGIC, "a PX4 ULog file")
    try:
        ulog = ULog(str(path), list(TOPICS))
    except Exception as exc:  # pyulog raises what its parsing meets; the user gets the file and the reason
        raise LogError(f"{path}: not a readable ULog file ({type(exc).__name__}: {exc})") from None
    topics = {}
    for d in ulog.data_list:
        topics.setdefault(d.name, {})[d.multi_id] = d.data
    notes = ["pyulog found the file damaged (cut short or corrupt): read what it could"] \
        if getattr(ulog, "file_corruption", False) else []
    return topics, notes


def _field(path, topics, topic, field, instance=None):
    """(time [s], values) of one field of a topic (its first instance unless given)."""
    if topic not in topics:
        raise LogError(f"{path}: no {topic} topic: {field} is required")
    data = topics[topic][min(topics[topic]) if instance is None else instance]
    if field not in data:
        raise LogError(f"{path}: {topic} has no field {field} (its fields: {', '.join(sorted(data))})")
    return data["timestamp"].astype(float) * 1e-6, data[field].astype(float)


def _battery(path, topics, asked, flying):
    """The battery record: (time, voltage, current, which, notes) of ``log_record.chosen_battery``."""
    def samples(k):
        def read():
            t, volt = _field(path, topics, "battery_status", "voltage_v", k)
            current = _field(path, topics, "battery_status", "current_a", k)[1]
            return t, volt, np.where(current == -1, np.nan, current)  # PX4 writes -1 where it measures no current
        return read
    return chosen_battery(path, {k: (f"battery_status instance {k}", samples(k))
                                 for k in topics.get("battery_status", {})}, asked, flying, "battery_status")


def _land_detector(topics):
    """(airborne as a function of time, its source), or (None, why) without vehicle_land_detected."""
    if "vehicle_land_detected" not in topics:
        return None, ("the battery current above log_inputs.MOTORS_ON_CURRENT (the log has no vehicle_land_detected "
                      "topic)")
    data = topics["vehicle_land_detected"][min(topics["vehicle_land_detected"])]
    t = data["timestamp"].astype(float) * 1e-6
    state = data["landed"] == 0
    return (lambda time: held(time, t, state, False)), "vehicle_land_detected landed (the autopilot's land detector)"


def _rotor_speed(path, topics, time):
    """The mean of the ESCs' reported speeds [rad/s], or None."""
    if "esc_status" not in topics:
        return None
    data = topics["esc_status"][min(topics["esc_status"])]
    count = int(np.max(data["esc_count"])) if "esc_count" in data else 0
    speeds = [on_time(path, f"esc_status esc[{k}].esc_rpm", time, *_field(path, topics, "esc_status",
                                                                         f"esc[{k}].esc_rpm"))
              for k in range(count)]
    return np.mean(speeds, axis=0) * RPM if speeds else None
