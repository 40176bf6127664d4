"""Mission files: a flight plan as segments, read and checked before anything is flown.

A mission file (TOML) names a vehicle file and lists segments::

    name = "Survey"
    vehicle = "table2"            # a shipped vehicle's stem, or a path relative to this file
    step = 1.0                    # default step size [s] (optional; --step overrides)

    [[segment]]
    name = "climb"
    action = "climb"              # hover | climb | cruise | payload
    rate = 2.0                    # climb: vertical speed [m/s], negative descends
    height = 40.0                 # how far up or down [m], or duration [s]

    [[segment]]
    name = "cruise out"
    action = "cruise"
    speed = 8.0                   # cruise: airspeed [m/s] or pitch [rad]
    head_wind = 3.0               # [m/s] against the flight (negative: tail wind), optional
    distance = 2000.0             # how long: duration [s], distance over the ground [m] or until = "reserve"
    weight_change = 0.0           # [N] at the segment's start (+ picked up, - dropped), optional
    altitude = 10.0               # [m], optional, held from here on
    temperature = 25.0            # [degC], optional, held from here on

An optional ``[parameters]`` table sets FMU parameters by name for the whole
flight (checked against the FMU's variables when the file is read).
"""
import math
from dataclasses import dataclass, field
from pathlib import Path

from multicopter.constants import PITCH_MAX

from ..units import in_unit
from .vehicles import VehicleFileError, battery_problems, load_vehicle, parameter_value, read_toml, vehicle_path, \
    wrong_kind

MISSIONS = Path(__file__).resolve().parent.parent / "missions"
ACTIONS = ("hover", "climb", "cruise", "payload")
SEGMENT_FIELDS = {"name", "action", "duration", "distance", "until", "speed", "pitch", "weight_change",
                  "altitude", "temperature", "rate", "height", "head_wind"}
CLIMB_RATE = (-50.0, 50.0)  # [m/s]: the FMU's climb_rate range
HEAD_WIND = (-100.0, 100.0)  # [m/s]: the FMU's head_wind range


class MissionFileError(ValueError):
    """A mission that cannot be flown as written; the message lists every problem, by segment and field."""


@dataclass(frozen=True)
class Segment:
    name: str
    action: str
    duration: float = None  # [s]
    distance: float = None  # [m]
    until_reserve: bool = False
    speed: float = None  # [m/s]
    pitch: float = None  # [rad]
    weight_change: float = 0.0  # [N]
    altitude: float = None  # [m]
    temperature: float = None  # [degC]
    rate: float = None  # [m/s], climb: up positive
    height: float = None  # [m], climb: how far up or down
    head_wind: float = 0.0  # [m/s], cruise: against the flight


@dataclass(frozen=True)
class Mission:
    name: str
    vehicle: object  # vehicles.Vehicle
    segments: tuple
    step: float = 1.0  # [s]
    parameters: dict = field(default_factory=dict)
    path: Path = None


def _number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


# The unit of each number of a segment; a string with a unit ("2 km", "10 m/s", "5 min", "0.5 kg") is
# converted to it (a mass for a weight_change times g).
FIELD_UNITS = {"duration": "s", "distance": "m", "speed": "m/s", "pitch": "rad", "altitude": "m",
               "temperature": "degC", "weight_change": "N", "rate": "m/s", "height": "m", "head_wind": "m/s"}


def _with_units(raw, where, problems):
    """The segment's fields, strings with units converted; a field that cannot be is named and left out."""
    converted = dict(raw)
    for key, unit in FIELD_UNITS.items():
        if isinstance(raw.get(key), str):
            try:
                converted[key] = in_unit(raw[key], unit, f"{where}: {key}", weight=key == "weight_change")
            except ValueError as exc:
                problems.append(str(exc))
                converted[key] = None
    return converted


def _segment(i, raw, problems):
    where = f"segment {i + 1}" + (f" ({raw['name']!r})" if isinstance(raw.get("name"), str) else "")
    given = _with_units(raw, where, problems)
    raw = {k: v for k, v in given.items() if v is not None}
    bad = sorted(set(raw) - SEGMENT_FIELDS)
    if bad:
        problems.append(f"{where}: unknown field(s) {', '.join(bad)}: allowed {', '.join(sorted(SEGMENT_FIELDS))}")
    action = raw.get("action")
    if action not in ACTIONS:
        problems.append(f"{where}: action = {action!r}: allowed {', '.join(repr(a) for a in ACTIONS)}")
        return None
    values = {}
    for key, low, unit in (("duration", 0.0, "s"), ("distance", 0.0, "m"), ("speed", 0.0, "m/s"),
                           ("pitch", 0.0, "rad"), ("altitude", -500.0, "m"), ("temperature", -60.0, "degC"),
                           ("weight_change", None, "N")):
        if key in raw:
            v = raw[key]
            if not _number(v) or (low is not None and v < low) or (low == 0.0 and v == 0 and key != "pitch"):
                allowed = "a finite number" if low is None else (
                    f"a number >= {low:g} {unit}" if key in ("pitch", "altitude", "temperature")
                    else f"a number > 0 {unit}")
                problems.append(f"{where}: {key} = {v!r}: allowed {allowed}")
            else:
                values[key] = float(v)
    for key, (low, high) in (("rate", CLIMB_RATE), ("head_wind", HEAD_WIND)):
        if key in raw:
            v = raw[key]
            if not _number(v) or not low <= v <= high or (key == "rate" and v == 0):
                problems.append(f"{where}: {key} = {v!r}: allowed a number in [{low:g}, {high:g}] m/s"
                                + (", not 0" if key == "rate" else ""))
            else:
                values[key] = float(v)
    if "height" in raw:
        if not _number(raw["height"]) or raw["height"] <= 0:
            problems.append(f"{where}: height = {raw['height']!r}: allowed a number > 0 m (up or down as the "
                            f"rate says)")
        else:
            values["height"] = float(raw["height"])
    until = raw.get("until")
    if until is not None and until != "reserve":
        problems.append(f"{where}: until = {until!r}: allowed 'reserve'")
    ends = [k for k in ("duration", "distance", "height") if k in raw] + (["until"] if "until" in raw else [])
    if action != "climb" and ("rate" in raw or "height" in raw):
        problems.append(f"{where}: only a climb segment takes rate [m/s] and height [m]")
    if action != "cruise" and "head_wind" in raw:
        problems.append(f"{where}: only a cruise segment takes head_wind [m/s]")
    if action == "climb":
        if "rate" not in raw:
            problems.append(f"{where}: a climb needs rate [m/s] (negative descends)")
        if sorted(ends) not in (["duration"], ["height"]):
            problems.append(f"{where}: a climb needs exactly one of height [m] or duration [s] "
                            f"(found {', '.join(ends) or 'none'})")
        if "speed" in raw or "pitch" in raw:
            problems.append(f"{where}: a climb is vertical: no speed or pitch")
    elif action == "payload":
        if "weight_change" not in raw:
            problems.append(f"{where}: a payload segment needs weight_change [N]")
        if ends or "speed" in raw or "pitch" in raw:
            problems.append(f"{where}: a payload segment takes no time: allowed fields name, action, "
                            "weight_change, altitude, temperature")
    else:
        if len(ends) != 1:
            problems.append(f"{where}: give exactly one of duration [s], distance [m], until = 'reserve' "
                            f"(found {', '.join(ends) or 'none'})")
        if action == "hover" and ("speed" in raw or "pitch" in raw or "distance" in raw):
            problems.append(f"{where}: a hover has no speed, pitch or distance")
        if action == "cruise" and ("speed" in raw) == ("pitch" in raw):
            problems.append(f"{where}: a cruise needs exactly one of speed [m/s] or pitch [rad]")
        if action == "cruise" and values.get("pitch", 0.0) >= PITCH_MAX:
            problems.append(f"{where}: pitch = {values['pitch']!r}: allowed [0, {PITCH_MAX:g}) rad")
        if action == "cruise" and "distance" in raw and values.get("pitch", 1.0) == 0.0:
            problems.append(f"{where}: a cruise at pitch 0 never covers a distance")
        if action == "cruise" and "distance" in raw and "speed" in values and \
                values["speed"] <= values.get("head_wind", 0.0):
            problems.append(f"{where}: speed = {values['speed']:g} m/s into head_wind = {values['head_wind']:g} m/s "
                            f"never covers a distance over the ground")
    return Segment(name=str(raw.get("name", f"{action} {i + 1}")), action=action,
                   until_reserve=until == "reserve", **values)


def load_mission(path, vehicle=None):
    """Read and check a mission file; raises MissionFileError listing every problem.

    ``vehicle`` (a vehicle file or a shipped stem) flies the plan on another vehicle than the file names."""
    path = Path(path)
    data = read_toml(path, MissionFileError)
    problem = wrong_kind(path, data, "mission")
    if problem:
        raise MissionFileError(problem)
    if vehicle is not None:
        data["vehicle"] = str(Path(vehicle).resolve()) if Path(vehicle).suffix == ".toml" else str(vehicle)
    return mission_from_dict(data, path)


def mission_from_dict(data, path=None):
    """A Mission from the parsed content of a mission file."""
    where = str(path or "mission")
    problems = []
    bad = sorted(set(data) - {"name", "vehicle", "step", "segment", "parameters"})
    if bad:
        problems.append(f"unknown field(s) {', '.join(bad)}: allowed name, vehicle, step, parameters, segment")
    vehicle = None
    ref = data.get("vehicle")
    if not isinstance(ref, str):
        problems.append(f"vehicle = {ref!r}: the stem of a shipped vehicle or a path to a vehicle file")
    else:
        local = (Path(path).parent / ref) if path else Path(ref)
        try:
            vehicle = load_vehicle(local if local.suffix == ".toml" else vehicle_path(ref))
        except VehicleFileError as exc:
            problems.append(f"vehicle: {exc}")
    step = data.get("step", 1.0)
    if isinstance(step, str):
        try:
            step = in_unit(step, "s", "step")
        except ValueError as exc:
            problems.append(str(exc))
            step = 1.0
    if not _number(step) or step <= 0:
        problems.append(f"step = {step!r}: allowed a number > 0 s")
    parameters = data.get("parameters", {})
    if not isinstance(parameters, dict):
        problems.append("[parameters] must be a table of FMU parameter names and values")
        parameters = {}
    converted = {}
    for k, v in parameters.items():
        value, problem = parameter_value(k, v)
        if problem:
            problems.append(f"[parameters] {problem}")
        else:
            converted[k] = value
    parameters = converted
    if vehicle is not None and ({"battery.voltage", "battery.cell_count"} & set(parameters)):
        # the mission's pack, as a vehicle file's: a voltage it changes brings its own cell count
        merged = {k: v for k, v in vehicle.parameters.items()
                  if not (k == "battery.cell_count" and k in vehicle.defaults)} | parameters
        problems += [f"[parameters] {p}" for p in battery_problems(merged, {})]
        parameters["battery.cell_count"] = merged.get("battery.cell_count", vehicle.parameters["battery.cell_count"])
    raw_segments = data.get("segment", [])
    if not isinstance(raw_segments, list) or not raw_segments:
        problems.append("no [[segment]]: a mission needs at least one")
        raw_segments = []
    segments = [_segment(i, raw, problems) if isinstance(raw, dict) else None
                for i, raw in enumerate(raw_segments)]
    if problems:
        raise MissionFileError(f"{where}: " + "; ".join(problems))
    return Mission(name=str(data.get("name", Path(where).stem)), vehicle=vehicle, segments=tuple(segments),
                   step=float(step), parameters=dict(parameters), path=Path(path) if path else None)
