"""The FMU's variables: names, units, ranges and defaults, in one table.

The defaults are the vehicle of [1] Tables II-V. The ranges are physical
bounds, wide enough for any multicopter; lower bounds stay well clear of zero
where a zero would be meaningless (no blade area, no voltage), so that no
parameter set the FMU accepts reaches floating-point underflow. The FMU adapter declares
these variables, checks their ranges, and converts between the units declared
here (those of the paper's tables, e.g. rpm/V, mAh) and the SI units of the
model (the factor ``to_si``). The build adds the units, descriptions and
ranges to the modelDescription.xml from this table too. No FMI code here.

One piece: the one table every FMU, document and check is generated from.
"""
import math
from dataclasses import dataclass
from typing import Optional

from .messages import OUT_OF_RANGE
from .propeller import REFERENCE_INERTIA

RPM = 2 * math.pi / 60  # [rad/s] per rpm
MAH = 3.6  # [C] per mAh
PER_HOUR = 1 / 3600  # [1/s] per 1/h
MINUTE = 60.0  # [s] per min
G = 9.8  # [m/s2]: the paper's g: a mass given for a weight, and its kg of maximum load (reproduces Table IV)
PITCH_MAX = 1.5  # [rad]: the pitch input is clamped to [0, PITCH_MAX], short of pi/2
CLIMB_RATE_MAX = 50.0  # [m/s]: climb_rate is allowed in [-CLIMB_RATE_MAX, CLIMB_RATE_MAX]


@dataclass(frozen=True)
class Variable:
    """One FMU variable.

    ``field`` names the :class:`~.chain.Propulsion` attribute (parameters) or
    the :class:`~.chain.OperatingPoint` attribute (outputs) it maps to;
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


def _p(name, type_, description, unit, start, low=None, high=None, low_open=False,
       high_open=False, field=None, to_si=1.0, tunable=False, index=None, least_nonzero=None):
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
            _p(f"{name}.speed", "Real", f"Speed of point {k + 1} of the measured propeller table (used when "
               f"k <= propeller.table_points; rising); tunable", "rpm", 0.0, 0.0, 1e6, field="table_speed",
               to_si=RPM, tunable=True, index=k),
            _p(f"{name}.thrust_coefficient", "Real", f"C_T of T = C_T rho n^2 D_p^4 at point {k + 1}; tunable",
               "1", 0.0, 0.0, 1.0, field="table_thrust", tunable=True, index=k, least_nonzero=LEAST_COEFFICIENT),
            _p(f"{name}.power_coefficient", "Real", f"C_P of M = C_P / (2 pi) rho n^2 D_p^5 at point {k + 1}; "
               f"tunable", "1", 0.0, 0.0, 1.0, field="table_power", tunable=True, index=k,
               least_nonzero=LEAST_COEFFICIENT),
        ]
    return tuple(rows)


def _o(name, type_, description, unit="", field=None, to_si=1.0, low=None, high=None, index=None):
    return Variable(name, type_, "output", description, unit, None, low, high,
                    field=field or name, to_si=to_si, index=index)


PARAMETERS = (
    _p("environment.altitude", "Real", "Flight altitude above sea level, h ([1] eq. 4); tunable", "m", 10.0,
       -500.0, 11000.0, field="altitude", tunable=True),
    _p("environment.temperature", "Real", "Air temperature, T_t ([1] eq. 3); tunable", "degC", 25.0,
       -60.0, 60.0, field="temperature", tunable=True),
    _p("vehicle.rotor_count", "Integer", "Number of rotors (and ESCs), n_r", "", 4, 1, 64,
       field="rotor_count"),
    _p("vehicle.frontal_area", "Real",
       "Maximum cross-sectional area S of [1] eq. 37 (not published; the default is fitted to Table V's V_max)",
       "m2", 0.1005, 1e-4, 100.0, field="frontal_area"),
    _p("vehicle.drag_c1", "Real", "Airframe drag parameter C_1 of [1] eq. 67", "1", 3.0, 0.0, 100.0,
       field="drag_c1"),
    _p("vehicle.drag_c2", "Real", "Airframe drag parameter C_2 of [1] eq. 67", "1", 1.5, 1e-3, 100.0,
       field="drag_c2"),
    _p("vehicle.controller_current", "Real", "Flight-controller current, I_control ([1] eq. 17)", "A", 1.0,
       0.0, 1000.0, field="controller_current"),
    _p("vehicle.forward_inflow", "Boolean",
       "true: a trim in forward flight adds the rotors' power change from momentum theory (Glauert's inflow at the "
       "airspeed of [1] eq. 37) times vehicle.inflow_factor; false: the hover power at the thrust, as [1]", "", False,
       field="forward_inflow"),
    _p("vehicle.inflow_factor", "Real",
       "k_f: the share of the momentum-theory power change in forward flight that the vehicle realises "
       "(1: isolated ideal rotors; fitted to flight logs, it takes up the rotors' interference)", "1", 1.0, 0.0, 2.0,
       field="inflow_factor"),
    _p("propeller.diameter", "Real", "Propeller diameter, D_p", "m", 0.254, 0.01, 10.0,
       field="diameter"),
    _p("propeller.pitch", "Real", "Propeller geometric pitch, H_p", "m", 0.1143, 0.001, 10.0,
       field="pitch"),
    _p("propeller.blade_count", "Integer", "Number of blades, B_p", "", 2, 1, 12, field="blade_count"),
    _p("propeller.aspect_ratio", "Real", "Blade aspect ratio A = D_p / c_p ([1] eq. 8: 5 to 8)", "1", 5.0,
       0.1, 100.0, field="aspect_ratio"),
    _p("propeller.downwash_factor", "Real", "Downwash correction factor epsilon ([1] eq. 8: 0.85 to 0.95)",
       "1", 0.85, 0.01, 1.0, field="downwash_factor"),
    _p("propeller.area_correction", "Real",
       "Correction coefficient of the blade airfoil area lambda ([1] eq. 8: 0.7 to 0.9)", "1", 0.75,
       0.01, 1.0, field="area_correction"),
    _p("propeller.position_coefficient", "Real",
       "Position coefficient zeta of the mean blade airspeed ([1] eq. 8: 0.4 to 0.7)", "1", 0.5,
       0.01, 1.0, field="position_coefficient"),
    # up to 2, as the calibration fits it (validation/readers/propeller_data.FITTED): a fitted e above 1 is less
    # induced drag than [1] eq. (6) gives, which families and the database model need
    _p("propeller.oswald_factor", "Real", "Oswald factor e ([1] eq. 8: 0.7 to 0.9; calibrated up to 2)", "1", 0.83,
       0.01, 2.0, field="oswald_factor"),
    _p("propeller.zero_lift_drag", "Real", "Zero-lift drag coefficient C_fd ([1] eq. 8: 0.015)", "1", 0.015,
       0.0, 1.0, field="zero_lift_drag"),
    _p("propeller.zero_lift_angle", "Real", "Zero-lift angle of attack alpha_0 ([1] eq. 8: -pi/36 to 0)",
       "rad", 0.0, -0.5, 0.5, field="zero_lift_angle"),
    _p("propeller.lift_slope", "Real", "Slope of the lift curve K_0 ([1] eq. 8: 6.11)", "1/rad", 6.11,
       0.1, 20.0, field="lift_slope"),
    _p("propeller.thrust_coefficient", "Real",
       "Thrust coefficient C_T of T = C_T rho n^2 D_p^4 (measured or calibrated); 0 = [1] eq. 6; tunable", "1", 0.0,
       0.0, 1.0, field="given_thrust_coefficient", tunable=True),
    _p("propeller.power_coefficient", "Real",
       "Power coefficient C_P of M = C_P / (2 pi) rho n^2 D_p^5 (measured or calibrated); 0 = [1] eq. 6; tunable",
       "1", 0.0, 0.0, 1.0, field="given_power_coefficient", tunable=True, least_nonzero=LEAST_COEFFICIENT),
    _p("propeller.table_points", "Integer",
       "Points of the measured C_T, C_P table in use, linear in the speed and held beyond its ends; 0 = no "
       "table; tunable", "", 0, 0, TABLE_POINTS, field="table_points", tunable=True),
    _p("propeller.reynolds_thrust_exponent", "Real",
       "Exponent r_T of the Reynolds factor (n D_p^2 / (n_ref D_ref^2))^r_T on C_T (a calibrated family); "
       "0 = none; tunable", "1", 0.0, -1.0, 1.0, field="reynolds_thrust", tunable=True),
    _p("propeller.reynolds_power_exponent", "Real",
       "Exponent r_P of the Reynolds factor on C_P (a calibrated family); 0 = none; tunable", "1", 0.0, -1.0,
       1.0, field="reynolds_power", tunable=True),
    _p("propeller.reynolds_reference_speed", "Real", "n_ref of the Reynolds factor; tunable", "rpm", 4000.0,
       1.0, 1e6, field="reynolds_speed", to_si=RPM, tunable=True),
    _p("propeller.reynolds_reference_diameter", "Real", "D_ref of the Reynolds factor; tunable", "m", 0.254,
       0.01, 10.0, field="reynolds_diameter", tunable=True),
    _p("propeller.data_speed_min", "Real",
       "Lowest speed of the data the coefficients come from (a calibrated family; a table's are its own "
       "ends); below it propeller_extrapolated; tunable", "rpm", 0.0, 0.0, 1e6, field="data_speed_min",
       to_si=RPM, tunable=True),
    _p("propeller.data_speed_max", "Real",
       "Highest speed of that data; above it propeller_extrapolated; 0 = no limit; tunable", "rpm", 0.0, 0.0,
       1e6, field="data_speed_max", to_si=RPM, tunable=True),
    *_table(),
    _p("motor.kv", "Real", "Nominal no-load motor constant, K_V0", "rpm/V", 890.0, 1.0, 1e5,
       field="kv", to_si=RPM),
    _p("motor.max_current", "Real", "Maximum motor current, I_mMax", "A", 19.0, 0.0, 1e4, low_open=True,
       field="motor_max_current"),
    _p("motor.no_load_current", "Real", "Nominal no-load current, I_m0", "A", 0.5, 0.0, 1e3,
       field="no_load_current"),
    _p("motor.no_load_voltage", "Real", "Nominal no-load voltage, U_m0", "V", 10.0, 0.1, 1e4,
       field="no_load_voltage"),
    _p("motor.resistance", "Real", "Motor resistance, R_m", "Ohm", 0.101, 0.0, 100.0,
       field="motor_resistance"),
    _p("esc.max_current", "Real", "Maximum ESC current, I_eMax", "A", 30.0, 0.0, 1e4, low_open=True,
       field="esc_max_current"),
    _p("esc.resistance", "Real", "ESC resistance, R_e", "Ohm", 0.008, 0.0, 100.0, field="esc_resistance"),
    _p("esc.loaded_supply", "Boolean",
       "true: the duty cycle is taken against the loaded ESC input U_e = U_b - I_b R_b; "
       "false: against U_b, the approximation of [1] eq. 13", "", True, field="loaded_supply"),
    _p("battery.capacity", "Real", "Battery capacity, C_b", "mAh", 5000.0, 1.0, 1e7,
       field="capacity", to_si=MAH),
    _p("battery.voltage", "Real", "Battery voltage, U_b", "V", 12.0, 0.1, 1e4,
       field="battery_voltage"),
    _p("battery.resistance", "Real", "Battery resistance, R_b", "Ohm", 0.01, 0.0, 100.0,
       field="battery_resistance"),
    _p("battery.max_discharge_rate", "Real",
       "Maximum discharge rate K_b (the 'C' rating); 0 = not rated, no over-current check", "1/h", 45.0,
       0.0, 1e4, field="max_discharge_rate", to_si=PER_HOUR),
    _p("battery.reserve_fraction", "Real", "Reserve C_min / C_b kept at the end of a flight ([1] eq. 22)", "1",
       0.2, 0.0, 1.0, high_open=True, field="reserve_fraction"),
    _p("battery.initial_state_of_charge", "Real", "State of charge at the start", "1", 1.0, 0.0, 1.0,
       low_open=True, field="initial_state_of_charge"),
    # The discharge curve of Tremblay & Dessaint (2009); the defaults are a LiPo cell read from ArduPilot's
    # SITL table of resting voltage against state of charge (README, "Battery voltage").
    _p("battery.discharge_curve", "Boolean",
       "true: U_b follows the charge on the discharge curve of the cell_* points; false: the constant "
       "battery.voltage of [1]", "", False, field="discharge_curve"),
    _p("battery.cell_count", "Integer", "Cells in series, n_s (with the discharge curve)", "", 3, 1, 100,
       field="cell_count"),
    _p("battery.cell_full_voltage", "Real", "Voltage of a full cell, V_full (discharge curve)", "V", 4.173,
       0.1, 10.0, field="cell_full_voltage"),
    _p("battery.cell_exponential_voltage", "Real",
       "Cell voltage at the end of the exponential zone, V_exp (discharge curve)", "V", 4.085, 0.1, 10.0,
       field="cell_exponential_voltage"),
    _p("battery.cell_exponential_charge", "Real",
       "Fraction of the capacity drawn at V_exp, f_exp (discharge curve)", "1", 0.0769, 0.0, 1.0,
       low_open=True, high_open=True, field="cell_exponential_charge"),
    _p("battery.cell_nominal_voltage", "Real",
       "Cell voltage at the end of the nominal zone, V_nom (discharge curve)", "V", 3.462, 0.1, 10.0,
       field="cell_nominal_voltage"),
    _p("battery.cell_nominal_charge", "Real",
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
    _o("motor_speed", "Real", "Motor speed N", "rpm", to_si=RPM, low=0.0),
    _o("thrust", "Real", "Thrust of one rotor T ([1] eq. 1)", "N", low=0.0),
    _o("total_thrust", "Real", "Thrust of all rotors n_r T", "N", low=0.0),
    _o("torque", "Real", "Propeller torque M ([1] eq. 2)", "N.m", low=0.0),
    _o("motor_voltage", "Real", "Equivalent motor voltage U_m ([1] eq. 10)", "V"),
    _o("motor_current", "Real", "Equivalent motor current I_m ([1] eq. 10)", "A"),
    _o("duty_cycle", "Real", "ESC duty cycle sigma applied ([1] eq. 13)", "1", low=0.0, high=1.0),
    _o("esc_voltage", "Real", "ESC input voltage U_e ([1] eq. 16)", "V"),
    _o("esc_current", "Real", "ESC input current I_e of one rotor ([1] eq. 14)", "A"),
    _o("battery_current", "Real", "Battery current I_b ([1] eq. 17)", "A"),
    _o("battery_voltage", "Real", "Battery voltage U_b at the present charge (battery.voltage without the "
       "discharge curve)", "V", low=0.0),
    _o("efficiency", "Real", "System efficiency eta, propeller power over battery power ([1] eq. 32)", "1"),
    _o("forward_speed", "Real", "Steady level-flight speed V at the pitch ([1] eq. 37)", "m/s", low=0.0),
    _o("ground_speed", "Real", "Speed over the ground, forward_speed - head_wind", "m/s"),
    _o("remaining_capacity", "Real", "Charge left in the battery", "mAh", to_si=MAH, low=0.0),
    _o("state_of_charge", "Real", "Charge left over capacity", "1", low=0.0, high=1.0),
    _o("remaining_endurance", "Real",
       "Time to the reserve at the present battery current ([1] eq. 22 on the remaining charge); "
       "inf when no current flows", "min",
       to_si=MINUTE, low=0.0),
    _o("distance", "Real", "Distance flown over the ground, the integral of ground_speed (a continuous state "
       "in Model Exchange)", "m"),
    _o("charge_drawn", "Real", "Charge drawn from the battery since the start, the integral of battery_current "
       "(a continuous state in Model Exchange)", "C", low=0.0),
    _o("motor_overcurrent", "Boolean", "motor_current exceeds motor.max_current ([1] eq. 57)"),
    _o("esc_overcurrent", "Boolean", "esc_current exceeds esc.max_current ([1] eq. 15)"),
    _o("battery_overcurrent", "Boolean",
       "battery_current exceeds battery.capacity * battery.max_discharge_rate ([1] eq. 23)"),
    _o("throttle_saturated", "Boolean", "The trim needs a duty cycle above 1; 1 is applied"),
    _o("propeller_extrapolated", "Boolean",
       "The motor speed lies outside the speeds the propeller's coefficients come from (the table's ends, "
       "or propeller.data_speed_min/max): the table's end is held, the calibrated model extrapolated"),
    _o("reserve_reached", "Boolean", "The charge has reached the reserve battery.reserve_fraction * capacity"),
)

# ---- the rotor-level FMU (MulticopterRotors): the propulsion's parameters, and a command and outputs per rotor ----
ROTORS = 8  # rotors the rotor-level FMU has variables for: up to an octocopter; those above vehicle.rotor_count are idle
# The default vehicle's rotor inertia about its axis, an estimate (no datasheet gives it): propeller.REFERENCE_INERTIA.
ROTOR_INERTIA = REFERENCE_INERTIA  # [kg.m2]


def _rotor_parameters():
    rows = [_p("rotor.inertia", "Real", "Moment of inertia J of each rotor (motor rotor and propeller) about its axis "
               "(default: an estimate for the default vehicle, propeller.py)", "kg.m2", ROTOR_INERTIA, 1e-9, 100.0,
               field="inertia"),
            _p("rotor.initial_speed", "Real", "Speed every rotor starts at (0: at rest)", "rpm", 0.0, 0.0, 1e6,
               field="initial_speed", to_si=RPM)]
    rows += [_p(f"rotor[{k}].direction", "Integer", f"Spin direction of rotor {k}: 1 counter-clockwise seen from "
                f"above (about the body's up axis), -1 clockwise; the default alternates as an X quadrotor's, rotors "
                f"numbered clockwise from the front right", "", 1 if k % 2 else -1, -1, 1, field="direction",
                index=k - 1) for k in range(1, ROTORS + 1)]
    return tuple(rows)


def _rotor_inputs():
    rows = []
    for k in range(1, ROTORS + 1):
        rows += [Variable(f"rotor[{k}].throttle", "Real", "input", f"Duty cycle sigma commanded to rotor {k}'s ESC; "
                          "clamped to [0, 1]", "1", 0.0, 0.0, 1.0, clamped=True, field="throttle", index=k - 1),
                 Variable(f"rotor[{k}].axial_speed", "Real", "input", f"The air's speed along rotor {k}'s axis "
                          "relative to its disc, positive in a climb (momentum theory; descent at hover power)", "m/s",
                          0.0, -CLIMB_RATE_MAX, CLIMB_RATE_MAX, field="axial_speed", index=k - 1),
                 Variable(f"rotor[{k}].edgewise_speed", "Real", "input", f"The air's speed in rotor {k}'s disc plane "
                          "(used with vehicle.forward_inflow: Glauert's inflow)", "m/s", 0.0, 0.0, 100.0,
                          field="edgewise_speed", index=k - 1)]
    return tuple(rows)


def rotor_markdown_table():
    """docs/variables.md's table of the rotor-level FMU's own variables (its vehicle parameters are the propulsion's)."""
    return markdown_table(ROTOR_VARIABLES[len(PARAMETERS):])


def _rotor_outputs():
    rows = []
    for k in range(1, ROTORS + 1):
        i = k - 1
        rows += [_o(f"rotor[{k}].speed", "Real", f"Speed of rotor {k}, a continuous state (0 above "
                    "vehicle.rotor_count)", "rpm", "speed", RPM, 0.0, index=i),
                 _o(f"rotor[{k}].acceleration", "Real", f"d/dt of rotor[{k}].speed: (K_T (I_m - I_m0) - M) / J",
                    "rpm/s", "acceleration", RPM, index=i),
                 _o(f"rotor[{k}].thrust", "Real", f"Thrust of rotor {k} along its axis ([1] eq. 1)", "N", "thrust",
                    low=0.0, index=i),
                 _o(f"rotor[{k}].torque", "Real", f"Reaction torque of rotor {k} on the body about the body's up "
                    "axis, -direction K_T (I_m - I_m0) (the propeller's torque M in a steady state; 0 at rest, where "
                    "the friction K_T I_m0 only holds the rotor)", "N.m",
                    "torque", index=i),
                 _o(f"rotor[{k}].motor_current", "Real", f"Motor current I_m of rotor {k}", "A", "motor_current",
                    low=0.0, index=i),
                 _o(f"rotor[{k}].esc_current", "Real", f"ESC input current I_e = sigma I_m of rotor {k}", "A",
                    "esc_current", low=0.0, index=i),
                 _o(f"rotor[{k}].motor_overcurrent", "Boolean", f"Rotor {k}'s motor_current exceeds "
                    "motor.max_current", field="motor_overcurrent", index=i),
                 _o(f"rotor[{k}].esc_overcurrent", "Boolean", f"Rotor {k}'s esc_current exceeds esc.max_current",
                    field="esc_overcurrent", index=i)]
    rows += [_o("total_thrust", "Real", "Thrust of all rotors", "N", low=0.0),
             _o("yaw_torque", "Real", "Sum of the rotors' reaction torques about the body's up axis", "N.m"),
             _o("battery_current", "Real", "Battery current I_b: the ESC currents and I_control ([1] eq. 17)", "A"),
             _o("battery_voltage", "Real", "Battery voltage U_b at the present charge (battery.voltage without the "
                "discharge curve)", "V", low=0.0),
             _o("esc_voltage", "Real", "ESC input voltage U_e = U_b - R_b I_b ([1] eq. 16)", "V"),
             _o("remaining_capacity", "Real", "Charge left in the battery", "mAh", to_si=MAH, low=0.0),
             _o("state_of_charge", "Real", "Charge left over capacity", "1", low=0.0, high=1.0),
             _o("remaining_endurance", "Real", "Time to the reserve at the present battery current ([1] eq. 22); inf "
                "when no current flows", "min", to_si=MINUTE, low=0.0),
             _o("charge_drawn", "Real", "Charge drawn since the start, the integral of battery_current (a "
                "continuous state)", "C", low=0.0),
             _o("battery_overcurrent", "Boolean", "battery_current exceeds battery.capacity * "
                "battery.max_discharge_rate ([1] eq. 23)"),
             _o("propeller_extrapolated", "Boolean", "A rotor's speed lies outside the speeds the propeller's "
                "coefficients come from"),
             _o("reserve_reached", "Boolean", "The charge has reached the reserve battery.reserve_fraction * "
                "capacity")]
    return tuple(rows)


ROTOR_PARAMETERS = PARAMETERS + _rotor_parameters()
ROTOR_INPUTS = _rotor_inputs()
ROTOR_OUTPUTS = _rotor_outputs()
ROTOR_VARIABLES = ROTOR_PARAMETERS + ROTOR_INPUTS + ROTOR_OUTPUTS
ROTOR_BY_NAME = {v.name: v for v in ROTOR_VARIABLES}
ROTOR_DESCRIPTION = ("Rotor-level propulsion of an electric multicopter: a duty cycle per rotor, each rotor's speed a "
                     "state (J dw/dt = K_T (I_m - I_m0) - M), one shared battery; the chain of Shi, Dai, Zhang, Quan, "
                     "IEEE/ASME Trans. Mechatronics 22(3), 2017")
ROTOR_EXPERIMENT = {"start_time": 0.0, "stop_time": 10.0, "step_size": 0.01}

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


def markdown_table(variables=None):
    """The variables (default: the propulsion FMU's) as docs/variables.md's table: name, causality, type, unit, default,
    allowed range, description; an indexed variable in one row for every k."""
    rows = ["| name | causality | type | unit | default | allowed | description |",
            "|---|---|---|---|---|---|---|"]
    for v in VARIABLES if variables is None else variables:
        if v.index is not None:  # one row per indexed variable, for every k
            if v.index > 0:
                continue
            description = (v.description.replace("point 1", f"point k (k = 1 ... {TABLE_POINTS})")
                           .replace("rotor[1]", "rotor[k]").replace("otor 1", "otor k"))
            v = Variable(v.name.replace("[1]", "[k]"), v.type, v.causality, description, v.unit, v.start, v.low,
                         v.high, v.low_open, v.high_open, least_nonzero=v.least_nonzero)
        default = "" if v.start is None else (str(v.start).lower() if isinstance(v.start, bool) else f"{v.start:g}")
        ranged = v.type != "Boolean" and (v.low is not None or v.high is not None)
        allowed = v.allowed().removesuffix(v.unit_suffix) if ranged else ""
        rows.append(f"| `{v.name}` | {v.causality} | {v.type} | {v.unit or '-'} | {default} | {allowed} | "
                    f"{v.description} |")
    return "\n".join(rows) + "\n"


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
