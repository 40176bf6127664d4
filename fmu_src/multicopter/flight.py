"""A flight through the propulsion chain: the FMU's behaviour as plain model code.

The FMU adapters (the pythonfmu slave, and the native FMU that mirrors this
module) hold the variable values and a :class:`FlightState`; everything they
report and integrate comes from here:

* :func:`propulsion` maps FMU parameter values (the units of ``interface.py``)
  to a :class:`~.powertrain.Propulsion` in SI units;
* :func:`checked_propulsion` and :func:`input_problems` say what is wrong
  with the values, naming the variable, its value and the allowed range;
* :func:`operating_point` evaluates the chain at the inputs;
* :func:`advance` integrates the battery charge and the distance over a step
  (explicit Euler: the operating point at the step's start holds through it),
  stopping at an empty battery, and returns the events of the step;
* :func:`outputs` gives every FMU output, in the FMU's units.

Everything works on floats and on numpy arrays (one flight per element), but
for the trim/throttle mode, which is one for all elements.

One piece: the FMU's whole behaviour as model code, which both adapters and policy.c follow line for line.
"""
import math
from dataclasses import fields, replace
from typing import NamedTuple

import numpy as np

from . import battery, constants, interface, messages, powertrain

# The chain's outputs that the operating point gives directly; the rest follow the flight state.
POINT_OUTPUTS = tuple(v for v in interface.OUTPUTS if v.field in {f.name for f in fields(powertrain.OperatingPoint)})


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
    powertrain.Propulsion
        In SI units. Reals are numpy floats, so that a degenerate parameter
        set gives inf or nan (see :func:`point_problem`) rather than raising.
        An indexed parameter's elements (``propeller.table[k].speed``, ...)
        make one array, the elements on its last axis.
    """
    def si(v, x):  # x * 1.0 is x to the bit: an array already in SI is not copied, a number becomes a numpy float
        if v.type != "Real":
            return x
        x = np.asarray(x, dtype=np.float64)
        return x * v.to_si if v.to_si != 1.0 else x[()]

    fields = {v.field: si(v, values[v.name]) for v in interface.PARAMETERS if v.index is None and v.name in values}
    for field, elements in INDEXED.items():
        if any(v.name in values for v in elements):
            fields[field] = np.stack(np.broadcast_arrays(*(si(v, values.get(v.name, v.start)) for v in elements)),
                                     axis=-1)
    return powertrain.Propulsion(**fields)


# The indexed parameters' elements, in order, by Propulsion field.
INDEXED = {}
for _v in interface.PARAMETERS:
    if _v.index is not None:
        INDEXED.setdefault(_v.field, []).append(_v)


def checked_propulsion(values):
    """The vehicle of a complete set of FMU parameter values, and what is wrong with them.

    Parameters
    ----------
    values : dict
        Every FMU parameter by name, in the FMU's units.

    Returns
    -------
    (powertrain.Propulsion or None, list of str)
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
        problems.append(messages.NO_BACK_EMF.format(*(repr(values[f"motor.{k}"]) for k in (
            "no_load_current", "resistance", "no_load_voltage"))))
    if not spec.thrust_coefficient > 0:
        problems.append(messages.NO_LIFT.format(repr(values["propeller.zero_lift_angle"])))
    if values["battery.discharge_curve"]:
        problems += _curve_problems(values)
    problems += table_problems(values)
    return (None if problems else spec), problems


def table_problems(values):
    """The measured propeller table's points in use that cannot be: speeds not rising, a coefficient of 0."""
    problems = []
    points = values["propeller.table_points"]
    speeds = [values[f"propeller.table[{k}].speed"] for k in range(1, points + 1)]
    for k in range(1, points):
        if not speeds[k] > speeds[k - 1]:
            problems.append(messages.TABLE_SPEEDS.format(k + 1, repr(speeds[k]), k, repr(speeds[k - 1]), points))
    for k in range(1, points + 1):
        for c in ("thrust_coefficient", "power_coefficient"):
            if values[f"propeller.table[{k}].{c}"] == 0:
                problems.append(messages.TABLE_ZERO.format(k, c, points, f"{interface.LEAST_COEFFICIENT:g}"))
    return problems


def _curve_problems(values):
    """The discharge curve's datasheet points out of order, or a pack voltage its cells cannot have, as messages
    naming them."""
    v = {k: values[f"battery.cell_{k}"] for k in ("full_voltage", "exponential_voltage", "nominal_voltage",
                                                   "exponential_charge", "nominal_charge")}
    problems = []
    if not v["full_voltage"] > v["exponential_voltage"] > v["nominal_voltage"]:
        problems.append(messages.CURVE_VOLTAGES.format(repr(v["full_voltage"]), repr(v["exponential_voltage"]),
                                                       repr(v["nominal_voltage"])))
    if not v["exponential_charge"] < v["nominal_charge"]:
        problems.append(messages.CURVE_CHARGES.format(repr(v["exponential_charge"]), repr(v["nominal_charge"])))
    cells, volts = values["battery.cell_count"], values["battery.voltage"]
    low, high = cells * v["nominal_voltage"], cells * v["full_voltage"]
    if not low <= volts <= high:  # a 6S pack on 3 cells' curve would fly at half its voltage
        problems.append(messages.CURVE_CELLS.format(repr(volts), cells, repr(low), repr(high)))
    return problems


def input_problems(values):
    """Every input out of its range, as messages naming it (``interface.INPUTS`` order)."""
    return [p for p in (v.problem(values[v.name]) for v in interface.INPUTS) if p]


def battery_voltage(spec, state):
    """U_b at the charge drawn so far.

    Parameters
    ----------
    spec : powertrain.Propulsion
        The vehicle.
    state : FlightState
        The flight so far.

    Returns
    -------
    float or ndarray
        ``spec.battery_voltage`` without the discharge curve; with it
        n_s max(E(q), 0), E of ``battery.cell_voltage`` at the charge drawn
        q = C_b - remaining charge (the initial state of charge included). [V]

    Notes
    -----
    E falls to -inf as q reaches C_b; a pack gives no negative voltage, so U_b
    stops at 0, where the trim saturates and the motor stops.
    """
    if not np.any(spec.discharge_curve):
        return spec.battery_voltage
    drawn = (spec.capacity - remaining_charge(spec, state)) / spec.capacity
    cell = battery.cell_voltage(drawn, spec.cell_full_voltage, spec.cell_exponential_voltage,
                                spec.cell_exponential_charge, spec.cell_nominal_voltage, spec.cell_nominal_charge)
    return np.where(spec.discharge_curve, spec.cell_count * np.maximum(cell, 0.0), spec.battery_voltage)


def operating_point(spec, state, inputs):
    """The chain at the FMU's inputs and the flight's battery voltage.

    Parameters
    ----------
    spec : powertrain.Propulsion
        The vehicle.
    state : FlightState
        The flight so far (the battery voltage follows its charge).
    inputs : mapping
        The FMU inputs by name: ``trim`` (bool; True: the duty cycle that
        holds steady flight, [1] Problems 1, 4; False: ``throttle`` drives
        the chain, [1] Problems 2, 3), ``throttle`` [1], ``weight`` [N],
        ``pitch`` [rad], ``climb_rate`` [m/s] (trim only), ``head_wind`` [m/s].

    Returns
    -------
    powertrain.OperatingPoint
        Possibly not finite where the parameters are beyond what the model
        can evaluate: see :func:`point_problem`. A single point holds plain
        floats and bools, which the per-step arithmetic handles fastest.
    """
    if np.any(spec.discharge_curve):
        spec = replace(spec, battery_voltage=battery_voltage(spec, state))
    weight, pitch, wind = inputs["weight"], inputs["pitch"], inputs["head_wind"]
    with np.errstate(all="ignore"):
        if inputs["trim"]:
            point = powertrain.trim_point(spec, weight, pitch, inputs["climb_rate"], wind)
        else:
            point = powertrain.throttle_point(spec, inputs["throttle"], weight, pitch, wind)
    if powertrain.is_array(point.battery_current):
        return point
    return powertrain.OperatingPoint(**{k: powertrain.plain(v) for k, v in point.as_dict().items()})


def point_problem(point, values):
    """A message naming what is not finite in a scalar operating point; None when it all is."""
    infinite = [k for k, v in point.as_dict().items() if not math.isfinite(float(v))]
    if not infinite:
        return None
    return messages.NOT_FINITE.format(", ".join(infinite), repr(values["weight"]), repr(values["pitch"]),
                                      repr(values["throttle"]))


class FlightState(NamedTuple):
    """What evolves during a flight, besides the inputs (a named tuple: made anew every step, and cheaply).

    Attributes
    ----------
    used_charge : Charge drawn since the start. [C]
    distance : Distance flown over the ground, the integral of the ground speed. [m]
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


class StepEvents(NamedTuple):
    """What happened during one step; nan where it did not.

    Attributes
    ----------
    reserve_at : Time the charge reached the reserve. [s]
    empty_at : Time the battery emptied; the step stops there. [s]
    """

    reserve_at: float = math.nan
    empty_at: float = math.nan


NOTHING = StepEvents()  # a step in which nothing happened (the same object every time)


def _maximum(a, b):
    """max(a, b) as the FMU has always taken it (NaN in ``a`` kept); elementwise for arrays."""
    return np.maximum(a, b) if powertrain.is_array(a) else max(a, b)


def initial_charge(spec):
    """Charge at the start, C_b times the initial state of charge. [C]"""
    return spec.charges[0]


def reserve_charge(spec):
    """C_min, the charge kept in reserve ([1] eq. (22)). [C]"""
    return spec.charges[1]


def remaining_charge(spec, state):
    """Charge left in the battery. [C]"""
    return _maximum(initial_charge(spec) - state.used_charge, 0.0)


def initial_state(spec):
    """The state at the start of a flight: nothing drawn, the reserve flag as the initial charge says."""
    return FlightState(reserve_reached=powertrain.plain(remaining_charge(spec, FlightState()) <= reserve_charge(spec)))


def advance(spec, state, point, step, time=0.0):
    """Integrate the charge and the distance over one step at a constant operating point.

    Parameters
    ----------
    spec : powertrain.Propulsion
        The vehicle.
    state : FlightState
        The state at the step's start.
    point : powertrain.OperatingPoint
        The operating point through the step.
    step : float or array_like
        Step size. [s]
    time : float or array_like, optional
        Time at the step's start, for the events. [s]

    Returns
    -------
    (FlightState, StepEvents)
        The state at the step's end, or where the battery empties within the
        step (all its charge used, the distance flown until then). For one
        flight, plain floats and bools when the point and the step are.

    Notes
    -----
    The reserve flag rises when the remaining charge reaches C_min ([1]
    eq. (22)); the time is interpolated within the step. A step in which the
    battery empties reports only the emptying (the reserve flag rises with it).
    """
    current, speed = point.battery_current, point.ground_speed
    initial, reserve, _ = spec.charges
    if not (powertrain.is_array(current) or powertrain.is_array(state.used_charge) or powertrain.is_array(step)):  # one flight: only the branch taken
        remaining = max(initial - state.used_charge, 0.0)
        if current * step >= remaining and current > 0:
            flown = remaining / current  # [s] until empty
            return (FlightState(initial, state.distance + speed * flown, True, True, state.saturated),
                    StepEvents(empty_at=time + flown))
        used = state.used_charge + current * step
        rises = not state.reserve_reached and max(initial - used, 0.0) <= reserve
        return (FlightState(used, state.distance + speed * step, state.reserve_reached or rises, state.empty,
                            state.saturated),
                StepEvents(reserve_at=time + (remaining - reserve) / current) if rises else NOTHING)
    remaining = _maximum(initial - state.used_charge, 0.0)
    empties = (current * step >= remaining) & (current > 0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # many: both branches, per element
        flown = np.where(empties, remaining / current, step)
        used = np.where(empties, initial, state.used_charge + current * step)
        rises = ~empties & ~np.asarray(state.reserve_reached) & (np.maximum(initial - used, 0.0) <= reserve)
        events = StepEvents(reserve_at=np.where(rises, time + (remaining - reserve) / current, math.nan),
                            empty_at=np.where(empties, time + flown, math.nan))
    return (FlightState(used, state.distance + speed * flown, state.reserve_reached | empties | rises,
                        state.empty | empties, state.saturated), events)


def point_outputs(point, names=None):
    """The FMU outputs that the operating point gives, by variable name, in the FMU's units.

    Parameters
    ----------
    point : powertrain.OperatingPoint
        The present operating point.
    names : collection of str, optional
        Only these outputs (the others are left out): on a search's grid of millions of points the conversion of
        every output would cost as much as the point.

    Returns
    -------
    dict
        Reals as numpy floats (or arrays), flags as booleans.
    """
    # x / 1.0 is x to the bit: an output already in SI is given as it is, not copied (a sweep's chunk is megabytes)
    with np.errstate(over="ignore"):  # values near the float range overflow to inf in the FMU's units, quietly
        return {v.name: (getattr(point, v.field) / v.to_si if v.type == "Real" and v.to_si != 1.0
                         else getattr(point, v.field))
                for v in POINT_OUTPUTS if names is None or v.name in names}


def state_outputs(spec, state, point):
    """The FMU outputs that follow the flight state, by variable name, in the FMU's units.

    Parameters
    ----------
    spec : powertrain.Propulsion
        The vehicle.
    state : FlightState
        The flight so far.
    point : powertrain.OperatingPoint
        The present operating point.

    Returns
    -------
    dict
        remaining_capacity, state_of_charge, remaining_endurance ([1] eq. (22)
        on the charge left), distance, charge_drawn, reserve_reached.
    """
    initial, reserve, capacity = spec.charges
    current = point.battery_current
    if not (powertrain.is_array(current) or powertrain.is_array(state.used_charge)):  # one flight: the same arithmetic in floats
        remaining = max(initial - state.used_charge, 0.0)
        usable = max(remaining - reserve, 0.0)
        endurance = (usable / current if current else math.copysign(math.inf, float(current))) if usable > 0 else 0.0
    else:
        remaining = remaining_charge(spec, state)
        endurance = battery.endurance(remaining, reserve, current)  # [1] eq. (22)
    return {"remaining_capacity": remaining / constants.MAH, "state_of_charge": remaining / capacity,
            "remaining_endurance": endurance / constants.MINUTE, "distance": state.distance,
            "charge_drawn": state.used_charge, "reserve_reached": state.reserve_reached}


def outputs(spec, state, point, names=None):
    """Every FMU output, by variable name, in the FMU's units (``interface.py``).

    Parameters
    ----------
    spec : powertrain.Propulsion
        The vehicle.
    state : FlightState
        The flight so far.
    point : powertrain.OperatingPoint
        The present operating point.
    names : collection of str, optional
        The operating point's outputs to give (:func:`point_outputs`); every one by default.

    Returns
    -------
    dict
        :func:`point_outputs` and :func:`state_outputs`.
    """
    return {**point_outputs(point, names), **state_outputs(spec, state, point)}
