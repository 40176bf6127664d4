"""The paper's four problems through an FMU: the FMU back end of ``multicopter.problems``.

The problems themselves (settings, results, Problem 4's search) are defined
once, in ``multicopter.problems``; this module asks them of an FMU, through
``backend.FmuBackend``.
"""
import math

import numpy as np

from multicopter import interface, problems

from ..backend import FmuBackend
from ..fmu import DEFAULT_FMU


def _ask(question, vehicle, fmu, *args, **kwargs):
    with FmuBackend(vehicle, fmu) as backend:
        return question(backend, vehicle.weight, *args, **kwargs)


def hover(vehicle, fmu=DEFAULT_FMU):
    """Problem 1 through the FMU: ``multicopter.problems.hover``."""
    return _ask(problems.hover, vehicle, fmu)


def full_throttle(vehicle, fmu=DEFAULT_FMU):
    """Problem 2 through the FMU: ``multicopter.problems.full_throttle``."""
    return _ask(problems.full_throttle, vehicle, fmu)


def max_load_and_pitch(vehicle, fmu=DEFAULT_FMU):
    """Problem 3 through the FMU: ``multicopter.problems.max_load_and_pitch``."""
    return _ask(problems.max_load_and_pitch, vehicle, fmu)


def forward_flight(vehicle, fmu=DEFAULT_FMU, max_pitch=None, head_wind=0.0):
    """Problem 4 through the FMU over [0, theta_max] (by default Problem 3's): ``multicopter.problems``."""
    with FmuBackend(vehicle, fmu) as backend:
        if max_pitch is None:
            max_pitch = problems.max_load_and_pitch(backend, vehicle.weight)["max_pitch_rad"]
        return problems.forward_flight(backend, vehicle.weight, max_pitch, head_wind)


def all_problems(vehicle, fmu=DEFAULT_FMU, head_wind=0.0, speed=None):
    """Problems 1-3, and 4 (and the cruise at ``speed`` [m/s]) when the vehicle has a frontal area, and the
    ratings, through the FMU."""
    return _ask(problems.all_problems, vehicle, fmu, problem4="vehicle.frontal_area" in vehicle.parameters,
                head_wind=head_wind, speed=speed)


def ratings(vehicle, fmu=DEFAULT_FMU):
    """The current ratings the FMU holds for the vehicle's motor, ESC and battery."""
    with FmuBackend(vehicle, fmu) as backend:
        return problems.ratings(backend)


def throttle_sweep(vehicle, throttles, fmu=DEFAULT_FMU):
    """Motor speed [rpm], thrust of one rotor [N] and ESC current [A] at each throttle ([1] Figs. 7-8)."""
    return _ask(problems.throttle_curve, vehicle, fmu, np.asarray(throttles, dtype=float))


def flight_sweep(vehicle, pitches, fmu=DEFAULT_FMU, head_wind=0.0):
    """V(theta) [m/s] and Z(theta) [m], over the ground in a head wind [m/s], at each pitch [rad]."""
    speed, distance = _ask(problems.flight_curve, vehicle, fmu, np.asarray(pitches, dtype=float), head_wind)
    return {"speed": speed, "distance": distance}


def fit_frontal_area(vehicle, max_speed, fmu=DEFAULT_FMU):
    """The S that makes Problem 4's V_max equal a published value.

    V is proportional to S^(-1/2) ([1] eq. (37)), so one run of Problem 4
    with the file's S (or the FMU's start value) gives the fit exactly.

    Returns
    -------
    float
        S. [m2]
    """
    area = vehicle.parameters.get("vehicle.frontal_area", interface.BY_NAME["vehicle.frontal_area"].start)
    v = forward_flight(vehicle, fmu)["max_speed"]
    if not math.isfinite(v):
        raise ValueError(f"{vehicle.name}: the vehicle cannot hold its weight at the throttle of Problem 3: "
                         f"no forward flight to fit vehicle.frontal_area to")
    return area * (v / max_speed) ** 2
