"""Battery pack: constant voltage ([1] eqs. (17), (21)-(23)) or the discharge curve of [2].

References
----------
.. [2] O. Tremblay, L.-A. Dessaint, "Experimental Validation of a Battery
   Dynamic Model for EV Applications", World Electric Vehicle Journal 3(2),
   2009, pp. 289-298 (the model of Simscape's Battery block).
"""
import numpy as np

from .roots import bisect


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


def cell_voltage(fraction_drawn, full_voltage, exponential_voltage, exponential_charge, nominal_voltage,
                 nominal_charge):
    """Cell voltage E after drawing a fraction of the capacity, on the discharge curve of [2].

    Parameters
    ----------
    fraction_drawn : float or array_like
        Charge drawn over the capacity, q / Q, in [0, 1]. [1]
    full_voltage : float or array_like
        Voltage of the full cell, V_full. [V]
    exponential_voltage : float or array_like
        Voltage at the end of the exponential zone, V_exp. [V]
    exponential_charge : float or array_like
        Charge drawn there over the capacity, f_exp. [1]
    nominal_voltage : float or array_like
        Voltage at the end of the nominal zone, V_nom. [V]
    nominal_charge : float or array_like
        Charge drawn there over the capacity, f_nom. [1]

    Returns
    -------
    float or ndarray
        E(q) = E0 - K Q / (Q - q) q + A exp(-B q), with A = V_full - V_exp,
        B = 3 / (f_exp Q), E0 = V_full - A and
        K = (E0 + A exp(-B f_nom Q) - V_nom) (Q - f_nom Q) / (Q f_nom Q),
        so that E(0) = V_full and E(f_nom Q) = V_nom; -inf at q = Q. [V]

    Notes
    -----
    The discharge form of [2]'s model with its current-dependent term left
    to the pack resistance (the chain's R_b). Written in x = q / Q, which the
    charges cancel to: E = E0 - K Q x / (1 - x) + A exp(-3 x / f_exp), with
    K Q = (E0 + A exp(-3 f_nom / f_exp) - V_nom) (1 - f_nom) / f_nom.
    """
    x = np.asarray(fraction_drawn, dtype=float)
    a = full_voltage - exponential_voltage  # [2] A
    e0 = full_voltage - a  # [2] E0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # -inf at x = 1, quietly
        kq = (e0 + a * np.exp(-3 * nominal_charge / exponential_charge) - nominal_voltage) \
            * (1 - nominal_charge) / nominal_charge  # [2] K Q, from E(f_nom Q) = V_nom
        return e0 - kq * x / (1 - x) + a * np.exp(-3 * x / exponential_charge)  # [2] eq. (1), discharge


def fraction_drawn_at(cell_voltage_, full_voltage, exponential_voltage, exponential_charge, nominal_voltage,
                      nominal_charge):
    """The fraction of the capacity drawn at which the discharge curve gives a cell voltage: ``cell_voltage``
    inverted.

    Parameters
    ----------
    cell_voltage_ : float or array_like
        The cell's voltage at rest. [V]
    full_voltage, exponential_voltage, exponential_charge, nominal_voltage, nominal_charge :
        The curve, as ``cell_voltage`` takes it. [V], [1]

    Returns
    -------
    float or ndarray
        q / Q in [0, 1): 0 at or above V_full. [1]

    Notes
    -----
    Bisection on [0, 1), 60 halvings, where E falls with the charge drawn (as
    it does for any curve whose points fall: V_full > V_exp > V_nom).
    """
    target = np.asarray(cell_voltage_, dtype=float)
    low, _ = bisect(lambda drawn: cell_voltage(drawn, full_voltage, exponential_voltage, exponential_charge,
                                               nominal_voltage, nominal_charge) > target,
                    np.zeros(target.shape), np.ones(target.shape))
    return np.where(target >= full_voltage, 0.0, low)
