"""Property-based tests (hypothesis) over every parameter and input value the FMU accepts.

The cases are drawn from a fixed seed in ``make test`` (conftest's "fixed" profile) and afresh in ``make fuzz``.
Parameter sets come from ``accepted_parameters``, which meets every check the FMU makes, so a refusal is a
failure, not a skipped case; the one exception is an operating point the model cannot evaluate (named so by
the FMU), which no check on the parameters alone can foresee.
"""
import math

import pytest
from fmpy import extract
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from multicopter import interface
from validation.fmu import FmuError, PropulsionFmu

SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])  # cases: the profile's
ROUND_OFF = 1e-12  # relative: what the arithmetic of one evaluation may lose, where a property is about physics


def values(v):
    """Every value the variable's declared range allows."""
    if v.type == "Boolean":
        return st.booleans()
    if v.type == "Integer":
        return st.integers(int(v.low), int(v.high))
    if v.least_nonzero is not None:
        return st.one_of(st.just(0.0), st.floats(v.least_nonzero, v.high))
    return st.floats(v.low, v.high, exclude_min=v.low_open, exclude_max=v.high_open, allow_nan=False)


PARAMETERS = st.fixed_dictionaries({v.name: values(v) for v in interface.PARAMETERS})
INPUTS = st.fixed_dictionaries({v.name: values(v) for v in interface.INPUTS})


@st.composite
def accepted_parameters(draw):
    """Parameters in their ranges that also meet the derived conditions the FMU checks: a back-EMF
    (I_m0 R_m < U_m0), lift (alpha_0 < epsilon atan(H_p / (pi D_p))) and, with the discharge curve, its
    datasheet points in order."""
    p = draw(PARAMETERS)
    r_m, u_0 = p["motor.resistance"], p["motor.no_load_voltage"]
    top = min(1e3, 0.999 * u_0 / r_m) if r_m > 0 else 1e3
    p["motor.no_load_current"] = draw(st.floats(0.0, top))
    lift = p["propeller.downwash_factor"] * math.atan(p["propeller.pitch"] / (math.pi * p["propeller.diameter"]))
    p["propeller.zero_lift_angle"] = draw(st.floats(-0.5, min(0.5, 0.999 * lift)))
    if p["battery.discharge_curve"]:
        volts = sorted(draw(st.lists(st.floats(0.1, 10.0), min_size=3, max_size=3, unique=True)), reverse=True)
        charges = sorted(draw(st.lists(st.floats(0.001, 0.999), min_size=2, max_size=2, unique=True)))
        for k, x in zip(("full_voltage", "exponential_voltage", "nominal_voltage"), volts):
            p[f"battery.cell_{k}"] = x
        p["battery.cell_exponential_charge"], p["battery.cell_nominal_charge"] = charges
        n = p["battery.cell_count"]
        p["battery.voltage"] = draw(st.floats(max(n * volts[2], 0.1), min(n * volts[0], 1e4)))  # the curve's pack
    points = p["propeller.table_points"]
    if points:  # rising speeds, and coefficients in use as a propeller has them: C ~ n^e, |e| <= 0.5, 1 % scatter
        speed = draw(st.floats(100.0, 1e4))
        top = (1e6 / speed) ** (1 / max(points - 1, 1)) * (1 - 1e-9)  # the last speed stays within 1e6 rpm
        ratio = draw(st.floats(1.01, max(1.01, min(1.5, top))))
        bases, exponents = draw(st.tuples(st.floats(1e-3, 0.5), st.floats(1e-3, 0.5))), \
            draw(st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)))
        for k in range(1, points + 1):
            p[f"propeller.table[{k}].speed"] = speed * ratio ** (k - 1)
            for c, base, e in zip(("thrust_coefficient", "power_coefficient"), bases, exponents):
                scatter = draw(st.floats(-0.01, 0.01))
                p[f"propeller.table[{k}].{c}"] = min(base * ratio ** ((k - 1) * e) * (1 + scatter), 1.0)
    return p


def evaluable(exc):
    """True when the FMU refused only because the model cannot evaluate the operating point."""
    return all("the operating point is not finite" in m for m in exc.messages)


@pytest.fixture(scope="module")
def unzipped(fmu):
    return extract(str(fmu))


def open_fmu(fmu, unzipped, settings_):
    """An initialized instance of accepted parameters: a refusal fails the test, but for an operating point the
    model cannot evaluate, which skips the case."""
    try:
        return PropulsionFmu(settings_, fmu, unzipdir=unzipped)
    except FmuError as exc:
        assert exc.messages and all(m.startswith("[ERROR]") for m in exc.messages), exc.messages
        assert evaluable(exc), exc.messages  # accepted_parameters meets every other check
        assume(False)


@SETTINGS
@given(parameters=PARAMETERS, inputs=INPUTS)
def test_any_parameters_are_accepted_or_refused_by_name(fmu, unzipped, parameters, inputs):
    try:
        PropulsionFmu({**parameters, **inputs}, fmu, unzipdir=unzipped).close()
    except FmuError as exc:
        assert exc.messages and all(m.startswith("[ERROR]") for m in exc.messages), exc.messages
        assert all(" = " in m for m in exc.messages)  # each names a variable and its value


def check_outputs(out):
    for name, value in out.items():
        assert not (isinstance(value, float) and math.isnan(value)), name
        if name != "remaining_endurance":  # inf only when no current flows
            assert not (isinstance(value, float) and math.isinf(value)), name
    assert out["remaining_capacity"] >= 0 and 0 <= out["state_of_charge"] <= 1
    assert 0 <= out["duty_cycle"] <= 1 and out["battery_voltage"] >= 0


@SETTINGS
@given(parameters=accepted_parameters(), inputs=INPUTS, steps=st.integers(1, 4), step=st.floats(1e-3, 1e3))
def test_never_fails_the_host_never_nan_never_negative_charge(fmu, unzipped, parameters, inputs, steps, step):
    p = open_fmu(fmu, unzipped, {**parameters, **inputs})
    with p:
        check_outputs(p.get())
        for _ in range(steps):
            try:
                p.step(step)
            except FmuError as exc:  # fmi2Discard: an empty battery, with its time
                assert "[DISCARD] battery empty at t = " in str(exc) or "battery is empty" in str(exc)
                assert p.get(["remaining_capacity"])["remaining_capacity"] == 0.0
                break
            check_outputs(p.get())
        assert not any(m.startswith("[FATAL]") for m in p.messages)


def hover_endurance(fmu, unzipped, parameters, **changes):
    p = open_fmu(fmu, unzipped, {**parameters, "trim": True, "pitch": 0.0, **changes})
    with p:
        return p.get(["remaining_endurance"])["remaining_endurance"]


@SETTINGS
@given(parameters=accepted_parameters(), weight=values(interface.BY_NAME["weight"]), more=st.floats(1.0, 10.0))
def test_more_capacity_never_shortens_hover_endurance(fmu, unzipped, parameters, weight, more):
    capacity = parameters["battery.capacity"]
    assume(capacity * more <= interface.BY_NAME["battery.capacity"].high)
    base = hover_endurance(fmu, unzipped, parameters, weight=weight)
    bigger = hover_endurance(fmu, unzipped, parameters, weight=weight, **{"battery.capacity": capacity * more})
    assert bigger >= base * (1 - ROUND_OFF)


@SETTINGS
@given(parameters=accepted_parameters(), weight=st.floats(0.01, 1e5), more=st.floats(1.0, 10.0))
def test_more_weight_never_lengthens_hover_endurance(fmu, unzipped, parameters, weight, more):
    light = hover_endurance(fmu, unzipped, parameters, weight=weight)
    heavy = hover_endurance(fmu, unzipped, parameters, weight=weight * more)
    assert heavy <= light * (1 + ROUND_OFF)


@SETTINGS
@given(parameters=accepted_parameters(), inputs=INPUTS,
       plan=st.lists(st.tuples(st.floats(0.0, 1.5), st.floats(1e-3, 100.0)), min_size=1, max_size=6))
def test_charge_used_is_the_integral_of_battery_current(fmu, unzipped, parameters, inputs, plan):
    p = open_fmu(fmu, unzipped, {**parameters, **inputs})
    with p:
        start = p.get(["remaining_capacity"])["remaining_capacity"]
        integral = 0.0
        for pitch, h in plan:
            p.set(pitch=pitch)
            current = p.get(["battery_current"])["battery_current"]
            try:
                p.step(h)
            except FmuError:
                assume(False)  # emptied: the integral stops at the emptying time, tested elsewhere
            integral += current * h / 3.6  # [mAh]
        used = start - p.get(["remaining_capacity"])["remaining_capacity"]
        assert used == pytest.approx(integral, rel=1e-9, abs=1e-9 * start)


@SETTINGS
@given(parameters=accepted_parameters(), weight=values(interface.BY_NAME["weight"]),
       throttles=st.lists(st.floats(0.0, 1.0), min_size=2, max_size=8))
def test_speed_rises_with_throttle_and_efficiency_is_a_fraction(fmu, unzipped, parameters, weight, throttles):
    p = open_fmu(fmu, unzipped, {**parameters, "trim": False, "weight": weight, "throttle": 0.5})
    with p:
        points = []
        for throttle in sorted(throttles):
            p.set(throttle=throttle)
            out = p.get(["motor_speed", "efficiency", "torque", "esc_voltage"])
            points.append(out)
            assert 0 <= out["efficiency"] <= 1 + ROUND_OFF
            if out["motor_speed"] * out["torque"] > 0:
                assert out["efficiency"] > 0
    # With the loaded supply, past the maximum-power point (U_e < U_b / 2) more duty cycle gives less
    # motor voltage: speed rises with throttle up to there (powertrain.throttle_speed, Notes).
    half = parameters["battery.voltage"] / 2 if parameters["esc.loaded_supply"] else -math.inf
    speeds = [q["motor_speed"] for q in points if q["esc_voltage"] >= half]
    assert all(b >= a * (1 - ROUND_OFF) for a, b in zip(speeds, speeds[1:]))
