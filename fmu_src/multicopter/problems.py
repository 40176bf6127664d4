"""The paper's four problems, defined once, over a back end that evaluates the chain.

A back end answers two questions about a vehicle given as FMU parameter
values (names and units of ``interface.py``):

* ``start(settings, inputs, names=None)``: every FMU output (or those
  ``names`` lists, at least) at the start of a flight, with some parameters
  replaced by ``settings`` and at the FMU inputs ``inputs`` (values or
  arrays, one evaluation per element);
* ``hover_to_reserve(settings, inputs, step)``: the time [min] to the reserve,
  flying at those inputs with steps of ``step`` seconds (the battery voltage
  follows the charge on the discharge curve);

and ``parameter(name)`` gives a parameter's value. :class:`Model` is the
vectorised model (many vehicles at once, for sweeps and uncertainty bands);
``validation.backend.FmuBackend`` drives either FMU through fmpy, and
``validation.batch.NativeModel`` runs the native FMU's chain on whole arrays. All run
the code of :mod:`.flight`, so the functions below give the same numbers
through either, and a back end that could not do what a vehicle asks would
say so rather than approximate it.

Settings per problem ([1]'s reading, ``docs/reading-the-paper.md``):
Problems 1 and 4 take the duty cycle against U_b with I_control; Problems 2
and 3 against the loaded U_e, without I_control.

One piece: the paper's four problems defined once, with the settings each flies and the searches they share
(Problem 4's, the cruise pitch), so that every back end answers them alike.
"""
import math

import numpy as np

from . import airframe, battery, constants, flight, interface, motor, powertrain
from .constants import G
from .roots import bisect

HOVER = {"esc.loaded_supply": False}
THRUST = {"esc.loaded_supply": True, "vehicle.controller_current": 0.0}
MAX_LOAD_DUTY_CYCLE = 0.8  # [1] Section IV-C
PARTS = ("motor", "esc", "battery")  # what has a current rating, in the order reports give them
HOVER_STEP = 1.0  # [s]: with the discharge curve, Problem 1's hover is flown to the reserve at this step
PITCH_GRID = 41  # pitches of Problem 4's first sweep over [0, theta_max]
PITCH_TOLERANCE = 1e-9  # [rad]: the bracket Problem 4's distance maximum is refined to
SPEED_DEPENDENT = ("propeller.table_points", "propeller.reynolds_thrust_exponent",
                   "propeller.reynolds_power_exponent")
CRUISE_ITERATIONS = 60  # bisections of the pitch for a chosen airspeed: [0, theta_max] / 2^60, below round-off

# The unit of every quantity the problems give, by name (flags and ratings' None aside).
UNITS = {"hover_endurance": "min", "hover_duty_cycle": "%", "hover_esc_current": "A", "hover_esc_voltage": "V",
         "hover_battery_current": "A", "hover_motor_speed": "rpm", "hover_battery_voltage": "V",
         "hover_motor_current": "A", "hover_power": "W", "hover_shaft_power": "W", "hover_specific_thrust": "g/W",
         "motor_best_efficiency_current": "A", "motor_best_efficiency": "1",
         "full_throttle_esc_current": "A", "full_throttle_esc_voltage": "V", "full_throttle_battery_current": "A",
         "full_throttle_motor_speed": "rpm", "full_throttle_efficiency": "%", "full_throttle_motor_current": "A",
         "full_throttle_thrust_to_weight": "1", "max_load": "kg", "max_pitch": "deg", "max_pitch_rad": "rad",
         "max_speed": "m/s", "max_speed_pitch": "deg", "max_distance": "m", "max_distance_pitch": "deg",
         "cruise_speed": "m/s", "cruise_pitch": "deg", "cruise_battery_current": "A", "cruise_power": "W",
         "cruise_endurance": "min", "cruise_range": "m",
         "motor_max_current": "A", "esc_max_current": "A", "battery_max_current": "A"}


def inputs(weight, trim, throttle=0.0, pitch=0.0, head_wind=0.0):
    """The FMU inputs of a problem: level flight, no climb."""
    return {"trim": trim, "throttle": throttle, "weight": weight, "pitch": pitch, "climb_rate": 0.0,
            "head_wind": head_wind}


FLOWN = ("hover", "full_throttle", "max_load", "max_speed", "max_range")  # what ``flown`` can say


def flown(problem, weight, pitch=0.0, head_wind=0.0):
    """What a problem flies: the parameter settings and the FMU inputs, for a host to fly it too.

    Parameters
    ----------
    problem : str
        One of FLOWN: Problem 1's hover, Problem 2's full throttle, Problem 3's maximum load (sigma = 0.8), or
        Problem 4's flight at the pitch of the maximum speed or of the maximum range.
    weight : float or array_like
        Total weight G. [N]
    pitch : float or array_like, optional
        Problem 4's pitch (theta_max for max_speed, the best pitch for max_range). [rad]
    head_wind : float or array_like, optional
        Problem 4's head wind. [m/s]

    Returns
    -------
    (dict, dict)
        The settings (FMU parameters the problem replaces) and the inputs.
    """
    if problem == "hover":
        return HOVER, inputs(weight, True)
    if problem == "full_throttle":
        return THRUST, inputs(weight, False, throttle=1.0)
    if problem == "max_load":
        return THRUST, inputs(weight, False, throttle=MAX_LOAD_DUTY_CYCLE)
    if problem in ("max_speed", "max_range"):
        return HOVER, inputs(weight, True, pitch=pitch, head_wind=head_wind)
    raise ValueError(f"problem {problem!r}: allowed {', '.join(FLOWN)}")


class Model:
    """The vectorised back end: the flight model on FMU parameter values that may be arrays.

    Parameters
    ----------
    values : dict
        FMU parameter values by name, in the FMU's units; a parameter left
        out takes its start value. Arrays give one vehicle per element.
    """

    def __init__(self, values):
        self.values = {v.name: v.start for v in interface.PARAMETERS} | dict(values)
        self._flights = {}  # settings -> (spec, initial state): Problem 4's search asks the same spec ~100 times

    def parameter(self, name):
        return self.values[name]

    def _flight(self, settings):
        key = tuple(sorted(settings.items()))
        if key not in self._flights:
            spec = flight.propulsion({**self.values, **settings})
            self._flights[key] = spec, flight.initial_state(spec)
        return self._flights[key]

    def start(self, settings, inputs, names=None):
        spec, state = self._flight(settings)
        with np.errstate(all="ignore"):
            return flight.outputs(spec, state, flight.operating_point(spec, state, inputs), names)

    def hover_to_reserve(self, settings, inputs, step):
        """Explicit Euler at ``step``, as the FMU integrates: each flight until the reserve is within its next
        step, where [1] eq. (22) at that step's current gives the rest. [min]"""
        spec, state = self._flight(settings)
        shape = np.broadcast_shapes(*(np.shape(x) for x in (*self.values.values(), *inputs.values())))
        done = np.zeros(shape, bool)
        result = np.full(shape, math.inf)
        time = 0.0
        with np.errstate(all="ignore"):
            while not np.all(done):
                point = flight.operating_point(spec, state, inputs)
                left = constants.MINUTE * flight.state_outputs(spec, state, point)["remaining_endurance"]  # [s]
                finish = ~done & (left <= step)
                result = np.where(finish, (time + left) / constants.MINUTE, result)
                done = done | finish | ~np.isfinite(left)
                if np.all(done):
                    break
                state, _ = flight.advance(spec, state, point, step, time)
                time += step
        return result if result.ndim else float(result)


def _currents(out, prefix):
    """The three rated currents, and whether each exceeds its rating (the FMU's flags)."""
    result = {f"{prefix}_{part}_current": out[f"{part}_current"] for part in PARTS}
    result.update({f"{prefix}_{part}_overcurrent": _flag(out[f"{part}_overcurrent"]) for part in PARTS})
    return result


def _flag(x):
    """A bool for one vehicle, an array for many."""
    return powertrain.plain(np.asarray(x, dtype=bool))


def speed_dependent(backend):
    """Whether the propeller's coefficients depend on its speed (a table, a Reynolds factor): then each
    problem says whether its speed lies outside the coefficients' data."""
    return bool(np.any([np.any(np.asarray(backend.parameter(n)) != 0) for n in SPEED_DEPENDENT]))


def _extrapolated(backend, out, prefix):
    return {f"{prefix}_propeller_extrapolated": _flag(out["propeller_extrapolated"])} \
        if speed_dependent(backend) else {}


def hover(backend, weight):
    """Problem 1: hover endurance and the operating point ([1] eqs. (24)-(29)).

    Parameters
    ----------
    backend : Model or an FMU back end
        The vehicle(s).
    weight : float or array_like
        Total weight G. [N]

    Returns
    -------
    dict
        hover_endurance [min] ([1] eq. (22) at the start; with the discharge
        curve, flown to the reserve at HOVER_STEP), hover_duty_cycle [%],
        hover_esc_current [A], hover_esc_voltage [V], hover_battery_current
        [A], hover_motor_speed [rpm], hover_battery_voltage [V] (at the
        start), hover_motor_current [A], the three hover_*_overcurrent flags,
        hover_throttle_saturated, and hover_propeller_extrapolated where the
        coefficients depend on the speed.

    Notes
    -----
    Where the trim needs a duty cycle above 1 (``hover_throttle_saturated``) the vehicle cannot hover: every
    figure is nan and every overcurrent flag false, where [1] would report the point at sigma = 1. That point is
    no hover (its thrust falls short of the weight), and it would contradict Problem 2: Problem 1's supply is
    unloaded, so its sigma = 1 turns the rotors faster than full throttle does. ``not_possible`` says why.
    """
    settings, at = flown("hover", weight)
    out = backend.start(settings, at)
    endurance = out["remaining_endurance"]
    curve = np.asarray(backend.parameter("battery.discharge_curve"), bool)
    if np.any(curve):
        endurance = np.where(curve, backend.hover_to_reserve(settings, at, HOVER_STEP), endurance)
    power = out["battery_voltage"] * out["battery_current"]  # [W]
    rotors = np.asarray(backend.parameter("vehicle.rotor_count"))
    no_load, resistance = backend.parameter("motor.no_load_current"), backend.parameter("motor.resistance")
    saturated = np.asarray(out["throttle_saturated"], dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        result = {"hover_endurance": endurance, "hover_duty_cycle": 100 * out["duty_cycle"],
                  "hover_esc_current": out["esc_current"], "hover_esc_voltage": out["esc_voltage"],
                  "hover_battery_current": out["battery_current"], "hover_motor_speed": out["motor_speed"],
                  "hover_battery_voltage": out["battery_voltage"], **_currents(out, "hover"),
                  "hover_power": power,
                  "hover_shaft_power": rotors * out["torque"] * out["motor_speed"] * constants.RPM,  # n_r M w [W]
                  "hover_specific_thrust": np.asarray(weight) / G * 1000 / power,  # [gram-force / W]
                  "motor_best_efficiency_current": motor.best_efficiency_current(out["motor_voltage"], no_load,
                                                                                 resistance),
                  "motor_best_efficiency": motor.best_efficiency(out["motor_voltage"], no_load, resistance)}
    result = {k: _flag(np.asarray(v) & ~saturated) if k.endswith("_overcurrent") else
              _number(np.where(saturated, np.nan, v)) for k, v in result.items()}
    return {**result, "hover_throttle_saturated": _flag(saturated), **_extrapolated(backend, out, "hover")}


def full_throttle(backend, weight):
    """Problem 2: currents, speed and efficiency at sigma = 1 ([1] eqs. (30)-(32)).

    Returns
    -------
    dict
        full_throttle_esc_current [A], ..._esc_voltage [V], ..._battery_current [A],
        ..._motor_speed [rpm], ..._efficiency [%], ..._motor_current [A], the three
        ..._overcurrent flags, and ..._propeller_extrapolated where it applies.
    """
    out = backend.start(*flown("full_throttle", weight))
    return {"full_throttle_esc_current": out["esc_current"], "full_throttle_esc_voltage": out["esc_voltage"],
            "full_throttle_battery_current": out["battery_current"],
            "full_throttle_motor_speed": out["motor_speed"], "full_throttle_efficiency": 100 * out["efficiency"],
            "full_throttle_thrust_to_weight": out["total_thrust"] / np.asarray(weight),
            **_currents(out, "full_throttle"), **_extrapolated(backend, out, "full_throttle")}


def max_load_and_pitch(backend, weight):
    """Problem 3: maximum load and maximum pitch at sigma = 0.8 ([1] eqs. (33)-(36)).

    Returns
    -------
    dict
        max_load [kg], max_pitch [deg] (nan where the thrust cannot hold the weight), max_pitch_rad
        [rad], and max_load_propeller_extrapolated where it applies.
    """
    out = backend.start(*flown("max_load", weight))
    thrust = out["total_thrust"]
    with np.errstate(invalid="ignore"):
        pitch = airframe.maximum_pitch(thrust, weight)  # [1] eq. (36)
    return {"max_load": _number(airframe.maximum_load(thrust, weight) / G),  # [1] eq. (35)
            "max_pitch": _number(np.degrees(pitch)), "max_pitch_rad": _number(pitch),
            **_extrapolated(backend, out, "max_load")}


def _number(x):
    """A float for one vehicle, an array for many."""
    return powertrain.plain(np.asarray(x, dtype=float))


def flight_curve(backend, weight, pitch, head_wind=0.0):
    """V(theta) [m/s] and Z(theta) [m] (over the ground in a head wind [m/s]) at pitches [rad], Problem 4's
    settings ([1] eqs. (37)-(41))."""
    out = backend.start(*flown("max_speed", weight, pitch, head_wind),
                        names=("forward_speed", "ground_speed", "remaining_endurance"))
    return out["forward_speed"], airframe.flight_distance(out["ground_speed"],
                                                          constants.MINUTE * out["remaining_endurance"])


def throttle_curve(backend, weight, throttle):
    """Motor speed [rpm], thrust of one rotor [N] and ESC current [A] at throttles, Problem 2's settings (the
    thrust-speed and current-speed curves of [1] Figs. 7-8)."""
    out = backend.start(THRUST, inputs(weight, False, throttle=throttle))
    return {k: out[k] for k in ("motor_speed", "thrust", "esc_current")}


def forward_flight(backend, weight, max_pitch, head_wind=0.0):
    """Problem 4: maximum forward speed and flight distance over [0, theta_max] ([1] eqs. (37)-(43)).

    Parameters
    ----------
    backend : Model or an FMU back end
        The vehicle(s).
    weight : float or array_like
        Total weight G. [N]
    max_pitch : float or array_like
        theta_max, Problem 3's (nan: no flight). [rad]
    head_wind : float or array_like, optional
        Wind against the flight: the distance, and the pitch that maximises
        it, are over the ground, Z = (V - w) T. [m/s]

    Returns
    -------
    dict
        max_speed [m/s] (through the air: V(theta_max), since V rises with
        the pitch, [1] eq. (42)), max_speed_pitch [deg], max_distance [m] and
        max_distance_pitch [deg] ([1] eq. (43)); max_distance_no_headway,
        True where the head wind reaches the airspeed at every pitch: then
        max_distance and its pitch are nan, never a negative distance.

    Notes
    -----
    The maximum of Z(theta) is bracketed on a grid of PITCH_GRID pitches per
    vehicle, then refined by golden-section search, every vehicle at once,
    to PITCH_TOLERANCE.
    """
    theta_max = np.asarray(max_pitch, dtype=float)
    flies = np.isfinite(theta_max)
    top = np.where(flies, theta_max, 0.0)
    pitches = np.linspace(0.0, 1.0, PITCH_GRID).reshape((-1,) + (1,) * top.ndim) * top  # (grid, *vehicles)
    speed_top, _ = flight_curve(backend, weight, top, head_wind)
    _, z = flight_curve(backend, weight, pitches, head_wind)
    best = np.argmax(z, axis=0)
    grid_best = np.take_along_axis(z, best[None], 0)[0]
    lo = np.take_along_axis(pitches, np.maximum(best - 1, 0)[None], 0)[0]
    hi = np.take_along_axis(pitches, np.minimum(best + 1, PITCH_GRID - 1)[None], 0)[0]
    x, zx = _golden_maximum(lambda p: flight_curve(backend, weight, p, head_wind)[1], lo, hi)
    pitch = np.where(zx >= grid_best, x, np.take_along_axis(pitches, best[None], 0)[0])
    distance = np.maximum(zx, grid_best)
    headway = flies & (distance > 0)
    return {"max_speed": _number(np.where(flies, speed_top, np.nan)),
            "max_speed_pitch": _number(np.where(flies, np.degrees(top), np.nan)),
            "max_distance": _number(np.where(headway, distance, np.nan)),
            "max_distance_pitch": _number(np.where(headway, np.degrees(pitch), np.nan)),
            "max_distance_no_headway": _flag(flies & ~headway)}


def pitch_for_speed(backend, weight, speed, max_pitch, head_wind=0.0):
    """The pitch of steady level flight at an airspeed, through a back end: [1] eq. (37) as the back end flies it.

    Parameters
    ----------
    backend, weight, max_pitch, head_wind :
        As ``cruise``.
    speed : float or array_like
        Airspeed, >= 0. [m/s]

    Returns
    -------
    (ndarray, ndarray, ndarray)
        The pitch [rad] (0 where unreachable), whether the speed is reachable (at most V(theta_max), theta_max
        finite), and V(theta_max) [m/s].

    Notes
    -----
    V rises with the pitch, so the pitch is found by bisection over [0, theta_max], CRUISE_ITERATIONS halvings
    (``roots.bisect``), every vehicle at once.
    """
    theta_max = np.asarray(max_pitch, dtype=float)
    target = np.asarray(speed, dtype=float)
    top = np.where(np.isfinite(theta_max), theta_max, 0.0)
    speed_top, _ = flight_curve(backend, weight, top, head_wind)
    reachable = np.isfinite(theta_max) & (target <= speed_top)
    shape = np.broadcast_shapes(top.shape, target.shape)
    lo, hi = bisect(lambda pitch: flight_curve(backend, weight, pitch, head_wind)[0] < target, np.zeros(shape),
                    np.broadcast_to(top, shape), CRUISE_ITERATIONS)
    return np.where(reachable, (lo + hi) / 2, 0.0), reachable, speed_top


def cruise(backend, weight, speed, max_pitch, head_wind=0.0):
    """Flight time and range at an airspeed the user picks (eCalc's "at speed" figures), in a head wind.

    Parameters
    ----------
    backend : Model or an FMU back end
        The vehicle(s).
    weight : float or array_like
        Total weight G. [N]
    speed : float or array_like
        Airspeed, >= 0. [m/s]
    max_pitch : float or array_like
        theta_max, Problem 3's (nan: no flight). [rad]
    head_wind : float or array_like, optional
        Wind against the flight. [m/s]

    Returns
    -------
    dict
        cruise_speed [m/s], cruise_pitch [deg] (the pitch whose V(theta), [1]
        eq. (37), is the speed), cruise_battery_current [A], cruise_power [W],
        cruise_endurance [min] ([1] eq. (22)) and cruise_range [m] (over the
        ground, [1] eq. (41) with the ground speed); cruise_unreachable, True
        where the speed exceeds V(theta_max) (then all nan), and
        cruise_no_headway, True where the head wind reaches the speed (then
        the range is nan).

    Notes
    -----
    The pitch is ``pitch_for_speed``'s.
    """
    target = np.asarray(speed, dtype=float)
    pitch, reachable, _ = pitch_for_speed(backend, weight, target, max_pitch, head_wind)
    out = backend.start(HOVER, inputs(weight, True, pitch=pitch, head_wind=head_wind))
    ground = target - np.asarray(head_wind, dtype=float)
    endurance = out["remaining_endurance"]
    with np.errstate(invalid="ignore"):
        distance = airframe.flight_distance(ground, constants.MINUTE * endurance)

    def where(x):
        return _number(np.where(reachable, x, np.nan))

    return {"cruise_speed": _number(np.broadcast_to(target, pitch.shape)), "cruise_pitch": where(np.degrees(pitch)),
            "cruise_battery_current": where(out["battery_current"]),
            "cruise_power": where(out["battery_voltage"] * out["battery_current"]),
            "cruise_endurance": where(endurance), "cruise_range": where(np.where(ground > 0, distance, np.nan)),
            "cruise_unreachable": _flag(~reachable), "cruise_no_headway": _flag(reachable & (ground <= 0))}


def _golden_maximum(f, lo, hi):
    """Golden-section search for the maximum of f in [lo, hi], elementwise, to PITCH_TOLERANCE: (x, f(x))."""
    ratio = (np.sqrt(5.0) - 1) / 2
    a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    fa, fb = f(a), f(b)
    while np.any(hi - lo > PITCH_TOLERANCE):
        left = fa >= fb  # the maximum lies in [lo, b]: b becomes the new upper point
        hi, lo = np.where(left, b, hi), np.where(left, lo, a)
        new = np.where(left, hi - ratio * (hi - lo), lo + ratio * (hi - lo))
        fnew = f(new)
        a, b, fa, fb = (np.where(left, new, b), np.where(left, a, new),
                        np.where(left, fnew, fb), np.where(left, fa, fnew))
    return np.where(fa >= fb, a, b), np.maximum(fa, fb)


def ratings(backend):
    """The current ratings of the vehicle's motor, ESC and battery.

    Returns
    -------
    dict
        motor_max_current, esc_max_current [A]; battery_max_current [A],
        C_b K_b ([1] eq. (23)), None (nan for many) where the pack has no
        rating (K_b = 0).
    """
    rate = np.asarray(backend.parameter("battery.max_discharge_rate"), dtype=float)
    pack = battery.max_battery_current(np.asarray(backend.parameter("battery.capacity")) * constants.MAH,
                                       rate * constants.PER_HOUR)
    pack = np.where(rate > 0, pack, np.nan)
    return {"motor_max_current": _number(backend.parameter("motor.max_current")),
            "esc_max_current": _number(backend.parameter("esc.max_current")),
            "battery_max_current": (None if np.isnan(pack) else float(pack)) if pack.ndim == 0 else pack}


def all_problems(backend, weight, problem4=True, head_wind=0.0, speed=None):
    """Problems 1-3, and 4 (in ``head_wind`` [m/s]) where ``problem4`` and the vehicle flies; the cruise at
    ``speed`` [m/s] where given (with Problem 4); the ratings.

    Returns
    -------
    dict
        Every quantity of :func:`hover`, :func:`full_throttle`,
        :func:`max_load_and_pitch`, :func:`forward_flight`, :func:`cruise` and
        :func:`ratings`.
    """
    result = {**hover(backend, weight), **full_throttle(backend, weight)}
    result.update(max_load_and_pitch(backend, weight))
    if problem4 and np.any(np.isfinite(result["max_pitch_rad"])):
        result.update(forward_flight(backend, weight, result["max_pitch_rad"], head_wind))
        if speed is not None:
            result.update(cruise(backend, weight, speed, result["max_pitch_rad"], head_wind))
    result.update(ratings(backend))
    return result


def not_possible(result):
    """What the vehicle of ``all_problems``'s result (one vehicle) cannot do, and why: {problem: reason}, in the
    words the answers print (``hover: not possible, ...``); empty when it can do every problem."""
    reasons = {}
    if result["hover_throttle_saturated"]:
        reasons["hover"] = (f"the trim needs more than full throttle: at a duty cycle of 1 the rotors lift "
                            f"{result['full_throttle_thrust_to_weight']:.3g} of the weight (Problem 2): no hover "
                            "figures")
    if result["max_load"] < 0:
        reasons["max_load"] = (f"at a duty cycle of {MAX_LOAD_DUTY_CYCLE:g} the rotors lift {-result['max_load']:.4g} "
                               "kg less than the weight: no load and no pitch, so no forward flight")
    return reasons


def contradictions(result):
    """Figures of ``all_problems``'s result (one vehicle) that read against each other, each with why: the paper's
    problems fly the supply differently (Problem 1 unloaded, Problem 2 loaded: [1] Section IV)."""
    said = []
    hover, full = result["hover_motor_speed"], result["full_throttle_motor_speed"]
    if hover > full:
        said.append(f"the hover speed {hover:.5g} rpm is above the full-throttle speed {full:.5g} rpm: Problem 1 "
                    "flies the battery unloaded and Problem 2 loaded, and loaded the pack cannot hold this hover "
                    "(it is at the edge of what the vehicle can lift)")
    return said


def rating_rows(result):
    """(case, part, current [A], rating [A] or None, margin [A] or None, exceeded) for hover (where the vehicle
    hovers) and full throttle, from ``all_problems``'s result for one vehicle; the margin is the rating less the
    current."""
    rows = []
    for case in ("hover", "full_throttle"):
        for part in PARTS:
            current, rating = result[f"{case}_{part}_current"], result[f"{part}_max_current"]
            if current != current:
                continue  # no such case: the vehicle cannot hover
            rows.append((case, part, current, rating, None if rating is None else rating - current,
                         result[f"{case}_{part}_overcurrent"]))
    return rows
