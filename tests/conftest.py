"""Shared fixtures: both FMUs are built once per test session into a temporary folder.

``fmu`` runs a test on each FMU: the pythonfmu one and the native (C) one.
``python_fmu`` and ``native_fmu`` are for what only one of them does.
"""
import os
from pathlib import Path

import pytest
from hypothesis import settings

# make test draws the same cases on every run (a fixed seed, no example database); make fuzz draws fresh ones.
# How many cases each property test draws is the profile's (test_native.py's agreement test draws 2.5 times as many).
settings.register_profile("fixed", derandomize=True, database=None, max_examples=60)
settings.register_profile("fuzz", derandomize=False, database=None, max_examples=400)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "fixed"))

from fmu_build import native, rotors, slave

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()

KINDS = ("pythonfmu", "native")


# The files whose tests take longest, longest first: make test's workers (pytest-xdist, a file at a time) are handed
# these before the rest, so that the short files fill in at the end and no worker finishes long after the other.
LONGEST_FIRST = ("test_flight_logs.py", "test_propellers.py", "test_quadrotor.py", "test_autopilot_logs.py",
                 "test_native.py", "test_sweep.py", "test_properties.py", "test_reach.py")


def pytest_collection_modifyitems(items):
    """The longest files' tests first (LONGEST_FIRST), every file's tests in their own order."""
    def rank(item):
        name = item.path.name
        return LONGEST_FIRST.index(name) if name in LONGEST_FIRST else len(LONGEST_FIRST)

    items.sort(key=rank)  # stable: the rest stay in the order pytest collected them


@pytest.fixture(autouse=True)
def _logger_proxy_reclaimed():
    """After each test, fmpy's one logger proxy hands messages to validation.fmu's logger again: a test that gave
    fmpy.simulate_fmu a logger leaves the proxy pointing at it after it is freed (validation/fmu.py)."""
    yield
    from validation.fmu import claim_logger_proxy

    claim_logger_proxy()


@pytest.fixture(scope="session")
def python_fmu(tmp_path_factory):
    """Path of the pythonfmu FMU built from this checkout's sources."""
    return slave.build(tmp_path_factory.mktemp("fmu") / "MulticopterPropulsion.fmu")


@pytest.fixture(scope="session")
def native_fmu(tmp_path_factory):
    """Path of the native FMU built from this checkout's sources."""
    path, _ = native.build(tmp_path_factory.mktemp("native") / "MulticopterPropulsion.fmu")
    return path


@pytest.fixture(scope="session")
def fmi3_fmu(tmp_path_factory):
    """Path of the FMI 3.0 native FMU built from this checkout's sources."""
    path, _ = native.build(tmp_path_factory.mktemp("fmi3") / "MulticopterPropulsion.fmu", fmi_version=3)
    return path


@pytest.fixture(scope="session")
def rotors_fmu(tmp_path_factory):
    """Path of the rotor-level FMU (FMI 2.0) built from this checkout's sources."""
    path, _ = rotors.build(tmp_path_factory.mktemp("rotors") / "MulticopterRotors.fmu")
    return path


@pytest.fixture(scope="session")
def rotors3_fmu(tmp_path_factory):
    """Path of the rotor-level FMU as FMI 3.0."""
    path, _ = rotors.build(tmp_path_factory.mktemp("rotors3") / "MulticopterRotors.fmu", fmi_version=3)
    return path


@pytest.fixture(scope="session", params=KINDS)
def fmu(request):
    """Each FMU in turn."""
    return request.getfixturevalue(f"{request.param.replace('pythonfmu', 'python')}_fmu")


@pytest.fixture(scope="session")
def kind(fmu, python_fmu):
    """Which FMU ``fmu`` is: 'pythonfmu' or 'native'."""
    return "pythonfmu" if fmu == python_fmu else "native"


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


def write_vehicle(path, base="table2", **changes):
    """A complete vehicle file at ``path``: a shipped one's with some parameters changed ("motor.max_current": 15)
    or dropped (None), and top-level keys ("weight": "1.5 kg")."""
    import tomllib

    from validation.readers.vehicles import vehicle_path

    data = tomllib.loads(vehicle_path(base).read_text())
    data.pop("fitted", None)
    for name, value in changes.items():
        section, _, key = name.rpartition(".")
        table = data.setdefault(section, {}) if section else data
        if value is None:
            table.pop(key, None)
        else:
            table[key] = value

    def text(value):
        return str(value).lower() if isinstance(value, bool) else (f'"{value}"' if isinstance(value, str) else repr(value))

    lines = [f"{k} = {text(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for section, table in data.items():
        if isinstance(table, dict):
            lines += ["", f"[{section}]"] + [f"{k} = {text(v)}" for k, v in table.items()]
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


def pytest_sessionfinish(session, exitstatus):
    session.config.stash[_STATUS] = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    """End the test process as the commands end theirs (``validation.fmu.leave``): after pytest has said all it
    says, without the exit handlers, in which pythonfmu 0.7's library destructor can abort a process that made
    many of its instances (valgrind: finalizePythonInterpreter reads freed memory), after every test passed."""
    if _STATUS in config.stash:
        from validation.fmu import leave

        leave(config.stash[_STATUS])


_STATUS = pytest.StashKey[int]()
