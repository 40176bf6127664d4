"""Vehicle files: a multicopter's component specs as FMU parameters, in TOML.

A vehicle file has top-level ``name``, ``source``, ``weight`` (total weight G,
[N]) and optionally ``fitted`` (FMU parameter name -> how it was fitted), and
one table per component whose keys are the FMU parameter names below that
prefix, in the FMU's units::

    weight = 14.7
    [propeller]
    diameter = 0.254   # [m]
"""
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

VEHICLES = Path(__file__).resolve().parent / "vehicles"
SECTIONS = ("environment", "vehicle", "propeller", "motor", "esc", "battery")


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
    path: Path = None

    @property
    def key(self):
        """The file's stem, e.g. 'table2'."""
        return self.path.stem if self.path else self.name

    def with_parameters(self, **overrides):
        """A copy with some FMU parameters replaced."""
        return Vehicle(self.name, self.weight, {**self.parameters, **overrides}, self.source,
                       self.fitted, self.path)


def vehicle_path(name_or_path):
    """A shipped vehicle by stem ('table2') or any file path."""
    p = Path(name_or_path)
    if p.suffix != ".toml":
        p = VEHICLES / f"{name_or_path}.toml"
    return p


def read_toml(path, error=ValueError):
    """A TOML file's content; ``error`` naming the file if it cannot be read or parsed."""
    try:
        return tomllib.loads(Path(path).read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise error(f"{path}: {exc}") from None


def load_vehicle(name_or_path):
    """Read a vehicle file; raises VehicleFileError naming the file and the field."""
    path = vehicle_path(name_or_path)
    return vehicle_from_dict(read_toml(path, VehicleFileError), path)


def vehicle_from_dict(data, path=None):
    """A Vehicle from the parsed content of a vehicle file."""
    where = path or "vehicle"
    problems = []
    weight = data.get("weight")
    if not isinstance(weight, (int, float)) or isinstance(weight, bool) or not weight > 0:
        problems.append(f"weight = {weight!r}: a number of newtons > 0 is required")
    parameters = {}
    for key, value in data.items():
        if key in ("name", "source", "weight", "fitted"):
            continue
        if key not in SECTIONS or not isinstance(value, dict):
            problems.append(f"[{key}] is not a component table: allowed {', '.join(SECTIONS)}")
            continue
        for name, v in value.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                if not isinstance(v, bool):
                    problems.append(f"[{key}] {name} = {v!r}: a number is required")
                    continue
            parameters[f"{key}.{name}"] = v
    if problems:
        raise VehicleFileError(f"{where}: " + "; ".join(problems))
    return Vehicle(name=str(data.get("name", Path(str(where)).stem)), weight=float(weight),
                   parameters=parameters, source=str(data.get("source", "")),
                   fitted=dict(data.get("fitted", {})), path=Path(path) if path else None)


def shipped_vehicles():
    """Every vehicle file shipped in validation/vehicles, by stem."""
    return {p.stem: load_vehicle(p) for p in sorted(VEHICLES.glob("*.toml"))}
