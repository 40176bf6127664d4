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

# name, kind, role, start, low, high, unit, description
MODELS = {
    "VerticalDynamics": ("vertical.c", "Vertical dynamics of a multicopter: m dv/dt = thrust - weight - drag v|v|, "
                         "on the ground until the thrust lifts it", [
        ("weight", "Real", "parameter", 14.7, 1e-3, 1e6, "N", "Weight of the vehicle with its payload, G = m g"),
        ("gravity", "Real", "parameter", interface.G, 1.0, 30.0, "m/s2", "Gravitational acceleration g"),
        ("drag", "Real", "parameter", 0.05, 0.0, 1e3, "N.s2/m2", "Vertical drag coefficient (drag = drag v|v|)"),
        ("thrust", "Real", "input", 0.0, 0.0, 1e6, "N", "Total thrust of the rotors, up"),
        ("altitude", "Real", "output", 0.0, 0.0, INF, "m", "Height above the ground z"),
        ("vertical_speed", "Real", "output", 0.0, -INF, INF, "m/s", "Vertical speed v, up positive"),
        ("on_ground", "Boolean", "output", 1.0, 0.0, 1.0, "", "On the ground: z = 0 and thrust <= weight"),
    ]),
    "AltitudeController": ("controller.c", "Altitude controller: take off, climb, hold, descend, land; PI on the "
                           "altitude error with damping on the vertical-speed error, clamped, anti-windup", [
        ("target_altitude", "Real", "parameter", 10.0, 0.1, 1e4, "m", "Altitude to climb to and hold"),
        ("takeoff_time", "Real", "parameter", 1.0, 0.0, 1e6, "s", "Time the climb starts (motors off before)"),
        ("climb_rate", "Real", "parameter", 1.0, 0.01, 20.0, "m/s", "Rate of the commanded climb"),
        ("hold_time", "Real", "parameter", 30.0, 0.0, 1e6, "s", "Time the target altitude is held"),
        ("descent_rate", "Real", "parameter", 0.5, 0.01, 20.0, "m/s", "Rate of the commanded descent"),
        ("landed_altitude", "Real", "parameter", 0.05, 0.0, 10.0, "m",
         "Below this after the descent the vehicle has landed: motors off"),
        ("hover_throttle", "Real", "parameter", 0.5, 0.0, 1.0, "1", "Feed-forward: the throttle that hovers"),
        ("kp", "Real", "parameter", 0.06, 0.0, 100.0, "1/m", "Proportional gain on the altitude error"),
        ("ki", "Real", "parameter", 0.02, 0.0, 100.0, "1/(m.s)", "Integral gain on the altitude error"),
        ("kd", "Real", "parameter", 0.07, 0.0, 100.0, "s/m", "Damping gain on the vertical-speed error"),
        ("throttle_min", "Real", "parameter", 0.0, 0.0, 1.0, "1", "Lowest throttle commanded in flight"),
        ("throttle_max", "Real", "parameter", 1.0, 0.0, 1.0, "1", "Highest throttle commanded"),
        ("altitude", "Real", "input", 0.0, -1e4, 1e4, "m", "Measured altitude z"),
        ("vertical_speed", "Real", "input", 0.0, -1e3, 1e3, "m/s", "Measured vertical speed v"),
        ("throttle", "Real", "output", 0.0, 0.0, 1.0, "1", "Throttle command to the propulsion"),
        ("altitude_setpoint", "Real", "output", 0.0, 0.0, INF, "m", "Commanded altitude r of the profile"),
        ("clamped", "Boolean", "output", 0.0, 0.0, 1.0, "", "The throttle is held at a limit"),
        ("integral", "Real", "local", 0.0, -INF, INF, "m.s", "Integral of the altitude error"),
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
    root.append(unit_definitions({row[6] for row in table if row[6]}, UNITS))
    variables = ET.SubElement(root, "ModelVariables")
    index = {row[0]: k + 1 for k, row in enumerate(table)}
    for vr, (var, kind, role, start, low, high, unit, text) in enumerate(table):
        variability = "fixed" if role == "parameter" else ("continuous" if kind == "Real" else "discrete")
        sv = ET.SubElement(variables, "ScalarVariable", name=var, valueReference=str(vr), description=text,
                           causality=role, variability=variability)
        attributes = {}
        if role in ("parameter", "input") or role == "local":
            attributes["start"] = _number(start) if kind == "Real" else str(bool(start)).lower()
        if role == "local":
            sv.set("initial", "exact")
        if kind == "Real":
            attributes["unit"] = unit
            if role != "local":
                attributes.update(range_attributes(kind, low, high))
        ET.SubElement(sv, kind, attributes)
    structure = ET.SubElement(root, "ModelStructure")
    outputs = ET.SubElement(structure, "Outputs")
    initial = []
    for var, kind, role, *_ in table:
        if role == "output":
            depends = " ".join(str(index[i]) for i in FEEDTHROUGH[name].get(var, []))
            ET.SubElement(outputs, "Unknown", index=str(index[var]), dependencies=depends)
            initial.append((var, depends))
    unknowns = ET.SubElement(structure, "InitialUnknowns")
    for var, _ in initial:
        ET.SubElement(unknowns, "Unknown", index=str(index[var]))
    return with_content_guid(root)


def variables_files(guid, table):
    identifiers = [f"VR_{row[0].upper()}" for row in table]
    header = ["/* Generated by fmu_src/fmu_build/system.py: do not edit. */", "#ifndef VARIABLES_H", "#define VARIABLES_H",
              "", f"#define N_VALUES {len(table)}", f'#define INSTANTIATION_TOKEN "{guid}"', "", "enum {"]
    header += [f"    {ident} = {vr}," for vr, ident in enumerate(identifiers)] + ["};", "", "#endif", ""]
    body = ["/* Generated by fmu_src/fmu_build/system.py: do not edit. */", '#include "small.h"', "",
            "const Variable VARIABLES[N_VALUES] = {"]
    for var, kind, role, start, low, high, unit, _ in table:
        body.append(f'    {{"{var}", {kind.upper()}, {role.upper()}, {float(start).hex()}, {float(low).hex()}, '
                    f'{float(high).hex()}, "{unit}"}},')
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
