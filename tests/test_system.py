"""The closed-loop example (validation/systems/altitude_hold.ssp): the propulsion FMU in a system of FMUs.

Built here from this checkout's sources into a temporary folder, with the native FMU; run by the master of
validation/ssp/master.py over fmpy, as `python -m validation system` runs it.
"""
import re
import zipfile

import fmpy
import fmpy.validation
import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd, read_ssv

from multicopter import problems
from validation.closed_loop import altitude_hold
from validation.ssp import master, writer
from validation.__main__ import main
from validation.readers.vehicles import load_vehicle
from validation.ssp.writer import write_ssv

HOLD_TOLERANCE = 0.5  # [m]: issue 16's "holds its altitude within 0.5 m after its settling time"


@pytest.fixture(scope="module")
def package(native_fmu, tmp_path_factory):
    return altitude_hold.write_package(native_fmu, tmp_path_factory.mktemp("ssp") / "altitude_hold.ssp")


@pytest.fixture(scope="module")
def run(package):
    return master.simulate(package)


def test_the_package_is_an_ssp_with_the_three_fmus_and_the_vehicles_parameter_set(package, tmp_path):
    ssd = read_ssd(str(package), validate=True)  # against the SSP 1.0 schema
    assert [e.name for e in ssd.system.elements] == ["propulsion", "vertical", "controller"]
    assert len(ssd.system.connections) == 4
    # the propulsion's parameter set is `python -m validation parameters table2 --ssv`, value for value
    bound = ssd.system.elements[0].parameterBindings[0].parameterValues[0]
    expected = read_ssv(str(write_ssv(load_vehicle("table2"), tmp_path / "table2.ssv")))
    assert [(p.name, p.value) for p in bound.parameters] == [(p.name, p.value) for p in expected.parameters]
    with zipfile.ZipFile(package) as z:
        # OMSimulator's own annotations: the system's, which it needs to add the system (a fixed-step master at the
        # package's step, its loops solved to its default tolerance), and the experiment's, without which it warns
        # "Wrong/deprecated content" (issue 32: `make interop` runs the package with nothing set, and sees no warning)
        ssd_text = z.read("SystemStructure.ssd").decode()
        assert (f'<oms:FixedStepMaster description="oms-ma" stepSize="{writer.STEP!r}" '
                f'relativeTolerance="{writer.OMS_LOOP_TOLERANCE!r}" />') in ssd_text
        assert re.search(r'<ssd:DefaultExperiment startTime="0.0" stopTime="[0-9.]+">\s*<ssd:Annotations>\s*'
                         r'<ssc:Annotation type="org.openmodelica">\s*<oms:Annotations>\s*<oms:SimulationInformation '
                         r'resultFile="altitude_hold_res.csv"', ssd_text), ssd_text[-800:]
        for name in ("VerticalDynamics.fmu", "AltitudeController.fmu"):
            (tmp_path / name).write_bytes(z.read(f"resources/{name}"))
            assert fmpy.validation.validate_fmu(str(tmp_path / name)) == [], name


def test_the_loop_takes_off_holds_its_altitude_and_lands(run):
    result, messages = run
    s = altitude_hold.summary(result)
    assert s["target_altitude"] == 10.0
    assert s["hold_error"] <= HOLD_TOLERANCE and s["settling_time"] < 5.0
    assert 10.0 < s["max_altitude"] < 10.0 + HOLD_TOLERANCE
    assert s["landed_at"] == pytest.approx(61.0, abs=0.5)
    assert result["vertical.altitude"][-1] == 0.0 and result["controller.throttle"][-1] == 0.0
    assert not np.any(result["propulsion.throttle_saturated"]) and messages == []


def test_the_energy_is_the_propulsion_fmus_own_integral(run):
    """Without the discharge curve U_b is battery.voltage: the master's integral of U_b I_b over its
    communication steps is U_b times the charge the FMU drew."""
    result, _ = run
    s = altitude_hold.summary(result)
    voltage = load_vehicle("table2").all_parameters()["battery.voltage"]
    assert s["energy"] == pytest.approx(voltage * s["charge_drawn"], rel=1e-12)
    # and it is what hovering costs: Problem 1's hover current for table2 (15.27 A, `problems table2`) at 12 V over
    # the 60 s from take-off (1 s) to landing (61 s), 3.05 Wh, within 3 %: the loop's parameter set keeps
    # esc.loaded_supply = true, which Problem 1 sets false (15.46 A against 15.27 A, 1.2 %), and the climb's and
    # the descent's transients add about 1 %
    hover = problems.hover(problems.Model(load_vehicle("table2").all_parameters()), load_vehicle("table2").weight)
    assert s["energy"] == pytest.approx(hover["hover_battery_current"] * voltage * 60.0, rel=0.03)


def test_direct_feedthrough_is_resolved_without_a_steps_delay(run):
    result, _ = run
    np.testing.assert_array_equal(result["propulsion.throttle"], result["controller.throttle"])
    np.testing.assert_array_equal(result["vertical.thrust"], result["propulsion.total_thrust"])


def test_an_algebraic_loop_is_refused_naming_it():
    feedthrough = {("a", "y"): ["u"], ("b", "z"): ["v"]}  # a.y depends on a.u at once, b.z on b.v
    with pytest.raises(master.PackageError, match="a.y -> b.v, b.z -> a.u form an algebraic loop"):
        master._order(lambda name, output: feedthrough[name, output], [("a", "y", "b", "v"), ("b", "z", "a", "u")])


def test_the_command_runs_the_package_and_refuses_a_missing_one(package, tmp_path, capsys):
    assert main(["system", str(package), "--stop-time", "20", "--plot", str(tmp_path / "loop.png")]) == 0
    out = capsys.readouterr().out
    assert "2001 communication points, every 0.01 s, to 20 s" in out
    assert (tmp_path / "loop.png").stat().st_size > 10000
    assert main(["system", str(tmp_path / "none.ssp")]) == 2
    assert "none.ssp: no such file" in capsys.readouterr().err


def test_a_small_fmu_refuses_a_parameter_out_of_range(package, tmp_path):
    with zipfile.ZipFile(package) as z:
        (tmp_path / "VerticalDynamics.fmu").write_bytes(z.read("resources/VerticalDynamics.fmu"))
    messages = []
    with pytest.raises(Exception):
        fmpy.simulate_fmu(str(tmp_path / "VerticalDynamics.fmu"), start_values={"weight": -1.0}, stop_time=1.0,
                          logger=lambda *args: messages.append(args[-1].decode()), debug_logging=True)
    assert any("weight = -1.0 N is out of range: allowed [0.001, 1e+06] N" in m for m in messages), messages


def _small_fmu(package, tmp_path, name):
    """A small FMU of the package, extracted, instantiated for Co-Simulation and initialized; with its messages."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    with zipfile.ZipFile(package) as z:
        (tmp_path / f"{name}.fmu").write_bytes(z.read(f"resources/{name}.fmu"))
    md = read_model_description(str(tmp_path / f"{name}.fmu"))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(tmp_path / f"{name}.fmu")),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    return slave, {v.name: v.valueReference for v in md.modelVariables}


def test_a_small_fmu_saves_restores_and_serializes_its_state(package, tmp_path):
    """The small FMUs are on the native glue: a state saved mid-flight and restored gives the same steps again, and
    so does one serialized and read back; its Boolean output is read as a Boolean."""
    slave, vr = _small_fmu(package, tmp_path, "VerticalDynamics")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    slave.setReal([vr["thrust"]], [20.0])  # above the 14.7 N weight: it climbs
    for k in range(50):
        slave.doStep(k * 0.01, 0.01)
    saved = slave.getFMUState()
    serialized = slave.serializeFMUState(saved)

    def fly_on():
        for k in range(50, 100):
            slave.doStep(k * 0.01, 0.01)
        return slave.getReal([vr["altitude"], vr["vertical_speed"]]), slave.getBoolean([vr["on_ground"]])

    first = fly_on()
    # (20 - 14.7) N on 1.5 kg: 3.5 m/s2 less the drag, above 1 m after 1 s
    assert first[0][0] > 1.0 and first[1] == [False]
    slave.setFMUState(saved)
    assert fly_on() == first
    slave.setFMUState(slave.deserializeFMUState(serialized))
    assert fly_on() == first
    slave.freeFMUState(saved)
    slave.terminate()
    slave.freeInstance()


def test_a_small_fmu_refuses_model_exchange_and_a_set_output_saying_so(package, tmp_path, capsys):
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Model

    slave, vr = _small_fmu(package, tmp_path, "AltitudeController")
    slave.instantiate(loggingOn=True)
    with pytest.raises(FMICallException, match="fmi2SetReal failed with status 3"):
        slave.setReal([vr["throttle"]], [0.5])
    assert "fmi2SetReal: throttle is an output: it cannot be set" in capsys.readouterr().out
    with pytest.raises(FMICallException, match="fmi2SetReal failed with status 3"):
        slave.setReal([vr["integral"]], [1.0])
    assert "fmi2SetReal: integral is a local variable: it cannot be set" in capsys.readouterr().out
    slave.freeInstance()
    exchange = FMU2Model(guid=slave.guid, unzipDirectory=slave.unzipDirectory, modelIdentifier="AltitudeController",
                         instanceName="me")
    with pytest.raises(Exception, match="instantiate"):
        exchange.instantiate(loggingOn=True)
    assert "fmuType: allowed fmi2CoSimulation (this FMU has no Model Exchange)" in capsys.readouterr().out


def test_a_small_fmu_discards_a_step_on_an_input_out_of_range_saying_why(package, tmp_path, capsys):
    from fmpy.fmi1 import FMICallException

    slave, vr = _small_fmu(package, tmp_path, "VerticalDynamics")
    slave.instantiate(loggingOn=True)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    slave.setReal([vr["thrust"]], [-5.0])  # the input's range is [0, 1e6] N
    with pytest.raises(FMICallException, match="fmi2DoStep failed with status 2"):  # fmi2Discard
        slave.doStep(0.0, 0.01)
    assert "at t = 0 s: thrust = -5.0 N is out of range: allowed [0, 1e+06] N; step refused" in capsys.readouterr().out
    slave.setReal([vr["thrust"]], [0.0])
    slave.doStep(0.0, 0.01)  # the next step, at an allowed input, is taken
    assert slave.getReal([vr["altitude"]]) == [0.0]
    slave.terminate()
    slave.freeInstance()
