"""Fit a vehicle to its flight logs, and cross-validate the fit.

The fitted FMU parameters, and why these (docs/flights.md, "Fitting a vehicle to its logs"):

* ``vehicle.controller_current``: the current with the motors off, from the rows of the flying recordings
  where they are (the dt-weighted mean, not below 0);
* ``vehicle.frontal_area`` S of [1] eq. (37), from the cruise rows: the tilt and the anemometer's airspeed
  (least squares in V^2, the drag parameters C_1, C_2 left at [1]'s), so that the airspeed the model flies at a
  pitch is the vehicle's;
* the pack: its discharge curve's voltages and its resistance, from its voltage under load (``fit_battery``),
  with ``battery.discharge_curve`` on: the charge a flight draws follows its power over the voltage;
* ``propeller.power_coefficient`` C_P, which sets the power at a thrust (the specs-only model's hover power is
  20 % high): by least squares on the power of every row with the motors on, each row weighted by its time;
* where asked (``extensions`` with "forward_inflow", ``fit-vehicle --forward-inflow``), ``vehicle.inflow_factor``
  k_f with ``vehicle.forward_inflow`` on, with C_P: the power's change from hover to cruise. On the Matrice 100
  it leaves the energy error and its cross-validation as they are (k_f = 0.32), so the calibrated vehicle goes
  without it.

The thrust coefficient stays the specifications' propeller model's (the database model, or [1] eq. (6) with
``model = "paper"``). The logs give the power at a known thrust, not the rotor speed, so
C_T and C_P are told apart only by the motor's small speed-dependent losses: fitted too, C_T runs to its bound
(0.33, C_P to 0.2), far from any propeller's.

The propulsion is evaluated through the vectorised model (``model_replay``), which gives what the FMU gives over
a log (tests/test_flight_logs.py).

One piece: the fit of a vehicle to its logs, its figures and the check of a refit against a shipped file.
"""
import re
from dataclasses import replace

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.optimize import least_squares

from multicopter import airframe, atmosphere, flight, interface, powertrain
from multicopter.battery import cell_voltage
from multicopter.constants import MAH, RPM

from . import fitting
from .replay import opening_states_of_charge, opening_voltage, replay_parameters
from .readers.campaign import FLYING_ROUTES, flies
from .log_inputs import fmu_inputs, motors_on, vehicle_weight

FITTED = ("vehicle.controller_current", "vehicle.frontal_area", "propeller.thrust_coefficient",
          "propeller.power_coefficient", "vehicle.inflow_factor",
          "battery.cell_full_voltage", "battery.cell_exponential_voltage", "battery.cell_nominal_voltage",
          "battery.resistance")  # every parameter a fit may adjust, in the order the files list them
# The cruise rows that fit the frontal area: a speed through the air well above the anemometer's noise, level.
CRUISE_AIRSPEED = 3.0  # [m/s]
CRUISE_CLIMB = 0.5  # [m/s]
FIT_BOUNDS = {"propeller.power_coefficient": (1e-3, 0.2), "vehicle.inflow_factor": (0.0, 2.0),
              "propeller.thrust_coefficient": (1e-3, 0.4)}


def _rows(recordings, vehicle):
    """The FMU inputs and parameters of every row of the recordings, concatenated."""
    parts = []
    for r in recordings:
        weight = vehicle_weight(vehicle, r.payload_g / 1000)
        inputs = fmu_inputs(r.log, weight, vehicle.parameters)
        altitude = replay_parameters(vehicle, r.log)["environment.altitude"]
        parts.append((r, inputs, np.full(len(r.log.time), altitude)))
    inputs = {k: np.concatenate([p[1][k] for p in parts]) for k in parts[0][1]}
    return parts, inputs, np.concatenate([p[2] for p in parts])


def model_replay(recordings, vehicle, rows=None, speed=False):
    """Predicted terminal power and battery current over every row, by the vectorised model.

    Parameters
    ----------
    recordings : list of readers.campaign.Recording
    vehicle : vehicles.Vehicle
        The vehicle. Every row is independent of the others at a constant battery voltage; on the discharge curve
        each flight is held at its opening voltage (``replay.opening_voltage``), where the FMU follows the
        charge. The terminal power U_e I_b = n_r U_eo I_m + I_control U_e ([1] eqs. (14)-(18), with the loaded
        supply) depends on the voltage through the controller's term only: the energies agree with the FMU's
        to I_control times the voltage's fall over a flight (under 0.1 %); the currents do not.
    rows : optional
        ``_rows(recordings, vehicle)``, to reuse.
    speed : bool, optional
        Also the predicted rotor speed [rad/s] of each row (0 with the motors off).

    Returns
    -------
    list of (Recording, predicted power [W], predicted current [A]), with the rotor speed [rad/s] fourth where
    ``speed``
    """
    parameters = vehicle.all_parameters()
    parts, inputs, altitude = rows or _rows(recordings, vehicle)
    voltage = parameters["battery.voltage"]
    if parameters["battery.discharge_curve"]:  # each flight at its opening voltage
        voltage = np.concatenate([np.full(len(r.log.time), opening_voltage(r.log, parameters["battery.resistance"]))
                                  for r, _, _ in parts])
    spec = flight.propulsion({**parameters, "environment.altitude": altitude, "battery.voltage": voltage,
                              "battery.discharge_curve": False})
    on = inputs["trim"]
    with np.errstate(all="ignore"):
        trimmed = powertrain.trim_point(spec, inputs["weight"], inputs["pitch"], inputs["climb_rate"])
        off = powertrain.throttle_point(spec, np.zeros(on.shape), inputs["weight"])
    current = np.where(on, trimmed.battery_current, off.battery_current)
    power = np.where(on, trimmed.esc_voltage * trimmed.battery_current, off.esc_voltage * off.battery_current)
    rotor = np.where(on, trimmed.motor_speed, 0.0)
    out, start = [], 0
    for r, _, _ in parts:
        n = len(r.log.time)
        out.append((r, power[start:start + n], current[start:start + n], *([rotor[start:start + n]] if speed else [])))
        start += n
    return out


# The extensions fitted by default: the pack's curve. The forward inflow, fitted too, leaves the energy error and
# its cross-validation where they are (README, docs/flights.md "What the extensions remove"): left out.
EXTENSIONS = ("discharge_curve",)


def fit_vehicle(vehicle, recordings, start=None, extensions=EXTENSIONS):
    """The vehicle fitted to the flying recordings (module docstring).

    ``extensions`` names the extensions fitted and switched on: "discharge_curve" (the pack's curve and
    resistance), "forward_inflow" (with ``vehicle.inflow_factor``); without them the paper's model alone is fitted:
    C_P, I_control and S, the pack at its constant voltage (what each extension removes, README).

    ``start`` (FMU parameter name -> value, e.g. a fit's ``values``) starts the least squares there instead of at
    the specifications: the cross-validation's folds start from the whole fit.

    Returns
    -------
    (vehicles.Vehicle, dict)
        The fitted vehicle (its ``fitted`` says how each parameter was found) and the fit's figures.
    """
    flying = [r for r in recordings if flies(r.route)]
    if not flying:
        raise ValueError("fit-vehicle: no flying recordings (routes " + ", ".join(FLYING_ROUTES) + ") to fit to")
    parts, inputs, altitude = _rows(flying, vehicle)
    dt = np.concatenate([np.gradient(r.log.time) for r in flying])
    measured_current = np.concatenate([r.log.battery_current for r in flying])
    measured_power = np.concatenate([r.log.measured_power() for r in flying])
    on = inputs["trim"]
    controller, controller_error = _weighted_mean(measured_current[~on], dt[~on])

    parameters = vehicle.all_parameters()
    left = unfitted(flying)
    if "vehicle.frontal_area" in left:
        cruise = np.zeros(len(dt), bool)
        area, area_error = parameters["vehicle.frontal_area"], vehicle.standard_errors.get("vehicle.frontal_area",
                                                                                             float("nan"))
    else:
        airspeed = np.concatenate([r.log.airspeed for r in flying])
        cruise = on & (airspeed > CRUISE_AIRSPEED) & (np.abs(inputs["climb_rate"]) < CRUISE_CLIMB) & \
            (inputs["pitch"] > 0)
        density = atmosphere.air_density(altitude[cruise], parameters["environment.temperature"])
        pitch = inputs["pitch"][cruise]
        a = 2 * inputs["weight"][cruise] * np.tan(pitch) / (
            density * airframe.drag_coefficient(pitch, parameters["vehicle.drag_c1"], parameters["vehicle.drag_c2"]))
        area, area_error = _area(a, airspeed[cruise] ** 2)

    inflow = "forward_inflow" in extensions
    battery, voltage_rms, battery_errors, battery_at_bound = fit_battery(vehicle, flying, start) \
        if "discharge_curve" in extensions else ({}, float("nan"), {}, {})
    base = vehicle.with_parameters(**{"vehicle.controller_current": controller, "vehicle.forward_inflow": inflow,
                                      **({} if "vehicle.frontal_area" in left else {"vehicle.frontal_area": area}),
                                      **battery})
    rows = (parts, inputs, altitude)
    thrust, thrust_error, thrust_bound, speed_rms = ({}, {}, {}, float("nan")) \
        if "propeller.thrust_coefficient" in left else fit_thrust(base, flying, rows, start)
    base = base.with_parameters(**thrust)
    names = ("propeller.power_coefficient", "vehicle.inflow_factor")[:2 if inflow else 1]
    weights = np.sqrt(dt[on])

    def trial(x):
        return base.with_parameters(**dict(zip(names, map(float, x))))

    def residuals(x):
        predicted = np.concatenate([p for _, p, _ in model_replay(flying, trial(x), rows)])
        return weights * (predicted[on] - measured_power[on])

    spec = flight.propulsion(parameters)
    first = np.array([start[n] for n in names]) if start else \
        np.array([2 * np.pi * float(spec.torque_coefficient), 1.0][:len(names)])  # C_P = 2 pi C_M
    low, high = zip(*(FIT_BOUNDS[n] for n in names))
    solution = least_squares(residuals, np.clip(first, low, high), bounds=(low, high), x_scale=[0.01, 0.1][:len(names)],
                             xtol=FTOL, ftol=FTOL, gtol=FTOL)
    fitted = trial(solution.x)
    with_speed = sum(1 for r in flying if r.log.rotor_speed is not None)
    how = {
        "vehicle.controller_current": f"the mean current with the motors off over {int(np.sum(~on))} rows of "
                                      f"{len(flying)} flying recordings",
        "vehicle.frontal_area": f"[1] eq. (37) fitted to the tilt and the anemometer airspeed of {int(np.sum(cruise))} "
                                f"cruise rows (airspeed above {CRUISE_AIRSPEED:g} m/s, climb under {CRUISE_CLIMB:g} m/s)",
        "propeller.thrust_coefficient": f"least squares on the ESCs' rotor speed of the rows with the motors on in "
                                        f"{with_speed} recordings, at the vehicle's weight (RMS error "
                                        f"{speed_rms / RPM:.0f} rpm)",
        "propeller.power_coefficient": f"least squares on the power of {int(np.sum(on))} rows with the motors on "
                                       + ("(C_T fitted to the rotor speed)" if thrust else
                                          f"(C_T of the {vehicle.propeller_model_name} propeller model)"),
        "vehicle.inflow_factor": "with propeller.power_coefficient, vehicle.forward_inflow on",
        "battery.cell_full_voltage": f"least squares on the voltage of {len(dt)} rows, with the discharge curve on "
                                     f"(RMS error {voltage_rms:.3f} V)",
        "battery.cell_exponential_voltage": "with battery.cell_full_voltage",
        "battery.cell_nominal_voltage": "with battery.cell_full_voltage",
        "battery.resistance": "with battery.cell_full_voltage",
    }
    how = {n: how[n] for n in FITTED if n in ("vehicle.controller_current", "vehicle.frontal_area", *thrust, *names,
                                              *battery) and n not in left}
    errors = {"vehicle.controller_current": controller_error, "vehicle.frontal_area": area_error, **thrust_error,
              **dict(zip(names, map(float, fitting.standard_errors(solution)))), **battery_errors}
    bounds = {**thrust_bound, **at_bounds(solution, names, low, high), **battery_at_bound}
    how = {n: how[n] + (f"; {bounds[n]}" if n in bounds else "") for n in how}
    fitted = replace(fitted, name=vehicle.name.replace("(specifications)", "").strip() + " (calibrated)",
                     fitted=how)
    return fitted, {"rows": int(len(dt)), "motors_on_rows": int(np.sum(on)), "cruise_rows": int(np.sum(cruise)),
                    "power_rms_W": float(np.sqrt(np.mean(solution.fun ** 2) / np.mean(dt[on]))),
                    "voltage_rms_V": voltage_rms, "rotor_speed_rms_rpm": speed_rms / RPM,
                    "values": {n: fitted.parameters[n] for n in how},
                    "standard_errors": {n: errors[n] for n in how}, "at_bound": {n: bounds[n] for n in how
                                                                                 if n in bounds},
                    "power_tolerance": fitting.refit_tolerance(solution, FTOL), "left": left,
                    "baseline": {"mean_power": baseline_power(flying), "recordings": [r.flight for r in flying]}}


def at_bounds(solution, names, low, high):
    """{name: why} of the fitted constants a least squares left on a bound: the data would take them past it."""
    found = {}
    for k, name in enumerate(names):
        side = solution.active_mask[k]
        if side:
            bound = (low if side < 0 else high)[k]
            unit = interface.BY_NAME[name].unit
            found[name] = (f"at its {'lower' if side < 0 else 'upper'} bound {bound:g}"
                           f"{' ' + unit if unit not in ('', '1') else ''}: the data would take it past what such a "
                           f"part can have, so a constant the fit holds elsewhere (the vehicle file's) is likely off; "
                           f"no standard error")
    return found


def fit_thrust(vehicle, flying, rows, start=None):
    """C_T fitted to the rotor speed the ESCs report, at the vehicle's weight: the thrust side of the propeller.

    The trim's rotor speed at a thrust depends on C_T alone ([1] eq. (1)), so each row with the motors on in a log
    with ESC telemetry pins it: least squares on the speed, each row weighted by its time. Returns ({name: C_T},
    {name: its standard error}, {name: at a bound, why}, the RMS speed error [rad/s]); all empty (and nan) where no
    log has the telemetry.
    """
    name = "propeller.thrust_coefficient"
    parts = rows[0]
    chosen = np.concatenate([np.full(len(r.log.time), r.log.rotor_speed is not None) for r, _, _ in parts])
    if not chosen.any():
        return {}, {}, {}, float("nan")
    on = rows[1]["trim"] & chosen
    measured = np.concatenate([r.log.rotor_speed if r.log.rotor_speed is not None else np.zeros(len(r.log.time))
                               for r, _, _ in parts])
    dt = np.concatenate([np.gradient(r.log.time) for r, _, _ in parts])
    weights = np.sqrt(dt[on])

    def residuals(x):
        predicted = np.concatenate([s for _, _, _, s in model_replay(flying, vehicle.with_parameters(
            **{name: float(x[0])}), rows, speed=True)])
        return weights * (predicted[on] - measured[on])

    low, high = FIT_BOUNDS[name]
    spec = flight.propulsion(vehicle.all_parameters())
    first = start[name] if start and name in start else float(np.mean(spec.coefficients(np.mean(measured[on]))[0]))
    solution = least_squares(residuals, [min(max(first, low), high)], bounds=([low], [high]), x_scale=[0.01],
                             xtol=FTOL, ftol=FTOL, gtol=FTOL)
    rms = float(np.sqrt(np.sum(solution.fun ** 2) / np.sum(weights ** 2)))
    return ({name: float(solution.x[0])}, {name: float(fitting.standard_errors(solution)[0])},
            at_bounds(solution, (name,), (low,), (high,)), rms)


def baseline_power(recordings):
    """The naive baseline's power: the mean measured power with the motors on over the recordings, each row
    weighted by its time. [W]"""
    on = [motors_on(r.log) for r in recordings]
    dt = [np.gradient(r.log.time) for r in recordings]
    energy = sum(float(np.sum((r.log.measured_power() * w)[m])) for r, w, m in zip(recordings, dt, on))
    return energy / sum(float(np.sum(w[m])) for w, m in zip(dt, on))


def baseline_errors(recordings, power):
    """The naive baseline's energy error of each recording: ``power`` times its motors-on time against its
    measured energy, {flight: error}."""
    errors = {}
    for r in recordings:
        measured = np.trapezoid(r.log.measured_power(), r.log.time)
        motors = float(np.sum(np.gradient(r.log.time)[motors_on(r.log)]))
        errors[r.flight] = float((power * motors - measured) / measured)
    return errors


def unfitted(recordings):
    """The constants the recordings' columns cannot determine, each with why: {FMU parameter name: reason}. The
    frontal area needs the airspeed and, apart from it, the tilt in every log ([1] eq. (37) relates them); the thrust
    coefficient the rotor speed in one log at least."""
    left = {}
    no_airspeed = [r.flight for r in recordings if r.log.airspeed is None]
    no_tilt = [r.flight for r in recordings if r.log.tilt is None]
    if no_airspeed:
        left["vehicle.frontal_area"] = (f"no airspeed column in {len(no_airspeed)} of the {len(recordings)} logs "
                                        f"(e.g. {no_airspeed[0]}): [1] eq. (37) needs the airspeed at a tilt")
    elif no_tilt:
        left["vehicle.frontal_area"] = (f"no tilt column in {len(no_tilt)} of the {len(recordings)} logs (e.g. "
                                        f"{no_tilt[0]}): their pitch is eq. (37)'s of the airspeed at the frontal "
                                        "area itself")
    if all(r.log.rotor_speed is None for r in recordings):
        left["propeller.thrust_coefficient"] = ("no rotor speed in the logs (ESC telemetry): the power at a known "
                                                "thrust tells C_T from C_P only through the motor's small losses, "
                                                "so C_T stays the propeller model's")
    return left


FTOL = 1e-10  # the least squares' tolerances (ftol, xtol, gtol): the refit's tolerance follows from ftol


def _weighted_mean(x, weights):
    """The weighted mean of ``x`` (not below 0; 0 without rows) and its standard error, (sum w^2 (x - m)^2)^1/2 / sum w."""
    if not len(x):
        return 0.0, float("nan")
    mean = float(np.sum(weights * x) / np.sum(weights))
    return max(0.0, mean), float(np.sqrt(np.sum((weights * (x - mean)) ** 2)) / np.sum(weights))


def _area(a, v2):
    """S of [1] eq. (37) by least squares in V^2 = a / S (in u = 1 / S: u = sum a V^2 / sum a^2), and its standard
    error S^2 s / (sum a^2)^1/2, s^2 the residual variance."""
    u = float(np.sum(a * v2) / np.sum(a * a))
    s = np.sqrt(np.sum((v2 - a * u) ** 2) / max(len(a) - 1, 1))
    return 1 / u, float(s / np.sqrt(np.sum(a * a)) / u ** 2)


BATTERY_FITTED = ("battery.cell_full_voltage", "battery.cell_exponential_voltage", "battery.cell_nominal_voltage",
                  "battery.resistance")
# The fit's bounds for a LiPo pack (the FMU's default curve, vehicles.CHEMISTRIES["LiPo"]): for a pack of another
# chemistry, or a curve from its datasheet, each voltage's bounds move with the vehicle's own curve point.
BATTERY_BOUNDS = {"battery.cell_full_voltage": (3.8, 4.5), "battery.cell_exponential_voltage": (3.6, 4.4),
                  "battery.cell_nominal_voltage": (3.0, 3.9), "battery.resistance": (0.0, 0.5)}


def battery_bounds(parameters):
    """(low, high) of BATTERY_FITTED for a vehicle: BATTERY_BOUNDS moved by its curve's distance from LiPo's."""
    bounds = []
    for name in BATTERY_FITTED:
        low, high = BATTERY_BOUNDS[name]
        shift = parameters[name] - interface.BY_NAME[name].start if name != "battery.resistance" else 0.0
        bounds.append((low + shift, high + shift))
    return tuple(zip(*bounds))


def fit_battery(vehicle, recordings, start=None):
    """The pack's discharge curve and resistance fitted to its voltage under load.

    The curve's voltages V_full, V_exp, V_nom (``battery.cell_voltage``; its charges f_exp, f_nom kept) and R_b,
    by least squares on the measured voltage of every row: U = n_s E(q) - I R_b, the charge drawn q from the
    state of charge at the start (``replay.opening_states_of_charge`` on the trial curve) and the measured
    current's integral. Each row is weighted by its time.

    The fit starts from the vehicle's curve (its chemistry's or its datasheet's, ``vehicles.CHEMISTRIES``) and keeps
    within ``battery_bounds`` of it.

    Returns
    -------
    (dict, float, dict, dict)
        The fitted FMU parameters (with ``battery.discharge_curve`` on), the RMS voltage error [V], the fitted
        parameters' standard errors (``fitting.standard_errors``), and {name: why} of those left on a bound.
    """
    parameters = vehicle.all_parameters()
    capacity = parameters["battery.capacity"] * MAH
    cells = parameters["battery.cell_count"]
    drawn = [cumulative_trapezoid(r.log.battery_current, r.log.time, initial=0.0) / capacity for r in recordings]
    weights = np.sqrt(np.concatenate([np.gradient(r.log.time) for r in recordings]))
    measured = np.concatenate([r.log.battery_voltage for r in recordings])
    current = np.concatenate([r.log.battery_current for r in recordings])

    def trial(x):
        return {**parameters, **dict(zip(BATTERY_FITTED, map(float, x))), "battery.discharge_curve": True}

    def residuals(x):
        p = trial(x)
        opening = opening_states_of_charge([r.log for r in recordings], p)
        x_drawn = np.concatenate([1 - s + d for s, d in zip(opening, drawn)])
        e = cell_voltage(x_drawn, p["battery.cell_full_voltage"], p["battery.cell_exponential_voltage"],
                         p["battery.cell_exponential_charge"], p["battery.cell_nominal_voltage"],
                         p["battery.cell_nominal_charge"])
        return weights * (cells * e - current * p["battery.resistance"] - measured)

    low, high = battery_bounds(parameters)
    first = np.clip([(start or parameters)[n] for n in BATTERY_FITTED], low, high)
    solution = least_squares(residuals, first, bounds=(low, high), x_scale=[0.05, 0.05, 0.05, 0.01], xtol=FTOL,
                             ftol=FTOL, gtol=FTOL)
    fitted = {n: trial(solution.x)[n] for n in BATTERY_FITTED}
    rms = float(np.sqrt(np.sum(solution.fun ** 2) / np.sum(weights ** 2)))
    errors = dict(zip(BATTERY_FITTED, map(float, fitting.standard_errors(solution))))
    return {**fitted, "battery.discharge_curve": True}, rms, errors, at_bounds(solution, BATTERY_FITTED, low, high)


def energy_errors(recordings, vehicle):
    """(predicted - measured) / measured energy of each recording, by the vectorised model: {flight: error}."""
    errors = {}
    for r, power, _ in model_replay(recordings, vehicle):
        measured = np.trapezoid(r.log.measured_power(), r.log.time)
        errors[r.flight] = float((np.trapezoid(power, r.log.time) - measured) / measured)
    return errors


# Issue 15's goal for the calibrated vehicle on recordings it was not fitted to.
GOAL_MEAN = 0.03  # mean |energy error|
GOAL_WORST = 0.10  # the largest |energy error|


def goal_met(cv):
    """True when every split of ``cross_validation`` meets the goal."""
    return all(c["mean_abs"] <= GOAL_MEAN and abs(c["worst"]) <= GOAL_WORST for c in cv.values())


SPLITS = {"by payload": lambda r: r.payload_g, "by date": lambda r: r.date}


def cross_validation(vehicle, recordings, splits=tuple(SPLITS), extensions=EXTENSIONS, start=None):
    """Held-out energy errors of the fit: every flying recording predicted by a fit that did not see it.

    Two splits: by payload (fit on the other payload's recordings) and by date (leave one day out). Each fold's
    fit starts from ``start``, the whole fit's ``values`` (fitted here when not given). Beside it the naive baseline
    of each fold (``baseline_power`` of its training recordings times each held-out flight's motors-on time).

    Returns
    -------
    dict
        split -> {"errors": {flight: error}, "mean_abs", "worst", "worst_flight", "folds", "baseline": the same
        figures of the naive baseline, "beats_baseline": lower on the mean |error| and on the worst}.
    """
    flying = [r for r in recordings if flies(r.route)]
    start = start or fit_vehicle(vehicle, flying, extensions=extensions)[1]["values"]
    result = {}
    for split in splits:
        key = SPLITS[split]
        errors, naive = {}, {}
        groups = sorted({key(r) for r in flying})
        for g in groups:
            held = [r for r in flying if key(r) == g]
            train = [r for r in flying if key(r) != g]
            fitted, _ = fit_vehicle(vehicle, train, start, extensions)
            errors.update(energy_errors(held, fitted))
            naive.update(baseline_errors(held, baseline_power(train)))
        result[split] = {**error_figures(errors), "errors": errors, "folds": len(groups),
                         "baseline": error_figures(naive)}
        result[split]["beats_baseline"] = beats(result[split], result[split]["baseline"])
    return result


def error_figures(errors):
    """Mean |error|, mean, worst and its flight of {flight: energy error}."""
    values = np.array(list(errors.values()))
    worst = int(np.argmax(np.abs(values)))
    return {"mean_abs": float(np.mean(np.abs(values))), "mean": float(np.mean(values)), "worst": float(values[worst]),
            "worst_flight": list(errors)[worst], "recordings": len(values)}


def beats(model, baseline):
    """Whether the model's errors are below the baseline's on the mean |error| and on the worst flight."""
    return model["mean_abs"] < baseline["mean_abs"] and abs(model["worst"]) < abs(baseline["worst"])


def vehicle_toml(vehicle, spec_path, fit, logs="the CMU Matrice 100 recordings"):
    """The calibrated vehicle file's text: the specs file's parameters and the fitted ones, with how, and the naive
    baseline of the recordings (``logs``: what they are, for its source line)."""
    sections = {}
    if vehicle.propeller_model_name not in ("paper", "measured"):
        sections["propeller"] = {"model": vehicle.propeller_model_name}  # its constants are the model's, not written
    for name, value in vehicle.parameters.items():
        if name in vehicle.model_values and vehicle.model_values[name] == value:
            continue
        section, key = name.split(".", 1)
        sections.setdefault(section, {})[key] = value
    if vehicle.chemistry:
        sections.setdefault("battery", {})["chemistry"] = vehicle.chemistry
    lines = [f"# {vehicle.name}: generated by `python -m validation fit-vehicle {spec_path.stem} --logs DIR "
             f"--out FILE`",
             f"# from the specifications in {spec_path.name} and {fit['rows']} rows of recorded flight: do not edit.",
             "# docs/flights.md, \"Fitting a vehicle to its logs\", says what is fitted and why.",
             f'name = "{vehicle.name}"', f'source = "{vehicle.source}; fitted to {logs}"',
             f"weight = {vehicle.weight!r}  # [N]", "", "[fitted]"]
    lines += [f'"{k}" = "{v}"' for k, v in vehicle.fitted.items()]
    lines += ["", "# each fitted parameter's standard error (validation/fitting.py), what a refit is held to; one on a",
              "# bound has none (its [fitted] line says so)", "[standard_error]"]
    lines += [f'"{k}" = {v!r}' for k, v in fit["standard_errors"].items() if np.isfinite(v)]
    lines += ["", "# the naive baseline `flights` sets beside this vehicle's figures: the mean power with the motors",
              "# on of the recordings fitted to, times a flight's motors-on time", "[baseline]",
              f"mean_power = {fit['baseline']['mean_power']!r}  # [W]",
              "recordings = [" + ", ".join(f'"{n}"' for n in fit["baseline"]["recordings"]) + "]"]
    for section in vehicle_sections(sections):
        lines += ["", f"[{section}]"]
        for key, value in sections[section].items():
            if key == "model":
                lines.append(f'model = "{value}"  # the propeller model the specifications fly (docs/commands.md)')
                continue
            if key == "chemistry":
                lines.append(f'chemistry = "{value}"')
                continue
            var = interface.BY_NAME[f"{section}.{key}"]
            text = str(value).lower() if isinstance(value, bool) else (str(value) if var.type == "Integer"
                                                                      else repr(float(value)))
            bare = key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else f'"{key}"'  # a table's "table[1].speed"
            lines.append(f"{bare} = {text}" + (f"  # [{var.unit}]" if var.unit not in ("", "1") else ""))
    return "\n".join(lines) + "\n"


def vehicle_sections(sections):
    """The component tables in the FMU's order."""
    order = list(dict.fromkeys(v.name.split(".")[0] for v in interface.PARAMETERS))
    return [s for s in order if s in sections]


def fit_check(fresh, fit, shipped, recordings):
    """How a fresh fit compares with a shipped calibrated vehicle, held to what the logs pin down.

    The shipped file is reproduced when the same parameters are fitted, each within its shipped standard error
    (``[standard_error]``; one held at a bound: the same value), and the energy each flying recording is predicted to
    draw moves by no more than the power fit's tolerance allows: the weighted power residuals of two converged fits
    differ by at most ``fit["power_tolerance"]`` = sqrt(ftol) |r| (``fitting.refit_tolerance``), so a flight of
    duration T_f, by Cauchy-Schwarz, by at most sqrt(T_f) times that in energy.

    Returns
    -------
    (list of str, float, float)
        Every problem found (none: reproduced), the largest energy difference as a fraction of its flight's
        tolerance, and the largest parameter difference as a fraction of its standard error.
    """
    problems = []
    if set(fresh.fitted) != set(shipped.fitted):
        problems.append(f"fitted {sorted(fresh.fitted)}, shipped {sorted(shipped.fitted)}")
    worst_constant = 0.0
    for name in sorted(set(fresh.fitted) & set(shipped.fitted)):
        a, b = fresh.parameters[name], shipped.parameters.get(name)
        error = shipped.standard_errors.get(name, float("nan"))
        far = abs(a - b) / error if error > 0 else (0.0 if a == b else float("inf"))
        worst_constant = max(worst_constant, far)
        if not far <= 1:
            problems.append(f"{name}: fresh {a!r}, shipped {b!r} +- {error:.3g}")
    flying = [r for r in recordings if flies(r.route)]
    worst_energy = 0.0
    for (r, mine, _), (_, theirs, _) in zip(model_replay(flying, fresh), model_replay(flying, shipped)):
        moved = abs(np.trapezoid(mine - theirs, r.log.time))
        allowed = np.sqrt(r.log.time[-1] - r.log.time[0]) * fit["power_tolerance"]
        worst_energy = max(worst_energy, moved / allowed)
        if moved > allowed:
            problems.append(f"flight {r.flight}: predicted energy moved by {moved:.3g} J, more than the fit's "
                            f"{allowed:.3g} J")
    return problems, worst_energy, worst_constant
