"""Fixed-pitch propeller: thrust and torque coefficients ([1] eqs. (1)-(2), (6)-(7), App. A), climb power.

One piece: the propeller component, as one module per component (the motor, ESC, battery and airframe have theirs).
"""
import numpy as np

# The default vehicle's rotor (the rotor-level FMU's rotor.inertia), the reference an estimate scales from: the 10 in propeller
# (APC 10x4.5 MR, about 20 g) as a slender rod over its diameter, m D^2 / 12 = 1.08e-4 kg.m2, and the motor's bell
# (about 20 g at a radius of 14 mm, a 2212-size outrunner) as a ring, 3.9e-6 kg.m2: 1.1e-4 kg.m2.
REFERENCE_INERTIA = 1.1e-4  # [kg.m2]
REFERENCE_MASS = 0.020  # [kg]
REFERENCE_DIAMETER = 0.254  # [m]


def rotor_inertia(diameter, mass=None):
    """Moment of inertia of a rotor (propeller and motor bell) about its axis, estimated from the reference rotor.

    Parameters
    ----------
    diameter : float or array_like
        Propeller diameter, D_p. [m]
    mass : float or array_like, optional
        Propeller mass, m_p. [kg] Without it, the reference's scaled as D_p^3 (a geometrically similar blade).

    Returns
    -------
    float or ndarray
        J. [kg.m2]

    Notes
    -----
    No datasheet gives J, nor does [1]. A slender rod's J = m_p D_p^2 / 12 gives the scaling; the motor's bell is
    taken to scale alike (3.6 % of the reference's J), which holds for motors sized to their propeller. Without the
    mass, J scales as D_p^5: the blade of a plastic propeller. Carbon blades of the same size weigh less, so give the
    mass (or J itself) for them.
    """
    diameter = np.asarray(diameter, dtype=float)
    mass = REFERENCE_MASS * (diameter / REFERENCE_DIAMETER) ** 3 if mass is None else np.asarray(mass, dtype=float)
    return REFERENCE_INERTIA * (mass / REFERENCE_MASS) * (diameter / REFERENCE_DIAMETER) ** 2


def blade_angle(diameter, pitch):
    """Blade angle of a constant-pitch blade.

    Parameters
    ----------
    diameter : float or array_like
        Propeller diameter, D_p. [m]
    pitch : float or array_like
        Propeller geometric pitch, H_p. [m]

    Returns
    -------
    float or ndarray
        Blade angle theta_p. [rad]
    """
    return np.arctan(np.asarray(pitch, dtype=float) / (np.pi * np.asarray(diameter, dtype=float)))  # [1] eq. (44)


def absolute_angle_of_attack(diameter, pitch, downwash_factor, zero_lift_angle):
    """Absolute angle of attack of the blade.

    Parameters
    ----------
    diameter : float or array_like
        Propeller diameter, D_p. [m]
    pitch : float or array_like
        Propeller geometric pitch, H_p. [m]
    downwash_factor : float or array_like
        Downwash correction factor, epsilon. [1]
    zero_lift_angle : float or array_like
        Zero-lift angle of attack, alpha_0. [rad]

    Returns
    -------
    float or ndarray
        alpha_ab = epsilon * theta_p - alpha_0. [rad]

    Notes
    -----
    The helix angle phi_0 is taken as zero, as in [1] App. A.
    """
    return downwash_factor * blade_angle(diameter, pitch) - zero_lift_angle  # [1] eqs. (45)-(46)


def thrust_coefficient(diameter, pitch, blade_count, aspect_ratio, downwash_factor,
                       area_correction, position_coefficient, lift_slope, zero_lift_angle):
    """Thrust coefficient C_T.

    Parameters
    ----------
    diameter : float or array_like
        Propeller diameter, D_p. [m]
    pitch : float or array_like
        Propeller geometric pitch, H_p. [m]
    blade_count : float or array_like
        Number of blades, B_p. [1]
    aspect_ratio : float or array_like
        Blade aspect ratio, A. [1]
    downwash_factor : float or array_like
        Downwash correction factor, epsilon. [1]
    area_correction : float or array_like
        Correction coefficient of the blade airfoil area, lambda. [1]
    position_coefficient : float or array_like
        Position coefficient of the mean blade airspeed, zeta. [1]
    lift_slope : float or array_like
        Slope of the lift curve, K_0. [1/rad]
    zero_lift_angle : float or array_like
        Zero-lift angle of attack, alpha_0. [rad]

    Returns
    -------
    float or ndarray
        C_T of [1] eq. (1). [1]
    """
    alpha = absolute_angle_of_attack(diameter, pitch, downwash_factor, zero_lift_angle)
    return (0.25 * np.pi ** 3 * area_correction * position_coefficient ** 2 * blade_count
            * lift_slope * alpha / (np.pi * aspect_ratio + lift_slope))  # [1] eq. (6)


def blade_drag_coefficient(diameter, pitch, aspect_ratio, downwash_factor, oswald_factor,
                           zero_lift_drag, lift_slope, zero_lift_angle):
    """Drag coefficient C_d of the blade airfoil.

    Parameters
    ----------
    diameter : float or array_like
        Propeller diameter, D_p. [m]
    pitch : float or array_like
        Propeller geometric pitch, H_p. [m]
    aspect_ratio : float or array_like
        Blade aspect ratio, A. [1]
    downwash_factor : float or array_like
        Downwash correction factor, epsilon. [1]
    oswald_factor : float or array_like
        Oswald factor, e. [1]
    zero_lift_drag : float or array_like
        Zero-lift drag coefficient, C_fd. [1]
    lift_slope : float or array_like
        Slope of the lift curve, K_0. [1/rad]
    zero_lift_angle : float or array_like
        Zero-lift angle of attack, alpha_0. [rad]

    Returns
    -------
    float or ndarray
        C_d. [1]
    """
    alpha = absolute_angle_of_attack(diameter, pitch, downwash_factor, zero_lift_angle)
    return (zero_lift_drag + np.pi * aspect_ratio * lift_slope ** 2 / oswald_factor
            * alpha ** 2 / (np.pi * aspect_ratio + lift_slope) ** 2)  # [1] eq. (7)


def torque_coefficient(blade_drag, blade_count, aspect_ratio, area_correction, position_coefficient):
    """Torque coefficient C_M.

    Parameters
    ----------
    blade_drag : float or array_like
        Blade drag coefficient C_d, from :func:`blade_drag_coefficient`. [1]
    blade_count : float or array_like
        Number of blades, B_p. [1]
    aspect_ratio : float or array_like
        Blade aspect ratio, A. [1]
    area_correction : float or array_like
        Correction coefficient of the blade airfoil area, lambda. [1]
    position_coefficient : float or array_like
        Position coefficient of the mean blade airspeed, zeta. [1]

    Returns
    -------
    float or ndarray
        C_M of [1] eq. (2). [1]

    Notes
    -----
    [1] eq. (53) prints the factor as 1/84; eq. (6) gives 1/(8A), the only
    reading that reproduces the tables.
    """
    return (np.pi ** 2 * blade_drag * position_coefficient ** 2 * area_correction
            * blade_count ** 2 / (8.0 * aspect_ratio))  # [1] eq. (6)


def thrust(thrust_coeff, density, speed, diameter):
    """Propeller thrust.

    Parameters
    ----------
    thrust_coeff : float or array_like
        Thrust coefficient C_T. [1]
    density : float or array_like
        Air density rho. [kg/m3]
    speed : float or array_like
        Rotational speed. [rad/s]
    diameter : float or array_like
        Propeller diameter, D_p. [m]

    Returns
    -------
    float or ndarray
        Thrust T. [N]

    Notes
    -----
    [1] writes N/60 with N in rpm: the revolutions per second, here speed/(2 pi).
    """
    return thrust_coeff * density * (speed / (2 * np.pi)) ** 2 * diameter ** 4  # [1] eq. (1)


def torque(torque_coeff, density, speed, diameter):
    """Propeller torque.

    Parameters
    ----------
    torque_coeff : float or array_like
        Torque coefficient C_M. [1]
    density : float or array_like
        Air density rho. [kg/m3]
    speed : float or array_like
        Rotational speed. [rad/s]
    diameter : float or array_like
        Propeller diameter, D_p. [m]

    Returns
    -------
    float or ndarray
        Torque M. [N.m]
    """
    return torque_coeff * density * (speed / (2 * np.pi)) ** 2 * diameter ** 5  # [1] eq. (2)


def speed_for_thrust(required_thrust, thrust_coeff, density, diameter):
    """Rotational speed at which a propeller gives a thrust.

    Parameters
    ----------
    required_thrust : float or array_like
        Thrust of one propeller, T. [N]
    thrust_coeff : float or array_like
        Thrust coefficient C_T. [1]
    density : float or array_like
        Air density rho. [kg/m3]
    diameter : float or array_like
        Propeller diameter, D_p. [m]

    Returns
    -------
    float or ndarray
        Rotational speed. [rad/s]
    """
    return 2 * np.pi * np.sqrt(required_thrust / (density * diameter ** 4 * thrust_coeff))  # [1] eqs. (25), (38)


def climb_power(thrust, climb_rate, density, diameter):
    """Power a rotor needs beyond hover to climb at a rate, from momentum theory.

    Parameters
    ----------
    thrust : float or array_like
        Thrust of one rotor, T. [N]
    climb_rate : float or array_like
        Vertical speed v_c, up positive. [m/s]
    density : float or array_like
        Air density rho. [kg/m3]
    diameter : float or array_like
        Propeller diameter, D_p. [m]

    Returns
    -------
    float or ndarray
        Delta P = T (v_c / 2 + sqrt(v_c^2 / 4 + v_h^2) - v_h), with the hover
        induced velocity v_h = sqrt(T / (2 rho pi D_p^2 / 4)); zero for
        v_c <= 0. [W]

    Notes
    -----
    Not in [1], which has no climb: the momentum theory of an actuator disc
    in axial climb (e.g. J. G. Leishman, Principles of Helicopter
    Aerodynamics, 2nd ed., 2006, sec. 2.7). For descent (v_c <= 0) the hover
    power is kept, the conservative choice: momentum theory has no solution
    in the vortex-ring state, and a descent needs less power than a hover.
    """
    climb_rate = np.asarray(climb_rate, dtype=float)
    v_h = np.sqrt(thrust / (2 * density * np.pi * diameter ** 2 / 4))  # hover induced velocity
    excess = climb_rate / 2 + np.sqrt(climb_rate ** 2 / 4 + v_h ** 2) - v_h
    return np.where(climb_rate > 0, thrust * excess, 0.0)


# Newton steps for the induced velocity of a rotor in forward flight: from v_h the iteration falls monotonically
# onto the root (f below is increasing and convex), to the last bit well within this many; a fixed count keeps the
# Python and C models' arithmetic the same.
INFLOW_ITERATIONS = 12


def forward_flight_power(thrust, airspeed, pitch, density, diameter):
    """Change in a rotor's ideal power from hover to forward flight at the same thrust, from momentum theory.

    Parameters
    ----------
    thrust : float or array_like
        Thrust of one rotor, T. [N]
    airspeed : float or array_like
        Forward speed through the air, V. [m/s]
    pitch : float or array_like
        Pitch angle theta, the rotor disc tilted forward by it. [rad]
    density : float or array_like
        Air density rho. [kg/m3]
    diameter : float or array_like
        Propeller diameter, D_p. [m]

    Returns
    -------
    float or ndarray
        Delta P = T (V sin theta + v_i - v_h), where v_h is the hover induced
        velocity sqrt(T / (2 rho pi D_p^2 / 4)) and v_i solves Glauert's
        v_i = v_h^2 / sqrt((V cos theta)^2 + (V sin theta + v_i)^2); negative
        where the induced power saved exceeds the airframe's drag power
        T V sin theta. [W]

    Notes
    -----
    Not in [1], whose rotor draws its hover power at any speed. Glauert's
    momentum theory of a rotor in forward flight (J. G. Leishman, Principles
    of Helicopter Aerodynamics, 2nd ed., 2006, sec. 2.14): the induced
    velocity falls as the rotor meets fresh air (translational lift). v_i is
    found by ``INFLOW_ITERATIONS`` Newton steps from v_h on
    f(v) = v sqrt(V_x^2 + (V_z + v)^2) - v_h^2.
    """
    v_h = np.sqrt(thrust / (2 * density * np.pi * diameter ** 2 / 4))
    v_x, v_z = airspeed * np.cos(pitch), airspeed * np.sin(pitch)
    v = v_h
    for _ in range(INFLOW_ITERATIONS):
        root = np.sqrt(v_x ** 2 + (v_z + v) ** 2)
        slope = root + v * (v_z + v) / root
        v = v - (v * root - v_h ** 2) / slope
    return thrust * (v_z + v - v_h)


def torque_coefficient_from_power(power_coeff):
    """The torque coefficient of a power coefficient.

    Parameters
    ----------
    power_coeff : float or array_like
        C_P of P = C_P rho n^3 D_p^5 (the UIUC database's definition). [1]

    Returns
    -------
    float or ndarray
        C_M of [1] eq. (2), M = C_M rho n^2 D_p^5: C_P / (2 pi), since P = 2 pi n M. [1]
    """
    return power_coeff / (2 * np.pi)


def tabulated(speed, points, table_speed, table_values):
    """A measured coefficient at a speed: linear between the table's points, its ends held beyond them.

    Parameters
    ----------
    speed : float or array_like
        Rotational speed. [rad/s]
    points : int or array_like
        Points of the table in use, >= 1 (the first ``points`` of the last axis). [1]
    table_speed : array_like
        The table's speeds, rising over the points in use; last axis the points. [rad/s]
    table_values : array_like
        The coefficient at each of them, on the same points (the other axes broadcast with the speeds'). [1]

    Returns
    -------
    float or ndarray
        y_j + (y_{j+1} - y_j) / (x_{j+1} - x_j) (x - x_j) on the segment j that
        holds x, x first held within [x_1, x_points]. [1]

    Notes
    -----
    Written out rather than ``numpy.interp``, which takes one table: each
    vehicle has its own here, and the native FMU evaluates the same formula.
    """
    xs, ys = np.asarray(table_speed, dtype=float), np.asarray(table_values, dtype=float)
    n = np.asarray(points)
    shape = np.broadcast_shapes(np.shape(speed), xs.shape[:-1], ys.shape[:-1], n.shape)
    xs, ys = np.broadcast_to(xs, shape + xs.shape[-1:]), np.broadcast_to(ys, shape + ys.shape[-1:])
    n = np.broadcast_to(n, shape)
    low, high = table_span(n, xs)
    x = np.minimum(np.maximum(np.broadcast_to(np.asarray(speed, dtype=float), shape), low), high)
    used = np.arange(xs.shape[-1]) < n[..., None]
    j = np.clip(np.sum((xs <= x[..., None]) & used, axis=-1) - 1, 0, np.maximum(n - 2, 0))[..., None]
    k = np.minimum(j + 1, xs.shape[-1] - 1)
    x0, x1 = np.take_along_axis(xs, j, -1)[..., 0], np.take_along_axis(xs, k, -1)[..., 0]
    y0, y1 = np.take_along_axis(ys, j, -1)[..., 0], np.take_along_axis(ys, k, -1)[..., 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        y = y0 + (y1 - y0) / (x1 - x0) * (x - x0)
    return np.where(n >= 2, y, ys[..., 0])


def table_span(points, table_speed):
    """The first and last speed of a table's points in use (0, 0 where none). [rad/s]"""
    xs = np.asarray(table_speed, dtype=float)
    n = np.asarray(points)
    shape = np.broadcast_shapes(xs.shape[:-1], n.shape)
    xs, n = np.broadcast_to(xs, shape + xs.shape[-1:]), np.broadcast_to(n, shape)
    last = np.take_along_axis(xs, np.maximum(n - 1, 0)[..., None].astype(np.intp), -1)[..., 0]
    return xs[..., 0], last


REYNOLDS_RATIO_LIMITS = (1e-3, 1e3)


def reynolds_ratio(speed, diameter, reference_speed, reference_diameter):
    """n D_p^2 / (n_ref D_ref^2), the base of the Reynolds factor of a calibrated propeller family.

    Parameters
    ----------
    speed : float or array_like
        Rotational speed. [rad/s]
    diameter : float or array_like
        Propeller diameter, D_p. [m]
    reference_speed, reference_diameter : float or array_like
        n_ref [rad/s] and D_ref [m], where the factor is 1.

    Returns
    -------
    float or ndarray
        The ratio, held within ``REYNOLDS_RATIO_LIMITS``. [1]

    Notes
    -----
    Not in [1]: the blade's Reynolds number scales with n D^2, and C_T, C_P
    of small propellers rise with it (UIUC data; ``validation`` calibrates
    the exponents per family). The ratio is held within a thousandth and a
    thousand so that a stopped motor (n = 0) with a negative exponent gives a
    finite coefficient: its thrust and torque are zero all the same.
    """
    ratio = (speed / reference_speed) * (np.asarray(diameter, dtype=float) / reference_diameter) ** 2
    return np.clip(ratio, *REYNOLDS_RATIO_LIMITS)
