"""Quasi-steady mission profiles flown through the FMU: an energy budget per segment.

A mission file (TOML) names a vehicle file and lists segments::

    name = "Survey"
    vehicle = "table2"            # a shipped vehicle's stem, or a path relative to this file
    step = 1.0                    # default step size [s] (optional; --step overrides)

    [[segment]]
    name = "cruise out"
    action = "cruise"             # hover | cruise | payload
    speed = 8.0                   # cruise: speed [m/s] or pitch [rad]
    distance = 2000.0             # how long: duration [s], distance [m] or until = "reserve"
    weight_change = 0.0           # [N] at the segment's start (+ picked up, - dropped), optional
    altitude = 10.0               # [m], optional, held from here on
    temperature = 25.0            # [degC], optional, held from here on

The FMU runs in trim mode with the settings of Problems 1 and 4 (the duty
cycle against U_b, I_control included) unless the file's ``[parameters]``
table overrides FMU parameters. Inputs are piecewise constant per segment.
"""
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from .fmu import DEFAULT_FMU, FmuError, PropulsionFmu
from .problems import HOVER_SETTINGS, max_load_and_pitch
from .vehicles import VehicleFileError, load_vehicle, read_toml, vehicle_path

MISSIONS = Path(__file__).resolve().parent / "missions"
ACTIONS = ("hover", "cruise", "payload")
FLAGS = ("motor_overcurrent", "esc_overcurrent", "battery_overcurrent", "throttle_saturated", "reserve_reached")
SEGMENT_FIELDS = {"name", "action", "duration", "distance", "until", "speed", "pitch", "weight_change",
                  "altitude", "temperature"}
MAH = 3.6  # [C] per mAh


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


def _segment(i, raw, problems):
    where = f"segment {i + 1}" + (f" ({raw['name']!r})" if isinstance(raw.get("name"), str) else "")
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
    until = raw.get("until")
    if until is not None and until != "reserve":
        problems.append(f"{where}: until = {until!r}: allowed 'reserve'")
    ends = [k for k in ("duration", "distance") if k in raw] + (["until"] if "until" in raw else [])
    if action == "payload":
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
        if action == "cruise" and values.get("pitch", 0.0) >= 1.5:
            problems.append(f"{where}: pitch = {values['pitch']!r}: allowed [0, 1.5) rad")
        if action == "cruise" and "distance" in raw and values.get("pitch", 1.0) == 0.0:
            problems.append(f"{where}: a cruise at pitch 0 never covers a distance")
    return Segment(name=str(raw.get("name", f"{action} {i + 1}")), action=action,
                   until_reserve=until == "reserve", **values)


def load_mission(path):
    """Read and check a mission file; raises MissionFileError listing every problem."""
    path = Path(path)
    return mission_from_dict(read_toml(path, MissionFileError), path)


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
    if not _number(step) or step <= 0:
        problems.append(f"step = {step!r}: allowed a number > 0 s")
    parameters = data.get("parameters", {})
    if not isinstance(parameters, dict):
        problems.append("[parameters] must be a table of FMU parameter names and values")
        parameters = {}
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


@dataclass
class SegmentReport:
    """The budget of one segment."""

    name: str
    action: str
    start: float  # [s]
    duration: float = 0.0  # [s]
    distance: float = 0.0  # [m]
    charge: float = 0.0  # [mAh]
    energy: float = 0.0  # [Wh]
    mean_current: float = 0.0  # [A]
    peak_current: float = 0.0  # [A]
    min_endurance: float = math.inf  # [min]
    flags: dict = field(default_factory=dict)  # flag -> time it first rose [s]
    pitch: float = 0.0  # [rad]
    weight: float = 0.0  # [N]
    completed: bool = False


@dataclass
class MissionResult:
    mission: Mission
    records: list  # one dict of every FMU output, plus time and segment, per record
    segments: list  # SegmentReport per segment flown
    feasible: bool
    verdict: str
    reserve_left: float  # [mAh] above the reserve at the end
    endurance_left: float  # [min] at the last segment's current
    empty_at: float = None  # [s]

    def series(self, name):
        """One recorded variable as an array."""
        return np.array([r[name] for r in self.records], dtype=float)


def _cruise_pitch(mission, segment, weight, env, fmu):
    """The pitch that gives the segment's speed, from eq. (37) through the FMU, within [0, theta_max]."""
    vehicle = replace(mission.vehicle, weight=weight,
                      parameters={**mission.vehicle.parameters, **mission.parameters, **env})
    theta_max = max_load_and_pitch(vehicle, fmu)["max_pitch_rad"]
    if not math.isfinite(theta_max):
        raise MissionFileError(f"segment {segment.name!r}: the vehicle cannot lift weight = {weight:g} N")
    theta_max = min(theta_max, 1.5)
    parameters = {**vehicle.parameters, **HOVER_SETTINGS, **mission.parameters, "weight": weight, "trim": True}
    with PropulsionFmu(parameters, fmu) as p:
        def speed(pitch):
            p.set(pitch=pitch)
            return p.get(["forward_speed"])["forward_speed"]

        top = speed(theta_max)
        if segment.speed > top:
            raise MissionFileError(
                f"segment {segment.name!r}: speed = {segment.speed:g} m/s: allowed up to V(theta_max) = "
                f"{top:.4g} m/s at weight = {weight:g} N (theta_max = {math.degrees(theta_max):.1f} deg)")
        return brentq(lambda x: speed(x) - segment.speed, 0.0, theta_max, xtol=1e-12)


def plan(mission, fmu=DEFAULT_FMU):
    """Per segment (weight [N], pitch [rad], environment), checked before anything is flown."""
    weight = mission.vehicle.weight
    env = {}
    steps, problems = [], []
    for seg in mission.segments:
        weight += seg.weight_change
        if seg.altitude is not None:
            env["environment.altitude"] = seg.altitude
        if seg.temperature is not None:
            env["environment.temperature"] = seg.temperature
        if weight <= 0:
            problems.append(f"segment {seg.name!r}: weight_change = {seg.weight_change:g} N leaves weight = "
                            f"{weight:g} N: allowed > 0")
            steps.append(None)
            continue
        pitch = seg.pitch or 0.0
        if seg.action == "cruise" and seg.speed is not None:
            try:
                pitch = _cruise_pitch(mission, seg, weight, env, fmu)
            except MissionFileError as exc:
                problems.append(str(exc))
        steps.append((weight, pitch, dict(env)))
    if problems:
        raise MissionFileError(f"{mission.path or mission.name}: " + "; ".join(problems))
    return steps


def _record(p, seg_index):
    out = {"time": p.time, "segment": seg_index, **p.get()}
    for flag in FLAGS:
        out[flag] = bool(out[flag])
    return out


def run_mission(mission, fmu=DEFAULT_FMU, step=None):
    """Fly the mission through the FMU; a MissionResult with every output recorded.

    Raises MissionFileError, before anything is flown, for a mission that
    cannot be set up (a speed above V(theta_max), a weight that goes below 0).
    """
    step = step or mission.step
    if not step > 0:
        raise MissionFileError(f"step = {step!r}: allowed a number > 0 s")
    settings = plan(mission, fmu)
    parameters = {**mission.vehicle.parameters, **HOVER_SETTINGS, **mission.parameters,
                  "weight": mission.vehicle.weight, "trim": True, "pitch": 0.0}
    records, reports = [], []
    failure = None
    empty_at = None
    with PropulsionFmu(parameters, fmu) as p:
        voltage = p.get(["battery.voltage"])["battery.voltage"]
        reserve = p.get(["battery.reserve_fraction"])["battery.reserve_fraction"] * \
            p.get(["battery.capacity"])["battery.capacity"]
        for i, (seg, (weight, pitch, env)) in enumerate(zip(mission.segments, settings)):
            p.set(weight=weight, pitch=pitch, **env)
            report = SegmentReport(seg.name, seg.action, start=p.time, pitch=pitch, weight=weight)
            reports.append(report)
            first = _record(p, i)
            records.append(first)
            speed = first["forward_speed"]
            if seg.until_reserve:
                remaining = math.inf
            elif seg.distance is not None:
                remaining = seg.distance / speed
            else:
                remaining = seg.duration or 0.0
            seg_records = [first]
            while remaining > 1e-12:
                if seg.until_reserve and seg_records[-1]["reserve_reached"]:
                    break
                h = min(step, remaining)
                before = seg_records[-1]
                try:
                    p.step(h)
                except FmuError as exc:
                    if "battery empty" not in str(exc):
                        raise
                    # the FMU stopped the step where the battery emptied
                    empty_at = before["time"] + before["remaining_capacity"] * MAH / before["battery_current"]
                    p.time = empty_at
                    seg_records.append(_record(p, i))
                    records.append(seg_records[-1])
                    break
                remaining -= h
                seg_records.append(_record(p, i))
                records.append(seg_records[-1])
            _summarize(report, seg_records, voltage, seg)
            report.completed = empty_at is None
            failure = failure or _failure(report, seg)
            if empty_at is not None:
                break
        last = records[-1]
    reserve_left = max(last["remaining_capacity"] - reserve, 0.0)
    if empty_at is not None:
        failure = failure or (reports[-1].name, empty_at, "the battery is empty")
    if failure:
        name, at, why = failure
        verdict = f"infeasible: {why} in segment {name!r} at t = {at:.1f} s"
        if empty_at is not None:
            verdict += f"; the battery empties at t = {empty_at:.1f} s"
    else:
        verdict = (f"feasible with reserve {reserve_left:.0f} mAh / {last['remaining_endurance']:.1f} min left "
                   f"(above the {reserve:.0f} mAh reserve)")
    return MissionResult(mission, records, reports, failure is None, verdict, reserve_left,
                         last["remaining_endurance"], empty_at)


def _summarize(report, rows, voltage, seg):
    t = np.array([r["time"] for r in rows])
    current = np.array([r["battery_current"] for r in rows])
    report.duration = t[-1] - t[0]
    report.distance = rows[-1]["distance"] - rows[0]["distance"]
    report.charge = rows[0]["remaining_capacity"] - rows[-1]["remaining_capacity"]
    report.energy = voltage * report.charge / 1000  # constant-voltage battery, [1] Section III-D
    report.mean_current = report.charge * MAH / report.duration if report.duration > 0 else float(current[0])
    report.peak_current = float(current.max())
    report.min_endurance = min(r["remaining_endurance"] for r in rows)
    for flag in FLAGS:
        rose = next((r["time"] for r in rows if r[flag]), None)
        if rose is not None:
            report.flags[flag] = rose


def _failure(report, seg):
    """(segment, time, why) of the first thing that makes the plan infeasible in this segment, or None."""
    causes = []
    for flag, why in (("throttle_saturated", "the trim needs more than full throttle"),
                      ("motor_overcurrent", "motor over-current"), ("esc_overcurrent", "ESC over-current"),
                      ("battery_overcurrent", "battery over-current")):
        if flag in report.flags:
            causes.append((report.flags[flag], why))
    if "reserve_reached" in report.flags and not seg.until_reserve:
        causes.append((report.flags["reserve_reached"], "the reserve is reached"))
    if not causes:
        return None
    at, why = min(causes)
    return report.name, at, why


BUDGET_COLUMNS = ("segment", "action", "start [s]", "duration [s]", "distance [m]", "charge [mAh]",
                  "energy [Wh]", "mean I_b [A]", "peak I_b [A]", "min endurance [min]", "flags (first rose at)")


def budget_rows(result):
    """The budget table's rows as strings."""
    rows = []
    for r in result.segments:
        flags = ", ".join(f"{k} ({t:.1f} s)" for k, t in r.flags.items()) or "-"
        rows.append((r.name, r.action, f"{r.start:.1f}", f"{r.duration:.1f}", f"{r.distance:.1f}",
                     f"{r.charge:.1f}", f"{r.energy:.2f}", f"{r.mean_current:.2f}", f"{r.peak_current:.2f}",
                     f"{r.min_endurance:.2f}", flags))
    total = result.segments
    rows.append(("total", "", "0.0", f"{sum(r.duration for r in total):.1f}", f"{sum(r.distance for r in total):.1f}",
                 f"{sum(r.charge for r in total):.1f}", f"{sum(r.energy for r in total):.2f}", "",
                 f"{max(r.peak_current for r in total):.2f}", f"{min(r.min_endurance for r in total):.2f}", ""))
    return rows


def budget_table(result):
    """The mission's budget as a fixed-width table, with the verdict."""
    cells = [BUDGET_COLUMNS] + budget_rows(result)
    widths = [max(len(c[i]) for c in cells) for i in range(len(BUDGET_COLUMNS))]
    lines = ["  ".join(c[i].ljust(widths[i]) for i in range(len(widths))).rstrip() for c in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return f"Mission: {result.mission.name} (vehicle: {result.mission.vehicle.name})\n" + "\n".join(lines) + \
        f"\n\nVerdict: {result.verdict}"


def budget_json(result):
    """The budget and verdict as a JSON-ready dict."""
    return {"mission": result.mission.name, "vehicle": result.mission.vehicle.name,
            "feasible": result.feasible, "verdict": result.verdict,
            "reserve_left_mAh": result.reserve_left, "endurance_left_min": result.endurance_left,
            "empty_at_s": result.empty_at,
            "segments": [{"name": r.name, "action": r.action, "start_s": r.start, "duration_s": r.duration,
                          "distance_m": r.distance, "charge_mAh": r.charge, "energy_Wh": r.energy,
                          "mean_battery_current_A": r.mean_current, "peak_battery_current_A": r.peak_current,
                          "min_remaining_endurance_min": r.min_endurance, "pitch_rad": r.pitch,
                          "weight_N": r.weight, "flags_first_rose_s": r.flags, "completed": r.completed}
                         for r in result.segments]}


def write_csv(result, path):
    """Every recorded output, one row per record."""
    import csv

    names = list(result.records[0])
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(names)
        for r in result.records:
            writer.writerow([repr(float(r[n])) if not isinstance(r[n], bool) else int(r[n]) for n in names])
    return Path(path)
