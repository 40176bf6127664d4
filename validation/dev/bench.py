"""``make bench``: the per-step cost of both FMUs in a C host and in fmpy, and a one-hour mission.

In a C host (validation/bench_host.c) each step sets three inputs, the pitch
new every step, takes fmi2DoStep and reads every Real output: the native FMU
against the pythonfmu one, as a ratio. In fmpy the same loop runs on both and
on a trivial pythonfmu FMU, the baseline. Then a one-hour mission at 0.1 s
steps through each FMU, against the trivial FMU.

The trivial FMU has the same inputs and outputs (the numbers of each type are
the interface table's); in the mission loop the inputs are set per segment,
then per step one doStep, one getReal of every Real output and one getBoolean
of every Boolean output. Ratios to the trivial FMU measure what the model
adds to fmpy's and pythonfmu's own cost.

One piece: ``make bench``, its C host, its fmpy loops and its report.
"""
import argparse
import os
import string
import subprocess
import sys
import tempfile
import time
import tracemalloc
from contextlib import contextmanager
from pathlib import Path

from fmpy import extract, read_model_description

from multicopter import interface
from multicopter.problems import HOVER

from ..fmu import DEFAULT_FMU, DEFAULT_NATIVE, PropulsionFmu
from .interop import LAUNCHER
from ..design.sweep import CHUNK
from ..planning.mission import run_mission
from ..readers.mission_file import Mission, Segment
from ..readers.vehicles import load_vehicle

STEP = 0.1  # [s]
REPEATS = 3  # each FMU timed this many times, alternately; the fastest run counts
HOUR = 3600.0  # [s]
# A 25 Ah pack on the Table II-V vehicle lasts the hour: 10 min hover, 40 min cruise at 0.3 rad, 10 min hover.
SEGMENTS = ((600.0, 0.0), (2400.0, 0.3), (600.0, 0.0))  # (duration [s], pitch [rad])
PARAMETERS = {"battery.capacity": 25000.0}

# The trivial FMU's source; $-fields are filled from the interface table (trivial_slave).
TRIVIAL_SLAVE = string.Template('''
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class BenchTrivial(Fmi2Slave):
    """Constant outputs: what fmpy and pythonfmu cost with no model behind them."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name in $real_inputs:
            setattr(self, name, 1.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in $boolean_inputs:
            setattr(self, name, True)
            self.register_variable(Boolean(name, causality=Fmi2Causality.input,
                                           variability=Fmi2Variability.discrete))
        for i in range($real_outputs):
            setattr(self, f"r{i}", float(i))
            self.register_variable(Real(f"r{i}", causality=Fmi2Causality.output))
        for i in range($boolean_outputs):
            setattr(self, f"b{i}", False)
            self.register_variable(Boolean(f"b{i}", causality=Fmi2Causality.output,
                                           variability=Fmi2Variability.discrete))

    def do_step(self, current_time, step_size):
        return True
''')


def trivial_slave():
    """The trivial FMU's source, with as many inputs and outputs of each type as the propulsion FMU."""
    def names(variables, kind):
        return tuple(v.name for v in variables if v.type == kind)

    return TRIVIAL_SLAVE.substitute(real_inputs=names(interface.INPUTS, "Real"),
                                    boolean_inputs=names(interface.INPUTS, "Boolean"),
                                    real_outputs=len(names(interface.OUTPUTS, "Real")),
                                    boolean_outputs=len(names(interface.OUTPUTS, "Boolean")))


def build_trivial(directory):
    """Build the trivial FMU into ``directory``; its path."""
    from pythonfmu import FmuBuilder

    script = Path(directory) / "BenchTrivial.py"
    script.write_text(trivial_slave())
    return FmuBuilder.build_FMU(script, dest=directory)


def drive(instance, segments=SEGMENTS, step=STEP):
    """The benchmark loop; returns the number of steps taken."""
    reals = [n for n in instance.outputs if instance.variables[n].type == "Real"]
    bools = [n for n in instance.outputs if instance.variables[n].type == "Boolean"]
    real_vrs = [instance.variables[n].valueReference for n in reals]
    bool_vrs = [instance.variables[n].valueReference for n in bools]
    fmu = instance._fmu
    t, steps = 0.0, 0
    for duration, pitch in segments:
        instance.set(pitch=pitch, weight=14.7, trim=True)
        for _ in range(round(duration / step)):
            fmu.doStep(t, step)
            fmu.getReal(real_vrs)
            fmu.getBoolean(bool_vrs)
            t += step
            steps += 1
    return steps


def measure(make_instance):
    """(seconds, peak traced memory [bytes], steps): one drive timed, another traced (tracing slows it)."""
    instance = make_instance()
    try:
        start = time.perf_counter()
        steps = drive(instance)
        seconds = time.perf_counter() - start
    finally:
        instance.close()
    instance = make_instance()
    try:
        tracemalloc.start()
        drive(instance)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
        instance.close()
    return seconds, peak, steps


HOST = Path(__file__).resolve().parent / "bench_host.c"
HOST_STEPS = {"native": 1_000_000, "pythonfmu": 20_000, "rotors": 200_000}  # each run lasts about a second
# The rotor-level FMU in the C host: the host's three inputs are rotor 1's axial speed (new every step, 0 to 0.5 m/s),
# its edgewise speed (14.7 m/s; unused: the default vehicle has no forward inflow) and its throttle (0.5); rotors 2-4
# at 0.5 from initialization. Each 1 ms step is one midpoint (RK2) sub-step of the four rotors and the pack.
ROTOR_INPUTS = ("rotor[1].axial_speed", "rotor[1].edgewise_speed", "rotor[1].throttle")
ROTOR_PARAMETERS = {f"rotor[{k}].throttle": 0.5 for k in range(2, 5)}
HOST_STEP = 1e-3  # [s]: a million steps stay above the reserve of the Table II battery
FMPY_STEPS = 20_000
SCALAR_DESIGNS = 2000  # designs the scalar loop evaluates one by one
BAND_DRAWS = 100_000  # the uncertainty band's draws (the Table II-V vehicle: Problems 1-4)
# The streamed sweeps whose peak memory is compared: the bench sweep with 2 payloads (2^20 designs) and with 20
# (10 x 2^20); each runs in a process of its own.
MEMORY_PAYLOADS = (2, 20)
DASK_WORKERS = 2
DASK_PAYLOADS = 8  # 2^22 designs on Dask: long enough that the workers' start is a small part of the run
BATCH_SIZES = tuple(4 ** k for k in range(3, 11))  # designs per chunk of the batch-size curve: 64 ... 2^20
BATCH_DESIGNS = 1 << 17  # at least this many designs timed at each batch size


def build_host(directory):
    """Compile validation/bench_host.c; its path."""
    import fmpy

    exe = Path(directory) / "bench_host"
    subprocess.run([os.environ.get("CC", "cc"), "-O2", "-I", str(Path(fmpy.__file__).parent / "c-code"), "-o",
                    str(exe), str(HOST), "-ldl"], check=True)
    return exe


def host_per_step(host, fmu, steps, parameters=None, inputs=("pitch", "weight", "throttle")):
    """(seconds per step, {Real output: value after the last step}) of ``fmu`` in the C host.

    Three inputs (default: pitch, weight and throttle) are set every step (the first new each time), then
    fmi2DoStep and one fmi2GetReal of every Real output. A pythonfmu FMU runs through tools/with-fmu-python."""
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    reals = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    with tempfile.TemporaryDirectory(prefix="benchfmu_") as tmp:
        extract(str(fmu), tmp)
        library = Path(tmp) / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
        args = [str(host), str(library), (Path(tmp) / "resources").as_uri(), md.guid, str(steps), repr(HOST_STEP),
                ",".join(str(vr[n]) for n in inputs), ",".join(str(vr[n]) for n in reals)]
        args += [f"r:{vr[k]}={v!r}" for k, v in (parameters or {}).items()]
        if md.coSimulation.needsExecutionTool:
            args = [str(LAUNCHER), "--python", sys.executable, *args]
        done = subprocess.run(args, capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(f"bench host failed on {fmu}: {done.stderr}")
    seconds, outputs = done.stdout.split()
    return float(seconds), dict(zip(reals, map(float, outputs.split(","))))


def fmpy_per_step(instance, steps=FMPY_STEPS):
    """Seconds per step of the same loop as the C host's, from Python through fmpy."""
    reals = [instance.variables[n].valueReference for n in instance.outputs if instance.variables[n].type == "Real"]
    inputs = [instance.variables[n].valueReference for n in ("pitch", "weight", "throttle")]
    fmu = instance._fmu
    start = time.perf_counter()
    for k in range(steps):
        fmu.setReal(inputs, [0.5 * (k % 1000) / 1000, 14.7, 0.5])
        fmu.doStep(k * HOST_STEP, HOST_STEP)
        fmu.getReal(reals)
    return (time.perf_counter() - start) / steps


def bench_sweep(payloads=2):
    """A synthetic sweep of 2^19 x ``payloads`` designs (2^20 by default): its catalogues spread over the ranges of
    real components."""
    import numpy as np

    from ..readers.catalogues import Catalogue, Sweep

    def catalogue(group, n, mass, **columns):
        return Catalogue(group, tuple(f"{group} {k}" for k in range(n)), np.asarray(mass, float),
                         {f"{group}.{c}": np.asarray(v, float) for c, v in columns.items()})

    k32, k64 = np.linspace(0, 1, 32), np.linspace(0, 1, 64)
    catalogues = {
        "propeller": catalogue("propeller", 32, 0.01 + 0.03 * k32, diameter=0.2 + 0.2 * k32,
                               pitch=0.09 + 0.06 * k32[::-1], blade_count=np.full(32, 2)),
        "motor": catalogue("motor", 32, 0.05 + 0.1 * k32, kv=300 + 700 * k32, max_current=np.full(32, 20.0),
                           no_load_current=0.3 + 0.3 * k32, no_load_voltage=np.full(32, 10.0),
                           resistance=0.25 - 0.15 * k32),
        "esc": catalogue("esc", 4, [0.02, 0.025, 0.03, 0.04], max_current=[20, 30, 40, 60],
                         resistance=[0.02, 0.008, 0.006, 0.004]),
        "battery": catalogue("battery", 64, 0.25 + 0.75 * k64, capacity=3000 + 7000 * k64,
                             voltage=np.where(k64 < 0.5, 12.0, 22.2), resistance=0.02 - 0.01 * k64,
                             max_discharge_rate=np.full(64, 35.0)),
    }
    return Sweep("bench", load_vehicle("table2"), catalogues, np.array([4.0, 6.0]), np.linspace(0.0, 0.5, payloads),
                 np.array([0.45, 0.7]))


PINNED = hasattr(os, "sched_setaffinity")  # Linux: the one-core figures on one core


@contextmanager
def one_core():
    """This thread, and the threads it starts, on one core (Linux's affinity): the sweep's writer thread then shares
    the core with the model. Elsewhere nothing is pinned, and the figures say so."""
    if not PINNED:
        yield
        return
    cores = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(cores)})
    try:
        yield
    finally:
        os.sched_setaffinity(0, cores)


def sweep_rates(sweep, backend, tmp, workers=None, out="bench.parquet", scheduler=None):
    """(designs/s evaluating, designs/s end to end with Parquet to ``out`` in ``tmp`` on one core, the same on every
    core: the rows written on a thread beside the model) on ``backend``, fastest of REPEATS; ``out`` a file, or a
    directory for a dataset. With ``workers`` (or ``scheduler``) only the end to end on a Dask LocalCluster of that
    many (its start included; or on that started cluster)."""
    from ..design.sweep import chunks, evaluate, run

    evaluate(sweep, 0, 1000, backend=backend)  # warm-up: imports, the native library

    def evaluation():
        start = time.perf_counter()
        for a, b in chunks(sweep.size):
            evaluate(sweep, a, b, backend=backend)
        return sweep.size / (time.perf_counter() - start)

    def end_to_end():
        start = time.perf_counter()
        run(sweep, Path(tmp) / out, progress=False, backend=backend, workers=workers, scheduler=scheduler)
        return sweep.size / (time.perf_counter() - start)

    if workers or scheduler:
        return None, None, max(end_to_end() for _ in range(REPEATS))
    with one_core():
        alone = max(end_to_end() for _ in range(REPEATS))
        fastest = max(evaluation() for _ in range(REPEATS))
    return fastest, alone, max(end_to_end() for _ in range(REPEATS))


def dask_rates(sweep, tmp):
    """Designs/s of the sweep on DASK_WORKERS Dask workers: {(output, started): rate} for output "dataset" (each
    worker writes its chunks' files) and "file" (the client writes every row), started False with the LocalCluster's
    start, True on a cluster started before; and "alone": one process to a dataset (its writer thread on another
    core), the baseline."""
    import dask
    from dask.distributed import LocalCluster

    from ..design.sweep import DASK_WORKER_ENVIRONMENT

    rates = {"alone": sweep_rates(sweep, "python", tmp, out="alone")[2]}
    for output, out in (("dataset", "dask"), ("file", "dask.parquet")):
        rates[output, False] = sweep_rates(sweep, "python", tmp, workers=DASK_WORKERS, out=out)[2]
    with dask.config.set(DASK_WORKER_ENVIRONMENT), LocalCluster(
            n_workers=DASK_WORKERS, threads_per_worker=1, dashboard_address=None) as cluster:
        for output, out in (("dataset", "dask"), ("file", "dask.parquet")):
            rates[output, True] = sweep_rates(sweep, "python", tmp, out=out, scheduler=cluster.scheduler_address)[2]
    return rates


def write_rate(sweep, tmp):
    """Designs/s of the Parquet writer alone on the sweep's rows (every chunk's table made beforehand), fastest of
    REPEATS: the ceiling of the end to end in one process."""
    from ..design.results import Writer, to_table
    from ..design.sweep import UNITS, chunks, evaluate

    tables = [to_table(sweep, evaluate(sweep, a, b), UNITS) for a, b in chunks(sweep.size)]

    def once():
        start = time.perf_counter()
        writer = Writer(Path(tmp) / "written.parquet")
        for table in tables:
            writer.write(table)
        writer.close()
        return sweep.size / (time.perf_counter() - start)

    return max(once() for _ in range(REPEATS)), tables[0].num_columns


def scalar_rate(sweep):
    """Designs/s of SCALAR_DESIGNS of the sweep's designs evaluated one at a time (the Python model)."""
    import numpy as np

    from ..design.sweep import evaluate_designs

    picks = np.arange(0, sweep.size, sweep.size // SCALAR_DESIGNS)[:SCALAR_DESIGNS]
    start = time.perf_counter()
    for design in picks:
        evaluate_designs(sweep, np.array([design]))
    return len(picks) / (time.perf_counter() - start)


def streamed_peak(payloads, path):
    """In this process: the bench sweep with ``payloads`` payloads streamed to Parquet at ``path``; prints the
    designs and the process's peak resident set [KiB] (Linux's ru_maxrss)."""
    import resource

    from ..design.sweep import run

    sweep = bench_sweep(payloads)
    run(sweep, path, progress=False)
    print(sweep.size, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)


def streamed_memory(tmp):
    """[(designs, peak resident set [bytes])] of the streamed sweep at each of MEMORY_PAYLOADS, each run in a fresh
    process (a process's peak never falls, so one process per size)."""
    rows = []
    for payloads in MEMORY_PAYLOADS:
        path = Path(tmp) / f"memory{payloads}.parquet"
        done = subprocess.run([sys.executable, "-c", "import sys; from validation.dev.bench import streamed_peak; "
                               "streamed_peak(int(sys.argv[1]), sys.argv[2])", str(payloads), str(path)],
                              capture_output=True, text=True, check=True)
        designs, kib = map(int, done.stdout.split())
        rows.append((designs, kib * 1024))
        path.unlink()
    return rows


def batch_size_curve(path):
    """Designs/s of the sweep's evaluation (Problems 1-3) against the designs per chunk, both back ends; the plot at
    ``path``: [(size, {backend: designs/s})]."""
    from ..batch import BACKENDS, DESCRIBED
    from ..design.sweep import evaluate
    from ..plots import plt, save

    sweep = bench_sweep()
    rows = []
    for size in BATCH_SIZES:
        rates = {}
        for backend in BACKENDS:
            evaluate(sweep, 0, size, backend=backend)  # warm-up
            count, start = max(1, BATCH_DESIGNS // size), time.perf_counter()
            for k in range(count):
                a = (k * size) % (sweep.size - size + 1)
                evaluate(sweep, a, a + size, backend=backend)
            rates[backend] = count * size / (time.perf_counter() - start)
        rows.append((size, rates))
    fig, ax = plt.subplots(figsize=(6, 4))
    for backend in BACKENDS:
        ax.loglog([r[0] for r in rows], [r[1][backend] for r in rows], "o-", label=DESCRIBED[backend])
    ax.set(xlabel="designs per chunk", ylabel="designs per second (Problems 1-3, one core)",
           title="sweep evaluation against the batch size")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    save(fig, path)
    return rows


def band_seconds(backend, draws=BAND_DRAWS):
    """Seconds of an uncertainty band of ``draws`` draws on the Table II-V vehicle (Problems 1-4), fastest of
    REPEATS."""
    from ..design.uncertainty import band

    vehicle = load_vehicle("table2")
    band(vehicle, 100, backend=backend)  # warm-up

    def once():
        start = time.perf_counter()
        band(vehicle, draws, backend=backend)
        return time.perf_counter() - start

    return min(once() for _ in range(REPEATS))


def print_design_figures(plot):
    """The sweep's and the band's figures, each back end against the vectorised Python model in the same run."""
    from ..batch import BACKENDS, DESCRIBED

    sweep = bench_sweep()
    with tempfile.TemporaryDirectory(prefix="benchsweep_") as tmp:
        rates = {backend: sweep_rates(sweep, backend, tmp) for backend in BACKENDS}
        written, columns = write_rate(sweep, tmp)
        scalar = scalar_rate(sweep)
        big = bench_sweep(DASK_PAYLOADS)
        dask = dask_rates(big, tmp)
        memory = streamed_memory(tmp)
    pinned = "one core where not said: the process pinned to it" if PINNED else \
        "NOT pinned to one core: this system has no affinity call, so the one-core figures may use more"
    print(f"design sweep of {sweep.size} designs (Problems 1-3, chunks of {CHUNK}; {pinned}), fastest of {REPEATS}:")
    for backend in BACKENDS:
        evaluation, alone, every = rates[backend]
        base = rates["python"]
        print(f"  {DESCRIBED[backend]:28s} evaluation {evaluation:10.3g} designs/s, end to end with Parquet "
              f"{alone:10.3g} designs/s; ratios to the vectorised model {evaluation / base[0]:5.2f}, "
              f"{alone / base[1]:5.2f}")
        print(f"  {'':28s} end to end on every core ({os.cpu_count()}: the rows written on a thread beside the model) "
              f"{every:10.3g} designs/s, {every / alone:5.2f} times one core's")
    print(f"  scalar loop                  {scalar:21.3g} designs/s ({SCALAR_DESIGNS} designs one at a time); the vectorised "
          f"model {rates['python'][0] / scalar:.0f} times it")
    print(f"  the Parquet writer alone ({columns} columns, every table made beforehand) {written:10.3g} designs/s: the "
          f"ceiling of the end to end on one core")
    alone = dask["alone"]
    print(f"  on Dask, {DASK_WORKERS} workers, {big.size} designs; one process to a Parquet dataset on every core "
          f"{alone:.3g} designs/s, the baseline:")
    for output, how in (("dataset", "to a Parquet dataset, each worker writing its chunks' files"),
                        ("file", "to one Parquet file, the client writing every row")):
        start, started = dask[output, False], dask[output, True]
        print(f"    {how}: {start:.3g} designs/s with the cluster's start ({start / alone:.2f} times), {started:.3g} "
              f"on a started cluster ({started / alone:.2f} times)")
    (small, small_peak), (large, large_peak) = memory
    print(f"  peak resident memory streamed to Parquet: {small_peak / 2**20:.0f} MiB at {small} designs, "
          f"{large_peak / 2**20:.0f} MiB at {large} ({large_peak / small_peak:.2f} times, for {large / small:.0f} "
          "times the designs)")
    if plot:
        rows = batch_size_curve(plot)
        best = {backend: max(rows, key=lambda r: r[1][backend]) for backend in BACKENDS}
        print(f"  designs/s against the designs per chunk ({BATCH_SIZES[0]} to {BATCH_SIZES[-1]}): {plot}; fastest "
              + ", ".join(f"{DESCRIBED[b]} {best[b][1][b]:.3g} at {best[b][0]}" for b in BACKENDS))
    seconds = {backend: band_seconds(backend) for backend in BACKENDS}
    print(f"uncertainty band of {BAND_DRAWS} draws (the Table II-V vehicle, Problems 1-4), fastest of {REPEATS}:")
    for backend in BACKENDS:
        print(f"  {DESCRIBED[backend]:28s} {seconds[backend]:7.2f} s   ratio to the vectorised model "
              f"{seconds[backend] / seconds['python']:5.2f}")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m validation.dev.bench", description=__doc__.split("\n")[0])
    parser.add_argument("--fmu", default=str(DEFAULT_FMU), help="the pythonfmu FMU (default: %(default)s)")
    parser.add_argument("--native", default=str(DEFAULT_NATIVE), help="the native FMU (default: %(default)s)")
    parser.add_argument("--rotors", default=str(Path(DEFAULT_NATIVE).parent / "MulticopterRotors.fmu"),
                        help="the rotor-level FMU (default: %(default)s)")
    parser.add_argument("--plot", default=str(Path("build") / "plots" / "bench_batch_size.png"),
                        help="the plot of designs/s against the designs per chunk (default: %(default)s; '' for none)")
    args = parser.parse_args(argv)
    fmus = {"native": args.native, "pythonfmu": args.fmu}
    vehicle = load_vehicle("table2")
    parameters = vehicle.start_values(HOVER, PARAMETERS)
    with tempfile.TemporaryDirectory(prefix="bench_") as tmp:
        host = build_host(tmp)
        # each FMU in turn, REPEATS rounds, the fastest of each: a slow spell of a shared machine falls on all alike
        runs = {"native": (args.native, HOST_STEPS["native"], None, None),
                "pythonfmu": (args.fmu, HOST_STEPS["pythonfmu"], None, None),
                "rotors": (args.rotors, HOST_STEPS["rotors"], ROTOR_PARAMETERS, ROTOR_INPUTS)}
        times = {k: [] for k in runs}
        for _ in range(REPEATS):
            for k, (f, steps, settings, inputs) in runs.items():
                times[k].append(host_per_step(host, f, steps, settings, *([inputs] if inputs else []))[0])
        per_step = {k: min(v) for k, v in times.items()}
        trivial = build_trivial(tmp)
        per_step_fmpy = {"trivial": [], "pythonfmu": [], "native": []}
        for _ in range(REPEATS):
            for k, f in (("trivial", trivial), *fmus.items()):
                with PropulsionFmu({} if k == "trivial" else parameters, f) as p:
                    per_step_fmpy[k].append(fmpy_per_step(p))
        fastest = {k: min(v) for k, v in per_step_fmpy.items()}
        measure(lambda: PropulsionFmu({}, trivial))  # warm-up: imports, first load
        runs = {"trivial": [], "pythonfmu": [], "native": []}
        for _ in range(REPEATS):
            runs["trivial"].append(measure(lambda: PropulsionFmu({}, trivial)))
            for k, f in fmus.items():
                runs[k].append(measure(lambda: PropulsionFmu(parameters, f)))
        best = {k: min(v) for k, v in runs.items()}
        steps = best["trivial"][2]
    mission = Mission("one hour", vehicle.with_parameters(**PARAMETERS),
                      tuple(Segment(f"segment {i + 1}", "hover" if p == 0 else "cruise", duration=d, pitch=p or None)
                            for i, (d, p) in enumerate(SEGMENTS)), step=STEP)
    start = time.perf_counter()
    result = run_mission(mission, args.fmu)
    runner_s = time.perf_counter() - start
    us = 1e6
    print("per step in a C host (set pitch, weight, throttle with the pitch new every step; fmi2DoStep; "
          "fmi2GetReal of every Real output), fastest of 3:")
    print(f"  native FMU      {per_step['native'] * us:9.3f} us   ({HOST_STEPS['native']} steps)")
    print(f"  pythonfmu FMU   {per_step['pythonfmu'] * us:9.3f} us   ({HOST_STEPS['pythonfmu']} steps)")
    print(f"  ratio pythonfmu / native {per_step['pythonfmu'] / per_step['native']:9.0f}")
    print(f"  rotor-level FMU {per_step['rotors'] * us:9.3f} us   ({HOST_STEPS['rotors']} steps of {HOST_STEP:g} s: four "
          f"rotors' RK2 and the pack; rotor 1's axial speed new every step)")
    print(f"  ratio rotor-level / native (collective) {per_step['rotors'] / per_step['native']:9.1f}")
    print(f"per step in fmpy (the same loop from Python, {FMPY_STEPS} steps), fastest of 3:")
    for k, label in (("trivial", "trivial pythonfmu FMU"), ("pythonfmu", "pythonfmu FMU"), ("native", "native FMU")):
        print(f"  {label:22s}{fastest[k] * us:9.2f} us   ratio to the trivial FMU {fastest[k] / fastest['trivial']:6.2f}")
    print(f"one-hour mission, {steps} steps of {STEP} s, same loop, same process, fastest of {REPEATS}:")
    for k, label in (("trivial", "trivial pythonfmu FMU"), ("pythonfmu", "pythonfmu FMU"), ("native", "native FMU")):
        seconds, memory, _ = best[k]
        print(f"  {label:22s}{seconds:8.3f} s   peak traced memory {memory / 1024:8.1f} KiB   ratios to the "
              f"trivial FMU: time {seconds / best['trivial'][0]:5.2f}, memory {memory / max(best['trivial'][1], 1):5.2f}")
    print(f"  the mission runner (records every output, budget per segment) on the pythonfmu FMU: {runner_s:.3f} s, "
          f"{len(result.records)} records; {result.verdict}")
    print_design_figures(args.plot)
    return 0


if __name__ == "__main__":
    from ..fmu import leave

    leave(main())
