"""Build build/MulticopterPropulsion.fmu with pythonfmu, with the project's modelDescription in place of its own.

pythonfmu 0.7 writes no units, ranges or ModelStructure/InitialUnknowns, and a
new GUID and timestamp on every build. This script

* bundles the model package under a versioned name (``multicopter_0_2_0_<hash>``)
  and the slave module likewise, so that FMUs of different builds loaded into
  one Python interpreter never run each other's code;
* replaces pythonfmu's modelDescription with the project's (``propulsion.description``
  through ``description.model_description``, the writer of every FMU the project
  builds: units, ranges, InitialUnknowns, a content GUID), after checking that
  pythonfmu declared the variables the slave registers as interface.py has them;
* writes the archive with fixed timestamps, so the same source gives a
  byte-identical FMU.

Usage: python -m fmu_build.slave [DEST.fmu]
"""
import hashlib
import io
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from multicopter import __version__

from . import ROOT, SOURCES, propulsion
from .description import model_description

PACKAGE = SOURCES / "multicopter"
SLAVE = SOURCES / "MulticopterPropulsion" / "pythonfmu_slave.py"
DEFAULT_DEST = ROOT / "build" / "MulticopterPropulsion.fmu"
ZIP_DATE = (1980, 1, 1, 0, 0, 0)



def source_files():
    """The files whose content defines the FMU, in a fixed order."""
    return [SLAVE] + sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def source_tag():
    """Version and a short content hash of the sources: the bundled module names."""
    digest = hashlib.sha256()
    for path in source_files():
        digest.update(path.relative_to(SOURCES).as_posix().encode() + b"\0" + path.read_bytes())
    return f"{__version__.replace('.', '_')}_{digest.hexdigest()[:10]}"


def stage(directory):
    """Copy the slave and the model package into ``directory`` under versioned names."""
    tag = source_tag()
    package = directory / f"multicopter_{tag}"
    shutil.copytree(PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__"))
    slave = directory / f"MulticopterPropulsion_{tag}.py"
    text = SLAVE.read_text()
    marker = 'MODEL_PACKAGE = "multicopter"'
    assert marker in text, "the slave must name its model package for the build to version it"
    slave.write_text(text.replace(marker, f'MODEL_PACKAGE = "{package.name}"'))
    return slave, package


# pythonfmu's Co-Simulation: what its C wrapper can do (and its modelDescription says), the Python slave in it
CO_SIMULATION = dict(needsExecutionTool="true", canHandleVariableCommunicationStepSize="true",
                     canInterpolateInputs="false", canBeInstantiatedOnlyOncePerProcess="false",
                     canGetAndSetFMUstate="true", canSerializeFMUstate="true", canNotUseMemoryManagementFunctions="true")


def slave_description():
    """The pythonfmu FMU as its modelDescription says it."""
    from pythonfmu import __version__ as pythonfmu_version

    return propulsion.description(f"multicopter-fmu fmu_build.slave (PythonFMU {pythonfmu_version})",
                                  {2: {"CoSimulation": CO_SIMULATION}})


def registered_variables(xml_bytes):
    """(name, value reference, causality, variability) of each variable a modelDescription declares."""
    return [(sv.get("name"), int(sv.get("valueReference")), sv.get("causality"), sv.get("variability"))
            for sv in ET.fromstring(xml_bytes).find("ModelVariables")]


def model_description_for(raw):
    """The slave's modelDescription in place of pythonfmu's ``raw``, which must declare the same variables."""
    md = model_description(slave_description())
    if registered_variables(raw) != registered_variables(md):
        raise RuntimeError("the slave registers other variables than interface.py declares: "
                           "fmu_src/MulticopterPropulsion/pythonfmu_slave.py must register interface.VARIABLES, in order")
    return md


def rewrite_archive(raw_fmu, dest):
    """Copy the FMU with the project's modelDescription, sorted entries and fixed timestamps."""
    with zipfile.ZipFile(raw_fmu) as src:
        entries = {info.filename: src.read(info) for info in src.infolist() if not info.is_dir()}
    entries["modelDescription.xml"] = model_description_for(entries["modelDescription.xml"])
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_bytes(archive(entries))


def archive(entries):
    """A zip of {name: bytes}, sorted, with fixed timestamps (the same entries give the same bytes) and the
    binaries executable: every FMU and package the project builds."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as out:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o755 if name.startswith("binaries/") else 0o644) << 16
            out.writestr(info, entries[name])
    return buffer.getvalue()


def build(dest=DEFAULT_DEST):
    """Build the FMU at ``dest``; returns its path."""
    from pythonfmu import FmuBuilder

    dest = Path(dest).resolve()
    with tempfile.TemporaryDirectory(prefix="mcfmu_") as tmp:
        tmp = Path(tmp)
        staging = tmp / "stage"
        staging.mkdir()
        slave, package = stage(staging)
        raw = FmuBuilder.build_FMU(slave, dest=tmp / "raw", project_files=[package],
                                   canGetAndSetFMUstate=True, canSerializeFMUstate=True)
        rewrite_archive(raw, dest)
        sys.modules.pop(slave.stem, None)
    return dest


if __name__ == "__main__":
    import argparse

    cli = argparse.ArgumentParser(description="Build the pythonfmu FMU (FMI 2.0 Co-Simulation).")
    cli.add_argument("dest", nargs="?", default=str(DEFAULT_DEST), help="the FMU to write (default: %(default)s)")
    print(build(cli.parse_args().dest))
