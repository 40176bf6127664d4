"""How well a least-squares fit's data pin down each of its constants, and what a refit of the same data is held to.

Every fit of the project (the propeller families, ``fit-vehicle``, ``fit-area``) reports each constant with its
standard error, from the Jacobian at the solution (``standard_errors``), and says which constants its data do not
determine (``undetermined``): those are fixed (held at a stated value) and the rest fitted again, so that what is
reported is what the data say and nothing that a change of linear-algebra kernel moves at will.

A fit made again on another machine is not the same to the last bit: the least squares stop where the cost no
longer falls by ``ftol`` of itself, and the last bits of the arithmetic decide where in a flat valley that is.
Two converged fits of the same data have costs within about ``ftol`` C of the minimum C = |r|^2 / 2, so their
residual vectors differ by at most sqrt(2 ftol C) = sqrt(ftol) |r| (``refit_tolerance``): what the fit predicts
at its data is held to that, and each constant to its standard error (docs/validation.md, "What the checks hold").
"""
import math

import numpy as np

# A direction of the column-scaled Jacobian whose singular value is below this fraction of the largest is one the
# data do not determine (a change along it moves the fit's cost by less than 1e-16 of a unit change of the best
# determined combination): the constants along it get an infinite standard error.
DEGENERATE = 1e-8
# A constant takes part in such a direction when its share of the singular vector is above this (numerical noise in
# the vector is ~1e-8 and below).
SHARE = 1e-3


def standard_errors(result):
    """Standard errors of the constants of a least-squares fit.

    Parameters
    ----------
    result : scipy.optimize.OptimizeResult
        What ``scipy.optimize.least_squares`` returned (``jac``, ``fun``, ``cost``, ``active_mask``).

    Returns
    -------
    ndarray
        sqrt(diag(s^2 (J^T J)^-1)) with s^2 = |r|^2 / (m - n) the residual variance, one per constant, in the
        constant's unit; inf for a constant along a direction the data do not determine (``DEGENERATE``); nan for
        one held at a bound (the bound fixes it, not the data).

    Notes
    -----
    This is the asymptotic error of independent residuals. Neighbouring points of one propeller or of one flight are
    not independent, so it is a lower bound on what the data leave open; it is the scale against which a refit on
    another machine is measured, and a constant whose error exceeds its value is not reported as determined.
    """
    jac = np.atleast_2d(np.asarray(result.jac, dtype=float))
    free = np.asarray(result.active_mask) == 0
    errors = np.full(jac.shape[1], np.nan)
    if not free.any():
        return errors
    j = jac[:, free]
    variance = 2 * float(result.cost) / max(len(result.fun) - int(free.sum()), 1)
    scale = np.linalg.norm(j, axis=0)
    dead = scale == 0  # a constant the residuals do not depend on at all
    scale = np.where(dead, 1.0, scale)
    _, s, vt = np.linalg.svd(j / scale, full_matrices=False)
    weak = s <= DEGENERATE * s[0]
    strong = vt[~weak] / s[~weak, None]
    scaled = np.sqrt(variance * np.sum(strong ** 2, axis=0)) / scale
    loose = dead | np.any(np.abs(vt[weak]) > SHARE, axis=0)
    errors[free] = np.where(loose, math.inf, scaled)
    return errors


def undetermined(values, errors):
    """Which constants the data do not determine: a standard error at least the constant's size (not even its
    sign is known, or it lies along a degenerate direction). A constant at a bound (error nan) is not among them."""
    values, errors = np.asarray(values, dtype=float), np.asarray(errors, dtype=float)
    return ~np.isnan(errors) & (errors >= np.abs(values))


def refit_tolerance(result, ftol):
    """sqrt(ftol) |r|: how far the residuals, and so the predictions at the data, of two converged fits of the same
    data may differ (module docstring), in the residuals' unit."""
    return math.sqrt(ftol) * float(np.linalg.norm(result.fun))
