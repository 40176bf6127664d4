"""A propulsion test table: a thrust stand's CSV export or a manufacturer's table, in SI units (docs/model.md,
"A propulsion test").

Two forms, told apart by their headers:

* **a thrust-stand export** (Tyto Robotics / RCbenchmark): ``ESC signal (µs)``, ``Thrust (kgf)`` or ``(N)``,
  ``Torque (N·m)``, ``Voltage (V)``, ``Current (A)``, ``Motor Optical Speed (RPM)`` (else ``Motor Electrical Speed
  (RPM)``), and any others; a time series of steps or ramps, whose rows with the motor stopped are left out;
* **a plain table** (a manufacturer's): ``throttle`` [%], ``voltage`` [V], ``current`` [A], ``thrust`` [g, kgf or
  N], ``speed`` [rpm], and optionally ``torque`` [N.m], ``power`` [W], ``efficiency`` [g/W], ``temperature``
  [degC], ``pressure`` [Pa]; one row per operating point, the speed rising with the throttle.

Each header carries its unit in parentheses or brackets (``thrust (g)``, ``Thrust [N]``) or after an underscore
(``thrust_g``); without one, the unit above. Units are converted by pint; a thrust table's ``g`` and ``kg`` are
gram-force and kilogram-force. Lines starting with ``#`` above the header are notes, not rows.
"""
import csv
import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pint

from ..units import REGISTRY

# Each quantity: the header names that give it (lower case, without the unit), its SI unit, its default unit.
QUANTITIES = {
    "throttle": (("throttle", "esc signal"), "", "percent"),
    "voltage": (("voltage",), "V", "V"),
    "current": (("current",), "A", "A"),
    "thrust": (("thrust",), "N", "N"),
    "speed": (("motor optical speed", "motor electrical speed", "speed", "rpm", "rotation speed"), "rad/s", "rpm"),
    "torque": (("torque",), "N*m", "N*m"),
    "power": (("electrical power", "power", "input power"), "W", "W"),
    "temperature": (("temperature", "temp", "air temperature"), "degC", "degC"),
    "pressure": (("pressure", "air pressure", "static pressure"), "Pa", "Pa"),
}
REQUIRED = ("throttle", "thrust", "speed")
# How the tables spell units pint reads otherwise
SPELLED = {"µs": "us", "μs": "us", "N·m": "N*m", "N.m": "N*m", "Nm": "N*m", "N m": "N*m", "°C": "degC", "C": "degC",
           "RPM": "rpm", "%": "percent", "kgf": "kgf", "gf": "gf"}
ESC_SIGNAL = (1000.0, 2000.0)  # [us]: an ESC's pulse from stopped to full throttle


class PropulsionTestError(ValueError):
    """A test table that cannot be used: the message names the file, and the row and column where there is one."""


@dataclass(frozen=True)
class PropulsionTest:
    """A test table's operating points, in SI units, the rows with the motor running. ``torque``, ``voltage``,
    ``current``, ``power``, ``temperature`` and ``pressure`` are None where the table has no such column."""

    path: str
    form: str  # "thrust-stand export" or "plain table"
    throttle: np.ndarray  # [1]: the ESC's duty, 0 to 1
    thrust: np.ndarray  # [N]
    speed: np.ndarray  # [rad/s]
    torque: np.ndarray = None  # [N.m]
    voltage: np.ndarray = None  # [V]: the ESC's supply
    current: np.ndarray = None  # [A]: the ESC's input current
    power: np.ndarray = None  # [W]: the electrical input power
    temperature: np.ndarray = None  # [degC]
    pressure: np.ndarray = None  # [Pa]
    columns: dict = field(default_factory=dict)  # quantity -> the header it came from


def read_test(path):
    """A propulsion test table (module docstring).

    Raises
    ------
    PropulsionTestError
        No such file, a required column missing, a unit of another dimension, a blank row or an empty cell of a
        column taken, a value that is not a number, the speed falling as the throttle rises (a plain table),
        fewer than three points with the motor running.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise PropulsionTestError(f"{path}: {getattr(exc, 'strerror', None) or exc}") from None
    lines = text.splitlines(keepends=True)
    notes = next((k for k, line in enumerate(lines) if not line.lstrip().startswith("#")), len(lines))
    rows = list(csv.reader(io.StringIO("".join(lines[notes:]))))  # the notes above a table are no rows
    while rows and not any(c.strip() for c in rows[-1]):
        rows.pop()  # blank lines at the end are no rows
    if not rows:
        raise PropulsionTestError(f"{path}: empty file: a header row and data rows are required")
    header = [h.strip() for h in rows[0]]
    form = "thrust-stand export" if any(h.lower().startswith("esc signal") for h in header) else "plain table"
    found = _columns(path, header)
    missing = [q for q in REQUIRED if q not in found]
    if missing:
        raise PropulsionTestError(f"{path}: missing column{'s' if len(missing) > 1 else ''} "
                                  f"{', '.join(missing)} (the header has: {', '.join(h for h in header if h)})")
    values = {q: np.empty(len(rows) - 1) for q in found}
    for k, row in enumerate(rows[1:], start=1):
        if not any(c.strip() for c in row):
            raise PropulsionTestError(f"{path}: row {k} (line {k + 1 + notes}) is blank: a table's rows are its "
                                      f"points")
        for q, (j, name, scale, offset) in found.items():
            cell = row[j].strip() if j < len(row) else ""
            try:
                values[q][k - 1] = float(cell) * scale + offset
            except ValueError:
                raise PropulsionTestError(f"{path}: row {k} (line {k + 1 + notes}), column {name}: "
                                          f"{cell!r} is not a number") from None
    pulse = _parse_header(found["throttle"][1])[1]
    if SPELLED.get(pulse, pulse) == "us":  # an ESC pulse, as thrust stands log it
        low, high = ESC_SIGNAL
        values["throttle"] = (values["throttle"] - low) / (high - low)  # the pulse [us] as the duty
    running = (values["speed"] > 0) & (values["thrust"] > 0) & (values["throttle"] > 0)
    if int(np.sum(running)) < 3:
        raise PropulsionTestError(f"{path}: {int(np.sum(running))} rows with the motor running (speed, thrust and "
                                  f"throttle above 0): a fit needs three at least")
    if form == "plain table":
        _speed_rises(path, values["throttle"], values["speed"], found["speed"][1])
    taken = {q: v[running] for q, v in values.items()}
    return PropulsionTest(path=str(path), form=form, columns={q: c[1] for q, c in found.items()}, **taken)


def _columns(path, header):
    """{quantity: (column index, header, scale to SI, offset)} of the header's columns a quantity takes (the first
    of its names that the header has)."""
    parsed = [_parse_header(h) for h in header]
    found = {}
    for quantity, (names, si, default) in QUANTITIES.items():
        for name in names:
            j = next((j for j, (base, _) in enumerate(parsed) if base == name), None)
            if j is not None:
                unit = parsed[j][1] or default
                found[quantity] = (j, header[j], *_to_si(path, header[j], quantity, unit, si))
                break
    return found


def _parse_header(text):
    """(name in lower case, unit as written or "") of a header: 'Thrust (kgf)', 'thrust [g]', 'thrust_g'."""
    match = re.fullmatch(r"\s*(.*?)\s*[(\[]\s*([^)\]]*?)\s*[)\]]\s*", text)
    if match:
        return match[1].lower(), match[2]
    base, _, unit = text.strip().rpartition("_")
    if base and base.lower() in {n for names, _, _ in QUANTITIES.values() for n in names}:
        return base.lower(), unit
    return text.strip().lower(), ""


def _to_si(path, header, quantity, unit, si):
    """(scale, offset) from a column's unit to its quantity's SI unit; PropulsionTestError for a unit of another
    dimension or none pint knows."""
    written = SPELLED.get(unit, unit)
    if quantity == "thrust":
        written = {"g": "gf", "kg": "kgf", "lb": "lbf", "oz": "ozf"}.get(written, written)
    try:
        if quantity == "temperature":
            zero = REGISTRY.Quantity(0.0, written).to(si).magnitude
            return REGISTRY.Quantity(1.0, written).to(si).magnitude - zero, zero
        if quantity == "throttle" and written == "us":
            return 1.0, 0.0  # the ESC's pulse [us], turned into the duty once read
        return float(REGISTRY.Quantity(1.0, written).to(si or "dimensionless").magnitude), 0.0
    except pint.errors.DimensionalityError:  # a TypeError too: first
        raise PropulsionTestError(f"{path}: column {header}: {unit!r} is not a unit of {quantity} "
                                  f"({si or 'a fraction'})") from None
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, AttributeError, TypeError,
            ValueError, AssertionError):
        raise PropulsionTestError(f"{path}: column {header}: {unit!r} is no unit pint knows") from None


def _speed_rises(path, throttle, speed, header):
    """A plain table's speed must rise with its throttle (a row mistyped, or the columns swapped, would not)."""
    order = np.argsort(throttle, kind="stable")
    falls = np.flatnonzero(np.diff(speed[order]) < 0)
    if falls.size:
        a, b = order[falls[0]], order[falls[0] + 1]
        raise PropulsionTestError(f"{path}: row {b + 1}, column {header}: {speed[b] * 60 / (2 * np.pi):.6g} rpm at "
                                  f"throttle {100 * throttle[b]:.4g} %, below the {speed[a] * 60 / (2 * np.pi):.6g} "
                                  f"rpm of row {a + 1} at {100 * throttle[a]:.4g} %: the speed must rise with the "
                                  f"throttle")
