"""Quasi-steady mission profiles flown through the FMU (a mission file: ``mission_file.py``).

The FMU runs in trim mode with the settings of Problems 1 and 4 (the duty
cycle against U_b, I_control included) unless the file's ``[parameters]``
table overrides FMU parameters (e.g. ``battery.discharge_curve = true``).
Inputs are piecewise constant per segment but for a climb's altitude, which
the runner moves step by step (``environment.altitude``, so the density
follows); every FMU output is recorded at each step, and each segment
summarised (``budget.py`` renders the budget).
"""
import math
from dataclasses import dataclass, field, replace

import numpy as np

from multicopter import problems
from multicopter.constants import MAH, PITCH_MAX
from multicopter.interface import BY_NAME
from multicopter.problems import HOVER

from ..fmu import DEFAULT_FMU, PropulsionFmu
from ..backend import FmuBackend
from ..readers.mission_file import Mission, MissionFileError

FLAGS = ("motor_overcurrent", "esc_overcurrent", "battery_overcurrent", "throttle_saturated", "reserve_reached")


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
    end_voltage: float = 0.0  # [V], U_b at the segment's end
    end_altitude: float = 0.0  # [m]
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


def _start_values(mission, env, **inputs):
    """FMU start values: the vehicle file's, Problems 1 and 4's settings, the file's [parameters], ``env``."""
    return mission.vehicle.start_values(HOVER, mission.parameters, env, **inputs)


def _cruise_pitch(mission, segment, weight, env, fmu):
    """The pitch that gives the segment's speed, from eq. (37) through the FMU, within [0, theta_max]
    (``multicopter.problems.pitch_for_speed``)."""
    vehicle = replace(mission.vehicle.with_parameters(**mission.parameters, **env), weight=weight)
    with FmuBackend(vehicle, fmu) as backend:
        theta_max = problems.max_load_and_pitch(backend, weight)["max_pitch_rad"]
        if not math.isfinite(theta_max):
            raise MissionFileError(f"segment {segment.name!r}: the vehicle cannot lift weight = {weight:g} N")
        theta_max = min(theta_max, PITCH_MAX)
        if not has_frontal_area(mission):
            return 0.0  # plan says once that no cruise can be flown without it
        pitch, reachable, top = problems.pitch_for_speed(backend, weight, segment.speed, theta_max)
    if not reachable:
        raise MissionFileError(
            f"segment {segment.name!r}: speed = {segment.speed:g} m/s: allowed up to V(theta_max) = "
            f"{float(top):.4g} m/s at weight = {weight:g} N (theta_max = {math.degrees(theta_max):.1f} deg)")
    return float(pitch)


def climb_duration(segment):
    """How long a climb segment lasts [s]: its duration, or its height at its rate."""
    return segment.duration if segment.duration is not None else segment.height / abs(segment.rate)


def plan(mission, fmu=DEFAULT_FMU):
    """Per segment (weight [N], pitch [rad], environment at its start), checked before anything is flown.

    The environment always names the altitude: a climb moves it, and the segments after start where it
    ended, unless they set their own.
    """
    weight = mission.vehicle.weight
    altitude = mission.vehicle.start_values(mission.parameters).get("environment.altitude",
                                                                      BY_NAME["environment.altitude"].start)
    env = {"environment.altitude": altitude}
    steps, refusals = [], []
    low, high = BY_NAME["environment.altitude"].low, BY_NAME["environment.altitude"].high
    for seg in mission.segments:
        weight += seg.weight_change
        if seg.altitude is not None:
            env["environment.altitude"] = seg.altitude
        if seg.temperature is not None:
            env["environment.temperature"] = seg.temperature
        if weight <= 0:
            refusals.append(f"segment {seg.name!r}: weight_change = {seg.weight_change:g} N leaves weight = "
                            f"{weight:g} N: allowed > 0")
            steps.append(None)
            continue
        pitch = seg.pitch or 0.0
        if seg.action == "cruise" and seg.speed is not None:
            try:
                pitch = _cruise_pitch(mission, seg, weight, env, fmu)
            except MissionFileError as exc:
                refusals.append(str(exc))
        steps.append((weight, pitch, dict(env)))
        if seg.action == "climb":
            top = env["environment.altitude"] + seg.rate * climb_duration(seg)
            if not low <= top <= high:
                refusals.append(f"segment {seg.name!r}: the climb ends at altitude {top:g} m: allowed [{low:g}, "
                                f"{high:g}] m")
            env["environment.altitude"] = top
    cruises = [s.name for s in mission.segments if s.action == "cruise"]
    if cruises and not has_frontal_area(mission):
        refusals.append(mission.vehicle.frontal_area_missing(
            f"segment{'s' if len(cruises) > 1 else ''} {', '.join(repr(c) for c in cruises)}: a cruise"))
    if refusals:
        raise MissionFileError(f"{mission.path or mission.name}: " + "; ".join(refusals))
    return steps


def has_frontal_area(mission):
    """Whether the vehicle file or the mission's [parameters] give vehicle.frontal_area."""
    return "vehicle.frontal_area" in {**mission.vehicle.parameters, **mission.parameters}


def _record(flown, seg_index):
    """A record of the flight as the mission keeps it: the time, the segment, every output (flags as bools)."""
    out = {"time": flown["time"], "segment": seg_index, **{k: v for k, v in flown.items() if k != "time"}}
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
    parameters = _start_values(mission, {}, trim=True, pitch=0.0)
    records, reports = [], []
    failure = None
    empty_at = None
    with PropulsionFmu(parameters, fmu) as p:
        reserve = p.get(["battery.reserve_fraction"])["battery.reserve_fraction"] * \
            p.get(["battery.capacity"])["battery.capacity"]
        for i, (seg, (weight, pitch, env)) in enumerate(zip(mission.segments, settings)):
            rate = seg.rate if seg.action == "climb" else 0.0
            p.set(weight=weight, pitch=pitch, climb_rate=rate, head_wind=seg.head_wind, **env)
            altitude = env["environment.altitude"]
            report = SegmentReport(seg.name, seg.action, start=p.time, pitch=pitch, weight=weight)
            reports.append(report)
            first = _record({"time": p.time, **p.get()}, i)
            records.append(first)
            if seg.until_reserve:
                remaining = math.inf
            elif seg.distance is not None:
                remaining = seg.distance / first["ground_speed"]
            elif seg.action == "climb":
                remaining = climb_duration(seg)
            else:
                remaining = seg.duration or 0.0

            def climbed(h):  # the climb's next step starts higher (or lower): the density follows
                nonlocal altitude
                altitude += rate * h
                p.set(**{"environment.altitude": altitude})

            seg_records, emptied = p.fly(remaining, step, until=(lambda r: r["reserve_reached"]) if seg.until_reserve
                                         else None, between=climbed if rate else None)
            seg_records = [first] + [_record(r, i) for r in seg_records[1:]]
            records.extend(seg_records[1:])
            if emptied:
                empty_at = seg_records[-1]["time"]
            report.end_altitude = altitude
            _summarize(report, seg_records)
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
        verdict = (f"feasible with {reserve_left:.0f} mAh left above the {reserve:.0f} mAh reserve "
                   f"({last['remaining_endurance']:.1f} min more at the last segment's current)" if reserve_left >= 0.5
                   else f"feasible: it ends at the {reserve:.0f} mAh reserve")
    return MissionResult(mission, records, reports, failure is None, verdict, reserve_left,
                         last["remaining_endurance"], empty_at)


def _summarize(report, rows):
    t = np.array([r["time"] for r in rows])
    current = np.array([r["battery_current"] for r in rows])
    voltage = np.array([r["battery_voltage"] for r in rows])
    report.duration = t[-1] - t[0]
    report.distance = rows[-1]["distance"] - rows[0]["distance"]
    report.charge = rows[0]["remaining_capacity"] - rows[-1]["remaining_capacity"]
    # the integral of U_b I_b as the FMU steps it: each step at its starting point (explicit Euler) [Wh]
    report.energy = float(np.sum(voltage[:-1] * current[:-1] * np.diff(t))) / 3600
    report.end_voltage = float(voltage[-1])
    report.mean_current = report.charge * MAH / report.duration if report.duration > 0 else float(current[0])
    report.peak_current = float(current.max())
    report.min_endurance = min(r["remaining_endurance"] for r in rows)
    for flag in FLAGS:
        rose = next((r["time"] for r in rows if r[flag]), None)
        if rose is not None:
            report.flags[flag] = rose


def _failure(report, seg):
    """(segment, time, why) of the first thing that makes the plan infeasible in this segment, or None; of things at
    the same time the first listed, the cause before its consequences (a saturated trim flies at full throttle,
    where the currents may exceed their ratings), as ``problems`` says it."""
    causes = []
    for order, (flag, why) in enumerate((("throttle_saturated", "the trim needs more than full throttle"),
                                         ("motor_overcurrent", "motor over-current"),
                                         ("esc_overcurrent", "ESC over-current"),
                                         ("battery_overcurrent", "battery over-current"))):
        if flag in report.flags:
            causes.append((report.flags[flag], order, why))
    if "reserve_reached" in report.flags and not seg.until_reserve:
        causes.append((report.flags["reserve_reached"], len(causes), "the reserve is reached"))
    if not causes:
        return None
    at, _, why = min(causes)
    return report.name, at, why
