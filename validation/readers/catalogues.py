"""Sweep files and component catalogues: what a sweep crosses into designs (``python -m validation sweep``).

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

A propeller catalogue gives each design its own propeller, flown with the base
vehicle's propeller model ([1] eq. (6), the database model or a family:
``[propeller] model``), or with its own where the row has a ``model`` column
("paper", "database" or a family), or its own test table where the row has a
``test`` column (a thrust-stand export or a manufacturer's table, relative to
the catalogue, as a vehicle file's ``[propulsion] test``; fitted with the base
vehicle's air, ESC and motor datasheet; only the propeller's C_T and C_P are
taken from it, the motor being the motor catalogue's); a measured table does
not carry over to another propeller, so a base that has one flies the
catalogue with the database model, the default of a vehicle file that names
none. The summary names the model of each.
"""
import csv
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from multicopter import interface
from multicopter.problems import G

from ..units import in_unit
from .propeller_data import DATABASE, family_parameters, read_calibration
from .propulsion_test import PropulsionTestError
from .vehicles import KEYS, VehicleFileError, battery_problems, fit_test_file, load_vehicle, parameter_value, \
    vehicle_path, wrong_kind

GROUPS = ("propeller", "motor", "esc", "battery")
REQUIRED = {"propeller": ("diameter", "pitch", "blade_count"),
            "motor": ("kv", "max_current", "no_load_current", "no_load_voltage", "resistance"),
            "esc": ("max_current", "resistance"),
            "battery": ("capacity", "voltage", "resistance", "max_discharge_rate")}
# A propeller catalogue's row is the whole propeller: a propeller.* parameter it has no column for takes its model's
# value (``row_model``), else its start value, never the base vehicle's measured table.
OWN_PROPELLER = {v.name for v in interface.PARAMETERS if v.name.startswith("propeller.")}


class SweepFileError(ValueError):
    """A sweep or catalogue file that cannot be used; the message lists every problem, by file, row and column."""


@dataclass(frozen=True)
class Catalogue:
    """One group's components: names, masses [kg] and FMU parameter values by full name (a propeller catalogue's:
    every propeller parameter, its model's included, and the model of each row in ``models``)."""

    group: str
    names: tuple
    mass: np.ndarray
    parameters: dict
    models: tuple = ()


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


def read_catalogue(path, group, problems, base_model="paper", base_values=None):
    """A Catalogue from a CSV file; problems (file, row, column) are appended to ``problems``. A propeller's row flies
    ``base_model`` unless its ``model`` column names its own, or its ``test`` column a test table (fitted with the
    base vehicle's ``base_values``: its air, ESC and motor datasheet)."""
    allowed = ["name", "mass", "source", *KEYS[group], *(["model", "test"] if group == "propeller" else [])]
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
    values = {c: [] for c in columns if c not in ("name", "source", "model", "test")}
    derived = []  # cell counts that follow from the pack voltages, where the catalogue has none
    for number, row in enumerate(rows, 2):  # line 1 is the header
        for c in values:
            x, bad = _cell(group, c, row[c])
            if bad is None and c != "mass":
                bad = interface.BY_NAME[f"{group}.{c}"].problem(x)
            if bad:
                problems.append(f"{path}: row {number} ({row['name']}): {bad}")
                continue
            values[c].append(x)
        if group == "battery" and len(values["voltage"]) == number - 1:  # a vehicle file's rules for the pack
            pack = {"battery.voltage": values["voltage"][-1]}
            if "cell_count" in values and len(values["cell_count"]) == number - 1:
                pack["battery.cell_count"] = values["cell_count"][-1]
            problems += [f"{path}: row {number} ({row['name']}): {p}" for p in battery_problems(pack, {})]
            derived.append(pack["battery.cell_count"])
    if group == "battery" and "cell_count" not in columns:
        values["cell_count"] = derived
    if any(len(v) != len(rows) for v in values.values()):
        return None
    names, mass = tuple(r["name"] for r in rows), np.array(values.pop("mass"))
    parameters = {f"{group}.{c}": np.array(v) for c, v in values.items()}
    if group != "propeller":
        return Catalogue(group, names, mass, parameters)
    models = tuple((r.get("model") or "").strip() or base_model for r in rows)
    known = ("paper", *read_calibration())
    for number, model in enumerate(models, 2):
        if model not in known:
            problems.append(f"{path}: row {number} ({names[number - 2]}): model = {model!r}: allowed paper, "
                            f"{DATABASE} or a calibrated family (`multicopter calibrate`)")
            return None
    tested, bad = {}, False
    for number, row in enumerate(rows, 2):
        name = (row.get("test") or "").strip()
        if not name:
            continue
        if (row.get("model") or "").strip():
            problems.append(f"{path}: row {number} ({row['name']}): model and test: give the propeller's "
                            f"coefficients one way")
            bad = True
            continue
        try:
            fitted, _ = fit_test_file(Path(path).parent / name, {
                **(base_values or {}), "propeller.diameter": float(parameters["propeller.diameter"][number - 2])})
        except PropulsionTestError as exc:
            problems.append(f"{path}: row {number} ({row['name']}): test: {exc}")
            bad = True
            continue
        tested[number - 2] = fitted["propeller"]
    if bad:
        return None
    models = tuple(f"{TESTED}{Path(rows[k]['test'].strip()).name}" if k in tested else m
                   for k, m in enumerate(models))
    return Catalogue(group, names, mass, row_model(parameters, models, tested), models)


TESTED = "test: "  # how a catalogue's model names a propeller that flies its test table ("test: FILE.csv")


def row_model(parameters, models, tested=None):
    """Every propeller parameter of a catalogue's rows (arrays): the row's own column, else its model's value
    (``family_parameters``; none for the paper's; a tested row's measured table, ``tested`` {row: parameters}),
    else the start value."""
    tested = tested or {}
    by_model = {m: {} if m == "paper" else family_parameters(m) for m in set(models) if not m.startswith(TESTED)}
    own = [tested[k] if k in tested else by_model[m] for k, m in enumerate(models)]
    return {name: parameters[name] if name in parameters else
            np.array([o.get(name, interface.BY_NAME[name].start) for o in own])
            for name in sorted(OWN_PROPELLER, key=list(interface.BY_NAME).index)}


def _cell(group, column, text):
    """(value in the FMU's units, or in kg for the mass; None) or (None, why not) of one catalogue cell: a number,
    or a number with a unit ("13 in", "4500 mAh")."""
    text = (text or "").strip()
    try:
        value = float(text)
    except ValueError:
        value = text
    if column == "mass":
        try:
            mass = in_unit(value, "kg", "mass")
        except ValueError as exc:
            return None, str(exc)
        return (mass, None) if mass >= 0 else (None, f"mass = {text!r}: allowed >= 0 kg")
    return parameter_value(f"{group}.{column}", value)


def load_sweep(path):
    """Read and check a sweep file and its catalogues; raises SweepFileError listing every problem."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise SweepFileError(f"{path}: {exc}") from None
    kind = wrong_kind(path, data, "sweep")
    if kind:
        raise SweepFileError(kind)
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

    def kg(x):
        """A mass: a number [kg] or a string with a unit ("450 g"); None where it is neither."""
        try:
            return in_unit(x, "kg", "mass")
        except ValueError:
            return None

    def numbers(key, default, low, integer=False):
        raw = data.get(key, default)
        raw = raw if isinstance(raw, list) else [raw]
        if not integer:
            raw = [kg(x) if isinstance(x, str) else x for x in raw]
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
            frame = {int(k): float(kg(v)) for k, v in frame.items()}
        except (TypeError, ValueError):
            problems.append(f"{path}: frame_mass = {frame!r}: allowed a number [kg] or {{rotor count = kg}}")
            frame = {}
        lacking = [int(n) for n in rotor_counts if int(n) not in frame]
        if lacking:
            problems.append(f"{path}: frame_mass has no mass for rotor_count {', '.join(map(str, lacking))}")
        frame_mass = np.array([frame.get(int(n), 0.0) for n in rotor_counts])
    elif kg(frame) is not None and kg(frame) >= 0:
        frame_mass = np.full(len(rotor_counts), float(kg(frame)))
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
    # a measured table is one propeller's: another propeller flies the database model, a vehicle file's default
    base_model = DATABASE if base is None or base.propeller_model_name == "measured" else base.propeller_model_name
    for group in GROUPS:
        if group in files:
            catalogues[group] = read_catalogue(path.parent / files[group], group, problems, base_model,
                                               base.all_parameters() if base is not None else None)
        elif base is not None:  # the base vehicle's part, as one component
            mass = kg(base_mass.get(group, 0.0)) or 0.0
            params = {k: np.array([v]) for k, v in base.all_parameters().items() if k.startswith(group + ".")}
            catalogues[group] = Catalogue(group, (f"{base.key} {group}",), np.array([float(mass)]), params)
    if problems:
        raise SweepFileError("; ".join(problems))
    return Sweep(name=str(data.get("name", path.stem)), base=base, catalogues=catalogues, rotor_counts=rotor_counts,
                 payloads=payloads, frame_mass=frame_mass, path=path)


def design_values(sweep, indices):
    """FMU parameter values (arrays, FMU units) and total weights [N] of the designs at flat ``indices``."""
    idx = np.unravel_index(indices, sweep.shape)
    values = sweep.base.all_parameters()
    masses = {}
    for k, group in enumerate(GROUPS):
        catalogue = sweep.catalogues[group]
        values.update({name: column[idx[k]] for name, column in catalogue.parameters.items()})
        masses[group] = catalogue.mass[idx[k]]
    values["vehicle.rotor_count"] = n_r = sweep.rotor_counts[idx[4]]
    weight = G * (sweep.frame_mass[idx[4]] + n_r * (masses["propeller"] + masses["motor"] + masses["esc"])
                  + masses["battery"] + sweep.payloads[idx[5]])
    return values, weight, idx
