"""The propulsion chain: propeller, motor, ESC and battery at one operating point.

Two ways to fix the operating point:

* :func:`trim_point`: the thrust that holds steady level flight at a pitch
  ([1] Problems 1 and 4, eqs. (24)-(29), (38)-(40));
* :func:`throttle_point`: a commanded duty cycle ([1] Problems 2 and 3,
  eqs. (30)-(34)), closed form.

Both work on floats and numpy arrays alike.

One piece: the one place where the component modules meet, the operating point and the fixed point of the
motor speed that settles it; split, the iteration and the quantities it settles would live apart.
"""
from dataclasses import dataclass, fields
from functools import cached_property

import numpy as np

from . import airframe, atmosphere, battery, esc, interface, motor, propeller

# The FMU's start values in SI units, by Propulsion attribute: the one source of every default. An indexed
# parameter's elements make one tuple.
_DEFAULTS = {v.field: (v.start * v.to_si if v.type == "Real" else v.start) for v in interface.PARAMETERS
             if v.index is None}
_DEFAULTS.update({f: tuple(v.start * v.to_si for v in interface.PARAMETERS if v.field == f)
                  for f in {v.field for v in interface.PARAMETERS if v.index is not None}})
# A speed-dependent propeller: the speed is settled by fixed-point iteration (``settled_speed``) to this
# relative change, within this many iterations.
SPEED_TOLERANCE = 1e-13
SPEED_ITERATIONS = 100


@dataclass(frozen=True)
class Propulsion:
    """Specification of a multicopter and its propulsion chain, in SI units.

    Attributes
    ----------
    altitude : Flight altitude, h. [m]
    temperature : Air temperature, T_t. [degC]
    rotor_count : Number of rotors, n_r. [1]
    frontal_area : Maximum cross-sectional area, S. [m2]
    drag_c1, drag_c2 : Airframe drag parameters C_1, C_2 of [1] eq. (67). [1]
    controller_current : Flight-controller current, I_control. [A]
    forward_inflow : True: a trim in forward flight adds the rotors' power
        change from momentum theory (``propeller.forward_flight_power``) at
        the airspeed of [1] eq. (37), times ``inflow_factor``; False: [1].
    inflow_factor : The share of that change the vehicle realises, k_f. [1]
    diameter : Propeller diameter, D_p. [m]
    pitch : Propeller geometric pitch, H_p. [m]
    blade_count : Number of blades, B_p. [1]
    aspect_ratio, downwash_factor, area_correction, position_coefficient,
    oswald_factor, zero_lift_drag, lift_slope : A, epsilon, lambda, zeta, e,
        C_fd [1], K_0 [1/rad] of [1] eq. (8).
    zero_lift_angle : alpha_0. [rad]
    given_thrust_coefficient, given_power_coefficient : C_T and C_P of a
        measured or calibrated propeller (UIUC's definitions: T = C_T rho n^2
        D^4, P = C_P rho n^3 D^5); where > 0 they replace [1] eq. (6). [1]
    table_points : Points of the measured table in use; 0: no table. [1]
    table_speed, table_thrust, table_power : The table: speeds [rad/s], C_T
        and C_P [1], ``interface.TABLE_POINTS`` each (the last axis); where
        it is in use it replaces the given coefficients and eq. (6).
    reynolds_thrust, reynolds_power : Exponents r_T, r_P of the Reynolds
        factor on C_T and C_P (``propeller.reynolds_ratio``). [1]
    reynolds_speed, reynolds_diameter : Its reference speed [rad/s] and
        diameter [m].
    data_speed_min, data_speed_max : Speeds [rad/s] of the data a calibrated
        model comes from (max 0: no limit), for ``propeller_extrapolated``.
    kv : Nominal no-load motor constant, K_V0. [rad/(s.V)]
    motor_max_current : I_mMax. [A]
    no_load_current : I_m0. [A]
    no_load_voltage : U_m0. [V]
    motor_resistance : R_m. [Ohm]
    esc_max_current : I_eMax. [A]
    esc_resistance : R_e. [Ohm]
    loaded_supply : True: the duty cycle is taken against the loaded ESC input
        voltage U_e = U_b - I_b R_b; False: against U_b ([1] eq. (13)).
    capacity : Battery capacity, C_b. [C]
    battery_voltage : U_b. [V]
    battery_resistance : R_b. [Ohm]
    max_discharge_rate : K_b; zero when the pack has no rating. [1/s]
    reserve_fraction : C_min / C_b, the charge kept at the end of a flight. [1]
    initial_state_of_charge : Charge at the start over C_b. [1]
    discharge_curve : True: U_b follows the charge on the curve of
        ``battery.cell_voltage`` (``flight.battery_voltage`` sets
        ``battery_voltage`` from it); False: the constant U_b of [1].
    cell_count : Cells in series, n_s. [1]
    cell_full_voltage, cell_exponential_voltage, cell_nominal_voltage :
        V_full, V_exp, V_nom of one cell. [V]
    cell_exponential_charge, cell_nominal_charge : f_exp, f_nom, the
        fractions of the capacity drawn at V_exp and V_nom. [1]

    The defaults are the FMU's (``interface.py``): the vehicle of [1] Tables II-V.
    Every attribute may be an array (one vehicle per element). The derived
    properties (density, coefficients, K_E) are computed once per instance.
    """

    altitude: float = _DEFAULTS["altitude"]
    temperature: float = _DEFAULTS["temperature"]
    rotor_count: float = _DEFAULTS["rotor_count"]
    frontal_area: float = _DEFAULTS["frontal_area"]
    drag_c1: float = _DEFAULTS["drag_c1"]
    drag_c2: float = _DEFAULTS["drag_c2"]
    controller_current: float = _DEFAULTS["controller_current"]
    forward_inflow: bool = _DEFAULTS["forward_inflow"]
    inflow_factor: float = _DEFAULTS["inflow_factor"]
    diameter: float = _DEFAULTS["diameter"]
    pitch: float = _DEFAULTS["pitch"]
    blade_count: float = _DEFAULTS["blade_count"]
    aspect_ratio: float = _DEFAULTS["aspect_ratio"]
    downwash_factor: float = _DEFAULTS["downwash_factor"]
    area_correction: float = _DEFAULTS["area_correction"]
    position_coefficient: float = _DEFAULTS["position_coefficient"]
    oswald_factor: float = _DEFAULTS["oswald_factor"]
    zero_lift_drag: float = _DEFAULTS["zero_lift_drag"]
    lift_slope: float = _DEFAULTS["lift_slope"]
    zero_lift_angle: float = _DEFAULTS["zero_lift_angle"]
    given_thrust_coefficient: float = _DEFAULTS["given_thrust_coefficient"]
    given_power_coefficient: float = _DEFAULTS["given_power_coefficient"]
    table_points: float = _DEFAULTS["table_points"]
    reynolds_thrust: float = _DEFAULTS["reynolds_thrust"]
    reynolds_power: float = _DEFAULTS["reynolds_power"]
    reynolds_speed: float = _DEFAULTS["reynolds_speed"]
    reynolds_diameter: float = _DEFAULTS["reynolds_diameter"]
    data_speed_min: float = _DEFAULTS["data_speed_min"]
    data_speed_max: float = _DEFAULTS["data_speed_max"]
    table_speed: tuple = _DEFAULTS["table_speed"]
    table_thrust: tuple = _DEFAULTS["table_thrust"]
    table_power: tuple = _DEFAULTS["table_power"]
    kv: float = _DEFAULTS["kv"]
    motor_max_current: float = _DEFAULTS["motor_max_current"]
    no_load_current: float = _DEFAULTS["no_load_current"]
    no_load_voltage: float = _DEFAULTS["no_load_voltage"]
    motor_resistance: float = _DEFAULTS["motor_resistance"]
    esc_max_current: float = _DEFAULTS["esc_max_current"]
    esc_resistance: float = _DEFAULTS["esc_resistance"]
    loaded_supply: bool = _DEFAULTS["loaded_supply"]
    capacity: float = _DEFAULTS["capacity"]
    battery_voltage: float = _DEFAULTS["battery_voltage"]
    battery_resistance: float = _DEFAULTS["battery_resistance"]
    max_discharge_rate: float = _DEFAULTS["max_discharge_rate"]
    reserve_fraction: float = _DEFAULTS["reserve_fraction"]
    initial_state_of_charge: float = _DEFAULTS["initial_state_of_charge"]
    discharge_curve: bool = _DEFAULTS["discharge_curve"]
    cell_count: float = _DEFAULTS["cell_count"]
    cell_full_voltage: float = _DEFAULTS["cell_full_voltage"]
    cell_exponential_voltage: float = _DEFAULTS["cell_exponential_voltage"]
    cell_exponential_charge: float = _DEFAULTS["cell_exponential_charge"]
    cell_nominal_voltage: float = _DEFAULTS["cell_nominal_voltage"]
    cell_nominal_charge: float = _DEFAULTS["cell_nominal_charge"]

    @cached_property
    def density(self):
        """Air density. [kg/m3]"""
        return atmosphere.air_density(self.altitude, self.temperature)

    @cached_property
    def thrust_coefficient(self):
        """C_T: the given one where set, else [1] eq. (6). [1]"""
        model = propeller.thrust_coefficient(
            self.diameter, self.pitch, self.blade_count, self.aspect_ratio, self.downwash_factor,
            self.area_correction, self.position_coefficient, self.lift_slope, self.zero_lift_angle)
        return _given_or(self.given_thrust_coefficient, model)

    @cached_property
    def torque_coefficient(self):
        """C_M: C_P / (2 pi) of the given C_P where set, else [1] eq. (6). [1]"""
        cd = propeller.blade_drag_coefficient(
            self.diameter, self.pitch, self.aspect_ratio, self.downwash_factor, self.oswald_factor,
            self.zero_lift_drag, self.lift_slope, self.zero_lift_angle)
        model = propeller.torque_coefficient(
            cd, self.blade_count, self.aspect_ratio, self.area_correction, self.position_coefficient)
        return _given_or(propeller.torque_coefficient_from_power(self.given_power_coefficient), model)

    @cached_property
    def charges(self):
        """(C_b times the initial state of charge, C_min of [1] eq. (22), C_b) [C]: plain floats for one
        vehicle, so that the per-step arithmetic of ``flight`` stays in floats."""
        return tuple(plain(x) for x in (self.initial_state_of_charge * self.capacity,
                                         self.reserve_fraction * self.capacity, self.capacity))

    @cached_property
    def speed_dependent(self):
        """True where C_T or C_P depends on the speed: a table in use, or a Reynolds factor."""
        return (np.asarray(self.table_points) > 0) | (np.asarray(self.reynolds_thrust) != 0) | \
            (np.asarray(self.reynolds_power) != 0)

    def coefficients(self, speed):
        """C_T and C_M at a speed.

        Parameters
        ----------
        speed : float or array_like
            Rotational speed. [rad/s]

        Returns
        -------
        (C_T, C_M) : tuple of float or ndarray
            The table's where it is in use (linear in the speed, its ends held),
            else the given coefficients or [1] eq. (6); times the Reynolds
            factor. [1]

        Notes
        -----
        The Reynolds factor ratio ** r is taken as exp(r ln ratio): numpy's
        vector exp and log, about a fifth of the time of its scalar power over
        a fit's rows, equal to it (and to model.c's pow) to about 1e-16
        relative. The ratio is at least a thousandth (``reynolds_ratio``), so
        the logarithm is finite.
        """
        ct, cm = self.thrust_coefficient, self.torque_coefficient
        if not np.any(self.speed_dependent):
            return ct, cm
        points = np.asarray(self.table_points)
        if np.any(points > 0):
            table = points > 0
            ct = np.where(table, propeller.tabulated(speed, points, self.table_speed, self.table_thrust), ct)
            cm = np.where(table, propeller.torque_coefficient_from_power(
                propeller.tabulated(speed, points, self.table_speed, self.table_power)), cm)
        log_ratio = np.log(propeller.reynolds_ratio(speed, self.diameter, self.reynolds_speed, self.reynolds_diameter))
        return ct * np.exp(self.reynolds_thrust * log_ratio), cm * np.exp(self.reynolds_power * log_ratio)

    def extrapolated(self, speed):
        """True where the speed lies outside the data the coefficients come from."""
        points = np.asarray(self.table_points)
        low, high = propeller.table_span(points, self.table_speed)
        table = (points > 0) & ((speed < low) | (speed > high))
        limited = np.asarray(self.data_speed_max) > 0
        calibrated = (points == 0) & limited & ((speed < self.data_speed_min) | (speed > self.data_speed_max))
        return table | calibrated

    @cached_property
    def back_emf_constant(self):
        """K_E. [V.s/rad]"""
        return motor.back_emf_constant(self.kv, self.no_load_current, self.no_load_voltage,
                                       self.motor_resistance)


def plain(x):
    """A Python float or bool from a numpy scalar or 0-d array (saved states are JSON, and the per-step
    arithmetic of one flight stays in floats); arrays as they are."""
    return x.item() if isinstance(x, (np.generic, np.ndarray)) and np.ndim(x) == 0 else x


def is_array(x):
    """True for an array of one or more dimensions (many flights or vehicles at once); False for a number, numpy
    scalar or 0-d array (one)."""
    return isinstance(x, np.ndarray) and x.ndim > 0


def _given_or(given, model):
    """The given coefficient where it is set (> 0), the model's elsewhere."""
    if not np.any(np.asarray(given) > 0):
        return model
    return np.where(np.asarray(given) > 0, given, model)


@dataclass(frozen=True)
class OperatingPoint:
    """Steady state of the chain; every attribute is per rotor unless it says so.

    Attributes
    ----------
    motor_speed : [rad/s]
    thrust : Thrust of one rotor. [N]
    total_thrust : Thrust of all rotors. [N]
    torque : Propeller torque. [N.m]
    motor_voltage, motor_current : U_m [V], I_m [A].
    duty_cycle : sigma, in [0, 1]. [1]
    esc_voltage, esc_current : U_e [V], I_e [A].
    battery_current : I_b, all rotors and the controller. [A]
    battery_voltage : U_b the chain was evaluated at. [V]
    efficiency : Propeller power over battery power, [1] eq. (32). [1]
    forward_speed : Steady level-flight speed at the pitch, [1] eq. (37). [m/s]
    ground_speed : forward_speed less the head wind. [m/s]
    motor_overcurrent, esc_overcurrent, battery_overcurrent : Ratings exceeded
        (I_m > I_mMax, [1] eq. (57); I_e > I_eMax, eq. (15); I_b > C_b K_b, eq. (23)).
    throttle_saturated : The trim needs sigma > 1; sigma = 1 is applied.
    propeller_extrapolated : The speed lies outside the data of a
        speed-dependent propeller (``Propulsion.extrapolated``).
    """

    motor_speed: np.ndarray
    thrust: np.ndarray
    total_thrust: np.ndarray
    torque: np.ndarray
    motor_voltage: np.ndarray
    motor_current: np.ndarray
    duty_cycle: np.ndarray
    esc_voltage: np.ndarray
    esc_current: np.ndarray
    battery_current: np.ndarray
    battery_voltage: np.ndarray
    efficiency: np.ndarray
    forward_speed: np.ndarray
    ground_speed: np.ndarray
    motor_overcurrent: np.ndarray
    esc_overcurrent: np.ndarray
    battery_overcurrent: np.ndarray
    throttle_saturated: np.ndarray
    propeller_extrapolated: np.ndarray

    def as_dict(self):
        """The attributes by name."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _point(spec, speed, duty, weight, pitch, saturated, climb_torque=0.0, head_wind=0.0):
    """Everything downstream of a known speed and duty cycle (and the torque a climb adds)."""
    rho = spec.density
    ct, cm = spec.coefficients(speed)
    m = propeller.torque(cm, rho, speed, spec.diameter) + climb_torque
    t = propeller.thrust(ct, rho, speed, spec.diameter)
    ke = spec.back_emf_constant
    i_m = motor.motor_current(m, ke, spec.no_load_current)  # K_T = K_E in SI units
    u_m = motor.motor_voltage(speed, i_m, ke, spec.motor_resistance)
    i_e = esc.esc_current(duty, i_m)
    i_b = battery.battery_current(i_e, spec.rotor_count, spec.controller_current)
    u_e = esc.esc_input_voltage(spec.battery_voltage, i_b, spec.battery_resistance)
    with np.errstate(invalid="ignore", divide="ignore"):
        power = spec.battery_voltage * i_b  # [W], zero too when an empty pack gives no voltage
        eta = np.where(power > 0, spec.rotor_count * m * speed / power, 0.0)  # [1] eq. (32)
        v = airframe.forward_speed(weight, pitch, rho, spec.frontal_area, spec.drag_c1, spec.drag_c2)
    i_b_max = battery.max_battery_current(spec.capacity, spec.max_discharge_rate)
    return OperatingPoint(
        motor_speed=speed, thrust=t, total_thrust=spec.rotor_count * t, torque=m,
        motor_voltage=u_m, motor_current=i_m, duty_cycle=duty, esc_voltage=u_e, esc_current=i_e,
        battery_current=i_b, battery_voltage=np.broadcast_to(spec.battery_voltage, np.shape(i_b)), efficiency=eta,
        forward_speed=v, ground_speed=airframe.ground_speed(v, head_wind),
        motor_overcurrent=i_m > spec.motor_max_current,
        esc_overcurrent=i_e > spec.esc_max_current,
        battery_overcurrent=(spec.max_discharge_rate > 0) & (i_b > i_b_max),
        throttle_saturated=np.asarray(saturated),
        propeller_extrapolated=(spec.extrapolated(speed) if np.any(spec.speed_dependent)
                                else np.zeros(np.shape(speed), bool)))


def settled_speed(spec, speed_at, start):
    """The speed a speed-dependent propeller settles at: w = speed_at(C_T(w), C_M(w)).

    Parameters
    ----------
    spec : Propulsion
        The vehicle.
    speed_at : callable
        (C_T, C_M) -> the speed [rad/s] the chain turns at with those
        coefficients held constant (closed form).
    start : float or ndarray
        The first speed: that of the constant coefficients. [rad/s]

    Returns
    -------
    float or ndarray
        The speed, where the fixed-point iteration changed it by at most
        ``SPEED_TOLERANCE`` (relative) within ``SPEED_ITERATIONS``; nan where
        it did not settle. Each element stops at its own iteration, so that
        an array gives what each of its elements alone would. [rad/s]

    Notes
    -----
    Not in [1], whose coefficients are constant. The iteration contracts by
    about |d ln C / d ln w| / 2 per step: for measured tables and the
    calibrated Reynolds exponents (|r| <= 1) well below 1.
    """
    w = start
    active = np.ones(np.shape(start), bool)
    for _ in range(SPEED_ITERATIONS):
        new = speed_at(*spec.coefficients(w))
        with np.errstate(invalid="ignore"):
            settled = np.abs(new - w) <= SPEED_TOLERANCE * np.abs(new)
        w = np.where(active, new, w)
        active = active & ~settled
        if not np.any(active):
            return w
    return np.where(active, np.nan, w)


def throttle_speed(spec, duty):
    """Motor speed at a commanded duty cycle.

    Parameters
    ----------
    spec : Propulsion
        The vehicle.
    duty : float or array_like
        Duty cycle sigma in [0, 1]. [1]

    Returns
    -------
    float or ndarray
        Rotational speed. [rad/s]

    Notes
    -----
    [1] eqs. (30)/(33) with I_m = k w^2 / K_T + I_0 and U_m = K_E w + I_m R_m
    give K_E w + R I_m(w) = sigma U, a quadratic in w. With the loaded supply
    (reading notes), U = U_b - R_b I_control and R = R_m + R_e + sigma^2 R_b n_r;
    otherwise U = U_b and R = R_m + R_e.
    Below the duty cycle that overcomes the no-load current the motor is taken
    as stopped (w = 0), a case the paper does not treat. With the loaded
    supply, past the maximum-power point (U_e < U_b / 2, only with a battery
    resistance far above real packs') a larger duty cycle gives a lower motor
    voltage and speed.
    """
    duty = np.asarray(duty, dtype=float)
    speed = _throttle_speed(spec, duty, spec.torque_coefficient)
    if np.any(spec.speed_dependent):
        speed = np.where(spec.speed_dependent,
                         settled_speed(spec, lambda ct, cm: _throttle_speed(spec, duty, cm), speed), speed)
    return speed


def _throttle_speed(spec, duty, torque_coeff):
    """throttle_speed with the torque coefficient C_M held constant."""
    ke = spec.back_emf_constant
    k = spec.density * spec.diameter ** 5 * torque_coeff / (2 * np.pi) ** 2
    r = spec.motor_resistance + spec.esc_resistance
    u = spec.battery_voltage
    r = np.where(spec.loaded_supply, r + duty ** 2 * spec.battery_resistance * spec.rotor_count, r)
    u = np.where(spec.loaded_supply, u - spec.battery_resistance * spec.controller_current, u)
    drive = np.maximum(duty * u - r * spec.no_load_current, 0.0)
    a = r * k / ke
    # 2c / (-b - sqrt(b^2 - 4ac)) for the positive root: exact as R -> 0.
    return 2 * drive / (ke + np.sqrt(ke ** 2 + 4 * a * drive))


def throttle_point(spec, duty, weight, pitch=0.0, head_wind=0.0):
    """Operating point at a commanded duty cycle.

    Parameters
    ----------
    spec : Propulsion
        The vehicle.
    duty : float or array_like
        Duty cycle sigma, in [0, 1]. [1]
    weight : float or array_like
        Total weight, G (only the forward speed uses it). [N]
    pitch : float or array_like
        Pitch angle theta (only the forward speed uses it). [rad]
    head_wind : float or array_like
        Wind against the flight (only the ground speed uses it). [m/s]

    Returns
    -------
    OperatingPoint
    """
    duty = np.asarray(duty, dtype=float)
    return _point(spec, throttle_speed(spec, duty), duty, weight, pitch, np.zeros(duty.shape, bool),
                  head_wind=head_wind)


def trim_duty_cycle(spec, weight, pitch=0.0, climb_rate=0.0):
    """Duty cycle that holds steady flight, level or climbing, unlimited.

    Parameters
    ----------
    spec : Propulsion
        The vehicle.
    weight : float or array_like
        Total weight, G. [N]
    pitch : float or array_like
        Pitch angle theta. [rad]
    climb_rate : float or array_like
        Vertical speed, up positive. [m/s]

    Returns
    -------
    (speed, duty, climb_torque) : tuple of float or ndarray
        Rotational speed [rad/s], the duty cycle sigma it needs [1], which
        may exceed 1 (inf where the loaded battery cannot supply it), and the
        torque the climb adds to the propeller's, Delta P / w [N.m].

    Notes
    -----
    A climb keeps the thrust G / (n_r cos theta) (its drag neglected) and adds
    the power ``propeller.climb_power`` at the same speed. With
    ``forward_inflow`` the forward flight's ``propeller.forward_flight_power``
    (times ``inflow_factor``) is added the same way, at the airspeed of [1]
    eq. (37); the two are summed, as if the climb and the forward flow did
    not interact (both are small beside the hover power in the flights this
    is for). Returned with the climb's in ``climb_torque``.
    """
    t = airframe.rotor_thrust(weight, spec.rotor_count, pitch)
    speed = propeller.speed_for_thrust(t, spec.thrust_coefficient, spec.density, spec.diameter)
    if np.any(spec.speed_dependent):
        speed = np.where(spec.speed_dependent, settled_speed(
            spec, lambda ct, cm: propeller.speed_for_thrust(t, ct, spec.density, spec.diameter), speed), speed)
    _, cm = spec.coefficients(speed)
    extra = propeller.climb_power(t, climb_rate, spec.density, spec.diameter)
    if np.any(spec.forward_inflow):
        airspeed = airframe.forward_speed(weight, pitch, spec.density, spec.frontal_area, spec.drag_c1, spec.drag_c2)
        forward = spec.inflow_factor * propeller.forward_flight_power(t, airspeed, pitch, spec.density, spec.diameter)
        extra = extra + np.where(spec.forward_inflow, forward, 0.0)
    climb_torque = extra / speed
    m = propeller.torque(cm, spec.density, speed, spec.diameter) + climb_torque  # [1] (25), (39)
    ke = spec.back_emf_constant
    i_m = motor.motor_current(m, ke, spec.no_load_current)  # [1] eq. (26)
    u_m = motor.motor_voltage(speed, i_m, ke, spec.motor_resistance)
    u_eo = esc.equivalent_dc_voltage(u_m, i_m, spec.esc_resistance)
    duty = np.where(spec.loaded_supply,
                    esc.loaded_duty_cycle(u_eo, i_m, spec.rotor_count, spec.battery_voltage,
                                          spec.battery_resistance, spec.controller_current),
                    esc.duty_cycle(u_eo, spec.battery_voltage))  # [1] eqs. (18), (27)
    return speed, duty, climb_torque


def trim_point(spec, weight, pitch=0.0, climb_rate=0.0, head_wind=0.0):
    """Operating point of steady flight at a pitch (hover at pitch 0), level or climbing.

    Parameters
    ----------
    spec : Propulsion
        The vehicle.
    weight : float or array_like
        Total weight, G. [N]
    pitch : float or array_like
        Pitch angle theta, in [0, pi/2). [rad]
    climb_rate : float or array_like
        Vertical speed, up positive (see ``trim_duty_cycle``). [m/s]
    head_wind : float or array_like
        Wind against the flight (only the ground speed uses it). [m/s]

    Returns
    -------
    OperatingPoint
        Where the trim needs sigma > 1, the point at sigma = 1 with
        ``throttle_saturated`` set; its thrust then falls short of the weight
        (and the climb is not flown: that point is full throttle's).
    """
    speed, duty, climb_torque = trim_duty_cycle(spec, weight, pitch, climb_rate)
    saturated = duty > 1
    if np.any(saturated):
        speed = np.where(saturated, throttle_speed(spec, 1.0), speed)
        duty = np.minimum(duty, 1.0)
        climb_torque = np.where(saturated, 0.0, climb_torque)
    return _point(spec, speed, duty, weight, pitch, saturated, climb_torque, head_wind)
