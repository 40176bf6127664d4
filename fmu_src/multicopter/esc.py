"""Electronic speed controller as an ideal buck converter ([1] eqs. (11)-(20))."""
import numpy as np


def equivalent_dc_voltage(motor_volt, motor_curr, esc_resistance):
    """Equivalent DC voltage U_eo at the ESC output.

    Parameters
    ----------
    motor_volt : float or array_like
        Equivalent motor voltage, U_m. [V]
    motor_curr : float or array_like
        Equivalent motor current, I_m. [A]
    esc_resistance : float or array_like
        ESC resistance, R_e. [Ohm]

    Returns
    -------
    float or ndarray
        U_eo. [V]
    """
    return motor_volt + motor_curr * esc_resistance  # [1] eq. (12)


def duty_cycle(output_voltage, supply_voltage):
    """Duty cycle that gives an output voltage from a supply voltage.

    Parameters
    ----------
    output_voltage : float or array_like
        Equivalent DC voltage, U_eo. [V]
    supply_voltage : float or array_like
        ESC input voltage U_e, or the battery voltage U_b in the paper's
        approximation. [V]

    Returns
    -------
    float or ndarray
        sigma, not limited to [0, 1]. [1]
    """
    return output_voltage / supply_voltage  # [1] eqs. (13), (18)


def loaded_duty_cycle(output_voltage, motor_curr, rotor_count, battery_voltage,
                      battery_resistance, controller_current):
    """Duty cycle against the loaded ESC input voltage.

    Solves sigma * (U_b - R_b * (n_r * sigma * I_m + I_control)) = U_eo,
    which is [1] eq. (13) with U_e from eqs. (16)-(17) and I_e from eq. (14).

    Parameters
    ----------
    output_voltage : float or array_like
        Equivalent DC voltage, U_eo. [V]
    motor_curr : float or array_like
        Equivalent motor current, I_m. [A]
    rotor_count : float or array_like
        Number of rotors (and ESCs), n_r. [1]
    battery_voltage : float or array_like
        Battery voltage, U_b. [V]
    battery_resistance : float or array_like
        Battery resistance, R_b. [Ohm]
    controller_current : float or array_like
        Flight-controller current, I_control. [A]

    Returns
    -------
    float or ndarray
        The smaller root sigma, not limited to [0, 1]; inf where the battery
        cannot deliver U_eo at any duty cycle.

    Notes
    -----
    [1] uses sigma = U_eo / U_b for hover and forward flight; this is the
    exact reading of eq. (13), selectable in :mod:`.powertrain`.
    """
    supply = battery_voltage - battery_resistance * controller_current
    quad = battery_resistance * rotor_count * motor_curr
    disc = supply ** 2 - 4.0 * quad * output_voltage
    with np.errstate(invalid="ignore", divide="ignore"):
        # 2c / (-b + sqrt(b^2 - 4ac)) is the small root, stable as R_b -> 0.
        sigma = 2.0 * output_voltage / (supply + np.sqrt(np.maximum(disc, 0.0)))
    return np.where((disc < 0) | (supply <= 0), np.inf, sigma)


def esc_current(duty, motor_curr):
    """ESC input current I_e.

    Parameters
    ----------
    duty : float or array_like
        Duty cycle, sigma. [1]
    motor_curr : float or array_like
        Equivalent motor current, I_m. [A]

    Returns
    -------
    float or ndarray
        I_e. [A]
    """
    return duty * motor_curr  # [1] eqs. (14), (19)


def esc_input_voltage(battery_voltage, battery_curr, battery_resistance):
    """ESC input voltage U_e, the battery terminal voltage.

    Parameters
    ----------
    battery_voltage : float or array_like
        Battery voltage, U_b. [V]
    battery_curr : float or array_like
        Battery current, I_b. [A]
    battery_resistance : float or array_like
        Battery resistance, R_b. [Ohm]

    Returns
    -------
    float or ndarray
        U_e. [V]
    """
    return battery_voltage - battery_curr * battery_resistance  # [1] eqs. (16), (20)
