"""Model Exchange (FMI 2 and FMI 3) and the FMI 3.0 build, held to co-simulation and to an independent integral.

The case of issue 16: the default vehicle (Tables II-V) hovering on the discharge curve, where the battery voltage
follows the charge, so that an explicit Euler of the charge at a coarse step is off and an integrator with state
events is not. The independent integral is scipy's solve_ivp (DOP853) over the Python model's own derivative,
``flight.operating_point(...).battery_current``, with the reserve and the empty battery as its events.
"""
import re

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model
from scipy.integrate import solve_ivp

from multicopter import constants, flight, interface
from validation.fmu import PropulsionFmu

CURVE = {"battery.discharge_curve": True}
# How close the reserve time of an integration must come to the exact one (issue 16): Model Exchange, and
# Euler at a step of 0.01 s. Euler at 1 s is off by more on this vehicle (about 1.2e-4); see the test.
RESERVE_TOLERANCE = 1e-4
ME_TOLERANCE = 1e-10  # the relative tolerance fmpy's CVode is given
# CVode to 1e-10 lands on the event to about 1e-7 relative (the crossing is found to the solver's tolerance).
EVENT_TOLERANCE = 1e-6


@pytest.fixture(scope="module")
def exact():
    """(reserve time, empty time) [s] of the hover on the curve, by solve_ivp over the Python model."""
    values = {v.name: v.start for v in interface.PARAMETERS} | CURVE
    inputs = {v.name: v.start for v in interface.INPUTS}
    spec = flight.propulsion(values)
    initial, reserve, _ = spec.charges

    def current(t, y):
        return [flight.operating_point(spec, flight.FlightState(used_charge=y[0]), inputs).battery_current]

    def reserve_reached(t, y):
        return initial - y[0] - reserve

    def empty(t, y):
        return initial - y[0]

    empty.terminal = True
    solution = solve_ivp(current, (0.0, 1e4), [0.0], method="DOP853", rtol=1e-12, atol=1e-9,
                         events=(reserve_reached, empty))
    assert solution.status == 1  # ended at the empty battery
    return solution.t_events[0][0], solution.t_events[1][0]


def model_exchange(fmu, **options):
    """fmpy's CVode over the FMU as Model Exchange: the result, with a row before and after each event."""
    return fmpy.simulate_fmu(str(fmu), fmi_type="ModelExchange", start_values=CURVE, stop_time=1800.0,
                             relative_tolerance=ME_TOLERANCE, output_interval=10.0,
                             output=["reserve_reached", "charge_drawn", "state_of_charge", "battery_current",
                                     "distance"], **options)


def reserve_time_euler(fmu, step):
    """The reserve time the co-simulation FMU reports (its log) when flown at ``step``."""
    with PropulsionFmu(CURVE, fmu) as p:
        p.fly(1800.0, step, until=lambda out: out["reserve_reached"])
        said = [m for m in p.messages if "reserve reached" in m]
    return float(re.search(r"t = (\S+) s", said[-1]).group(1))


@pytest.mark.parametrize("version", [2, 3])
def test_model_exchange_finds_the_reserve_and_the_empty_battery_at_the_exact_times(version, native_fmu, fmi3_fmu,
                                                                                 exact):
    result = model_exchange(native_fmu if version == 2 else fmi3_fmu)
    reserve_at = result["time"][np.argmax(result["reserve_reached"])]
    assert reserve_at == pytest.approx(exact[0], rel=EVENT_TOLERANCE)
    # the empty battery ends the simulation (terminateSimulation), at the event, the charge all drawn
    assert result["time"][-1] == pytest.approx(exact[1], rel=EVENT_TOLERANCE)
    assert result["state_of_charge"][-1] == 0.0
    assert result["charge_drawn"][-1] == pytest.approx(5000 * constants.MAH, rel=1e-12)


def test_reserve_times_of_euler_model_exchange_and_solve_ivp(native_fmu, exact):
    me = model_exchange(native_fmu)
    me_reserve = me["time"][np.argmax(me["reserve_reached"])]
    fine, coarse = reserve_time_euler(native_fmu, 0.01), reserve_time_euler(native_fmu, 1.0)
    assert abs(me_reserve / exact[0] - 1) < RESERVE_TOLERANCE
    assert abs(fine / exact[0] - 1) < RESERVE_TOLERANCE
    # Euler at 1 s (the DefaultExperiment's step) is late by about a step's worth of the curve's fall: the
    # first-order error Model Exchange removes; less than 2e-4 here.
    assert 0 < coarse / exact[0] - 1 < 2e-4


def test_model_exchange_equals_co_simulation_at_a_small_step(native_fmu):
    """Euler at 0.01 s and CVode agree on the whole discharge to about the Euler's error."""
    me = model_exchange(native_fmu)
    times = me["time"][(me["time"] % 100 == 0) & (me["time"] > 0) & (me["time"] < 1300)]
    with PropulsionFmu(CURVE, native_fmu) as p:
        for t in times:
            p.fly(t - p.time, 0.01)
            row = me[np.searchsorted(me["time"], t)]
            out = p.get()
            # Euler's lag grows as the curve steepens: 4e-5 in the current at 1000 s
            assert out["charge_drawn"] == pytest.approx(row["charge_drawn"], rel=1e-4), t
            assert out["battery_current"] == pytest.approx(row["battery_current"], rel=1e-4), t


def _steps(fmu, version):
    """Every output at every step of a hover, a tilt, a throttle run and a tail wind, through fmpy."""
    signals = np.array([(0.0, True, 0.0, 0.5, 0.0), (200.0, True, 0.3, 0.5, 3.0), (400.0, False, 0.2, 0.8, -2.0),
                        (600.0, False, 0.0, 0.65, 0.0)],
                       dtype=[("time", float), ("trim", bool), ("pitch", float), ("throttle", float),
                              ("head_wind", float)])
    return fmpy.simulate_fmu(str(fmu), fmi_type="CoSimulation", start_values=CURVE, stop_time=800.0,
                             output_interval=0.5, input=signals)


def test_fmi3_equals_fmi2_output_by_output(native_fmu, fmi3_fmu):
    two, three = _steps(native_fmu, 2), _steps(fmi3_fmu, 3)
    outputs = [v.name for v in interface.OUTPUTS]
    assert set(outputs) <= set(three.dtype.names) and len(two) == len(three) == 1601
    for name in outputs:
        np.testing.assert_allclose(three[name].astype(float), two[name].astype(float), rtol=1e-12, atol=0,
                                   err_msg=name)


def test_fmi3_declares_the_fmi2_variables_alike(native_fmu, fmi3_fmu):
    two, three = read_model_description(str(native_fmu)), read_model_description(str(fmi3_fmu))
    by_name = {v.name: v for v in three.modelVariables}
    kinds = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for v in two.modelVariables:
        w = by_name[v.name]
        assert (w.valueReference, w.type, w.causality, w.variability, w.description, w.unit, w.min, w.max) == \
            (v.valueReference, kinds[v.type], v.causality, v.variability, v.description, v.unit, v.min, v.max)
        assert (w.start is None) == (v.start is None) and (v.start is None or str(w.start) == str(v.start))
    assert [v.name for v in three.modelVariables if v.causality == "independent"] == ["time"]
    assert [u.variable.name for u in three.eventIndicators] == ["reserve_margin", "charge_margin"]
    states = [(u.variable.derivative.name, u.variable.name) for u in three.derivatives]
    assert states == [(u.variable.derivative.name, u.variable.name) for u in two.derivatives] == \
        [("charge_drawn", "battery_current"), ("distance", "ground_speed")]
    assert two.numberOfEventIndicators == 2 and two.modelExchange and two.coSimulation
    assert three.modelExchange and three.coSimulation


@pytest.mark.parametrize("version", [2, 3])
def test_model_exchange_refuses_a_bad_input_naming_it(version, native_fmu, fmi3_fmu):
    """A weight out of range: the derivatives are refused (fmi2Discard / fmi3Discard) with the CS message."""
    fmu = native_fmu if version == 2 else fmi3_fmu
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    messages = []
    if version == 2:
        instance = FMU2Model(guid=md.guid, unzipDirectory=fmpy.extract(str(fmu)),
                             modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me")
        instance.instantiate(callbacks=None, loggingOn=True)
        instance.setupExperiment(startTime=0.0)
        instance.enterInitializationMode()
        instance.exitInitializationMode()
        instance.newDiscreteStates()
        instance.enterContinuousTimeMode()
        instance.setReal([vr["weight"]], [-1.0])
        with pytest.raises(fmpy.fmi1.FMICallException) as failed:
            instance.getDerivatives((fmpy.fmi2.fmi2Real * 2)(), 2)
    else:
        instance = FMU3Model(guid=md.guid, unzipDirectory=fmpy.extract(str(fmu)),
                             modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me")
        instance.instantiate(loggingOn=True, logMessage=lambda env, status, category, message: messages.append(
            message.decode()))
        instance.enterInitializationMode(startTime=0.0)
        instance.exitInitializationMode()
        instance.updateDiscreteStates()
        instance.enterContinuousTimeMode()
        instance.setFloat64([vr["weight"]], [-1.0])
        with pytest.raises(fmpy.fmi1.FMICallException) as failed:
            instance.getContinuousStateDerivatives((fmpy.fmi3.fmi3Float64 * 2)(), 2)
    assert failed.value.status == 2  # discard
    instance.terminate()
    instance.freeInstance()
    if version == 3:
        assert messages == ["at t = 0 s: weight = -1.0 N is out of range: allowed (0, 1e+06] N; step refused"]
