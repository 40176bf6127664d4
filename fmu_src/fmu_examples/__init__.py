"""The closed-loop examples' four small FMUs: each one's variable table (its config: the model file it runs, its
description, its variables in value-reference order, what its outputs depend on at once) and their units. They share
one policy on the native glue (``small.c``, ``small.h``, ``config.h`` beside this file: every value of the model is in
the values) and ``frames.h``; ``fmu_build.system`` builds each from its entry here and its model file.

The altitude-hold example: ``VerticalDynamics`` (``vertical.c``) and ``AltitudeController`` (``controller.c``); the
6-DOF example: ``RigidBody`` (``rigidbody.c``) and ``FlightController`` (``flightcontrol.c``).
"""
import math

from multicopter import constants, interface
from multicopter.interface import UNBOUNDED as INF


def _variable(name, kind, causality, start, low, high, unit, description):
    """A small FMU's variable as the interface's are (``multicopter.interface.Variable``)."""
    return interface.Variable(name, kind, causality, description, unit, start, low, high)


ROTORS = constants.ROTORS
STATE = ("x", "y", "altitude", "vx", "vy", "vz", "q0", "q1", "q2", "q3", "roll_rate", "pitch_rate", "yaw_rate")
STATE_TEXT = {"x": ("m", "Position along the world's x (forward at the start) from the start"),
              "y": ("m", "Position along the world's y (left at the start) from the start"),
              "altitude": ("m", "Height above the ground, the world's z (up)"),
              "vx": ("m/s", "Velocity along the world's x"), "vy": ("m/s", "Velocity along the world's y"),
              "vz": ("m/s", "Velocity along the world's z, up positive"),
              "q0": ("1", "Attitude quaternion, scalar part (body FLU to world)"),
              "q1": ("1", "Attitude quaternion, x part"), "q2": ("1", "Attitude quaternion, y part"),
              "q3": ("1", "Attitude quaternion, z part"),
              "roll_rate": ("rad/s", "Body rate about the body's x (forward)"),
              "pitch_rate": ("rad/s", "Body rate about the body's y (left)"),
              "yaw_rate": ("rad/s", "Body rate about the body's z (up)")}
# The 6-DOF example's vehicle: the paper's (Tables II-V, 1.5 kg on four 10 in rotors). Its frame is not published:
# a 450 mm X frame is taken (arm 0.225 m, room for the 10 in propellers), and its inertia estimated as four rotors
# with their motors and ESCs (90 g each) at the arm ends and the hub with the battery (1.14 kg) as a 0.1 m slab:
# I_xx = I_yy = 0.0115, I_zz = 0.0215 kg.m2.
ARM_LENGTH, INERTIA = 0.225, (0.0115, 0.0115, 0.0215)


def _airframe():
    """The parameters the rigid body and the controller share: the vehicle's weight, inertia and X frame."""
    return [_variable("weight", "Real", "parameter", 14.7, 1e-3, 1e6, "N", "Weight of the vehicle with its payload"),
            _variable("gravity", "Real", "parameter", constants.G, 1.0, 30.0, "m/s2", "Gravitational acceleration g"),
            *(_variable(f"inertia_{axis}", "Real", "parameter", j, 1e-6, 1e3, "kg.m2", f"Moment of inertia about "
                        f"the body's {axis[0]} axis") for axis, j in zip(("xx", "yy", "zz"), INERTIA)),
            _variable("arm_length", "Real", "parameter", ARM_LENGTH, 0.01, 10.0, "m", "Distance of each rotor's axis "
                      "from the centre of mass"),
            _variable("rotor_count", "Integer", "parameter", 4, 2, ROTORS, "", "Rotors, in an X: rotor k at azimuth "
                      "-(2k - 1) pi / n")]


def _rigid_body():
    rows = [*_airframe(),
            _variable("frontal_area", "Real", "parameter", 0.1005, 1e-4, 100.0, "m2", "S of [1] eq. (37), as "
                      "vehicle.frontal_area"),
            _variable("drag_c1", "Real", "parameter", 3.0, 0.0, 100.0, "1", "C_1 of [1] eq. (67)"),
            _variable("drag_c2", "Real", "parameter", 1.5, 0.0, 100.0, "1", "C_2 of [1] eq. (67)"),
            _variable("air_density", "Real", "parameter", 1.18, 0.1, 2.0, "kg/m3", "Air density rho")]
    rows += [_variable(f"rotor[{k}].thrust", "Real", "input", 0.0, 0.0, 1e6, "N", f"Thrust of rotor {k} along the "
                       "body's z") for k in range(1, ROTORS + 1)]
    rows += [_variable(f"rotor[{k}].torque", "Real", "input", 0.0, -1e4, 1e4, "N.m", f"Reaction torque of rotor {k} "
                       "on the body about its z") for k in range(1, ROTORS + 1)]
    rows += [_variable(name, "Real", "output", 1.0 if name == "q0" else 0.0, 0.0 if name == "altitude" else -INF, INF,
                       *STATE_TEXT[name]) for name in STATE]
    rows += [_variable("roll", "Real", "output", 0.0, -INF, INF, "rad", "Roll angle (ZYX Euler angles of q)"),
             _variable("pitch", "Real", "output", 0.0, -INF, INF, "rad", "Pitch angle (ZYX Euler angles of q; "
                       "positive nose down)"),
             _variable("yaw", "Real", "output", 0.0, -INF, INF, "rad", "Heading: yaw angle from the world's x, to the "
                       "left positive"),
             _variable("ground_speed", "Real", "output", 0.0, 0.0, INF, "m/s", "Horizontal speed"),
             _variable("on_ground", "Boolean", "output", 1.0, 0.0, 1.0, "", "On the ground")]
    rows += [_variable(f"rotor[{k}].axial_speed", "Real", "output", 0.0, -INF, INF, "m/s", f"The air's speed along "
                       f"rotor {k}'s axis relative to its disc, positive in a climb") for k in range(1, ROTORS + 1)]
    rows += [_variable(f"rotor[{k}].edgewise_speed", "Real", "output", 0.0, 0.0, INF, "m/s", f"The air's speed in "
                       f"rotor {k}'s disc plane") for k in range(1, ROTORS + 1)]
    return rows


def _flight_controller():
    gains = (("k_position", 1.5, "1/s", "Position loop gain"), ("k_velocity", 2.5, "1/s", "Velocity loop gain"),
             ("k_integral", 0.3, "1/s2", "Velocity loop integral gain"),
             ("k_attitude", 4.0, "1/s", "Attitude loop gain"), ("k_rate", 12.0, "1/s", "Rate loop gain"))
    rows = [*_airframe(),
            *(_variable(f"rotor[{k}].direction", "Integer", "parameter", 1 if k % 2 else -1, -1, 1, "",
                        f"Spin direction of rotor {k}, as the rotors FMU's") for k in range(1, ROTORS + 1)),
            _variable("hover_throttle", "Real", "parameter", 0.55, 0.01, 1.0, "1", "Duty cycle that hovers"),
            _variable("hover_thrust", "Real", "parameter", 3.675, 1e-3, 1e5, "N", "Thrust of one rotor in the hover"),
            _variable("torque_per_thrust", "Real", "parameter", 0.0175, 1e-5, 1.0, "m", "kappa: a rotor's torque "
                      "per thrust, M / T"),
            *(_variable(name, "Real", "parameter", value, 0.0, 1e3, unit, text) for name, value, unit, text in gains),
            _variable("integral_limit", "Real", "parameter", 2.0, 0.0, 100.0, "m/s", "Bound of each velocity "
                      "integral"),
            _variable("max_tilt", "Real", "parameter", 0.6, 0.01, 1.4, "rad", "Largest tilt commanded"),
            _variable("max_rate", "Real", "parameter", 3.0, 0.01, 100.0, "rad/s", "Largest body rate commanded"),
            _variable("throttle_min", "Real", "parameter", 0.05, 0.0, 1.0, "1", "Lowest duty cycle in flight"),
            _variable("takeoff_time", "Real", "parameter", 1.0, 0.0, 1e6, "s", "The climb starts (motors off before)"),
            _variable("cruise_altitude", "Real", "parameter", 10.0, 0.1, 1e4, "m", "Altitude of the square"),
            _variable("side", "Real", "parameter", 20.0, 0.1, 1e4, "m", "Side of the square"),
            _variable("cruise_speed", "Real", "parameter", 4.0, 0.1, 50.0, "m/s", "Speed along the legs"),
            _variable("accel", "Real", "parameter", 2.0, 0.1, 20.0, "m/s2", "Acceleration at each leg's ends"),
            _variable("climb_rate", "Real", "parameter", 1.0, 0.05, 20.0, "m/s", "Rate of the climb"),
            _variable("descent_rate", "Real", "parameter", 1.0, 0.05, 20.0, "m/s", "Rate of the descent"),
            _variable("hover_time", "Real", "parameter", 8.0, 0.0, 1e4, "s", "Hover after the climb"),
            _variable("dwell_time", "Real", "parameter", 2.0, 0.0, 1e4, "s", "Hover at each corner"),
            _variable("yaw_angle", "Real", "parameter", math.pi / 2, -2 * math.pi, 2 * math.pi, "rad", "The turn at "
                      "the third corner, to the left positive"),
            _variable("yaw_rate_max", "Real", "parameter", 0.5, 0.01, 10.0, "rad/s", "Top rate of the turn"),
            _variable("yaw_accel", "Real", "parameter", 1.0, 0.01, 100.0, "rad/s2", "Angular acceleration of the turn"),
            _variable("landed_altitude", "Real", "parameter", 0.05, 0.0, 10.0, "m", "Below this after the descent: "
                      "landed, motors off")]
    rows += [_variable(name, "Real", "input", 1.0 if name == "q0" else 0.0, -1e6, 1e6, *STATE_TEXT[name])
             for name in STATE]
    rows += [_variable(f"rotor[{k}].throttle", "Real", "output", 0.0, 0.0, 1.0, "1", f"Duty cycle commanded to rotor "
                       f"{k} (0 above rotor_count)") for k in range(1, ROTORS + 1)]
    rows += [_variable(f"{axis}_setpoint", "Real", "output", 0.0, -INF, INF, unit, f"The plan's {axis}")
             for axis, unit in (("x", "m"), ("y", "m"), ("altitude", "m"), ("yaw", "rad"))]
    rows += [_variable(f"integral_{axis}", "Real", "local", 0.0, -INF, INF, "m", f"Integral of the velocity error "
                       f"along the world's {axis}") for axis in ("x", "y", "z")]
    return rows


# each small FMU's C model, its description, and its variables in value-reference order
MODELS = {
    "VerticalDynamics": ("vertical.c", "Vertical dynamics of a multicopter: m dv/dt = thrust - weight - drag v|v|, "
                         "on the ground until the thrust lifts it", [
        _variable("weight", "Real", "parameter", 14.7, 1e-3, 1e6, "N", "Weight of the vehicle with its payload, G = m g"),
        _variable("gravity", "Real", "parameter", constants.G, 1.0, 30.0, "m/s2", "Gravitational acceleration g"),
        _variable("drag", "Real", "parameter", 0.05, 0.0, 1e3, "N.s2/m2", "Vertical drag coefficient (drag = drag v|v|)"),
        _variable("thrust", "Real", "input", 0.0, 0.0, 1e6, "N", "Total thrust of the rotors, up"),
        _variable("altitude", "Real", "output", 0.0, 0.0, INF, "m", "Height above the ground z"),
        _variable("vertical_speed", "Real", "output", 0.0, -INF, INF, "m/s", "Vertical speed v, up positive"),
        _variable("on_ground", "Boolean", "output", 1.0, 0.0, 1.0, "", "On the ground: z = 0 and thrust <= weight"),
    ]),
    "AltitudeController": ("controller.c", "Altitude controller: take off, climb, hold, descend, land; PI on the "
                           "altitude error with damping on the vertical-speed error, clamped, anti-windup", [
        _variable("target_altitude", "Real", "parameter", 10.0, 0.1, 1e4, "m", "Altitude to climb to and hold"),
        _variable("takeoff_time", "Real", "parameter", 1.0, 0.0, 1e6, "s", "Time the climb starts (motors off before)"),
        _variable("climb_rate", "Real", "parameter", 1.0, 0.01, 20.0, "m/s", "Rate of the commanded climb"),
        _variable("hold_time", "Real", "parameter", 30.0, 0.0, 1e6, "s", "Time the target altitude is held"),
        _variable("descent_rate", "Real", "parameter", 0.5, 0.01, 20.0, "m/s", "Rate of the commanded descent"),
        _variable("landed_altitude", "Real", "parameter", 0.05, 0.0, 10.0, "m",
         "Below this after the descent the vehicle has landed: motors off"),
        _variable("hover_throttle", "Real", "parameter", 0.5, 0.0, 1.0, "1", "Feed-forward: the throttle that hovers"),
        _variable("kp", "Real", "parameter", 0.06, 0.0, 100.0, "1/m", "Proportional gain on the altitude error"),
        _variable("ki", "Real", "parameter", 0.02, 0.0, 100.0, "1/(m.s)", "Integral gain on the altitude error"),
        _variable("kd", "Real", "parameter", 0.07, 0.0, 100.0, "s/m", "Damping gain on the vertical-speed error"),
        _variable("throttle_min", "Real", "parameter", 0.0, 0.0, 1.0, "1", "Lowest throttle commanded in flight"),
        _variable("throttle_max", "Real", "parameter", 1.0, 0.0, 1.0, "1", "Highest throttle commanded"),
        _variable("altitude", "Real", "input", 0.0, -1e4, 1e4, "m", "Measured altitude z"),
        _variable("vertical_speed", "Real", "input", 0.0, -1e3, 1e3, "m/s", "Measured vertical speed v"),
        _variable("throttle", "Real", "output", 0.0, 0.0, 1.0, "1", "Throttle command to the propulsion"),
        _variable("altitude_setpoint", "Real", "output", 0.0, 0.0, INF, "m", "Commanded altitude r of the profile"),
        _variable("clamped", "Boolean", "output", 0.0, 0.0, 1.0, "", "The throttle is held at a limit"),
        _variable("integral", "Real", "local", 0.0, -INF, INF, "m.s", "Integral of the altitude error"),
    ]),
    "RigidBody": ("rigidbody.c", "Rigid-body dynamics of a multicopter in 6 degrees of freedom: its rotors' thrusts "
                  "and reaction torques, gravity, the body's drag of [1] eq. (67); quaternion attitude; ground contact",
                  _rigid_body()),
    "FlightController": ("flightcontrol.c", "Flight controller of a multicopter: a flight plan (climb, a square, a "
                         "turn, land), cascaded position, velocity, attitude and rate loops, an X mixer into one duty "
                         "cycle per rotor", _flight_controller()),
}
# which outputs depend on which inputs at once (direct feedthrough): the master orders its calls by these
FEEDTHROUGH = {"RigidBody": {}, "FlightController": {f"rotor[{k}].throttle": list(STATE) for k in range(1, ROTORS + 1)},
               "VerticalDynamics": {"on_ground": ["thrust"]},
               "AltitudeController": {"throttle": ["altitude", "vertical_speed"], "clamped": ["altitude",
                                                                                                  "vertical_speed"]}}
UNITS = {"N": dict(kg=1, m=1, s=-2), "m/s2": dict(m=1, s=-2), "N.s2/m2": dict(kg=1, m=-1), "m": dict(m=1),
         "m/s": dict(m=1, s=-1), "s": dict(s=1), "1": {}, "1/m": dict(m=-1), "1/(m.s)": dict(m=-1, s=-1),
         "s/m": dict(s=1, m=-1), "m.s": dict(m=1, s=1), "kg.m2": dict(kg=1, m=2), "m2": dict(m=2),
         "kg/m3": dict(kg=1, m=-3), "N.m": dict(kg=1, m=2, s=-2), "rad": dict(rad=1), "rad/s": dict(rad=1, s=-1),
         "rad/s2": dict(rad=1, s=-2), "1/s": dict(s=-1), "1/s2": dict(s=-2)}
