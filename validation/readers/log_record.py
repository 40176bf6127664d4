"""A flight log as every reader gives it (``FlightLog``, in SI units, one element per row), the error every reader
raises (``LogError``), and the parsing the CSV forms share (``read_columns``, ``check_time``). Each form has its
reader (``cmu_dataset``, ``plain_csv``, ``dataflash``, ``ulog``); ``flightlog.read_log`` picks the one a file needs. An
autopilot's log records each quantity at its own rate: ``on_time`` and ``held`` put them on the battery record's time
line, which ``battery_record`` checks."""
import csv
import gzip
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np


class LogError(ValueError):
    """A log that cannot be replayed: the message names the file, and the row and column where there is one."""


@dataclass(frozen=True)
class FlightLog:
    """One recording, in SI units, one element per row.

    ``tilt`` [rad], ``airspeed``, ``ground_speed`` [m/s], ``altitude`` [m], ``airborne``, ``rotor_speed`` and
    ``pressure`` are None where the log has no such column (where it has no ``airborne``,
    ``validation.log_inputs.motors_on`` says when the motors ran). ``notes`` says what a reader chose or left out
    (the battery instance, the source of ``airborne``, a record cut short), one line each.
    """

    path: str
    time: np.ndarray  # [s]
    battery_voltage: np.ndarray  # [V]
    battery_current: np.ndarray  # [A], positive: discharge
    vertical_speed: np.ndarray  # [m/s], up
    tilt: np.ndarray = None  # [rad]: the angle between the body's z axis and the vertical
    airspeed: np.ndarray = None  # [m/s]
    ground_speed: np.ndarray = None  # [m/s], horizontal
    altitude: np.ndarray = None  # [m]
    airborne: np.ndarray = None  # bool
    rotor_speed: np.ndarray = None  # [rad/s]: the mean of the motors' speeds as their ESCs report them
    pressure: np.ndarray = None  # [Pa]: the static pressure (the barometer's)
    altitude_above_sea_level: bool = True  # False: ``altitude`` is above the take-off point (an autopilot's)
    notes: tuple = ()

    def measured_power(self):
        """Battery voltage times current, at the pack's terminals. [W]"""
        return self.battery_voltage * self.battery_current


def open_text(path):
    """A log file's text (a .gz decompressed); LogError where it is none."""
    path = Path(path)
    raw = path.read_bytes()
    if path.suffix == ".gz":
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError) as exc:
            raise LogError(f"{path}: not a gzip file: {exc}") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise LogError(f"{path}: not a text CSV file: {exc}") from None


def read_columns(path, required=(), either=(), text=None):
    """The numeric columns of a CSV file, by header name, as float64 arrays.

    Parameters
    ----------
    path : path
        A ``.csv`` or ``.csv.gz`` file with a header row.
    required : tuple of str
        Columns that must be there.
    either : tuple of tuple of str
        Groups of which at least one column must be there.
    text : str, optional
        The file's text, already read.

    Raises
    ------
    LogError
        An empty file, a missing column, a row of the wrong length, a value that is not a finite number (a NaN
        row): naming the file, the row (counted from 1 after the header, with its line) and the column.
    """
    text = open_text(path) if text is None else text
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or not any(cell.strip() for cell in rows[0]):
        raise LogError(f"{path}: empty file: a header row and data rows are required")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in required if c not in header]
    missing += [" or ".join(group) for group in either if not any(c in header for c in group)]
    if missing:
        raise LogError(f"{path}: missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                       f"(the header has: {', '.join(header)})")
    data = [r for r in rows[1:] if any(cell.strip() for cell in r)]
    if len(data) < 2:
        raise LogError(f"{path}: {'no data rows' if not data else 'one data row'} after the header: a replay needs "
                       f"two at least")
    values = np.empty((len(data), len(header)))
    k = 0
    for row_number, row in enumerate(rows[1:], start=1):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise LogError(f"{path}: row {row_number} (line {row_number + 1}): {len(row)} fields, the header has "
                           f"{len(header)}")
        for j, cell in enumerate(row):
            try:
                x = float(cell)
            except ValueError:
                x = math.nan
            if not math.isfinite(x):
                raise LogError(f"{path}: row {row_number} (line {row_number + 1}), column {header[j]}: "
                               f"{cell.strip()!r} is not a finite number")
            values[k, j] = x
        k += 1
    columns = {name: values[:, j] for j, name in enumerate(header)}
    if "time" in columns:
        check_time(path, columns["time"])
    return columns


def check_time(path, time):
    """The time must rise from row to row: the FMU steps from one row to the next."""
    bad = np.flatnonzero(np.diff(time) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise LogError(f"{path}: row {k + 1}, column time: {float(time[k])!r} s after {float(time[k - 1])!r} s at "
                       f"row {k}: the time "
                       f"must rise from row to row")


# The dataset records no arming state. Its current sensor reads under 1 A with the motors off, 3-5 A with them idling
# on the ground just after a touchdown, and about 20 A in a hover: the motors are taken as flying the vehicle where
# the measured current exceeds this, in a log with no land detector (README, "Flight logs": the one thing the replay
# takes from the measured current).
MOTORS_ON_CURRENT = 5.0  # [A]
# A battery record's samples may come unevenly; a gap longer than GAP_FACTOR times their median interval (and
# GAP_MIN at least) leaves the energy over it unknown. The replay takes the continuous part of the record that holds
# all of the flight (the rest left out, said in the notes); a gap while airborne leaves the log out.
GAP_FACTOR = 5.0
GAP_MIN = 1.0  # [s]


def battery_record(path, what, time, voltage, current, flying=None):
    """A battery record as the replay takes it: drop-outs (non-finite samples) left out, the time rising, a current
    measured, and the continuous part that holds the flight.

    ``flying(time)`` says where the vehicle is airborne (default: the current above MOTORS_ON_CURRENT). Returns
    (time [s], voltage [V], current [A], notes); LogError naming ``what`` where the log cannot be replayed.
    """
    time, voltage, current = (np.asarray(x, dtype=float) for x in (time, voltage, current))
    good = np.isfinite(time) & np.isfinite(voltage) & np.isfinite(current)
    notes = []
    if not np.all(good):
        notes.append(f"{what}: {int(np.sum(~good))} of {len(good)} samples not finite (drop-outs), left out")
    order = np.argsort(time[good], kind="stable")
    time, voltage, current = time[good][order], voltage[good][order], current[good][order]
    keep = np.concatenate([[True], np.diff(time) > 0]) if len(time) else np.zeros(0, bool)  # a repeated stamp: once
    time, voltage, current = time[keep], voltage[keep], current[keep]
    if len(time) < 2:
        raise LogError(f"{path}: {what}: {len(time)} usable sample{'s' if len(time) != 1 else ''}: a replay needs "
                       f"two at least")
    if not np.any(np.abs(current) > NO_CURRENT):
        raise LogError(f"{path}: {what}: no battery current (|current| <= {NO_CURRENT:g} A throughout: a monitor of "
                       f"the voltage only?): the replay compares the energy, which needs the current")
    step = np.diff(time)
    typical = float(np.median(step))
    allowed = max(GAP_MIN, GAP_FACTOR * typical)
    gaps = np.flatnonzero(step > allowed)
    if not gaps.size:
        return time, voltage, current, notes
    part = np.concatenate([[0], np.cumsum(step > allowed)])  # the continuous part of each sample
    airborne = flying(time) if flying is not None else current > MOTORS_ON_CURRENT
    parts = np.unique(part[airborne])
    if len(parts) > 1:
        k = gaps[np.searchsorted(gaps, np.flatnonzero(airborne)[0])]
        raise LogError(f"{path}: {what} has a gap of {step[k]:.1f} s at {time[k] - time[0]:.1f} s while airborne "
                       f"(its samples come every {typical:.2g} s; a gap is over {allowed:.2g} s): the energy over "
                       f"it is unknown, so the log is left out")
    chosen = part == (parts[0] if len(parts) else np.argmax(np.bincount(part)))
    described = ", ".join(f"{step[k]:.1f} s at {time[k] - time[0]:.1f} s" for k in gaps)
    notes.append(f"{what}: gap{'s' if len(gaps) > 1 else ''} of {described} (samples every {typical:.2g} s); "
                 f"replayed {time[chosen][0] - time[0]:.1f} to {time[chosen][-1] - time[0]:.1f} s, the continuous "
                 f"part that holds the flight ({int(np.sum(~chosen))} samples outside it left out)")
    return time[chosen], voltage[chosen], current[chosen], notes


NO_CURRENT = 0.01  # [A]: a current monitor's reading where there is none


def on_time(path, what, time, source_time, values):
    """A signal's samples (``source_time`` [s], ``values``) on the time line ``time``, linearly interpolated;
    drop-outs (non-finite samples) left out. LogError where fewer than two samples are usable."""
    source_time, values = np.asarray(source_time, dtype=float), np.asarray(values, dtype=float)
    good = np.isfinite(source_time) & np.isfinite(values)
    if np.sum(good) < 2:
        raise LogError(f"{path}: {what}: {int(np.sum(good))} usable samples: two at least are needed")
    order = np.argsort(source_time[good], kind="stable")
    return np.interp(time, source_time[good][order], values[good][order])


def held(time, event_time, state, initial):
    """A state set at events (``event_time`` [s], rising, ``state``), held until the next one: its value at ``time``
    (``initial`` before the first)."""
    k = np.searchsorted(np.asarray(event_time, dtype=float), time, side="right") - 1
    return np.where(k >= 0, np.asarray(state)[np.maximum(k, 0)], initial) if len(event_time) else \
        np.full(len(time), initial)


def tilt_from_roll_pitch(roll, pitch):
    """The angle between the body's z axis and the vertical from Euler roll and pitch [rad]: cos = cos(phi) cos(theta).
    [rad]"""
    return np.arccos(np.clip(np.cos(roll) * np.cos(pitch), -1.0, 1.0))


def check_airborne(path, airborne, source):
    """A log whose land detector never says airborne is a ground run, which the model does not describe."""
    if airborne is not None and not np.any(airborne):
        raise LogError(f"{path}: never airborne ({source} says landed throughout): a ground run, which the model does "
                       f"not describe")


def check_start(path, magic, form):
    """LogError unless the file starts with its form's first bytes (``form``: "an ArduPilot DataFlash log")."""
    with open(path, "rb") as f:
        start = f.read(len(magic))
    if start != magic:
        raise LogError(f"{path}: not {form} (it starts with {start.hex(' ') or 'nothing'}, such a file with "
                       f"{magic.hex(' ')})")


def chosen_battery(path, packs, asked, flying, records):
    """The battery record of the instance asked for, else of the first that measures a current.

    ``packs``: {instance: (its name, a function giving its (time [s], voltage [V], current [A]))}. Returns (time,
    voltage, current, which: the instance and the others to be had, notes) of ``battery_record``; ``records``: the
    form's battery records, named where the log has none.
    """
    if not packs:
        raise LogError(f"{path}: no battery record ({records}): the replay needs the battery's voltage and current")
    if asked is not None and asked not in packs:
        raise LogError(f"{path}: battery instance {asked} is not in the log (it has {', '.join(map(str, packs))})")
    order = [asked] if asked is not None else sorted(packs)
    for k in order:
        what, samples = packs[k]
        try:
            time, voltage, current, notes = battery_record(path, what, *samples(), flying)
        except LogError as exc:
            unmeasured = "no battery current" in str(exc) or "usable sample" in str(exc)
            if asked is not None or k == order[-1] or not unmeasured:
                raise
            continue
        which = f"{what} (of {len(packs)}: {', '.join(map(str, sorted(packs)))}; --battery N takes another)" \
            if len(packs) > 1 else what
        return time, voltage, current, which, notes
