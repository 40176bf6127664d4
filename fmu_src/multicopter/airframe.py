"""Airframe in steady level flight: thrust, drag, forward speed and distance ([1] eqs. (35)-(37), (41), App. C)."""
import numpy as np

from .constants import PITCH_MAX
from .roots import bisect


def rotor_thrust(weight, rotor_count, pitch):
    """Thrust of one rotor that holds level flight at a pitch.

    Parameters
    ----------
    weight : float or array_like
        Total weight, G. [N]
    rotor_count : float or array_like
        Number of rotors, n_r. [1]
    pitch : float or array_like
        Pitch angle, theta. [rad]

    Returns
    -------
    float or ndarray
        T = G / (n_r cos theta). [N]
    """
    return weight / (rotor_count * np.cos(pitch))  # [1] eqs. (24), (65)


def drag_coefficient(pitch, c1, c2):
    """Whole-vehicle drag coefficient C_D(theta).

    Parameters
    ----------
    pitch : float or array_like
        Pitch angle, theta. [rad]
    c1 : float or array_like
        Drag parameter C_1. [1]
    c2 : float or array_like
        Drag parameter C_2. [1]

    Returns
    -------
    float or ndarray
        C_D. [1]
    """
    return c1 * (1 - np.cos(pitch) ** 3) + c2 * (1 - np.sin(pitch) ** 3)  # [1] eq. (67)


def forward_speed(weight, pitch, density, frontal_area, c1, c2):
    """Steady forward speed at a pitch.

    Parameters
    ----------
    weight : float or array_like
        Total weight, G. [N]
    pitch : float or array_like
        Pitch angle, theta, in [0, pi/2). [rad]
    density : float or array_like
        Air density rho. [kg/m3]
    frontal_area : float or array_like
        Maximum cross-sectional area, S. [m2]
    c1 : float or array_like
        Drag parameter C_1. [1]
    c2 : float or array_like
        Drag parameter C_2. [1]

    Returns
    -------
    float or ndarray
        V. [m/s]
    """
    cd = drag_coefficient(pitch, c1, c2)
    return np.sqrt(2 * weight * np.tan(pitch) / (density * frontal_area * cd))  # [1] eq. (37)


def pitch_for_speed(speed, weight, density, frontal_area, c1, c2, high=PITCH_MAX):
    """The pitch of steady level flight at a forward speed: [1] eq. (37) solved for theta.

    Parameters
    ----------
    speed : float or array_like
        Forward speed through the air, V. [m/s]
    weight, density, frontal_area, c1, c2 :
        As ``forward_speed``. [N], [kg/m3], [m2], [1], [1]
    high : float, optional
        The largest pitch returned: a speed beyond that of ``high`` gets it. [rad]

    Returns
    -------
    float or ndarray
        theta in [0, high]; 0 for V <= 0. [rad]

    Notes
    -----
    Bisection on [0, high], 60 halvings (to the last bit of a double), where
    ``forward_speed`` rises with the pitch, as it does for any C_1, C_2 >= 0
    until C_D's growth overtakes tan theta near pi/2.
    """
    speed = np.asarray(speed, dtype=float)
    low, high = bisect(lambda pitch: forward_speed(weight, pitch, density, frontal_area, c1, c2) < speed,
                       np.zeros(speed.shape), np.full(speed.shape, float(high)))
    return np.where(speed > 0, (low + high) / 2, 0.0)


def maximum_load(total_thrust, weight):
    """Payload that a total thrust can lift beyond the weight.

    Parameters
    ----------
    total_thrust : float or array_like
        Thrust of all rotors, n_r T. [N]
    weight : float or array_like
        Total weight, G. [N]

    Returns
    -------
    float or ndarray
        G_maxload. [N]
    """
    return total_thrust - weight  # [1] eq. (35)


def maximum_pitch(total_thrust, weight):
    """Largest pitch at which a total thrust still holds the weight.

    Parameters
    ----------
    total_thrust : float or array_like
        Thrust of all rotors, n_r T. [N]
    weight : float or array_like
        Total weight, G. [N]

    Returns
    -------
    float or ndarray
        theta_max, nan where the thrust cannot hold the weight. [rad]
    """
    ratio = np.asarray(weight, dtype=float) / total_thrust
    with np.errstate(invalid="ignore"):
        return np.where(ratio <= 1, np.arccos(np.minimum(ratio, 1.0)), np.nan)  # [1] eq. (36)


def flight_distance(speed, endurance):
    """Distance flown at a steady speed until the reserve.

    Parameters
    ----------
    speed : float or array_like
        Forward speed, V. [m/s]
    endurance : float or array_like
        Time until the reserve at that speed's current, T_fly. [s]

    Returns
    -------
    float or ndarray
        Z. [m]

    Notes
    -----
    [1] eq. (41) takes T_fly in minutes (the factor 60); here it is in seconds.
    """
    return speed * endurance  # [1] eq. (41)


def ground_speed(airspeed, head_wind):
    """Speed over the ground in a steady wind along the flight path.

    Parameters
    ----------
    airspeed : float or array_like
        Forward speed through the air, V. [m/s]
    head_wind : float or array_like
        Wind against the direction of flight (negative: a tail wind). [m/s]

    Returns
    -------
    float or ndarray
        V - w, negative when the wind is the faster. [m/s]

    Notes
    -----
    Not in [1], which flies in still air; the airspeed, and so the power, is
    what the pitch gives, whatever the wind.
    """
    return airspeed - head_wind
