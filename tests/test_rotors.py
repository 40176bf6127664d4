"""The rotor-level FMU (MulticopterRotors) against the propulsion FMU: at dw/dt = 0 its rotors are the propulsion's
operating point, in Co-Simulation and Model Exchange, FMI 2 and FMI 3; a throttle step settles with the time constant
docs/hosts.md derives; the shared battery, the spin directions, the idle rotors and the refusals.
"""
import math

import fmpy
import numpy as np
import pytest

from fmu_build import rotors
from multicopter import constants, interface
from multicopter.motor import back_emf_constant
from validation.fmu import FmuError, PropulsionFmu
from validation.readers.vehicles import shipped_vehicles
import MulticopterRotors

# Relative, issue 24's bar: a settled rotor is the propulsion FMU's operating point. Both solve the same equations
# (the speed as a root of the rotor's torque balance, the propulsion's in closed form or by its fixed point), so they
# meet to rounding: 1e-13 seen; 1e-9 leaves room for CVode's last steps in Model Exchange.
STEADY_TOLERANCE = 1e-9
SETTLE = 10.0  # [s]: over 60 time constants of the default rotor (about 0.09 s at hover)
ROTOR_NAMES = {v.name for v in MulticopterRotors.VARIABLES}
COMPARED = {"speed": "motor_speed", "thrust": "thrust", "motor_current": "motor_current",
            "esc_current": "esc_current"}


def vehicle_values(name):
    """A shipped vehicle's parameters, those the rotor-level FMU has (all of the propulsion's)."""
    return {k: v for k, v in shipped_vehicles()[name].parameters.items() if k in ROTOR_NAMES}


def propulsion_point(native_fmu, parameters, **inputs):
    with PropulsionFmu({**parameters, **inputs}, native_fmu) as p:
        return p.get()


def rotor_outputs(n):
    return [f"rotor[{k}].{what}" for k in range(1, n + 1) for what in ("speed", "thrust", "torque", "motor_current",
                                                                        "esc_current")] + \
        ["battery_current", "esc_voltage", "total_thrust"]


def settled(fmu, parameters, throttle, n, fmi_type="CoSimulation", **inputs):
    """The rotors after SETTLE seconds at the throttle: the last row of fmpy's run."""
    start = {**parameters, **{f"rotor[{k}].throttle": throttle for k in range(1, n + 1)}, **inputs}
    options = dict(relative_tolerance=1e-11) if fmi_type == "ModelExchange" else dict(step_size=0.05)
    result = fmpy.simulate_fmu(str(fmu), fmi_type=fmi_type, start_values=start, stop_time=SETTLE,
                               output_interval=SETTLE / 100, output=rotor_outputs(n), **options)
    return {name: float(result[name][-1]) for name in result.dtype.names}


def assert_steady(rotor, point, n, where):
    for k in range(1, n + 1):
        for ours, theirs in COMPARED.items():
            x, y = rotor[f"rotor[{k}].{ours}"], point[theirs]
            assert abs(x - y) <= STEADY_TOLERANCE * abs(y), f"{where} rotor[{k}].{ours}: {x!r} vs {theirs} {y!r}"
        # the reaction torque on the body: the propeller's, against the spin
        direction = 1 if k % 2 else -1
        torque = -direction * rotor[f"rotor[{k}].torque"]
        assert abs(torque - point["torque"]) <= STEADY_TOLERANCE * point["torque"], where
    for name in ("battery_current", "esc_voltage", "total_thrust"):
        assert abs(rotor[name] - point[name]) <= STEADY_TOLERANCE * abs(point[name]), f"{where} {name}"


@pytest.mark.parametrize("which", ["rotors_fmu", "rotors3_fmu"])
@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("vehicle,throttle", [("table2", 0.35), ("table2", 0.7), ("test1", 0.9),
                                              ("matrice100", 0.6)])
def test_settled_rotors_are_the_propulsion_operating_point(request, native_fmu, which, fmi_type, vehicle, throttle):
    """table2 and test1 fly [1] eq. (6) (constant coefficients), matrice100 the database model (a Reynolds factor:
    the coefficients change with the speed)."""
    parameters = vehicle_values(vehicle)
    n = int(parameters.get("vehicle.rotor_count", 4))
    point = propulsion_point(native_fmu, parameters, trim=False, throttle=throttle)
    rotor = settled(request.getfixturevalue(which), parameters, throttle, n, fmi_type)
    assert_steady(rotor, point, n, f"{vehicle} {which} {fmi_type} at {throttle}:")


def test_without_the_loaded_supply_too(native_fmu, rotors_fmu):
    parameters = {"esc.loaded_supply": False}
    point = propulsion_point(native_fmu, parameters, trim=False, throttle=0.55)
    assert_steady(settled(rotors_fmu, parameters, 0.55, 4), point, 4, "unloaded supply:")


def test_a_climb_settles_at_the_trim_of_that_climb(native_fmu, rotors_fmu):
    """The rotors at the trim's duty cycle of a 3 m/s climb, with the air through their discs at 3 m/s, settle at the
    trim's speed and current: the axial inflow loads a rotor as climb_rate loads the trim (momentum theory)."""
    trim = propulsion_point(native_fmu, {}, trim=True, climb_rate=3.0)
    level = propulsion_point(native_fmu, {}, trim=True)
    assert trim["duty_cycle"] > level["duty_cycle"]  # the climb needs more
    inflow = {f"rotor[{k}].axial_speed": 3.0 for k in range(1, 5)}
    rotor = settled(rotors_fmu, {}, trim["duty_cycle"], 4, **inflow)
    assert_steady(rotor, trim, 4, "a 3 m/s climb:")
    # at the same throttle without the climb the rotors turn faster: the inflow is what slows them (seen: 1.8 % faster;
    # 0.1 % is far above the settled speeds' 1e-9 and far below the effect)
    assert settled(rotors_fmu, {}, trim["duty_cycle"], 4)["rotor[1].speed"] > rotor["rotor[1].speed"] * 1.001


def test_edgewise_flow_with_forward_inflow_eases_the_rotor(rotors_fmu):
    """Glauert's inflow: a rotor in edgewise flow needs less power at its thrust, so at one throttle it turns faster;
    without vehicle.forward_inflow the edgewise speed is not used ([1]'s hover power)."""
    edgewise = {f"rotor[{k}].edgewise_speed": 10.0 for k in range(1, 5)}
    still = settled(rotors_fmu, {"vehicle.forward_inflow": True}, 0.6, 4)
    flying = settled(rotors_fmu, {"vehicle.forward_inflow": True}, 0.6, 4, **edgewise)
    ignored = settled(rotors_fmu, {}, 0.6, 4, **edgewise)
    assert flying["rotor[1].speed"] > still["rotor[1].speed"] * 1.001  # seen: 2.8 % faster at 10 m/s edgewise
    assert ignored["rotor[1].speed"] == still["rotor[1].speed"]


def test_a_throttle_step_settles_with_the_derived_time_constant(native_fmu, rotors_fmu):
    """A 1 % throttle step from a settled 0.6: the speed follows 1 - exp(-t / tau), tau = J / (K_T K_E / R + 2 M / w)
    with R = R_m + R_e + n_r sigma^2 R_b (docs/hosts.md), K_E from the motor's voltage, M / w^2 from its torque."""
    point = propulsion_point(native_fmu, {}, trim=False, throttle=0.6)
    after = propulsion_point(native_fmu, {}, trim=False, throttle=0.606)
    w = point["motor_speed"] * constants.RPM
    values = {v.name: v.start for v in MulticopterRotors.PARAMETERS}
    resistance = values["motor.resistance"] + values["esc.resistance"] + 4 * 0.6 ** 2 * values["battery.resistance"]
    ke = (point["motor_voltage"] - point["motor_current"] * values["motor.resistance"]) / w
    tau = values["rotor.inertia"] / (ke ** 2 / resistance + 2 * point["torque"] / w)
    with PropulsionFmu({f"rotor[{k}].throttle": 0.6 for k in range(1, 5)}, rotors_fmu) as r:
        r.fly(SETTLE, 0.05)
        r.set(**{f"rotor[{k}].throttle": 0.606 for k in range(1, 5)})
        records, _ = r.fly(5 * tau, tau / 50)
    t = np.array([x["time"] for x in records]) - records[0]["time"]
    speed = np.array([x["rotor[1].speed"] for x in records])
    fraction = (speed - point["motor_speed"]) / (after["motor_speed"] - point["motor_speed"])
    assert np.all(np.diff(speed) >= 0)  # continuous and monotonic: no jump at the step
    measured = np.interp(1 - math.exp(-1), fraction, t)
    # seen: 93.55 ms against the derived 93.50 ms (the 1 % step's nonlinearity and the 1 ms sub-steps: midpoint or
    # RK4, the same to these digits); held to 0.5 %
    assert abs(measured - tau) <= 0.005 * tau, (measured, tau)
    assert 0.05 < tau < 0.15  # the default rotor: 94 ms at hover by docs/hosts.md's hand figures


def test_one_battery_for_every_rotor_and_idle_rotors_above_the_count(rotors_fmu):
    throttles = {"rotor[1].throttle": 0.8, "rotor[2].throttle": 0.4, "rotor[3].throttle": 0.6, "rotor[4].throttle": 0.2,
                 "rotor[5].throttle": 1.0}
    with PropulsionFmu(throttles, rotors_fmu) as r:
        r.fly(SETTLE, 0.1)
        out = r.get()
    speeds = [out[f"rotor[{k}].speed"] for k in range(1, 5)]
    assert speeds[0] > speeds[2] > speeds[1] > speeds[3] > 0
    for k in range(5, constants.ROTORS + 1):  # vehicle.rotor_count = 4: the others idle, whatever their throttle
        assert out[f"rotor[{k}].speed"] == out[f"rotor[{k}].thrust"] == out[f"rotor[{k}].esc_current"] == 0
    esc = sum(out[f"rotor[{k}].esc_current"] for k in range(1, 5))
    assert out["battery_current"] == pytest.approx(esc + 1.0, rel=1e-15)  # I_control = 1 A
    assert out["yaw_torque"] == pytest.approx(sum(out[f"rotor[{k}].torque"] for k in range(1, 5)), rel=1e-12)
    assert out["rotor[1].torque"] < 0 < out["rotor[2].torque"]  # counter-clockwise rotor 1 turns the body clockwise


def test_the_rotors_start_at_rest_or_at_the_initial_speed(rotors_fmu):
    with PropulsionFmu({}, rotors_fmu) as r:
        assert r.get()["rotor[1].speed"] == 0
    with PropulsionFmu({"rotor.initial_speed": 3000.0}, rotors_fmu) as r:
        out = r.get()
        assert out["rotor[4].speed"] == pytest.approx(3000.0, rel=1e-15) and out["rotor[5].speed"] == 0  # rpm to rad/s and back
        records, _ = r.fly(SETTLE, 0.01)
        speeds = [x["rotor[1].speed"] for x in records]
        assert np.all(np.diff(speeds) <= 0) and speeds[-1] == 0  # no throttle: friction and drag stop it, at rest


def test_a_stopped_rotor_puts_no_torque_on_the_body(rotors_fmu):
    """At rest with no drive the friction holds the rotor and no more: no torque on the body, so a parked
    tricopter does not yaw (issue 32: K_T (I_m - I_m0) with I_m = 0 gave 5.34e-3 N.m a rotor). The friction acts
    only while a rotor turns: coasting down, it passes the rotor's momentum to the body, +direction K_T I_m0."""
    with PropulsionFmu({"vehicle.rotor_count": 3}, rotors_fmu) as r:
        r.fly(1.0, 0.01)
        out = r.get()
    assert all(out[f"rotor[{k}].torque"] == 0 and out[f"rotor[{k}].speed"] == 0 for k in range(1, 4))
    assert all(math.copysign(1, out[f"rotor[{k}].torque"]) == 1 for k in range(1, 4))  # 0, not -0, in a host's log
    assert out["yaw_torque"] == 0
    start = {n: interface.BY_NAME[f"motor.{n}"].start for n in ("kv", "no_load_current", "no_load_voltage", "resistance")}
    friction = start["no_load_current"] * back_emf_constant(start["kv"] * constants.RPM, start["no_load_current"],
                                                            start["no_load_voltage"], start["resistance"])
    with PropulsionFmu({"rotor.initial_speed": 3000.0}, rotors_fmu) as r:
        out = r.get()
    for k in range(1, 5):
        direction = 1 if k % 2 else -1  # the default's, X quadrotor
        # turning at 3000 rpm with no current: the friction K_T I_m0 ([1] eq. (61)'s K_E for K_T)
        assert out[f"rotor[{k}].torque"] == pytest.approx(direction * friction, rel=1e-12)


@pytest.mark.parametrize("settings,says", [({"rotor[2].direction": 0}, "rotor[2].direction = 0 is no spin direction"),
                                           ({"vehicle.rotor_count": 12}, "vehicle.rotor_count = 12 is more rotors"),
                                           ({"motor.resistance": 0.0, "esc.resistance": 0.0}, "needs a resistance"),
                                           ({"rotor.inertia": 0.0}, "rotor.inertia = 0.0 kg.m2 is out of range")])
def test_parameters_it_cannot_fly_are_refused_naming_them(rotors_fmu, settings, says):
    with pytest.raises(FmuError) as refused:
        PropulsionFmu(settings, rotors_fmu)
    assert any(says in m for m in refused.value.messages), refused.value.messages


def test_a_throttle_out_of_range_is_clamped_with_a_warning(rotors_fmu):
    with PropulsionFmu({}, rotors_fmu) as r:
        r.set(**{"rotor[3].throttle": 1.5})
        assert any("rotor[3].throttle = 1.5 is out of range [0, 1]: clamped to 1" in m for m in r.messages)


def test_the_modelDescription_is_the_writers(rotors_fmu, rotors3_fmu):
    import zipfile

    from fmu_build import description

    def shipped(fmu):
        with zipfile.ZipFile(fmu) as z:
            return z.read("modelDescription.xml")

    two = description.model_description(rotors.description())
    assert shipped(rotors_fmu) == two
    assert shipped(rotors3_fmu) == description.model_description(rotors.description(), 3, description.guid_of(two))


def test_model_exchange_meets_co_simulation_at_the_reserve(rotors_fmu, rotors3_fmu):
    """On a small pack on its discharge curve the reserve is a state event in Model Exchange (CVode) and a crossing
    inside a Co-Simulation step (midpoint sub-steps): both put it at the same time and the rotors at the same speed."""
    start = {"battery.capacity": 120.0, "battery.discharge_curve": True,
             **{f"rotor[{k}].throttle": 0.6 for k in range(1, 5)}}
    runs = {}
    for fmu in (rotors_fmu, rotors3_fmu):
        for kind, options in (("ModelExchange", dict(relative_tolerance=1e-10)), ("CoSimulation", dict(step_size=0.01))):
            result = fmpy.simulate_fmu(str(fmu), fmi_type=kind, start_values=start, stop_time=20.0,
                                       output_interval=0.01, output=["reserve_reached", "rotor[1].speed",
                                                                     "charge_drawn"], **options)
            runs[fmu, kind] = result
    # seen: the event at 18.6292 s, the Co-Simulation flag at the next communication point (18.63 s); the speed and
    # the charge at 20 s 4.6e-8 and 2.8e-8 apart (CVode's 1e-10 against the midpoint rule's 1 ms sub-steps; RK4's
    # were 4e-9 and 1.3e-9); held to a step and 1e-7
    reference = runs[rotors_fmu, "CoSimulation"]
    for result in runs.values():
        rose = result["time"][np.flatnonzero(result["reserve_reached"])[0]]
        assert rose == pytest.approx(reference["time"][np.flatnonzero(reference["reserve_reached"])[0]], abs=0.0101)
        assert result["rotor[1].speed"][-1] == pytest.approx(reference["rotor[1].speed"][-1], rel=1e-7)
        assert result["charge_drawn"][-1] == pytest.approx(reference["charge_drawn"][-1], rel=1e-7)
