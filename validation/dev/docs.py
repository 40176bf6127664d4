"""``make docs``: every generated block of README.md and docs/*.md, rendered from the code.

Where each block stands, and the check that the README shows it as rendered,
are ``readme.py``'s.

Usage: python -m validation.dev.docs [--fmu FMU] [--fmi-sim FMI_SIM]
"""
import argparse
import sys

from ..fmu import DEFAULT_FMU, DEFAULT_NATIVE
from .readme import DOCUMENTS, blocks, fenced, replaced, same_block


def validation_block(rows):
    """The validation block: report rows as Markdown, and the summary line."""
    from ..paper import report

    return report.markdown_table(rows) + "\n\n" + report.summary(rows) + "\n"


def budget_block(result):
    """The survey-budget block: a flown mission's budget table."""
    from ..planning.budget import budget_table

    return fenced(budget_table(result))


def calibration_block(reports):
    """The calibration block: the leave-one-out table in the speed band, and the pooled figures."""
    from ..design import calibration, propellers
    from ..tables import fixed_width

    return (fenced(fixed_width(calibration.REPORT_COLUMNS, calibration.report_rows(reports, propellers.BAND))) + "\n"
            + "".join(f"- {line}\n" for line in calibration.summary_lines(reports)))


def hover_block(flown):
    """The hover-until-reserve block: examples.hover_until_reserve's two cases."""
    return "".join(f"- {case}: {minutes:.2f} min, {volts:.2f} V at the reserve\n"
                   for case, (minutes, volts) in (("the paper's constant battery voltage", flown["constant"]),
                                                   ("the 3S LiPo discharge curve", flown["curve"])))


def hexacopter_block(fmu):
    """The tour's block: `problems` on the datasheet-unit hexacopter, as the README's command runs it."""
    import contextlib
    import io

    from ..__main__ import main
    from ..readers.vehicles import VEHICLES

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        main(["problems", str((VEHICLES / "datasheet" / "hexacopter_6s.toml").relative_to(VEHICLES.parent.parent)),
              "--speed", "8", "--head-wind", "18 km/h", "--fmu", str(fmu)])
    return fenced(out.getvalue().rstrip())


def m100_flights_block(results):
    """The campaign's energy errors: {vehicle key: (recording, Replay) pairs} of replay.fly_campaign."""
    from .. import replay
    from ..render import energy_summary_text

    text = []
    for key, pairs in results.items():
        rows = replay.flight_rows(pairs)
        text += [f"**{key}**", "", fenced(energy_summary_text(replay.error_summary(rows))),
                 "Mean energy error (predicted - measured) / measured by payload and commanded speed (recordings):", "",
                 replay.error_table(rows)]
    return "\n".join(text)


def m100_fit_block(specs, fitted, fit):
    """The calibrated vehicle's fitted parameters against the specifications, and the fit's own errors."""
    from multicopter import interface

    lines = ["| parameter | specifications | calibrated (+- standard error) | fitted to |", "|---|---|---|---|"]
    for name in fitted.fitted:
        var = interface.BY_NAME[name]
        before = specs.all_parameters()[name]
        shown = f"the {specs.propeller_model_name} model's" if name.startswith("propeller.") and before == 0 else \
            f"{before:g}" + ("" if name in specs.parameters else " (the FMU's default)")
        lines.append(f"| `{name}` [{var.unit or '1'}] | {shown} | {fitted.parameters[name]:.6g} +- "
                     f"{fit['standard_errors'][name]:.2g} | {fitted.fitted[name]} |")
    lines.append(f"| `vehicle.forward_inflow` | false | {str(fitted.parameters['vehicle.forward_inflow']).lower()} | "
                 f"the extension "
                 f"{'on' if fitted.parameters['vehicle.forward_inflow'] else 'off: it removes no error here'} |")
    lines.append(f"| `battery.discharge_curve` | false | {str(fitted.parameters['battery.discharge_curve']).lower()} "
                 f"| the extension on |")
    return "\n".join(lines) + f"\n\nPower RMS error of the fit: {fit['power_rms_W']:.1f} W over " \
        f"{fit['motors_on_rows']} " \
        f"rows with the motors on; voltage RMS error {fit['voltage_rms_V']:.3f} V.\n"


def m100_extensions_block(refits):
    """What the extensions remove: the energy error by commanded speed, and the charge error, of the paper's model
    refitted alone (no forward inflow, constant voltage), with the pack's curve, and with both (the calibrated
    vehicle): {label: (recording, Replay) pairs}."""
    from .. import replay

    lines = ["| model, refitted to the recordings | " + " | ".join(f"{s:g} m/s" for s in replay.SPEEDS) +
             " | hover (H) | mean abs. energy error | mean abs. charge error |",
             "|---|" + "---|" * (len(replay.SPEEDS) + 3)]
    for label, pairs in refits.items():
        rows = replay.flight_rows(pairs)
        by = replay.mean_error_by_speed(rows)
        summary = replay.error_summary(rows)["flying"]
        lines.append(f"| {label} | " + " | ".join(f"{100 * by[s]:+.1f} %" for s in replay.SPEEDS) +
                     f" | {100 * by['H']:+.1f} % | {100 * summary['mean_abs_energy_error']:.1f} % | "
                     f"{100 * summary['mean_abs_charge_error']:.1f} % |")
    return "\n".join(lines) + "\n"


def m100_mission_block(native):
    """The Matrice 100 delivery on the calibrated vehicle and on the specs-only one, as the commands print them."""
    import contextlib
    import io

    from ..__main__ import main
    from ..readers.mission_file import MISSIONS

    mission = str((MISSIONS / "m100_delivery.toml").relative_to(MISSIONS.parent.parent))
    text = []
    for vehicle in ("matrice100_calibrated", "matrice100"):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            main(["mission", mission, "--vehicle", vehicle, "--fmu", str(native)])
        text.append(f"$ multicopter mission {mission} --vehicle {vehicle}\n"
                    + (out.getvalue() + err.getvalue()).rstrip())
    return fenced("\n\n".join(text))


def m100_results(native, recordings=None, fitted=None):
    """What the Matrice 100 blocks need: the campaign, the fits, the replays; ``recordings`` (the shipped campaign)
    and ``fitted`` (``logfit.fit_vehicle``'s answer on them) where already at hand."""
    from .. import logfit, replay
    from ..readers.campaign import SHIPPED, read_campaign
    from ..readers.vehicles import load_vehicle

    recordings = recordings or read_campaign(SHIPPED)
    specs = load_vehicle("matrice100")
    fitted, fit = fitted or logfit.fit_vehicle(specs, recordings)
    replays = {key: replay.fly_campaign(recordings, v, native) for key, v in (
        ("matrice100", specs), ("matrice100_calibrated", load_vehicle("matrice100_calibrated")))}
    refits = {label: replays["matrice100_calibrated"] if extensions == logfit.EXTENSIONS else replay.fly_campaign(
        recordings, logfit.fit_vehicle(specs, recordings, extensions=extensions)[0], native)
        for label, extensions in REFITS.items()}
    return recordings, specs, fitted, fit, replays, refits


# The rows of the extensions' table: the model refitted with these extensions.
REFITS = {"[1] alone (C_P, I_control, S fitted)": (),
          "with the pack's discharge curve and resistance: the calibrated vehicle": ("discharge_curve",),
          "and the forward inflow (k_f fitted too)": ("discharge_curve", "forward_inflow")}


def variables_table(variables):
    """FMU variables as docs/variables.md's table: name, causality, type, unit, default, allowed range, description;
    an indexed variable in one row for every k."""
    from multicopter.interface import TABLE_POINTS, Variable

    rows = ["| name | causality | type | unit | default | allowed | description |",
            "|---|---|---|---|---|---|---|"]
    for v in variables:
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


def rotor_variables_table():
    """docs/variables.md's table of the rotor-level FMU's own variables (its vehicle parameters are the propulsion's)."""
    import MulticopterRotors

    return variables_table(MulticopterRotors.OWN_PARAMETERS + MulticopterRotors.INPUTS + MulticopterRotors.OUTPUTS)


def render(fmu=DEFAULT_FMU, native=DEFAULT_NATIVE):
    """Every block that the FMUs and the code give (the interop block comes from ``validation.interop``)."""
    from multicopter import interface
    from fmpy import extract

    from . import bad_inputs

    from . import examples

    from ..design import propellers

    from ..paper import report
    from ..planning.mission import run_mission
    from ..readers.mission_file import MISSIONS, load_mission

    answers = {}
    for kind, path in (("pythonfmu", fmu), ("native", native)):
        unzipped = extract(str(path))
        answers[kind] = [bad_inputs.run_case(path, unzipped, *c) for c in bad_inputs.CASES]
    return {
        "variables": variables_table(interface.VARIABLES),
        "rotor-variables": rotor_variables_table(),
        "hexacopter": hexacopter_block(native),
        "bad-inputs": bad_inputs.render_table(answers),
        "validation": validation_block(report.compare(fmu)),
        "survey-budget": budget_block(run_mission(load_mission(MISSIONS / "survey.toml"), fmu)),
        "inspection-budget": budget_block(run_mission(load_mission(MISSIONS / "inspection.toml"), fmu)),
        "calibration": calibration_block(propellers.calibrate()),
        "hover-until-reserve": hover_block(examples.hover_until_reserve(fmu)),
        **m100_blocks(native),
    }


def m100_blocks(native, cross_validate=True, recordings=None, fitted=None):
    """The Matrice 100 blocks; the cross-validation (18 fits, minutes) where asked; ``recordings`` and ``fitted`` as
    ``m100_results`` takes them."""
    from .. import logfit
    from ..render import cross_validation_text

    recordings, specs, fitted, fit, replays, refits = m100_results(native, recordings, fitted)
    blocks = {"m100-flights": m100_flights_block({k: replays[k] for k in ("matrice100", "matrice100_calibrated")}),
              "m100-fit": m100_fit_block(specs, fitted, fit),
              "m100-extensions": m100_extensions_block(refits),
              "m100-mission": m100_mission_block(native)}
    if cross_validate:
        blocks["m100-cross-validation"] = fenced(cross_validation_text(logfit.cross_validation(
            specs, recordings, start=fit["values"])))
    return blocks


def write_blocks(rendered, documents=DOCUMENTS):
    """Write the rendered blocks into the documents that hold them: (the blocks changed, the blocks found). A block
    the tests hold as shown (``same_block``: each number to its last printed digit) is left as it is, so that a
    checkout stays clean on a machine whose last bits differ."""
    changed, shown = [], set()
    for path in documents:
        text = path.read_text()
        before = blocks(text)
        mine = {n: body for n, body in rendered.items() if n in before and not same_block(before[n], body)}
        if mine:
            path.write_text(replaced(text, mine))
        changed += list(mine)
        shown |= set(rendered) & set(before)
    return changed, shown


def main(argv=None):
    from . import interop

    parser = argparse.ArgumentParser(prog="python -m validation.dev.docs", description=__doc__.split("\n")[0])
    parser.add_argument("--fmu", default=str(DEFAULT_FMU), help="the pythonfmu FMU (default: %(default)s)")
    parser.add_argument("--native", default=str(DEFAULT_NATIVE), help="the native FMU (default: %(default)s)")
    parser.add_argument("--fmi3", default=str(interop.DEFAULT_FMI3), help="the FMI 3 FMU (default: %(default)s)")
    parser.add_argument("--fmi-sim", help="fmi-sim, to render the interop block too")
    args = parser.parse_args(argv)
    rendered = render(args.fmu, args.native)
    if args.fmi_sim:
        text, ok = interop.every(args.fmu, args.native, args.fmi3, args.fmi_sim)
        if not ok:
            print(text, file=sys.stderr)
            return 1
        rendered["interop"] = fenced(text)
    changed, shown = write_blocks(rendered)
    missing = [n for n in rendered if n not in shown]
    if missing:
        print(f"no document has the block(s) {', '.join(missing)}", file=sys.stderr)
        return 1
    print(f"{len(DOCUMENTS)} documents: {len(rendered)} blocks rendered, {', '.join(changed) or 'none'} changed")
    return 0


if __name__ == "__main__":
    from ..fmu import leave

    leave(main())
