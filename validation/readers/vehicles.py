"""Vehicle files: a multicopter's component specs as FMU parameters, in TOML.

A vehicle file has top-level ``name``, ``source``, ``weight`` (total weight G,
[N], or a mass: "3.68 kg") and optionally ``fitted`` (FMU parameter name -> how
it was fitted), and one table per component whose keys are the FMU parameter
names below that prefix, in the FMU's units or as a string with a unit::

    weight = "1.5 kg"
    [propeller]
    diameter = "10 in"   # or 0.254 [m]

Every manufacturer spec (``REQUIRED``) must be there: a file that leaves one
out is refused, naming every one missing. What may be left out takes the
FMU's start value, and the vehicle says so (``Vehicle.defaults``): the
paper's model constants, the conditions, the settings and I_control
(``MAY_DEFAULT``), and the cell count, which follows from the pack voltage at
3.7 V a cell; the extensions beyond the paper (a measured table, the discharge
curve's points, ...) are off unless set. ``vehicle.frontal_area`` is optional:
Problem 4 needs it, and no start value stands for it (``host_parameters``).

The parts may give their masses (``MASSES``): without ``weight`` the vehicle
flies their sum, and with it they are checked against it. A ``[rotor]`` table
gives the rotor-level FMU's own parameters (``ROTOR_KEYS``); its inertia is
estimated from the propeller where it is left out (``rotor_parameters``).

One piece: the vehicle file's form, read and checked, and the SSP parameter set written from it.
"""
import difflib
import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from multicopter import constants, interface
from multicopter.propeller import rotor_inertia

from .propeller_data import DATABASE, PropellerDataError, family_parameters, outside_data, read_calibration, \
    read_static, table_parameters
from .propulsion_test import PropulsionTestError, read_test
from .propulsion_fit import datasheet_differences, fit_table, table_density
from ..units import NUMBER, in_unit
import MulticopterRotors

VEHICLES = Path(__file__).resolve().parent.parent / "vehicles"
# Each component table's keys: the FMU parameter names below that prefix.
KEYS = {}
for _v in interface.PARAMETERS:
    _section, _key = _v.name.split(".", 1)
    KEYS.setdefault(_section, []).append(_key)
SECTIONS = tuple(KEYS)
TOP_LEVEL = ("name", "source", "weight", "fitted", "standard_error", "uncertainty", "baseline", "propulsion")
# The parts' masses [kg], which no FMU takes: summed into the take-off weight where ``weight`` is left out, as eCalc
# sums them (G = g (frame + n_r (propeller + motor + ESC) + battery): a sweep's weight, catalogues.py), and checked
# against it where it is given; the propeller's also gives the rotor's inertia (``rotor_inertia``).
MASSES = ("vehicle.frame_mass", "propeller.mass", "motor.mass", "esc.mass", "battery.mass")
MASS_KEYS = ("mass", "take_off_mass", "takeoff_mass", "total_mass")  # what a take-off mass is called elsewhere
MASS_TOLERANCE = 0.01  # relative: a weight the parts' masses miss by more is said (scales weigh to about 1 %)
# The rotor-level FMU's own parameters (MulticopterRotors), which the propulsion FMU has not: a [rotor] table's keys.
ROTOR_KEYS = ("inertia", "initial_speed", "directions")
# A lithium pack's resistance per cell times its capacity [Ohm.Ah], for the typical R_b = n_s RC / C_b the error of a
# file without battery.resistance gives: the median of the paper's six hobby packs (Tables II, VI and X, the shipped
# table2, test1, test2 and vehicle1-3: 10.4 to 21.3 mOhm.Ah a cell; tests/test_never_mislead.py recomputes it).
CELL_RESISTANCE_CHARGE = 0.0153
# What a datasheet gives and no default can stand for.
REQUIRED = ("vehicle.rotor_count", "propeller.diameter", "propeller.pitch", "propeller.blade_count", "motor.kv",
            "motor.no_load_current", "motor.no_load_voltage", "motor.resistance", "motor.max_current",
            "esc.max_current", "esc.resistance", "battery.capacity", "battery.voltage", "battery.resistance",
            "battery.max_discharge_rate")
# What may be left out, taking the FMU's start value, said in every answer: [1]'s model constants and drag
# parameters, the conditions, the settings, I_control.
MAY_DEFAULT = ("propeller.aspect_ratio", "propeller.downwash_factor", "propeller.area_correction",
               "propeller.position_coefficient", "propeller.oswald_factor", "propeller.zero_lift_drag",
               "propeller.zero_lift_angle", "propeller.lift_slope", "vehicle.drag_c1", "vehicle.drag_c2",
               "environment.altitude", "environment.temperature", "battery.reserve_fraction",
               "battery.initial_state_of_charge", "battery.discharge_curve", "vehicle.controller_current")
# What a multicopter's spec plausibly is, in the FMU's units, and the units a number outside it was likely meant in:
# a value outside is taken (the FMU's range holds what no multicopter can have) and the answer warns. The ranges
# span the hobby and the heavy-lift classes: micro propellers of 2 cm to 2 m ones, 10 kv motors for large slow
# propellers to 10 000 kv ones for small fast ones, packs of 1 to 24 cells.
PLAUSIBLE = {"propeller.diameter": (0.02, 2.0, ("in", "cm", "mm")), "propeller.pitch": (0.005, 2.0, ("in", "cm", "mm")),
             "motor.kv": (10.0, 10000.0, ("rad/s/V",)), "motor.max_current": (0.5, 400.0, ("mA",)),
             "motor.no_load_current": (0.01, 20.0, ("mA",)), "motor.no_load_voltage": (1.0, 100.0, ("mV",)),
             "motor.resistance": (0.001, 5.0, ("mOhm",)), "esc.max_current": (1.0, 500.0, ("mA",)),
             "esc.resistance": (1e-5, 0.5, ("mOhm",)), "battery.capacity": (100.0, 100000.0, ("Ah",)),
             "battery.voltage": (3.0, 105.0, ("mV",)), "battery.resistance": (1e-4, 1.0, ("mOhm",)),
             "battery.max_discharge_rate": (1.0, 200.0, ()), "vehicle.frontal_area": (1e-3, 4.0, ("cm2", "dm2"))}
# A pack's chemistry ([battery] chemistry): the discharge curve's points of one cell (V_full, V_exp, f_exp, V_nom,
# f_nom; ``multicopter.battery.cell_voltage``), where the file gives none of its own (a datasheet's full voltage,
# battery.cell_full_voltage, is taken over the chemistry's). LiPo: the FMU's defaults, fitted to a LiPo cell's
# measured curve (validation/data/lipo_cell_voltage.csv). The others are starting points for the fit of a pack's
# voltage (``logfit.fit_battery``), not measured curves: LiHV (4.35 V full) the LiPo curve 0.15 V higher; Li-ion
# (NMC, 4.2 V full, 3.6 V nominal) and LiFePO4 (3.6 V full, 3.2 V nominal) their cells' typical datasheet curves at
# 0.2 C, rounded.
CHEMISTRIES = {"LiPo": (4.173, 4.085, 0.0769, 3.462, 0.7692), "LiHV": (4.323, 4.235, 0.0769, 3.612, 0.7692),
               "Li-ion": (4.15, 4.0, 0.08, 3.35, 0.77), "LiFePO4": (3.45, 3.3, 0.08, 3.2, 0.77)}
CURVE = ("battery.cell_full_voltage", "battery.cell_exponential_voltage", "battery.cell_exponential_charge",
         "battery.cell_nominal_voltage", "battery.cell_nominal_charge")
CELL_VOLTAGE = 3.7  # [V]: a lithium cell's nominal voltage, for the cell count a pack voltage stands for
CELL_RANGE = (3.0, 4.35)  # [V]: the nominal cell voltages of lithium chemistries (LiFePO4 3.2 to LiHV 3.85)


class VehicleFileError(ValueError):
    """A vehicle file that cannot be used; the message names the file and the field."""


@dataclass(frozen=True)
class Vehicle:
    """A vehicle read from a file: FMU parameters by name and the total weight."""

    name: str
    weight: float  # [N]
    parameters: dict
    source: str = ""
    fitted: dict = field(default_factory=dict)
    standard_errors: dict = field(default_factory=dict)  # a fitted parameter's, by name (``standard_error``)
    path: Path = None
    uncertainty: dict = field(default_factory=dict)  # FMU parameter -> (low, high), for uncertainty bands
    propeller_source: str = ""  # where a speed-dependent propeller's coefficients come from, for reports
    defaults: dict = field(default_factory=dict)  # FMU parameter -> the start value taken, the file having none
    warnings: tuple = ()  # specs outside what a multicopter plausibly has (PLAUSIBLE), one line each
    propeller_model_name: str = "paper"  # [propeller] model: "paper", DATABASE or a family; "measured" for a table
    model_values: dict = field(default_factory=dict)  # the FMU parameters the propeller model set (not the file)
    masses: dict = field(default_factory=dict)  # MASSES the file gives [kg]
    chemistry: str = ""  # [battery] chemistry, a key of CHEMISTRIES ("" where the file names none)
    baseline: dict = field(default_factory=dict)  # [baseline] of a calibrated file: the fit's naive baseline
    propulsion_test: dict = field(default_factory=dict)  # [propulsion] test: its fit (propulsion_fit.fit_table), path
    rotor: dict = field(default_factory=dict)  # the rotor-level FMU's own parameters the file gives ([rotor])
    weighed: str = ""  # how the weight was summed from the parts' masses, where the file gives no weight

    @property
    def propeller_model(self):
        """Which propeller model the vehicle flies, as every answer names it: a measured table or a calibrated
        model (``propeller_source``) or [1] eq. (6) from the geometry, and a coefficient the file gives in place of
        the model's."""
        model = self.propeller_source or "[1] eq. (6) from the geometry"
        given = [c for c, k in (("C_T", "thrust"), ("C_P", "power")) if self.parameters.get(f"propeller.{k}_coefficient")]
        if self.propeller_model_name == "measured" or not given:
            return model
        if len(given) == 2:
            return "C_T and C_P as the file gives them (propeller.thrust_coefficient, power_coefficient)"
        name = "thrust" if given == ["C_T"] else "power"
        other = "C_P" if given == ["C_T"] else "C_T"
        return f"{other} of {model}, {given[0]} as the file gives it (propeller.{name}_coefficient)" \
            if not self.propeller_source else f"{model}, {given[0]} as the file gives it (propeller.{name}_coefficient)"

    @property
    def key(self):
        """The file's stem, e.g. 'table2'."""
        return self.path.stem if self.path else self.name

    def with_parameters(self, **overrides):
        """A copy with some FMU parameters replaced; what they set is no longer a default taken."""
        return replace(self, parameters={**self.parameters, **overrides},
                       defaults={k: v for k, v in self.defaults.items() if k not in overrides})

    def with_propeller_family(self, family):
        """A copy whose propeller takes the model calibrated for its family (propellers.py): FMU parameters
        (a measured table the file has is replaced)."""
        table = {v.name: v.start for v in interface.PARAMETERS if v.index is not None}
        values = family_parameters(family)
        return replace(self, parameters={**self.parameters, **table, **values},
                       propeller_source=f"calibrated family {family}", propeller_model_name=family,
                       model_values=values)

    def all_parameters(self):
        """Every FMU parameter the vehicle stands for, by name, in the FMU's units: the file's, the rest at
        their start values."""
        return {v.name: v.start for v in interface.PARAMETERS} | self.parameters

    def frontal_area_missing(self, what, whose=""):
        """None where the file gives vehicle.frontal_area, else why ``what`` cannot be flown: it is [1] eq. (37)'s,
        and no start value stands for a vehicle's own S (``whose``: how the file is named, e.g. "the base vehicle ")."""
        if "vehicle.frontal_area" in self.parameters:
            return None
        return (f"{what} flies [1] eq. (37), which needs vehicle.frontal_area: {whose}"
                f"{self.path.name if self.path else self.key} gives none ([vehicle] frontal_area, or `multicopter "
                "fit-area`)")

    def host_parameters(self):
        """The FMU parameters a host is handed (``parameters``, the .ssv): ``all_parameters`` but
        vehicle.frontal_area where the file has none, a vehicle's own spec that no start value stands for."""
        return {k: v for k, v in self.all_parameters().items()
                if k != "vehicle.frontal_area" or k in self.parameters}

    def rotor_parameters(self):
        """The rotor-level FMU's own parameters (MulticopterRotors), by name: the file's [rotor], and the rotor's
        inertia estimated (``propeller.rotor_inertia``) where it gives none; ``rotor_notes`` says which."""
        values = dict(self.rotor)
        if "rotor.inertia" not in values:
            values["rotor.inertia"] = float(rotor_inertia(self.all_parameters()["propeller.diameter"],
                                                          self.masses.get("propeller.mass")))
        return values

    def rotor_notes(self):
        """What ``rotor_parameters`` took where the file is silent, one line each."""
        notes = []
        if "rotor.inertia" not in self.rotor:
            j = self.rotor_parameters()["rotor.inertia"]
            notes.append(f"rotor.inertia = {j:.3g} kg.m2 estimated from the propeller's diameter and "
                         + ("mass ([propeller] mass)" if "propeller.mass" in self.masses else
                            "a plastic blade's mass for it (give [propeller] mass, or [rotor] inertia)")
                         + ": propeller.rotor_inertia")
        if not any(k.endswith(".direction") for k in self.rotor):
            notes.append("rotor[k].direction: the FMU's default, alternating as an X quadrotor's ([rotor] directions "
                         "to give them)")
        return notes

    def start_values(self, *settings, **inputs):
        """FMU start values: the file's parameters, then each settings dict, the weight, then ``inputs``."""
        merged = dict(self.parameters)
        for s in settings:
            merged.update(s)
        return {**merged, "weight": self.weight, **inputs}


LISTED = 8  # a table with more keys than this is named by where its keys are listed, not key by key


def unknown_key(section, key):
    """None if ``[section] key`` names an FMU parameter, else a message under 200 characters: the nearest key, and
    the keys allowed there (where they are few; else where they are listed)."""
    allowed = KEYS.get(section, ())
    if key in allowed:
        return None
    close = difflib.get_close_matches(key, allowed, n=1)
    listed = ", ".join(allowed) if len(allowed) <= LISTED else "docs/variables.md"
    return (f"[{section}] {key}: no such parameter" + (f" (did you mean {close[0]}?)" if close else "")
            + f"; allowed in [{section}]: {listed}")


def parameter_value(name, value):
    """(``value`` in the FMU's units, None) if ``name = value`` can be an FMU parameter value of a file, else
    (None, why not): an unknown name, not a number, a unit of another dimension, a count that is not whole."""
    section, _, key = name.partition(".")
    if section not in KEYS:
        close = difflib.get_close_matches(section, SECTIONS, n=1)
        return None, (f"{name}: no such parameter; parameters start with {', '.join(s + '.' for s in SECTIONS)}"
                      + (f" (did you mean {close[0]}.{key}?)" if close else ""))
    unknown = unknown_key(section, key)
    if unknown:
        return None, unknown
    var = interface.BY_NAME[name]
    if var.type == "Boolean":
        return (value, None) if isinstance(value, bool) else (None, f"[{section}] {key} = {value!r}: true or false "
                                                                    f"is required")
    try:
        value = in_unit(value, var.unit, f"[{section}] {key}")
    except ValueError as exc:
        return None, str(exc)
    if var.type == "Integer":
        if not float(value).is_integer():
            return None, f"[{section}] {key} = {value!r}: a whole number is required"
        value = int(value)
    return value, None


def parameter_problem(name, value):
    """None if ``name = value`` can be an FMU parameter value of a file, else why not."""
    return parameter_value(name, value)[1]


def implausible(name, value, given):
    """A warning if ``name = value`` (in the FMU's unit; ``given`` as the file wrote it) is outside what a
    multicopter plausibly has, naming the unit the number was likely meant in; else None."""
    if name not in PLAUSIBLE:
        return None
    low, high, _ = PLAUSIBLE[name]
    var = interface.BY_NAME[name]
    if low <= value <= high or (value == 0 and "0 = " in var.description):  # 0 = not rated: a datasheet without one
        return None
    return (f"{name} = {value:g}{var.unit_suffix} is outside what a multicopter has ({low:g} to {high:g}"
            f"{var.unit_suffix})" + _meant(name, given))


def impossible(name, value, given):
    """Why ``name = value`` is refused, if it is outside the FMU's own range (what no multicopter can have), with
    the unit the number was likely meant in; else None."""
    problem = interface.BY_NAME[name].problem(value)
    return problem + _meant(name, given) if problem else None


def _meant(name, given):
    """': did you mean "10 in"?' for the units of PLAUSIBLE in which the number ``given`` is plausible; ''."""
    if name not in PLAUSIBLE:
        return ""
    low, high, likely = PLAUSIBLE[name]
    match = re.match(rf"\s*({NUMBER})", str(given))
    if not match:
        return ""
    number = match[1]
    meant = []
    for unit in likely:
        try:
            if low <= in_unit(f"{number} {unit}", interface.BY_NAME[name].unit, name) <= high:
                meant.append(f'"{number} {unit}"')
        except ValueError:
            continue
    return f": did you mean {' or '.join(meant)}?" if meant else ""


def battery_problems(parameters, defaults):
    """The cell count and the pack voltage: a count the file has must agree with the voltage (a nominal cell
    voltage in CELL_RANGE); one it has not follows from it, and is added to ``parameters`` and ``defaults``."""
    volts = parameters.get("battery.voltage")
    if volts is None:
        return []
    if "battery.cell_count" not in parameters:
        cells = max(1, round(volts / CELL_VOLTAGE))
        parameters["battery.cell_count"] = defaults["battery.cell_count"] = cells
    cells = parameters["battery.cell_count"]
    if cells > 0 and CELL_RANGE[0] <= volts / cells <= CELL_RANGE[1]:
        return []
    return [f"battery.voltage = {volts:g} V and battery.cell_count = {cells} disagree: {volts / cells:.3g} V a cell, "
            f"allowed {CELL_RANGE[0]:g} to {CELL_RANGE[1]:g} V (a {volts:g} V pack has about "
            f"{max(1, round(volts / CELL_VOLTAGE))} cells)"]


def vehicle_path(name_or_path):
    """A file path as it is where it exists, else a shipped vehicle by stem ('table2')."""
    p = Path(name_or_path)
    if p.exists() or p.suffix == ".toml":
        return p
    return VEHICLES / f"{name_or_path}.toml"


def read_toml(path, error=ValueError):
    """A TOML file's content; ``error`` naming the file if it cannot be read or parsed."""
    try:
        return tomllib.loads(Path(path).read_text())
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise error(f"{path}: not a TOML file: {why}" if not isinstance(exc, OSError) else f"{path}: {why}") from None


def file_kind(data):
    """What a TOML file's content is by its keys: "mission", "sweep", "vehicle", or None."""
    if "segment" in data:
        return "mission"
    if "catalogues" in data or "base" in data:
        return "sweep"
    if any(isinstance(data.get(k), dict) for k in ("propeller", "motor", "esc", "battery")) or "weight" in data:
        return "vehicle"
    return None


def wrong_kind(path, data, wanted):
    """Why a file that is another kind than ``wanted`` ("vehicle", "mission", "sweep") is not taken, with the command
    it fits; None where it may be one."""
    kind = file_kind(data)
    if kind in (None, wanted):
        return None
    name = Path(path).name
    fits = {"vehicle": {"mission": f"give it as `--vehicle {name}` with a mission file (validation/missions/)",
                        "sweep": f"a sweep names it as base = \"{name}\" (validation/sweeps/quad_candidates.toml)"},
            "mission": {"vehicle": f"fly it with `multicopter mission {name}`"},
            "sweep": {"vehicle": f"run it with `multicopter sweep {name}`"}}[kind].get(wanted)
    return f"{path}: a {kind} file, not a {wanted} file" + (f": {fits}" if fits else "")


def load_vehicle(name_or_path):
    """Read a vehicle file; raises VehicleFileError naming the file and the field."""
    path = vehicle_path(name_or_path)
    if not path.exists():
        shipped = ", ".join(sorted(q.stem for q in VEHICLES.glob("*.toml")))
        raise VehicleFileError(f"{name_or_path}: no such vehicle file, nor a shipped vehicle (shipped: {shipped})")
    if path.is_dir():
        raise VehicleFileError(f"{path}: a folder, not a vehicle file")
    data = read_toml(path, VehicleFileError)
    problem = wrong_kind(path, data, "vehicle")
    if problem:
        raise VehicleFileError(problem)
    return vehicle_from_dict(data, path)


def _propeller_data(table, path, problems):
    """[propeller] data = "FILE": the FMU's table parameters of the measured static data it names (relative to
    the vehicle file), and its name; ({}, "") without one."""
    name = table.pop("data", None) if isinstance(table, dict) else None
    if name is None:
        return {}, ""
    if not isinstance(name, str):
        problems.append(f"[propeller] data = {name!r}: the path of a static data file (RPM CT CP) is required")
        return {}, ""
    try:
        data = read_static(Path(path).parent / name if path else Path(name))
    except PropellerDataError as exc:
        problems.append(f"[propeller] data: {exc}")
        return {}, ""
    return table_parameters(data), f"measured ({Path(name).name})"


def vehicle_from_dict(data, path=None):
    """A Vehicle from the parsed content of a vehicle file."""
    where = path or "vehicle"
    problems = []
    weight = data.get("weight")
    try:
        weight = in_unit(weight, "N", "weight", weight=True) if weight is not None else None
    except ValueError as exc:
        problems.append(str(exc))
        weight = 0.0
    if weight is not None and not weight > 0:
        problems.append(f"weight = {data.get('weight')!r}: a weight > 0 N (or a mass) is required")
    parameters, given, warnings = {}, set(), []
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}  # [propeller] data is taken out
    table, source = _propeller_data(data.get("propeller"), path, problems)
    model = data["propeller"].pop("model", None) if isinstance(data.get("propeller"), dict) else None
    masses = _masses(data, problems)
    rotor = _rotor(data.pop("rotor", None), problems)
    propulsion = data.pop("propulsion", None)
    chemistry = data["battery"].pop("chemistry", "") if isinstance(data.get("battery"), dict) else ""
    if chemistry and chemistry not in CHEMISTRIES:
        close = difflib.get_close_matches(str(chemistry), CHEMISTRIES, n=1)
        problems.append(f"battery.chemistry = {chemistry!r}: not a chemistry this project knows"
                        + (f" (did you mean {close[0]!r}?)" if close else "") + f"; allowed: {', '.join(CHEMISTRIES)}")
        chemistry = ""
    for key, value in data.items():
        if key in TOP_LEVEL:
            continue
        if key not in SECTIONS or not isinstance(value, dict):
            problems.append(_not_a_table(key, value))
            # a misspelled table's specs are not missing as well: its problem names it ("did you mean")
            given.update(n for n in REQUIRED if n.split(".")[0] in difflib.get_close_matches(key, SECTIONS, n=1))
            continue
        for name, v in value.items():
            converted, problem = parameter_value(f"{key}.{name}", v)
            given.add(f"{key}.{name}")
            # a misspelled spec is not missing as well: its problem names it ("did you mean")
            if name not in KEYS[key]:
                given.update(f"{key}.{c}" for c in difflib.get_close_matches(name, KEYS[key], n=1))
            problem = problem or impossible(f"{key}.{name}", converted, v)
            if problem:
                problems.append(problem)
            else:
                parameters[f"{key}.{name}"] = converted
                warnings.append(implausible(f"{key}.{name}", converted, v))
    # a spec the file gives in a form refused above is not missing: its problem says what is wrong with it
    missing = [n for n in REQUIRED if n not in given]
    weight, weighed = _weight_of_parts(weight, masses, parameters.get("vehicle.rotor_count"), missing, warnings)
    if set(data) & set(MASS_KEYS):  # a mass under another key: its problem points at weight
        missing = [n for n in missing if not n.startswith("weight")]
    if missing:
        problems.insert(0, f"missing manufacturer spec{'s' if len(missing) > 1 else ''}: "
                           + ", ".join(f"[{n.split('.')[0]}] {n.split('.', 1)[1]}" if "." in n else n for n in missing)
                           + _typical_resistance(parameters, missing))
    uncertainty = _uncertainty(data.get("uncertainty", {}), problems)
    test = _propulsion_test(propulsion, path, parameters, problems, warnings) if propulsion is not None else {}
    if test:
        if table:
            problems.append("[propeller] data and [propulsion] test: give the propeller's coefficients one way")
        table, source = test["propeller"], f"thrust-stand test ({Path(test['path']).name})"
        parameters.update(test["motor"])
    clash = sorted(set(table) & set(parameters))
    if clash:
        problems.append(f"[propeller] data and {', '.join(clash)}: give the measured table one way")
    parameters.update(table)
    model, model_values, model_source = _propeller_model(model, given, bool(table), problems)
    if model_values and "propeller.diameter" in parameters and "propeller.pitch" in parameters:
        warnings.append(outside_data(model, parameters["propeller.diameter"], parameters["propeller.pitch"]))
    parameters = {**model_values, **parameters}  # what the file gives (a fitted C_P) over the model's
    source = source or model_source
    if chemistry:
        parameters.update({n: v for n, v in zip(CURVE, CHEMISTRIES[chemistry]) if n not in parameters})
    defaults = {n: interface.BY_NAME[n].start for n in MAY_DEFAULT if n not in parameters}
    problems += battery_problems(parameters, defaults)
    if problems:
        raise VehicleFileError(f"{where}: " + "; ".join(problems))
    return Vehicle(name=str(data.get("name", Path(str(where)).stem)), weight=float(weight),
                   parameters=parameters, source=str(data.get("source", "")),
                   fitted=dict(data.get("fitted", {})),
                   standard_errors={k: float(v) for k, v in data.get("standard_error", {}).items()}, path=Path(path) if path else None, uncertainty=uncertainty,
                   propeller_source=source, defaults=defaults, warnings=tuple(w for w in warnings if w),
                   propeller_model_name=model, model_values=model_values, masses=masses, rotor=rotor,
                   weighed=weighed, chemistry=chemistry, baseline=_baseline(data.get("baseline", {}), problems),
                   propulsion_test=test)


def _propulsion_test(table, path, parameters, problems, warnings):
    """[propulsion] test = "FILE.csv": the test table (relative to the vehicle file) read and fitted
    (``propulsion_fit``): {"path", "fit", "density", "density_from", "datasheet", "propeller": the measured table's
    FMU parameters, "motor": the fitted motor constants}; {} with a problem where it cannot be used."""
    if not isinstance(table, dict) or set(table) - {"test"} or not isinstance(table.get("test"), str):
        problems.append(f"[propulsion] = {table!r}: test = \"FILE.csv\" (a thrust-stand export or a "
                        f"manufacturer's table, relative to the vehicle file) is its one key")
        return {}
    name = table["test"]
    file = Path(path).parent / name if path else Path(name)
    try:
        test, found = fit_test_file(file, parameters)
    except PropulsionTestError as exc:
        problems.append(f"[propulsion] test: {exc}")
        return {}
    warnings += found
    return test


def fit_test_file(file, parameters):
    """A test table read and fitted for a vehicle's (or a sweep's design's) FMU ``parameters`` (its diameter, air,
    ESC and datasheet): ({"path", "fit", "density", "density_from", "datasheet", "propeller": the measured table's
    FMU parameters, "motor": the fitted motor constants, "form", "voltages": the table's supply span [V] or None},
    the warnings: the datasheet's differences). Raises PropulsionTestError."""
    p = {v.name: v.start for v in interface.PARAMETERS} | parameters
    datasheet = {n: p[n] for n in ("motor.kv", "motor.resistance", "motor.no_load_current", "motor.no_load_voltage")}
    test = read_test(file)
    density, density_from = table_density(test, p["environment.altitude"], p["environment.temperature"])
    fit = fit_table(test, p["propeller.diameter"], density, p["esc.resistance"], datasheet)
    warnings = datasheet_differences(fit, datasheet)
    motor = {n: fit["constants"][n][0] for n in ("motor.kv", "motor.resistance", "motor.no_load_current")
             if n in fit["constants"]}
    propeller = {k: v for k, v in fit["parameters"].items() if k.startswith("propeller.")}  # all TABLE_POINTS
    voltages = None if test.voltage is None else (float(test.voltage.min()), float(test.voltage.max()))
    return {"path": str(file), "fit": fit, "density": density, "density_from": density_from, "datasheet": datasheet,
            "propeller": propeller, "motor": motor, "form": test.form, "voltages": voltages}, warnings


def _baseline(table, problems):
    """A calibrated file's [baseline]: ``mean_power`` [W] (with the motors on, over the fit's recordings) and
    ``recordings`` (their flights' names)."""
    if not table:
        return {}
    power, names = table.get("mean_power"), table.get("recordings", [])
    if not isinstance(power, (int, float)) or not power > 0 or not isinstance(names, list):
        problems.append(f"[baseline]: mean_power = {power!r} [W] > 0 and recordings = a list of flight names are "
                        f"required")
        return {}
    return {"mean_power": float(power), "recordings": [str(n) for n in names]}


def _not_a_table(key, value):
    """Why a top-level ``key`` of a vehicle file is refused, under 200 characters: the nearest table or key, and the
    key a mass belongs in."""
    if key in MASS_KEYS:
        shown = f'"{value}"' if isinstance(value, str) else value
        return f"{key}: not a key of a vehicle file: the take-off mass goes in weight (weight = {shown})"
    close = difflib.get_close_matches(key, SECTIONS + ("rotor",) + TOP_LEVEL, n=1)
    hint = f" (did you mean {close[0]}?)" if close else ""
    if isinstance(value, dict):
        return f"[{key}]: no such table" + (hint or f"; the tables: {', '.join(SECTIONS + ('rotor', 'uncertainty'))}")
    return f"{key}: no such key" + (hint or f"; the top-level keys: {', '.join(TOP_LEVEL)}")


def _masses(data, problems):
    """The parts' masses the file gives (MASSES) [kg], taken out of their tables."""
    masses = {}
    for name in MASSES:
        section, key = name.split(".")
        table = data.get(section)
        if not isinstance(table, dict) or key not in table:
            continue
        try:
            masses[name] = in_unit(table.pop(key), "kg", f"[{section}] {key}")
        except ValueError as exc:
            problems.append(str(exc))
            continue
        if not masses[name] >= 0:
            problems.append(f"[{section}] {key} = {masses.pop(name)!r}: allowed >= 0 kg")
    return masses


def _weight_of_parts(weight, masses, rotor_count, missing, warnings):
    """(the weight [N], how it was summed): the file's, else G = g (frame + n_r (propeller + motor + ESC) +
    battery) of the parts' masses; a mass the sum lacks is added to ``missing``, a sum that misses a given weight by
    more than MASS_TOLERANCE (or parts that weigh more than it) to ``warnings``."""
    n = rotor_count if isinstance(rotor_count, int) else None
    each = ("propeller.mass", "motor.mass", "esc.mass")
    total = (masses.get("vehicle.frame_mass", 0.0) + masses.get("battery.mass", 0.0)
             + (n or 0) * sum(masses.get(k, 0.0) for k in each))
    parts = f"frame + {n} x (propeller + motor + ESC) + battery"
    if weight is not None:
        heavier = masses and constants.G * total > weight * (1 + MASS_TOLERANCE)
        missed = len(masses) == len(MASSES) and n and abs(constants.G * total - weight) > MASS_TOLERANCE * weight
        if heavier or missed:
            warnings.append(f"weight = {weight / constants.G:.4g} kg but the parts' masses sum to {total:.4g} kg "
                            f"({parts}): the weight is flown")
        return weight, ""
    if not masses:
        missing.append("weight")
        return 0.0, ""
    lacking = [k for k in MASSES if k not in masses]
    if lacking:
        missing.append("weight (or the parts' masses: " + ", ".join(f"[{k.split('.')[0]}] {k.split('.')[1]}"
                                                                       for k in lacking) + ")")
        return 0.0, ""
    return constants.G * total, f"weight {total:.4g} kg, summed from the parts' masses: {parts}"


def _typical_resistance(parameters, missing):
    """For a file without battery.resistance: ' (battery.resistance: ... typically ...)', the pack's typical R_b
    from CELL_RESISTANCE_CHARGE where its voltage and capacity are given; ''."""
    if "battery.resistance" not in missing:
        return ""
    volts, capacity = parameters.get("battery.voltage"), parameters.get("battery.capacity")
    if not volts or not capacity:
        return f" (battery.resistance: typically {1000 * CELL_RESISTANCE_CHARGE:.3g} mOhm.Ah a cell over the capacity)"
    cells = parameters.get("battery.cell_count") or max(1, round(volts / CELL_VOLTAGE))
    typical = cells * CELL_RESISTANCE_CHARGE / (capacity / 1000)
    return (f" (rarely on a datasheet: a {cells}S {capacity:g} mAh LiPo has about {1000 * typical:.2g} mOhm, "
            f"resistance = \"{1000 * typical:.2g} mOhm\")")


def _rotor(table, problems):
    """The rotor-level FMU's own parameters of a [rotor] table: inertia [kg.m2], initial_speed [rpm] and
    directions (a list of +1 or -1, rotor 1 first)."""
    if table is None:
        return {}
    if not isinstance(table, dict):
        problems.append("[rotor] must be a table: inertia, initial_speed, directions")
        return {}
    values = {}
    for key, value in table.items():
        if key not in ROTOR_KEYS:
            close = difflib.get_close_matches(key, ROTOR_KEYS, n=1)
            problems.append(f"[rotor] {key}: no such parameter" + (f" (did you mean {close[0]}?)" if close else "")
                            + f"; allowed in [rotor]: {', '.join(ROTOR_KEYS)}")
        elif key == "directions":
            good = isinstance(value, list) and 0 < len(value) <= constants.ROTORS and all(
                d in (-1, 1) and not isinstance(d, bool) for d in value)
            if not good:
                problems.append(f"[rotor] directions = {value!r}: allowed a list of 1 (counter-clockwise seen from "
                                f"above) or -1, rotor 1 first, at most {constants.ROTORS}")
                continue
            values.update({f"rotor[{k}].direction": int(d) for k, d in enumerate(value, 1)})
        else:
            var = MulticopterRotors.BY_NAME[f"rotor.{key}"]
            try:
                x = in_unit(value, var.unit, f"[rotor] {key}")
            except ValueError as exc:
                problems.append(str(exc))
                continue
            problem = var.problem(x)
            if problem:
                problems.append(problem)
            else:
                values[var.name] = x
    return values


PAPER_CONSTANTS = tuple(n for n in MAY_DEFAULT if n.startswith("propeller."))  # [1] eq. (6)'s model constants


def _propeller_model(model, given, measured, problems):
    """([propeller] model, the FMU parameters it sets, its source text for the answers).

    ``model = "paper"`` flies [1] eq. (6) with the file's constants (the paper's nominal ones where it gives none);
    DATABASE (the default) the constants fitted to every propeller of the database; a family name that family's.
    A file that gives any of eq. (6)'s constants and no model is the paper's; a measured table (``data``) is its own
    model.
    """
    constants = sorted(n for n in PAPER_CONSTANTS if n in given)
    if measured:
        if model is not None:
            problems.append(f"[propeller] model = {model!r} and a measured table ([propeller] data or [propulsion] "
                            f"test): give the propeller one way")
        return "measured", {}, ""
    if model is None:
        model = "paper" if constants else DATABASE
    if model == "paper":
        return model, {}, ""
    known = read_calibration()
    if not isinstance(model, str) or model not in known:
        problems.append(f"[propeller] model = {model!r}: allowed \"paper\" ([1] eq. (6)), \"{DATABASE}\" (the default: "
                        f"calibrated on every propeller of the database) or a calibrated family ("
                        + ", ".join(sorted(k for k in known if k != DATABASE)) + ")")
        return "paper", {}, ""
    if constants:
        problems.append(f"[propeller] model = {model!r} and {', '.join(constants)}: the model has its own constants "
                        "(model = \"paper\" flies the file's)")
    return model, family_parameters(model), model_source(model, known)


def model_source(model, known=None):
    """How the answers name a calibrated propeller model (DATABASE or a family); '' for the paper's."""
    if model == "paper":
        return ""
    if model != DATABASE:
        return f"calibrated family {model}"
    entry = (known or read_calibration())[model]
    return (f"database-calibrated (one set of constants for {entry['propellers']} UIUC propellers; whole families "
            f"left out, {100 * entry['held_out_thrust_error']:.0f} % in C_T and "
            f"{100 * entry['held_out_power_error']:.0f} % in C_P, 3000-6000 rpm)")


def _uncertainty(table, problems):
    """The [uncertainty] table: FMU parameter names to [low, high] in the FMU's units, both in its range."""
    ranges = {}
    if not isinstance(table, dict):
        problems.append("[uncertainty] must be a table of FMU parameter names and [low, high]")
        return ranges
    for name, bounds in table.items():
        problem = parameter_problem(name, 0.0) if name not in interface.BY_NAME else None
        var = interface.BY_NAME.get(name)
        if problem or var is None or var.causality != "parameter" or var.type != "Real":
            problems.append(f"[uncertainty] {name}: not a Real FMU parameter" + (f" ({problem})" if problem else ""))
            continue
        good = (isinstance(bounds, list) and len(bounds) == 2 and all(isinstance(b, (int, float)) and
                not isinstance(b, bool) for b in bounds) and bounds[0] <= bounds[1])
        if not good or any(var.problem(float(b)) for b in bounds):
            problems.append(f"[uncertainty] {name} = {bounds!r}: allowed [low, high], low <= high, both in "
                            f"{var.allowed()}")
            continue
        ranges[name] = (float(bounds[0]), float(bounds[1]))
    return ranges


def shipped_vehicles():
    """Every vehicle file shipped in validation/vehicles, by stem."""
    return {p.stem: load_vehicle(p) for p in sorted(VEHICLES.glob("*.toml"))}
