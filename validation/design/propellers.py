"""The paper's propeller model calibrated on the UIUC database: fitted per family, cross-validated, checked.

``calibrate`` fits the constants of ``propeller_data.predict`` per family on the database shipped in
``validation/data/uiuc/`` and cross-validates, leaving out one propeller at a time; ``database_report`` fits one set
of constants to every propeller the project holds (the default propeller model of a vehicle file) and
cross-validates it leaving whole families out; ``write_calibration`` writes
``validation/data/propeller_calibration.toml``, which ``propeller_data`` reads, and ``calibration_check`` holds a
fresh fit to it (docs/validation.md).
"""
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from .. import fitting
from ..readers.propeller_data import CALIBRATION, DATABASE, DIAMETER_REF, FITTED, FIXED, INCH, REACH_AXES, RPM_REF, \
    load_database, predict, propellers_of, reach_coordinates, read_calibration

BAND = (3000.0, 6000.0)  # [rpm]: the speeds a multicopter's propellers mostly turn at
MIN_PROPELLERS = 3  # a family is calibrated, and cross-validated, from this many propellers on
LEVELS = ("generic", "paper_constants", "calibrated")  # what the report compares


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


def fit(props, names=tuple(FITTED), start=None):
    """The constants ``names`` fitted to ``props`` (least squares on log C_T and log C_P); the rest nominal.

    ``start``: constants to start from (a fit of nearly the same data: a leave-one-out refit starts from its family's
    fit); by default, and for a constant it leaves out, [1]'s nominal values.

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
        x0 = np.clip([(start or {}).get(n, FITTED[n][0]) for n in free], low, high)
        result = least_squares(residuals, x0, bounds=(low, high),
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
    database, titles = load_database()
    chosen = [f for f in sorted(database) if len(database[f]) >= MIN_PROPELLERS and (families is None or f in families)]
    reports = []
    for family in chosen:
        props = database[family]
        held = {level: [] for level in LEVELS}
        names = {"paper_constants": tuple(FITTED)[:5], "calibrated": tuple(FITTED)}
        whole = {level: fit(props, n) for level, n in names.items()}  # each refit without one starts from these
        for k, left_out in enumerate(props):
            rest = props[:k] + props[k + 1:]
            fits = {"generic": {}, **{level: fit(rest, n, whole[level].constants).constants
                                      for level, n in names.items()}}
            for level, constants in fits.items():
                held[level].append(predictions(constants, [left_out]))
        reports.append(FamilyReport(family, titles.get(family, family), len(props), sum(len(p.rpm) for p in props),
                                    whole["calibrated"], {level: tuple(np.concatenate(parts) for parts in zip(*runs))
                                                 for level, runs in held.items()}))
        if progress:
            progress(family)
    return reports


def database_report():
    """The database model: one fit on every propeller of every family (``DATABASE``), and each family predicted by a
    fit on the others (leave-family-out), the generic model beside it; a FamilyReport."""
    database, _ = load_database()
    families = sorted(database)
    everything = propellers_of(DATABASE, database)
    whole = fit(everything)  # each fit without a family starts from it
    held = {"generic": [], "calibrated": []}
    for family in families:
        rest = [p for f in families if f != family for p in database[f]]
        held["generic"].append(predictions({}, database[family]))
        held["calibrated"].append(predictions(fit(rest, start=whole.constants).constants, database[family]))
    return FamilyReport(DATABASE, f"every UIUC propeller the project holds ({len(families)} families)",
                        len(everything), sum(len(p.rpm) for p in everything), whole,
                        {level: tuple(np.concatenate(parts) for parts in zip(*runs)) for level, runs in held.items()})


REACH_SHARES = (0.6, 0.7, 0.8, 0.9)  # the share of the points the reach study fits on, from either end of an axis


def reach_study(database=None):
    """How the database model's errors grow outside its data: along each of REACH_AXES and from either end, the
    model is fitted on the points up to a quantile (REACH_SHARES) and predicts the points beyond.

    Returns
    -------
    dict
        {axis: (split, distance, |C_T error|, |C_P error|)}, arrays over the predicted points: the split's number,
        the point's distance beyond the fitted points along the axis (in the log, e-folds; ``reach_coordinates``)
        and its errors |predicted / measured - 1|. Along the geometry axes only points in BAND count (the speeds
        the held-out errors are taken at), along the Reynolds axis every point beyond.
    """
    props = propellers_of(DATABASE, database)
    coordinates = [reach_coordinates(p.diameter_in * INCH, p.pitch_in * INCH, p.rpm) for p in props]
    whole = fit(props).constants  # each fit on a part starts from the fit on all
    study = {}
    for a, axis in enumerate(REACH_AXES):
        x = np.concatenate([c[a] for c in coordinates])
        rows, split = [], 0
        for share in REACH_SHARES:
            for side in (1.0, -1.0):  # fitted on the low end, predicting the high end; and the other way
                cut = np.quantile(side * x, share)
                train = _points_where(props, [side * c[a] <= cut for c in coordinates])
                test = _points_where(props, [side * c[a] > cut for c in coordinates])
                rpm, ct, pct, cp, pcp = predictions(fit(train, start=whole).constants, test)
                # each predicted point's coordinate from the points as predictions orders them, beyond the edge of
                # the fitted ones
                beyond = np.concatenate([side * reach_coordinates(p.diameter_in * INCH, p.pitch_in * INCH, p.rpm)[a]
                                         for p in test]) - (side * x[side * x <= cut]).max()
                keep = (rpm >= BAND[0]) & (rpm <= BAND[1]) if axis != "reynolds" else np.ones(len(rpm), bool)
                rows.append((np.full(keep.sum(), split), beyond[keep], np.abs(pct / ct - 1)[keep],
                             np.abs(pcp / cp - 1)[keep]))
                split += 1
        study[axis] = tuple(np.concatenate(c) for c in zip(*rows))
    return study


def _points_where(props, masks):
    """The propellers cut to the points of their masks, those with none left out."""
    return [dataclasses.replace(p, rpm=p.rpm[m], ct=p.ct[m], cp=p.cp[m]) for p, m in zip(props, masks) if m.any()]


def reach_slopes(study):
    """{axis: {"thrust": (slope, standard error), "power": (...)}}: how much the mean |error| grows per e-fold
    beyond the data, the slope of a straight line (intercept free) through the study's points; its standard error
    is clustered by split (the points of one split share one fit, so they are not independent draws)."""
    slopes = {}
    for axis, (split, d, ect, ecp) in study.items():
        x = np.column_stack([np.ones(len(d)), d])
        bread = np.linalg.inv(x.T @ x)
        slopes[axis] = {}
        for name, e in (("thrust", ect), ("power", ecp)):
            beta = bread @ x.T @ e
            residual = e - x @ beta
            meat = sum(np.outer(g, g) for g in (x[split == k].T @ residual[split == k] for k in np.unique(split)))
            slopes[axis][name] = (float(beta[1]), float(math.sqrt((bread @ meat @ bread)[1, 1])))
    return slopes


def pooled(reports, level, band=None):
    """The figures of a level over every left-out point of every family."""
    joined = tuple(np.concatenate(x) for x in zip(*(r.held_out[level] for r in reports)))
    return FamilyReport("all", "all families", sum(r.propellers for r in reports), len(joined[0]), {},
                        {level: joined}).figures(level, band)


def write_calibration(reports, reach=None, path=CALIBRATION):
    """The fitted constants per family (and of the database model, ``database_report``), as the TOML file the
    harness reads, with their standard errors and held-out errors; ``reach`` (``reach_slopes``) as the database
    model's [database.reach]."""
    lines = ["# The paper's propeller model calibrated per family on the UIUC static database (validation/data/uiuc/).",
             "# Generated by `python -m validation calibrate --write`: do not edit. C_T and C_P are [1] eq. (6) with",
             "# these constants (the others fixed at " + ", ".join(f"{k} = {v:g}" for k, v in FIXED.items()) + "),",
             f"# times (n D^2 / n_ref D_ref^2)^r with n_ref = {RPM_REF:g} rpm, D_ref = {DIAMETER_REF:g} m.",
             "# `fixed`: constants the family's data do not determine, held at [1]'s nominal value; [F.standard_error]:",
             "# each fitted constant's, from the Jacobian (nan: held at its bound); `refit_tolerance`: how far a refit's",
             "# log C_T, log C_P at the data may move (validation/fitting.py). [database]: one set of constants fitted to",
             "# every propeller of every family, the propeller model of a vehicle file that names none.", ""]
    for r in reports:
        lines += [f"[{r.family}]", f'name = "{r.name}"', f"propellers = {r.propellers}", f"points = {r.points}",
                  "fixed = [" + ", ".join(f'"{k}"' for k in r.fit.fixed) + "]",
                  f"refit_tolerance = {r.fit.tolerance!r}"]
        lines += [f"{k} = {v!r}" for k, v in r.constants.items()]
        ct, _, cp, _ = r.figures("calibrated", BAND)
        lines += [f"# held out ({'whole families left out' if r.family == DATABASE else 'one propeller at a time'}): "
                  f"mean |error| {BAND[0]:g}-{BAND[1]:g} rpm", f"held_out_thrust_error = {ct!r}",
                  f"held_out_power_error = {cp!r}"]
        lines += ["", f"[{r.family}.standard_error]"] + [f"{k} = {v!r}" for k, v in r.fit.errors.items()] + [""]
        if r.family == DATABASE and reach:
            lines += ["# how the mean |error| grows per e-fold outside the data along each axis, and its standard",
                      "# error (design/propellers.py reach_study, docs/model.md \"How far a propeller model reaches\")"]
            for axis, slopes in reach.items():
                lines += [f"[{r.family}.reach.{axis}]"] + [f"{name}_slope = {v!r}\n{name}_slope_error = {e!r}"
                                                           for name, (v, e) in slopes.items()] + [""]
    Path(path).write_text("\n".join(lines))
    return Path(path)


def reach_check(reach, path=CALIBRATION):
    """Every shipped reach slope a fresh study does not give back within its standard error, as a line each; and
    the largest difference as a fraction of the standard error."""
    shipped = read_calibration(path)[DATABASE].get("reach", {})
    problems, worst = [], 0.0
    for axis, slopes in reach.items():
        if axis not in shipped:
            problems.append(f"database.reach.{axis} is not in the shipped calibration")
            continue
        for name, (value, _) in slopes.items():
            old, error = shipped[axis][f"{name}_slope"], shipped[axis][f"{name}_slope_error"]
            worst = max(worst, abs(value - old) / error)
            if abs(value - old) > error:
                problems.append(f"database.reach.{axis}.{name}_slope: fresh {value!r}, shipped {old!r} +- {error:.3g}")
    return problems, worst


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
        props = propellers_of(r.family, database)
        _, _, fresh_ct, _, fresh_cp = predictions(r.constants, props)
        _, _, ship_ct, _, ship_cp = predictions({k: v for k, v in s.items() if k in FITTED}, props)
        moved = float(np.max(np.abs(np.log(np.concatenate([fresh_ct / ship_ct, fresh_cp / ship_cp])))))
        worst_prediction = max(worst_prediction, moved / r.fit.tolerance)
        if moved > r.fit.tolerance:
            problems.append(f"{r.family}: log C_T, C_P at the data moved by {moved:.3g}, more than the refit's "
                            f"{r.fit.tolerance:.3g}")
    return problems, worst_prediction, worst_constant

