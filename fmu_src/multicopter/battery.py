"""Battery pack with constant voltage and linear discharge ([1] eqs. (17), (21)-(23))."""
import numpy as np


def battery_current(esc_curr, rotor_count, controller_current):
    """Battery current I_b.

    Parameters
    ----------
    esc_curr : float or array_like
        ESC input current of one rotor, I_e. [A]
    rotor_count : float or array_like
        Number of rotors (and ESCs), n_r. [1]
    controller_current : float or array_like
        Flight-controller current, I_control. [A]

    Returns
    -------
    float or ndarray
        I_b. [A]
    """
    return rotor_count * esc_curr + controller_current  # [1] eq. (17)


def endurance(charge, reserve_charge, battery_curr):
    """Time until the charge falls to the reserve at a constant current.

    Parameters
    ----------
    charge : float or array_like
        Charge in the battery, C_b when full. [C]
    reserve_charge : float or array_like
        Minimum charge kept in reserve, C_min. [C]
    battery_curr : float or array_like
        Battery current, I_b. [A]

    Returns
    -------
    float or ndarray
        Endurance T_b: zero once the reserve is reached, inf while charge is
        left and no current flows. [s]

    Notes
    -----
    [1] eq. (22) takes C in mAh and returns minutes (the factor 60/1000);
    here charge is in coulombs and time in seconds.
    """
    usable = np.maximum(np.asarray(charge, dtype=float) - reserve_charge, 0.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return np.where(usable > 0, usable / battery_curr, 0.0)  # [1] eq. (22)


def max_battery_current(capacity, max_discharge_rate):
    """Largest battery current the pack is rated for.

    Parameters
    ----------
    capacity : float or array_like
        Battery capacity, C_b. [C]
    max_discharge_rate : float or array_like
        Maximum discharge rate, K_b (the "C" rating divided by 3600). [1/s]

    Returns
    -------
    float or ndarray
        C_b * K_b. [A]
    """
    return capacity * max_discharge_rate  # [1] eq. (23)
