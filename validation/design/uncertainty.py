"""``python -m validation uncertainty``: how sure a prediction is, over what is known of its propeller.

For the paper's propeller model the constants no catalogue gives are drawn uniformly and independently over the
ranges of [1] eq. (8), or over those of the vehicle file's ``[uncertainty]`` table (a datasheet's tolerances may go
there too); C_fd and K_0 stay fixed. For a calibrated model (the database model, the default; a family) C_T and C_P
are drawn around the model's, log-normal with the spread of its held-out errors (``held_out_spread``): how far
propellers like this one stray from the model.
Every sample is evaluated through the one problem layer (``multicopter.problems``) on its vectorised back end
(the FMU's code), and each quantity of Problems 1-3 (and 4, where the vehicle has a frontal area) summarised by
its 5th, 50th and 95th percentiles and mean, beside the nominal value: the vehicle file as it stands, the answer
``problems`` gives through the FMU.

The band is what the model's constants leave open, not what the manufacturers' tolerances do: the
component data are taken as exact.
"""
import math

import numpy as np

from multicopter import problems

from ..readers.propeller_data import read_calibration

from .sweep import PROBLEM4, QUANTITIES

# [1] eq. (8): the ranges the paper gives for the constants of its propeller model.
PAPER_RANGES = {"propeller.aspect_ratio": (5.0, 8.0), "propeller.downwash_factor": (0.85, 0.95),
                "propeller.area_correction": (0.7, 0.9), "propeller.position_coefficient": (0.4, 0.7),
                "propeller.oswald_factor": (0.7, 0.9), "propeller.zero_lift_angle": (-math.pi / 36, 0.0)}
PERCENTILES = (5, 50, 95)


def ranges(vehicle):
    """The ranges to draw from: the vehicle file's [uncertainty] table, else [1] eq. (8)'s (the paper's model); for
    a calibrated model (the database model, a family) without a table, none: ``held_out_spread`` draws."""
    if vehicle.uncertainty:
        return dict(vehicle.uncertainty)
    return {} if held_out_spread(vehicle) else dict(PAPER_RANGES)


def held_out_spread(vehicle):
    """(sigma of log C_T, sigma of log C_P) of a calibrated propeller model, from its held-out mean |error| (whole
    families left out for the database model, one propeller for a family): the sigma of a normal error whose mean
    |.| that is, mean * sqrt(pi / 2); None for the paper's model and a measured table."""
    if vehicle.propeller_model_name in ("paper", "measured"):
        return None
    entry = read_calibration()[vehicle.propeller_model_name]
    return tuple(entry[f"held_out_{k}_error"] * math.sqrt(math.pi / 2) for k in ("thrust", "power"))


def _held_out_draws(values, spread, samples, rng):
    """The FMU parameters that scale C_T by exp(a) and C_P by exp(b), a and b normal with the model's spread:
    [1] eq. (6)'s C_T and C_M are both proportional to the area correction, and C_d = C_fd + k / e scales with C_fd
    and 1 / e together."""
    a, b = rng.normal(0.0, spread[0], samples), rng.normal(0.0, spread[1], samples)
    s = np.exp(b - a)
    return {"propeller.area_correction": values["propeller.area_correction"] * np.exp(a),
            "propeller.zero_lift_drag": values["propeller.zero_lift_drag"] * s,
            "propeller.oswald_factor": values["propeller.oswald_factor"] / s}


def band(vehicle, samples, seed=0, head_wind=0.0):
    """Problems 1-3 (and 4 in ``head_wind`` [m/s], with a frontal area) over ``samples`` draws of the propeller
    constants.

    Returns
    -------
    (dict, dict, dict)
        {quantity: {"p5", "p50", "p95", "mean", "nominal", "nominal_percentile"}}, the samples {quantity: array},
        and the ranges
        drawn from. Percentiles and means leave out the draws where a quantity has no value (nan).
    """
    drawn = ranges(vehicle)
    rng = np.random.default_rng(seed)
    values = vehicle.all_parameters()
    problem4 = "vehicle.frontal_area" in vehicle.parameters
    nominal = problems.all_problems(problems.Model(values), vehicle.weight, problem4, head_wind)
    spread = None if vehicle.uncertainty else held_out_spread(vehicle)
    if spread:
        values.update(_held_out_draws(values, spread, samples, rng))
    values.update({name: rng.uniform(low, high, samples) for name, (low, high) in drawn.items()})
    result = problems.all_problems(problems.Model(values), np.full(samples, vehicle.weight), problem4, head_wind)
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
    return summary, draws, drawn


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
