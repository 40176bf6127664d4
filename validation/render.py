"""The command line's text: every line a command prints, rendered from what it returned (``commands``): one function
per command, of the same name, giving (stdout lines, stderr lines); and the pieces they share."""
import json
import math
from pathlib import Path

import numpy as np

from multicopter import interface
from multicopter.problems import UNITS, contradictions, rating_rows

from . import logfit
from .design.uncertainty import nominal_position
from .readers.propeller_data import reynolds_outside
from .tables import fixed_width



PART_NAMES = {"motor": "motor", "esc": "ESC", "battery": "battery"}


def rating_report(result):
    """The ratings block of the problems table: current, rating and margin per case and part, and a
    warning line for every rating exceeded."""
    lines = ["ratings (Problem 2 is there to check them):",
             f"  {'case':14s}{'part':9s}{'current [A]':>12s}{'rating [A]':>12s}{'margin [A]':>12s}"]
    warnings = []
    for case, part, current, rating, margin, exceeded in rating_rows(result):
        label = case.replace("_", " ")
        shown = ("not rated", "") if rating is None else (f"{rating:.4g}", f"{margin:+.4g}")
        lines.append(f"  {label:14s}{PART_NAMES[part]:9s}{current:12.4g}{shown[0]:>12s}{shown[1]:>12s}"
                     + ("  EXCEEDED" if exceeded else ""))
        if exceeded:
            warnings.append(f"WARNING: at {label} the {PART_NAMES[part]} draws {current:.4g} A, over its rating of "
                            f"{rating:.4g} A by {-margin:.4g} A")
    return lines + warnings


PROBLEM_NAMES = {"hover": "hover", "max_load": "maximum load"}


def not_possible_lines(reasons):
    """One line per problem the vehicle cannot do (``problems.not_possible``): ``hover: not possible, ...``."""
    return [f"{PROBLEM_NAMES[problem]}: not possible, {why}" for problem, why in reasons.items()]


def notes(vehicle, result, head_wind, speed):
    """What the numbers leave unsaid: defaults taken, a Problem 4 that cannot be answered, no headway, figures that
    read against each other (``problems.contradictions``), an extrapolated propeller; one line each. What the
    vehicle cannot do is ``not_possible_lines``'."""
    notes = defaults_notes(vehicle)
    if "vehicle.frontal_area" not in vehicle.parameters:
        notes.append("Problem 4 (maximum speed and distance) needs vehicle.frontal_area, which the file does not "
                     "give: add it, or fit it to a known maximum speed with `python -m validation fit-area "
                     f"{vehicle.path or vehicle.key} V_MAX`" + (" (so is --speed)" if speed is not None else ""))
    if result.get("max_distance_no_headway"):
        notes.append(f"Problem 4: the head wind of {head_wind:g} m/s reaches the airspeed at every pitch (V_max "
                     f"{result['max_speed']:.3g} m/s): the vehicle makes no headway, no distance")
    if result.get("cruise_unreachable"):
        notes.append(f"--speed {speed:g} m/s is above the vehicle's maximum speed {result['max_speed']:.3g} m/s")
    elif result.get("cruise_no_headway"):
        notes.append(f"--speed {speed:g} m/s into a head wind of {head_wind:g} m/s: no headway, no range")
    notes += contradictions(result)
    for key, outside in result.items():
        if key.endswith("_propeller_extrapolated") and outside:
            case = key.removesuffix("_propeller_extrapolated").replace("_", " ")
            notes.append(f"for {case} the propeller turns outside the speeds its coefficients come from: "
                         + (f"{vehicle.propeller_source}: its nearest end is held there" if
                            vehicle.propeller_source.startswith("measured") else
                            f"{vehicle.propeller_source or 'the propeller model'} is extrapolated there"))
    if vehicle.propeller_model_name not in ("paper", "measured"):
        speeds = [result[k] for k in ("hover_motor_speed", "full_throttle_motor_speed")
                  if k in result and not math.isnan(result[k])]
        values = vehicle.all_parameters()
        line = speeds and reynolds_outside(vehicle.propeller_model_name, values["propeller.diameter"],
                                           values["propeller.pitch"], speeds)
        notes += [line] if line else []
    notes += supply_voltage_notes(vehicle, result)
    return notes


# A supply voltage within 2 % of a test table's span counts as inside it: the bench's voltmeter, and the sag of a
# supply between one reading and the next, move its readings by about that much.
VOLTAGE_MARGIN = 0.02


def supply_voltage_notes(vehicle, result):
    """A line for each case whose ESC supply voltage [V] lies outside the voltages a test table was measured at
    (the motor's constants fitted there then work beyond them); none without a test table or its voltages."""
    span = vehicle.propulsion_test.get("voltages")
    if not span:
        return []
    low, high = span[0] * (1 - VOLTAGE_MARGIN), span[1] * (1 + VOLTAGE_MARGIN)
    return [f"for {case.replace('_', ' ')} the ESC's supply is {result[f'{case}_esc_voltage']:.3g} V, outside the "
            f"{span[0]:.3g} to {span[1]:.3g} V the test table was measured at: the motor's constants fitted there "
            f"work beyond it"
            for case in ("hover", "full_throttle") if not low <= result.get(f"{case}_esc_voltage", low) <= high]


def defaults_notes(vehicle):
    """What the vehicle took where its file is silent: the defaults (``Vehicle.defaults``) and the weight summed
    from its parts; a line each."""
    notes = [vehicle.weighed] if vehicle.weighed else []
    if vehicle.defaults:
        notes.append("defaults taken, the file having none: " + ", ".join(
            f"{k} = {str(v).lower() if isinstance(v, bool) else f'{v:g}'}{interface.BY_NAME[k].unit_suffix}"
            + (" (from battery.voltage at 3.7 V a cell)" if k == "battery.cell_count" else "")
            for k, v in vehicle.defaults.items()))
    return notes


def parameter_notes(vehicle, rotors=False):
    """What a parameter set for a host (``parameters``) leaves to the FMU or took, a line each: the defaults, a
    frontal area the file has not (left out), and for the rotor-level FMU its own parameters'."""
    notes = defaults_notes(vehicle)
    if not rotors and "vehicle.frontal_area" not in vehicle.parameters:  # the rotor-level FMU flies no pitch
        var = interface.BY_NAME["vehicle.frontal_area"]
        notes.append(f"vehicle.frontal_area is left out, the file having none: the FMU's start value "
                     f"({var.start:g} m2, the paper's Table II vehicle) flies a pitch; give [vehicle] frontal_area "
                     "for forward flight")
    return notes + (vehicle.rotor_notes() if rotors else [])


def json_value(x):
    """A JSON value: NaN as null (JSON has no NaN), numpy numbers as Python's."""
    if isinstance(x, bool) or x is None:
        return x
    x = float(x)
    return None if x != x else x


def band_text(vehicle, summary, drawn, spread, samples):
    """The band's table, each quantity's nominal with the percentile it sits at, and why it sits there: where the
    vehicle's own constants lie in the ranges drawn, or the spread drawn with and how far outside its data the
    propeller model works."""
    rows = [(k, UNITS.get(k, ""), f"{s['nominal']:.5g}", f"p{s['nominal_percentile']:.0f}", f"{s['p5']:.5g}",
             f"{s['p50']:.5g}", f"{s['p95']:.5g}", f"{s['mean']:.5g}") for k, s in summary.items()]
    table = fixed_width(("quantity", "unit", "nominal", "nominal at", "p5", "p50", "p95", "mean"), rows)
    if not drawn:
        return (f"{vehicle.name}: {samples} draws of C_T and C_P around its propeller model's ({vehicle.propeller_model}), "
                f"log-normal with sigma {spread.thrust:.3g} and {spread.power:.3g}: {spread.basis}"
                + (f"\n{spread.line()}" if spread.widened else "") + "\n" + table
                + "\nwhy the nominal sits there: the draws are centred on the model, so it sits near the middle of "
                  "each band")
    ends = [f"{name.split('.')[1]} {value:g} (its {'low' if at <= 0.1 else 'high'} end)"
            for name, (value, at) in nominal_position(vehicle, drawn).items() if at <= 0.1 or at >= 0.9]
    why = ("why the nominal sits there: " + ("the vehicle's own constants are at an end of the ranges drawn: "
                                            + ", ".join(ends) if ends else "none of the vehicle's constants is at an "
                                                                            "end of the range drawn"))
    return (f"{vehicle.name}: {samples} draws, uniform over " + ", ".join(f"{k.split('.')[1]} [{a:g}, {b:g}]"
                                                                        for k, (a, b) in drawn.items())
            + "\n" + table + "\n" + why)


def shown(value):
    return str(value).lower() if isinstance(value, bool) else f"{value:g}"


def percent(x):
    return "-" if x is None or x != x else f"{100 * x:+.1f} %"


def energy_summary_text(summary):
    """The energy errors of a campaign, one line per group."""
    def line(label, s):
        if not s["recordings"]:
            return f"  {label:17s}   0 recordings"
        return (f"  {label:17s}{s['recordings']:4d} recordings: mean |energy error| "
                f"{100 * s['mean_abs_energy_error']:.1f} %"
                f" (mean {percent(s['mean_energy_error'])}), worst {percent(s['worst_energy_error'])} (flight "
                f"{s['worst_flight']}); mean |charge error| {100 * s['mean_abs_charge_error']:.1f} %, power RMS "
                f"{s['mean_power_rms_error_W']:.0f} W")
    lines = [line("flying (R1-R7, H)", summary["flying"])]
    lines += [line(label, s) for label, s in summary["by_payload"].items()]
    why = {}
    for route, reason in summary["not_counted_why"].items():
        why.setdefault(reason, []).append(route)
    lines += [f"  not counted: route{'s' if len(routes) > 1 else ''} {', '.join(routes)} ({reason})"
              for reason, routes in why.items()]
    lines += [f"  not counted: log {left['flight']}: {left['why']}" for left in summary.get("left_out", [])]
    # what a reader chose for a log beyond its battery instance and airborne source (`flight-log` shows those)
    lines += [f"  note: log {flight}: {note}" for flight, notes in summary.get("notes", {}).items() for note in notes
              if not note.startswith(("battery: ", "airborne: "))]
    speed = summary.get("rotor_speed")
    if speed:
        lines.append(f"  rotor speed (ESC telemetry, mean over the airborne time) in {speed['recordings']} recordings: "
                     f"measured {speed['measured_rpm']:.0f} rpm, predicted {speed['predicted_rpm']:.0f} rpm; mean "
                     f"error {percent(speed['mean_error'])}, worst {percent(speed['worst_error'])}")
    base = summary.get("baseline")
    if base:
        model, naive = base["model"], base["baseline"]
        where = (f"on the {model['recordings']} flights it was not fitted to" if base["held_out"] else
                 f"on these {model['recordings']} flights, all of which it was fitted to (no held-out flight here)")
        lines.append(f"  naive baseline ({base['mean_power_W']:.1f} W, the fit's mean power with the motors on, times "
                     f"each flight's motors-on time) {where}: mean |energy error| "
                     f"{100 * naive['mean_abs_energy_error']:.1f} %, worst {percent(naive['worst_energy_error'])}; "
                     f"the calibrated vehicle {100 * model['mean_abs_energy_error']:.1f} %, worst "
                     f"{percent(model['worst_energy_error'])}: "
                     + ("it beats the baseline" if base["beats"] else
                        "it does NOT beat the baseline on the mean and the worst flight"))
    return "\n".join(lines)


def cross_validation_text(cv):
    """One line per split of ``logfit.cross_validation``, and whether the goal is met."""
    lines = []
    for split, c in cv.items():
        b = c["baseline"]
        lines += [f"  cross-validated {split} ({c['folds']} folds, each recording predicted by a fit without it): mean "
                  f"|energy error| {100 * c['mean_abs']:.1f} % (mean {percent(c['mean'])}), worst {percent(c['worst'])} "
                  f"(flight {c['worst_flight']})",
                  f"    naive baseline (each fold's mean power with the motors on times a flight's motors-on time): "
                  f"mean |energy error| {100 * b['mean_abs']:.1f} %, worst {percent(b['worst'])} (flight "
                  f"{b['worst_flight']}): the calibrated vehicle "
                  + ("beats it" if c["beats_baseline"] else "does NOT beat it on the mean and the worst flight")]
    lines.append(f"  goal (mean |energy error| <= {100 * logfit.GOAL_MEAN:g} %, none above "
                 f"{100 * logfit.GOAL_WORST:g} %, on recordings not fitted to): "
                 f"{'met' if logfit.goal_met(cv) else 'NOT met'}")
    return "\n".join(lines)


# ---- each command's text: (stdout lines, stderr lines) from what it returned (``commands``) -------------------------
def _written(answer):
    return [f"written: {path}" for path in answer["written"]]


def _json(value, **kwargs):
    return json.dumps(value, indent=2, **kwargs)


def validate(answer, args):
    from .paper import report

    rows = answer["rows"]
    out = [report.text_table(rows), "", report.summary(rows), report.PROPELLER_NOTE,
           "written: " + ", ".join(str(p) for p in answer["written"])]
    err = [f"OUT OF TOLERANCE: Table {r.table} {r.vehicle} {r.quantity}: published {r.published:g}, ours {r.ours:.4g}"
           for r in answer["failures"]]
    return out, err


def problems(answer, args):
    vehicle, result, margins, band = answer["vehicle"], answer["result"], answer["margins"], answer["band"]
    conditions = {"state_of_charge": args.state_of_charge, "head_wind": args.head_wind, "speed": args.speed}
    found = notes(vehicle, result, args.head_wind, args.speed)
    if args.json:
        quantities = {k: json_value(v) for k, v in {**result, **margins}.items()}
        return [_json({"vehicle": vehicle.name, "propeller_model": vehicle.propeller_model, **conditions,
                       "not_possible": answer["not_possible"], **quantities,
                       **({"uncertainty": band[0]} if band else {}),
                       "units": {**answer["units"], "head_wind": "m/s", "speed": "m/s", "state_of_charge": "1"},
                       "defaults": vehicle.defaults, "warnings": list(vehicle.warnings), "notes": found})], \
            _written(answer)
    shown_unit = {"state_of_charge": "", "head_wind": " m/s", "speed": " m/s"}
    out = [vehicle.name + "".join(f", {k.replace('_', ' ')} {v:g}{shown_unit[k]}" for k, v in conditions.items() if v),
           f"  propeller model: {vehicle.propeller_model}" + (", at each problem's own speed (in the FMU)"
                                                               if vehicle.propeller_source else "")]
    out += not_possible_lines(answer["not_possible"])
    out += [f"  {k:32s} {'n/a' if v != v else f'{v:.5g}':>12s}  {UNITS.get(k, '')}" for k, v in result.items()
            if not isinstance(v, bool) and v is not None]
    out.append("\n".join(rating_report(result)))
    out += [f"NOTE: {note}" for note in found]
    if band:
        summary, _, drawn, spread = band
        out += ["uncertainty band over the propeller constants (the FMU's answer is 'nominal'):",
                band_text(vehicle, summary, drawn, spread, args.uncertainty)]
    return out, _written(answer)


def mission(answer, args):
    from .planning.budget import budget_json, budget_table

    result, found = answer["result"], defaults_notes(answer["vehicle"])
    if args.json:
        out = [_json({**budget_json(result), "defaults": answer["vehicle"].defaults, "notes": found})]
    else:
        out = [budget_table(result)] + [f"NOTE: {note}" for note in found]
    return out, _written(answer)


def uncertainty(answer, args):
    vehicle, summary, drawn, spread = answer["vehicle"], answer["summary"], answer["drawn"], answer["spread"]
    if args.json:
        out = [_json({**summary, "vehicle": vehicle.name, "propeller_model": vehicle.propeller_model,
                      "samples": args.samples, "seed": args.seed, "state_of_charge": args.state_of_charge,
                      "head_wind": args.head_wind, "ranges": {k: list(v) for k, v in drawn.items()},
                      **({"log_sigma": {"propeller.thrust_coefficient": spread.thrust,
                                        "propeller.power_coefficient": spread.power},
                          "log_sigma_inside_data": dict(zip(("propeller.thrust_coefficient",
                                                             "propeller.power_coefficient"), spread.inside)),
                          "outside_data": spread.distance, "spread_basis": spread.basis,
                          "reach": spread.line() or None} if spread else {})})]
    else:
        out = [band_text(vehicle, summary, drawn, spread, args.samples)]
    return out, _written(answer)


def sweep(answer, args):
    from .design.sweep import summary_text

    out = [summary_text(answer["summary"])]
    v = answer["verified"]
    if v:
        out.append(f"verified {v['designs']} random designs through {Path(args.fmu).name} ({args.fmu}): largest "
                   f"relative deviation {v['worst']:.3g}" + (f" ({v['quantity']}, design {v['design']})"
                                                             if v["quantity"] else "")
                   + f"; flags that differ: {v['flags']}")
    return out, _written(answer)


def calibrate(answer, args):
    from .design import calibration, propellers

    out = [calibration.text(answer["reports"]), calibration.database_line(answer["database"]),
           reach_text(answer["reach"])]
    err = ["written: " + ", ".join(str(p) for p in answer["written"])]
    if answer["shipped"]:
        return out + [f"written: {answer['shipped']}"], err
    problems_found, prediction, constant = answer["check"]
    reach_problems, reach_worst = answer["reach_check"]
    out.append(f"the shipped calibration ({propellers.CALIBRATION.name}) is "
               f"{'NOT ' if problems_found or reach_problems else ''}reproduced: C_T, C_P at the data within "
               f"{prediction:.2g} of the refit tolerance (sqrt(ftol) |r|), every constant within {constant:.2g} of "
               f"its standard error, every reach slope within {reach_worst:.2g} of its (docs/validation.md)")
    out += [f"  {problem}" for problem in problems_found + reach_problems]
    return out, err


def reach_text(reach):
    """The database model's reach slopes, one line per axis."""
    lines = ["outside its data the database model's mean |error| grows, per e-fold beyond (the reach study: "
             "fitted up to a quantile of each axis, predicting beyond):"]
    for axis, slopes in reach.items():
        lines.append(f"  {axis.replace('_', ' '):12s} " + ", ".join(
            f"{'C_T' if name == 'thrust' else 'C_P'} {100 * v:+.1f} +- {100 * e:.1f} %" for name, (v, e) in
            slopes.items()))
    return "\n".join(lines)


def propeller(answer, args):
    rows, errors = answer["rows"], answer["errors"]
    if args.json:
        def band(ct, cp):
            if not errors:
                return {}
            return {"band": {"propeller.thrust_coefficient": [ct * (1 - errors[0]), ct * (1 + errors[0])],
                             "propeller.power_coefficient": [cp * (1 - errors[1]), cp * (1 + errors[1])]}}

        return [_json([{"rpm": n, "propeller.thrust_coefficient": ct, "propeller.power_coefficient": cp,
                        **band(ct, cp)} for n, ct, cp, _ in rows])], _written(answer)
    if args.data:
        label = f"measured {args.data}"
    else:
        model = "the database model" if answer["database"] else f"family {answer['model']}"
        label = (f"{model}, {args.diameter:g} x "
                 f"{args.pitch:g} in, {args.blades} blades; held out "
                 f"({'whole families' if answer['database'] else 'one propeller at a time'}), its mean |error| "
                 f"3000-6000 rpm: C_T {100 * errors[0]:.1f} %, C_P {100 * errors[1]:.1f} %")
    out = [label, f"  {'rpm':>8s} {'C_T':>10s} {'C_P':>10s}"]
    out += [f"  {n:8.0f} {ct:10.5f} {cp:10.5f}" + ("  (outside the data)" if outside else "")
            for n, ct, cp, outside in rows]
    return out, _written(answer)


def parameters(answer, args):
    vehicle, rotors = answer["vehicle"], answer["rotors"]
    found = parameter_notes(vehicle, rotors)
    if args.problem:
        found.append(f"Problem {args.problem}'s settings and inputs: " + ", ".join(
            f"{k} = {shown(v)}" for k, v in answer["flown"].items()))
    elif answer["own"]:
        found.append("the FMU's own settings (" + ", ".join(f"{k} = {shown(v)}" for k, v in answer["own"].items())
                     + "), which no problem flies as they are: --problem " + "|".join(answer["problems"])
                     + " gives the set each one flies")
    err = [f"note: {note}" for note in found] + _written(answer)
    return ([_json(answer["values"])] if args.json or not args.ssv else []), err


def system(answer, args):
    result, summary, messages = answer["result"], answer["summary"], answer["messages"]
    if answer["example"] == "quadrotor":
        return _quadrotor(answer, args)
    if args.json:
        return [_json({"summary": summary, "messages": messages})], _written(answer)
    out = [f"{args.package}: {len(result)} communication points, every {args.step:g} s, to {result['time'][-1]:g} s",
           f"target altitude {summary['target_altitude']:g} m held from {summary['hold_start']:g} s to "
           f"{summary['hold_end']:g} s: settled within 0.5 m after {summary['settling_time']:.2f} s, then within "
           f"{summary['hold_error']:.3f} m; highest {summary['max_altitude']:.2f} m",
           f"landed at {summary['landed_at']:.2f} s; energy {summary['energy'] / 3600:.3f} Wh, charge drawn "
           f"{summary['charge_drawn'] / 3.6:.1f} mAh, state of charge at the end {summary['final_state_of_charge']:.4f}"]
    return out + messages, _written(answer)


def _quadrotor(answer, args):
    """The 6-DOF package's answer: its flight, and the checks against Problem 1 and ``mission``."""
    from .closed_loop.quadrotor import HOVER_TOLERANCE

    result, summary, checks, messages = answer["result"], answer["summary"], answer["checks"], answer["messages"]
    if args.json:
        return [_json({"summary": summary, "checks": checks, "messages": messages}, default=float)], _written(answer)
    hover, energy = checks["hover"], checks["energy"]
    out = [f"{args.package}: {len(result)} communication points, every {args.step:g} s, to {result['time'][-1]:g} s",
           f"took off at {summary['took_off_at']:.2f} s, highest {summary['max_altitude']:.2f} m, turned to "
           f"{math.degrees(summary['max_yaw']):.1f} deg; tracking error (flown against planned position, airborne) at "
           f"most {summary['max_tracking_error']:.3f} m, mean {summary['mean_tracking_error']:.3f} m",
           f"landed at {summary['landed_at']:.2f} s, {summary['landed_from_start']:.3f} m from the start; energy "
           f"{summary['energy'] / 3600:.3f} Wh, charge drawn {summary['charge_drawn'] / 3.6:.1f} mAh, state of charge "
           f"at the end {summary['final_state_of_charge']:.4f}",
           f"settled hover against Problem 1 (MulticopterPropulsion, the same vehicle): rotor speed "
           f"{hover['loop_speed']:.2f} rpm against {hover['problem1_speed']:.2f} rpm ({hover['speed_difference']:+.2e}), "
           f"battery current {hover['loop_current']:.4f} A against {hover['problem1_current']:.4f} A "
           f"({hover['current_difference']:+.2e}); allowed {HOVER_TOLERANCE['speed']:g} and "
           f"{HOVER_TOLERANCE['current']:g} -> {'match' if hover['within'] else 'MISMATCH'}",
           f"energy over the plan's {energy['mission_duration']:.1f} s: {energy['loop'] / 3600:.3f} Wh in the loop, "
           f"{energy['mission'] / 3600:.3f} Wh flown quasi-steadily by `mission` ({energy['difference']:+.1%}); by "
           "segment: " + ", ".join(f"{action} {d['loop'] / 3600:.3f} against {d['mission'] / 3600:.3f} Wh "
                                   f"({d['difference']:+.1%})" for action, d in energy["by_action"].items()),
           "  (the loop flies what the quasi-steady plan does not: the accelerations at each leg's ends, which "
           "`mission` flies as hovers, the control effort, the body's drag in the climb, and on the legs the rotors' "
           "axial inflow V sin(theta) of the tilted discs, which momentum theory charges as a climb)"]
    return out + messages, _written(answer)


def propulsion_test(answer, args):
    test, vehicle = answer["test"], answer["vehicle"]
    fit = test["fit"]
    if args.json:
        return [_json({"vehicle": vehicle.key, "table": test["path"], "form": test["form"], "points": fit["points"],
                       "density_kg_m3": test["density"], "density_from": test["density_from"],
                       "speeds_rpm": list(fit["speeds"]), "power_from": fit["power_from"],
                       "constants": {n: {"value": v, "standard_error": e, "unit": u, "how": h}
                                     for n, (v, e, u, h) in fit["constants"].items()},
                       "left": fit["left"], "residuals": fit["residuals"], "notes": fit["notes"],
                       "datasheet": test["datasheet"]})], _written(answer)
    out = [f"{test['path']}: {test['form']}, {fit['points']} points with the motor running, "
           f"{fit['speeds'][0]:.0f} to {fit['speeds'][1]:.0f} rpm; air {test['density']:.4g} kg/m3 from "
           f"{test['density_from']}"]
    for name, (value, error, unit, how) in fit["constants"].items():
        sheet = test["datasheet"].get(name)
        against = f"; datasheet {sheet:g}" if sheet is not None else ""
        out.append(f"  {name:40s} {value:10.6g} +- {error:<8.2g} {unit if unit != '1' else '':5s} ({how}{against})")
    out += [f"  {name:40s} left at the datasheet's: {why}" for name, why in fit["left"].items()]
    out.append("  residuals (RMS): " + ", ".join(f"{k} {v:.3g}" for k, v in fit["residuals"].items()))
    out += [f"  note: {note}" for note in fit["notes"]]
    out.append(f"  the FMU flies C_T and C_P linear between {fit['speeds'][0]:.0f} and {fit['speeds'][1]:.0f} rpm, "
               f"held beyond (and propeller_extrapolated there)")
    return out, _written(answer)


def fit_area(answer, args):
    area, speed, relative = answer["area"], answer["speed"], answer["relative"]
    # S ~ V_max^-2 ([1] eq. (37)): one figure fits S exactly, to twice the figure's relative rounding error
    return [f"vehicle.frontal_area = {area:.6g} +- {2 * relative * area:.2g}  # m2, fitted to V_max = {speed:g} m/s "
            f"(the error: V_max's rounding to its last digit, S ~ V_max^-2)"], []


def flight_log(answer, args):
    vehicle, log, report = answer["vehicle"], answer["log"], answer["report"]
    if args.json:
        return [_json({"log": str(args.log), "vehicle": vehicle.key, "payload_kg": args.payload, **report,
                       "mismatch": answer["mismatch"], "notes": list(log.notes)})], _written(answer)
    out = [f"{args.log}: {len(log.time)} rows over {report['duration_s']:.1f} s, motors on for "
           f"{report['motors_on_s']:.1f} s; {vehicle.name} with {args.payload:g} kg, through {Path(args.fmu).name}",
           f"  {'':32s}{'measured':>12s}{'predicted':>12s}{'error':>10s}"]
    for label, key, unit in (("mean current over the log", "mean_current_A", "A"),
                             ("mean power, motors on", "mean_power_motors_on_W", "W"),
                             ("charge", "charge_mAh", "mAh"), ("energy", "energy_Wh", "Wh")):
        m, p = report[f"measured_{key}"], report[f"predicted_{key}"]
        out.append(f"  {label + ' [' + unit + ']':32s}{m:12.4g}{p:12.4g}{percent((p - m) / m if m else None):>10s}")
    m, p = report["measured_rotor_speed_rpm"], report["predicted_rotor_speed_rpm"]
    if m == m:
        out.append(f"  {'rotor speed, airborne [rpm]':32s}{m:12.4g}{p:12.4g}{percent((p - m) / m if m else None):>10s}")
    out.append(f"  power RMS error {report['power_rms_error_W']:.1f} W")
    out += [f"  WARNING: {answer['mismatch']}"] if answer["mismatch"] else []
    out += [f"  note: {note}" for note in log.notes]
    return out, _written(answer)


def flights(answer, args):
    from .readers.campaign import CRUISE_ROUTES
    from .replay import error_table

    if "error" in answer:
        return [], _no_recordings(answer)
    vehicle, rows, summary = answer["vehicle"], answer["rows"], answer["summary"]
    if args.json:
        return [_json({"vehicle": vehicle.key, "fmu": str(args.fmu), "flights": rows, "summary": summary})], \
            _written(answer)
    head = [f"{args.directory}: {len(rows)} recordings replayed through {Path(args.fmu).name} with {vehicle.name}",
            energy_summary_text(summary)]
    if not any(r["route"] in CRUISE_ROUTES + ("H",) for r in rows):  # a user's logs: no routes, no speeds
        return head, _written(answer)
    return head + ["", "mean energy error (predicted - measured) / measured, by payload and commanded speed "
                       "(recordings):", error_table(rows)], _written(answer)


def _no_recordings(answer):
    """The error lines of a campaign with no log to work on: what is wrong, and each log's reason."""
    return [f"error: {answer['error']}"] + [f"  {flight}: {why}" for flight, why in answer["left_out"]]


def fit_vehicle(answer, args):
    if "error" in answer:
        return [], _no_recordings(answer)
    vehicle, fitted, fit = answer["vehicle"], answer["fitted"], answer["fit"]
    out = [f"{vehicle.name} fitted to {fit['rows']} rows of {args.logs} ({fit['motors_on_rows']} with the motors on, "
           f"{fit['cruise_rows']} cruise rows); power RMS error {fit['power_rms_W']:.1f} W"]
    for name in fitted.fitted:
        var = interface.BY_NAME[name]
        before = vehicle.all_parameters()[name]
        was = f"the {vehicle.propeller_model_name} model's" if name.startswith("propeller.") and before == 0 else \
            (f"{before:g}" if name in vehicle.parameters else f"{before:g}, the FMU's default")
        error = fit["standard_errors"][name]
        known = f"+- {error:<8.2g}" if np.isfinite(error) else ("at a bound " if name in fit["at_bound"] else
                                                                "not pinned ")
        out.append(f"  {name:32s} {fitted.parameters[name]:10.6g} {known}"
                   f"{var.unit_suffix:4s}  (specifications: {was}; {fitted.fitted[name]})")
    out += [f"  {name:32s} left at the specifications: {why}" for name, why in fit["left"].items()]
    out += [f"  not fitted to log {flight}: {why}" for flight, why in answer["left_out"]]
    for label, errors in answer["energy_errors"].items():
        out.append(f"  energy error of the {label:14s} vehicle on the {len(errors)} recordings it is fitted to: mean "
                   f"|error| {100 * sum(map(abs, errors)) / len(errors):.1f} %, worst {percent(max(errors, key=abs))}")
    cv = answer["cross_validation"]
    if cv is not None:
        out.append(cross_validation_text(cv))
        if not logfit.goal_met(cv):
            out.append(f"the cross-validated error misses the goal (mean |energy error| <= {100 * logfit.GOAL_MEAN:g} "
                       f"%, none above {100 * logfit.GOAL_WORST:g} %)")
    if answer["check"] is not None:
        problems_found, energy, constant = answer["check"]
        out.append(f"the shipped calibrated vehicle ({Path(args.check).name}) is {'NOT ' if problems_found else ''}"
                   f"reproduced: each flight's predicted energy within {energy:.2g} of the fit's tolerance (sqrt(T "
                   f"ftol) |r|), every parameter within {constant:.2g} of its standard error (docs/validation.md)")
        out += [f"  {problem}" for problem in problems_found]
    return out, _written(answer)
