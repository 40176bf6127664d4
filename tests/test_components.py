"""Unit tests of each component module against values checked by hand.

The hand values were computed with the paper's own formulas in the paper's
units (rpm, V/rpm, K_T = 9.55 K_E, mAh, min) for the Table II vehicle,
independently of the model code; each test says which equation.
"""
import math

import numpy as np
import pytest

from multicopter import airframe, atmosphere, battery, esc, motor, powertrain, propeller

RPM = 2 * math.pi / 60
D, H = 10 * 0.0254, 4.5 * 0.0254  # Table II propeller: 10 x 4.5 in
NOMINAL = dict(aspect_ratio=5, downwash_factor=0.85, area_correction=0.75, position_coefficient=0.5,
               lift_slope=6.11, zero_lift_angle=0.0)


def test_density_at_standard_conditions_is_rho0():
    # eq. (4) at h = 0 gives p0; eq. (3) at 0 degC then gives rho_0 = 1.293 exactly.
    assert atmosphere.air_pressure(0.0, 0.0) == pytest.approx(101325.0, rel=1e-15)
    assert atmosphere.air_density(0.0, 0.0) == pytest.approx(1.293, rel=1e-15)


def test_density_table_ii():
    # eqs. (3)-(4) at h = 10 m, T = 25 degC: p = 101208.888 Pa, rho = 1.1831695 kg/m3.
    assert atmosphere.air_pressure(10, 25) == pytest.approx(101208.888, rel=1e-8)
    assert atmosphere.air_density(10, 25) == pytest.approx(1.1831695, rel=1e-7)


def test_density_falls_with_altitude_and_temperature():
    rho = atmosphere.air_density(np.array([0, 1000, 3000]), 15)
    assert np.all(np.diff(rho) < 0)
    assert atmosphere.air_density(10, 35) < atmosphere.air_density(10, 5)


def test_thrust_coefficient_10x45():
    # eq. (6): theta_p = atan(4.5 / (10 pi)) = 0.1422717 rad, C_T = 0.0984431.
    assert propeller.blade_angle(D, H) == pytest.approx(0.1422717, rel=1e-6)
    assert propeller.thrust_coefficient(D, H, 2, **NOMINAL) == pytest.approx(0.0984431, rel=1e-6)


def test_torque_coefficient_uses_one_over_8a():
    # eqs. (6)-(7): C_d = 0.0367055, C_M = pi^2 C_d zeta^2 lambda B_p^2 / (8 A) = 0.00679255.
    # (The misprint 1/84 of eq. (53) would give 0.000647: the test tells them apart.)
    cd = propeller.blade_drag_coefficient(D, H, 5, 0.85, 0.83, 0.015, 6.11, 0.0)
    assert cd == pytest.approx(0.0367055, rel=1e-5)
    assert propeller.torque_coefficient(cd, 2, 5, 0.75, 0.5) == pytest.approx(0.00679255, rel=1e-5)


def test_thrust_and_speed_for_thrust_are_inverse():
    # eq. (1): at N = 5223.918 rpm the 10 x 4.5 propeller gives G / n_r = 14.7 / 4 N (Table II).
    ct, rho = 0.0984431, 1.1831695
    assert propeller.thrust(ct, rho, 5223.918 * RPM, D) == pytest.approx(3.675, rel=1e-5)
    assert propeller.speed_for_thrust(3.675, ct, rho, D) / RPM == pytest.approx(5223.918, rel=1e-5)


def test_torque_table_ii_hover():
    # eq. (2) at N = 5223.918 rpm: M = 0.0644078 N.m.
    assert propeller.torque(0.00679255, 1.1831695, 5223.918 * RPM, D) == pytest.approx(0.0644078, rel=1e-5)


def test_motor_constants_table_ii():
    # eq. (61): K_E = (10 - 0.5 * 0.101) / (890 * 10) V/rpm = 0.00111792 V/rpm = 0.0106754 V.s/rad;
    # eq. (63): K_T = 9.55 K_E = 0.0106761 N.m/A (9.55 ~ 60 / 2 pi: 0.007 % apart).
    ke = motor.back_emf_constant(890 * RPM, 0.5, 10, 0.101)
    assert ke == pytest.approx(0.0106754, rel=1e-5)
    assert motor.torque_constant(890 * RPM, 0.5, 10, 0.101) == pytest.approx(0.0106761, rel=1e-4)


def test_motor_current_and_voltage_table_ii_hover():
    # eqs. (57), (59) at M = 0.0644078 N.m, N = 5223.918 rpm: I_m = 6.53287 A, U_m = 6.49975 V.
    ke = 0.01067536
    i_m = motor.motor_current(0.0644078, ke, 0.5)
    assert i_m == pytest.approx(6.53287, rel=1e-4)
    assert motor.motor_voltage(5223.918 * RPM, i_m, ke, 0.101) == pytest.approx(6.49975, rel=1e-4)


def test_duty_cycle_table_ii_hover():
    # eq. (18): sigma = (6.49975 + 6.53287 * 0.008) / 12 = 0.546001 (Table II: 54.6 %).
    u_eo = esc.equivalent_dc_voltage(6.49975, 6.53287, 0.008)
    assert esc.duty_cycle(u_eo, 12.0) == pytest.approx(0.546001, rel=1e-5)


def test_loaded_duty_cycle_solves_its_equation():
    # sigma (U_b - R_b (n_r sigma I_m + I_c)) = U_eo, eqs. (13), (14), (16), (17).
    u_eo, i_m, n, u_b, r_b, i_c = 6.55, 6.53, 4, 12.0, 0.05, 1.0
    s = esc.loaded_duty_cycle(u_eo, i_m, n, u_b, r_b, i_c)
    assert s * (u_b - r_b * (n * s * i_m + i_c)) == pytest.approx(u_eo, rel=1e-12)
    assert s > u_eo / u_b  # the loaded supply is lower, so the duty cycle is higher
    assert esc.loaded_duty_cycle(u_eo, i_m, n, u_b, 0.0, i_c) == pytest.approx(u_eo / u_b, rel=1e-15)
    assert esc.loaded_duty_cycle(u_eo, 1e4, n, u_b, 1.0, i_c) == np.inf  # the battery cannot supply it


def test_esc_current_and_voltage():
    # eqs. (14), (16): I_e = 0.546 * 6.533 A; U_e = 12 - 15.27 * 0.01 V.
    assert esc.esc_current(0.546, 6.533) == pytest.approx(3.567018, rel=1e-9)
    assert esc.esc_input_voltage(12.0, 15.27, 0.01) == pytest.approx(11.8473, rel=1e-9)


def test_battery_current_and_endurance():
    # eq. (17): 4 * 3.567 + 1 = 15.268 A; eq. (22): (5000 - 1000) mAh / 15.2 A * 60/1000 = 15.789 min.
    assert battery.battery_current(3.567, 4, 1.0) == pytest.approx(15.268, rel=1e-12)
    assert battery.endurance(5000 * 3.6, 1000 * 3.6, 15.2) / 60 == pytest.approx(15.789474, rel=1e-6)
    assert battery.endurance(900 * 3.6, 1000 * 3.6, 15.2) == 0.0  # below the reserve
    # eq. (23): 5000 mAh at 45 C = 225 A.
    assert battery.max_battery_current(5000 * 3.6, 45 / 3600) == pytest.approx(225.0, rel=1e-12)


def test_airframe_forward_speed():
    # eq. (67) at theta = 0.5 rad: C_D = 3 (1 - cos^3) + 1.5 (1 - sin^3) = 2.307093;
    # eq. (37) with G = 14.7 N, rho = 1.1831695, S = 0.1 m2: V = 7.670686 m/s.
    assert airframe.drag_coefficient(0.5, 3, 1.5) == pytest.approx(2.307093, rel=1e-6)
    assert airframe.forward_speed(14.7, 0.5, 1.1831695, 0.1, 3, 1.5) == pytest.approx(7.670686, rel=1e-6)
    assert airframe.forward_speed(14.7, 0.0, 1.18, 0.1, 3, 1.5) == 0.0
    assert airframe.drag_coefficient(0.0, 3, 1.5) == 1.5 and airframe.drag_coefficient(math.pi / 2, 3, 1.5) == 3


def test_airframe_load_and_pitch():
    # eqs. (35)-(36): 4 x 6.9075 N against 14.7 N: 12.93 N spare, arccos(14.7 / 27.63) = 57.86 deg.
    assert airframe.maximum_load(27.63, 14.7) == pytest.approx(12.93, rel=1e-12)
    assert math.degrees(airframe.maximum_pitch(27.63, 14.7)) == pytest.approx(57.857, abs=1e-3)
    assert np.isnan(airframe.maximum_pitch(10.0, 14.7))
    assert airframe.rotor_thrust(14.7, 4, math.acos(0.5)) == pytest.approx(7.35, rel=1e-12)


def test_chain_trim_point_table_ii():
    # Problem 1 end to end: the hand values above, chained.
    p = powertrain.trim_point(powertrain.Propulsion(loaded_supply=False), 14.7)
    assert p.total_thrust == pytest.approx(14.7, rel=1e-12)
    assert p.motor_speed / RPM == pytest.approx(5223.918, rel=1e-6)
    assert p.duty_cycle == pytest.approx(0.546001, rel=1e-4)
    assert p.battery_current == pytest.approx(4 * 0.546001 * 6.53287 + 1, rel=1e-4)


def test_chain_throttle_point_solves_eq_30():
    # At sigma the loaded chain satisfies sigma U_e = U_m + I_m R_e with U_e = U_b - I_b R_b.
    spec = powertrain.Propulsion(loaded_supply=True, controller_current=1.0, battery_resistance=0.05)
    for duty in (0.3, 0.8, 1.0):
        p = powertrain.throttle_point(spec, duty, 14.7)
        assert duty * p.esc_voltage == pytest.approx(p.motor_voltage + p.motor_current * spec.esc_resistance,
                                                     rel=1e-12)
    nominal = powertrain.Propulsion(loaded_supply=False)
    p = powertrain.throttle_point(nominal, 0.7, 14.7)
    assert 0.7 * nominal.battery_voltage == pytest.approx(p.motor_voltage + p.motor_current * 0.008, rel=1e-12)


def test_chain_trim_and_throttle_agree():
    # Commanding the trim's duty cycle gives back the trim's thrust.
    spec = powertrain.Propulsion(loaded_supply=True)
    trim = powertrain.trim_point(spec, 20.0, 0.4)
    again = powertrain.throttle_point(spec, trim.duty_cycle, 20.0, 0.4)
    assert again.total_thrust == pytest.approx(20.0 / math.cos(0.4), rel=1e-9)


def test_chain_saturates_an_impossible_trim():
    spec = powertrain.Propulsion()
    p = powertrain.trim_point(spec, 100.0)
    assert p.throttle_saturated and p.duty_cycle == 1.0
    assert p.total_thrust == pytest.approx(powertrain.throttle_point(spec, 1.0, 100.0).total_thrust)
    assert p.total_thrust < 100.0


def test_chain_arrays_match_floats():
    spec = powertrain.Propulsion()
    weights, pitches = np.array([10.0, 14.7, 20.0]), np.array([0.0, 0.3, 0.6])
    batch = powertrain.trim_point(spec, weights, pitches)
    for i, (w, t) in enumerate(zip(weights, pitches)):
        one = powertrain.trim_point(spec, w, t)
        assert batch.battery_current[i] == pytest.approx(float(one.battery_current), rel=1e-14)
        assert batch.forward_speed[i] == pytest.approx(float(one.forward_speed), rel=1e-14)
    duties = np.linspace(0, 1, 6)
    speeds = powertrain.throttle_point(spec, duties, 14.7).motor_speed
    assert speeds[0] == 0.0 and np.all(np.diff(speeds) > 0)
