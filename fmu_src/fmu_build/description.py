"""The one modelDescription writer of the project's FMUs: the pythonfmu FMU (``slave``), the native FMU in FMI 2 and
FMI 3 (``native``) and the closed-loop example's small FMUs (``system``) each describe themselves as an :class:`Fmu`
and :func:`model_description` writes it, for FMI 2.0 or FMI 3.0."""
import dataclasses
import hashlib
import uuid
from typing import Optional
from xml.etree import ElementTree as ET

from multicopter.interface import UNBOUNDED

BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
# the log categories of every FMU the project builds: pythonfmu's own, and the native glue's (instance.h: LOG_WARNING
# ... LOG_ALL, in this order); "fmi2" in a description becomes the FMI version's
LOG_CATEGORIES = (("logStatusWarning", "Log messages with fmi2Warning status."),
                  ("logStatusDiscard", "Log messages with fmi2Discard status."),
                  ("logStatusError", "Log messages with fmi2Error status."),
                  ("logStatusFatal", "Log messages with fmi2Fatal status."),
                  ("logAll", "Log all messages."))


@dataclasses.dataclass(frozen=True)
class Fmu:
    """What a modelDescription says of one FMU.

    ``variables`` are ``multicopter.interface.Variable``, in value-reference order. ``interfaces`` maps the FMI
    version to {"ModelExchange" or "CoSimulation": its capability attributes}. ``states`` pairs each continuous
    state (Model Exchange) with the variable that is its derivative; ``indicators`` are the event indicators as FMI 3
    exposes them, (name, unit, description). ``feedthrough`` maps an output to the inputs it depends on at once;
    None declares no dependencies (every variable may be one).
    """

    name: str  # modelName and modelIdentifier
    description: str
    generation_tool: str
    variables: tuple
    units: dict  # every unit of the variables: {name: {base unit: exponent, "factor", "offset"}}
    interfaces: dict
    author: Optional[str] = None
    version: Optional[str] = None
    sources: tuple = ()  # the C files to compile (FMI 2's SourceFiles; FMI 3's are in buildDescription.xml)
    log_categories: tuple = ()  # (name, description with "fmi2" for the status names)
    experiment: Optional[dict] = None  # interface.DEFAULT_EXPERIMENT's form
    states: tuple = ()
    indicators: tuple = ()
    feedthrough: Optional[dict] = None


def unit_definitions(names, units):
    """<UnitDefinitions> of the units ``names``, each's BaseUnit from ``units`` {name: {base unit: exponent,
    "factor", "offset"}} (``interface.UNITS``'s form)."""
    element = ET.Element("UnitDefinitions")
    for name in sorted(names):
        spec = dict(units[name])
        base = {k: str(spec[k]) for k in BASE_UNITS if k in spec}
        for key in ("factor", "offset"):
            if key in spec:
                base[key] = repr(float(spec[key]))
        ET.SubElement(ET.SubElement(element, "Unit", name=name), "BaseUnit", base)
    return element


def range_attributes(kind, low, high):
    """{"min", "max"} of a Real (repr of the double) or an Integer, for the bounds that are given and finite."""
    if kind not in ("Real", "Integer"):
        return {}
    text = (lambda x: repr(float(x))) if kind == "Real" else (lambda x: str(int(x)))
    return {key: text(bound) for key, bound in (("min", low), ("max", high))
            if bound is not None and abs(bound) < UNBOUNDED}


def start_text(v):
    """A start value as the modelDescription gives it: a Real in at most 16 significant digits where they read back
    the same double (pythonfmu's form), else its repr; an Integer's digits; a Boolean's true or false."""
    if v.type == "Boolean":
        return str(bool(v.start)).lower()
    if v.type == "Integer":
        return str(int(v.start))
    short = f"{float(v.start):.16g}"
    return short if float(short) == float(v.start) else repr(float(v.start))


def with_content_guid(root):
    """The modelDescription ``root`` (indented) as a document, its guid derived from its content: the same sources
    give the same GUID, and another FMU another."""
    root.set("guid", "{00000000-0000-0000-0000-000000000000}")
    ET.indent(root)
    content = ET.tostring(root, encoding="unicode")
    root.set("guid", "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, hashlib.sha256(content.encode()).hexdigest())) + "}")
    return document(root)


def document(root):
    """An XML document of ``root``, indented, with its declaration: every file the builds write."""
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def _header(fmu, fmi_version, token):
    identity = {"fmiVersion": f"{fmi_version}.0", "modelName": fmu.name}
    about = {key: value for key, value in (("description", fmu.description), ("author", fmu.author),
                                           ("version", fmu.version)) if value is not None}
    naming = {"generationTool": fmu.generation_tool, "variableNamingConvention": "structured"}
    if fmi_version == 3:
        return ET.Element("fmiModelDescription", {**identity, "instantiationToken": token, **about, **naming})
    root = ET.Element("fmiModelDescription", {**identity, "guid": "", **naming, **about})
    if "ModelExchange" in fmu.interfaces[2]:
        root.set("numberOfEventIndicators", str(len(fmu.indicators)))
    return root


def _interfaces(root, fmu, fmi_version):
    for kind, attributes in fmu.interfaces[fmi_version].items():
        element = ET.SubElement(root, kind, {"modelIdentifier": fmu.name, **attributes})
        if fmi_version == 2 and fmu.sources:
            files = ET.SubElement(element, "SourceFiles")
            for name in fmu.sources:
                ET.SubElement(files, "File", name=name)


def _units(root, fmu, fmi_version):
    names = {v.unit for v in fmu.variables if v.unit and v.type == "Real"}
    units = dict(fmu.units)
    if fmi_version == 3:  # time and the event indicators are variables in FMI 3
        names |= {"s"} | {unit for _, unit, _ in fmu.indicators}
        units.setdefault("s", {"s": 1})
    root.append(unit_definitions(names, units))


def _categories_and_experiment(root, fmu, fmi_version):
    if fmu.log_categories:
        categories = ET.SubElement(root, "LogCategories")
        for name, description in fmu.log_categories:
            ET.SubElement(categories, "Category", name=name, description=description.replace("fmi2", f"fmi{fmi_version}"))
    if fmu.experiment:
        e = fmu.experiment
        ET.SubElement(root, "DefaultExperiment", startTime=str(e["start_time"]), stopTime=str(e["stop_time"]),
                      stepSize=str(e["step_size"]))


def _typed_attributes(v, derivative_of, reference):
    attributes = {}
    if v.start is not None and v.causality != "output":
        attributes["start"] = start_text(v)
    if v.name in derivative_of:
        attributes["derivative"] = reference[derivative_of[v.name]]
    if v.type == "Real" and v.unit:
        attributes["unit"] = v.unit
    attributes.update(range_attributes(v.type, v.low, v.high))
    return attributes


def _fmi2(fmu):
    root = _header(fmu, 2, None)
    _interfaces(root, fmu, 2)
    _units(root, fmu, 2)
    _categories_and_experiment(root, fmu, 2)
    index = {v.name: str(k + 1) for k, v in enumerate(fmu.variables)}  # FMI 2 refers to variables by position
    derivative_of = {derivative: state for state, derivative in fmu.states}
    variables = ET.SubElement(root, "ModelVariables")
    for vr, v in enumerate(fmu.variables):
        sv = ET.SubElement(variables, "ScalarVariable", name=v.name, valueReference=str(vr), description=v.description,
                           causality=v.causality, variability=v.variability)
        if v.causality == "local":
            sv.set("initial", "exact")
        ET.SubElement(sv, v.type, _typed_attributes(v, derivative_of, index))
    outputs = [v for v in fmu.variables if v.causality == "output"]
    structure = ET.SubElement(root, "ModelStructure")
    listed = ET.SubElement(structure, "Outputs")
    for v in outputs:
        unknown = ET.SubElement(listed, "Unknown", index=index[v.name])
        if fmu.feedthrough is not None:
            unknown.set("dependencies", " ".join(index[i] for i in fmu.feedthrough.get(v.name, [])))
    if fmu.states:
        listed = ET.SubElement(structure, "Derivatives")
        for _, derivative in fmu.states:
            ET.SubElement(listed, "Unknown", index=index[derivative])
    listed = ET.SubElement(structure, "InitialUnknowns")
    for v in outputs:
        ET.SubElement(listed, "Unknown", index=index[v.name])
    return with_content_guid(root)


def _fmi3(fmu, token):
    root = _header(fmu, 3, token)
    _interfaces(root, fmu, 3)
    _units(root, fmu, 3)
    _categories_and_experiment(root, fmu, 3)
    n = len(fmu.variables)
    reference = {v.name: str(vr) for vr, v in enumerate(fmu.variables)}
    derivative_of = {derivative: state for state, derivative in fmu.states}
    variables = ET.SubElement(root, "ModelVariables")
    # after the FMI 2 table's value references: time, then the event indicators (fmi3.c: TIME_VR, INDICATOR_VR)
    ET.SubElement(variables, "Float64", name="time", valueReference=str(n), description="Simulation time",
                  causality="independent", variability="continuous", unit="s")
    for k, (name, unit, description) in enumerate(fmu.indicators):
        ET.SubElement(variables, "Float64", name=name, valueReference=str(n + 1 + k), description=description,
                      causality="local", variability="continuous", unit=unit)
    for vr, v in enumerate(fmu.variables):
        attributes = dict(name=v.name, valueReference=str(vr), description=v.description, causality=v.causality,
                          variability=v.variability)
        if v.causality == "local":
            attributes["initial"] = "exact"
        ET.SubElement(variables, FMI3_TYPES[v.type], {**attributes, **_typed_attributes(v, derivative_of, reference)})
    outputs = [v for v in fmu.variables if v.causality == "output"]
    structure = ET.SubElement(root, "ModelStructure")
    for v in outputs:
        output = ET.SubElement(structure, "Output", valueReference=reference[v.name])
        if fmu.feedthrough is not None:
            output.set("dependencies", " ".join(reference[i] for i in fmu.feedthrough.get(v.name, [])))
    for _, derivative in fmu.states:
        ET.SubElement(structure, "ContinuousStateDerivative", valueReference=reference[derivative])
    for v in outputs:
        ET.SubElement(structure, "InitialUnknown", valueReference=reference[v.name])
    for k in range(len(fmu.indicators)):
        ET.SubElement(structure, "EventIndicator", valueReference=str(n + 1 + k))
    return document(root)


def model_description(fmu, fmi_version=2, token=None):
    """The modelDescription.xml of ``fmu`` for FMI ``fmi_version`` (2 or 3). FMI 2's has a content GUID; FMI 3's
    instantiation token is ``token`` (the native build gives both versions the FMI 2 GUID, the one its C table
    holds)."""
    return _fmi2(fmu) if fmi_version == 2 else _fmi3(fmu, token)


def guid_of(document):
    """The GUID of an FMI 2 modelDescription."""
    return ET.fromstring(document).get("guid")
