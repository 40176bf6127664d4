"""Recorded flights through the FMU: one log replayed, a whole campaign (``readers.campaign``) replayed, and its
errors."""
import shutil
from dataclasses import dataclass

import numpy as np
from fmpy import extract

from multicopter.atmosphere import altitude_at_pressure
from multicopter.battery import fraction_drawn_at
from multicopter.constants import MAH, RPM

from .fmu import PropulsionFmu
from .readers.campaign import CRUISE_ROUTES, GROUND_REASON, flies
from .log_inputs import fmu_inputs, motors_on, vehicle_weight
from .readers.log_record import LogError

OUTPUTS = ("battery_current", "esc_voltage", "battery_voltage", "motor_speed")
WH = 3600.0  # [J] per Wh


@dataclass(frozen=True)
class Replay:
    """Measured against predicted, row by row and integrated over a recording's time line."""

    time: np.ndarray  # [s]
    measured_power: np.ndarray  # [W], at the pack's terminals
    predicted_power: np.ndarray  # [W], U_e I_b of the model, at the terminals too
    measured_current: np.ndarray  # [A]
    predicted_current: np.ndarray  # [A]
    motors_on: np.ndarray  # bool
    measured_rotor_speed: np.ndarray = None  # [rad/s]: the ESCs' mean, where the log has their telemetry
    predicted_rotor_speed: np.ndarray = None  # [rad/s]

    @property
    def duration(self):
        return float(self.time[-1] - self.time[0])

    def energies(self):
        """(measured, predicted) energy, the trapezoid integral of the power over the time line. [J]"""
        return (float(np.trapezoid(self.measured_power, self.time)),
                float(np.trapezoid(self.predicted_power, self.time)))

    def charges(self):
        """(measured, predicted) charge, the trapezoid integral of the current. [C]"""
        return (float(np.trapezoid(self.measured_current, self.time)),
                float(np.trapezoid(self.predicted_current, self.time)))

    def power_rms_error(self):
        """Root mean square of predicted less measured power, each row weighted by its share of the time. [W]"""
        weights = np.gradient(self.time)
        return float(np.sqrt(np.sum(weights * (self.predicted_power - self.measured_power) ** 2) / np.sum(weights)))

    def report(self):
        """Measured and predicted current, power, charge and energy, in the units a reader expects."""
        (e_m, e_p), (q_m, q_p) = self.energies(), self.charges()
        on = self.motors_on

        def mean(x, where):
            return float(np.mean(x[where])) if np.any(where) and x is not None else float("nan")
        return {"duration_s": self.duration, "motors_on_s": float(np.sum(np.gradient(self.time)[on])),
                "measured_mean_current_A": float(q_m / self.duration),
                "predicted_mean_current_A": float(q_p / self.duration),
                "measured_mean_power_motors_on_W": mean(self.measured_power, on),
                "predicted_mean_power_motors_on_W": mean(self.predicted_power, on),
                "measured_charge_mAh": q_m / MAH, "predicted_charge_mAh": q_p / MAH,
                "measured_energy_Wh": e_m / WH, "predicted_energy_Wh": e_p / WH,
                "energy_error": (e_p - e_m) / e_m if e_m > 0 else float("nan"),
                "power_rms_error_W": self.power_rms_error(),
                "measured_rotor_speed_rpm": mean(self.measured_rotor_speed, on) / RPM,
                "predicted_rotor_speed_rpm": mean(self.predicted_rotor_speed, on) / RPM}


# A log whose power with the motors on is off the model's by this factor or more is no model error: on the 125 flying
# Matrice 100 recordings the energy errors lie within -14 to -2 % from the specifications and -6 to +7 % calibrated
# (make validate's flights), issue 31's 20 kg quadrotor was 37 % off from its specifications; its 9 ground
# recordings (A1-A3) are off by up to 9 times.
MISMATCH_FACTOR = 3.0


def power_mismatch(measured, predicted):
    """One line where the measured mean power with the motors on [W] is MISMATCH_FACTOR or more off the predicted:
    the log may not hold a flight of this vehicle; None otherwise."""
    if not (measured > 0 and predicted > 0) or 1 / MISMATCH_FACTOR < measured / predicted < MISMATCH_FACTOR:
        return None
    ratio = measured / predicted
    said = f"{ratio:.3g} times" if ratio >= 1 else f"1/{1 / ratio:.3g} of"
    return (f"the measured power with the motors on ({measured:.4g} W) is {said} what the vehicle would draw flying "
            f"so ({predicted:.4g} W): no model error is that large; the log may not hold a flight of this vehicle (a "
            f"bench test, a glide, another vehicle) or its current may be in another unit")


OPENING = 1.0  # [s]: the start of a recording whose voltage gives the pack's state of charge


def replay_parameters(vehicle, log):
    """The vehicle's FMU parameters for one log, with what the log says of the flight's conditions.

    The air density at the log's static pressure where it has one (its median with the motors on, at the vehicle
    file's temperature: a barometer's own temperature is its board's, not the air's), else at the altitude above sea
    level where the log has it (the median of the rows with the motors on); with the discharge curve, the state of
    charge at the start, from the voltage over the log's first ``OPENING`` seconds (U + I R_b: the pack at rest) on
    the vehicle's curve.
    """
    parameters = vehicle.all_parameters()
    on = motors_on(log)
    if log.pressure is not None and np.any(on):  # the air at the barometer's pressure and the vehicle's temperature
        parameters["environment.altitude"] = float(altitude_at_pressure(np.median(log.pressure[on]),
                                                                        parameters["environment.temperature"]))
    elif log.altitude is not None and log.altitude_above_sea_level and np.any(on):
        parameters["environment.altitude"] = float(np.median(log.altitude[on]))
    if parameters["battery.discharge_curve"]:
        parameters["battery.initial_state_of_charge"] = opening_state_of_charge(log, parameters)
    return parameters


def opening_voltage(log, resistance):
    """The pack's voltage at rest at the start of a log: U + I R_b over its first OPENING seconds. [V]"""
    first = log.time <= log.time[0] + OPENING
    return float(np.mean(log.battery_voltage[first] + log.battery_current[first] * resistance))


def opening_state_of_charge(log, parameters):
    """The state of charge at the start of a log, on the curve of the FMU parameters (kept within the FMU's
    (0, 1]). [1]"""
    return float(opening_states_of_charge([log], parameters)[0])


def opening_states_of_charge(logs, parameters):
    """``opening_state_of_charge`` of each log, the curve inverted for all of them in one bisection (a fit asks it
    of every recording at every trial). [1]"""
    cell = np.array([opening_voltage(log, parameters["battery.resistance"]) for log in logs]) \
        / parameters["battery.cell_count"]
    drawn = fraction_drawn_at(cell, *(parameters[f"battery.cell_{k}"] for k in (
        "full_voltage", "exponential_voltage", "exponential_charge", "nominal_voltage", "nominal_charge")))
    return np.clip(1.0 - drawn, 1e-6, 1.0)


def replay(log, vehicle, payload=0.0, fmu=None, unzipdir=None):
    """Replay one log through the FMU.

    Parameters
    ----------
    log : flightlog.FlightLog
        The recording.
    vehicle : vehicles.Vehicle
        The vehicle that flew it (its weight without the payload).
    payload : float, optional
        Payload carried. [kg]
    fmu : path
        The FMU.
    unzipdir : path, optional
        An extraction of ``fmu`` to reuse.

    Returns
    -------
    Replay
    """
    weight = vehicle_weight(vehicle, payload)
    inputs = fmu_inputs(log, weight, vehicle.parameters)
    with PropulsionFmu(replay_parameters(vehicle, log), fmu=fmu, unzipdir=unzipdir) as f:
        out = f.replay(log.time, inputs, OUTPUTS)
    return Replay(time=log.time, measured_power=log.measured_power(),
                  predicted_power=out["esc_voltage"] * out["battery_current"],
                  measured_current=log.battery_current, predicted_current=out["battery_current"],
                  motors_on=inputs["trim"], measured_rotor_speed=log.rotor_speed,
                  predicted_rotor_speed=out["motor_speed"] * RPM if log.rotor_speed is not None else None)


def fly_campaign(recordings, vehicle, fmu):
    """Replay every recording through one FMU (extracted once): (recording, Replay) pairs. A campaign's log that its
    vehicle cannot fly (``log_inputs.fmu_inputs``' LogError) is left out, with why, in its ``left_out`` where it has
    one (``readers.campaign.Campaign``), once however often the campaign is flown (by two vehicles, say); elsewhere
    the error is raised."""
    unzipdir = extract(str(fmu))
    pairs = []
    try:
        for r in recordings:
            try:
                pairs.append((r, replay(r.log, vehicle, r.payload_g / 1000, fmu, unzipdir)))
            except LogError as exc:
                if not hasattr(recordings, "left_out"):
                    raise
                if (r.flight, str(exc)) not in recordings.left_out:
                    recordings.left_out.append((r.flight, str(exc)))
        return pairs
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)


def flight_rows(results):
    """The JSON rows of ``flights``: one per recording."""
    rows = []
    for r, rep in results:
        report = rep.report()
        rows.append({"flight": r.flight, "route": r.route, "payload_g": r.payload_g, "speed_m_s": r.speed,
                     "altitude_m": r.cruise_altitude, "date": r.date, "duration_s": report["duration_s"],
                     "motors_on_s": report["motors_on_s"],
                     "measured_energy_Wh": report["measured_energy_Wh"],
                     "predicted_energy_Wh": report["predicted_energy_Wh"],
                     "energy_error": report["energy_error"],
                     "measured_charge_mAh": report["measured_charge_mAh"],
                     "predicted_charge_mAh": report["predicted_charge_mAh"],
                     "power_rms_error_W": report["power_rms_error_W"],
                     "measured_rotor_speed_rpm": report["measured_rotor_speed_rpm"],
                     "predicted_rotor_speed_rpm": report["predicted_rotor_speed_rpm"]})
    return rows


def with_baseline(rows, baseline):
    """The rows with the naive baseline's energy error beside the model's (a calibrated vehicle's ``baseline``: its
    fit's mean power with the motors on, times each flight's motors-on time) and whether the fit saw the flight."""
    fitted_to = set(baseline["recordings"])
    out = []
    for row in rows:
        measured = row["measured_energy_Wh"] * WH
        out.append({**row, "baseline_energy_error": (baseline["mean_power"] * row["motors_on_s"] - measured) / measured
                    if measured > 0 else float("nan"), "fitted_to": row["flight"] in fitted_to})
    return out


def error_summary(rows, left_out=(), baseline=None):
    """Mean |energy error|, mean signed error and the worst, over the flying recordings, all and by payload; the
    logs left out and why; the rotor speed where measured; beside a calibrated vehicle's figures its naive baseline's
    (``with_baseline``), on the flights it was not fitted to where there are any."""
    flying = [r for r in rows if flies(r["route"])]

    def stats(group, key="energy_error"):
        if not group:
            return {"recordings": 0}
        errors = np.array([r[key] for r in group])
        charge = np.array([(r["predicted_charge_mAh"] - r["measured_charge_mAh"]) / r["measured_charge_mAh"]
                           for r in group])
        worst = int(np.argmax(np.abs(errors)))
        return {"recordings": len(group), "mean_abs_energy_error": float(np.mean(np.abs(errors))),
                "mean_energy_error": float(np.mean(errors)), "worst_energy_error": float(errors[worst]),
                "worst_flight": group[worst]["flight"], "mean_abs_charge_error": float(np.mean(np.abs(charge))),
                "mean_power_rms_error_W": float(np.mean([r["power_rms_error_W"] for r in group]))}
    by_payload = {f"{p:g} g": stats([r for r in flying if r["payload_g"] == p])
                  for p in sorted({r["payload_g"] for r in flying})}
    not_counted = sorted({r["route"] for r in rows if not flies(r["route"])})
    summary = {"flying": stats(flying), "by_payload": by_payload, "not_counted": not_counted,
               "not_counted_why": {route: GROUND_REASON if route in ("A1", "A2", "A3") else "not a route of the dataset"
                                   for route in not_counted},
               "left_out": [{"flight": f, "why": why} for f, why in left_out]}
    measured = [r for r in flying if np.isfinite(r.get("measured_rotor_speed_rpm", float("nan")))]
    if measured:
        errors = np.array([(r["predicted_rotor_speed_rpm"] - r["measured_rotor_speed_rpm"]) /
                           r["measured_rotor_speed_rpm"] for r in measured])
        summary["rotor_speed"] = {"recordings": len(measured), "mean_error": float(np.mean(errors)),
                                  "worst_error": float(errors[np.argmax(np.abs(errors))]),
                                  "measured_rpm": float(np.mean([r["measured_rotor_speed_rpm"] for r in measured])),
                                  "predicted_rpm": float(np.mean([r["predicted_rotor_speed_rpm"] for r in measured]))}
    if baseline:
        held = [r for r in flying if not r["fitted_to"]]
        group = held or flying
        model, naive = stats(group), stats(group, "baseline_energy_error")
        summary["baseline"] = {"held_out": bool(held), "mean_power_W": baseline["mean_power"], "model": model,
                               "baseline": naive, "beats": bool(group) and
                               model["mean_abs_energy_error"] < naive["mean_abs_energy_error"] and
                               abs(model["worst_energy_error"]) < abs(naive["worst_energy_error"])}
    return summary


SPEEDS = (4.0, 6.0, 8.0, 10.0, 12.0)  # [m/s]: the campaign's commanded cruise speeds


def mean_error_by_speed(rows):
    """The mean signed energy error of the route flights (R1-R7) at each commanded speed, and of the hovers ("H")."""
    by = {s: [r["energy_error"] for r in rows if r["route"] in CRUISE_ROUTES and r["speed_m_s"] == s] for s in SPEEDS}
    by["H"] = [r["energy_error"] for r in rows if r["route"] == "H"]
    return {k: float(np.mean(v)) if v else float("nan") for k, v in by.items()}


def error_table(rows):
    """Markdown: the mean signed energy error [%] (and the count) by payload and commanded speed, routes R1-R7; the
    hovers (H) in their own row."""
    route = [r for r in rows if r["route"] in CRUISE_ROUTES]
    speeds = sorted({r["speed_m_s"] for r in route})
    payloads = sorted({r["payload_g"] for r in route})
    lines = ["| payload | " + " | ".join(f"{s:g} m/s" for s in speeds) + " | all |",
             "|---|" + "---|" * (len(speeds) + 1)]

    def cell(group):
        if not group:
            return "-"
        e = np.array([r["energy_error"] for r in group]) * 100
        return f"{np.mean(e):+.1f} % ({len(group)})"
    for p in payloads:
        lines.append(f"| {p:g} g | " + " | ".join(
            cell([r for r in route if r["payload_g"] == p and r["speed_m_s"] == s]) for s in speeds)
                     + f" | {cell([r for r in route if r['payload_g'] == p])} |")
    hovers = [r for r in rows if r["route"] == "H"]
    if hovers:
        lines.append("| hover (H), 0 g | " + " | ".join("" for _ in speeds) + f" | {cell(hovers)} |")
    return "\n".join(lines) + "\n"
