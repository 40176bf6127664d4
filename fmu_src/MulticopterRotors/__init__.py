"""MulticopterRotors, the rotor-level FMU: its variable table (the propulsion FMU's parameters under the same names, then
the rotors' own; a duty cycle, an axial and an edgewise speed per rotor; each rotor's and the pack's outputs), its
Model Exchange states, what its outputs depend on at once, and its modelDescription's description and experiment.
``fmu_build.rotors`` builds the FMU from them and the C beside this file (``config.h``, ``rotor.h``, ``rotors.c``);
``validation.delivery`` ships ``README.md`` and ``reference.toml`` beside it.

FMI 3 has the same structured scalars (``rotor[k].speed``), not arrays: one wiring for both versions.
"""
from multicopter import interface
from multicopter.constants import CLIMB_RATE_MAX, MAH, MINUTE, ROTORS, RPM
from multicopter.interface import Variable, output, parameter
from multicopter.propeller import REFERENCE_INERTIA

IDENTIFIER = "MulticopterRotors"

# The default vehicle's rotor inertia about its axis, an estimate (no datasheet gives it): propeller.REFERENCE_INERTIA.
INERTIA = REFERENCE_INERTIA  # [kg.m2]


def _rotor_parameters():
    rows = [parameter("rotor.inertia", "Real", "Moment of inertia J of each rotor (motor rotor and propeller) about its "
                      "axis (default: an estimate for the default vehicle, propeller.py)", "kg.m2", INERTIA, 1e-9,
                      100.0, field="inertia"),
            parameter("rotor.initial_speed", "Real", "Speed every rotor starts at (0: at rest)", "rpm", 0.0, 0.0, 1e6,
                      field="initial_speed", to_si=RPM)]
    rows += [parameter(f"rotor[{k}].direction", "Integer", f"Spin direction of rotor {k}: 1 counter-clockwise seen "
                       f"from above (about the body's up axis), -1 clockwise; the default alternates as an X "
                       f"quadrotor's, rotors numbered clockwise from the front right", "", 1 if k % 2 else -1, -1, 1,
                       field="direction", index=k - 1) for k in range(1, ROTORS + 1)]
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


def _rotor_outputs():
    rows = []
    for k in range(1, ROTORS + 1):
        i = k - 1
        rows += [output(f"rotor[{k}].speed", "Real", f"Speed of rotor {k}, a continuous state (0 above "
                    "vehicle.rotor_count)", "rpm", "speed", RPM, 0.0, index=i),
                 output(f"rotor[{k}].acceleration", "Real", f"d/dt of rotor[{k}].speed: (K_T (I_m - I_m0) - M) / J",
                    "rpm/s", "acceleration", RPM, index=i),
                 output(f"rotor[{k}].thrust", "Real", f"Thrust of rotor {k} along its axis ([1] eq. 1)", "N", "thrust",
                    low=0.0, index=i),
                 output(f"rotor[{k}].torque", "Real", f"Reaction torque of rotor {k} on the body about the body's up "
                    "axis, -direction K_T (I_m - I_m0) (the propeller's torque M in a steady state; 0 at rest, where "
                    "the friction K_T I_m0 only holds the rotor)", "N.m",
                    "torque", index=i),
                 output(f"rotor[{k}].motor_current", "Real", f"Motor current I_m of rotor {k}", "A", "motor_current",
                    low=0.0, index=i),
                 output(f"rotor[{k}].esc_current", "Real", f"ESC input current I_e = sigma I_m of rotor {k}", "A",
                    "esc_current", low=0.0, index=i),
                 output(f"rotor[{k}].motor_overcurrent", "Boolean", f"Rotor {k}'s motor_current exceeds "
                    "motor.max_current", field="motor_overcurrent", index=i),
                 output(f"rotor[{k}].esc_overcurrent", "Boolean", f"Rotor {k}'s esc_current exceeds esc.max_current",
                    field="esc_overcurrent", index=i)]
    rows += [output("total_thrust", "Real", "Thrust of all rotors", "N", low=0.0),
             output("yaw_torque", "Real", "Sum of the rotors' reaction torques about the body's up axis", "N.m"),
             output("battery_current", "Real", "Battery current I_b: the ESC currents and I_control ([1] eq. 17)", "A"),
             output("battery_voltage", "Real", "Battery voltage U_b at the present charge (battery.voltage without the "
                "discharge curve)", "V", low=0.0),
             output("esc_voltage", "Real", "ESC input voltage U_e = U_b - R_b I_b ([1] eq. 16)", "V"),
             output("remaining_capacity", "Real", "Charge left in the battery", "mAh", to_si=MAH, low=0.0),
             output("state_of_charge", "Real", "Charge left over capacity", "1", low=0.0, high=1.0),
             output("remaining_endurance", "Real", "Time to the reserve at the present battery current ([1] eq. 22); inf "
                "when no current flows", "min", to_si=MINUTE, low=0.0),
             output("charge_drawn", "Real", "Charge drawn since the start, the integral of battery_current (a "
                "continuous state)", "C", low=0.0),
             output("battery_overcurrent", "Boolean", "battery_current exceeds battery.capacity * "
                "battery.max_discharge_rate ([1] eq. 23)"),
             output("propeller_extrapolated", "Boolean", "A rotor's speed lies outside the speeds the propeller's "
                "coefficients come from"),
             output("reserve_reached", "Boolean", "The charge has reached the reserve battery.reserve_fraction * "
                "capacity")]
    return tuple(rows)


OWN_PARAMETERS = _rotor_parameters()  # the rotors' own, after the propulsion's
PARAMETERS = interface.PARAMETERS + OWN_PARAMETERS
INPUTS = _rotor_inputs()
OUTPUTS = _rotor_outputs()
VARIABLES = PARAMETERS + INPUTS + OUTPUTS
BY_NAME = {v.name: v for v in VARIABLES}
DESCRIPTION = ("Rotor-level propulsion of an electric multicopter: a duty cycle per rotor, each rotor's speed a "
               "state (J dw/dt = K_T (I_m - I_m0) - M), one shared battery; the chain of Shi, Dai, Zhang, Quan, "
               "IEEE/ASME Trans. Mechatronics 22(3), 2017")
EXPERIMENT = {"start_time": 0.0, "stop_time": 10.0, "step_size": 0.01}

# Model Exchange's states, in rotors.c's order (get_states), each with the variable that is its derivative
STATES = tuple((f"rotor[{k}].speed", f"rotor[{k}].acceleration") for k in range(1, ROTORS + 1)) + \
    (("charge_drawn", "battery_current"),)


def feedthrough():
    """What each output depends on at once: the currents on every throttle (one battery feeds every ESC), a rotor's
    acceleration on its own inflow as well; the speeds, thrusts and the charge are states' (none)."""
    throttles = [f"rotor[{k}].throttle" for k in range(1, ROTORS + 1)]
    shared = ("torque", "motor_current", "esc_current", "motor_overcurrent", "esc_overcurrent")
    depends = {}
    for k in range(1, ROTORS + 1):
        depends.update({f"rotor[{k}].{name}": throttles for name in shared})
        depends[f"rotor[{k}].acceleration"] = throttles + [f"rotor[{k}].axial_speed", f"rotor[{k}].edgewise_speed"]
    depends.update({name: throttles for name in ("yaw_torque", "battery_current", "esc_voltage",
                                                 "remaining_endurance", "battery_overcurrent")})
    return depends
