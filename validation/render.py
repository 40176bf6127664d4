"""The command line's text: what each command prints, rendered from the results it computed (``commands``)."""
from multicopter import interface
from multicopter import problems as problems_layer

from . import logfit
from .design.uncertainty import held_out_spread, nominal_position
from .tables import fixed_width

UNITS = problems_layer.UNITS


PART_NAMES = {"motor": "motor", "esc": "ESC", "battery": "battery"}


def rating_report(result):
    """The ratings block of the problems table: current, rating and margin per case and part, and a
    warning line for every rating exceeded."""
    lines = ["ratings (Problem 2 is there to check them):",
             f"  {'case':14s}{'part':9s}{'current [A]':>12s}{'rating [A]':>12s}{'margin [A]':>12s}"]
    warnings = []
    for case, part, current, rating, margin, exceeded in problems_layer.rating_rows(result):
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
    notes += problems_layer.contradictions(result)
    for key, outside in result.items():
        if key.endswith("_propeller_extrapolated") and outside:
            case = key.removesuffix("_propeller_extrapolated").replace("_", " ")
            notes.append(f"for {case} the propeller turns outside the speeds its coefficients come from: "
                         + (f"{vehicle.propeller_source}: its nearest end is held there" if
                            vehicle.propeller_source.startswith("measured") else
                            f"{vehicle.propeller_source or 'the propeller model'} is extrapolated there"))
    return notes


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


def band_text(vehicle, summary, drawn, samples):
    """The band's table, each quantity's nominal with the percentile it sits at, and why it sits there: where the
    vehicle's own constants lie in the ranges drawn."""
    rows = [(k, UNITS.get(k, ""), f"{s['nominal']:.5g}", f"p{s['nominal_percentile']:.0f}", f"{s['p5']:.5g}",
             f"{s['p50']:.5g}", f"{s['p95']:.5g}", f"{s['mean']:.5g}") for k, s in summary.items()]
    table = fixed_width(("quantity", "unit", "nominal", "nominal at", "p5", "p50", "p95", "mean"), rows)
    if not drawn:
        spread = held_out_spread(vehicle)
        return (f"{vehicle.name}: {samples} draws of C_T and C_P around its propeller model's ({vehicle.propeller_model}), "
                f"log-normal with sigma {spread[0]:.3g} and {spread[1]:.3g}: the spread of the model's held-out "
                "errors\n" + table + "\nwhy the nominal sits there: the draws are centred on the model, so it sits "
                "near the middle of each band")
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


def summary_text(summary):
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
    return "\n".join(lines)


def cross_validation_text(cv):
    """One line per split of ``logfit.cross_validation``, and whether the goal is met."""
    lines = [f"  cross-validated {split} ({c['folds']} folds, each recording predicted by a fit without it): mean "
             f"|energy error| {100 * c['mean_abs']:.1f} % (mean {percent(c['mean'])}), worst {percent(c['worst'])} "
             f"(flight {c['worst_flight']})" for split, c in cv.items()]
    lines.append(f"  goal (mean |energy error| <= {100 * logfit.GOAL_MEAN:g} %, none above "
                 f"{100 * logfit.GOAL_WORST:g} %, on recordings not fitted to): "
                 f"{'met' if logfit.goal_met(cv) else 'NOT met'}")
    return "\n".join(lines)
