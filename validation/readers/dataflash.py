"""ArduPilot's DataFlash logs (``.bin``), read with pymavlink's ``DFReader``; into a ``FlightLog`` (README, "Flight
logs").

What is taken, each on the battery record's time line:

* the battery: ``BAT`` (by its ``Inst``/``Instance`` field; ``BAT2`` as instance 1 in the logs that write one
  message per pack), else ``CURR`` (``CURR2`` as instance 1) of older logs: ``Volt`` and ``Curr``;
* airborne: the land detector's events, ``EV`` ``NOT_LANDED`` (28) and ``LAND_COMPLETE`` (18), ``DISARMED`` (11)
  landed too (ArduPilot's ``LogEvent``, AP_Logger.h); without them, the current threshold of ``log_inputs``;
* the tilt from ``ATT`` ``Roll`` and ``Pitch``; the vertical and ground speed from the navigation filter (``XKF1``,
  ``NKF1`` or ``EKF1``, core 0: ``VN``, ``VE``, ``VD``), else ``GPS`` (``Spd``, ``VZ``); the altitude above home
  from ``CTUN`` ``Alt`` (else ``BARO`` ``Alt``); the static pressure from ``BARO`` ``Press`` (instance 0);
  the airspeed from ``ARSP`` ``Airspeed`` where logged;
* the rotors: ``ESC`` ``RPM`` of every instance (or ``ESC1``...``ESC8``), their mean.

Units come from the log's own unit records (``FMTU`` with ``UNIT`` and ``MULT``, written since about ArduPilot 3.6;
``UNITS`` lists the ones taken). A log without them is read as its firmware wrote it: floats in SI units, and the
integer fields whose scale the format does not carry (``LEGACY_SCALES``, ArduCopter 3.3's ``Log.cpp``) scaled.
``validation.log_inputs.unit_problem`` checks the current and voltage against the vehicle either way.
"""
import contextlib
import io
import os
import sys
from pathlib import Path

import numpy as np

from .log_record import (FlightLog, LogError, check_airborne, check_start, chosen_battery, held, on_time,
                         tilt_from_roll_pitch)

# The unit labels of ``UNIT`` records with the pymavlink prefixes of ``MULT`` (DFReader.MULT_TO_PREFIX): the factor to
# SI, by quantity.
UNITS = {"voltage": {"V": 1.0, "cV": 1e-2, "mV": 1e-3}, "current": {"A": 1.0, "cA": 1e-2, "mA": 1e-3},
         "angle": {"deg": 1.0, "cdeg": 1e-2}, "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
         "speed": {"m/s": 1.0, "cm/s": 1e-2}, "pressure": {"Pa": 1.0, "hPa": 100.0},
         "rotor speed": {"rpm": 1.0, "RPM": 1.0}, "time": {"s": 1.0, "ms": 1e-3, "µs": 1e-6, "us": 1e-6}}
# Integer fields of logs without unit records, as ArduCopter 3.3 wrote them (Log.cpp: voltage and current times 100,
# the climb rate in cm/s); float fields there are in SI units.
LEGACY_SCALES = {("CURR", "Volt"): 1e-2, ("CURR", "Curr"): 1e-2, ("CURR2", "Volt"): 1e-2, ("CURR2", "Curr"): 1e-2}
EV_NOT_LANDED, EV_LAND_COMPLETE, EV_DISARMED = 28, 18, 11
RPM = 2 * np.pi / 60  # [rad/s] per rpm
TYPES = ("BAT", "BAT2", "CURR", "CURR2", "EV", "ATT", "XKF1", "NKF1", "EKF1", "GPS", "CTUN", "BARO", "ARSP", "ESC",
         *(f"ESC{k}" for k in range(1, 9)))
TIME_FIELDS = (("TimeUS", 1e-6), ("TimeMS", 1e-3))


def read_dataflash(path, battery=None):
    """A FlightLog from an ArduPilot DataFlash log (module docstring).

    Parameters
    ----------
    path : path
        The ``.bin`` file.
    battery : int, optional
        The battery monitor's instance to take (default: the first that measures a current).

    Raises
    ------
    LogError
        Not a DataFlash log, no battery record (or not the instance asked for), a battery record with a gap or with
        no current, no attitude, a ground run: one line naming the file.
    """
    path = Path(path)
    messages, notes = _messages(path)
    flying, source = _land_detector(messages)
    time, voltage, current, which, more = _battery(path, messages, battery, flying)
    notes += more
    airborne = flying(time) if flying is not None else None
    notes.append(f"airborne: {source}")
    check_airborne(path, airborne, source)
    attitude = _need(path, messages, "ATT", "the attitude")
    roll = on_time(path, "ATT Roll", time, *_column(path, attitude, "Roll", "angle"))
    pitch = on_time(path, "ATT Pitch", time, *_column(path, attitude, "Pitch", "angle"))
    vertical, ground = _velocity(path, messages, time)
    altitude = _altitude(path, messages, time)
    pressure = _first_instance(messages.get("BARO", []))
    pressure = on_time(path, "BARO Press", time, *_column(path, pressure, "Press", "pressure")) if pressure else None
    airspeed = _first_instance(messages.get("ARSP", []))
    airspeed = on_time(path, "ARSP Airspeed", time, *_column(path, airspeed, "Airspeed", "speed")) if airspeed \
        else None
    rotor_speed = _rotor_speed(path, messages, time)
    if vertical is None:
        vertical = np.gradient(altitude, time)
        notes.append("vertical speed: the altitude's rate (no navigation filter or GPS velocity)")
    notes.insert(0, f"battery: {which}")
    return FlightLog(path=str(path), time=time, battery_voltage=voltage, battery_current=current,
                     vertical_speed=vertical, tilt=tilt_from_roll_pitch(np.radians(roll), np.radians(pitch)),
                     airspeed=airspeed, ground_speed=ground, altitude=altitude, airborne=airborne,
                     rotor_speed=rotor_speed, pressure=pressure, altitude_above_sea_level=False,
                     notes=tuple(notes))


MAGIC = bytes([0xA3, 0x95, 0x80])  # a DataFlash log's first record: the header and the FMT type


@contextlib.contextmanager
def _quiet():
    """Standard output to nowhere, at the descriptor: pymavlink's indexer prints each bad header it skips."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            with contextlib.redirect_stdout(io.StringIO()):
                yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _messages(path):
    """The messages of TYPES by type, and a note where the file ends mid-record."""
    from pymavlink import DFReader

    check_start(path, MAGIC, "an ArduPilot DataFlash log")
    try:
        with _quiet():
            log = DFReader.DFReader_binary(str(path), zero_time_base=True)
            if not any(f.name in TYPES for f in log.formats.values()):
                raise LogError(f"{path}: not an ArduPilot DataFlash log (no FMT record describes a battery, attitude "
                               f"or event message)")
            messages, last = {"EV": []}, float("nan")
            while (m := log.recv_match(type=list(TYPES))) is not None:
                stamp = _stamp(m)
                last = stamp if stamp is not None else last
                if m.get_type() == "EV":  # before 3.4 an event has no time stamp: the record's before it
                    messages["EV"].append((last, int(m.Id)))
                else:
                    messages.setdefault(m.get_type(), []).append(m)
            # where the last record the index found ends: past the file's end where the log was cut mid-record
            ends = max((o[-1] + log.formats[t].len for t, o in enumerate(log.offsets) if o and t in log.formats),
                       default=len(MAGIC))
            size = log.data_len
    except LogError:
        raise
    except Exception as exc:  # pymavlink raises what its parsing meets; the user gets the file and the reason
        raise LogError(f"{path}: not a readable DataFlash log ({type(exc).__name__}: {exc})") from None
    notes = [f"the log ends mid-record (its last record needs {ends - size} bytes more than the file has): read up "
             f"to the last whole record"] if ends > size else \
        [f"the log ends mid-record ({size - ends} bytes after its last whole record): read up to that record"] \
        if ends < size else []
    return messages, notes


def _stamp(m):
    """A record's time [s], or None where its format has no time stamp."""
    return next((getattr(m, f) * scale for f, scale in TIME_FIELDS if f in m.fmt.columns), None)


def _need(path, messages, kind, what):
    if not messages.get(kind):
        raise LogError(f"{path}: no {kind} record: {what} is required")
    return messages[kind]


def _scale(path, m, field, quantity):
    """The factor from a field's logged value (pymavlink applies the format's own multiplier) to SI."""
    unit = m.fmt.get_unit(field) if m.fmt.units is not None else None
    if unit is None or unit == "":
        return LEGACY_SCALES.get((m.fmt.name, field), 1.0) if unit is None else 1.0
    try:
        return UNITS[quantity][unit]
    except KeyError:
        raise LogError(f"{path}: {m.fmt.name}.{field} is in {unit!r}, not a unit of {quantity} this reader knows "
                       f"({', '.join(UNITS[quantity])})") from None


def _column(path, msgs, field, quantity):
    """(time [s], values in SI) of one field over messages of one type."""
    first = msgs[0]
    if field not in first.fmt.columns:
        raise LogError(f"{path}: {first.fmt.name} has no field {field} (its fields: {', '.join(first.fmt.columns)})")
    stamp = next(((f, s) for f, s in TIME_FIELDS if f in first.fmt.columns), None)
    if stamp is None:
        raise LogError(f"{path}: {first.fmt.name} has no time stamp (TimeUS or TimeMS)")
    values = np.array([getattr(m, field) for m in msgs], dtype=float) * _scale(path, first, field, quantity)
    return np.array([getattr(m, stamp[0]) for m in msgs], dtype=float) * stamp[1], values


def _instance(m):
    for name in ("Inst", "Instance", "I", "C", "Core"):
        if name in m.fmt.columns:
            return int(getattr(m, name))
    return 0


def _first_instance(msgs):
    return [m for m in msgs if _instance(m) == 0]


def _battery(path, messages, asked, flying):
    """The battery record: (time, voltage, current, which, notes) of ``log_record.chosen_battery``."""
    packs = {}
    for kind, base in (("BAT", 0), ("BAT2", 1), ("CURR", 0), ("CURR2", 1)):
        if kind.startswith("CURR") and any(v[0].startswith("BAT") for v in packs.values()):
            break
        for m in messages.get(kind, []):
            packs.setdefault(base + _instance(m), (kind, []))[1].append(m)

    def samples(msgs):
        return lambda: (*_column(path, msgs, "Volt", "voltage"), _column(path, msgs, "Curr", "current")[1])
    return chosen_battery(path, {k: (f"{kind} instance {k}", samples(msgs)) for k, (kind, msgs) in packs.items()},
                          asked, flying, "BAT or CURR")


def _land_detector(messages):
    """(airborne as a function of time, its source): the land detector's events, or None where the log has none."""
    flying = sorted((t, i == EV_NOT_LANDED) for t, i in messages["EV"]
                    if i in (EV_NOT_LANDED, EV_LAND_COMPLETE, EV_DISARMED) and t == t)
    if not any(state for _, state in flying):
        return None, ("the battery current above log_inputs.MOTORS_ON_CURRENT (the log has no EV NOT_LANDED event "
                      "of the land detector)")
    t, state = np.array([t for t, _ in flying]), np.array([s for _, s in flying])
    return (lambda time: held(time, t, state, False)), \
        "EV NOT_LANDED / LAND_COMPLETE (the autopilot's land detector)"


def _velocity(path, messages, time):
    """(vertical speed up, ground speed) [m/s] from the navigation filter's core 0, else GPS; (None, None)."""
    for kind in ("XKF1", "NKF1", "EKF1"):
        msgs = _first_instance(messages.get(kind, []))
        if msgs and all(f in msgs[0].fmt.columns for f in ("VN", "VE", "VD")):
            n, e, d = (on_time(path, f"{kind} {f}", time, *_column(path, msgs, f, "speed")) for f in ("VN", "VE", "VD"))
            return -d, np.hypot(n, e)
    gps = _first_instance(messages.get("GPS", []))
    if gps and all(f in gps[0].fmt.columns for f in ("Spd", "VZ")):
        return (-on_time(path, "GPS VZ", time, *_column(path, gps, "VZ", "speed")),
                on_time(path, "GPS Spd", time, *_column(path, gps, "Spd", "speed")))
    return None, None


def _altitude(path, messages, time):
    """The altitude above home [m]: CTUN Alt, else BARO Alt."""
    for kind in ("CTUN", "BARO"):
        msgs = _first_instance(messages.get(kind, []))
        if msgs and "Alt" in msgs[0].fmt.columns:
            return on_time(path, f"{kind} Alt", time, *_column(path, msgs, "Alt", "length"))
    raise LogError(f"{path}: no CTUN or BARO record: the altitude is required")


def _rotor_speed(path, messages, time):
    """The mean of the ESCs' reported speeds [rad/s], or None."""
    motors = {}
    for m in messages.get("ESC", []):
        motors.setdefault(_instance(m), []).append(m)
    for k in range(1, 9):
        if messages.get(f"ESC{k}"):
            motors.setdefault(k - 1, messages[f"ESC{k}"])
    if not motors:
        return None
    speeds = [on_time(path, f"{msgs[0].fmt.name} {k} RPM", time, *_column(path, msgs, "RPM", "rotor speed"))
              for k, msgs in sorted(motors.items())]
    return np.mean(speeds, axis=0) * RPM
