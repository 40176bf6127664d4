"""A flight log as every reader gives it (``FlightLog``, in SI units, one element per row), the error every reader
raises (``LogError``), and the parsing the CSV forms share (``read_columns``, ``check_time``). Each form has its
reader (``cmu_dataset``, ``plain_csv``); ``flightlog.read_log`` picks the one a file needs."""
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

    ``tilt`` [rad], ``airspeed``, ``ground_speed`` [m/s], ``altitude`` [m] and ``airborne`` are None where the log
    has no such column (where it has no ``airborne``, ``validation.log_inputs.motors_on`` says when the motors ran).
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
