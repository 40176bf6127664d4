"""Propeller data: a propeller's own static data, the UIUC database, and the paper's model calibrated per family.

The paper's propeller model (eq. (6)) makes C_T depend on the pitch ratio and blade count alone. Here

* ``read_static`` reads a propeller's own static data (the UIUC format, a
  header line ``RPM CT CP`` and rows, or a CSV with ``rpm``, ``ct``, ``cp``),
  and ``table_parameters`` turns it into the FMU's measured table
  (``propeller.table[k].*``), which both FMUs interpolate at their speed;
* ``predict`` is the paper's model with a family's constants, times a Reynolds
  factor (n D^2 / n_ref D_ref^2)^r for C_T and for C_P (C_T rises with the
  speed, and with the size): the model's own functions (``multicopter.propeller``),
  which ``family_parameters`` hands to the FMU;
* ``load_database`` reads the UIUC database shipped in ``validation/data/uiuc/``,
  ``read_calibration`` the calibration ``design/propellers.py`` fits on it.

Coefficients are the UIUC database's: T = C_T rho n^2 D^4, P = C_P rho n^3 D^5
(n in rev/s).
"""
import csv
import tomllib
from collections import Counter, defaultdict
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from multicopter import flight, interface, propeller
from multicopter.constants import RPM

DATA = Path(__file__).resolve().parent.parent / "data"
UIUC = DATA / "uiuc"
CALIBRATION = DATA / "propeller_calibration.toml"
# The database model: one set of constants fitted to every propeller of the database, in the calibration beside the
# families; the propeller model of a vehicle file that names none (readers/vehicles.py)
DATABASE = "database"
INCH = 0.0254  # [m]
RPM_REF, DIAMETER_REF = 4000.0, 10 * INCH  # the Reynolds factor is 1 at 4000 rpm on a 10 in propeller
FIXED = {"aspect_ratio": 5.0, "position_coefficient": 0.5, "lift_slope": 6.11}  # [1] eq. (8), not fitted
# The fitted constants: the paper's (eq. (8)) where they are identifiable, then the Reynolds exponents;
# start values are the paper's nominal ones, bounds physical rather than eq. (8)'s narrow ranges.
FITTED = {"downwash_factor": (0.85, 0.3, 1.5), "area_correction": (0.75, 0.1, 2.0),
          "zero_lift_angle": (0.0, -0.35, 0.2), "zero_lift_drag": (0.015, 0.0, 0.2),
          "oswald_factor": (0.83, 0.1, 2.0), "reynolds_thrust": (0.0, -1.0, 1.0), "reynolds_power": (0.0, -1.0, 1.0)}
# Tried and left out: separate exponents of the diameter beside the Reynolds factor; in leave-one-out they
# fitted the small families' noise (mean C_P error up from 10.7 % to 11.7 %).
PAPER = {k: v[0] for k, v in FITTED.items()}  # the generic model: [1]'s nominal constants, no Reynolds factor


class PropellerDataError(ValueError):
    """A propeller data file or family that cannot be used; the message names it."""


@dataclass(frozen=True)
class StaticData:
    """Static C_T and C_P of one propeller against its speed, sorted by rpm."""

    rpm: np.ndarray
    ct: np.ndarray
    cp: np.ndarray
    path: Path = None


def read_static(path):
    """A propeller's static data: the UIUC format (header ``RPM CT CP``, whitespace) or a CSV (rpm, ct, cp)."""
    path = Path(path)
    try:
        lines = [line for line in path.read_text().splitlines() if line.strip() and not line.startswith("#")]
    except OSError as exc:
        raise PropellerDataError(f"{path}: {exc}") from None
    if not lines:
        raise PropellerDataError(f"{path}: no data")
    comma = "," in lines[0]
    header = [h.strip().lower() for h in (lines[0].split(",") if comma else lines[0].split())]
    if not {"rpm", "ct", "cp"} <= set(header):
        raise PropellerDataError(f"{path}: the first line must name the columns RPM, CT and CP (found "
                                 f"{lines[0].strip()!r})")
    rows = []
    for number, line in enumerate(lines[1:], 2):
        cells = dict(zip(header, line.split(",") if comma else line.split()))
        try:
            rows.append((float(cells["rpm"]), float(cells["ct"]), float(cells["cp"])))
        except (KeyError, ValueError):
            raise PropellerDataError(f"{path}: line {number}: {line.strip()!r}: three numbers are required") from None
    data = np.array(sorted(rows))
    if len(data) < 2 or not np.all(np.diff(data[:, 0]) > 0) or not np.all(data[:, 1:] > 0):
        raise PropellerDataError(f"{path}: at least two points at distinct speeds, with C_T, C_P > 0, are required")
    if len(data) > interface.TABLE_POINTS:
        raise PropellerDataError(f"{path}: {len(data)} points: the FMU's table takes at most {interface.TABLE_POINTS} "
                                 f"(propeller.table_points); keep every other point, or the band the vehicle flies in")
    return StaticData(data[:, 0], data[:, 1], data[:, 2], path)


def table_parameters(data):
    """The FMU parameters of a measured table: propeller.table_points and propeller.table[k].speed [rpm],
    .thrust_coefficient, .power_coefficient for k = 1 .. points (the rest 0)."""
    values = {"propeller.table_points": len(data.rpm)}
    for k in range(1, interface.TABLE_POINTS + 1):
        row = (data.rpm[k - 1], data.ct[k - 1], data.cp[k - 1]) if k <= len(data.rpm) else (0.0, 0.0, 0.0)
        values.update({f"propeller.table[{k}].{name}": float(x)
                       for name, x in zip(("speed", "thrust_coefficient", "power_coefficient"), row)})
    return values


def predict(constants, diameter, pitch, blades, rpm):
    """C_T and C_P of the paper's model with ``constants``, times the Reynolds factor.

    Parameters
    ----------
    constants : dict
        The FITTED constants by name (missing ones: the paper's nominal values).
    diameter, pitch : float or array_like
        D_p, H_p. [m]
    blades : float or array_like
        B_p. [1]
    rpm : float or array_like
        Speed. [rpm]

    Returns
    -------
    (ndarray, ndarray)
        C_T ([1] eq. (6)) and C_P = 2 pi C_M ([1] eq. (6)), each times
        (n D^2 / (n_ref D_ref^2))^r, r the family's Reynolds exponent. [1]
    """
    c = {**PAPER, **constants}
    ct = propeller.thrust_coefficient(diameter, pitch, blades, FIXED["aspect_ratio"], c["downwash_factor"],
                                      c["area_correction"], FIXED["position_coefficient"], FIXED["lift_slope"],
                                      c["zero_lift_angle"])
    cd = propeller.blade_drag_coefficient(diameter, pitch, FIXED["aspect_ratio"], c["downwash_factor"],
                                          c["oswald_factor"], c["zero_lift_drag"], FIXED["lift_slope"],
                                          c["zero_lift_angle"])
    cp = 2 * np.pi * propeller.torque_coefficient(cd, blades, FIXED["aspect_ratio"], c["area_correction"],
                                                  FIXED["position_coefficient"])
    # propeller.reynolds_ratio, in rpm as the calibration was fitted: the same ratio but for the last bit (the
    # FMU's values differ from these by ~1e-16).
    reynolds = (np.asarray(rpm, dtype=float) / RPM_REF) * (np.asarray(diameter, dtype=float) / DIAMETER_REF) ** 2
    return ct * reynolds ** c["reynolds_thrust"], cp * reynolds ** c["reynolds_power"]


@dataclass(frozen=True)
class Propeller:
    """One propeller of the database, all its runs together (the points are kept as measured)."""

    family: str
    diameter_in: float
    pitch_in: float
    blades: int
    rpm: np.ndarray
    ct: np.ndarray
    cp: np.ndarray


def load_database(folder=UIUC):
    """The shipped UIUC static data: {family: [Propeller]}, and {family: readable name}."""
    points = defaultdict(list)
    with open(folder / "static.csv", newline="") as f:
        for r in csv.DictReader(f):
            key = (r["family"], float(r["diameter_in"]), float(r["pitch_in"]), int(r["blades"]))
            points[key].append((float(r["rpm"]), float(r["ct"]), float(r["cp"])))
    families = defaultdict(list)
    for (family, d, h, b), rows in sorted(points.items()):
        a = np.array(rows)
        families[family].append(Propeller(family, d, h, b, a[:, 0], a[:, 1], a[:, 2]))
    names = defaultdict(Counter)
    with open(folder / "props.csv", newline="") as f:
        for r in csv.DictReader(f):
            names[r["family"]][r["manufacturer_series"].replace(" > ", " ").replace("_", " ")] += 1
    return dict(families), {k: v.most_common(1)[0][0] for k, v in names.items()}



def propellers_of(family, database=None):
    """The database's propellers of a family; every propeller of every family for DATABASE. ``database``: the
    ``load_database()`` already read."""
    database = database or load_database()[0]
    return [p for f in sorted(database) for p in database[f]] if family == DATABASE else database[family]


def read_calibration(path=CALIBRATION):
    """{family: {"name", constants...}} of the shipped calibration."""
    return tomllib.loads(Path(path).read_text())


def family_constants(family, path=CALIBRATION):
    """The calibrated constants of a family; PropellerDataError listing the known ones otherwise."""
    known = read_calibration(path)
    if family not in known:
        listed = ", ".join(f"{k} ({v['name']})" for k, v in sorted(known.items()))
        raise PropellerDataError(f"propeller family {family!r} is not calibrated: known families are {listed}")
    return {k: v for k, v in known[family].items() if k in FITTED}


def family_parameters(family, path=CALIBRATION):
    """The FMU parameters of a calibrated family: [1] eq. (6) with its constants, the Reynolds factor, and the
    speeds of its data (beyond them the FMU flags ``propeller_extrapolated``)."""
    constants = family_constants(family, path)
    low, high = _family_rpm_span(family)
    values = {f"propeller.{k}": v for k, v in FIXED.items()}
    values.update({f"propeller.{k}": v for k, v in constants.items() if not k.startswith("reynolds_")})
    values.update({"propeller.reynolds_thrust_exponent": constants["reynolds_thrust"],
                   "propeller.reynolds_power_exponent": constants["reynolds_power"],
                   "propeller.reynolds_reference_speed": RPM_REF, "propeller.reynolds_reference_diameter": DIAMETER_REF,
                   "propeller.data_speed_min": low, "propeller.data_speed_max": high,
                   "propeller.thrust_coefficient": 0.0, "propeller.power_coefficient": 0.0,
                   "propeller.table_points": 0})
    return values


@lru_cache(maxsize=None)  # of the shipped data: the same for every vehicle file that flies the model
def geometry_span(family):
    """The diameters [in] and pitch ratios H/D of a calibrated model's propellers (DATABASE: every one), and the
    propellers as (family, diameter [in], pitch [in])."""
    props = propellers_of(family)
    d = np.array([p.diameter_in for p in props])
    ratio = np.array([p.pitch_in / p.diameter_in for p in props])
    return (float(d.min()), float(d.max())), (float(ratio.min()), float(ratio.max())), \
        tuple((p.family, p.diameter_in, p.pitch_in) for p in props)


def outside_data(family, diameter, pitch):
    """One line where a propeller [m] lies outside a calibrated model's data (its diameters or pitch ratios), naming
    the nearest propeller of that data; None inside. The model's coefficients are then extrapolated."""
    (d_low, d_high), (r_low, r_high), props = geometry_span(family)
    d, ratio = diameter / INCH, pitch / diameter
    outside = [f"diameter {d:.3g} in (its {d_low:g} to {d_high:g} in)" for _ in [0] if not d_low <= d <= d_high] + \
        [f"pitch ratio {ratio:.2f} (its {r_low:.2f} to {r_high:.2f})" for _ in [0] if not r_low <= ratio <= r_high]
    if not outside:
        return None
    return (f"the propeller lies outside the data of the {family} propeller model: {' and '.join(outside)}; its "
            f"C_T and C_P are extrapolated ({nearest_propeller(family, diameter, pitch)})")


def nearest_propeller(family, diameter, pitch):
    """"nearest in the data: F D x H in", the propeller of a calibrated model's data nearest to one of diameter
    and pitch [m], in the log of the diameter and of the pitch ratio (``reach_coordinates``)."""
    d, ratio = diameter / INCH, pitch / diameter
    nearest = min(geometry_span(family)[2], key=lambda p: np.log(p[1] / d) ** 2 + np.log(p[2] / p[1] / ratio) ** 2)
    return f"nearest in the data: {nearest[0]} {nearest[1]:g} x {nearest[2]:g} in"


REACH_AXES = ("diameter", "pitch_ratio", "reynolds")  # the axes along which a propeller can lie outside data


def reach_coordinates(diameter, pitch, rpm):
    """Where a propeller at a speed lies along REACH_AXES: ln D, ln (H / D) and ln (n D^2 / n_ref D_ref^2), the
    log of the Reynolds factor's ratio (the calibrated models' ``predict``).

    Parameters
    ----------
    diameter, pitch : float or array_like
        D_p, H_p. [m]
    rpm : float or array_like
        Speed. [rpm]

    Returns
    -------
    tuple of ndarray
        The three coordinates, broadcast together. [1]
    """
    d, h, n = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (diameter, pitch, rpm)))
    return np.log(d), np.log(h / d), np.log((n / RPM_REF) * (d / DIAMETER_REF) ** 2)


@lru_cache(maxsize=None)  # of the shipped data: the same for every vehicle file that flies the model
def data_reach(family):
    """{axis: (low, high)} of a calibrated model's data along REACH_AXES: over its propellers for the geometry,
    over every measured point for the Reynolds axis."""
    props = propellers_of(family)
    coordinates = [np.concatenate(c) for c in zip(*(reach_coordinates(p.diameter_in * INCH, p.pitch_in * INCH, p.rpm)
                                                    for p in props))]
    return {axis: (float(c.min()), float(c.max())) for axis, c in zip(REACH_AXES, coordinates)}


def distance_outside(span, coordinates):
    """{axis: how far [1] (in the log, e-folds) coordinates lie outside ``span`` ({axis: (low, high)}), 0 inside};
    for each axis the farthest of its coordinates."""
    return {axis: float(np.max(np.maximum(0.0, np.maximum(np.asarray(x) - span[axis][1],
                                                          span[axis][0] - np.asarray(x)))))
            for axis, x in zip(REACH_AXES, coordinates) if axis in span}


def reynolds_outside(family, diameter, pitch, rpm):
    """One line where a propeller [m] of a calibrated model turns, at speeds ``rpm`` [rpm], at Reynolds numbers
    (n D^2) outside its data's, naming the data's span; None inside. Inside the data's diameters and speeds it can
    still be: the largest propellers were measured at the lowest speeds."""
    (low, high), here = data_reach(family)["reynolds"], reach_coordinates(diameter, pitch, rpm)[2]
    if np.all((here >= low) & (here <= high)):
        return None
    ratio = np.exp(here)
    return (f"the propeller turns at n D^2 {ratio.min():.3g} to {ratio.max():.3g} times 4000 rpm on a 10 in propeller, "
            f"outside the {np.exp(low):.3g} to {np.exp(high):.3g} of the {family} propeller model's data: its C_T and "
            f"C_P are extrapolated in the Reynolds number")


@lru_cache(maxsize=None)  # of the shipped data: the same for every vehicle file that flies the model
def _family_rpm_span(family):
    rpm = np.concatenate([p.rpm for p in propellers_of(family)])
    return float(rpm.min()), float(rpm.max())



def coefficients_at(values, rpm):
    """C_T, C_P and whether extrapolated, at speeds [rpm], as the FMU evaluates them for these FMU parameter
    values (a table from ``table_parameters``, or ``family_parameters`` with the geometry)."""
    spec = flight.propulsion({v.name: v.start for v in interface.PARAMETERS} | values)
    speed = np.asarray(rpm, dtype=float) * RPM
    ct, cm = spec.coefficients(speed)
    return (np.broadcast_to(ct, speed.shape), np.broadcast_to(2 * np.pi * cm, speed.shape),
            np.broadcast_to(spec.extrapolated(speed), speed.shape))

