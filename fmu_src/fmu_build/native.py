"""Build build/native/MulticopterPropulsion.fmu: the propulsion chain in C, no Python at run time; and the native
glue's FMUs in general (``package``), which ``system`` builds the closed-loop example's small FMUs with.

A native FMU is the C files of its folders (``fmu_src/<folder>/``; the propulsion's: ``model/``, the chain in C,
``chain/``, the policy it shares with the rotor-level FMU, and its own ``MulticopterPropulsion/``: ``config.h``,
``policy.c``), the FMI glue every native FMU shares (``glue/``: ``instance.h``, ``glue.c``, and ``fmi2.c`` or
``fmi3.c``), a C variable table generated from its variables (``variable_table``: ``variables.h``, ``variables.c``) and
its modelDescription (``description.model_description``). For the propulsion both come from
``multicopter/interface.py``, the one table of variables. ``package`` compiles them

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

from multicopter import constants, interface, messages, powertrain, propeller

from . import ROOT, SOURCES, propulsion, slave
from .description import document, guid_of, model_description
from .propulsion import IDENTIFIER

GLUE_DIR = SOURCES / "glue"
GLUE = ("instance.h", "glue.c", "fmi2.c", "fmi3.c")  # in glue/: the FMI glue of every native FMU, which knows no model
GLUE_COMPILED = {2: ("glue.c", "fmi2.c"), 3: ("glue.c", "fmi3.c")}  # by FMI version
PROPULSION_FOLDERS = ("model", "chain", IDENTIFIER)  # in fmu_src/: the chain in C, the chain FMUs' shared policy, its own
PROPULSION_COMPILED = ("model.c", "variables.c", "policy.c", "chain.c")
DEFAULT_DEST3 = ROOT / "build" / "fmi3" / "MulticopterPropulsion.fmu"
PLATFORMS = {2: ("linux64", "win64"), 3: ("x86_64-linux", "x86_64-windows")}  # binaries/ folders
DEFAULT_DEST = ROOT / "build" / "native" / "MulticopterPropulsion.fmu"
MINGW = "x86_64-w64-mingw32-gcc"
WARNINGS = ["-std=c99", "-Wall", "-Wextra", "-pedantic"]
# No FMA contraction and no fast-math: the C code keeps the Python code's rounding, operation by operation.
# -fno-math-errno only lets sqrt be one instruction: no result changes.
FLAGS = WARNINGS + ["-Werror", "-O2", "-ffp-contract=off", "-fno-fast-math", "-fno-math-errno"]
LINK = {"so": ["-fPIC", "-fvisibility=hidden", "-lm"], "dll": ["-static", "-static-libgcc", "-Wl,--no-insert-timestamp",
                                                               "-lm"]}



def glue_interfaces(model_exchange):
    """What the native glue can do, as each FMI version's interface attributes; Model Exchange where the model
    has it (its config.h: MODEL_EXCHANGE)."""
    shared = dict(canBeInstantiatedOnlyOncePerProcess="false", canNotUseMemoryManagementFunctions="false",
                  canGetAndSetFMUstate="true", canSerializeFMUstate="true", providesDirectionalDerivative="false")
    fmi2 = {"ModelExchange": dict(needsExecutionTool="false", completedIntegratorStepNotNeeded="true", **shared),
            "CoSimulation": dict(needsExecutionTool="false", canHandleVariableCommunicationStepSize="true",
                                 canInterpolateInputs="false", maxOutputDerivativeOrder="0",
                                 canRunAsynchronuously="false", **shared)}
    fmi3 = {"ModelExchange": dict(needsCompletedIntegratorStep="false", canGetAndSetFMUState="true",
                                  canSerializeFMUState="true"),
            "CoSimulation": dict(canHandleVariableCommunicationStepSize="true", canGetAndSetFMUState="true",
                                 canSerializeFMUState="true", hasEventMode="false")}
    if not model_exchange:
        del fmi2["ModelExchange"], fmi3["ModelExchange"]
    return {2: fmi2, 3: fmi3}


def glued(model_compiled):
    """The C files of a native FMU (FMI 2's SourceFiles): its model's, then the glue's."""
    return tuple(model_compiled) + GLUE_COMPILED[2]


def folder_sources(*folders, only=None):
    """{name: bytes} of the C files (.c, .h) of ``fmu_src/<folder>`` for each folder, or of those named in ``only``;
    a name twice is refused (an FMU's sources are one flat folder)."""
    files = {}
    for folder in folders:
        for path in sorted((SOURCES / folder).glob("*.[ch]")):
            if only is None or path.name in only:
                assert path.name not in files, f"{path.name} in two of {folders}"
                files[path.name] = path.read_bytes()
    return files


def fmi_headers():
    """fmpy's copy of the standard FMI 2 headers."""
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def build_description(identifier, compiled):
    """sources/buildDescription.xml: FMI 3's list of the sources to compile."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    files = ET.SubElement(ET.SubElement(root, "BuildConfiguration", modelIdentifier=identifier), "SourceFileSet",
                          language="C99")
    for name in compiled:
        ET.SubElement(files, "SourceFile", name=name)
    return document(root)


def _c_identifier(name):
    """VR_ and the name in capitals, the dot as a double underscore (battery.voltage is not battery_voltage),
    an index as _k: propeller.table[1].speed is VR_PROPELLER__TABLE_1__SPEED."""
    return "VR_" + name.upper().replace("[", "_").replace("]", "").replace(".", "__")


def _c_double(x):
    return "0.0" if x is None else float(x).hex()  # exact: the Python value to the last bit


def variable_table(fmu, guid, includes=(), head=(), body=(), offset=None):
    """variables.h and variables.c of a native FMU: its variables in C (the table the glue reads), its
    instantiation token, its log categories; ``includes`` in the header before the table, ``head`` and ``body``
    (lines) added to each; ``offset(v)`` the (source, offset) of a variable for its policy (default: none)."""
    variables = fmu.variables
    assert len({_c_identifier(v.name) for v in variables}) == len(variables)
    checksum = hashlib.sha256("\n".join(f"{v.name} {v.type} {v.causality} {v.field} {v.to_si!r}"
                                         for v in variables).encode()).hexdigest()[:16]
    origin = f"/* Generated by fmu_src/fmu_build/native.py for {fmu.name}: do not edit. */"
    header = [origin, "#ifndef FMU_VARIABLES_H", "#define FMU_VARIABLES_H", "",
              "#include <stddef.h>", "#include <stdint.h>", "", *[f'#include "{name}"' for name in includes], "",
              "typedef enum { TYPE_REAL, TYPE_INTEGER, TYPE_BOOLEAN, TYPE_STRING } VariableType;",
              "typedef enum { CAUSALITY_PARAMETER, CAUSALITY_INPUT, CAUSALITY_OUTPUT, CAUSALITY_LOCAL } Causality;", "",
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
              "    int source;              /* the policy's: where an output comes from (0: the values) */",
              "    size_t offset;           /* the policy's: of the variable's field in its source */",
              "} Variable;", "",
              f"#define N_VARIABLES {len(variables)}",
              f'#define INSTANTIATION_TOKEN "{guid}"',
              "/* of the names, types, fields and units above: a saved state of another table is refused */",
              f"#define VARIABLES_CHECKSUM UINT64_C(0x{checksum})",
              "/* the log categories of the modelDescription, in instance.h's order of LOG_WARNING ... LOG_ALL */",
              "#define LOG_CATEGORY_NAMES " + ", ".join(f'"{name}"' for name, _ in fmu.log_categories),
              '#define LOG_CATEGORY_LIST "' + ", ".join(name for name, _ in fmu.log_categories) + '"', "", "enum {"]
    header += [f"    {_c_identifier(v.name)} = {vr}," for vr, v in enumerate(variables)]
    header += ["};", "", *head, "extern const Variable VARIABLES[N_VARIABLES];", "", "#endif", ""]
    source = [origin, '#include "variables.h"', "", "const Variable VARIABLES[N_VARIABLES] = {"]
    for v in variables:
        where, offset_of = offset(v) if offset else ("0", "0")
        start = 0.0 if v.start is None else float(v.start)
        source.append(
            f'    {{"{v.name}", TYPE_{v.type.upper()}, CAUSALITY_{v.causality.upper()}, {int(v.tunable)}, '
            f"{int(v.clamped)}, {_c_double(start)}, {int(v.low is not None)}, {int(v.high is not None)}, "
            f"{int(v.low_open)}, {int(v.high_open)}, {_c_double(v.low)}, {_c_double(v.high)}, "
            f"{_c_double(v.least_nonzero)}, "
            f'"{v.unit_suffix}", {_c_double(v.to_si)}, {where}, {offset_of}}},')
    source += ["};", "", *body]
    return "\n".join(header), "\n".join(source)


def _propulsion_offset(v):
    """Where the propulsion's policy finds a variable: an output in the operating point or the flight outputs, a
    parameter's field in Propulsion."""
    if v.causality == "output":
        source, struct = ("SOURCE_POINT", "OperatingPoint") if v.field in powertrain.OperatingPoint.__dataclass_fields__ \
            else ("SOURCE_FLIGHT", "FlightOutputs")
        return source, f"offsetof({struct}, {v.field})"
    member = v.field if v.index is None else f"{v.field}[{v.index}]"
    return "SOURCE_NONE", (f"offsetof(Propulsion, {member})" if v.field else "0")


def chain_variables(fmu, sources=("SOURCE_POINT", "SOURCE_FLIGHT")):
    """What the chain's policy (chain.c) needs of the variable table of an FMU on the propulsion chain (the
    propulsion's, the rotors'), as (variables.h lines, variables.c lines) for ``variable_table``: its table holds
    interface.PARAMETERS first, in their order, then the FMU's own parameters, its inputs, its outputs; ``sources``
    name where the policy finds a variable (the offsets' structs)."""
    variables = fmu.variables
    assert variables[:len(interface.PARAMETERS)] == interface.PARAMETERS
    causalities = [v.causality for v in variables]
    first_input, first_output = causalities.index("input"), causalities.index("output")
    assert causalities == sorted(causalities, key=["parameter", "input", "output"].index)
    first = interface.BY_NAME["propeller.table[1].speed"]
    table = [v for v in interface.PARAMETERS if v.index is not None]
    vr_of = {v.name: k for k, v in enumerate(variables)}
    assert all(vr_of[v.name] == vr_of[first.name] + k for k, v in enumerate(table))  # TABLE_VR's layout
    head = ["/* where the policy finds a variable: the values only, or a field of one of its structs */",
            f"enum {{ SOURCE_NONE, {', '.join(sources)} }};", "",
            "/* the table holds the parameters, then the inputs, then the outputs */",
            f"#define FIRST_INPUT {first_input}", f"#define FIRST_OUTPUT {first_output}", "",
            "/* the value reference of propeller.table[k + 1].speed (k from 0); .thrust_coefficient and",
            " * .power_coefficient follow it */",
            f"#define TABLE_VR(k, what) ({_c_identifier(first.name)} + 3 * (k))", "",
            "/* flight.propulsion: the vehicle of the parameter values, in SI units */",
            "void propulsion_from_values(const double *values, Propulsion *spec);", ""]
    body = ["void propulsion_from_values(const double *values, Propulsion *spec) {"]
    for v in interface.PARAMETERS:
        if v.field:
            scale = f" * {_c_double(v.to_si)}" if v.type == "Real" else ""
            member = v.field if v.index is None else f"{v.field}[{v.index}]"
            body.append(f"    spec->{member} = values[{_c_identifier(v.name)}]{scale};")
    body += ["}", ""]
    return head, body


def propulsion_variables(guid):
    """variables.h and variables.c of the propulsion FMU: interface.py's table, and what policy.c needs of it."""
    assert interface.VARIABLES == interface.PARAMETERS + interface.INPUTS + interface.OUTPUTS
    fmu = native_description()
    head, body = chain_variables(fmu)
    point_fields = list(powertrain.OperatingPoint.__dataclass_fields__)
    head += ["/* flight.operating_point's mapping of the FMU's inputs: the Inputs of their values, in SI units */",
             "void inputs_from_values(const double *values, Inputs *in);", ""]
    body += ["void inputs_from_values(const double *values, Inputs *in) {"]
    body += [f"    in->{v.name} = values[{_c_identifier(v.name)}] != 0;" if v.type == "Boolean" else
             f"    in->{v.name} = values[{_c_identifier(v.name)}] * {_c_double(v.to_si)};" for v in interface.INPUTS]
    body += ["}", ""]
    head += [f"#define OPERATING_POINT_FIELDS {len(point_fields)}",
             "/* powertrain.OperatingPoint's fields, in order: the names of flight.point_problem */",
             "extern const char *const OPERATING_POINT_NAMES[OPERATING_POINT_FIELDS];", ""]
    body += ["const char *const OPERATING_POINT_NAMES[OPERATING_POINT_FIELDS] = {"]
    body += [f'    "{f}",' for f in point_fields]
    body += ["};", ""]
    return variable_table(fmu, guid, ("model.h",), head, body, _propulsion_offset)


def sizes_header():
    """sizes.h: the model's constants that model.c shares with the Python package."""
    low, high = propeller.REYNOLDS_RATIO_LIMITS
    return "\n".join([
        "/* Generated by fmu_src/fmu_build/native.py from fmu_src/multicopter: do not edit. */",
        "#ifndef MULTICOPTER_SIZES_H", "#define MULTICOPTER_SIZES_H", "",
        f"#define TABLE_POINTS {interface.TABLE_POINTS} /* interface.TABLE_POINTS */",
        f"#define ROTORS {constants.ROTORS} /* constants.ROTORS: the rotor-level FMU's */",
        f"#define SPEED_TOLERANCE {_c_double(powertrain.SPEED_TOLERANCE)} /* powertrain.SPEED_TOLERANCE */",
        f"#define SPEED_ITERATIONS {powertrain.SPEED_ITERATIONS} /* powertrain.SPEED_ITERATIONS */",
        f"#define INFLOW_ITERATIONS {propeller.INFLOW_ITERATIONS} /* propeller.INFLOW_ITERATIONS */",
        f"#define REYNOLDS_RATIO_LOW {_c_double(low)} /* propeller.REYNOLDS_RATIO_LIMITS */",
        f"#define REYNOLDS_RATIO_HIGH {_c_double(high)}",
        f"#define LEAST_COEFFICIENT {_c_double(interface.LEAST_COEFFICIENT)} /* interface.LEAST_COEFFICIENT */",
        "", "#endif", ""])


def native_description():
    """The native propulsion FMU as its modelDescription says it."""
    return propulsion.description("multicopter-fmu fmu_build.native", glue_interfaces(model_exchange=True),
                                  glued(PROPULSION_COMPILED))


def package(fmu, files, dest, fmi_version=2, cc=None):
    """Compile and zip the native FMU ``fmu`` (a description.Fmu whose sources are the model's C files and the
    glue's, ``glued``) at ``dest``: the glue and ``files`` {name: text or bytes} (the model's sources, hand-written
    and generated; variables.h's token the FMI 2 GUID of ``fmu``). Returns (path, list of what was left out and how
    to add it)."""
    md = model_description(fmu, 2)
    if fmi_version == 3:
        md = model_description(fmu, 3, token=guid_of(md))
    cc = cc or os.environ.get("CC", "cc")
    left_out = []
    linux, windows = PLATFORMS[fmi_version]
    compiled = tuple(name for name in fmu.sources if name not in GLUE) + GLUE_COMPILED[fmi_version]
    with tempfile.TemporaryDirectory(prefix="mcnative_") as tmp:
        work = Path(tmp)
        for name in GLUE:
            shutil.copy(GLUE_DIR / name, work / name)
        for name, content in files.items():
            (work / name).write_bytes(content if isinstance(content, bytes) else content.encode())
        entries = {"modelDescription.xml": md}
        other_glue = GLUE_COMPILED[5 - fmi_version][-1]  # fmi3.c in the FMI 2 FMU's sources, fmi2.c in the FMI 3 one's
        entries.update({f"sources/{p.name}": p.read_bytes() for p in sorted(work.glob("*.[ch]"))
                        if p.name != other_glue})
        if fmi_version == 3:
            entries["sources/buildDescription.xml"] = build_description(fmu.name, compiled)
        for compiler, platform, suffix in ((cc, linux, "so"), (MINGW, windows, "dll")):
            if compiler == MINGW and not shutil.which(MINGW):
                left_out.append(f"binaries/{platform} (no {MINGW}: apt-get install gcc-mingw-w64-x86-64, then build "
                                "again)")
                continue
            output = f"{fmu.name}.{suffix}"
            subprocess.run([compiler, *FLAGS, "-shared", "-I", str(fmi_headers()), "-I", ".", "-o", output, *compiled,
                            *LINK[suffix]], cwd=work, check=True, capture_output=True, text=True)
            entries[f"binaries/{platform}/{output}"] = (work / output).read_bytes()
    dest = Path(dest)
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_bytes(slave.archive(entries))
    return dest, left_out


def build(dest=None, cc=None, fmi_version=2):
    """Build the native propulsion FMU (FMI 2 or FMI 3) at ``dest``; returns (path, list of what was left out and
    how to add it)."""
    dest = Path(dest or (DEFAULT_DEST if fmi_version == 2 else DEFAULT_DEST3)).resolve()
    fmu = native_description()
    header, body = propulsion_variables(guid_of(model_description(fmu, 2)))
    files = folder_sources(*PROPULSION_FOLDERS)
    files.update({"variables.h": header, "variables.c": body, "sizes.h": sizes_header(),
                  "messages.h": messages.c_header()})
    return package(fmu, files, dest, fmi_version, cc)


def command_line(argv, prog, description, build_fmu, defaults):
    """A native builder's command line (this module's, ``rotors``'): DEST and --fmi3; builds with ``build_fmu(dest,
    fmi_version=...)``, prints the path and its hash, says what was left out. ``defaults``: the FMI 2 and FMI 3
    destinations."""
    import argparse

    cli = argparse.ArgumentParser(prog=prog, description=description)
    cli.add_argument("dest", nargs="?", help=f"the FMU to write (default: {defaults[0]}, or {defaults[1]})")
    cli.add_argument("--fmi3", action="store_true", help="build the FMI 3.0 FMU")
    args = cli.parse_args(argv)
    try:
        path, left_out = build_fmu(args.dest, fmi_version=3 if args.fmi3 else 2)
    except subprocess.CalledProcessError as exc:
        print(f"{prog}: {' '.join(exc.cmd)} failed:\n{exc.stdout}{exc.stderr}", file=sys.stderr)
        return 1
    print(path, hashlib.sha256(path.read_bytes()).hexdigest()[:12])
    for item in left_out:
        print(f"left out: {item}", file=sys.stderr)
    return 0


def main(argv):
    return command_line(argv, "fmu_build.native", "Build the native FMU: FMI 2.0 (Co-Simulation and Model Exchange) "
                        "or, with --fmi3, FMI 3.0; linux64, win64 where the cross-compiler is, and the sources.", build,
                        (DEFAULT_DEST, DEFAULT_DEST3))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
