"""The propulsion FMU's variables (both its builds', MulticopterPropulsion): names, units, ranges and defaults, in
one table; the model's parameters by the same names (``flight``, ``problems``), which the rotor-level FMU shares
(its own rows: ``fmu_src/MulticopterRotors``).

The defaults are the vehicle of [1] Tables II-V. The ranges are physical
bounds, wide enough for any multicopter; lower bounds stay well clear of zero
where a zero would be meaningless (no blade area, no voltage), so that no
parameter set the FMU accepts reaches floating-point underflow. The FMU adapter declares
these variables, checks their ranges, and converts between the units declared
here (those of the paper's tables, e.g. rpm/V, mAh) and the SI units of the
model (the factor ``to_si``). The build adds the units, descriptions and
ranges to the modelDescription.xml from this table too. No FMI code here.

One piece: the one table the propulsion FMUs, their documents and checks are generated from.
"""
from dataclasses import dataclass
from typing import Optional

from .constants import CLIMB_RATE_MAX, MAH, MINUTE, PER_HOUR, PITCH_MAX, RPM
from .messages import OUT_OF_RANGE


UNBOUNDED = 1e300  # a Variable's bound at or beyond this is none: no min or max is written for it


@dataclass(frozen=True)
class Variable:
    """One FMU variable.

    ``field`` names the :class:`~.powertrain.Propulsion` attribute (parameters) or
    the :class:`~.powertrain.OperatingPoint` attribute (outputs) it maps to;
    ``to_si`` multiplies the FMU value to give the model's SI value.
    ``low``/``high`` bound the allowed values, open where ``low_open`` or
    ``high_open``.
    """

    name: str
    type: str  # Real, Integer or Boolean
    causality: str  # parameter, input or output
    description: str
    unit: str = ""
    start: Optional[float] = None
    low: Optional[float] = None
    high: Optional[float] = None
    low_open: bool = False
    high_open: bool = False
    field: Optional[str] = None
    to_si: float = 1.0
    tunable: bool = False  # a parameter the master may change between steps
    clamped: bool = False  # an input the FMU clamps into [low, high], with a warning
    index: Optional[int] = None  # the element of an indexed parameter (``field`` is then a tuple), from 0
    least_nonzero: Optional[float] = None  # 0 is allowed, and values from here to ``high``: nothing between

    @property
    def variability(self):
        if self.causality == "parameter":
            return "tunable" if self.tunable else "fixed"
        return "continuous" if self.type == "Real" else "discrete"

    @property
    def unit_suffix(self):
        """' unit' for messages, empty for dimensionless variables."""
        return f" {self.unit}" if self.unit not in ("", "1") else ""

    def allowed(self):
        """The allowed range as text, e.g. '(0, inf) m', or '0 or [1e-06, 1]'."""
        if self.least_nonzero is not None:
            return f"0 or [{self.least_nonzero:g}, {self.high:g}]{self.unit_suffix}"
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        left = "(" if self.low_open or self.low is None else "["
        right = ")" if self.high_open or self.high is None else "]"
        return f"{left}{lo}, {hi}{right}{self.unit_suffix}"

    def problem(self, value):
        """None if ``value`` is allowed, else a message naming the variable, value and range."""
        if self.type == "Boolean":
            return None
        bad = (value != value  # NaN
               or (self.low is not None and (value < self.low or (self.low_open and value == self.low)))
               or (self.high is not None and (value > self.high or (self.high_open and value == self.high)))
               or (self.least_nonzero is not None and 0 < value < self.least_nonzero))
        if bad:
            return OUT_OF_RANGE.format(self.name, repr(value), self.unit_suffix, self.allowed())
        return None


def parameter(name, type_, description, unit, start, low=None, high=None, low_open=False,
              high_open=False, field=None, to_si=1.0, tunable=False, index=None, least_nonzero=None):
    """A parameter's row of a variable table (this one, and the rotor-level FMU's)."""
    return Variable(name, type_, "parameter", description, unit, start, low, high, low_open,
                    high_open, field, to_si, tunable, index=index, least_nonzero=least_nonzero)


# A given coefficient below this is no coefficient a propeller has (UIUC's smallest C_P is about 0.005): 0
# means the model's own, and values in between are refused, so that no parameter set reaches a subnormal.
LEAST_COEFFICIENT = 1e-6
# Points of a measured C_T, C_P table (FMI 2 has no arrays: indexed scalars, [1]-based as FMI's structured
# names are); a UIUC static run has up to about 20.
TABLE_POINTS = 24


def _table():
    """propeller.table[k].speed, .thrust_coefficient, .power_coefficient for k = 1 .. TABLE_POINTS."""
    rows = []
    for k in range(TABLE_POINTS):
        name = f"propeller.table[{k + 1}]"
        rows += [
            parameter(f"{name}.speed", "Real", f"Speed of point {k + 1} of the measured propeller table (used when "
               f"k <= propeller.table_points; rising); tunable", "rpm", 0.0, 0.0, 1e6, field="table_speed",
               to_si=RPM, tunable=True, index=k),
            parameter(f"{name}.thrust_coefficient", "Real", f"C_T of T = C_T rho n^2 D_p^4 at point {k + 1}; tunable",
               "1", 0.0, 0.0, 1.0, field="table_thrust", tunable=True, index=k, least_nonzero=LEAST_COEFFICIENT),
            parameter(f"{name}.power_coefficient", "Real", f"C_P of M = C_P / (2 pi) rho n^2 D_p^5 at point {k + 1}; "
               f"tunable", "1", 0.0, 0.0, 1.0, field="table_power", tunable=True, index=k,
               least_nonzero=LEAST_COEFFICIENT),
        ]
    return tuple(rows)


def output(name, type_, description, unit="", field=None, to_si=1.0, low=None, high=None, index=None):
    """An output's row of a variable table: ``field`` (default: its name) is the point's field it reads."""
    return Variable(name, type_, "output", description, unit, None, low, high,
                    field=field or name, to_si=to_si, index=index)


PARAMETERS = (
    parameter("environment.altitude", "Real", "Flight altitude above sea level, h ([1] eq. 4); tunable", "m", 10.0,
       -500.0, 11000.0, field="altitude", tunable=True),
    parameter("environment.temperature", "Real", "Air temperature, T_t ([1] eq. 3); tunable", "degC", 25.0,
       -60.0, 60.0, field="temperature", tunable=True),
    parameter("vehicle.rotor_count", "Integer", "Number of rotors (and ESCs), n_r", "", 4, 1, 64,
       field="rotor_count"),
    parameter("vehicle.frontal_area", "Real",
       "Maximum cross-sectional area S of [1] eq. 37 (not published; the default is fitted to Table V's V_max)",
       "m2", 0.1005, 1e-4, 100.0, field="frontal_area"),
    parameter("vehicle.drag_c1", "Real", "Airframe drag parameter C_1 of [1] eq. 67", "1", 3.0, 0.0, 100.0,
       field="drag_c1"),
    parameter("vehicle.drag_c2", "Real", "Airframe drag parameter C_2 of [1] eq. 67", "1", 1.5, 1e-3, 100.0,
       field="drag_c2"),
    parameter("vehicle.controller_current", "Real", "Flight-controller current, I_control ([1] eq. 17)", "A", 1.0,
       0.0, 1000.0, field="controller_current"),
    parameter("vehicle.forward_inflow", "Boolean",
       "true: a trim in forward flight adds the rotors' power change from momentum theory (Glauert's inflow at the "
       "airspeed of [1] eq. 37) times vehicle.inflow_factor; false: the hover power at the thrust, as [1]", "", False,
       field="forward_inflow"),
    parameter("vehicle.inflow_factor", "Real",
       "k_f: the share of the momentum-theory power change in forward flight that the vehicle realises "
       "(1: isolated ideal rotors; fitted to flight logs, it takes up the rotors' interference)", "1", 1.0, 0.0, 2.0,
       field="inflow_factor"),
    parameter("propeller.diameter", "Real", "Propeller diameter, D_p", "m", 0.254, 0.01, 10.0,
       field="diameter"),
    parameter("propeller.pitch", "Real", "Propeller geometric pitch, H_p", "m", 0.1143, 0.001, 10.0,
       field="pitch"),
    parameter("propeller.blade_count", "Integer", "Number of blades, B_p", "", 2, 1, 12, field="blade_count"),
    parameter("propeller.aspect_ratio", "Real", "Blade aspect ratio A = D_p / c_p ([1] eq. 8: 5 to 8)", "1", 5.0,
       0.1, 100.0, field="aspect_ratio"),
    parameter("propeller.downwash_factor", "Real", "Downwash correction factor epsilon ([1] eq. 8: 0.85 to 0.95)",
       "1", 0.85, 0.01, 1.0, field="downwash_factor"),
    parameter("propeller.area_correction", "Real",
       "Correction coefficient of the blade airfoil area lambda ([1] eq. 8: 0.7 to 0.9)", "1", 0.75,
       0.01, 1.0, field="area_correction"),
    parameter("propeller.position_coefficient", "Real",
       "Position coefficient zeta of the mean blade airspeed ([1] eq. 8: 0.4 to 0.7)", "1", 0.5,
       0.01, 1.0, field="position_coefficient"),
    # up to 2, as the calibration fits it (validation/readers/propeller_data.FITTED): a fitted e above 1 is less
    # induced drag than [1] eq. (6) gives, which families and the database model need
    parameter("propeller.oswald_factor", "Real", "Oswald factor e ([1] eq. 8: 0.7 to 0.9; calibrated up to 2)", "1", 0.83,
       0.01, 2.0, field="oswald_factor"),
    parameter("propeller.zero_lift_drag", "Real", "Zero-lift drag coefficient C_fd ([1] eq. 8: 0.015)", "1", 0.015,
       0.0, 1.0, field="zero_lift_drag"),
    parameter("propeller.zero_lift_angle", "Real", "Zero-lift angle of attack alpha_0 ([1] eq. 8: -pi/36 to 0)",
       "rad", 0.0, -0.5, 0.5, field="zero_lift_angle"),
    parameter("propeller.lift_slope", "Real", "Slope of the lift curve K_0 ([1] eq. 8: 6.11)", "1/rad", 6.11,
       0.1, 20.0, field="lift_slope"),
    parameter("propeller.thrust_coefficient", "Real",
       "Thrust coefficient C_T of T = C_T rho n^2 D_p^4 (measured or calibrated); 0 = [1] eq. 6; tunable", "1", 0.0,
       0.0, 1.0, field="given_thrust_coefficient", tunable=True),
    parameter("propeller.power_coefficient", "Real",
       "Power coefficient C_P of M = C_P / (2 pi) rho n^2 D_p^5 (measured or calibrated); 0 = [1] eq. 6; tunable",
       "1", 0.0, 0.0, 1.0, field="given_power_coefficient", tunable=True, least_nonzero=LEAST_COEFFICIENT),
    parameter("propeller.table_points", "Integer",
       "Points of the measured C_T, C_P table in use, linear in the speed and held beyond its ends; 0 = no "
       "table; tunable", "", 0, 0, TABLE_POINTS, field="table_points", tunable=True),
    parameter("propeller.reynolds_thrust_exponent", "Real",
       "Exponent r_T of the Reynolds factor (n D_p^2 / (n_ref D_ref^2))^r_T on C_T (a calibrated family); "
       "0 = none; tunable", "1", 0.0, -1.0, 1.0, field="reynolds_thrust", tunable=True),
    parameter("propeller.reynolds_power_exponent", "Real",
       "Exponent r_P of the Reynolds factor on C_P (a calibrated family); 0 = none; tunable", "1", 0.0, -1.0,
       1.0, field="reynolds_power", tunable=True),
    parameter("propeller.reynolds_reference_speed", "Real", "n_ref of the Reynolds factor; tunable", "rpm", 4000.0,
       1.0, 1e6, field="reynolds_speed", to_si=RPM, tunable=True),
    parameter("propeller.reynolds_reference_diameter", "Real", "D_ref of the Reynolds factor; tunable", "m", 0.254,
       0.01, 10.0, field="reynolds_diameter", tunable=True),
    parameter("propeller.data_speed_min", "Real",
       "Lowest speed of the data the coefficients come from (a calibrated family; a table's are its own "
       "ends); below it propeller_extrapolated; tunable", "rpm", 0.0, 0.0, 1e6, field="data_speed_min",
       to_si=RPM, tunable=True),
    parameter("propeller.data_speed_max", "Real",
       "Highest speed of that data; above it propeller_extrapolated; 0 = no limit; tunable", "rpm", 0.0, 0.0,
       1e6, field="data_speed_max", to_si=RPM, tunable=True),
    *_table(),
    parameter("motor.kv", "Real", "Nominal no-load motor constant, K_V0", "rpm/V", 890.0, 1.0, 1e5,
       field="kv", to_si=RPM),
    parameter("motor.max_current", "Real", "Maximum motor current, I_mMax", "A", 19.0, 0.0, 1e4, low_open=True,
       field="motor_max_current"),
    parameter("motor.no_load_current", "Real", "Nominal no-load current, I_m0", "A", 0.5, 0.0, 1e3,
       field="no_load_current"),
    parameter("motor.no_load_voltage", "Real", "Nominal no-load voltage, U_m0", "V", 10.0, 0.1, 1e4,
       field="no_load_voltage"),
    parameter("motor.resistance", "Real", "Motor resistance, R_m", "Ohm", 0.101, 0.0, 100.0,
       field="motor_resistance"),
    parameter("esc.max_current", "Real", "Maximum ESC current, I_eMax", "A", 30.0, 0.0, 1e4, low_open=True,
       field="esc_max_current"),
    parameter("esc.resistance", "Real", "ESC resistance, R_e", "Ohm", 0.008, 0.0, 100.0, field="esc_resistance"),
    parameter("esc.loaded_supply", "Boolean",
       "true: the duty cycle is taken against the loaded ESC input U_e = U_b - I_b R_b; "
       "false: against U_b, the approximation of [1] eq. 13", "", True, field="loaded_supply"),
    parameter("battery.capacity", "Real", "Battery capacity, C_b", "mAh", 5000.0, 1.0, 1e7,
       field="capacity", to_si=MAH),
    parameter("battery.voltage", "Real", "Battery voltage, U_b", "V", 12.0, 0.1, 1e4,
       field="battery_voltage"),
    parameter("battery.resistance", "Real", "Battery resistance, R_b", "Ohm", 0.01, 0.0, 100.0,
       field="battery_resistance"),
    parameter("battery.max_discharge_rate", "Real",
       "Maximum discharge rate K_b (the 'C' rating); 0 = not rated, no over-current check", "1/h", 45.0,
       0.0, 1e4, field="max_discharge_rate", to_si=PER_HOUR),
    parameter("battery.reserve_fraction", "Real", "Reserve C_min / C_b kept at the end of a flight ([1] eq. 22)", "1",
       0.2, 0.0, 1.0, high_open=True, field="reserve_fraction"),
    parameter("battery.initial_state_of_charge", "Real", "State of charge at the start", "1", 1.0, 0.0, 1.0,
       low_open=True, field="initial_state_of_charge"),
    # The discharge curve of Tremblay & Dessaint (2009); the defaults are a LiPo cell read from ArduPilot's
    # SITL table of resting voltage against state of charge (README, "Battery voltage").
    parameter("battery.discharge_curve", "Boolean",
       "true: U_b follows the charge on the discharge curve of the cell_* points; false: the constant "
       "battery.voltage of [1]", "", False, field="discharge_curve"),
    parameter("battery.cell_count", "Integer", "Cells in series, n_s (with the discharge curve)", "", 3, 1, 100,
       field="cell_count"),
    parameter("battery.cell_full_voltage", "Real", "Voltage of a full cell, V_full (discharge curve)", "V", 4.173,
       0.1, 10.0, field="cell_full_voltage"),
    parameter("battery.cell_exponential_voltage", "Real",
       "Cell voltage at the end of the exponential zone, V_exp (discharge curve)", "V", 4.085, 0.1, 10.0,
       field="cell_exponential_voltage"),
    parameter("battery.cell_exponential_charge", "Real",
       "Fraction of the capacity drawn at V_exp, f_exp (discharge curve)", "1", 0.0769, 0.0, 1.0,
       low_open=True, high_open=True, field="cell_exponential_charge"),
    parameter("battery.cell_nominal_voltage", "Real",
       "Cell voltage at the end of the nominal zone, V_nom (discharge curve)", "V", 3.462, 0.1, 10.0,
       field="cell_nominal_voltage"),
    parameter("battery.cell_nominal_charge", "Real",
       "Fraction of the capacity drawn at V_nom, f_nom (discharge curve)", "1", 0.7692, 0.0, 1.0,
       low_open=True, high_open=True, field="cell_nominal_charge"),
)

INPUTS = (
    Variable("throttle", "Real", "input",
             "Commanded duty cycle sigma, used when trim = false; clamped to [0, 1]", "1", 0.5, 0.0, 1.0,
             clamped=True),
    Variable("pitch", "Real", "input",
             f"Pitch angle theta of steady level flight; clamped to [0, {PITCH_MAX:g}]", "rad", 0.0, 0.0, PITCH_MAX,
             clamped=True),
    Variable("weight", "Real", "input", "Total weight G of the vehicle with its payload", "N", 14.7, 0.0,
             1e6, low_open=True),
    Variable("trim", "Boolean", "input",
             "true: the duty cycle that holds steady level flight at pitch with weight is found "
             "([1] Problems 1, 4); false: throttle drives the chain ([1] Problems 2, 3)", "", True),
    Variable("climb_rate", "Real", "input",
             "Vertical speed v_c, up positive, flown in trim mode (momentum theory; descent at hover power)",
             "m/s", 0.0, -CLIMB_RATE_MAX, CLIMB_RATE_MAX),
    Variable("head_wind", "Real", "input",
             "Wind against the direction of flight w (negative: a tail wind); ground_speed = forward_speed - w",
             "m/s", 0.0, -100.0, 100.0),
)

OUTPUTS = (
    output("motor_speed", "Real", "Motor speed N", "rpm", to_si=RPM, low=0.0),
    output("thrust", "Real", "Thrust of one rotor T ([1] eq. 1)", "N", low=0.0),
    output("total_thrust", "Real", "Thrust of all rotors n_r T", "N", low=0.0),
    output("torque", "Real", "Propeller torque M ([1] eq. 2)", "N.m", low=0.0),
    output("motor_voltage", "Real", "Equivalent motor voltage U_m ([1] eq. 10)", "V"),
    output("motor_current", "Real", "Equivalent motor current I_m ([1] eq. 10)", "A"),
    output("duty_cycle", "Real", "ESC duty cycle sigma applied ([1] eq. 13)", "1", low=0.0, high=1.0),
    output("esc_voltage", "Real", "ESC input voltage U_e ([1] eq. 16)", "V"),
    output("esc_current", "Real", "ESC input current I_e of one rotor ([1] eq. 14)", "A"),
    output("battery_current", "Real", "Battery current I_b ([1] eq. 17)", "A"),
    output("battery_voltage", "Real", "Battery voltage U_b at the present charge (battery.voltage without the "
       "discharge curve)", "V", low=0.0),
    output("efficiency", "Real", "System efficiency eta, propeller power over battery power ([1] eq. 32)", "1"),
    output("forward_speed", "Real", "Steady level-flight speed V at the pitch ([1] eq. 37)", "m/s", low=0.0),
    output("ground_speed", "Real", "Speed over the ground, forward_speed - head_wind", "m/s"),
    output("remaining_capacity", "Real", "Charge left in the battery", "mAh", to_si=MAH, low=0.0),
    output("state_of_charge", "Real", "Charge left over capacity", "1", low=0.0, high=1.0),
    output("remaining_endurance", "Real",
       "Time to the reserve at the present battery current ([1] eq. 22 on the remaining charge); "
       "inf when no current flows", "min",
       to_si=MINUTE, low=0.0),
    output("distance", "Real", "Distance flown over the ground, the integral of ground_speed (a continuous state "
       "in Model Exchange)", "m"),
    output("charge_drawn", "Real", "Charge drawn from the battery since the start, the integral of battery_current "
       "(a continuous state in Model Exchange)", "C", low=0.0),
    output("motor_overcurrent", "Boolean", "motor_current exceeds motor.max_current ([1] eq. 57)"),
    output("esc_overcurrent", "Boolean", "esc_current exceeds esc.max_current ([1] eq. 15)"),
    output("battery_overcurrent", "Boolean",
       "battery_current exceeds battery.capacity * battery.max_discharge_rate ([1] eq. 23)"),
    output("throttle_saturated", "Boolean", "The trim needs a duty cycle above 1; 1 is applied"),
    output("propeller_extrapolated", "Boolean",
       "The motor speed lies outside the speeds the propeller's coefficients come from (the table's ends, "
       "or propeller.data_speed_min/max): the table's end is held, the calibrated model extrapolated"),
    output("reserve_reached", "Boolean", "The charge has reached the reserve battery.reserve_fraction * capacity"),
)

# The experiment both FMUs suggest to a host that asks (a modelDescription's DefaultExperiment): half an hour,
# longer than any shipped vehicle hovers (27 min at most), at the 1 s step Problem 1 flies the discharge curve
# with and missions default to; at it the explicit Euler of the charge reaches the reserve within about 1e-4 of
# an exact integral (1.2e-4 late on the default vehicle: tests/test_model_exchange.py), which Model Exchange removes.
# Both FMUs' modelDescription description and author.
DESCRIPTION = ("Propulsion chain of an electric multicopter (propeller, motor, ESC, battery) after "
               "Shi, Dai, Zhang, Quan, IEEE/ASME Trans. Mechatronics 22(3), 2017")
AUTHOR = "multicopter-fmu contributors"
DEFAULT_EXPERIMENT = {"start_time": 0.0, "stop_time": 1800.0, "step_size": 1.0}

VARIABLES = PARAMETERS + INPUTS + OUTPUTS
BY_NAME = {v.name: v for v in VARIABLES}
# The event indicators of both FMUs on the chain (fmu_src/chain/chain.c: charge_indicators, in order), as FMI 3 exposes
# them: (name, unit, description).
INDICATORS = (("reserve_margin", "C", "Event indicator: the charge above the reserve "
               "(initial charge - charge_drawn - reserve); crosses 0 when the reserve is reached"),
              ("charge_margin", "C", "Event indicator: the charge left (initial charge - charge_drawn); "
               "crosses 0 when the battery is empty"))


# Each unit of the table, in SI base units (kg, m, s, A, K, rad) and factor
# (offset for degC), for the modelDescription's UnitDefinitions.
UNITS = {
    "m": dict(m=1),
    "m2": dict(m=2),
    "degC": dict(K=1, offset=273.15),
    "A": dict(A=1),
    "V": dict(kg=1, m=2, s=-3, A=-1),
    "Ohm": dict(kg=1, m=2, s=-3, A=-2),
    "rad": dict(rad=1),
    "1/rad": dict(rad=-1),
    "rpm/V": dict(kg=-1, m=-2, s=2, A=1, rad=1, factor=RPM),
    "rpm": dict(s=-1, rad=1, factor=RPM),
    "mAh": dict(s=1, A=1, factor=MAH),
    "C": dict(s=1, A=1),
    "1/h": dict(s=-1, factor=PER_HOUR),
    "N": dict(kg=1, m=1, s=-2),
    "N.m": dict(kg=1, m=2, s=-2),
    "m/s": dict(m=1, s=-1),
    "min": dict(s=1, factor=MINUTE),
    "1": dict(),
    "rpm/s": dict(s=-2, rad=1, factor=RPM),
    "kg.m2": dict(kg=1, m=2),
}
