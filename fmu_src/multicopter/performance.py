"""The paper's four problems for many vehicles at once: the engine of sweeps and uncertainty bands.

Each function answers what ``validation/problems.py`` asks the FMU, with the
same settings per problem and the same code (``flight.operating_point`` and
``flight.outputs``), on a :class:`~.chain.Propulsion` whose attributes are
arrays, one vehicle per element. Results are in the units the problems
report (min, %, rpm, kg, deg), under the same names.

Settings per problem ([1]'s reading, ``docs/reading-the-paper.md``):
Problems 1 and 4 take the duty cycle against U_b with I_control; Problems 2
and 3 against the loaded U_e, without I_control.
"""
from dataclasses import replace

import numpy as np

from . import airframe, flight
from .interface import MINUTE

HOVER = {"loaded_supply": False}
THRUST = {"loaded_supply": True, "controller_current": 0.0}
MAX_LOAD_DUTY_CYCLE = 0.8  # [1] Section IV-C
G = 9.8  # [m/s2]: the paper's kg of maximum load
PARTS = ("motor", "esc", "battery")


def _inputs(weight, trim, throttle=0.0, pitch=0.0, head_wind=0.0):
    return {"trim": trim, "throttle": throttle, "weight": weight, "pitch": pitch, "climb_rate": 0.0,
            "head_wind": head_wind}


def _at_start(spec, inputs):
    """Every FMU output at the start of a flight, in the FMU's units."""
    state = flight.initial_state(spec)
    return flight.outputs(spec, state, flight.operating_point(spec, state, inputs))


def _currents(out, prefix):
    result = {f"{prefix}_{part}_current": out[f"{part}_current"] for part in PARTS}
    result.update({f"{prefix}_{part}_overcurrent": np.asarray(out[f"{part}_overcurrent"], bool) for part in PARTS})
    return result


def hover(spec, weight):
    """Problem 1 at the start of the flight ([1] eqs. (24)-(29)): validation.problems.hover's quantities.

    Parameters
    ----------
    spec : chain.Propulsion
        The vehicles (arrays), constant battery voltage.
    weight : float or array_like
        Total weight G. [N]

    Returns
    -------
    dict of ndarray
        hover_endurance [min] ([1] eq. (22)), hover_duty_cycle [%], hover_esc_current [A],
        hover_esc_voltage [V], hover_battery_current [A], hover_motor_speed [rpm],
        hover_battery_voltage [V], hover_motor_current [A], the three hover_*_overcurrent
        flags, and hover_throttle_saturated.
    """
    out = _at_start(replace(spec, **HOVER), _inputs(weight, True))
    return {"hover_endurance": out["remaining_endurance"], "hover_duty_cycle": 100 * out["duty_cycle"],
            "hover_esc_current": out["esc_current"], "hover_esc_voltage": out["esc_voltage"],
            "hover_battery_current": out["battery_current"], "hover_motor_speed": out["motor_speed"],
            "hover_battery_voltage": out["battery_voltage"], **_currents(out, "hover"),
            "hover_throttle_saturated": np.asarray(out["throttle_saturated"], bool)}


def full_throttle(spec, weight):
    """Problem 2 at sigma = 1 ([1] eqs. (30)-(32)): validation.problems.full_throttle's quantities.

    Returns
    -------
    dict of ndarray
        full_throttle_esc_current [A], ..._esc_voltage [V], ..._battery_current [A],
        ..._motor_speed [rpm], ..._efficiency [%], ..._motor_current [A] and the three
        ..._overcurrent flags.
    """
    out = _at_start(replace(spec, **THRUST), _inputs(weight, False, throttle=1.0))
    return {"full_throttle_esc_current": out["esc_current"], "full_throttle_esc_voltage": out["esc_voltage"],
            "full_throttle_battery_current": out["battery_current"],
            "full_throttle_motor_speed": out["motor_speed"], "full_throttle_efficiency": 100 * out["efficiency"],
            **_currents(out, "full_throttle")}


def max_load_and_pitch(spec, weight):
    """Problem 3 at sigma = 0.8 ([1] eqs. (33)-(36)).

    Returns
    -------
    dict of ndarray
        max_load [kg], max_pitch [deg] (nan where the thrust cannot hold the weight) and
        max_pitch_rad [rad].
    """
    thrust = _at_start(replace(spec, **THRUST), _inputs(weight, False, throttle=MAX_LOAD_DUTY_CYCLE))["total_thrust"]
    pitch = airframe.maximum_pitch(thrust, weight)  # [1] eq. (36)
    return {"max_load": airframe.maximum_load(thrust, weight) / G,  # [1] eq. (35)
            "max_pitch": np.degrees(pitch), "max_pitch_rad": pitch}


def _speed_and_distance(spec, weight, pitch, head_wind):
    out = _at_start(spec, _inputs(weight, True, pitch=pitch, head_wind=head_wind))
    return out["forward_speed"], airframe.flight_distance(out["ground_speed"], MINUTE * out["remaining_endurance"])


def forward_flight(spec, weight, max_pitch, head_wind=0.0, grid=41, tolerance=1e-9):
    """Problem 4 over [0, theta_max] ([1] eqs. (37)-(43)), every vehicle at once.

    Parameters
    ----------
    spec : chain.Propulsion
        The vehicles.
    weight : float or array_like
        Total weight G. [N]
    max_pitch : float or array_like
        theta_max, Problem 3's (nan: no flight). [rad]
    head_wind : float or array_like, optional
        Wind against the flight: the distance is over the ground. [m/s]
    grid : int, optional
        Pitches of the first sweep, as ``validation.problems`` takes them.
    tolerance : float, optional
        Width of the bracket the distance's maximum is refined to. [rad]

    Returns
    -------
    dict of ndarray
        max_speed [m/s] (V(theta_max): V rises with the pitch, [1] eq. (42)), max_distance [m] and
        max_distance_pitch [deg] ([1] eq. (43)).

    Notes
    -----
    The maximum of Z(theta) is bracketed on a grid per vehicle, then refined by golden-section
    search on all vehicles at once: the same maximum the harness finds with scipy's scalar search.
    """
    s = replace(spec, **HOVER)
    theta_max = np.asarray(max_pitch, dtype=float)
    fraction = np.linspace(0.0, 1.0, grid)[:, None]
    pitches = fraction * np.where(np.isfinite(theta_max), theta_max, 0.0)  # (grid, vehicles)
    speed_top, _ = _speed_and_distance(s, weight, pitches[-1], head_wind)
    z = np.stack([_speed_and_distance(s, weight, p, head_wind)[1] for p in pitches])
    return _refine(s, weight, pitches, z, np.argmax(z, axis=0), head_wind, tolerance, speed_top, theta_max)


def _refine(s, weight, pitches, z, best, head_wind, tolerance, speed_top, theta_max):
    """Golden-section refinement of each vehicle's grid maximum of Z (see forward_flight)."""
    grid = pitches.shape[0]
    columns = np.arange(z.shape[1])
    lo = pitches[np.maximum(best - 1, 0), columns]
    hi = pitches[np.minimum(best + 1, grid - 1), columns]
    ratio = (np.sqrt(5.0) - 1) / 2

    def distance(x):
        return _speed_and_distance(s, weight, x, head_wind)[1]

    a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    za, zb = distance(a), distance(b)
    while np.any(hi - lo > tolerance):
        left = za >= zb  # the maximum lies in [lo, b]: b becomes the new upper point
        hi = np.where(left, b, hi)
        lo = np.where(left, lo, a)
        new = np.where(left, hi - ratio * (hi - lo), lo + ratio * (hi - lo))
        znew = distance(new)
        a, b, za, zb = (np.where(left, new, b), np.where(left, a, new),
                        np.where(left, znew, zb), np.where(left, za, znew))
    x = np.where(za >= zb, a, b)
    zx = np.maximum(za, zb)
    grid_best = z[best, columns]
    pitch = np.where(zx >= grid_best, x, pitches[best, columns])
    flies = np.isfinite(theta_max).reshape(-1)
    shape = np.shape(theta_max)  # one vehicle in, one out
    return {"max_speed": np.where(flies, speed_top, np.nan).reshape(shape),
            "max_distance": np.where(flies, np.maximum(zx, grid_best), np.nan).reshape(shape),
            "max_distance_pitch": np.where(flies, np.degrees(pitch), np.nan).reshape(shape)}


def all_problems(spec, weight, problem4=False, head_wind=0.0):
    """Problems 1-3 (and 4) for every vehicle: validation.problems.all_problems's quantities."""
    result = {**hover(spec, weight), **full_throttle(spec, weight)}
    result.update(max_load_and_pitch(spec, weight))
    if problem4:
        result.update(forward_flight(spec, weight, result["max_pitch_rad"], head_wind))
    return result
