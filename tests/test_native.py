"""The native FMU against the pythonfmu FMU (the Python model is the reference): every output to 1e-12.

Published vehicles at the settings of each problem, random parameter sets and inputs over the declared
ranges (hypothesis), and long runs (tests/test_golden.py holds the native FMU to the runs recorded from
the Python code at this tolerance too). Then what only a C FMU can be asked: its sources compile with
any C99 compiler and the FMI headers alone, without a warning, and it runs clean under valgrind.
"""
import math
import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy import extract
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from multicopter import interface, problems
from test_properties import accepted_parameters, values
from validation.fmu import FmuError, PropulsionFmu
from validation.readers.vehicles import shipped_vehicles

NATIVE_TOLERANCE = 1e-12  # relative, on every output: issue 8's bar for "the same numbers"
ROOT = Path(__file__).resolve().parent.parent


def assert_close(python, native, where=""):
    """Every value of two output dicts equal to NATIVE_TOLERANCE (flags, inf and zeros exactly)."""
    assert python.keys() == native.keys()
    for name, x in python.items():
        y = native[name]
        if isinstance(x, bool) or x == y or (math.isnan(x) and math.isnan(y)):
            assert x == y, f"{where}{name}: {x!r} != {y!r}"
            continue
        assert abs(x - y) <= NATIVE_TOLERANCE * max(abs(x), abs(y)), f"{where}{name}: {x!r} vs {y!r}"


@pytest.fixture(scope="module")
def both(python_fmu, native_fmu):
    """Both FMUs, each extracted once."""
    return [(fmu, extract(str(fmu))) for fmu in (python_fmu, native_fmu)]


@pytest.mark.parametrize("vehicle", sorted(shipped_vehicles()))
def test_published_vehicles_at_every_problems_settings(both, vehicle):
    v = shipped_vehicles()[vehicle]
    cases = [(problems.HOVER, {"trim": True, "pitch": p}) for p in (0.0, 0.2, 0.5, 0.9, 1.2)]
    cases += [(problems.THRUST, {"trim": False, "throttle": t}) for t in (0.05, 0.3, 0.8, 1.0)]
    for settings_, inputs in cases:
        runs = []
        for fmu, unzipped in both:
            with PropulsionFmu(v.start_values(settings_), fmu, unzipdir=unzipped) as p:
                p.set(**inputs)
                run = [p.get()]
                for _ in range(5):
                    p.step(30.0)
                    run.append(p.get())
                runs.append(run)
        for k, (a, b) in enumerate(zip(*runs)):
            assert_close(a, b, f"{vehicle} {inputs} step {k}: ")


def _run(fmu, unzipped, parameters, plan):
    """(accepted, outputs at each point of the plan, messages) of one FMU."""
    try:
        p = PropulsionFmu(parameters, fmu, unzipdir=unzipped)
    except FmuError as exc:
        return False, [], exc.messages
    rows = []
    with p:
        rows.append(p.get())
        for inputs, h in plan:
            p.set(**inputs)
            rows.append(p.get())
            try:
                p.step(h)
            except FmuError:
                rows.append(p.get())
                break
            rows.append(p.get())
    return True, rows, [m.partition("] ")[2] for m in p.messages]


INPUT_CHANGES = st.fixed_dictionaries({"pitch": values(interface.BY_NAME["pitch"]),
                                       "throttle": values(interface.BY_NAME["throttle"]),
                                       "weight": st.floats(0.5, 200.0), "trim": st.booleans()})


@settings(max_examples=round(2.5 * settings.default.max_examples), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(parameters=accepted_parameters(), inputs=st.fixed_dictionaries({v.name: values(v) for v in interface.INPUTS}),
       plan=st.lists(st.tuples(INPUT_CHANGES, st.floats(1e-3, 300.0)), max_size=5))
def test_random_parameters_and_inputs_agree(both, parameters, inputs, plan):
    (python_ok, python_rows, python_log), (native_ok, native_rows, native_log) = (
        _run(fmu, unzipped, {**parameters, **inputs}, plan) for fmu, unzipped in both)
    assert python_ok == native_ok, (python_log, native_log)
    assert len(python_rows) == len(native_rows)
    for k, (a, b) in enumerate(zip(python_rows, native_rows)):
        assert_close(a, b, f"record {k}: ")


SOURCES = {"propulsion": ["chain.c", "glue.c", "model.c", "policy.c", "variables.c"],
           "rotors": ["chain.c", "glue.c", "model.c", "rotors.c", "variables.c"]}


@pytest.mark.parametrize("which", ["propulsion", "rotors"])
@pytest.mark.parametrize("version", [2, 3])
def test_sources_compile_with_any_c99_compiler_alone_and_without_a_warning(request, which, version, tmp_path):
    import fmpy

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler on this machine")
    fixture = {("propulsion", 2): "native_fmu", ("propulsion", 3): "fmi3_fmu", ("rotors", 2): "rotors_fmu",
               ("rotors", 3): "rotors3_fmu"}[which, version]
    unzipped = Path(extract(str(request.getfixturevalue(fixture)), str(tmp_path / "fmu")))
    sources = sorted((unzipped / "sources").glob("*.c"))
    assert [s.name for s in sources] == sorted(SOURCES[which] + [f"fmi{version}.c"])
    done = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-c", "-I",
                           str(Path(fmpy.__file__).parent / "c-code"), *map(str, sources)], cwd=tmp_path,
                          capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "", done.stderr


@pytest.fixture(scope="module", params=["propulsion", "rotors"])
def exercise(request, tmp_path_factory):
    """(command, unzipped folder) of tests/host/fmi2_exercise.c built against a native FMU: the propulsion's (its
    pitch, throttle and trim varied) or the rotors' (rotor 1's axial speed and throttle; no Boolean input)."""
    import fmpy
    from fmpy import read_model_description

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler on this machine")
    fmu = request.getfixturevalue("native_fmu" if request.param == "propulsion" else "rotors_fmu")
    folder = tmp_path_factory.mktemp("exercise")
    exe = folder / "fmi2_exercise"
    subprocess.run([cc, "-O1", "-I", str(Path(fmpy.__file__).parent / "c-code"), "-o", str(exe),
                    str(ROOT / "tests" / "host" / "fmi2_exercise.c"), "-ldl", "-lpthread"], check=True)
    unzipped = Path(extract(str(fmu), str(folder / "fmu")))
    md = read_model_description(str(fmu))
    vr = {v.name: str(v.valueReference) for v in md.modelVariables}
    library = unzipped / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
    inputs = ["pitch", "throttle", "trim"] if request.param == "propulsion" else \
        ["rotor[1].axial_speed", "rotor[1].throttle", None]
    return [str(exe), str(library), md.guid, *(vr[n] if n else "-" for n in inputs), vr["battery_current"]]


def test_instances_run_on_threads_at_once(exercise):
    one = subprocess.run(exercise + ["1"], capture_output=True, text=True, timeout=120)
    four = subprocess.run(exercise + ["4"], capture_output=True, text=True, timeout=120)
    assert one.returncode == 0 and four.returncode == 0, one.stderr + four.stderr
    assert four.stdout.split() == one.stdout.split() * 4


def test_no_memory_error_and_no_leak_under_valgrind(exercise):
    # instantiate, 1000 steps with changing inputs, a saved and a serialized state, reset, free
    valgrind = shutil.which("valgrind")
    if valgrind is None:
        if os.environ.get("CI"):
            pytest.fail("valgrind is missing on CI: make test installs it (apt-get install valgrind)")
        pytest.skip("no valgrind on this machine: apt-get install valgrind")
    done = subprocess.run([valgrind, "-q", "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=all",
                           *exercise, "1"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""


def test_win64_dll_imports_only_windows_own_libraries(native_fmu):
    names = zipfile.ZipFile(native_fmu).namelist()
    if "binaries/win64/MulticopterPropulsion.dll" not in names:
        if os.environ.get("CI"):
            pytest.fail("CI must build the win64 DLL: make test installs gcc-mingw-w64-x86-64")
        pytest.skip("no x86_64-w64-mingw32-gcc on this machine: the FMU has linux64 and sources only")
    objdump = shutil.which("x86_64-w64-mingw32-objdump")
    assert objdump, "the mingw cross-compiler comes with its objdump"
    dll = Path(extract(str(native_fmu))) / "binaries" / "win64" / "MulticopterPropulsion.dll"
    dump = subprocess.run([objdump, "-p", str(dll)], capture_output=True, text=True, check=True).stdout
    imports = {line.split(":", 1)[1].strip().lower() for line in dump.splitlines() if "DLL Name:" in line}
    assert imports and imports <= {"kernel32.dll", "msvcrt.dll"}, imports  # statically linked: no MinGW runtime
    exports = dump.split("[Ordinal/Name Pointer] Table")[1]
    assert all(f"fmi2{name}" in exports for name in ("Instantiate", "DoStep", "GetReal", "SerializeFMUstate"))


def test_bench_host_drives_the_native_fmu_like_fmpy(native_fmu, tmp_path):
    # make bench's C loop: the outputs after its last step are fmpy's after the same steps
    from validation.dev import bench

    if shutil.which(os.environ.get("CC", "cc")) is None:
        pytest.skip("no C compiler on this machine")
    host = bench.build_host(tmp_path)
    seconds, host_outputs = bench.host_per_step(host, native_fmu, 2500)
    assert 0 < seconds < 1e-3
    with PropulsionFmu({}, native_fmu) as p:
        reals = [n for n in p.outputs if p.variables[n].type == "Real"]
        for k in range(2500):
            p.set(pitch=0.5 * (k % 1000) / 1000, weight=14.7, throttle=0.5)
            p.step(bench.HOST_STEP)
        assert host_outputs == p.get(reals)


def test_log_categories_are_honoured(native_fmu):
    with PropulsionFmu({"esc.loaded_supply": False}, native_fmu) as p:
        p._fmu.setDebugLogging(False, ["logStatusWarning", "logAll"])  # warnings off; discards, errors on
        p.set(throttle=1.5)  # clamped: a warning, not logged now
        p.set(weight=math.nan)
        with pytest.raises(FmuError):
            p.step(1.0)  # refused: a discard, still logged
        assert not any("clamped" in m for m in p.messages)
        assert any("weight = nan N is out of range" in m for m in p.messages)
        p._fmu.setDebugLogging(True, [])  # every category on
        p.set(throttle=-1.0)
        assert p.messages[-1] == "[WARNING] throttle = -1.0 is out of range [0, 1]: clamped to 0"
        with pytest.raises(Exception, match="status 3"):
            p._fmu.setDebugLogging(True, ["logNoSuchCategory"])
        assert "unknown log category logNoSuchCategory" in p.messages[-1]


def test_the_win64_dll_runs_under_wine_as_the_linux64_library_does(native_fmu, tmp_path):
    # tests/host/fmi2_run.c cross-compiled for win64, loading binaries/win64 under Debian's wine
    import fmpy
    from fmpy import read_model_description

    mingw, wine = shutil.which("x86_64-w64-mingw32-gcc"), shutil.which("wine")
    if mingw is None or wine is None:
        if os.environ.get("CI"):
            pytest.fail("CI must run the win64 DLL: make test installs gcc-mingw-w64-x86-64 and wine64")
        pytest.skip("no x86_64-w64-mingw32-gcc or wine on this machine")
    host = tmp_path / "fmi2_run.exe"
    subprocess.run([mingw, "-I", str(Path(fmpy.__file__).parent / "c-code"), "-o", str(host),
                    str(ROOT / "tests" / "host" / "fmi2_run.c"), "-static"], check=True)
    unzipped = Path(extract(str(native_fmu), str(tmp_path / "fmu")))
    md = read_model_description(str(native_fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = ("motor_speed", "battery_current", "remaining_capacity", "distance")
    settings_ = [f"r:{vr['weight']}=16.0", f"r:{vr['pitch']}=0.3", f"b:{vr['esc.loaded_supply']}=0"]
    args = [wine, str(host), "Z:" + str(unzipped).replace("/", "\\"), md.coSimulation.modelIdentifier, md.guid,
            "20", "0.5", ",".join(str(vr[n]) for n in outputs), *settings_,
            "s:Z:" + str(tmp_path / "win64.state").replace("/", "\\")]
    done = subprocess.run(args, capture_output=True, text=True, timeout=600, env={**os.environ, "WINEDEBUG": "-all"})
    assert done.returncode == 0, done.stderr
    # the serialized state has one layout on both platforms: the same bytes after initialization, and the
    # win64 state after 20 steps carries on in the linux64 library as the win64 run did
    linux_host = tmp_path / "fmi2_run"
    subprocess.run([shutil.which("cc") or "gcc", "-I", str(Path(fmpy.__file__).parent / "c-code"), "-o",
                    str(linux_host), str(ROOT / "tests" / "host" / "fmi2_run.c"), "-ldl"], check=True)
    subprocess.run([str(linux_host), str(unzipped), md.coSimulation.modelIdentifier, md.guid, "20", "0.5",
                    ",".join(str(vr[n]) for n in outputs), *settings_, f"s:{tmp_path / 'linux64.state'}"],
                   check=True, capture_output=True)
    win_state, linux_state = ((tmp_path / f"{k}.state").read_bytes() for k in ("win64", "linux64"))
    assert win_state[:6] == b"MCPSv2" and win_state == linux_state
    assert len((tmp_path / "win64.state.end").read_bytes()) == len(linux_state)
    with PropulsionFmu({"weight": 16.0, "pitch": 0.3, "esc.loaded_supply": False}, native_fmu) as p:
        p.restore_state(p.deserialize_state(((tmp_path / "win64.state.end").read_bytes(), 10.0)))
        carried = p.get(outputs)
    rows = [[float(x) for x in line.split(",")] for line in done.stdout.split()]
    with PropulsionFmu({"weight": 16.0, "pitch": 0.3, "esc.loaded_supply": False}, native_fmu) as p:
        expected = [[0.0, *p.get(outputs).values()]]
        for _ in range(20):
            p.step(0.5)
            expected.append([p.time, *p.get(outputs).values()])
    assert len(rows) == 21
    for got, want in zip(rows, expected):
        assert got == pytest.approx(want, rel=NATIVE_TOLERANCE, abs=0)
    assert list(carried.values()) == pytest.approx(rows[-1][1:], rel=NATIVE_TOLERANCE, abs=0)


@pytest.mark.parametrize("which", ["native_fmu", "fmi3_fmu"])
def test_errors_reach_the_hosts_logger_with_debug_logging_off(which, request):
    from fmpy import simulate_fmu

    messages = []
    with pytest.raises(Exception, match="status 3"):  # fmpy's default: debug_logging=False
        simulate_fmu(str(request.getfixturevalue(which)), start_values={"propeller.diameter": -1.0}, stop_time=1.0,
                     logger=lambda *args: messages.append(args[-1].decode()))
    assert messages == ["propeller.diameter = -1.0 m is out of range: allowed [0.01, 10] m"]
