"""Measured propellers: a propeller's own static data, and the paper's model calibrated on the UIUC database.

The paper's propeller model (eq. (6)) makes C_T depend on the pitch ratio and blade count alone. Here

* ``read_static`` reads a propeller's own static data (the UIUC format, a
  header line ``RPM CT CP`` and rows, or a CSV with ``rpm``, ``ct``, ``cp``),
  and ``table_parameters`` turns it into the FMU's measured table
  (``propeller.table[k].*``), which both FMUs interpolate at their speed;
* ``predict`` is the paper's model with its constants fitted per propeller
  family, times a Reynolds factor (n D^2 / n_ref D_ref^2)^r for C_T and for C_P
  (C_T rises with the speed, and with the size): the model's own functions
  (``multicopter.propeller``), which ``family_parameters`` hands to the FMU;
* ``calibrate`` fits it per family on the database shipped in
  ``validation/data/uiuc/`` and cross-validates, leaving out one propeller
  at a time.

Coefficients are the UIUC database's: T = C_T rho n^2 D^4, P = C_P rho n^3 D^5
(n in rev/s).
"""
import csv
import math
import tomllib
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from multicopter import interface, propeller
from multicopter.interface import RPM

from .. import fitting

DATA = Path(__file__).resolve().parent.parent / "data"
UIUC = DATA / "uiuc"
CALIBRATION = DATA / "propeller_calibration.toml"
INCH = 0.0254  # [m]
BAND = (3000.0, 6000.0)  # [rpm]: the speeds a multicopter's propellers mostly turn at
RPM_REF, DIAMETER_REF = 4000.0, 10 * INCH  # the Reynolds factor is 1 at 4000 rpm on a 10 in propeller
MIN_PROPELLERS = 3  # a family is calibrated, and cross-validated, from this many propellers on
FIXED = {"aspect_ratio": 5.0, "position_coefficient": 0.5, "lift_slope": 6.11}  # [1] eq. (8), not fitted
# The fitted constants: the paper's (eq. (8)) where they are identifiable, then the Reynolds exponents;
# start values are the paper's nominal ones, bounds physical rather than eq. (8)'s narrow ranges.
FITTED = {"downwash_factor": (0.85, 0.3, 1.5), "area_correction": (0.75, 0.1, 2.0),
          "zero_lift_angle": (0.0, -0.35, 0.2), "zero_lift_drag": (0.015, 0.0, 0.2),
          "oswald_factor": (0.83, 0.1, 2.0), "reynolds_thrust": (0.0, -1.0, 1.0), "reynolds_power": (0.0, -1.0, 1.0)}
# Tried and left out: separate exponents of the diameter beside the Reynolds factor; in leave-one-out they
# fitted the small families' noise (mean C_P error up from 10.7 % to 11.7 %).
PAPER = {k: v[0] for k, v in FITTED.items()}  # the generic model: [1]'s nominal constants, no Reynolds factor
LEVELS = ("generic", "paper_constants", "calibrated")  # what the report compares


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


def _stack(props):
    """(D [m], H [m], B, rpm, C_T, C_P) of every point of ``props``."""
    d = np.concatenate([np.full(len(p.rpm), p.diameter_in * INCH) for p in props])
    h = np.concatenate([np.full(len(p.rpm), p.pitch_in * INCH) for p in props])
    b = np.concatenate([np.full(len(p.rpm), float(p.blades)) for p in props])
    return d, h, b, *(np.concatenate([getattr(p, k) for p in props]) for k in ("rpm", "ct", "cp"))


FTOL = 1e-12  # the least squares' tolerances (ftol, xtol, gtol): refit_tolerance follows from ftol
# Which of the constants along a direction the data cannot see is held at [1]'s nominal value (PAPER): the one
# earlier here. C_T and C_P of eq. (6) are unchanged along a curve of (downwash_factor, area_correction,
# oswald_factor, zero_lift_drag): at every family's solution the column-scaled Jacobian has a singular value of
# ~1e-11 of its largest (the central differences' noise), and holding any one of the first three at [1]'s value
# leaves the cost as it is to its printed digits while holding zero_lift_angle or zero_lift_drag raises it. The
# downwash factor goes first.
FIX_ORDER = ("downwash_factor", "oswald_factor", "area_correction", "zero_lift_drag", "zero_lift_angle",
             "reynolds_power", "reynolds_thrust")


@dataclass(frozen=True)
class Fit:
    """A family's constants fitted to its propellers, with what the data say of them (``validation.fitting``)."""

    constants: dict  # the fitted constants by name; one held at a bound is the bound
    errors: dict  # their standard errors (nan for one held at a bound)
    fixed: tuple  # the constants the data do not determine, held at [1]'s nominal value (PAPER) and not in constants
    tolerance: float  # refit_tolerance: how far a refit's log C_T, log C_P at the data may move [1]


def fit(props, names=tuple(FITTED)):
    """The constants ``names`` fitted to ``props`` (least squares on log C_T and log C_P); the rest nominal.

    A constant the data do not determine (``fitting.undetermined``: its standard error at least its size, or along
    a direction the data cannot see, FIX_ORDER) is held at [1]'s nominal value and the rest fitted again, the least
    determined first (ties by FIX_ORDER), until every constant left is determined. The Jacobian is by central
    differences, so that the directions the data cannot see stand well apart (~1e-11) from the weakest they can
    (~1e-2) and ``fitting.DEGENERATE`` between them.

    Returns
    -------
    Fit
    """
    d, h, b, rpm, ct, cp = _stack(props)
    free, fixed = list(names), []

    def residuals(x):
        pct, pcp = predict(dict(zip(free, x)), d, h, b, rpm)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.concatenate([np.log(np.maximum(pct, 1e-6) / ct), np.log(np.maximum(pcp, 1e-6) / cp)])

    while True:
        low, high = (np.array([FITTED[n][k] for n in free]) for k in (1, 2))
        result = least_squares(residuals, np.array([FITTED[n][0] for n in free]), bounds=(low, high),
                               x_scale="jac", xtol=FTOL, ftol=FTOL, gtol=FTOL, jac="3-point")
        errors = fitting.standard_errors(result)
        loose = np.flatnonzero(fitting.undetermined(result.x, errors))
        if not len(loose):
            break
        with np.errstate(divide="ignore"):
            ratio = errors / np.abs(result.x)
        worst = max(loose, key=lambda i: (ratio[i], -FIX_ORDER.index(free[i])))
        fixed.append(free.pop(worst))
    # a constant held at a bound is the bound (the optimiser stops a hair inside it, wherever the arithmetic puts it)
    x = np.where(result.active_mask < 0, low, np.where(result.active_mask > 0, high, result.x))
    return Fit({n: float(v) for n, v in zip(free, x)}, {n: float(e) for n, e in zip(free, errors)},
               tuple(sorted(fixed, key=tuple(FITTED).index)), fitting.refit_tolerance(result, FTOL))


def predictions(constants, props):
    """(rpm, measured C_T, predicted C_T, measured C_P, predicted C_P) on every point of ``props``."""
    d, h, b, rpm, ct, cp = _stack(props)
    pct, pcp = predict(constants, d, h, b, rpm)
    return rpm, ct, pct, cp, pcp


@dataclass(frozen=True)
class FamilyReport:
    """Leave-one-out errors of one family: {level: (rpm, C_T errors, C_P errors)} over the left-out points."""

    family: str
    name: str
    propellers: int
    points: int
    fit: Fit  # on the whole family
    held_out: dict  # level -> predictions() of each propeller by a fit without it, joined

    @property
    def constants(self):
        return self.fit.constants

    def figures(self, level, band=None):
        """(mean |C_T error|, worst, mean |C_P error|, worst) of a level, in the rpm band or over all points;
        an error is |predicted / measured - 1|."""
        rpm, ct, pct, cp, pcp = self.held_out[level]
        ect, ecp = np.abs(pct / ct - 1), np.abs(pcp / cp - 1)
        keep = np.ones(len(rpm), bool) if band is None else (rpm >= band[0]) & (rpm <= band[1])
        if not keep.any():
            return (math.nan,) * 4
        return float(ect[keep].mean()), float(ect[keep].max()), float(ecp[keep].mean()), float(ecp[keep].max())


def calibrate(families=None, progress=None):
    """Fit and cross-validate every family with at least MIN_PROPELLERS propellers.

    Parameters
    ----------
    families : iterable of str, optional
        Only these families (by default all that qualify).

    Returns
    -------
    list of FamilyReport
    """
    database, names = load_database()
    chosen = [f for f in sorted(database) if len(database[f]) >= MIN_PROPELLERS and (families is None or f in families)]
    reports = []
    for family in chosen:
        props = database[family]
        held = {level: [] for level in LEVELS}
        for k, left_out in enumerate(props):
            rest = props[:k] + props[k + 1:]
            fits = {"generic": {}, "paper_constants": fit(rest, tuple(FITTED)[:5]).constants,
                    "calibrated": fit(rest).constants}
            for level, constants in fits.items():
                held[level].append(predictions(constants, [left_out]))
        reports.append(FamilyReport(family, names.get(family, family), len(props), sum(len(p.rpm) for p in props),
                                    fit(props), {level: tuple(np.concatenate(parts) for parts in zip(*runs))
                                                 for level, runs in held.items()}))
        if progress:
            progress(family)
    return reports


def pooled(reports, level, band=None):
    """The figures of a level over every left-out point of every family."""
    joined = tuple(np.concatenate(x) for x in zip(*(r.held_out[level] for r in reports)))
    return FamilyReport("all", "all families", sum(r.propellers for r in reports), len(joined[0]), {},
                        {level: joined}).figures(level, band)


def write_calibration(reports, path=CALIBRATION):
    """The fitted constants per family, as the TOML file the harness reads, with their standard errors."""
    lines = ["# The paper's propeller model calibrated per family on the UIUC static database (validation/data/uiuc/).",
             "# Generated by `python -m validation calibrate --write`: do not edit. C_T and C_P are [1] eq. (6) with",
             "# these constants (the others fixed at " + ", ".join(f"{k} = {v:g}" for k, v in FIXED.items()) + "),",
             f"# times (n D^2 / n_ref D_ref^2)^r with n_ref = {RPM_REF:g} rpm, D_ref = {DIAMETER_REF:g} m.",
             "# `fixed`: constants the family's data do not determine, held at [1]'s nominal value; [F.standard_error]:",
             "# each fitted constant's, from the Jacobian (nan: held at its bound); `refit_tolerance`: how far a refit's",
             "# log C_T, log C_P at the data may move (validation/fitting.py).", ""]
    for r in reports:
        lines += [f"[{r.family}]", f'name = "{r.name}"', f"propellers = {r.propellers}", f"points = {r.points}",
                  "fixed = [" + ", ".join(f'"{k}"' for k in r.fit.fixed) + "]",
                  f"refit_tolerance = {r.fit.tolerance!r}"]
        lines += [f"{k} = {v!r}" for k, v in r.constants.items()]
        lines += ["", f"[{r.family}.standard_error]"] + [f"{k} = {v!r}" for k, v in r.fit.errors.items()] + [""]
    Path(path).write_text("\n".join(lines))
    return Path(path)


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


def _family_rpm_span(family):
    database, _ = load_database()
    rpm = np.concatenate([p.rpm for p in database[family]])
    return float(rpm.min()), float(rpm.max())


def calibration_check(reports, path=CALIBRATION):
    """How a fresh calibration compares with the shipped one, held to what the data pin down.

    A family is reproduced when the same constants are fixed, every fitted constant is within its shipped standard
    error (a constant held at a bound: the same bound), and the log C_T and log C_P it predicts at every point of
    the family's data are within the refit's tolerance of the shipped constants' (``fitting.refit_tolerance``).

    Returns
    -------
    (list of str, float, float)
        Every problem found (none: reproduced); the largest prediction difference as a fraction of its tolerance,
        and the largest constant difference as a fraction of its standard error.
    """
    shipped = read_calibration(path)
    problems = [f"family {f} is {'not in the shipped calibration' if f not in shipped else 'not fitted afresh'}"
                for f in sorted({r.family for r in reports} ^ set(shipped))]
    database, _ = load_database()
    worst_prediction = worst_constant = 0.0
    for r in reports:
        if r.family not in shipped:
            continue
        s = shipped[r.family]
        if tuple(s.get("fixed", ())) != r.fit.fixed:
            problems.append(f"{r.family}: fixed {list(r.fit.fixed)}, shipped {s.get('fixed', [])}")
        if set(r.constants) != {k for k in s if k in FITTED}:
            continue
        for k, v in r.constants.items():
            error = s["standard_error"][k]
            if math.isnan(error):
                far = 0.0 if v == s[k] else math.inf
            else:
                far = abs(v - s[k]) / error
            worst_constant = max(worst_constant, far)
            if far > 1:
                problems.append(f"{r.family}.{k}: fresh {v!r}, shipped {s[k]!r} +- {error:.3g}")
        _, _, fresh_ct, _, fresh_cp = predictions(r.constants, database[r.family])
        _, _, ship_ct, _, ship_cp = predictions({k: v for k, v in s.items() if k in FITTED}, database[r.family])
        moved = float(np.max(np.abs(np.log(np.concatenate([fresh_ct / ship_ct, fresh_cp / ship_cp])))))
        worst_prediction = max(worst_prediction, moved / r.fit.tolerance)
        if moved > r.fit.tolerance:
            problems.append(f"{r.family}: log C_T, C_P at the data moved by {moved:.3g}, more than the refit's "
                            f"{r.fit.tolerance:.3g}")
    return problems, worst_prediction, worst_constant


def coefficients_at(values, rpm):
    """C_T, C_P and whether extrapolated, at speeds [rpm], as the FMU evaluates them for these FMU parameter
    values (a table from ``table_parameters``, or ``family_parameters`` with the geometry)."""
    from multicopter import flight

    spec = flight.propulsion({v.name: v.start for v in interface.PARAMETERS} | values)
    speed = np.asarray(rpm, dtype=float) * RPM
    ct, cm = spec.coefficients(speed)
    return (np.broadcast_to(ct, speed.shape), np.broadcast_to(2 * np.pi * cm, speed.shape),
            np.broadcast_to(spec.extrapolated(speed), speed.shape))
