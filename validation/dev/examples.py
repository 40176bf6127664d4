"""Examples from the README, as functions the tests run."""
from fmpy import read_model_description, simulate_fmu

from ..fmu import DEFAULT_FMU


def hover_endurance_with_fmpy(fmu=DEFAULT_FMU, weight=14.7):
    """Hover endurance of the default (Table II) vehicle, with fmpy's own simulate_fmu.

    Returns
    -------
    float
        remaining_endurance at t = 0. [min]
    """
    result = simulate_fmu(str(fmu), stop_time=60.0, output_interval=10.0,
                          start_values={"weight": weight, "trim": True, "esc.loaded_supply": False},
                          output=["remaining_endurance", "battery_current", "state_of_charge"])
    return float(result["remaining_endurance"][0])


def battery_current_over_a_throttle_sweep(fmu=DEFAULT_FMU, throttles=(0.2, 0.4, 0.6, 0.8, 1.0)):
    """Battery current at each throttle, one FMU instance, variables looked up by name.

    Returns
    -------
    list of float
        battery_current at each throttle. [A]
    """
    from ..fmu import PropulsionFmu

    with PropulsionFmu({"trim": False, "weight": 14.7}, fmu) as p:
        currents = []
        for throttle in throttles:
            p.set(throttle=throttle)
            currents.append(p.get(["battery_current"])["battery_current"])
    return currents


def declared_units(fmu=DEFAULT_FMU):
    """The unit of every variable, read from the modelDescription: {name: unit}."""
    md = read_model_description(str(fmu))
    return {v.name: v.unit or v.declaredType for v in md.modelVariables}


def hover_until_reserve(fmu=DEFAULT_FMU, step=1.0):
    """The Table II hover flown to the reserve, with the paper's constant 12 V and with a 3S LiPo's curve.

    Returns
    -------
    dict
        {"constant": (minutes, battery voltage at the end [V]), "curve": (minutes, voltage)}.
    """
    from ..planning.mission import run_mission
    from ..readers.mission_file import mission_from_dict

    flown = {}
    for case, curve in (("constant", False), ("curve", True)):
        mission = mission_from_dict({"name": f"hover, {case}", "vehicle": "table2", "step": step,
                                     "parameters": {"battery.discharge_curve": curve},
                                     "segment": [{"action": "hover", "until": "reserve"}]})
        result = run_mission(mission, fmu)
        flown[case] = (float(result.segments[0].duration) / 60, result.segments[0].end_voltage)
    return flown


def four_throttles_with_fmpy(fmu="build/native/MulticopterRotors.fmu", throttles=(0.55, 0.6, 0.55, 0.6), stop=2.0,
                             step=0.01):
    """Drive the rotor-level FMU with four throttles in plain fmpy: each rotor's speed [rpm] and the pack's current
    [A] at the end (docs/hosts.md shows this function)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}  # by name, never by number
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="rotors")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()  # the default vehicle, every rotor at rest
    commands = [vr[f"rotor[{k}].throttle"] for k in range(1, 5)]
    speeds = [vr[f"rotor[{k}].speed"] for k in range(1, 5)]
    time = 0.0
    while time < stop - step / 2:
        slave.setReal(commands, list(throttles))  # a host's flight controller sets them at every step
        slave.doStep(currentCommunicationPoint=time, communicationStepSize=step)
        time += step
    result = {"speed": slave.getReal(speeds), "battery_current": slave.getReal([vr["battery_current"]])[0]}
    slave.terminate()
    slave.freeInstance()
    return result
