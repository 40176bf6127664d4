"""``python -m validation sweep``: catalogues of components crossed into designs, all evaluated at once.

A sweep file (TOML) names a base vehicle, catalogue files and the axes::

    name = "Survey quad candidates"
    base = "table2"                  # a shipped vehicle or a path (relative to this file)
    frame_mass = 0.45                # [kg], or a table per rotor count: { 4 = 0.45, 6 = 0.7 }
    rotor_count = [4, 6]
    payload = [0.0, 0.5]             # [kg]
    [catalogues]                     # paths relative to this file; any may be left out
    propeller = "propellers.csv"
    motor = "motors.csv"
    esc = "escs.csv"
    battery = "batteries.csv"
    [base_mass]                      # [kg] of the base vehicle's part where a catalogue is left out (default 0)
    esc = 0.03

A catalogue (CSV) has the columns ``name``, ``mass`` [kg], that group's FMU
parameter names without the group prefix, in the FMU's units (``diameter`` [m],
``kv`` [rpm/V], ``capacity`` [mAh], ...), and optionally ``source`` (free text,
where the row's numbers come from). A design is one element of the product
propeller x motor x ESC x battery x rotor count x payload, in that order (the
row order of the result); its total weight is
G = g (frame + n_r (propeller + motor + ESC) + battery + payload).

The numbers are the FMU's: the one problem layer (``multicopter.problems``) on
its vectorised back end, the code the FMU runs; ``--verify N`` asks the same
problems of N random designs through the FMU with fmpy, each design's every
parameter included (a measured propeller, the discharge curve), and prints the
largest deviation. A propeller catalogue gives each design its own propeller:
the base vehicle's measured table or calibrated model does not carry over to
it (those parameters are reset, unless the catalogue has them as columns).
"""
import csv
import math
import tomllib
from collections import deque
from dataclasses import dataclass, field
from itertools import islice
from pathlib import Path

import numpy as np

from multicopter import interface, problems
from multicopter.problems import G
from .vehicles import KEYS, VehicleFileError, load_vehicle, vehicle_path

GROUPS = ("propeller", "motor", "esc", "battery")
REQUIRED = {"propeller": ("diameter", "pitch", "blade_count"),
            "motor": ("kv", "max_current", "no_load_current", "no_load_voltage", "resistance"),
            "esc": ("max_current", "resistance"),
            "battery": ("capacity", "voltage", "resistance", "max_discharge_rate")}
# A propeller catalogue's row is the whole propeller: a propeller.* parameter it has no column for takes its
# start value (eq. (6) with [1]'s constants), never the base vehicle's measured table or calibrated model.
OWN_PROPELLER = {v.name for v in interface.PARAMETERS if v.name.startswith("propeller.")}
CHUNK = 1 << 17  # designs per chunk: what is evaluated, and written, at once
# The result's columns after the design's own, with their units (problems' names); flags are booleans.
QUANTITIES = {"hover_endurance": "min", "hover_duty_cycle": "%", "hover_esc_current": "A", "hover_esc_voltage": "V",
              "hover_battery_current": "A", "hover_motor_speed": "rpm", "hover_motor_current": "A",
              "full_throttle_esc_current": "A", "full_throttle_esc_voltage": "V",
              "full_throttle_battery_current": "A", "full_throttle_motor_speed": "rpm",
              "full_throttle_efficiency": "%", "full_throttle_motor_current": "A", "max_load": "kg", "max_pitch": "deg"}
PROBLEM4 = {"max_speed": "m/s", "max_distance": "m"}
FLAGS = ("hover_throttle_saturated", "hover_motor_overcurrent", "hover_esc_overcurrent", "hover_battery_overcurrent",
         "full_throttle_motor_overcurrent", "full_throttle_esc_overcurrent", "full_throttle_battery_overcurrent")


class SweepFileError(ValueError):
    """A sweep or catalogue file that cannot be used; the message lists every problem, by file, row and column."""


@dataclass(frozen=True)
class Catalogue:
    """One group's components: names, masses [kg] and FMU parameter values by full name."""

    group: str
    names: tuple
    mass: np.ndarray
    parameters: dict


@dataclass(frozen=True)
class Sweep:
    name: str
    base: object  # vehicles.Vehicle
    catalogues: dict  # group -> Catalogue (a group left out: the base's part, one entry)
    rotor_counts: np.ndarray
    payloads: np.ndarray  # [kg]
    frame_mass: np.ndarray  # [kg] per rotor count
    path: Path = None

    @property
    def shape(self):
        return tuple(len(self.catalogues[g].names) for g in GROUPS) + (len(self.rotor_counts), len(self.payloads))

    @property
    def size(self):
        return math.prod(self.shape)


def read_catalogue(path, group, problems):
    """A Catalogue from a CSV file; problems (file, row, column) are appended to ``problems``."""
    allowed = ["name", "mass", "source", *KEYS[group]]
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(line for line in f if not line.lstrip().startswith("#")))
    except OSError as exc:
        problems.append(f"{path}: {exc}")
        return None
    if not rows:
        problems.append(f"{path}: no components")
        return None
    columns = list(rows[0])
    unknown = [c for c in columns if c not in allowed]
    if unknown:
        problems.append(f"{path}: unknown column(s) {', '.join(unknown)}: allowed {', '.join(allowed)}")
    missing = [c for c in ("name", "mass", *REQUIRED[group]) if c not in columns]
    if missing:
        problems.append(f"{path}: missing column(s) {', '.join(missing)}")
    if unknown or missing:
        return None
    values = {c: [] for c in columns if c not in ("name", "source")}
    for number, row in enumerate(rows, 2):  # line 1 is the header
        for c in values:
            try:
                x = float(row[c])
            except (TypeError, ValueError):
                problems.append(f"{path}: row {number} ({row['name']}), {c} = {row[c]!r}: a number is required")
                continue
            bad = (not x >= 0) if c == "mass" else interface.BY_NAME[f"{group}.{c}"].problem(x)
            if bad:
                problems.append(f"{path}: row {number} ({row['name']}): "
                                + (f"mass = {x!r}: allowed >= 0 kg" if c == "mass" else bad))
            values[c].append(x)
    if any(len(v) != len(rows) for v in values.values()):
        return None
    return Catalogue(group, tuple(r["name"] for r in rows), np.array(values.pop("mass")),
                     {f"{group}.{c}": np.array(v) for c, v in values.items()})


def load_sweep(path):
    """Read and check a sweep file and its catalogues; raises SweepFileError listing every problem."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise SweepFileError(f"{path}: {exc}") from None
    problems = []
    unknown = sorted(set(data) - {"name", "base", "frame_mass", "rotor_count", "payload", "catalogues", "base_mass"})
    if unknown:
        problems.append(f"{path}: unknown key(s) {', '.join(unknown)}: allowed name, base, frame_mass, rotor_count, "
                        f"payload, catalogues, base_mass")
    base = None
    try:
        ref = data.get("base", "")
        local = path.parent / str(ref)
        base = load_vehicle(local if local.suffix == ".toml" else vehicle_path(ref))
    except VehicleFileError as exc:
        problems.append(f"{path}: base: {exc}")

    def numbers(key, default, low, integer=False):
        raw = data.get(key, default)
        raw = raw if isinstance(raw, list) else [raw]
        good = [x for x in raw if isinstance(x, (int, float)) and not isinstance(x, bool) and x >= low
                and (not integer or float(x).is_integer())]
        if len(good) != len(raw) or not raw:
            problems.append(f"{path}: {key} = {data.get(key)!r}: allowed a list of {'whole ' if integer else ''}"
                            f"numbers >= {low:g}")
        return np.array(good, dtype=float)

    rotor_counts = numbers("rotor_count", base.parameters.get("vehicle.rotor_count", 4) if base else 4, 1, True)
    payloads = numbers("payload", 0.0, 0.0)
    frame = data.get("frame_mass", 0.0)
    if isinstance(frame, dict):
        try:
            frame = {int(k): float(v) for k, v in frame.items()}
        except (TypeError, ValueError):
            problems.append(f"{path}: frame_mass = {frame!r}: allowed a number [kg] or {{rotor count = kg}}")
            frame = {}
        lacking = [int(n) for n in rotor_counts if int(n) not in frame]
        if lacking:
            problems.append(f"{path}: frame_mass has no mass for rotor_count {', '.join(map(str, lacking))}")
        frame_mass = np.array([frame.get(int(n), 0.0) for n in rotor_counts])
    elif isinstance(frame, (int, float)) and not isinstance(frame, bool) and frame >= 0:
        frame_mass = np.full(len(rotor_counts), float(frame))
    else:
        problems.append(f"{path}: frame_mass = {frame!r}: allowed a number >= 0 kg or {{rotor count = kg}}")
        frame_mass = np.zeros(len(rotor_counts))
    files = data.get("catalogues", {})
    base_mass = data.get("base_mass", {})
    for table, key in ((files, "catalogues"), (base_mass, "base_mass")):
        bad = sorted(set(table) - set(GROUPS)) if isinstance(table, dict) else [repr(table)]
        if bad:
            problems.append(f"{path}: [{key}] {', '.join(bad)}: allowed {', '.join(GROUPS)}")
    catalogues = {}
    for group in GROUPS:
        if group in files:
            catalogues[group] = read_catalogue(path.parent / files[group], group, problems)
        elif base is not None:  # the base vehicle's part, as one component
            mass = base_mass.get(group, 0.0)
            params = {k: np.array([v]) for k, v in base.all_parameters().items() if k.startswith(group + ".")}
            catalogues[group] = Catalogue(group, (f"{base.key} {group}",), np.array([float(mass)]), params)
    if problems:
        raise SweepFileError("; ".join(problems))
    return Sweep(name=str(data.get("name", path.stem)), base=base, catalogues=catalogues, rotor_counts=rotor_counts,
                 payloads=payloads, frame_mass=frame_mass, path=path)


def design_values(sweep, indices):
    """FMU parameter values (arrays, FMU units) and total weights [N] of the designs at flat ``indices``."""
    idx = np.unravel_index(indices, sweep.shape)
    values = sweep.base.all_parameters() | {v.name: v.start for v in interface.PARAMETERS if v.name in OWN_PROPELLER}
    masses = {}
    for k, group in enumerate(GROUPS):
        catalogue = sweep.catalogues[group]
        values.update({name: column[idx[k]] for name, column in catalogue.parameters.items()})
        masses[group] = catalogue.mass[idx[k]]
    values["vehicle.rotor_count"] = n_r = sweep.rotor_counts[idx[4]]
    weight = G * (sweep.frame_mass[idx[4]] + n_r * (masses["propeller"] + masses["motor"] + masses["esc"])
                  + masses["battery"] + sweep.payloads[idx[5]])
    return values, weight, idx


def evaluate(sweep, start, stop, problem4=False):
    """The result's columns (dict of arrays) for designs [start, stop) of the sweep."""
    return evaluate_designs(sweep, np.arange(start, stop), problem4)


def evaluate_designs(sweep, indices, problem4=False):
    """The result's columns (dict of arrays) for the designs at flat ``indices``."""
    values, weight, idx = design_values(sweep, indices)
    result = problems.all_problems(problems.Model(values), weight, problem4)
    columns = {"design": indices}
    columns.update({g: idx[k] for k, g in enumerate(GROUPS)})  # catalogue rows: names are attached on writing
    columns.update({"rotor_count": sweep.rotor_counts[idx[4]].astype(np.int64), "payload": sweep.payloads[idx[5]],
                    "weight": weight})
    saturated = result["hover_throttle_saturated"]
    for name in {**QUANTITIES, **(PROBLEM4 if problem4 else {})}:
        columns[name] = np.asarray(np.broadcast_to(result[name], indices.shape), dtype=float)
    columns["hover_endurance"] = np.where(saturated, np.nan, columns["hover_endurance"])  # it cannot hover
    for flag in FLAGS:
        columns[flag] = np.asarray(np.broadcast_to(result[flag], indices.shape), dtype=bool)
    columns["feasible"] = (~np.any([columns[f] for f in FLAGS], axis=0) & (columns["max_load"] >= 0)
                           & np.isfinite(columns["hover_endurance"]))
    return columns


def chunks(size, chunk=CHUNK):
    """(start, stop) of every chunk."""
    return [(a, min(a + chunk, size)) for a in range(0, size, chunk)]


# ---- running: chunks in order, in this process or on a Dask cluster; written as they come ----------
def _in_process(sweep, ranges, problem4):
    for a, b in ranges:
        yield evaluate(sweep, a, b, problem4)


def _on_dask(sweep, ranges, problem4, workers, scheduler):
    """The chunks' columns in order, computed on a Dask cluster, a bounded number in flight."""
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=None) if scheduler is None \
        else None
    try:
        with Client(scheduler or cluster) as client:
            shared = client.scatter(sweep, broadcast=True)
            window = 2 * max(sum(client.nthreads().values()), 1)  # in flight: memory stays bounded
            todo = iter(ranges)
            pending = deque(client.submit(evaluate, shared, a, b, problem4, pure=False)
                            for a, b in islice(todo, window))
            while pending:
                future = pending.popleft()
                yield future.result()
                future.release()
                more = next(todo, None)
                if more is not None:
                    pending.append(client.submit(evaluate, shared, *more, problem4, pure=False))
    finally:
        if cluster is not None:
            cluster.close()


def to_table(sweep, columns):
    """The chunk as an Arrow table: component names dictionary-encoded, each column's unit in its metadata."""
    import pyarrow as pa

    arrays, fields = [], []
    units = {"payload": "kg", "weight": "N", **QUANTITIES, **PROBLEM4}
    for name, values in columns.items():
        if name in GROUPS:
            array = pa.DictionaryArray.from_arrays(pa.array(values.astype(np.int32)),
                                                   pa.array(sweep.catalogues[name].names))
        else:
            array = pa.array(values)
        arrays.append(array)
        fields.append(pa.field(name, array.type, metadata={"unit": units[name]} if name in units else None))
    return pa.Table.from_arrays(arrays, schema=pa.schema(fields))


class _Writer:
    """Parquet or CSV, by the output's suffix, written chunk by chunk."""

    def __init__(self, path):
        self.path, self.writer = Path(path), None
        if self.path.suffix not in (".parquet", ".csv"):
            raise SweepFileError(f"--out {path}: allowed a .parquet or a .csv file")

    def write(self, table):
        import pyarrow.csv as pacsv
        import pyarrow.parquet as pq

        if self.writer is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            # dictionary pages for the component names only: tried on every float column they cost 8x the time
            self.writer = (pq.ParquetWriter(self.path, table.schema, use_dictionary=list(GROUPS))
                           if self.path.suffix == ".parquet" else pacsv.CSVWriter(self.path, table.schema))
        self.writer.write_table(table)

    def close(self):
        if self.writer is not None:
            self.writer.close()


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

    def add(self, columns, sample_size):
        ok = columns["feasible"]
        self.evaluated += len(ok)
        self.feasible += int(ok.sum())
        pool = {k: np.concatenate([self.best.get(k, v[:0]), v[ok]]) for k, v in columns.items()}
        top = np.argsort(-pool["hover_endurance"], kind="stable")[:10]
        self.best = {k: v[top] for k, v in pool.items()}
        e, m, d = (np.concatenate([self.front.get(k, np.empty(0)), columns[c][ok]])
                   for k, c in (("hover_endurance", "hover_endurance"), ("max_load", "max_load"), ("design", "design")))
        self.front = dict(zip(("hover_endurance", "max_load", "design"), pareto_front(e, m, d)))
        if ok.any():
            rng = np.random.default_rng(int(columns["design"][0]))
            keep = rng.choice(int(ok.sum()), size=min(int(ok.sum()), sample_size), replace=False)
            self.sample.append(np.column_stack([columns["hover_endurance"][ok][keep], columns["max_load"][ok][keep]]))


def pareto_front(endurance, load, design):
    """The designs no other beats on both hover endurance and maximum load, by endurance, longest first."""
    order = np.lexsort((-load, -endurance))
    e, m, d = endurance[order], load[order], design[order]
    best_load = np.maximum.accumulate(np.concatenate([[-np.inf], m[:-1]]))
    keep = m > best_load
    return e[keep], m[keep], d[keep]


def run(sweep, out=None, problem4=False, workers=None, scheduler=None, chunk=CHUNK, sample=20000, progress=None):
    """Evaluate every design of ``sweep``, stream the rows to ``out``, and summarise.

    Parameters
    ----------
    out : path, optional
        A .parquet or .csv file for one row per design.
    workers : int, optional
        Run the chunks on a dask.distributed LocalCluster of this many worker processes.
    scheduler : str, optional
        Run them on the existing Dask cluster at this address.
    progress : bool, optional
        A tqdm progress bar; by default when stderr is a terminal.

    Returns
    -------
    Summary
    """
    import time

    from tqdm import tqdm

    ranges = chunks(sweep.size, chunk)
    results = (_on_dask(sweep, ranges, problem4, workers, scheduler) if workers or scheduler
               else _in_process(sweep, ranges, problem4))
    writer = _Writer(out) if out else None
    summary = Summary(sweep)
    start = time.perf_counter()
    per_chunk = max(1, sample * chunk // max(sweep.size, 1))
    with tqdm(total=sweep.size, unit="design", unit_scale=True, disable=None if progress is None else not progress,
              desc=sweep.name) as bar:
        try:
            for columns in results:
                if writer:
                    writer.write(to_table(sweep, columns))
                summary.add(columns, per_chunk)
                bar.update(len(columns["design"]))
        finally:
            if writer:
                writer.close()
    summary.seconds = time.perf_counter() - start
    return summary


def summary_text(summary):
    """The summary for the terminal: counts, speed and the ten best designs that carry the payload."""
    s = summary
    lines = [f"Sweep: {s.sweep.name} ({' x '.join(map(str, s.sweep.shape))} = {s.evaluated} designs: propellers x "
             f"motors x ESCs x batteries x rotor counts x payloads)",
             f"evaluated {s.evaluated} designs in {s.seconds:.2f} s ({s.evaluated / max(s.seconds, 1e-9):.3g} "
             f"designs/s); feasible {s.feasible} (hovers, carries the payload with the throttle at "
             f"{problems.MAX_LOAD_DUTY_CYCLE:g}, every rating respected at hover and full throttle)"]
    if not s.feasible:
        return "\n".join(lines + ["no feasible design"])
    from .report import fixed_width

    header = ("#", "propeller", "motor", "ESC", "battery", "n_r", "payload [kg]", "weight [N]", "hover [min]",
              "max load [kg]", "full-throttle I_b [A]")
    rows = []
    for k in range(len(s.best["design"])):
        b = {c: v[k] for c, v in s.best.items()}
        rows.append((str(k + 1), *(s.sweep.catalogues[g].names[int(b[g])] for g in GROUPS), str(int(b["rotor_count"])),
                     f"{b['payload']:g}", f"{b['weight']:.2f}", f"{b['hover_endurance']:.2f}", f"{b['max_load']:.3f}",
                     f"{b['full_throttle_battery_current']:.1f}"))
    return "\n".join(lines + ["the ten longest hovers among them:", fixed_width(header, rows)])


def pareto_plot(summary, path):
    """Hover endurance against maximum load of the feasible designs, the Pareto front highlighted; the PNG."""
    from .plots import plt, save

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


def verify(sweep, n, fmu, problem4=False, seed=0):
    """Ask the problems of ``n`` random designs through the FMU and compare with the sweep's numbers.

    Returns
    -------
    (float, str, int, int)
        The largest relative deviation over every quantity, its quantity, its design, and the number of
        flags that differ.
    """
    from .problems import FmuBackend
    from .vehicles import Vehicle

    rng = np.random.default_rng(seed)
    picks = np.sort(rng.choice(sweep.size, size=min(n, sweep.size), replace=False))
    ours = evaluate_designs(sweep, picks, problem4)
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
            if name == "hover_endurance" and ours["hover_throttle_saturated"][k]:
                continue  # no hover: the sweep gives nan
            if (math.isnan(a) and math.isnan(b)) or a == b:
                continue
            deviation = abs(a - b) / max(abs(a), abs(b))
            if not deviation <= worst:
                worst, where = deviation, (name, int(design))
        flags += sum(bool(ours[f][k]) != bool(theirs[f]) for f in FLAGS if f in theirs)
    return worst, where[0], where[1], flags
