"""Sweeps: every design of a sweep (``catalogues.py``) through the problems at once, summarised.

The numbers are the FMU's: the one problem layer (``multicopter.problems``) on
the vectorised Python model (the default) or on the native FMU's chain over
whole arrays (``backend="native"``, ``validation.batch``), in chunks, in this
process or on a Dask cluster; ``--verify N`` asks the same problems of N random
designs through the FMU with fmpy, each design's every parameter included (a measured
propeller, the discharge curve), and gives the largest deviation.
"""
import math
from collections import deque
from concurrent.futures import ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from itertools import islice

import numpy as np

from multicopter import interface, problems
from multicopter.problems import G

from ..batch import DESCRIBED
from ..batch import backend as make_backend
from ..readers.catalogues import GROUPS, TESTED, Sweep, design_values
from ..tables import fixed_width
from .results import Writer, empty_dataset, is_dataset, to_table, write_part

CHUNK = 1 << 17  # designs per chunk: what is evaluated, and written, at once
# The result's columns after the design's own, with their units (problems' names); flags are booleans.
QUANTITIES = {k: problems.UNITS[k] for k in (
    "hover_endurance", "hover_duty_cycle", "hover_esc_current", "hover_esc_voltage", "hover_battery_current",
    "hover_motor_speed", "hover_motor_current", "full_throttle_esc_current", "full_throttle_esc_voltage",
    "full_throttle_battery_current", "full_throttle_motor_speed", "full_throttle_efficiency",
    "full_throttle_motor_current", "max_load", "max_pitch", "hover_power", "hover_shaft_power", "hover_specific_thrust",
    "full_throttle_thrust_to_weight", "motor_best_efficiency_current", "motor_best_efficiency")}
PROBLEM4 = {k: problems.UNITS[k] for k in ("max_speed", "max_distance")}
FLAGS = ("hover_throttle_saturated", "hover_motor_overcurrent", "hover_esc_overcurrent", "hover_battery_overcurrent",
         "full_throttle_motor_overcurrent", "full_throttle_esc_overcurrent", "full_throttle_battery_overcurrent")


UNITS = {"payload": "kg", "weight": "N", **QUANTITIES, **PROBLEM4}  # of the result's columns


def evaluate(sweep, start, stop, problem4=False, backend="python"):
    """The result's columns (dict of arrays) for designs [start, stop) of the sweep."""
    return evaluate_designs(sweep, np.arange(start, stop), problem4, backend)


def evaluate_designs(sweep, indices, problem4=False, backend="python"):
    """The result's columns (dict of arrays) for the designs at flat ``indices``, on the back end of that name
    (``batch.BACKENDS``)."""
    values, weight, idx = design_values(sweep, indices)
    result = problems.all_problems(make_backend(backend, values), weight, problem4)
    columns = {"design": indices}
    columns.update({g: idx[k] for k, g in enumerate(GROUPS)})  # catalogue rows: names are attached on writing
    columns.update({"rotor_count": sweep.rotor_counts[idx[4]].astype(np.int64), "payload": sweep.payloads[idx[5]],
                    "weight": weight})
    for name in {**QUANTITIES, **(PROBLEM4 if problem4 else {})}:
        columns[name] = np.asarray(np.broadcast_to(result[name], indices.shape), dtype=float)  # nan: no hover
    for flag in FLAGS:
        columns[flag] = np.asarray(np.broadcast_to(result[flag], indices.shape), dtype=bool)
    columns["feasible"] = (~np.any([columns[f] for f in FLAGS], axis=0) & (columns["max_load"] >= 0)
                           & np.isfinite(columns["hover_endurance"]))
    return columns


def chunks(size, chunk=CHUNK):
    """(start, stop) of every chunk."""
    return [(a, min(a + chunk, size)) for a in range(0, size, chunk)]


def chunk_result(sweep, part, start, stop, problem4, backend, sample_size, parts=None):
    """Chunk ``part`` (designs [start, stop)) evaluated: (its digest, its columns); with ``parts``, a dataset
    directory, the rows are written there as the chunk's own file and the columns are None (what a Dask worker
    sends back is then the digest alone; in one process ``run`` writes them, beside the next chunk's evaluation)."""
    columns = evaluate(sweep, start, stop, problem4, backend)
    kept = digest(columns, sample_size)
    if parts is None:
        return kept, columns
    write_part(parts, part, to_table(sweep, columns, UNITS))
    return kept, None


def _in_process(sweep, ranges, *task):
    for k, (a, b) in enumerate(ranges):
        yield chunk_result(sweep, k, a, b, *task)


# The LocalCluster's workers keep glibc's own malloc thresholds: Dask sets MALLOC_TRIM_THRESHOLD_ for long-lived workers,
# which fixes the mmap threshold at 128 kiB, so that each of the model's megabyte temporaries is mapped and unmapped
# afresh, page by page (a chunk took 2.6 times as long as in a process of its own).
DASK_WORKER_ENVIRONMENT = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}


def _on_dask(sweep, ranges, task, workers, scheduler):
    """The chunks' results in order (``chunk_result``), computed on a Dask cluster, a bounded number in flight."""
    import dask
    from dask.distributed import Client, LocalCluster

    cluster = None
    if scheduler is None:
        with dask.config.set(DASK_WORKER_ENVIRONMENT):
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=None)
    try:
        with Client(scheduler or cluster) as client:
            shared = client.scatter(sweep, broadcast=True)
            window = 2 * max(sum(client.nthreads().values()), 1)  # in flight: memory stays bounded
            todo = iter(enumerate(ranges))

            def submit(k, a, b):
                return client.submit(chunk_result, shared, k, a, b, *task, pure=False)

            pending = deque(submit(k, a, b) for k, (a, b) in islice(todo, window))
            while pending:
                future = pending.popleft()
                yield future.result()
                future.release()
                more = next(todo, None)
                if more is not None:
                    pending.append(submit(more[0], *more[1]))
    finally:
        if cluster is not None:
            cluster.close()


@dataclass
class Summary:
    """What a sweep found: counts, the ten best feasible designs, the Pareto front and a sample to plot."""

    sweep: Sweep
    evaluated: int = 0
    feasible: int = 0
    best: dict = field(default_factory=dict)  # columns of the ten best by hover endurance
    front: dict = field(default_factory=dict)  # (hover endurance, max load, design) of the Pareto front
    sample: list = field(default_factory=list)  # (hover endurance, max load) of feasible designs, for the plot
    seconds: float = 0.0
    backend: str = "python"

    def add(self, part):
        """Take in a chunk's ``digest``, the chunks in their order: the same summary as from every row at once."""
        self.evaluated += part["evaluated"]
        self.feasible += part["feasible"]
        pool = {k: np.concatenate([self.best.get(k, v[:0]), v]) for k, v in part["best"].items()}
        top = longest(pool["hover_endurance"], BEST)
        self.best = {k: v[top] for k, v in pool.items()}
        e, m, d = (np.concatenate([self.front.get(k, np.empty(0)), x]) for k, x in zip(FRONT, part["front"]))
        self.front = dict(zip(FRONT, pareto_front(e, m, d)))
        if len(part["sample"]):
            self.sample.append(part["sample"])


BEST = 10  # the summary's longest hovers
FRONT = ("hover_endurance", "max_load", "design")


def digest(columns, sample_size):
    """What the summary keeps of a chunk's rows: its counts, its BEST longest feasible hovers (every column), its
    Pareto front and a sample to plot: a few rows, however large the chunk.

    Notes
    -----
    The best of the best of each chunk, and the front of the fronts, are the best and the front of every row at
    once, ties kept in the rows' order, so that the summary does not depend on the chunks.
    """
    rows = np.flatnonzero(columns["feasible"])
    endurance = columns["hover_endurance"][rows]  # finite: a feasible design hovers
    best = rows[longest(endurance, BEST)]
    sample = np.empty((0, 2))
    if len(rows):
        rng = np.random.default_rng(int(columns["design"][0]))
        keep = rows[rng.choice(len(rows), size=min(len(rows), sample_size), replace=False)]
        sample = np.column_stack([columns["hover_endurance"][keep], columns["max_load"][keep]])
    return {"evaluated": len(columns["feasible"]), "feasible": len(rows),
            "best": {k: v[best] for k, v in columns.items()},
            "front": pareto_front(endurance, columns["max_load"][rows], columns["design"][rows]), "sample": sample}


def longest(endurance, n):
    """Indices of the ``n`` largest of ``endurance`` (no nan), largest first, equal values in their order: what a
    stable sort of all of them gives, sorting only those at or above the n-th largest."""
    if len(endurance) > n:
        candidates = np.flatnonzero(endurance >= np.partition(endurance, len(endurance) - n)[len(endurance) - n])
    else:
        candidates = np.arange(len(endurance))
    return candidates[np.argsort(-endurance[candidates], kind="stable")[:n]]


FRONT_PIVOTS = 64  # every 64th design a pivot: the designs a pivot beats are dropped before the front's sort


def pareto_front(endurance, load, design):
    """The designs no other beats on both hover endurance and maximum load, by endurance, longest first.

    Notes
    -----
    Sorted by endurance, then load, a design is on the front where its load exceeds every load before it. A design
    that a pivot (every FRONT_PIVOTS-th design) beats, with a longer hover and at least its load, is off the front
    whatever else comes; it is dropped before the sort, which then sees the pivots and the designs no pivot beats.
    The front is the same, and equal designs keep their order.
    """
    candidates = _not_beaten_by_pivots(endurance, load)
    order = candidates[np.lexsort((-load[candidates], -endurance[candidates]))]
    e, m, d = endurance[order], load[order], design[order]
    best_load = np.maximum.accumulate(np.concatenate([[-np.inf], m[:-1]]))
    keep = m > best_load
    return e[keep], m[keep], d[keep]


def _not_beaten_by_pivots(endurance, load):
    """Indices, in order, of the pivots and of the designs that no finite pivot beats (a longer hover, at least the
    load); a design with a nan is kept for the sort to place."""
    pivot = np.zeros(len(endurance), bool)
    pivot[::FRONT_PIVOTS] = True
    finite = pivot & np.isfinite(endurance) & np.isfinite(load)
    order = np.argsort(endurance[finite], kind="stable")
    e, m = endurance[finite][order], load[finite][order]
    # most[i]: the largest load of the pivots from the i-th shortest hover on, -inf past the last; searchsorted gives
    # each design the first pivot with a longer hover
    most = np.concatenate([np.maximum.accumulate(m[::-1])[::-1], [-np.inf]])
    with np.errstate(invalid="ignore"):
        beaten = most[np.searchsorted(e, endurance, side="right")] >= load
    return np.flatnonzero(pivot | ~beaten)


def run(sweep, out=None, problem4=False, workers=None, scheduler=None, chunk=CHUNK, sample=20000, progress=None,
        backend="python"):
    """Evaluate every design of ``sweep``, stream the rows to ``out``, and summarise.

    Parameters
    ----------
    out : path, optional
        Where the rows go, one per design: a .parquet or .csv file, written here chunk by chunk; or a directory (a
        path without a suffix), a Parquet dataset of one file per chunk (pyarrow, pandas and Dask read it as one
        table, in the designs' order), each file written where its chunk is evaluated: on Dask, by the worker, so
        that the rows do not travel (on a cluster, a directory every worker can write).
    workers : int, optional
        Run the chunks on a dask.distributed LocalCluster of this many worker processes.
    scheduler : str, optional
        Run them on the existing Dask cluster at this address.
    progress : bool, optional
        A tqdm progress bar; by default when stderr is a terminal.
    backend : str, optional
        What evaluates the designs (``batch.BACKENDS``): the vectorised Python model (default) or the native chain.

    Returns
    -------
    Summary
    """
    import time

    from tqdm import tqdm

    ranges = chunks(sweep.size, chunk)
    parts = empty_dataset(out) if out and is_dataset(out) else None
    writer = Writer(out) if out and parts is None else None
    task = (problem4, backend, max(1, sample * chunk // max(sweep.size, 1)))
    results = (_on_dask(sweep, ranges, (*task, parts), workers, scheduler) if workers or scheduler
               else _in_process(sweep, ranges, *task))  # in this process the rows come back to be written
    summary = Summary(sweep, backend=backend)
    start = time.perf_counter()
    # A thread writes a chunk's rows while the next is evaluated: pyarrow writes without the GIL, so that on a
    # second core the writing overlaps the model; one chunk waits at most (memory stays one chunk more).
    with tqdm(total=sweep.size, unit="design", unit_scale=True, disable=None if progress is None else not progress,
              desc=sweep.name) as bar, ThreadPoolExecutor(1, thread_name_prefix="sweep-writer") as writing:
        written = None
        try:
            for k, (part, columns) in enumerate(results):
                if columns is not None and out:
                    table = to_table(sweep, columns, UNITS)
                    if written:
                        written.result()
                    written = (writing.submit(writer.write, table) if writer else
                               writing.submit(write_part, parts, k, table))
                summary.add(part)
                bar.update(part["evaluated"])
            if written:
                written.result()
        finally:
            if writer:
                wait([written] if written else [])
                writer.close()
    summary.seconds = time.perf_counter() - start
    return summary


def summary_text(summary):
    """The summary for the terminal: counts, speed and the ten best designs that carry the payload."""
    s = summary
    lines = [f"Sweep: {s.sweep.name} ({' x '.join(map(str, s.sweep.shape))} = {s.evaluated} designs: propellers x "
             f"motors x ESCs x batteries x rotor counts x payloads)",
             f"evaluated {s.evaluated} designs in {s.seconds:.2f} s ({s.evaluated / max(s.seconds, 1e-9):.3g} "
             f"designs/s, {DESCRIBED[s.backend]}); feasible {s.feasible} (hovers, carries the payload with the "
             f"throttle at {problems.MAX_LOAD_DUTY_CYCLE:g}, every rating respected at hover and full throttle)"]
    lines.append(propeller_model_line(s.sweep))
    if not s.feasible:
        return "\n".join(lines + ["no feasible design"])
    header = ("#", "propeller", "motor", "ESC", "battery", "n_r", "payload [kg]", "mass [kg]", "hover [min]",
              "max load [kg]", "full-throttle I_b [A]")
    rows = []
    for k in range(len(s.best["design"])):
        b = {c: v[k] for c, v in s.best.items()}
        rows.append((str(k + 1), *(s.sweep.catalogues[g].names[int(b[g])] for g in GROUPS), str(int(b["rotor_count"])),
                     f"{b['payload']:g}", f"{b['weight'] / G:.3f}", f"{b['hover_endurance']:.2f}", f"{b['max_load']:.3f}",
                     f"{b['full_throttle_battery_current']:.1f}"))
    return "\n".join(lines + ["the ten longest hovers among them:", fixed_width(header, rows)])


def propeller_model_line(sweep):
    """Which propeller model the sweep's designs fly, as ``problems`` names a vehicle's: the base vehicle's own
    propeller's, or each catalogue row's."""
    from ..readers.vehicles import model_source

    catalogue = sweep.catalogues["propeller"]
    if not catalogue.models:
        return f"propeller model: {sweep.base.propeller_model} (the base vehicle's propeller)"
    shown = {m: f"thrust-stand test ({m.removeprefix(TESTED)})" if m.startswith(TESTED) else
             model_source(m) or "[1] eq. (6) from the geometry" for m in catalogue.models}
    if len(shown) == 1:
        return f"propeller model: {next(iter(shown.values()))} (every propeller of the catalogue)"
    return "propeller models: " + "; ".join(f"{name}: {model}" for name, model in
                                             zip(catalogue.names, (shown[m] for m in catalogue.models)))


def pareto_plot(summary, path):
    """Hover endurance against maximum load of the feasible designs, the Pareto front highlighted; the PNG."""
    from ..plots import plt, save

    fig, ax = plt.subplots(figsize=(7, 5))
    if summary.sample:
        points = np.concatenate(summary.sample)
        ax.scatter(points[:, 1], points[:, 0], s=4, alpha=0.4, color="0.5", label="feasible designs (sample)")
    ax.plot(summary.front.get("max_load", []), summary.front.get("hover_endurance", []), "o-", color="C3", ms=4,
            label="Pareto front")
    ax.set(xlabel="maximum load [kg]", ylabel="hover endurance [min]", title=summary.sweep.name)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return save(fig, path)


def verify(sweep, n, fmu, problem4=False, seed=0, backend="python"):
    """Ask the problems of ``n`` random designs through the FMU and compare with the sweep's numbers.

    Returns
    -------
    (float, str, int, int)
        The largest relative deviation over every quantity, its quantity, its design, and the number of
        flags that differ.
    """
    # here, not at the top: the sweep's Dask workers import this module and need neither fmpy nor the readers
    from ..backend import FmuBackend
    from ..readers.vehicles import Vehicle

    rng = np.random.default_rng(seed)
    picks = np.sort(rng.choice(sweep.size, size=min(n, sweep.size), replace=False))
    ours = evaluate_designs(sweep, picks, problem4, backend)
    values, weight, _ = design_values(sweep, picks)
    worst, where, flags = 0.0, ("", -1), 0
    for k, design in enumerate(picks):
        params = {name: (v[k] if np.ndim(v) else v) for name, v in values.items()}
        params = {name: (bool(x) if interface.BY_NAME[name].type == "Boolean" else
                         int(x) if interface.BY_NAME[name].type == "Integer" else float(x)) for name, x in params.items()}
        vehicle = Vehicle(f"design {design}", float(weight[k]), params)
        with FmuBackend(vehicle, fmu) as backend:
            theirs = problems.all_problems(backend, vehicle.weight, problem4)
        for name in {**QUANTITIES, **(PROBLEM4 if problem4 else {})}:
            a, b = ours[name][k], theirs.get(name, math.nan)
            if (math.isnan(a) and math.isnan(b)) or a == b:
                continue
            deviation = abs(a - b) / max(abs(a), abs(b))
            if not deviation <= worst:
                worst, where = deviation, (name, int(design))
        flags += sum(bool(ours[f][k]) != bool(theirs[f]) for f in FLAGS if f in theirs)
    return worst, where[0], where[1], flags
