"""Shared fixtures: the FMU is built once per test session into a temporary folder."""
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()
sys.path.insert(0, str(ROOT / "fmu_src"))

import build_fmu  # noqa: E402


@pytest.fixture(scope="session")
def fmu(tmp_path_factory):
    """Path of an FMU built from this checkout's sources."""
    return build_fmu.build(tmp_path_factory.mktemp("fmu") / "MulticopterPropulsion.fmu")


@pytest.fixture
def instance(fmu):
    """Factory of initialized FMU instances, closed after the test."""
    from validation.fmu import PropulsionFmu

    opened = []

    def make(**parameters):
        p = PropulsionFmu(parameters, fmu)
        opened.append(p)
        return p

    yield make
    for p in opened:
        p.close()
