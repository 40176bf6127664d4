"""What a propulsion test table pins down (``readers.propulsion_test``): the propeller's C_T(n) and C_P(n), and the
motor's constants, each with its standard error and the table's residuals (docs/model.md, "A propulsion test").

* **The propeller.** T = C_T rho n^2 D^4 ([1] eq. (1)) with C_T = c_0 + c_1 (n - n_mid), by linear least squares on
  the thrust of every point (n in rev/s, n_mid the middle of the table's speeds); C_P the same on the torque,
  M = C_P / (2 pi) rho n^2 D^5 ([1] eq. (2)). Without a torque column, the torque is the motor's, K_T (I_m - I_m0)
  ([1] eq. (57)), from the current through the motor model, and the answer says so. The FMU takes the two lines as
  its measured table at the table's lowest and highest speeds (``propeller.table[k].*``): linear between them, held
  and flagged ``propeller_extrapolated`` beyond.
* **The motor**, where the table has voltage and current. [1]'s ESC (eqs. (12)-(14)) turns the supply's U_e, I_e
  at duty sigma into the motor's I_m = I_e / sigma and U_m = sigma U_e - I_m R_e. Then U_m = K_E omega + I_m R_m
  ([1] eq. (59)) by linear least squares gives K_E and R_m; with a torque column, I_m0 is the mean of
  I_m - M / K_E ([1] eq. (57), K_T = K_E); and K_V0 = (U_m0 - I_m0 R_m) / (K_E U_m0) ([1] eq. (61)) at the
  datasheet's U_m0.

A constant the table does not pin (its standard error above its value, or a regression whose columns are
collinear) is left at the datasheet's, said with why. Standard errors are the regressions' (sqrt(s^2 (X^T X)^-1),
s^2 the residual variance): a lower bound where neighbouring points are not independent.
"""
import numpy as np

from multicopter.atmosphere import air_density, altitude_at_pressure
from multicopter.constants import RPM

from .propeller_data import StaticData, table_parameters
from .propulsion_test import PropulsionTestError

# What a propeller's coefficients plausibly are (the UIUC database's span 0.03 to 0.25 for C_T, 0.01 to 0.2 for
# C_P, widened): outside, a column is taken to be in another unit than its header says.
PLAUSIBLE_CT = (0.01, 0.5)
PLAUSIBLE_CP = (0.003, 0.5)
# A table whose speeds span less than this fraction of their middle pins no change of C_T or C_P with the speed:
# the coefficients are taken constant (the fit says so).
SPEED_SPAN = 0.1
# A fitted motor constant that differs from the datasheet's by more than this fraction and 3 standard errors is
# said in one line.
DATASHEET_TOLERANCE = 0.1


def table_density(test, altitude, temperature):
    """The air the table was measured in [kg/m3], and where it came from: the table's temperature and pressure
    columns where it has them ([1] eqs. (3)-(4) at their medians), else the vehicle file's [environment]."""
    t = float(np.median(test.temperature)) if test.temperature is not None else temperature
    if test.pressure is not None:
        p = float(np.median(test.pressure))
        where = (f"the table's pressure ({p:.0f} Pa) and temperature ({t:.1f} degC)" if test.temperature is not None
                 else f"the table's pressure ({p:.0f} Pa) and the vehicle file's temperature ({t:g} degC)")
        return float(air_density(altitude_at_pressure(p, t), t)), where
    where = (f"the table's temperature ({t:.1f} degC) at the vehicle file's altitude ({altitude:g} m)"
             if test.temperature is not None else
             f"the vehicle file's [environment] (altitude {altitude:g} m, {t:g} degC): the table has no "
             f"temperature and pressure columns")
    return float(air_density(altitude, t)), where


def _regression(columns, y):
    """Least squares y = X b: (b, their covariance, the residuals); the covariance infinite where X's columns
    are collinear."""
    x = np.column_stack(columns)
    b, _, rank, _ = np.linalg.lstsq(x, y, rcond=None)
    residual = y - x @ b
    dof = max(len(y) - x.shape[1], 1)
    if rank < x.shape[1]:
        return b, np.full((x.shape[1], x.shape[1]), np.inf), residual
    return b, float(residual @ residual) / dof * np.linalg.inv(x.T @ x), residual


def _coefficient_line(n, y, scale, what):
    """c_0 + c_1 (n - n_mid) fitted to y = scale n^2 (c_0 + c_1 (n - n_mid)): the coefficient at the table's lowest
    and highest speeds with their standard errors, the residuals, and a note where the span pins no slope."""
    low, high = float(n.min()), float(n.max())
    mid = (low + high) / 2
    if high - low < SPEED_SPAN * mid:
        b, cov, residual = _regression([scale * n ** 2], y)
        value, error = float(b[0]), float(np.sqrt(cov[0, 0]))
        return ((value, value), (error, error), residual,
                f"the table's speeds ({low * 60:.0f} to {high * 60:.0f} rpm) span under {100 * SPEED_SPAN:g} % of "
                f"their middle: {what} taken constant")
    b, cov, residual = _regression([scale * n ** 2, scale * n ** 2 * (n - mid)], y)
    ends = []
    for at in (low, high):
        x = np.array([1.0, at - mid])
        ends.append((float(x @ b), float(np.sqrt(x @ cov @ x))))
    return tuple(e[0] for e in ends), tuple(e[1] for e in ends), residual, ""


def fit_table(test, diameter, density, esc_resistance, datasheet):
    """Fit a test table (module docstring).

    Parameters
    ----------
    test : readers.propulsion_test.PropulsionTest
    diameter : float
        Propeller diameter, D_p. [m]
    density : float
        Air density of the test, rho. [kg/m3]
    esc_resistance : float
        The ESC's resistance, R_e. [Ohm]
    datasheet : dict
        The motor's datasheet constants as FMU parameters: motor.kv [rpm/V], motor.resistance [Ohm],
        motor.no_load_current [A], motor.no_load_voltage [V].

    Returns
    -------
    dict
        "parameters": the FMU parameters the table gives (the measured table; the motor's fitted constants);
        "table": the table's own points, {"rpm", "C_T", "C_P"};
        "constants": {name: (value, standard error, unit, how)}; "left": {name: why}; "residuals": {name: RMS};
        "speeds" [rpm]: the table's span; "power_from": "torque" or "current"; "notes".

    Raises
    ------
    PropulsionTestError
        A thrust or torque whose coefficient no propeller has (a column in another unit than its header says), or
        a table with neither torque nor voltage and current (nothing to give C_P).
    """
    n = test.speed / (2 * np.pi)  # [rev/s]
    ct_rows = test.thrust / (density * n ** 2 * diameter ** 4)
    _plausible(test, "thrust", "C_T", ct_rows, PLAUSIBLE_CT)
    constants, left, residuals, notes = {}, {}, {}, []
    thrust, thrust_err, thrust_res, note = _coefficient_line(n, test.thrust, density * diameter ** 4, "C_T")
    notes += [note] if note else []
    residuals["thrust [N]"] = float(np.sqrt(np.mean(thrust_res ** 2)))
    motor = _motor(test, esc_resistance, datasheet, constants, left, residuals)
    if test.torque is not None:
        torque, power_from = test.torque, "torque"
    elif motor is not None:
        ke, no_load = motor
        torque, power_from = ke * (test.current / test.throttle - no_load), "current"
        notes.append("C_P from the current through the motor model (K_T (I_m - I_m0), [1] eq. (57)): the table has "
                     "no torque column")
    else:
        raise PropulsionTestError(f"{test.path}: no torque column, and no voltage and current to take the torque "
                                  f"from: C_P cannot be fitted")
    cp_rows = 2 * np.pi * torque / (density * n ** 2 * diameter ** 5)
    _plausible(test, "torque" if power_from == "torque" else "current", "C_P", cp_rows, PLAUSIBLE_CP)
    power, power_err, power_res, note = _coefficient_line(n, 2 * np.pi * torque, density * diameter ** 5, "C_P")
    notes += [note] if note else []
    residuals["torque [N.m]"] = float(np.sqrt(np.mean((power_res / (2 * np.pi)) ** 2)))
    speeds = (float(test.speed.min() / RPM), float(test.speed.max() / RPM))
    for k, at in enumerate(speeds):
        constants[f"propeller.table[{k + 1}].thrust_coefficient"] = (thrust[k], thrust_err[k], "1",
                                                                     f"C_T at {at:.0f} rpm")
        constants[f"propeller.table[{k + 1}].power_coefficient"] = (power[k], power_err[k], "1",
                                                                    f"C_P at {at:.0f} rpm, from the {power_from}")
    parameters = {**table_parameters(StaticData(np.array(speeds), np.array(thrust), np.array(power))),
                  **{name: value for name, (value, *_rest) in constants.items() if name.startswith("motor.")}}
    return {"parameters": parameters, "constants": constants, "left": left, "residuals": residuals,
            "speeds": speeds, "power_from": power_from, "notes": notes, "points": len(test.speed),
            "table": {"rpm": test.speed / RPM, "C_T": ct_rows, "C_P": cp_rows}}


def _plausible(test, column, name, rows, span):
    median = float(np.median(rows))
    if not span[0] <= median <= span[1]:
        raise PropulsionTestError(f"{test.path}: column {test.columns.get(column, column)} gives {name} = "
                                  f"{median:.3g} (median), where a propeller's is {span[0]:g} to {span[1]:g}: is it "
                                  f"in another unit than its header says, or the propeller's diameter wrong?")


def _motor(test, esc_resistance, datasheet, constants, left, residuals):
    """The motor's constants from the voltage and current (module docstring), into ``constants`` and ``left``:
    (K_E [V.s/rad], I_m0 [A]) for the torque from the current, or None without voltage and current."""
    names = ("motor.kv", "motor.resistance", "motor.no_load_current")
    if test.voltage is None or test.current is None:
        left.update({n: "the table has no voltage and current columns" for n in names})
        return None
    current = test.current / test.throttle  # [1] eq. (14): I_e = sigma I_m
    voltage = test.throttle * test.voltage - current * esc_resistance  # [1] eqs. (12)-(13)
    b, cov, residual = _regression([test.speed, current], voltage)  # [1] eq. (59)
    ke, resistance = float(b[0]), float(b[1])
    ke_err, resistance_err = (float(np.sqrt(cov[k, k])) for k in range(2))
    residuals["motor voltage [V]"] = float(np.sqrt(np.mean(residual ** 2)))
    no_load, no_load_err = datasheet["motor.no_load_current"], None
    if test.torque is not None:
        rest = current - test.torque / ke  # [1] eq. (57), K_T = K_E
        # the mean's scatter and K_E's error through M / K_E, to first order
        no_load = float(np.mean(rest))
        no_load_err = float(np.sqrt(np.var(rest, ddof=1) / len(rest)
                                    + (np.mean(test.torque) / ke ** 2 * ke_err) ** 2))
    else:
        left["motor.no_load_current"] = "the table has no torque column: I_m0 is not told apart from the load"
    if not (ke_err < abs(ke) and ke > 0):
        left.update({n: "the table's speeds and currents do not pin the back-EMF constant apart from the resistance "
                        "(their columns move together)" for n in names})
        return None
    u0 = datasheet["motor.no_load_voltage"]
    kv = (u0 - no_load * resistance) / (ke * u0) / RPM  # [1] eq. (61), in rpm/V
    # K_E's, R_m's (with their covariance) and I_m0's errors through eq. (61), to first order
    d_ke, d_r, d_i0 = -kv / ke, -no_load / (ke * u0) / RPM, -resistance / (ke * u0) / RPM
    kv_err = float(np.sqrt(d_ke ** 2 * cov[0, 0] + d_r ** 2 * cov[1, 1] + 2 * d_ke * d_r * cov[0, 1]
                           + (d_i0 * (no_load_err or 0.0)) ** 2))
    constants["motor.kv"] = (kv, kv_err, "rpm/V", f"[1] eq. (61) from K_E = {ke:.5g} V.s/rad of the motor voltage "
                                                  f"against the speed and current ([1] eq. (59))")
    if resistance_err < abs(resistance) and resistance > 0:
        constants["motor.resistance"] = (resistance, resistance_err, "Ohm", "with K_E")
    else:
        left["motor.resistance"] = (f"{resistance:.3g} +- {resistance_err:.2g} Ohm: the table's currents span too "
                                    f"little to pin it")
    if no_load_err is not None:
        if no_load_err < abs(no_load) and no_load > 0:
            constants["motor.no_load_current"] = (no_load, no_load_err, "A", "the mean of I_m - M / K_E")
        else:
            left["motor.no_load_current"] = f"{no_load:.3g} +- {no_load_err:.2g} A: not pinned by the torque"
            no_load = datasheet["motor.no_load_current"]
    return ke, no_load


def datasheet_differences(fit, datasheet):
    """One line per fitted motor constant that differs from the datasheet's by more than DATASHEET_TOLERANCE and
    3 standard errors."""
    lines = []
    for name in ("motor.kv", "motor.resistance", "motor.no_load_current"):
        if name in fit["constants"] and name in datasheet:
            value, error, unit, _ = fit["constants"][name]
            sheet = datasheet[name]
            if sheet and abs(value - sheet) > max(DATASHEET_TOLERANCE * abs(sheet), 3 * error):
                lines.append(f"{name}: the test table gives {value:.4g} +- {error:.2g} {unit}, the datasheet "
                             f"{sheet:g} ({100 * (value - sheet) / sheet:+.0f} %): the table's is taken")
    return lines
