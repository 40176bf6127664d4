"""Flight logs: read a recording, check it, and turn it into the FMU's inputs on the recording's own time line.

Two forms are read (README, "Flight logs"):

* the CMU Matrice 100 dataset's (Rodrigues et al. 2021): ``time, wind_speed, wind_angle, battery_voltage,
  battery_current, position_x/y/z, orientation_x/y/z/w, velocity_x/y/z, angular_*, linear_acceleration_*``,
  ``.csv`` or ``.csv.gz``;
* a plain CSV for logs from elsewhere: ``time`` [s], ``battery_voltage`` [V], ``battery_current`` [A], one of
  ``vertical_speed`` [m/s, up] or ``altitude`` [m], one of ``tilt`` [deg; its magnitude, so a signed pitch angle
  will do] or ``airspeed`` [m/s], and optionally
  ``airborne`` [0 or 1], ``ground_speed`` [m/s] (with ``airspeed``: the head wind), ``airspeed`` and ``altitude``.

Every problem with a log is a :class:`LogError` naming the file, the row and the column.
"""
import csv
import gzip
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from multicopter import airframe, atmosphere, interface
from multicopter.interface import BY_NAME, G

DATASET_COLUMNS = ("time", "wind_speed", "wind_angle", "battery_voltage", "battery_current", "position_z",
                   "orientation_x", "orientation_y", "orientation_z", "orientation_w", "velocity_x", "velocity_y",
                   "velocity_z")
PLAIN_REQUIRED = ("time", "battery_voltage", "battery_current")
PLAIN_EITHER = (("vertical_speed", "altitude"), ("tilt", "airspeed"))
PLAIN_OPTIONAL = ("airborne", "ground_speed")
# The dataset records no arming state. Its current sensor reads under 1 A with the motors off, 3-5 A with them idling
# on the ground just after a touchdown, and about 20 A in a hover: the motors are taken as flying the vehicle where
# the measured current exceeds this (README, "Flight logs": the one thing the replay takes from the measured current).
MOTORS_ON_CURRENT = 5.0  # [A]
# A log's current and voltage as its vehicle can have them: the current at most CURRENT_FACTOR times the pack's rating
# (or the motors' ratings together, for a pack without one), the voltage within CELL_VOLTS a cell of the pack's cell
# count (a LiPo cell is 4.2 V full, 4.35 V for LiHV, and sags to about 3 V under load; 2.5 V is empty). Beyond them
# the column is in another unit: a log in mA gives a thousand times the current.
CURRENT_FACTOR = 3.0
CELL_VOLTS = (2.5, 4.5)  # [V]
PITCH_RANGE = (0.0, interface.PITCH_MAX)  # [rad]: the FMU's pitch input
CLIMB_RANGE = (-interface.CLIMB_RATE_MAX, interface.CLIMB_RATE_MAX)  # [m/s]: the FMU's climb_rate input


class LogError(ValueError):
    """A log that cannot be replayed: the message names the file, and the row and column where there is one."""


@dataclass(frozen=True)
class FlightLog:
    """One recording, in SI units, one element per row.

    ``tilt`` [rad], ``airspeed``, ``ground_speed`` [m/s], ``altitude`` [m] and ``airborne`` are None where the log
    has no such column; ``airborne`` None: the motors run where the current exceeds ``MOTORS_ON_CURRENT``.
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

    def motors_on(self):
        """Where the motors fly the vehicle: the log's ``airborne``, else the current above MOTORS_ON_CURRENT."""
        return self.airborne if self.airborne is not None else self.battery_current > MOTORS_ON_CURRENT

    def measured_power(self):
        """Battery voltage times current, at the pack's terminals. [W]"""
        return self.battery_voltage * self.battery_current


def _open_text(path):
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
    text = _open_text(path) if text is None else text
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


def read_dataset_csv(path):
    """A recording in the CMU dataset's form, its columns as float64 arrays (``DATASET_COLUMNS`` at least)."""
    return read_columns(path, required=DATASET_COLUMNS)


def from_dataset(columns, path):
    """A FlightLog from the dataset's columns: tilt and vertical speed from the attitude quaternion and the
    body-frame velocity, the anemometer's reading as the airspeed.

    Notes
    -----
    ``velocity_*`` are in the body frame: rotated to the world by the attitude quaternion (body to world) they match
    the GNSS track (``../shared`` README; the vertical to correlation 0.95 with the altitude's rate). The anemometer
    on the vehicle reads the airflow relative to it, its own motion included: that is the airspeed.
    """
    x, y, z, w = (columns[f"orientation_{a}"] for a in "xyzw")
    norm = x * x + y * y + z * z + w * w
    bad = np.flatnonzero(~(norm > 0))
    if bad.size:
        raise LogError(f"{path}: row {int(bad[0]) + 1}, columns orientation_x/y/z/w: a zero quaternion is no attitude")
    # The world z row of the rotation matrix of the unit quaternion (body to world).
    r31, r32, r33 = 2 * (x * z - w * y) / norm, 2 * (y * z + w * x) / norm, 1 - 2 * (x * x + y * y) / norm
    v = np.stack([columns["velocity_x"], columns["velocity_y"], columns["velocity_z"]])
    vertical = r31 * v[0] + r32 * v[1] + r33 * v[2]
    horizontal = np.sqrt(np.maximum((v ** 2).sum(axis=0) - vertical ** 2, 0.0))
    return FlightLog(path=str(path), time=columns["time"], battery_voltage=columns["battery_voltage"],
                     battery_current=columns["battery_current"], vertical_speed=vertical,
                     tilt=np.arccos(np.clip(r33, -1.0, 1.0)), airspeed=columns["wind_speed"],
                     ground_speed=horizontal, altitude=columns["position_z"])


def from_plain(columns, path):
    """A FlightLog from the plain CSV form's columns (module docstring)."""
    vertical = columns["vertical_speed"] if "vertical_speed" in columns else \
        np.gradient(columns["altitude"], columns["time"])  # read_columns: two rows at least
    airborne = columns.get("airborne")
    if airborne is not None:
        bad = np.flatnonzero((airborne != 0) & (airborne != 1))
        if bad.size:
            raise LogError(f"{path}: row {int(bad[0]) + 1}, column airborne: {float(airborne[bad[0]])!r}: 0 or 1 is "
                           f"required")
        airborne = airborne == 1
    return FlightLog(path=str(path), time=columns["time"], battery_voltage=columns["battery_voltage"],
                     battery_current=columns["battery_current"], vertical_speed=vertical,
                     tilt=np.radians(np.abs(columns["tilt"])) if "tilt" in columns else None,
                     airspeed=columns.get("airspeed"), ground_speed=columns.get("ground_speed"),
                     altitude=columns.get("altitude"), airborne=airborne)


def read_log(path):
    """A flight log from a file of either form (the dataset's, by its orientation columns; else the plain form)."""
    path = Path(path)
    if not path.is_file():
        raise LogError(f"{path}: no such file" if not path.exists() else f"{path}: not a file")
    text = _open_text(path)
    if "orientation_w" in text.partition("\n")[0]:
        return from_dataset(read_columns(path, DATASET_COLUMNS, text=text), path)
    return from_plain(read_columns(path, PLAIN_REQUIRED, PLAIN_EITHER, text), path)


def unit_problem(log, parameters):
    """Why the log's battery current or voltage cannot be its vehicle's (``parameters``: its FMU parameters), naming
    the column and the unit it is likely in; None when both fit the pack."""
    p = {v.name: v.start for v in interface.PARAMETERS} | dict(parameters)
    ratings = [p["battery.capacity"] * interface.MAH / 3600 * p["battery.max_discharge_rate"],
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
    log : FlightLog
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
    on = log.motors_on()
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
        return parameters.get(name, BY_NAME[name].start)

    if "vehicle.frontal_area" not in parameters:  # no start value stands for a vehicle's own S
        raise LogError("the log has an airspeed and no tilt: its pitch is [1] eq. (37)'s at the airspeed, which needs "
                       "vehicle.frontal_area, and the vehicle file gives none")
    density = atmosphere.air_density(value("environment.altitude"), value("environment.temperature"))
    return airframe.pitch_for_speed(np.asarray(airspeed, float), weight, density, value("vehicle.frontal_area"),
                                    value("vehicle.drag_c1"), value("vehicle.drag_c2"))


def vehicle_weight(vehicle, payload):
    """The vehicle's weight with a payload [kg] (g as units.G). [N]"""
    return vehicle.weight + payload * G
