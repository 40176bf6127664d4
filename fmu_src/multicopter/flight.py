"""A flight through the propulsion chain: the FMU's behaviour as plain model code.

The FMU adapters (the pythonfmu slave, and the native FMU that mirrors this
module) hold the variable values and a :class:`FlightState`; everything they
report and integrate comes from here:

* :func:`propulsion` maps FMU parameter values (the units of ``interface.py``)
  to a :class:`~.chain.Propulsion` in SI units;
* :func:`checked_propulsion` and :func:`input_problems` say what is wrong
  with the values, naming the variable, its value and the allowed range;
* :func:`operating_point` evaluates the chain at the inputs;
* :func:`advance` integrates the battery charge and the distance over a step
  (explicit Euler: the operating point at the step's start holds through it),
  stopping at an empty battery, and returns the events of the step;
* :func:`outputs` gives every FMU output, in the FMU's units.

Everything works on floats and on numpy arrays (one flight per element), but
for the trim/throttle mode, which is one for all elements.
"""
import math
from dataclasses import dataclass, fields

import numpy as np

from . import battery, chain, interface

# The chain's outputs that the operating point gives directly; the rest follow the flight state.
POINT_OUTPUTS = tuple(v for v in interface.OUTPUTS if v.field in {f.name for f in fields(chain.OperatingPoint)})


def propulsion(values):
    """The vehicle of a set of FMU parameter values.

    Parameters
    ----------
    values : dict
        FMU parameter values by variable name, in the FMU's units
        (``interface.py``); a parameter left out takes its start value.
        Values may be arrays.

    Returns
    -------
    chain.Propulsion
        In SI units. Reals are numpy floats, so that a degenerate parameter
        set gives inf or nan (see :func:`point_problem`) rather than raising.
    """
    return chain.Propulsion(**{v.field: (np.asarray(values[v.name], dtype=np.float64) * v.to_si
                                         if v.type == "Real" else values[v.name])
                               for v in interface.PARAMETERS if v.name in values})


def checked_propulsion(values):
    """The vehicle of a complete set of FMU parameter values, and what is wrong with them.

    Parameters
    ----------
    values : dict
        Every FMU parameter by name, in the FMU's units.

    Returns
    -------
    (chain.Propulsion or None, list of str)
        The vehicle, or None with every problem as a message naming the
        variable, its value and the allowed range. Out-of-range values come
        first; when there are none, the two conditions that involve several
        parameters: the motor must have a back-EMF (I_m0 R_m < U_m0, [1]
        eq. (61)) and the blade lift (alpha_ab > 0, [1] eq. (6)).
    """
    problems = [p for p in (v.problem(values[v.name]) for v in interface.PARAMETERS) if p]
    if problems:
        return None, problems
    spec = propulsion(values)
    if not spec.back_emf_constant > 0:
        problems.append(f"motor.no_load_current = {values['motor.no_load_current']!r} A with "
                        f"motor.resistance = {values['motor.resistance']!r} Ohm leaves no back-EMF: "
                        f"allowed no_load_current * resistance < motor.no_load_voltage "
                        f"= {values['motor.no_load_voltage']!r} V")
    if not spec.thrust_coefficient > 0:
        problems.append(f"propeller.zero_lift_angle = {values['propeller.zero_lift_angle']!r} rad "
                        f"leaves the blade no lift: allowed < downwash_factor * atan(pitch / (pi * "
                        f"diameter))")
    return (None if problems else spec), problems


def input_problems(values):
    """Every input out of its range, as messages naming it (``interface.INPUTS`` order)."""
    return [p for p in (v.problem(values[v.name]) for v in interface.INPUTS) if p]


def operating_point(spec, trim, throttle, weight, pitch):
    """The chain at the FMU's inputs.

    Parameters
    ----------
    spec : chain.Propulsion
        The vehicle.
    trim : bool
        True: the duty cycle that holds level flight ([1] Problems 1, 4);
        False: ``throttle`` drives the chain ([1] Problems 2, 3).
    throttle : float or array_like
        Commanded duty cycle sigma. [1]
    weight : float or array_like
        Total weight G. [N]
    pitch : float or array_like
        Pitch angle theta. [rad]

    Returns
    -------
    chain.OperatingPoint
        Possibly not finite where the parameters are beyond what the model
        can evaluate: see :func:`point_problem`.
    """
    with np.errstate(all="ignore"):
        if trim:
            return chain.trim_point(spec, weight, pitch)
        return chain.throttle_point(spec, throttle, weight, pitch)


def point_problem(point, values):
    """A message naming what is not finite in a scalar operating point; None when it all is."""
    infinite = [k for k, v in point.as_dict().items() if not math.isfinite(float(v))]
    if not infinite:
        return None
    return (f"the operating point is not finite ({', '.join(infinite)}) at weight = {values['weight']!r} N, "
            f"pitch = {values['pitch']!r} rad, throttle = {values['throttle']!r}: the parameters are beyond "
            f"what the model can evaluate")


@dataclass(frozen=True)
class FlightState:
    """What evolves during a flight, besides the inputs.

    Attributes
    ----------
    used_charge : Charge drawn since the start. [C]
    distance : Distance flown, the integral of the forward speed. [m]
    reserve_reached : The remaining charge has reached C_min.
    empty : The battery is empty: no further step.
    saturated : The trim needed sigma > 1 at the last evaluation (so that a
        host is warned once per episode, when it starts).
    """

    used_charge: float = 0.0
    distance: float = 0.0
    reserve_reached: bool = False
    empty: bool = False
    saturated: bool = False


@dataclass(frozen=True)
class StepEvents:
    """What happened during one step; nan where it did not.

    Attributes
    ----------
    reserve_at : Time the charge reached the reserve. [s]
    empty_at : Time the battery emptied; the step stops there. [s]
    """

    reserve_at: float = math.nan
    empty_at: float = math.nan


def initial_charge(spec):
    """Charge at the start, C_b times the initial state of charge. [C]"""
    return spec.initial_state_of_charge * spec.capacity


def reserve_charge(spec):
    """C_min, the charge kept in reserve ([1] eq. (22)). [C]"""
    return spec.reserve_fraction * spec.capacity


def remaining_charge(spec, state):
    """Charge left in the battery. [C]"""
    return np.maximum(initial_charge(spec) - state.used_charge, 0.0)


def initial_state(spec):
    """The state at the start of a flight: nothing drawn, the reserve flag as the initial charge says."""
    return FlightState(reserve_reached=_plain(remaining_charge(spec, FlightState()) <= reserve_charge(spec)))


def _plain(x):
    """A Python float or bool from a 0-d result (saved states are JSON); arrays as they are."""
    return x.item() if np.ndim(x) == 0 and hasattr(x, "item") else x


def advance(spec, state, point, step, time=0.0):
    """Integrate the charge and the distance over one step at a constant operating point.

    Parameters
    ----------
    spec : chain.Propulsion
        The vehicle.
    state : FlightState
        The state at the step's start.
    point : chain.OperatingPoint
        The operating point through the step.
    step : float or array_like
        Step size. [s]
    time : float or array_like, optional
        Time at the step's start, for the events. [s]

    Returns
    -------
    (FlightState, StepEvents)
        The state at the step's end, or where the battery empties within the
        step (all its charge used, the distance flown until then).

    Notes
    -----
    The reserve flag rises when the remaining charge reaches C_min ([1]
    eq. (22)); the time is interpolated within the step. A step in which the
    battery empties reports only the emptying (the reserve flag rises with it).
    """
    current, speed = point.battery_current, point.forward_speed
    remaining = remaining_charge(spec, state)
    reserve = reserve_charge(spec)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        duration = remaining / current  # until empty [s]
        empties = (current * step >= remaining) & (current > 0)
        used = np.where(empties, initial_charge(spec), state.used_charge + current * step)
        distance = state.distance + speed * np.where(empties, duration, step)
        rises = ~empties & ~np.asarray(state.reserve_reached) & \
            (np.maximum(initial_charge(spec) - used, 0.0) <= reserve)
        reserve_at = np.where(rises, time + (remaining - reserve) / current, math.nan)
        empty_at = np.where(empties, time + duration, math.nan)
    new = FlightState(used_charge=_plain(used), distance=_plain(distance),
                      reserve_reached=_plain(state.reserve_reached | empties | rises),
                      empty=_plain(state.empty | empties), saturated=state.saturated)
    return new, StepEvents(reserve_at=_plain(reserve_at), empty_at=_plain(empty_at))


def outputs(spec, state, point):
    """Every FMU output, by variable name, in the FMU's units (``interface.py``).

    Parameters
    ----------
    spec : chain.Propulsion
        The vehicle.
    state : FlightState
        The flight so far.
    point : chain.OperatingPoint
        The present operating point.

    Returns
    -------
    dict
        Reals as numpy floats (or arrays), flags as booleans.
    """
    with np.errstate(over="ignore"):  # values near the float range overflow to inf in the FMU's units, quietly
        out = {v.name: (getattr(point, v.field) / v.to_si if v.type == "Real" else getattr(point, v.field))
               for v in POINT_OUTPUTS}
        remaining = remaining_charge(spec, state)
        out["remaining_capacity"] = remaining / interface.MAH
        out["state_of_charge"] = remaining / spec.capacity
        out["remaining_endurance"] = battery.endurance(remaining, reserve_charge(spec),
                                                       point.battery_current) / interface.MINUTE  # [1] eq. (22)
    out["distance"] = state.distance
    out["reserve_reached"] = state.reserve_reached
    return out
