"""Air pressure and density at the flight altitude ([1] eqs. (3)-(4))."""
import numpy as np

STANDARD_PRESSURE = 101325.0  # [Pa], p_0 of [1] eq. (4)
STANDARD_DENSITY = 1.293  # [kg/m3], rho_0 at 0 degC of [1] eq. (3)


def air_pressure(altitude, temperature):
    """Atmospheric pressure.

    Parameters
    ----------
    altitude : float or array_like
        Altitude above sea level, h. [m]
    temperature : float or array_like
        Air temperature, T_t. [degC]

    Returns
    -------
    float or ndarray
        Pressure p. [Pa]

    Notes
    -----
    [1] writes 273 for the Celsius-to-kelvin offset; we keep it, so that the
    published tables are reproduced.
    """
    h = np.asarray(altitude, dtype=float)
    t = np.asarray(temperature, dtype=float)
    return STANDARD_PRESSURE * (1.0 - 0.0065 * h / (273.0 + t)) ** 5.2561  # [1] eq. (4)


def air_density(altitude, temperature):
    """Air density.

    Parameters
    ----------
    altitude : float or array_like
        Altitude above sea level, h. [m]
    temperature : float or array_like
        Air temperature, T_t. [degC]

    Returns
    -------
    float or ndarray
        Density rho. [kg/m3]
    """
    t = np.asarray(temperature, dtype=float)
    p = air_pressure(altitude, temperature)
    return 273.0 * p / (STANDARD_PRESSURE * (273.0 + t)) * STANDARD_DENSITY  # [1] eq. (3)


def altitude_at_pressure(pressure, temperature):
    """The altitude at which [1] eq. (4) gives a pressure: a measured static pressure as the altitude parameter.

    Parameters
    ----------
    pressure : float or array_like
        Static pressure p. [Pa]
    temperature : float or array_like
        Air temperature, T_t. [degC]

    Returns
    -------
    float or ndarray
        Altitude h above sea level. [m]

    Notes
    -----
    [1] eq. (4) inverted. With [1] eq. (3) the density at this altitude is the density of air at the pressure and
    the temperature: what a barometer in the log measures, given the temperature of the air.
    """
    p = np.asarray(pressure, dtype=float)
    t = np.asarray(temperature, dtype=float)
    return (1.0 - (p / STANDARD_PRESSURE) ** (1.0 / 5.2561)) * (273.0 + t) / 0.0065  # [1] eq. (4)
