"""The paper's four problems, answered by driving the FMU.

For each problem the FMU parameters that the paper's reading calls for are set
(``docs/reading-the-paper.md``, "Which supply voltage the duty cycle sees"),
and nothing else:

* Problems 1 and 4 (hover, forward flight): sigma = U_eo / U_b
  (``esc.loaded_supply = false``), I_control included;
* Problems 2 and 3 (full throttle, sigma = 0.8): sigma against the loaded
  U_e = U_b - I_b R_b (``esc.loaded_supply = true``), I_control left out.

Every number returned comes from FMU outputs; the paper's eqs. (35), (36) and
(41) on them are the model's own (``multicopter.airframe``).
"""
import math

import numpy as np
from scipy.optimize import minimize_scalar

from multicopter import airframe, battery, interface, performance
from multicopter.interface import MAH, MINUTE, PER_HOUR

from .fmu import DEFAULT_FMU, FmuError, PropulsionFmu

# The settings per problem, the duty cycle of Problem 3, g and the rated parts are the vectorised model's
# (multicopter.performance), as FMU parameter names: one definition for the FMU-driven and the array answers.
_BY_FIELD = {v.field: v.name for v in interface.PARAMETERS}
HOVER_SETTINGS = {_BY_FIELD[k]: v for k, v in performance.HOVER.items()}
THRUST_SETTINGS = {_BY_FIELD[k]: v for k, v in performance.THRUST.items()}
MAX_LOAD_DUTY_CYCLE = performance.MAX_LOAD_DUTY_CYCLE  # [1] Section IV-C
G = performance.G  # [m/s2]: the paper's kg of maximum load (reproduces Table IV)
SWEEP_POINTS = 41
PITCH_TOLERANCE = 1e-7  # [rad]: far below the 0.1 % the maxima must be refined to
HOVER_STEP = 1.0  # [s]: with the discharge curve, Problem 1's hover is flown to the reserve at this step
PARTS = performance.PARTS  # what has a current rating, in the order the report gives them


SETTLE_TOLERANCE = 1e-9  # relative change of the motor speed at which measured coefficients are settled
SETTLE_STEPS = 100


def _instance(vehicle, settings, fmu, **inputs):
    return PropulsionFmu(vehicle.start_values(settings, **inputs), fmu)


def _settle(p, vehicle):
    """With measured or calibrated coefficients (vehicle.coefficients): set the FMU's C_T and C_P to those
    at its own motor speed, and again, until the speed changes by less than SETTLE_TOLERANCE.

    Returns
    -------
    bool
        Whether the settled speed lies outside the measured (or calibrated) range: the coefficients
        there are the nearest end's (measured) or the model's beyond its data (calibrated).
    """
    source = vehicle.coefficients
    if source is None:
        return False
    rpm = p.get(["motor_speed"])["motor_speed"]
    for _ in range(SETTLE_STEPS):
        ct, cp, outside = source.at(rpm)
        p.set(**{"propeller.thrust_coefficient": ct, "propeller.power_coefficient": cp})
        settled = p.get(["motor_speed"])["motor_speed"]
        if abs(settled - rpm) <= SETTLE_TOLERANCE * max(abs(settled), 1.0):
            return outside
        rpm = settled
    raise FmuError(f"{source.label}: the motor speed did not settle within {SETTLE_STEPS} iterations "
                   f"(last {rpm:.6g} rpm)")


def _flagged(vehicle, prefix, outside):
    """{prefix_propeller_extrapolated: outside} when the vehicle takes measured or calibrated coefficients."""
    return {} if vehicle.coefficients is None else {f"{prefix}_propeller_extrapolated": bool(outside)}


def ratings(vehicle, fmu=DEFAULT_FMU):
    """The current ratings the FMU holds for the vehicle's motor, ESC and battery.

    Returns
    -------
    dict
        motor_max_current, esc_max_current [A]; battery_max_current [A],
        C_b K_b ([1] eq. (23)), None when the pack has no rating (K_b = 0).
    """
    names = ("motor.max_current", "esc.max_current", "battery.capacity", "battery.max_discharge_rate")
    with _instance(vehicle, HOVER_SETTINGS, fmu) as p:
        v = p.get(names)
    rate = v["battery.max_discharge_rate"]
    pack = float(battery.max_battery_current(v["battery.capacity"] * MAH, rate * PER_HOUR)) if rate > 0 else None
    return {"motor_max_current": v["motor.max_current"], "esc_max_current": v["esc.max_current"],
            "battery_max_current": pack}


def _currents(out, prefix):
    """The three currents that have ratings, and whether each exceeds its rating (FMU flags)."""
    result = {f"{prefix}_{part}_current": out[f"{part}_current"] for part in PARTS}
    result.update({f"{prefix}_{part}_overcurrent": bool(out[f"{part}_overcurrent"]) for part in PARTS})
    return result


def _flown_endurance(p, step=HOVER_STEP):
    """Time to the reserve [min], flying the FMU at its inputs: the battery voltage follows the charge.

    Steps until the reserve is within the next step, where [1] eq. (22) at that step's current (the FMU's
    own explicit Euler) gives the rest.
    """
    while True:
        left = MINUTE * p.get(["remaining_endurance"])["remaining_endurance"]  # [s] at the present current
        if not math.isfinite(left):
            return math.inf
        if left <= step:
            return (p.time + left) / MINUTE
        p.step(step)


def hover(vehicle, fmu=DEFAULT_FMU):
    """Problem 1: hover endurance and the operating point ([1] eqs. (24)-(29)).

    With the discharge curve on, the endurance is flown through the FMU from the initial state of
    charge to the reserve (``_flown_endurance``); otherwise it is [1] eq. (22) at the start.

    Returns
    -------
    dict
        hover_endurance [min], hover_duty_cycle [%], hover_esc_current [A],
        hover_esc_voltage [V], hover_battery_current [A], hover_motor_speed [rpm],
        hover_battery_voltage [V] (at the start), hover_motor_current [A], and
        hover_motor_overcurrent, hover_esc_overcurrent, hover_battery_overcurrent.
    """
    with _instance(vehicle, HOVER_SETTINGS, fmu, trim=True, pitch=0.0) as p:
        outside = _settle(p, vehicle)
        out = p.get()
        curve = p.get(["battery.discharge_curve"])["battery.discharge_curve"]
        endurance = _flown_endurance(p) if curve else out["remaining_endurance"]
    return {"hover_endurance": endurance, "hover_duty_cycle": 100 * out["duty_cycle"],
            "hover_esc_current": out["esc_current"], "hover_esc_voltage": out["esc_voltage"],
            "hover_battery_current": out["battery_current"], "hover_motor_speed": out["motor_speed"],
            "hover_battery_voltage": out["battery_voltage"], **_currents(out, "hover"),
            **_flagged(vehicle, "hover", outside)}


def full_throttle(vehicle, fmu=DEFAULT_FMU):
    """Problem 2: currents, speed and efficiency at sigma = 1 ([1] eqs. (30)-(32)).

    Returns
    -------
    dict
        full_throttle_esc_current [A], ..._esc_voltage [V], ..._battery_current [A],
        ..._motor_speed [rpm], ..._efficiency [%], ..._motor_current [A], and
        ..._motor_overcurrent, ..._esc_overcurrent, ..._battery_overcurrent.
    """
    with _instance(vehicle, THRUST_SETTINGS, fmu, trim=False, throttle=1.0) as p:
        outside = _settle(p, vehicle)
        out = p.get()
    return {"full_throttle_esc_current": out["esc_current"], "full_throttle_esc_voltage": out["esc_voltage"],
            "full_throttle_battery_current": out["battery_current"],
            "full_throttle_motor_speed": out["motor_speed"], "full_throttle_efficiency": 100 * out["efficiency"],
            **_currents(out, "full_throttle"), **_flagged(vehicle, "full_throttle", outside)}


def max_load_and_pitch(vehicle, fmu=DEFAULT_FMU):
    """Problem 3: maximum load and maximum pitch at sigma = 0.8 ([1] eqs. (33)-(36)).

    Returns
    -------
    dict
        max_load [kg], max_pitch [deg], and max_pitch_rad [rad].
    """
    with _instance(vehicle, THRUST_SETTINGS, fmu, trim=False, throttle=MAX_LOAD_DUTY_CYCLE) as p:
        outside = _settle(p, vehicle)
        thrust = p.get(["total_thrust"])["total_thrust"]
    pitch = float(airframe.maximum_pitch(thrust, vehicle.weight))  # [1] eq. (36)
    return {"max_load": airframe.maximum_load(thrust, vehicle.weight) / G,  # [1] eq. (35)
            "max_pitch": math.degrees(pitch), "max_pitch_rad": pitch, **_flagged(vehicle, "max_load", outside)}


def _maximize(f, low, high):
    """Argmax of f over [low, high]: a sweep, then scipy's bounded search around the best point."""
    grid = np.linspace(low, high, SWEEP_POINTS)
    values = [f(x) for x in grid]
    i = int(np.argmax(values))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    best = minimize_scalar(lambda x: -f(x), bounds=(lo, hi), method="bounded",
                           options={"xatol": PITCH_TOLERANCE})
    x = best.x if -best.fun >= values[i] else grid[i]
    return x, f(x)


def throttle_sweep(vehicle, throttles, fmu=DEFAULT_FMU):
    """Motor speed [rpm], thrust of one rotor [N] and ESC current [A] at each throttle (Problem 2's settings).

    The thrust-speed and current-speed curves of [1] Figs. 7-8.
    """
    names = ("motor_speed", "thrust", "esc_current")
    rows = []
    with _instance(vehicle, THRUST_SETTINGS, fmu, trim=False) as p:
        for throttle in throttles:
            p.set(throttle=float(throttle))
            _settle(p, vehicle)
            rows.append(p.get(names))
    return {n: np.array([r[n] for r in rows]) for n in names}


def flight_sweep(vehicle, pitches, fmu=DEFAULT_FMU, head_wind=0.0):
    """V(theta) [m/s] and Z(theta) [m], over the ground in a head wind [m/s], at each pitch [rad]
    (Problem 4's settings)."""
    with _instance(vehicle, HOVER_SETTINGS, fmu, trim=True, head_wind=head_wind) as p:
        rows = []
        for pitch in pitches:
            p.set(pitch=float(pitch))
            _settle(p, vehicle)
            rows.append(p.get(["forward_speed", "ground_speed", "remaining_endurance"]))
    endurance = MINUTE * np.array([r["remaining_endurance"] for r in rows])  # [s]
    return {"speed": np.array([r["forward_speed"] for r in rows]),
            "distance": airframe.flight_distance(np.array([r["ground_speed"] for r in rows]), endurance)}


def forward_flight(vehicle, fmu=DEFAULT_FMU, max_pitch=None, head_wind=0.0):
    """Problem 4: maximum forward speed and flight distance over [0, theta_max] ([1] eqs. (37)-(43)).

    Parameters
    ----------
    max_pitch : float, optional
        theta_max [rad]; by default Problem 3's.
    head_wind : float, optional
        Wind against the flight [m/s]: the distance is then over the ground, Z = (V - w) T ([1] eq.
        (41) with the ground speed), and so is the pitch that maximises it.

    Returns
    -------
    dict
        max_speed [m/s] (through the air), max_distance [m] (over the ground), and the pitches [deg]
        where they occur.
    """
    if max_pitch is None:
        max_pitch = max_load_and_pitch(vehicle, fmu)["max_pitch_rad"]
    with _instance(vehicle, HOVER_SETTINGS, fmu, trim=True, head_wind=head_wind) as p:
        def flight(pitch):
            p.set(pitch=float(pitch))
            _settle(p, vehicle)
            return p.get(["forward_speed", "ground_speed", "remaining_endurance"])

        def speed(pitch):
            return flight(pitch)["forward_speed"]

        def distance(pitch):
            out = flight(pitch)
            return airframe.flight_distance(out["ground_speed"], MINUTE * out["remaining_endurance"])

        v_pitch, v_max = _maximize(speed, 0.0, max_pitch)  # [1] eq. (42)
        z_pitch, z_max = _maximize(distance, 0.0, max_pitch)  # [1] eq. (43)
    return {"max_speed": v_max, "max_distance": z_max, "max_speed_pitch": math.degrees(v_pitch),
            "max_distance_pitch": math.degrees(z_pitch)}


def fit_frontal_area(vehicle, max_speed, fmu=DEFAULT_FMU):
    """The S that makes Problem 4's V_max equal a published value.

    V is proportional to S^(-1/2) ([1] eq. (37)), so one run of Problem 4
    with the file's S gives the fit exactly.

    Returns
    -------
    float
        S. [m2]
    """
    area = vehicle.parameters["vehicle.frontal_area"]
    v = forward_flight(vehicle, fmu)["max_speed"]
    return area * (v / max_speed) ** 2


def all_problems(vehicle, fmu=DEFAULT_FMU, head_wind=0.0):
    """Problems 1-3, and 4 (in ``head_wind`` [m/s]) when the vehicle has a frontal area; the ratings
    of motor, ESC and battery; one dict of every quantity."""
    result = {**hover(vehicle, fmu), **full_throttle(vehicle, fmu)}
    p3 = max_load_and_pitch(vehicle, fmu)
    result.update(p3)
    if "vehicle.frontal_area" in vehicle.parameters and math.isfinite(p3["max_pitch_rad"]):
        result.update(forward_flight(vehicle, fmu, p3["max_pitch_rad"], head_wind))
    result.update(ratings(vehicle, fmu))
    return result


def rating_rows(result):
    """(case, part, current [A], rating [A] or None, margin [A] or None, exceeded) for hover and full
    throttle, from ``all_problems``'s result; the margin is the rating less the current."""
    rows = []
    for case in ("hover", "full_throttle"):
        for part in PARTS:
            current, rating = result[f"{case}_{part}_current"], result[f"{part}_max_current"]
            rows.append((case, part, current, rating, None if rating is None else rating - current,
                         result[f"{case}_{part}_overcurrent"]))
    return rows
