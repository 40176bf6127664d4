"""``python -m validation uncertainty``: how sure a prediction is, over what is known of its propeller.

For the paper's propeller model the constants no catalogue gives are drawn uniformly and independently over the
ranges of [1] eq. (8), or over those of the vehicle file's ``[uncertainty]`` table (a datasheet's tolerances may go
there too); C_fd and K_0 stay fixed. For a calibrated model (the database model, the default; a family) C_T and C_P
are drawn around the model's, log-normal with the spread of its held-out errors (``propeller_spread``): how far
propellers like this one stray from the model; for a measured propeller, with its table's scatter. Outside its data
the spread widens with the distance (``propeller_spread``).
Every sample is evaluated through the one problem layer (``multicopter.problems``) on its vectorised back end
(the FMU's code), and each quantity of Problems 1-3 (and 4, where the vehicle has a frontal area) summarised by
its 5th, 50th and 95th percentiles and mean, beside the nominal value: the vehicle file as it stands, the answer
``problems`` gives through the FMU.

The band is what the model's constants leave open, not what the manufacturers' tolerances do: the
component data are taken as exact.
"""
import math
from dataclasses import dataclass

import numpy as np

from multicopter import problems

from ..batch import backend as make_backend, faster_backend
from ..readers import propeller_data
from ..readers.propeller_data import DATABASE, read_calibration

from .sweep import PROBLEM4, QUANTITIES

# [1] eq. (8): the ranges the paper gives for the constants of its propeller model.
PAPER_RANGES = {"propeller.aspect_ratio": (5.0, 8.0), "propeller.downwash_factor": (0.85, 0.95),
                "propeller.area_correction": (0.7, 0.9), "propeller.position_coefficient": (0.4, 0.7),
                "propeller.oswald_factor": (0.7, 0.9), "propeller.zero_lift_angle": (-math.pi / 36, 0.0)}
PERCENTILES = (5, 50, 95)
# [e-folds]: beyond this a propeller counts as outside its data: 0.1 % in the speed or the size, below any figure
# the band shows (a full-throttle speed that ends a table written up to it lands a few ulps past its end)
REACH_RESOLUTION = 1e-3


def ranges(vehicle):
    """The ranges to draw from: the vehicle file's [uncertainty] table, else [1] eq. (8)'s (the paper's model); for
    a calibrated model (the database model, a family) or a measured propeller without a table, none:
    ``propeller_spread`` draws."""
    if vehicle.uncertainty:
        return dict(vehicle.uncertainty)
    return {} if vehicle.propeller_model_name != "paper" else dict(PAPER_RANGES)


@dataclass(frozen=True)
class Spread:
    """The log-normal spread C_T and C_P are drawn with, and how far the propeller lies outside its data."""

    thrust: float  # sigma of log C_T [1]
    power: float  # sigma of log C_P [1]
    inside: tuple  # (thrust, power): the sigmas inside the data, before widening [1]
    distance: dict  # {axis: e-folds outside the data} (propeller_data.REACH_AXES)
    basis: str  # where the sigmas inside come from
    nearest: str  # the data it is measured against

    @property
    def widened(self):
        return any(d > 0 for d in self.distance.values())

    def line(self):
        """One line where the band is widened for the distance outside the data; "" inside."""
        if not self.widened:
            return ""
        far = ", ".join(f"{axis.replace('_', ' ')} {d:.2f}" for axis, d in self.distance.items() if d > 0)
        return (f"the propeller model works outside its data ({far} e-folds beyond {self.nearest}): the band is widened "
                f"from sigma {self.inside[0]:.3g}, {self.inside[1]:.3g} to {self.thrust:.3g}, {self.power:.3g} "
                f"(log C_T, log C_P), by how the held-out errors grow with that distance (docs/model.md)")


def propeller_spread(vehicle, rpm):
    """The Spread of a vehicle's C_T and C_P at its operating speeds ``rpm`` [rpm]; None for the paper's model.

    Inside the data, a calibrated model (the database model, a family) has the sigma of a normal error whose mean
    |.| is its held-out mean |error| (whole families left out for the database model, one propeller for a family),
    mean * sqrt(pi / 2); a measured propeller the RMS of its table's log C_T, log C_P about what the FMU flies
    between the points (a test table: its fitted line; a propeller's own static table, flown point by point: a
    quadratic in the speed, so only the points' scatter). Outside, along each of ``propeller_data.REACH_AXES``
    (the geometry for a calibrated model; the Reynolds number, i.e. the speed, for both), the mean |error| grows by
    the database model's reach slope (``[database.reach]``, ``design/propellers.reach_study``) times the distance
    in e-folds, the axes added in quadrature; a slope below zero counts as zero (the band never narrows outside).
    """
    name = vehicle.propeller_model_name
    if name == "paper":
        return None
    values = vehicle.all_parameters()
    d, h = values["propeller.diameter"], values["propeller.pitch"]
    calibration = read_calibration()
    reach = calibration[DATABASE].get("reach", {})
    here = propeller_data.reach_coordinates(d, h, rpm)
    if name == "measured":
        speed, ct, cp, degree, what = _table_points(vehicle, values)
        inside = tuple(_log_scatter(speed, c, degree) for c in (ct, cp))
        ends = np.array([speed.min(), speed.max()])  # a thrust stand's points come in the order it ran them
        span = {"reynolds": tuple(float(x) for x in propeller_data.reach_coordinates(d, h, ends)[2])}
        basis = f"the RMS of its {what}"
        nearest = f"the table's {ends[0]:.0f} to {ends[1]:.0f} rpm"
    else:
        entry = calibration[name]
        inside = tuple(entry[f"held_out_{k}_error"] * math.sqrt(math.pi / 2) for k in ("thrust", "power"))
        span = propeller_data.data_reach(name)
        basis = "the spread of the model's held-out errors"
        nearest = f"the {name} model's data; " + propeller_data.nearest_propeller(name, d, h)
    distance = {axis: x if x > REACH_RESOLUTION else 0.0
                for axis, x in propeller_data.distance_outside(span, here).items()}
    grown = [math.hypot(*(max(reach.get(axis, {}).get(f"{k}_slope", 0.0), 0.0) * x for axis, x in distance.items()))
             for k in ("thrust", "power")]
    sigma = tuple(s + g * math.sqrt(math.pi / 2) for s, g in zip(inside, grown))
    return Spread(sigma[0], sigma[1], inside, distance, basis, nearest)


def _table_points(vehicle, v):
    """(speed [rpm], C_T, C_P, degree, what) of a measured propeller's table: a test table's own points (its FMU
    table is the fitted line, degree 1), else the FMU's table in the vehicle's FMU parameters ``v`` (flown point by
    point, degree 2)."""
    fit = vehicle.propulsion_test.get("fit")
    if fit:
        t = fit["table"]
        return (np.asarray(t["rpm"], float), np.asarray(t["C_T"], float), np.asarray(t["C_P"], float), 1,
                "test table's points about its fitted line")
    k = range(1, int(v["propeller.table_points"]) + 1)
    rows = np.array([[v[f"propeller.table[{i}].{c}"] for c in ("speed", "thrust_coefficient", "power_coefficient")]
                     for i in k])
    return rows[:, 0], rows[:, 1], rows[:, 2], 2, "table's points about a quadratic in the speed (their scatter)"


def _log_scatter(speed, c, degree):
    """The RMS of log c about a least-squares polynomial of ``degree`` in the speed, with the degrees of freedom
    the polynomial takes; 0 where the points are too few to tell."""
    free = len(speed) - (degree + 1)
    if free <= 0:
        return 0.0
    fitted = np.polynomial.Polynomial.fit(speed, c, degree)(speed)
    return float(np.sqrt(np.sum(np.log(c / fitted) ** 2) / free))


def _held_out_draws(values, spread, samples, rng):
    """The FMU parameters that scale C_T by exp(a) and C_P by exp(b), a and b normal with the spread: a measured
    table's coefficients scaled point by point; for [1] eq. (6), C_T and C_M are both proportional to the area
    correction, and C_d = C_fd + k / e scales with C_fd and 1 / e together."""
    a, b = rng.normal(0.0, spread.thrust, samples), rng.normal(0.0, spread.power, samples)
    if values["propeller.table_points"] > 0:
        k = range(1, int(values["propeller.table_points"]) + 1)
        return {**{f"propeller.table[{i}].thrust_coefficient": values[f"propeller.table[{i}].thrust_coefficient"]
                   * np.exp(a) for i in k},
                **{f"propeller.table[{i}].power_coefficient": values[f"propeller.table[{i}].power_coefficient"]
                   * np.exp(b) for i in k}}
    s = np.exp(b - a)
    return {"propeller.area_correction": values["propeller.area_correction"] * np.exp(a),
            "propeller.zero_lift_drag": values["propeller.zero_lift_drag"] * s,
            "propeller.oswald_factor": values["propeller.oswald_factor"] / s}


def band(vehicle, samples, seed=0, head_wind=0.0, backend=None):
    """Problems 1-3 (and 4 in ``head_wind`` [m/s], with a frontal area) over ``samples`` draws of the propeller
    constants.

    Returns
    -------
    (dict, dict, dict, Spread or None)
        {quantity: {"p5", "p50", "p95", "mean", "nominal", "nominal_percentile"}}, the samples {quantity: array},
        the ranges drawn from, and the log-normal spread drawn with (``propeller_spread`` at the nominal hover and
        full-throttle speeds). Percentiles and means leave out the draws where a quantity has no value (nan).
        ``backend`` names what evaluates them (``batch.BACKENDS``); by default the faster for the vehicle
        (``batch.faster_backend``): the native chain where the hover is flown to the reserve, else the vectorised
        Python model.
    """
    drawn = ranges(vehicle)
    rng = np.random.default_rng(seed)
    values = vehicle.all_parameters()
    backend = backend or faster_backend(values)
    problem4 = "vehicle.frontal_area" in vehicle.parameters
    nominal = problems.all_problems(make_backend(backend, values), vehicle.weight, problem4, head_wind)
    spread = None if vehicle.uncertainty else propeller_spread(
        vehicle, [float(nominal[k]) for k in ("hover_motor_speed", "full_throttle_motor_speed")])
    if spread:
        values.update(_held_out_draws(values, spread, samples, rng))
    values.update({name: rng.uniform(low, high, samples) for name, (low, high) in drawn.items()})
    result = problems.all_problems(make_backend(backend, values), np.full(samples, vehicle.weight), problem4,
                                   head_wind)
    summary, draws = {}, {}
    for name in {**QUANTITIES, **(PROBLEM4 if problem4 else {})}:
        x = np.asarray(np.broadcast_to(result[name], (samples,)), dtype=float)
        draws[name] = x
        good = x[np.isfinite(x)]
        stats = dict(zip((f"p{p}" for p in PERCENTILES), np.percentile(good, PERCENTILES))) if good.size else \
            {f"p{p}": math.nan for p in PERCENTILES}
        at = float(nominal[name])
        summary[name] = {k: float(v) for k, v in stats.items()} | {
            "mean": float(good.mean()) if good.size else math.nan, "nominal": at,
            # the share of draws below the nominal, ties counted half: where the answer sits in its band
            "nominal_percentile": float(100 * (np.mean(good < at) + 0.5 * np.mean(good == at))) if good.size
            else math.nan}
    return summary, draws, drawn, spread


def nominal_position(vehicle, drawn):
    """Why the nominal sits where it does in its band: each drawn constant's nominal value and where it lies in the
    range drawn (0: the low end, 1: the high end), {name: (value, position)}."""
    values = vehicle.all_parameters()
    return {name: (values[name], (values[name] - low) / (high - low) if high > low else 0.5)
            for name, (low, high) in drawn.items()}


def histogram_plot(vehicle, draws, summary, path):
    """A histogram of each quantity over the draws, the nominal value and the 5-95 % band marked; the PNG."""
    from ..plots import plt, save

    names = list(draws)
    cols = 4
    fig, axes = plt.subplots(math.ceil(len(names) / cols), cols, figsize=(14, 2.6 * math.ceil(len(names) / cols)))
    for ax, name in zip(axes.flat, names):
        x = draws[name][np.isfinite(draws[name])]
        ax.hist(x, bins=40, color="0.6")
        s = summary[name]
        ax.axvline(s["nominal"], color="C3", label="nominal")
        ax.axvspan(s["p5"], s["p95"], color="C0", alpha=0.15, label="5-95 %")
        ax.set_title(f"{name} [{ {**QUANTITIES, **PROBLEM4}[name]}]", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"{vehicle.name}: {len(next(iter(draws.values())))} draws of the propeller constants", fontsize=10)
    return save(fig, path)
