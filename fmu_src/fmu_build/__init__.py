"""The builders of the project's FMUs, from ``fmu_src``'s sources: ``slave`` (the pythonfmu FMU), ``native`` (the C
FMUs on one glue, FMI 2 and FMI 3) and ``system`` (the closed-loop example's small FMUs, native too); every
modelDescription is written by ``description`` (the propulsion's, for both its builds, described in ``propulsion``).
Each runs as ``python -m fmu_build.MODULE --help``; the Makefile calls them."""
from pathlib import Path

SOURCES = Path(__file__).resolve().parent.parent  # fmu_src: the model package, the slave, the C sources
ROOT = SOURCES.parent

