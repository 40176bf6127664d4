"""The FMU in a non-Python FMI host: tests/host/fmi2_run.c, run through tools/with-fmu-python."""
import csv
import io
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from fmpy import extract, read_model_description

from validation.fmu import PropulsionFmu

ROOT = Path(__file__).resolve().parent.parent
HOST = ROOT / "tests" / "host" / "fmi2_run.c"
LAUNCHER = ROOT / "tools" / "with-fmu-python"
OUTPUTS = ("motor_speed", "battery_current", "remaining_capacity", "distance", "remaining_endurance")
SETTINGS = {"weight": 16.0, "pitch": 0.3, "esc.loaded_supply": False, "trim": True}
STEPS, STEP_SIZE = 20, 0.5


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler on this machine")
    import fmpy

    exe = tmp_path_factory.mktemp("host") / "fmi2_run"
    subprocess.run([cc, "-O1", "-I", str(Path(fmpy.__file__).parent / "c-code"), "-o", str(exe), str(HOST),
                    "-ldl"], check=True)
    return exe


def run_host(host, fmu, launcher):
    """Run the C host on the FMU with SETTINGS; its CompletedProcess. Without the launcher, in an empty
    environment."""
    md = read_model_description(str(fmu))
    var = {v.name: v for v in md.modelVariables}
    unzipped = extract(str(fmu))
    args = [str(host), unzipped, md.coSimulation.modelIdentifier, md.guid, str(STEPS), repr(STEP_SIZE),
            ",".join(str(var[n].valueReference) for n in OUTPUTS)]
    for name, value in SETTINGS.items():
        kind = "b" if var[name].type == "Boolean" else "r"
        args.append(f"{kind}:{var[name].valueReference}={int(value) if kind == 'b' else value!r}")
    env = {}
    if launcher:
        env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
        env["FMU_PYTHON"] = sys.executable
        args.insert(0, str(LAUNCHER))
    try:
        return subprocess.run(args, capture_output=True, text=True, env=env, timeout=120)
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)


def test_foreign_host_matches_fmpy(host, fmu):
    # the native FMU needs no set-up at all: no launcher, no preload, an empty environment
    result = run_host(host, fmu, launcher=read_model_description(str(fmu)).coSimulation.needsExecutionTool)
    assert result.returncode == 0, result.stderr
    host_rows = [[float(x) for x in row] for row in csv.reader(io.StringIO(result.stdout))]
    with PropulsionFmu(SETTINGS, fmu) as p:
        ours = [[0.0, *p.get(OUTPUTS).values()]]
        for _ in range(STEPS):
            p.step(STEP_SIZE)
            ours.append([p.time, *p.get(OUTPUTS).values()])
    assert len(host_rows) == STEPS + 1
    assert host_rows == ours  # the same code on the same inputs: bit for bit


def test_foreign_host_without_libpython_fails_cleanly(host, python_fmu):
    # Without the launcher the pythonfmu library cannot be loaded; the host says why, nothing crashes.
    result = run_host(host, python_fmu, launcher=False)
    assert result.returncode == 2 and "undefined symbol: _Py" in result.stderr
