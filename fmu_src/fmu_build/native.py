"""Build build/native/MulticopterPropulsion.fmu: the propulsion chain in C, no Python at run time.

From ``multicopter/interface.py``, the one table of variables, this script
generates the modelDescription (through ``slave.complete_model_description``,
so that both FMUs declare their variables alike) and ``variables.h``, the C
variable table; it then compiles ``native/``'s model and glue (``COMPILED``: ``model.c``, ``policy.c``, ``glue.c``,
the generated ``variables.c``, and ``fmi2.c`` or ``fmi3.c``)

* for linux64 with the C compiler ``$CC`` (default ``cc``);
* for win64 with ``x86_64-w64-mingw32-gcc`` where it is installed, linked
  statically so that the DLL imports only Windows' own libraries;

and packs them with the sources (a source FMU: ``sources/``, listed in
``<SourceFiles>``) into a zip with fixed timestamps: the same sources give a
byte-identical FMU. It says what it left out, and how to add it.

With ``--fmi3`` it builds the FMI 3.0 FMU (default ``build/fmi3/``) from the
same sources and variable table: ``fmi3.c`` in place of ``fmi2.c``, FMI 3's
platform folders, ``sources/buildDescription.xml``.

Usage: python -m fmu_build.native [DEST.fmu] [--fmi3]

One piece: the native build, from the generated sources to the zipped FMU, for FMI 2 and FMI 3 alike.
"""
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from xml.etree import ElementTree as ET

from multicopter import __version__, interface, messages

from . import ROOT, SOURCES, slave
from .description import range_attributes

NATIVE = SOURCES / "native"
SOURCES = ("model.h", "model.c", "instance.h", "policy.c", "glue.c", "fmi2.c", "fmi3.c")  # the rest generated
GENERATED = ("variables.h", "variables.c", "sizes.h", "messages.h")
COMMON = ("model.c", "variables.c", "policy.c", "glue.c")
COMPILED = {2: COMMON + ("fmi2.c",), 3: COMMON + ("fmi3.c",)}  # by FMI version
DEFAULT_DEST3 = ROOT / "build" / "fmi3" / "MulticopterPropulsion.fmu"
PLATFORMS = {2: ("linux64", "win64"), 3: ("x86_64-linux", "x86_64-windows")}  # binaries/ folders
# FMI 3's variables after the FMI 2 table (fmi3.c: TIME_VR, INDICATOR_VR): time, then the event indicators
FMI3_EXTRA = (("time", "independent", "s", "Simulation time"),
              ("reserve_margin", "local", "C", "Event indicator: the charge above the reserve "
               "(initial charge - charge_drawn - reserve); crosses 0 when the reserve is reached"),
              ("charge_margin", "local", "C", "Event indicator: the charge left (initial charge - charge_drawn); "
               "crosses 0 when the battery is empty"))
# Model Exchange's continuous states, in the order of the state vector (policy.c's get_states), each with the
# variable that is its derivative; and its event indicators (policy.c's event_indicators).
STATES = (("charge_drawn", "battery_current"), ("distance", "ground_speed"))
EVENT_INDICATORS = 2
DEFAULT_DEST = ROOT / "build" / "native" / "MulticopterPropulsion.fmu"
IDENTIFIER = "MulticopterPropulsion"
MINGW = "x86_64-w64-mingw32-gcc"
WARNINGS = ["-std=c99", "-Wall", "-Wextra", "-pedantic"]
# No FMA contraction and no fast-math: the C code keeps the Python code's rounding, operation by operation.
# -fno-math-errno only lets sqrt be one instruction: no result changes.
FLAGS = WARNINGS + ["-Werror", "-O2", "-ffp-contract=off", "-fno-fast-math", "-fno-math-errno"]


LOG_CATEGORIES = (("logStatusWarning", "Log messages with fmi2Warning status."),
                  ("logStatusDiscard", "Log messages with fmi2Discard status."),
                  ("logStatusError", "Log messages with fmi2Error status."),
                  ("logStatusFatal", "Log messages with fmi2Fatal status."),
                  ("logAll", "Log all messages."))


def fmi_headers():
    """fmpy's copy of the standard FMI 2 headers."""
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def _start(v):
    if v.type == "Real":
        return f"{v.start:.16g}"  # as pythonfmu writes it
    return str(v.start).lower() if v.type == "Boolean" else str(int(v.start))


def raw_model_description():
    """The modelDescription before completion: what pythonfmu writes, for the native FMU."""
    root = ET.Element("fmiModelDescription", fmiVersion="2.0", modelName=IDENTIFIER, guid="",
                      generationTool="multicopter-fmu fmu_build.native", variableNamingConvention="structured",
                      description=interface.DESCRIPTION, author=interface.AUTHOR, version=__version__,
                      numberOfEventIndicators=str(EVENT_INDICATORS))
    me = ET.SubElement(root, "ModelExchange", modelIdentifier=IDENTIFIER, needsExecutionTool="false",
                       completedIntegratorStepNotNeeded="true", canBeInstantiatedOnlyOncePerProcess="false",
                       canNotUseMemoryManagementFunctions="false", canGetAndSetFMUstate="true",
                       canSerializeFMUstate="true", providesDirectionalDerivative="false")
    files = ET.SubElement(me, "SourceFiles")
    for name in COMPILED[2]:
        ET.SubElement(files, "File", name=name)
    cs = ET.SubElement(root, "CoSimulation", modelIdentifier=IDENTIFIER, needsExecutionTool="false",
                       canHandleVariableCommunicationStepSize="true", canInterpolateInputs="false",
                       maxOutputDerivativeOrder="0", canRunAsynchronuously="false",
                       canBeInstantiatedOnlyOncePerProcess="false", canNotUseMemoryManagementFunctions="false",
                       canGetAndSetFMUstate="true", canSerializeFMUstate="true",
                       providesDirectionalDerivative="false")
    files = ET.SubElement(cs, "SourceFiles")
    for name in COMPILED[2]:
        ET.SubElement(files, "File", name=name)
    categories = ET.SubElement(root, "LogCategories")
    for name, description in LOG_CATEGORIES:
        ET.SubElement(categories, "Category", name=name, description=description)
    experiment = interface.DEFAULT_EXPERIMENT  # as pythonfmu writes it for the other FMU
    ET.SubElement(root, "DefaultExperiment", startTime=str(experiment["start_time"]),
                  stopTime=str(experiment["stop_time"]), stepSize=str(experiment["step_size"]))
    variables = ET.SubElement(root, "ModelVariables")
    outputs = []
    index = {v.name: vr + 1 for vr, v in enumerate(interface.VARIABLES)}
    derivative_of = {derivative: state for state, derivative in STATES}
    for vr, v in enumerate(interface.VARIABLES):
        sv = ET.SubElement(variables, "ScalarVariable", name=v.name, valueReference=str(vr),
                           description=v.description, causality=v.causality, variability=v.variability)
        attributes = {} if v.start is None else {"start": _start(v)}
        if v.name in derivative_of:
            attributes["derivative"] = str(index[derivative_of[v.name]])
        ET.SubElement(sv, v.type, attributes)
        if v.causality == "output":
            outputs.append(vr + 1)
    structure = ET.SubElement(root, "ModelStructure")
    listed = ET.SubElement(structure, "Outputs")
    for k in outputs:
        ET.SubElement(listed, "Unknown", index=str(k))
    listed = ET.SubElement(structure, "Derivatives")
    for _, derivative in STATES:
        ET.SubElement(listed, "Unknown", index=str(index[derivative]))
    return ET.tostring(root, encoding="utf-8")


def fmi3_model_description(token):
    """The FMI 3.0 modelDescription of the same variables (value references, types, units, ranges, starts,
    descriptions), with time and the event indicators after them."""
    root = ET.Element("fmiModelDescription", fmiVersion="3.0", modelName=IDENTIFIER, instantiationToken=token,
                      description=interface.DESCRIPTION, author=interface.AUTHOR, version=__version__,
                      generationTool="multicopter-fmu fmu_build.native", variableNamingConvention="structured")
    ET.SubElement(root, "ModelExchange", modelIdentifier=IDENTIFIER, needsCompletedIntegratorStep="false",
                  canGetAndSetFMUState="true", canSerializeFMUState="true")
    ET.SubElement(root, "CoSimulation", modelIdentifier=IDENTIFIER, canHandleVariableCommunicationStepSize="true",
                  canGetAndSetFMUState="true", canSerializeFMUState="true", hasEventMode="false")
    units = slave.unit_definitions()
    unit = ET.SubElement(units, "Unit", name="s")
    ET.SubElement(unit, "BaseUnit", s="1")
    root.append(units)
    categories = ET.SubElement(root, "LogCategories")
    for name, description in LOG_CATEGORIES:
        ET.SubElement(categories, "Category", name=name, description=description.replace("fmi2", "fmi3"))
    experiment = interface.DEFAULT_EXPERIMENT
    ET.SubElement(root, "DefaultExperiment", startTime=str(experiment["start_time"]),
                  stopTime=str(experiment["stop_time"]), stepSize=str(experiment["step_size"]))
    variables = ET.SubElement(root, "ModelVariables")
    n = len(interface.VARIABLES)
    vr_of = {v.name: vr for vr, v in enumerate(interface.VARIABLES)}
    derivative_of = {derivative: state for state, derivative in STATES}
    for k, (name, causality, unit_name, description) in enumerate(FMI3_EXTRA):
        ET.SubElement(variables, "Float64", name=name, valueReference=str(n + k), description=description,
                      causality=causality, variability="continuous", unit=unit_name)
    for vr, v in enumerate(interface.VARIABLES):
        kind = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}[v.type]
        attributes = dict(name=v.name, valueReference=str(vr), description=v.description, causality=v.causality,
                          variability=v.variability)
        if v.start is not None:
            attributes["start"] = _start(v)
        if v.type == "Real" and v.unit:
            attributes["unit"] = v.unit
        attributes.update(range_attributes(v.type, v.low, v.high))
        if v.name in derivative_of:
            attributes["derivative"] = str(vr_of[derivative_of[v.name]])
        ET.SubElement(variables, kind, attributes)
    structure = ET.SubElement(root, "ModelStructure")
    outputs = [vr for vr, v in enumerate(interface.VARIABLES) if v.causality == "output"]
    for vr in outputs:
        ET.SubElement(structure, "Output", valueReference=str(vr))
    for _, derivative in STATES:
        ET.SubElement(structure, "ContinuousStateDerivative", valueReference=str(vr_of[derivative]))
    for vr in outputs:
        ET.SubElement(structure, "InitialUnknown", valueReference=str(vr))
    for k in range(EVENT_INDICATORS):
        ET.SubElement(structure, "EventIndicator", valueReference=str(n + 1 + k))
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def build_description():
    """sources/buildDescription.xml: FMI 3's list of the sources to compile."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    files = ET.SubElement(ET.SubElement(root, "BuildConfiguration", modelIdentifier=IDENTIFIER), "SourceFileSet",
                          language="C99")
    for name in COMPILED[3]:
        ET.SubElement(files, "SourceFile", name=name)
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def _c_identifier(name):
    """VR_ and the name in capitals, the dot as a double underscore (battery.voltage is not battery_voltage),
    an index as _k: propeller.table[1].speed is VR_PROPELLER__TABLE_1__SPEED."""
    return "VR_" + name.upper().replace("[", "_").replace("]", "").replace(".", "__")


def _c_double(x):
    return "0.0" if x is None else float(x).hex()  # exact: the Python value to the last bit


def variables_files(guid):
    """variables.h and variables.c: the variable table of interface.py in C, declared and defined."""
    from multicopter import chain

    assert interface.VARIABLES == interface.PARAMETERS + interface.INPUTS + interface.OUTPUTS
    assert len({_c_identifier(v.name) for v in interface.VARIABLES}) == len(interface.VARIABLES)
    first = interface.BY_NAME["propeller.table[1].speed"]
    table = [v for v in interface.PARAMETERS if v.index is not None]
    vr_of = {v.name: k for k, v in enumerate(interface.VARIABLES)}
    assert all(vr_of[v.name] == vr_of[first.name] + k for k, v in enumerate(table))  # TABLE_VR's layout
    checksum = hashlib.sha256("\n".join(f"{v.name} {v.type} {v.causality} {v.field} {v.to_si!r}"
                                         for v in interface.VARIABLES).encode()).hexdigest()[:16]

    point_fields = list(chain.OperatingPoint.__dataclass_fields__)
    head = ["/* Generated by fmu_src/fmu_build/native.py from fmu_src/multicopter/interface.py: do not edit. */",
            "#ifndef MULTICOPTER_VARIABLES_H", "#define MULTICOPTER_VARIABLES_H", "",
            "#include <stddef.h>", "", '#include "model.h"', "",
            "typedef enum { TYPE_REAL, TYPE_INTEGER, TYPE_BOOLEAN, TYPE_STRING } VariableType;",
            "typedef enum { CAUSALITY_PARAMETER, CAUSALITY_INPUT, CAUSALITY_OUTPUT } Causality;",
            "/* where an output comes from: the operating point, or the flight state */",
            "typedef enum { SOURCE_NONE, SOURCE_POINT, SOURCE_FLIGHT } Source;", "",
            "typedef struct {",
            "    const char *name;",
            "    VariableType type;",
            "    Causality causality;",
            "    int tunable, clamped;",
            "    double start;",
            "    int has_low, has_high, low_open, high_open;",
            "    double low, high;",
            "    double least_nonzero;    /* > 0: 0 is allowed, and [least_nonzero, high], nothing between */",
            "    const char *unit_suffix; /* ' unit' for messages, empty for dimensionless variables */",
            "    double to_si;            /* the FMU value times to_si is the model's SI value */",
            "    Source source;",
            "    size_t offset;           /* of the field in Propulsion (parameters) or the source (outputs) */",
            "} Variable;", "",
            f"#define N_VARIABLES {len(interface.VARIABLES)}",
            "/* the table holds the parameters, then the inputs, then the outputs */",
            f"#define FIRST_INPUT {len(interface.PARAMETERS)}",
            f"#define FIRST_OUTPUT {len(interface.PARAMETERS) + len(interface.INPUTS)}",
            f'#define INSTANTIATION_TOKEN "{guid}"',
            "/* of the names, types, fields and units above: a saved state of another table is refused */",
            f"#define VARIABLES_CHECKSUM UINT64_C(0x{checksum})", "", "enum {"]
    head += [f"    {_c_identifier(v.name)} = {vr}," for vr, v in enumerate(interface.VARIABLES)]
    head += ["};", "",
             "/* the value reference of propeller.table[k + 1].speed (k from 0); .thrust_coefficient and",
             " * .power_coefficient follow it */",
             f"#define TABLE_VR(k, what) ({_c_identifier(first.name)} + 3 * (k))", "",
             f"#define OPERATING_POINT_FIELDS {len(point_fields)}",
             "/* chain.OperatingPoint's fields, in order: the names of flight.point_problem */",
             "extern const char *const OPERATING_POINT_NAMES[OPERATING_POINT_FIELDS];",
             "extern const Variable VARIABLES[N_VARIABLES];", "",
             "/* flight.propulsion: the vehicle of the parameter values, in SI units */",
             "void propulsion_from_values(const double *values, Propulsion *spec);", "", "#endif", ""]
    body = ["/* Generated by fmu_src/fmu_build/native.py from fmu_src/multicopter/interface.py: do not edit. */",
            "#include <stdint.h>", "", '#include "variables.h"', "",
            "const Variable VARIABLES[N_VARIABLES] = {"]
    for v in interface.VARIABLES:
        if v.causality == "output":
            source, struct = ("SOURCE_POINT", "OperatingPoint") if v.field in point_fields else \
                ("SOURCE_FLIGHT", "FlightOutputs")
            offset = f"offsetof({struct}, {v.field})"
        else:
            member = v.field if v.index is None else f"{v.field}[{v.index}]"
            source, offset = "SOURCE_NONE", (f"offsetof(Propulsion, {member})" if v.field else "0")
        start = 0.0 if v.start is None else float(v.start)
        body.append(
            f'    {{"{v.name}", TYPE_{v.type.upper()}, CAUSALITY_{v.causality.upper()}, {int(v.tunable)}, '
            f"{int(v.clamped)}, {_c_double(start)}, {int(v.low is not None)}, {int(v.high is not None)}, "
            f"{int(v.low_open)}, {int(v.high_open)}, {_c_double(v.low)}, {_c_double(v.high)}, "
            f"{_c_double(v.least_nonzero)}, "
            f'"{v.unit_suffix}", {_c_double(v.to_si)}, {source}, {offset}}},')
    body += ["};", "", "void propulsion_from_values(const double *values, Propulsion *spec) {"]
    for vr, v in enumerate(interface.VARIABLES):
        if v.causality == "parameter" and v.field:
            scale = f" * {_c_double(v.to_si)}" if v.type == "Real" else ""
            member = v.field if v.index is None else f"{v.field}[{v.index}]"
            body.append(f"    spec->{member} = values[{_c_identifier(v.name)}]{scale};")
    body += ["}", "", "const char *const OPERATING_POINT_NAMES[OPERATING_POINT_FIELDS] = {"]
    body += [f'    "{f}",' for f in point_fields]
    body += ["};", ""]
    return "\n".join(head), "\n".join(body)


def sizes_header():
    """sizes.h: the model's constants that model.c shares with the Python package."""
    from multicopter import chain, propeller

    low, high = propeller.REYNOLDS_RATIO_LIMITS
    return "\n".join([
        "/* Generated by fmu_src/fmu_build/native.py from fmu_src/multicopter: do not edit. */",
        "#ifndef MULTICOPTER_SIZES_H", "#define MULTICOPTER_SIZES_H", "",
        f"#define TABLE_POINTS {interface.TABLE_POINTS} /* interface.TABLE_POINTS */",
        f"#define SPEED_TOLERANCE {_c_double(chain.SPEED_TOLERANCE)} /* chain.SPEED_TOLERANCE */",
        f"#define SPEED_ITERATIONS {chain.SPEED_ITERATIONS} /* chain.SPEED_ITERATIONS */",
        f"#define INFLOW_ITERATIONS {propeller.INFLOW_ITERATIONS} /* propeller.INFLOW_ITERATIONS */",
        f"#define REYNOLDS_RATIO_LOW {_c_double(low)} /* propeller.REYNOLDS_RATIO_LIMITS */",
        f"#define REYNOLDS_RATIO_HIGH {_c_double(high)}",
        f"#define LEAST_COEFFICIENT {_c_double(interface.LEAST_COEFFICIENT)} /* interface.LEAST_COEFFICIENT */",
        "/* LOG_CATEGORIES, in instance.h's order of LOG_WARNING ... LOG_ALL */",
        "#define LOG_CATEGORY_NAMES " + ", ".join(f'"{name}"' for name, _ in LOG_CATEGORIES),
        '#define LOG_CATEGORY_LIST "' + ", ".join(name for name, _ in LOG_CATEGORIES) + '"',
        "", "#endif", ""])


def stage(directory):
    """The source FMU's files (hand-written and generated) in ``directory``; the completed modelDescription."""
    md = slave.complete_model_description(raw_model_description())
    guid = ET.fromstring(md).get("guid")
    for name in SOURCES:
        shutil.copy(NATIVE / name, directory / name)
    header, body = variables_files(guid)
    (directory / "variables.h").write_text(header)
    (directory / "variables.c").write_text(body)
    (directory / "sizes.h").write_text(sizes_header())
    (directory / "messages.h").write_text(messages.c_header())
    return md


def compile_library(compiler, directory, output, extra=(), fmi_version=2):
    """Compile the sources in ``directory`` into a shared library; raises CalledProcessError with the output."""
    args = [compiler, *FLAGS, "-shared", "-I", str(fmi_headers()), "-I", ".", "-o", output,
            *COMPILED[fmi_version], *extra]
    subprocess.run(args, cwd=directory, check=True, capture_output=True, text=True)
    return directory / output


def build(dest=None, cc=None, fmi_version=2):
    """Build the native FMU (FMI 2 or FMI 3) at ``dest``; returns (path, list of what was left out and how to
    add it)."""
    dest = Path(dest or (DEFAULT_DEST if fmi_version == 2 else DEFAULT_DEST3)).resolve()
    cc = cc or os.environ.get("CC", "cc")
    left_out = []
    linux, windows = PLATFORMS[fmi_version]
    with tempfile.TemporaryDirectory(prefix="mcnative_") as tmp:
        work = Path(tmp)
        md = stage(work)
        if fmi_version == 3:
            md = fmi3_model_description(ET.fromstring(md).get("guid"))
        entries = {"modelDescription.xml": md}
        other_glue = COMPILED[5 - fmi_version][-1]  # fmi3.c in the FMI 2 FMU's sources, fmi2.c in the FMI 3 one's
        entries.update({f"sources/{p.name}": p.read_bytes() for p in sorted(work.glob("*.[ch]"))
                        if p.name != other_glue})
        if fmi_version == 3:
            entries["sources/buildDescription.xml"] = build_description()
        library = compile_library(cc, work, f"{IDENTIFIER}.so", ["-fPIC", "-fvisibility=hidden", "-lm"], fmi_version)
        entries[f"binaries/{linux}/{IDENTIFIER}.so"] = library.read_bytes()
        if shutil.which(MINGW):
            dll = compile_library(MINGW, work, f"{IDENTIFIER}.dll",
                                  ["-static", "-static-libgcc", "-Wl,--no-insert-timestamp", "-lm"], fmi_version)
            entries[f"binaries/{windows}/{IDENTIFIER}.dll"] = dll.read_bytes()
        else:
            left_out.append(f"binaries/{windows} (no {MINGW}: apt-get install gcc-mingw-w64-x86-64, then build again)")
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_bytes(slave.archive(entries))
    return dest, left_out


def main(argv):
    import argparse

    cli = argparse.ArgumentParser(description="Build the native FMU: FMI 2.0 (Co-Simulation and Model Exchange) or, "
                                              "with --fmi3, FMI 3.0; linux64, win64 where the cross-compiler is, and "
                                              "the sources.")
    cli.add_argument("dest", nargs="?", help=f"the FMU to write (default: {DEFAULT_DEST}, or {DEFAULT_DEST3})")
    cli.add_argument("--fmi3", action="store_true", help="build the FMI 3.0 FMU")
    args = cli.parse_args(argv)
    try:
        path, left_out = build(args.dest, fmi_version=3 if args.fmi3 else 2)
    except subprocess.CalledProcessError as exc:
        print(f"fmu_build.native: {' '.join(exc.cmd)} failed:\n{exc.stdout}{exc.stderr}", file=sys.stderr)
        return 1
    print(path, hashlib.sha256(path.read_bytes()).hexdigest()[:12])
    for item in left_out:
        print(f"left out: {item}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
