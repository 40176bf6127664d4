"""The FMU through fmpy: modelDescription, flags, bad input, charge and distance integration."""
import math
import zipfile
from xml.etree import ElementTree as ET

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from multicopter import interface
from validation.fmu import FmuError

HOVER = {"esc.loaded_supply": False, "weight": 14.7, "trim": True, "pitch": 0.0}


def test_fmpy_validate_is_clean(fmu):
    assert validate_fmu(str(fmu)) == []


def test_every_variable_has_unit_description_and_range(fmu):
    md = read_model_description(str(fmu))
    units = {u.name for u in md.unitDefinitions}
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit in units, v.name
    ranged = {v.name: (v.min, v.max) for v in md.modelVariables}
    assert ranged["throttle"] == ("0.0", "1.0")
    assert ranged["battery.reserve_fraction"] == ("0.0", "1.0")
    assert ranged["duty_cycle"] == ("0.0", "1.0")


def test_model_description_declares_initial_unknowns_and_content_guid(fmu):
    root = ET.fromstring(zipfile.ZipFile(fmu).read("modelDescription.xml"))
    outputs = [u.get("index") for u in root.find("ModelStructure/Outputs")]
    initial = [u.get("index") for u in root.find("ModelStructure/InitialUnknowns")]
    assert outputs == initial and len(outputs) == len(interface.OUTPUTS)
    assert "generationDateAndTime" not in root.attrib


def test_build_is_reproducible(python_fmu, native_fmu, tmp_path):
    from fmu_build import native, slave

    assert slave.build(tmp_path / "again.fmu").read_bytes() == python_fmu.read_bytes()
    assert native.build(tmp_path / "native.fmu")[0].read_bytes() == native_fmu.read_bytes()


def test_every_modelDescription_is_the_one_writers(python_fmu, native_fmu, fmi3_fmu, tmp_path):
    """Each FMU the project builds carries what description.model_description writes of its builder's Fmu, byte for
    byte: no builder writes or completes a modelDescription of its own."""
    import fmu_examples
    from fmu_build import description, native, slave, system

    def shipped(fmu):
        return zipfile.ZipFile(fmu).read("modelDescription.xml")

    two = description.model_description(native.native_description())
    assert shipped(native_fmu) == two
    assert shipped(fmi3_fmu) == description.model_description(native.native_description(), 3,
                                                              token=description.guid_of(two))
    assert shipped(python_fmu) == description.model_description(slave.slave_description())
    for name in fmu_examples.MODELS:
        assert shipped(system.build_fmu_of(name, tmp_path)) == description.model_description(system.description(name))


def test_both_fmus_declare_the_same_variables(python_fmu, native_fmu):
    # a host can swap one FMU for the other without touching its wiring
    def declared(fmu):
        md = read_model_description(str(fmu))
        return md.guid, [(v.name, v.valueReference, v.type, v.causality, v.variability, v.unit, v.start, v.min,
                          v.max, v.description) for v in md.modelVariables], \
            [(u.name, u.baseUnit.factor, u.baseUnit.offset) for u in md.unitDefinitions]

    python, native = declared(python_fmu), declared(native_fmu)
    assert python[1:] == native[1:]
    assert len(python[1]) == len(interface.VARIABLES)


def test_bundled_modules_are_versioned(python_fmu):
    names = zipfile.ZipFile(python_fmu).namelist()
    from fmu_build import slave

    tag = slave.source_tag()
    assert f"resources/multicopter_{tag}/powertrain.py" in names
    assert f"resources/MulticopterPropulsion_{tag}.py" in names
    assert not any(n.startswith("resources/multicopter/") for n in names)


def test_outputs_follow_inputs_without_a_step(instance):
    p = instance(**HOVER)
    assert p.get(["forward_speed"])["forward_speed"] == 0.0
    p.set(pitch=0.5)
    v = p.get(["forward_speed", "thrust"])
    assert v["forward_speed"] > 5
    assert v["thrust"] == pytest.approx(14.7 / (4 * math.cos(0.5)), rel=1e-12)  # [1] eq. (65)


def test_charge_used_over_a_hover_is_current_times_time(instance):
    p = instance(**HOVER)
    current = p.get(["battery_current"])["battery_current"]
    for _ in range(100):
        p.step(0.5)
    out = p.get(["remaining_capacity", "state_of_charge", "remaining_endurance"])
    used = current * 50.0 / 3.6  # [mAh] after 50 s
    assert out["remaining_capacity"] == pytest.approx(5000 - used, rel=1e-12)
    assert out["state_of_charge"] == pytest.approx((5000 - used) / 5000, rel=1e-12)
    # eq. (22) on what is left: (remaining - 1000 mAh) / I_b * 60/1000
    assert out["remaining_endurance"] == pytest.approx((4000 - used) / current * 0.06, rel=1e-12)


def test_distance_is_integrated_forward_speed(instance):
    p = instance(**{**HOVER, "pitch": 0.4})
    v = p.get(["forward_speed"])["forward_speed"]
    for _ in range(10):
        p.step(2.0)
    assert p.get(["distance"])["distance"] == pytest.approx(20.0 * v, rel=1e-12)


def test_reserve_flag_and_empty_battery_stop_at_the_right_time(instance):
    # 10 mAh at I_b ~ 15.27 A: reserve (2 mAh) after 8 * 3.6 / I_b s, empty after 10 * 3.6 / I_b s.
    p = instance(**HOVER, **{"battery.capacity": 10.0})
    current = p.get(["battery_current"])["battery_current"]
    p.step(1.0)
    assert not p.get(["reserve_reached"])["reserve_reached"]
    p.step(1.0)
    assert p.get(["reserve_reached"])["reserve_reached"]
    assert any("reserve reached at t = %.6g s" % (8 * 3.6 / current) in m for m in p.messages)
    with pytest.raises(FmuError, match="discard") as err:
        p.step(1.0)
    assert "battery empty at t = %.6g s" % (10 * 3.6 / current) in str(err.value)
    assert p.get(["remaining_capacity"])["remaining_capacity"] == 0.0
    assert p.get(["remaining_endurance"])["remaining_endurance"] == 0.0
    with pytest.raises(FmuError, match="empty"):
        p.step(1.0)


def test_throttle_out_of_range_is_clamped_with_a_warning(instance):
    p = instance(**{**HOVER, "trim": False, "throttle": 1.0})
    full = p.get(["motor_speed", "duty_cycle"])
    p.set(throttle=1.7)
    assert p.get(["motor_speed", "duty_cycle"]) == full
    assert p.messages[-1] == "[WARNING] throttle = 1.7 is out of range [0, 1]: clamped to 1"
    p.set(throttle=-0.2)
    assert p.get(["duty_cycle", "motor_speed"]) == {"duty_cycle": 0.0, "motor_speed": 0.0}


def test_saturated_trim_applies_full_throttle_and_warns(instance):
    p = instance(**{**HOVER, "weight": 60.0})
    out = p.get(["duty_cycle", "throttle_saturated", "total_thrust"])
    assert out["duty_cycle"] == 1.0 and out["throttle_saturated"]
    assert out["total_thrust"] < 60.0
    assert any("trim needs a duty cycle above 1" in m for m in p.messages)
    p.set(weight=14.7)
    assert not p.get(["throttle_saturated"])["throttle_saturated"]


@pytest.mark.parametrize("parameter, limit, flag", [
    ("motor.max_current", 10.0, "motor_overcurrent"),   # I_m ~ 16.6 A at full throttle
    ("esc.max_current", 10.0, "esc_overcurrent"),       # I_e ~ 16.6 A
    ("battery.max_discharge_rate", 10.0, "battery_overcurrent"),  # 5 Ah * 10 C = 50 A < 66 A
])
def test_overcurrent_flags(instance, parameter, limit, flag):
    p = instance(**{**HOVER, "trim": False, "throttle": 1.0, parameter: limit})
    assert p.get([flag])[flag]
    p.set(throttle=0.3)
    assert not p.get([flag])[flag]


# Out-of-range parameters and inputs, case by case: tests/test_bad_inputs.py and README.md's table.


def _slave(fmu, name):
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    slave.instantiate()
    return slave, {v.name: v.valueReference for v in md.modelVariables}


def test_native_refuses_bad_parameters_at_initialization_and_after(native_fmu):
    slave, vr = _slave(native_fmu, "bad")
    slave.setupExperiment(startTime=0)
    slave.enterInitializationMode()
    slave.setReal([vr["motor.kv"]], [-890.0])
    with pytest.raises(Exception, match="fmi2ExitInitializationMode failed with status 3"):
        slave.exitInitializationMode()
    with pytest.raises(Exception, match="status 3"):  # a host that goes on gets fmi2Error on every step
        slave.doStep(0.0, 1.0)
    assert slave.getReal([vr["battery_current"], vr["motor_speed"]]) == [0.0, 0.0]
    slave.reset()  # fmi2Reset: back to the start values, which are good
    slave.setupExperiment(startTime=0)
    slave.enterInitializationMode()
    slave.setBoolean([vr["esc.loaded_supply"]], [False])  # Problem 1's reading of eq. (13)
    slave.exitInitializationMode()
    slave.doStep(0.0, 1.0)
    assert slave.getReal([vr["battery_current"]])[0] == pytest.approx(15.27, rel=1e-3)  # Table II: 15.2 A
    slave.terminate()
    slave.freeInstance()


def test_native_refuses_a_fixed_parameter_after_initialization(native_fmu):
    slave, vr = _slave(native_fmu, "fixed")
    slave.setupExperiment(startTime=0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    with pytest.raises(Exception, match="status 3"):
        slave.setReal([vr["battery.capacity"]], [6000.0])
    slave.setReal([vr["environment.altitude"]], [500.0])  # tunable
    with pytest.raises(Exception, match="status 3"):
        slave.setReal([vr["motor_speed"]], [1.0])  # an output
    slave.terminate()
    slave.freeInstance()


def test_refused_instance_discards_every_step(python_fmu):
    # pythonfmu: a host that ignores the error log still gets fmi2Discard, with the reason, on doStep.
    fmu = python_fmu
    from fmpy.fmi2 import FMU2Slave
    from fmpy import extract

    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bad")
    slave.instantiate()
    slave.setupExperiment(startTime=0)
    slave.enterInitializationMode()
    slave.setReal([vr["motor.kv"]], [-890.0])
    slave.exitInitializationMode()
    with pytest.raises(Exception, match="discard"):
        slave.doStep(0.0, 1.0)
    assert not any(math.isnan(x) for x in slave.getReal([vr["battery_current"], vr["motor_speed"]]))
    slave.terminate()
    slave.freeInstance()


def test_derived_parameter_problems_are_named(fmu):
    from validation.fmu import PropulsionFmu

    with pytest.raises(FmuError, match="motor.no_load_current = 50.0 A with motor.resistance"):
        PropulsionFmu({"motor.no_load_current": 50.0, "motor.resistance": 0.5}, fmu)
    with pytest.raises(FmuError, match="propeller.zero_lift_angle = 0.3 rad leaves the blade no lift"):
        PropulsionFmu({"propeller.zero_lift_angle": 0.3}, fmu)


def test_bad_input_during_a_run_discards_the_step_and_keeps_outputs(instance):
    p = instance(**HOVER)
    before = p.get()
    p.set(weight=math.nan)
    assert p.get() == before  # the last good operating point, never NaN
    with pytest.raises(FmuError, match=r"weight = nan N is out of range: allowed \(0, 1e\+06\] N"):
        p.step(1.0)
    p.set(weight=14.7)
    p.step(1.0)


def test_environment_is_tunable_between_steps(instance):
    p = instance(**HOVER)
    low = p.get(["battery_current"])["battery_current"]
    p.step(1.0)
    p.set(**{"environment.altitude": 3000.0})  # thinner air: more current for the same thrust
    high = p.get(["battery_current", "total_thrust"])
    assert high["battery_current"] > low and high["total_thrust"] == pytest.approx(14.7, rel=1e-12)
    p.step(1.0)
    p.set(**{"environment.temperature": math.nan})
    assert p.get(["battery_current"])["battery_current"] == high["battery_current"]
    with pytest.raises(FmuError, match="environment.temperature = nan degC is out of range"):
        p.step(1.0)
