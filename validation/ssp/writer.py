"""Writing SSP 1.0 packages: ``write_ssp`` (the FMUs, their parameter sets and the SystemStructure.ssd of their
components, connections and experiment) and ``write_ssv`` (a vehicle as a parameter set, as
``multicopter parameters VEHICLE --ssv`` writes it). ``master`` runs what they write."""
from pathlib import Path
from xml.etree import ElementTree as ET

from fmpy import read_model_description

import MulticopterRotors
from fmu_build.description import document
from fmu_build.slave import archive
from multicopter import interface

# SSP 1.0's namespaces, and OMSimulator's for its annotations
SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
OMS_LOOP_TOLERANCE = 1e-4  # OMSimulator's own default (--tolerance), which its command line sets and its API does not
STEP = 0.01  # [s]: the communication step of every package written here (the master's default)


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


def write_ssv(vehicle, path, values=None, rotors=False):
    """The vehicle as an SSP 1.0 parameter set (.ssv): every FMU parameter and the weight input's start value (with
    ``rotors``, the rotor-level FMU's: no weight, its own parameters ``Vehicle.rotor_parameters``), by FMU name, each
    Real with its unit (defined in the file's Units, as interface.UNITS has them); ``values`` (FMU name -> value: a
    problem's settings and inputs) replace or add to them."""
    ET.register_namespace("ssv", SSV)
    ET.register_namespace("ssc", SSC)
    root = ET.Element(f"{{{SSV}}}ParameterSet", version="1.0", name=vehicle.key)
    parameters = ET.SubElement(root, f"{{{SSV}}}Parameters")
    used = []
    own = vehicle.rotor_parameters() if rotors else {"weight": vehicle.weight}
    for name, value in {**vehicle.host_parameters(), **own, **(values or {})}.items():
        var = MulticopterRotors.BY_NAME.get(name) or interface.BY_NAME[name]
        entry = ET.SubElement(ET.SubElement(parameters, f"{{{SSV}}}Parameter", name=name), f"{{{SSV}}}{var.type}")
        if var.type == "Boolean":
            entry.set("value", str(bool(value)).lower())
        elif var.type == "Integer":
            entry.set("value", str(int(value)))
        else:
            entry.set("value", repr(float(value)))
            if var.unit:
                entry.set("unit", var.unit)
                used.append(var.unit)
    units = ET.SubElement(root, f"{{{SSV}}}Units")
    for unit in dict.fromkeys(used):
        base = dict(interface.UNITS[unit])
        ET.SubElement(ET.SubElement(units, f"{{{SSC}}}Unit", name=unit), f"{{{SSC}}}BaseUnit",
                      {k: repr(float(v)) if k in ("factor", "offset") else str(v) for k, v in base.items()})
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(root).write(path, encoding="UTF-8", xml_declaration=True)
    return path
