"""The closed-loop example: the propulsion FMU beside a vertical-dynamics FMU and an altitude controller, as an
SSP 1.0 package, run by a small fixed-step master over fmpy.

``write_package`` builds ``validation/systems/altitude_hold.ssp``; ``simulate`` runs a package: it reads the
SSD with fmpy (``fmpy.ssp.ssd.read_ssd``, validated against the SSP schema), applies each component's
parameter binding (an ``.ssv`` in the package, or inline values), and steps every FMU at a fixed
communication step. At each communication point the outputs are read and handed on in the order the FMUs'
own ModelStructure allows: an output is read only after every input it depends on at once (its direct
feedthrough) has been set, so that the controller's throttle reaches the propulsion and its thrust reaches
the vertical dynamics in the same instant, without a step's delay. A cycle through direct feedthrough
would be an algebraic loop: refused, naming it.
"""
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
from fmpy import read_model_description
from fmpy.ssp.ssd import read_ssd

from fmu_build import system as small_fmus
from fmu_build.description import document
from fmu_build.slave import archive
from multicopter import problems

from .fmu import PropulsionFmu
from .readers.vehicles import SSC, SSD, SSV, load_vehicle, write_ssv

OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"  # OMSimulator's annotations
OMS_LOOP_TOLERANCE = 1e-4  # OMSimulator's own default (--tolerance), which its command line sets and its API does not
ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "validation" / "systems" / "altitude_hold.ssp"
VEHICLE = "table2"  # the paper's vehicle (Tables II-V)
STEP = 0.01  # [s]: the communication step
STOP_TIME = 70.0  # [s]: take-off at 1 s, climb to 10 m at 1 m/s, 30 s hold, descent at 0.5 m/s: landed at about 61 s
# the connections: (from component, its output) -> (to component, its input)
CONNECTIONS = [("vertical", "altitude", "controller", "altitude"),
               ("vertical", "vertical_speed", "controller", "vertical_speed"),
               ("controller", "throttle", "propulsion", "throttle"),
               ("propulsion", "total_thrust", "vertical", "thrust")]
RECORDED = {"propulsion": ["battery_current", "battery_voltage", "state_of_charge", "total_thrust", "charge_drawn",
                           "throttle_saturated"],
            "vertical": ["altitude", "vertical_speed", "on_ground"],
            "controller": ["throttle", "altitude_setpoint", "clamped"]}


class PackageError(ValueError):
    """A package that cannot be run; the message says why."""


def write_package(propulsion_fmu, dest=PACKAGE, vehicle_name=VEHICLE):
    """Write the altitude-hold SSP package at ``dest``, with ``propulsion_fmu`` and the two small FMUs built now.

    ``SystemStructure.ssd`` holds the three components and their connections; ``resources/`` the three FMUs and the
    propulsion's parameter set ``resources/propulsion.ssv`` (``python -m validation parameters table2 --ssv``: the
    paper's vehicle); the SSD the other two components' parameters (the vehicle's weight, the controller's hover
    throttle: Problem 1's duty cycle for the vehicle, from the model).
    """
    vehicle = load_vehicle(vehicle_name)
    hover = problems.hover(problems.Model(vehicle.all_parameters()), vehicle.weight)
    hover_throttle = float(hover["hover_duty_cycle"]) / 100
    inline = {"propulsion": {"trim": False},  # throttle mode: the controller's throttle drives the chain
              "vertical": {"weight": vehicle.weight},
              "controller": {"hover_throttle": hover_throttle}}
    text = (f"{vehicle.key}: take off, climb to the controller's target altitude, hold it, descend and land; the "
            "propulsion FMU in throttle mode")
    with tempfile.TemporaryDirectory(prefix="mcssp_") as tmp:
        work = Path(tmp)
        fmus = {"propulsion": Path(propulsion_fmu), "vertical": small_fmus.build_fmu_of("VerticalDynamics", work),
                "controller": small_fmus.build_fmu_of("AltitudeController", work)}
        ssv = write_ssv(vehicle, work / "propulsion.ssv")
        return write_ssp(dest, "altitude_hold", text, fmus, {"propulsion": ssv}, inline, CONNECTIONS, RECORDED,
                         STOP_TIME)


def write_ssp(dest, name, text, fmus, ssvs, inline, connections, recorded, stop_time):
    """An SSP 1.0 package at ``dest``: the FMUs {component: path}, each component's parameter set (an .ssv file in
    ``ssvs``, then its ``inline`` values), the connections and the connectors ``recorded`` besides them."""
    ssd = _ssd(name, text, fmus, ssvs, inline, connections, recorded, stop_time)
    entries = {"SystemStructure.ssd": ssd}
    entries.update({f"resources/{component}.ssv": path.read_bytes() for component, path in ssvs.items()})
    entries.update({f"resources/{path.name}": path.read_bytes() for path in fmus.values()})
    dest = Path(dest)
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_bytes(archive(entries))
    return dest


def _ssd(name, text, fmus, ssvs, inline, connections, recorded, stop_time):
    """SystemStructure.ssd: the components, their connectors, parameters and connections."""
    ET.register_namespace("ssd", SSD)
    ET.register_namespace("ssc", SSC)
    ET.register_namespace("ssv", SSV)
    ET.register_namespace("oms", OMS)
    root = ET.Element(f"{{{SSD}}}SystemStructureDescription", version="1.0", name=name)
    system = ET.SubElement(root, f"{{{SSD}}}System", name=name, description=text)
    elements = ET.SubElement(system, f"{{{SSD}}}Elements")
    for component, path in fmus.items():
        md = read_model_description(str(path), validate=False)
        element = ET.SubElement(elements, f"{{{SSD}}}Component", name=component, source=f"resources/{path.name}",
                                type="application/x-fmu-sharedlibrary")
        connectors = ET.SubElement(element, f"{{{SSD}}}Connectors")
        used = {b for a, b, _, _ in connections if a == component} | \
            {d for _, _, c, d in connections if c == component} | set(recorded[component])
        for v in md.modelVariables:
            if v.name in used:
                connector = ET.SubElement(connectors, f"{{{SSD}}}Connector", name=v.name, kind=v.causality)
                typed = ET.SubElement(connector, f"{{{SSC}}}{v.type}")
                if v.type == "Real" and v.unit:
                    typed.set("unit", v.unit)
        bindings = ET.SubElement(element, f"{{{SSD}}}ParameterBindings")
        if component in ssvs:  # the vehicle, as `parameters VEHICLE --ssv` writes it
            ET.SubElement(bindings, f"{{{SSD}}}ParameterBinding", source=f"resources/{component}.ssv")
        values = ET.SubElement(ET.SubElement(bindings, f"{{{SSD}}}ParameterBinding"), f"{{{SSD}}}ParameterValues")
        parameters = ET.SubElement(ET.SubElement(values, f"{{{SSV}}}ParameterSet", version="1.0", name=component),
                                   f"{{{SSV}}}Parameters")
        for parameter, value in inline.get(component, {}).items():
            kind = {bool: "Boolean", int: "Integer"}.get(type(value), "Real")
            entry = ET.SubElement(ET.SubElement(parameters, f"{{{SSV}}}Parameter", name=parameter),
                                  f"{{{SSV}}}{kind}")
            entry.set("value", str(value).lower() if kind == "Boolean" else str(value) if kind == "Integer"
                      else repr(float(value)))
    connected = ET.SubElement(system, f"{{{SSD}}}Connections")
    for a, b, c, d in connections:
        ET.SubElement(connected, f"{{{SSD}}}Connection", startElement=a, startConnector=b, endElement=c,
                      endConnector=d)
    # OMSimulator reads a system's kind (here: weakly coupled, its fixed-step master at STEP) only from its own
    # vendor annotation, which SSP 1.0 allows and other tools ignore; without it OMSimulator 3.0 cannot add the system
    annotation = ET.SubElement(ET.SubElement(system, f"{{{SSD}}}Annotations"), f"{{{SSC}}}Annotation",
                               type="org.openmodelica")
    information = ET.SubElement(ET.SubElement(annotation, f"{{{OMS}}}Annotations"), f"{{{OMS}}}SimulationInformation")
    # relativeTolerance: what its algebraic loops are solved to; without it 0, which no Newton step meets
    ET.SubElement(information, f"{{{OMS}}}FixedStepMaster", description="oms-ma", stepSize=repr(STEP),
                  relativeTolerance=repr(OMS_LOOP_TOLERANCE))
    experiment = ET.SubElement(root, f"{{{SSD}}}DefaultExperiment", startTime="0.0", stopTime=repr(stop_time))
    # OMSimulator 3.0 warns "Wrong/deprecated content" at a DefaultExperiment without its vendor annotation; in it,
    # where the run's results go (every communication point), which its scripting API then writes
    annotation = ET.SubElement(ET.SubElement(experiment, f"{{{SSD}}}Annotations"), f"{{{SSC}}}Annotation",
                               type="org.openmodelica")
    ET.SubElement(ET.SubElement(annotation, f"{{{OMS}}}Annotations"), f"{{{OMS}}}SimulationInformation",
                  resultFile=f"{name}_res.csv", loggingInterval="0.0", bufferSize="10")
    return document(root)


def bound_parameters(element):
    """A component's parameter values as its bindings give them (fmpy's read_ssd element), each as its FMU variable's
    type takes it: {name: value}."""
    def value(p):
        return {"Real": float, "Integer": int}.get(p.type, lambda text: text in (True, "true", "1", 1))(p.value)

    return {p.name: value(p) for binding in element.parameterBindings for values in binding.parameterValues
            for p in values.parameters}


def _component(element, unzipped):
    """One FMU of the system through the fmpy driver, its parameter bindings applied and initialized."""
    return PropulsionFmu(bound_parameters(element), Path(unzipped) / element.source, instance_name=element.name)


def _depends(fmu, output):
    """The inputs ``output`` of ``fmu`` depends on at once (all inputs when its modelDescription does not say)."""
    md = fmu.model_description
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    for unknown in md.outputs:
        if unknown.variable.name == output:
            if unknown.dependencies is None:
                return inputs
            return [d.name for d in unknown.dependencies if d.causality == "input"]
    raise PackageError(f"{fmu.instance_name}.{output} is not an output")


def _order(depends, connections):
    """The connections in an order that respects direct feedthrough: each output is read after every
    connection into the inputs it depends on (``depends(component, output)``: those inputs' names)."""
    remaining, ordered = list(connections), []
    while remaining:
        for conn in remaining:
            a, b, _, _ = conn
            needs = {(a, i) for i in depends(a, b)}
            if not needs & {(c, d) for _, _, c, d in remaining}:  # every input it needs is set already
                ordered.append(conn)
                remaining.remove(conn)
                break
        else:
            loop = ", ".join(f"{a}.{b} -> {c}.{d}" for a, b, c, d in remaining)
            raise PackageError(f"the connections {loop} form an algebraic loop through direct feedthrough")
    return ordered


def package_stop_time(package):
    """The stop time of a package's DefaultExperiment (fmpy's read_ssd does not read it) [s]; STOP_TIME without one."""
    with zipfile.ZipFile(package) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    experiment = root.find(f"{{{SSD}}}DefaultExperiment")
    return float(experiment.get("stopTime")) if experiment is not None and experiment.get("stopTime") else STOP_TIME


def simulate(package, stop_time=None, step=STEP):
    """Run an SSP package; returns (record array of the connectors at every communication point, messages)."""
    package = Path(package)
    if not package.is_file():
        raise PackageError(f"{package}: no such file (make validate builds validation/systems/altitude_hold.ssp and "
                           "quadrotor.ssp)")
    if not zipfile.is_zipfile(package):
        raise PackageError(f"{package}: not an SSP package (a zip archive holding SystemStructure.ssd, e.g. "
                           f"validation/systems/altitude_hold.ssp from make ssp)")
    try:
        ssd = read_ssd(str(package))
    except Exception as exc:  # a zip without a valid SystemStructure.ssd
        raise PackageError(f"{package}: not an SSP package: {exc}") from None
    system = ssd.system
    stop_time = package_stop_time(package) if stop_time is None else stop_time
    if not stop_time > 0:
        raise PackageError(f"--stop-time = {stop_time} s: allowed > 0")
    connections = [(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in system.connections]
    messages = []
    with tempfile.TemporaryDirectory(prefix="mcsystem_") as unzipped:
        with zipfile.ZipFile(package) as z:
            z.extractall(unzipped)
        components = {}
        try:
            for element in system.elements:
                components[element.name] = _component(element, unzipped)
            ordered = _order(lambda name, output: _depends(components[name], output), connections)
            columns = [(e.name, k.name) for e in system.elements for k in e.connectors]
            kinds = [bool if components[a].variables[b].type == "Boolean" else float for a, b in columns]
            rows, time = [], 0.0
            n = int(round(stop_time / step))
            for k in range(n + 1):
                time = k * step
                for a, b, c, d in ordered:  # the outputs at this instant, handed on in feedthrough order
                    components[c].set(**{d: components[a].get([b])[b]})
                rows.append((time, *(kind(components[a].get([b])[b]) for (a, b), kind in zip(columns, kinds))))
                if k == n:
                    break
                for c in components.values():
                    c.step(step, at=time)
        finally:
            for name, c in components.items():
                messages += [f"{name} {m}" for m in c.messages]
                c.close()
    dtype = [("time", float)] + [(f"{a}.{b}", bool if isinstance(rows[0][1 + i], bool) else float)
                                 for i, (a, b) in enumerate(columns)]
    return np.array(rows, dtype=dtype), messages


def summary(result, tolerance=0.5):
    """What the run did: hold error, settling time, energy, charge, landing. [SI units]"""
    t, z, r = result["time"], result["vertical.altitude"], result["controller.altitude_setpoint"]
    target = float(np.max(r))
    reached = np.flatnonzero(r >= target)  # the commanded hold
    hold_start, hold_end = t[reached[0]], t[reached[-1]]
    off = np.abs(z - target) > tolerance
    inside = (t >= hold_start) & (t <= hold_end)
    late = np.flatnonzero(off & inside)
    settled = hold_start if late.size == 0 else t[late[-1]] + (t[1] - t[0])
    step = t[1] - t[0]
    power = result["propulsion.battery_voltage"] * result["propulsion.battery_current"]
    energy = float(np.sum(power[:-1]) * step)  # the rectangle rule of the FMU's own Euler steps [J]
    return {"target_altitude": target, "hold_start": hold_start, "hold_end": hold_end,
            "settling_time": settled - hold_start,
            "hold_error": float(np.max(np.abs(z[(t >= settled) & (t <= hold_end)] - target))),
            "max_altitude": float(np.max(z)), "energy": energy,
            "charge_drawn": float(result["propulsion.charge_drawn"][-1]),
            "final_state_of_charge": float(result["propulsion.state_of_charge"][-1]),
            "landed_at": float(t[np.flatnonzero(result["vertical.on_ground"] & (t > hold_end))[0]])
            if np.any(result["vertical.on_ground"] & (t > hold_end)) else float("nan")}


def plot(result, path):
    """Altitude, throttle, battery current and state of charge over time."""
    from .plots import plt, save

    t = result["time"]
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 8))
    axes[0].plot(t, result["controller.altitude_setpoint"], "--", label="commanded")
    axes[0].plot(t, result["vertical.altitude"], label="flown")
    axes[0].set_ylabel("altitude [m]")
    axes[0].legend()
    axes[1].plot(t, result["controller.throttle"])
    axes[1].set_ylabel("throttle [1]")
    axes[2].plot(t, result["propulsion.battery_current"])
    axes[2].set_ylabel("battery current [A]")
    axes[3].plot(t, result["propulsion.state_of_charge"])
    axes[3].set_ylabel("state of charge [1]")
    axes[3].set_xlabel("time [s]")
    fig.suptitle("altitude_hold.ssp: propulsion FMU, vertical dynamics, altitude controller")
    return save(fig, path)


if __name__ == "__main__":
    import argparse

    cli = argparse.ArgumentParser(prog="python -m validation.system",
                                  description="Write the closed-loop SSP package: the propulsion FMU given, the "
                                              "vertical-dynamics and altitude-controller FMUs built now.")
    cli.add_argument("propulsion", help="the propulsion FMU (FMI 2.0, e.g. build/native/MulticopterPropulsion.fmu)")
    cli.add_argument("dest", nargs="?", default=str(PACKAGE), help="the package to write (default: %(default)s)")
    args = cli.parse_args()
    if not Path(args.propulsion).is_file():
        cli.error(f"propulsion: no file {args.propulsion} (make native builds build/native/MulticopterPropulsion.fmu)")
    print(write_package(Path(args.propulsion), Path(args.dest)))
