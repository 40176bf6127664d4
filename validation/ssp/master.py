"""Running an SSP 1.0 package: a small fixed-step master over fmpy.

``simulate`` reads the SSD with fmpy (``fmpy.ssp.ssd.read_ssd``, validated against the SSP schema), applies each
component's parameter binding (an ``.ssv`` in the package, or inline values), and steps every FMU at a fixed
communication step. At each communication point the outputs are read and handed on in the order the FMUs'
own ModelStructure allows: an output is read only after every input it depends on at once (its direct
feedthrough) has been set, so that the controller's throttle reaches the propulsion and its thrust reaches
the vehicle in the same instant, without a step's delay. A cycle through direct feedthrough would be an
algebraic loop: refused, naming it.
"""
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
from fmpy.ssp.ssd import read_ssd

from ..fmu import PropulsionFmu
from .writer import SSD, STEP

DEFAULT_STOP_TIME = 70.0  # [s]: a package without a DefaultExperiment runs as long as the altitude-hold example


class PackageError(ValueError):
    """A package that cannot be run; the message says why."""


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
    """The stop time of a package's DefaultExperiment (fmpy's read_ssd does not read it) [s]; DEFAULT_STOP_TIME without
    one."""
    with zipfile.ZipFile(package) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    experiment = root.find(f"{{{SSD}}}DefaultExperiment")
    return float(experiment.get("stopTime")) if experiment is not None and experiment.get("stopTime") \
        else DEFAULT_STOP_TIME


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
