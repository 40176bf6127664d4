"""Build the closed-loop example's two small FMUs (``validation/system.py`` writes the SSP package around them).

``VerticalDynamics.fmu`` (thrust in, altitude and vertical speed out, ground contact) and
``AltitudeController.fmu`` (altitude and vertical speed in, throttle out) are FMI 2.0 co-simulation FMUs
built like the native propulsion FMU: C sources in ``fmu_src/system`` (``small.c``, the generic glue, and
one model file each), a variable table here generated into ``variables.h``/``variables.c`` and the
modelDescription, linux64 (and win64 where the cross-compiler is), the sources inside, fixed timestamps.

Usage: python -m fmu_build.system [FOLDER]
"""
import shutil
import subprocess
import tempfile
from pathlib import Path
from xml.etree import ElementTree as ET

from multicopter import interface

from . import ROOT, SOURCES, native, slave
from .description import UNBOUNDED as INF, range_attributes, unit_definitions, with_content_guid

SYSTEM = SOURCES / "system"

def _variable(name, kind, causality, start, low, high, unit, description):
    """A small FMU's variable as the interface's are (``multicopter.interface.Variable``)."""
    return interface.Variable(name, kind, causality, description, unit, start, low, high)


# each small FMU's C model, its description, and its variables in value-reference order
MODELS = {
    "VerticalDynamics": ("vertical.c", "Vertical dynamics of a multicopter: m dv/dt = thrust - weight - drag v|v|, "
                         "on the ground until the thrust lifts it", [
        _variable("weight", "Real", "parameter", 14.7, 1e-3, 1e6, "N", "Weight of the vehicle with its payload, G = m g"),
        _variable("gravity", "Real", "parameter", interface.G, 1.0, 30.0, "m/s2", "Gravitational acceleration g"),
        _variable("drag", "Real", "parameter", 0.05, 0.0, 1e3, "N.s2/m2", "Vertical drag coefficient (drag = drag v|v|)"),
        _variable("thrust", "Real", "input", 0.0, 0.0, 1e6, "N", "Total thrust of the rotors, up"),
        _variable("altitude", "Real", "output", 0.0, 0.0, INF, "m", "Height above the ground z"),
        _variable("vertical_speed", "Real", "output", 0.0, -INF, INF, "m/s", "Vertical speed v, up positive"),
        _variable("on_ground", "Boolean", "output", 1.0, 0.0, 1.0, "", "On the ground: z = 0 and thrust <= weight"),
    ]),
    "AltitudeController": ("controller.c", "Altitude controller: take off, climb, hold, descend, land; PI on the "
                           "altitude error with damping on the vertical-speed error, clamped, anti-windup", [
        _variable("target_altitude", "Real", "parameter", 10.0, 0.1, 1e4, "m", "Altitude to climb to and hold"),
        _variable("takeoff_time", "Real", "parameter", 1.0, 0.0, 1e6, "s", "Time the climb starts (motors off before)"),
        _variable("climb_rate", "Real", "parameter", 1.0, 0.01, 20.0, "m/s", "Rate of the commanded climb"),
        _variable("hold_time", "Real", "parameter", 30.0, 0.0, 1e6, "s", "Time the target altitude is held"),
        _variable("descent_rate", "Real", "parameter", 0.5, 0.01, 20.0, "m/s", "Rate of the commanded descent"),
        _variable("landed_altitude", "Real", "parameter", 0.05, 0.0, 10.0, "m",
         "Below this after the descent the vehicle has landed: motors off"),
        _variable("hover_throttle", "Real", "parameter", 0.5, 0.0, 1.0, "1", "Feed-forward: the throttle that hovers"),
        _variable("kp", "Real", "parameter", 0.06, 0.0, 100.0, "1/m", "Proportional gain on the altitude error"),
        _variable("ki", "Real", "parameter", 0.02, 0.0, 100.0, "1/(m.s)", "Integral gain on the altitude error"),
        _variable("kd", "Real", "parameter", 0.07, 0.0, 100.0, "s/m", "Damping gain on the vertical-speed error"),
        _variable("throttle_min", "Real", "parameter", 0.0, 0.0, 1.0, "1", "Lowest throttle commanded in flight"),
        _variable("throttle_max", "Real", "parameter", 1.0, 0.0, 1.0, "1", "Highest throttle commanded"),
        _variable("altitude", "Real", "input", 0.0, -1e4, 1e4, "m", "Measured altitude z"),
        _variable("vertical_speed", "Real", "input", 0.0, -1e3, 1e3, "m/s", "Measured vertical speed v"),
        _variable("throttle", "Real", "output", 0.0, 0.0, 1.0, "1", "Throttle command to the propulsion"),
        _variable("altitude_setpoint", "Real", "output", 0.0, 0.0, INF, "m", "Commanded altitude r of the profile"),
        _variable("clamped", "Boolean", "output", 0.0, 0.0, 1.0, "", "The throttle is held at a limit"),
        _variable("integral", "Real", "local", 0.0, -INF, INF, "m.s", "Integral of the altitude error"),
    ]),
}
# which outputs depend on which inputs at once (direct feedthrough): the master orders its calls by these
FEEDTHROUGH = {"VerticalDynamics": {"on_ground": ["thrust"]},
               "AltitudeController": {"throttle": ["altitude", "vertical_speed"], "clamped": ["altitude",
                                                                                                  "vertical_speed"]}}
UNITS = {"N": dict(kg=1, m=1, s=-2), "m/s2": dict(m=1, s=-2), "N.s2/m2": dict(kg=1, m=-1), "m": dict(m=1),
         "m/s": dict(m=1, s=-1), "s": dict(s=1), "1": {}, "1/m": dict(m=-1), "1/(m.s)": dict(m=-1, s=-1),
         "s/m": dict(s=1, m=-1), "m.s": dict(m=1, s=1)}


def _number(x):
    return repr(float(x))


def model_description(name, description, table):
    """The FMI 2.0 modelDescription of one small FMU, with a content GUID."""
    root = ET.Element("fmiModelDescription", fmiVersion="2.0", modelName=name, guid="",
                      description=description, generationTool="multicopter-fmu fmu_build.system",
                      variableNamingConvention="structured", numberOfEventIndicators="0")
    cs = ET.SubElement(root, "CoSimulation", modelIdentifier=name, canHandleVariableCommunicationStepSize="true",
                       canGetAndSetFMUstate="true", canNotUseMemoryManagementFunctions="false")
    files = ET.SubElement(cs, "SourceFiles")
    for source in ("small.c", MODELS[name][0], "variables.c"):
        ET.SubElement(files, "File", name=source)
    root.append(unit_definitions({v.unit for v in table if v.unit}, UNITS))
    variables = ET.SubElement(root, "ModelVariables")
    index = {v.name: k + 1 for k, v in enumerate(table)}
    for vr, v in enumerate(table):
        sv = ET.SubElement(variables, "ScalarVariable", name=v.name, valueReference=str(vr), description=v.description,
                           causality=v.causality, variability=v.variability)
        attributes = {}
        if v.causality in ("parameter", "input", "local"):
            attributes["start"] = _number(v.start) if v.type == "Real" else str(bool(v.start)).lower()
        if v.causality == "local":
            sv.set("initial", "exact")
        if v.type == "Real":
            attributes["unit"] = v.unit
            if v.causality != "local":
                attributes.update(range_attributes(v.type, v.low, v.high))
        ET.SubElement(sv, v.type, attributes)
    structure = ET.SubElement(root, "ModelStructure")
    outputs = ET.SubElement(structure, "Outputs")
    initial = []
    for v in table:
        if v.causality == "output":
            depends = " ".join(str(index[i]) for i in FEEDTHROUGH[name].get(v.name, []))
            ET.SubElement(outputs, "Unknown", index=str(index[v.name]), dependencies=depends)
            initial.append((v.name, depends))
    unknowns = ET.SubElement(structure, "InitialUnknowns")
    for var, _ in initial:
        ET.SubElement(unknowns, "Unknown", index=str(index[var]))
    return with_content_guid(root)


def variables_files(guid, table):
    identifiers = [f"VR_{v.name.upper()}" for v in table]
    header = ["/* Generated by fmu_src/fmu_build/system.py: do not edit. */", "#ifndef VARIABLES_H", "#define VARIABLES_H",
              "", f"#define N_VALUES {len(table)}", f'#define INSTANTIATION_TOKEN "{guid}"', "", "enum {"]
    header += [f"    {ident} = {vr}," for vr, ident in enumerate(identifiers)] + ["};", "", "#endif", ""]
    body = ["/* Generated by fmu_src/fmu_build/system.py: do not edit. */", '#include "small.h"', "",
            "const Variable VARIABLES[N_VALUES] = {"]
    for v in table:
        body.append(f'    {{"{v.name}", {v.type.upper()}, {v.causality.upper()}, {float(v.start).hex()}, '
                    f'{float(v.low).hex()}, {float(v.high).hex()}, "{v.unit}"}},')
    body += ["};", ""]
    return "\n".join(header), "\n".join(body)


def build_fmu_of(name, folder):
    """One small FMU in ``folder``; returns its path."""
    source, description, table = MODELS[name]
    md = model_description(name, description, table)
    guid = ET.fromstring(md).get("guid")
    entries = {"modelDescription.xml": md}
    with tempfile.TemporaryDirectory(prefix="mcsystem_") as tmp:
        work = Path(tmp)
        for file in ("small.h", "small.c", source):
            shutil.copy(SYSTEM / file, work / file)
        header, body = variables_files(guid, table)
        (work / "variables.h").write_text(header)
        (work / "variables.c").write_text(body)
        entries.update({f"sources/{p.name}": p.read_bytes() for p in sorted(work.glob("*.[ch]"))})
        compiled = ["small.c", source, "variables.c"]
        for compiler, platform, suffix, extra in (
                ("cc", "linux64", "so", ["-fPIC", "-fvisibility=hidden", "-lm"]),
                (native.MINGW, "win64", "dll", ["-static", "-static-libgcc", "-Wl,--no-insert-timestamp", "-lm"])):
            if shutil.which(compiler) is None:
                continue
            subprocess.run([compiler, *native.FLAGS, "-shared", "-I", str(native.fmi_headers()), "-I", ".",
                            "-o", f"{name}.{suffix}", *compiled, *extra], cwd=work, check=True, capture_output=True,
                           text=True)
            entries[f"binaries/{platform}/{name}.{suffix}"] = (work / f"{name}.{suffix}").read_bytes()
    path = Path(folder) / f"{name}.fmu"
    path.write_bytes(slave.archive(entries))
    return path


if __name__ == "__main__":
    import argparse

    cli = argparse.ArgumentParser(description="Build the closed-loop example's VerticalDynamics.fmu and "
                                              "AltitudeController.fmu (`python -m validation.system` writes the SSP "
                                              "package with them).")
    cli.add_argument("folder", nargs="?", default=str(ROOT / "build" / "system"),
                     help="where to write them (default: %(default)s)")
    folder = Path(cli.parse_args().folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("VerticalDynamics", "AltitudeController"):
        print(build_fmu_of(name, folder))
