"""Build the closed-loop examples' four small FMUs (``validation.closed_loop`` writes the SSP packages around them).

``VerticalDynamics`` and ``AltitudeController`` (the altitude-hold example), ``RigidBody`` and ``FlightController``
(the 6-DOF example) are FMI 2.0 co-simulation FMUs on the native glue (``fmu_src/glue``: values, logging, range
checks, saved and serialized states), built by ``native.package`` from ``fmu_src/fmu_examples``: their shared policy
(``config.h``, ``small.h``, ``small.c``, ``frames.h``), each one's model file, and each one's variable table
(``fmu_examples.MODELS``) generated into ``variables.h``/``variables.c`` and the modelDescription; linux64 (and win64
where the cross-compiler is), the sources inside, fixed timestamps.

Usage: python -m fmu_build.system [FOLDER]
"""
from pathlib import Path

import fmu_examples
from multicopter import __version__, interface, messages

from . import ROOT, native
from .description import LOG_CATEGORIES, Fmu, guid_of, model_description

EXAMPLES = "fmu_examples"  # in fmu_src/: the examples' FMUs, one policy (small.c) and a model file each


POLICY = ("config.h", "small.h", "small.c", "frames.h")  # in fmu_src/fmu_examples: the small FMUs' part of the native glue
# (and the 6-DOF example's frames)


def description(name):
    """The small FMU ``name`` as its modelDescription says it."""
    source, text, table = fmu_examples.MODELS[name]
    return Fmu(name, text, "multicopter-fmu fmu_build.system", tuple(table), fmu_examples.UNITS,
               native.glue_interfaces(model_exchange=False), author=interface.AUTHOR, version=__version__,
               sources=native.glued(("small.c", source, "variables.c")), log_categories=LOG_CATEGORIES,
               feedthrough=fmu_examples.FEEDTHROUGH[name])


def build_fmu_of(name, folder):
    """One small FMU in ``folder``; returns its path."""
    fmu = description(name)
    source = fmu_examples.MODELS[name][0]
    header, body = native.variable_table(fmu, guid_of(model_description(fmu)))
    files = native.folder_sources(EXAMPLES, only=(*POLICY, source))
    files.update({"variables.h": header, "variables.c": body, "messages.h": messages.c_header()})
    path, _ = native.package(fmu, files, Path(folder) / f"{name}.fmu")
    return path


if __name__ == "__main__":
    import argparse

    cli = argparse.ArgumentParser(description="Build the closed-loop examples' small FMUs (VerticalDynamics, "
                                              "AltitudeController, RigidBody, FlightController; `python -m "
                                              "validation.closed_loop` writes the SSP packages with them).")
    cli.add_argument("folder", nargs="?", default=str(ROOT / "build" / "system"),
                     help="where to write them (default: %(default)s)")
    folder = Path(cli.parse_args().folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name in fmu_examples.MODELS:
        print(build_fmu_of(name, folder))
