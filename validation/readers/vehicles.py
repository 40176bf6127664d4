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
Problem 4 needs it.

One piece: the vehicle file's form, read and checked, and the SSP parameter set written from it.
"""
import difflib
import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from multicopter import interface

from .propeller_data import DATABASE, PropellerDataError, family_parameters, read_calibration, read_static, \
    table_parameters
from ..units import NUMBER, in_unit

VEHICLES = Path(__file__).resolve().parent.parent / "vehicles"
# Each component table's keys: the FMU parameter names below that prefix.
KEYS = {}
for _v in interface.PARAMETERS:
    _section, _key = _v.name.split(".", 1)
    KEYS.setdefault(_section, []).append(_key)
SECTIONS = tuple(KEYS)
TOP_LEVEL = ("name", "source", "weight", "fitted", "standard_error", "uncertainty")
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
        """A copy with some FMU parameters replaced."""
        return replace(self, parameters={**self.parameters, **overrides})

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

    def start_values(self, *settings, **inputs):
        """FMU start values: the file's parameters, then each settings dict, the weight, then ``inputs``."""
        merged = dict(self.parameters)
        for s in settings:
            merged.update(s)
        return {**merged, "weight": self.weight, **inputs}


def unknown_key(section, key):
    """None if ``[section] key`` names an FMU parameter, else a message with the keys allowed there."""
    allowed = KEYS.get(section, ())
    if key in allowed:
        return None
    close = difflib.get_close_matches(key, allowed, n=1)
    return (f"[{section}] {key}: no such parameter; allowed in [{section}]: {', '.join(allowed)}"
            + (f" (did you mean {close[0]}?)" if close else ""))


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


def load_vehicle(name_or_path):
    """Read a vehicle file; raises VehicleFileError naming the file and the field."""
    path = vehicle_path(name_or_path)
    if not path.exists():
        shipped = ", ".join(sorted(q.stem for q in VEHICLES.glob("*.toml")))
        raise VehicleFileError(f"{name_or_path}: no such vehicle file, nor a shipped vehicle (shipped: {shipped})")
    if path.is_dir():
        raise VehicleFileError(f"{path}: a folder, not a vehicle file")
    return vehicle_from_dict(read_toml(path, VehicleFileError), path)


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
    for key, value in data.items():
        if key in TOP_LEVEL:
            continue
        if key not in SECTIONS or not isinstance(value, dict):
            close = difflib.get_close_matches(key, SECTIONS + TOP_LEVEL, n=1)
            problems.append(f"[{key}] is not a component table: allowed {', '.join(SECTIONS)}, and the keys "
                            f"{', '.join(TOP_LEVEL)}" + (f" (did you mean {close[0]}?)" if close else ""))
            continue
        for name, v in value.items():
            converted, problem = parameter_value(f"{key}.{name}", v)
            given.add(f"{key}.{name}")
            problem = problem or impossible(f"{key}.{name}", converted, v)
            if problem:
                problems.append(problem)
            else:
                parameters[f"{key}.{name}"] = converted
                warnings.append(implausible(f"{key}.{name}", converted, v))
    # a spec the file gives in a form refused above is not missing: its problem says what is wrong with it
    missing = [n for n in REQUIRED if n not in given] + (["weight"] if weight is None else [])
    if missing:
        problems.insert(0, f"missing manufacturer spec{'s' if len(missing) > 1 else ''}: "
                           + ", ".join(f"[{n.split('.')[0]}] {n.split('.', 1)[1]}" if "." in n else n for n in missing))
    uncertainty = _uncertainty(data.get("uncertainty", {}), problems)
    clash = sorted(set(table) & set(parameters))
    if clash:
        problems.append(f"[propeller] data and {', '.join(clash)}: give the measured table one way")
    parameters.update(table)
    model, model_values, model_source = _propeller_model(model, given, bool(table), problems)
    parameters = {**model_values, **parameters}  # what the file gives (a fitted C_P) over the model's
    source = source or model_source
    defaults = {n: interface.BY_NAME[n].start for n in MAY_DEFAULT if n not in parameters}
    problems += battery_problems(parameters, defaults)
    if problems:
        raise VehicleFileError(f"{where}: " + "; ".join(problems))
    return Vehicle(name=str(data.get("name", Path(str(where)).stem)), weight=float(weight),
                   parameters=parameters, source=str(data.get("source", "")),
                   fitted=dict(data.get("fitted", {})),
                   standard_errors={k: float(v) for k, v in data.get("standard_error", {}).items()}, path=Path(path) if path else None, uncertainty=uncertainty,
                   propeller_source=source, defaults=defaults, warnings=tuple(w for w in warnings if w),
                   propeller_model_name=model, model_values=model_values)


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
            problems.append(f"[propeller] model = {model!r} and data: give the propeller one way")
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
    entry = known[model]
    source = (f"database-calibrated (one set of constants for {entry['propellers']} UIUC propellers; whole families "
              f"left out, {100 * entry['held_out_thrust_error']:.0f} % in C_T and "
              f"{100 * entry['held_out_power_error']:.0f} % in C_P, 3000-6000 rpm)") if model == DATABASE else \
        f"calibrated family {model}"
    return model, family_parameters(model), source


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


# SSP 1.0's namespaces (validation/system.py writes the SSD with them too)
SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"


def write_ssv(vehicle, path, values=None, with_weight=True):
    """The vehicle as an SSP 1.0 parameter set (.ssv): every FMU parameter and the weight input's start value
    (``with_weight``: the rotor-level FMU has no weight), by FMU name, each Real with its unit (defined in the file's
    Units, as interface.UNITS has them); ``values`` (FMU name -> value: a problem's settings and inputs) replace or add
    to them."""
    from xml.etree import ElementTree as ET

    ET.register_namespace("ssv", SSV)
    ET.register_namespace("ssc", SSC)
    root = ET.Element(f"{{{SSV}}}ParameterSet", version="1.0", name=vehicle.key)
    parameters = ET.SubElement(root, f"{{{SSV}}}Parameters")
    used = []
    weight = {"weight": vehicle.weight} if with_weight else {}
    for name, value in {**vehicle.all_parameters(), **weight, **(values or {})}.items():
        var = interface.BY_NAME[name]
        entry = ET.SubElement(ET.SubElement(parameters, f"{{{SSV}}}Parameter", name=name), f"{{{SSV}}}{var.type}")
        if var.type == "Boolean":
            entry.set("value", str(bool(value)).lower())
        elif var.type == "Integer":
            entry.set("value", str(int(value)))
        else:
            entry.set("value", repr(float(value)))
            if var.unit:
                entry.set("unit", var.unit)
                used.append(var.unit)
    units = ET.SubElement(root, f"{{{SSV}}}Units")
    for unit in dict.fromkeys(used):
        base = dict(interface.UNITS[unit])
        ET.SubElement(ET.SubElement(units, f"{{{SSC}}}Unit", name=unit), f"{{{SSC}}}BaseUnit",
                      {k: repr(float(v)) if k in ("factor", "offset") else str(v) for k, v in base.items()})
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(root).write(path, encoding="UTF-8", xml_declaration=True)
    return path
