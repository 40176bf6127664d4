"""Brushless DC motor as a permanent-magnet DC motor ([1] eqs. (9)-(10), App. B)."""
import numpy as np


def back_emf_constant(kv, no_load_current, no_load_voltage, resistance):
    """Back-electromotive-force constant K_E.

    Parameters
    ----------
    kv : float or array_like
        Nominal no-load motor constant, K_V0. [rad/(s.V)]
    no_load_current : float or array_like
        Nominal no-load current, I_m0. [A]
    no_load_voltage : float or array_like
        Nominal no-load voltage, U_m0. [V]
    resistance : float or array_like
        Motor resistance, R_m. [Ohm]

    Returns
    -------
    float or ndarray
        K_E. [V.s/rad]

    Notes
    -----
    [1] takes K_V0 in rpm/V, so its K_E is in V.min/rev; with K_V0 in
    rad/(s.V) K_E comes out in V.s/rad.
    """
    return (no_load_voltage - no_load_current * resistance) / (kv * no_load_voltage)  # [1] eq. (61)


def torque_constant(kv, no_load_current, no_load_voltage, resistance):
    """Torque constant K_T.

    Parameters
    ----------
    kv : float or array_like
        Nominal no-load motor constant, K_V0. [rad/(s.V)]
    no_load_current : float or array_like
        Nominal no-load current, I_m0. [A]
    no_load_voltage : float or array_like
        Nominal no-load voltage, U_m0. [V]
    resistance : float or array_like
        Motor resistance, R_m. [Ohm]

    Returns
    -------
    float or ndarray
        K_T. [N.m/A]

    Notes
    -----
    [1] eq. (62) writes K_T = 9.55 K_E, 9.55 ~ 60/(2 pi) converting its K_E
    from V.min/rev. In SI units K_T = K_E exactly; the results differ from the
    paper's rounding by 0.007 %.
    """
    return back_emf_constant(kv, no_load_current, no_load_voltage, resistance)  # [1] eqs. (62)-(63)


def motor_current(load_torque, torque_const, no_load_current):
    """Equivalent motor current I_m.

    Parameters
    ----------
    load_torque : float or array_like
        Propeller torque, M. [N.m]
    torque_const : float or array_like
        Torque constant, K_T. [N.m/A]
    no_load_current : float or array_like
        No-load current, taken equal to the nominal I_m0. [A]

    Returns
    -------
    float or ndarray
        I_m. [A]
    """
    return load_torque / torque_const + no_load_current  # [1] eq. (57)


def motor_voltage(speed, current, back_emf_const, resistance):
    """Equivalent motor voltage U_m.

    Parameters
    ----------
    speed : float or array_like
        Rotational speed. [rad/s]
    current : float or array_like
        Equivalent motor current, I_m. [A]
    back_emf_const : float or array_like
        K_E. [V.s/rad]
    resistance : float or array_like
        Motor resistance, R_m. [Ohm]

    Returns
    -------
    float or ndarray
        U_m. [V]
    """
    return back_emf_const * np.asarray(speed, dtype=float) + current * resistance  # [1] eq. (59)


def best_efficiency_current(voltage, no_load_current, resistance):
    """The current at which the motor model converts electrical power best, at a motor voltage.

    Parameters
    ----------
    voltage : float or array_like
        Motor voltage, U_m. [V]
    no_load_current : float or array_like
        I_m0. [A]
    resistance : float or array_like
        R_m. [Ohm]

    Returns
    -------
    float or ndarray
        I* = sqrt(U_m I_m0 / R_m); inf without resistance. [A]

    Notes
    -----
    Not in [1]: with its motor model (eqs. (57)-(59), K_T = K_E) the shaft
    power is (I - I_m0)(U_m - I R_m), so the efficiency
    eta(I) = (I - I_m0)(U_m - I R_m) / (U_m I) peaks where I^2 = U_m I_m0 / R_m:
    the figure motor datasheets and eCalc give as the best-efficiency point.
    """
    with np.errstate(divide="ignore"):
        return np.sqrt(np.asarray(voltage, dtype=float) * no_load_current / np.asarray(resistance, dtype=float))


def best_efficiency(voltage, no_load_current, resistance):
    """The motor model's best efficiency at a motor voltage, (1 - sqrt(I_m0 R_m / U_m))^2. [1]

    Parameters
    ----------
    voltage : float or array_like
        Motor voltage, U_m. [V]
    no_load_current : float or array_like
        I_m0. [A]
    resistance : float or array_like
        R_m. [Ohm]

    Notes
    -----
    eta(I*) of :func:`best_efficiency_current`, not in [1].
    """
    return (1 - np.sqrt(no_load_current * np.asarray(resistance, dtype=float) / np.asarray(voltage, dtype=float))) ** 2
