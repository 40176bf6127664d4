"""``make docs``: every generated block of README.md and docs/*.md, rendered from the code.

Where each block stands, and the check that the README shows it as rendered,
are ``readme.py``'s.

Usage: python -m validation.dev.docs [--fmu FMU] [--fmi-sim FMI_SIM]
"""
import argparse
import sys

from ..fmu import DEFAULT_FMU, DEFAULT_NATIVE
from .readme import DOCUMENTS, blocks, fenced, replaced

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
    from ..design import calibration as C, propellers as P
    from ..tables import fixed_width

    return (fenced(fixed_width(C.REPORT_COLUMNS, C.report_rows(reports, P.BAND))) + "\n"
            + "".join(f"- {line}\n" for line in C.summary_lines(reports)))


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
    from ..vehicles import VEHICLES

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        main(["problems", str((VEHICLES / "datasheet" / "hexacopter_6s.toml").relative_to(VEHICLES.parent.parent)),
              "--speed", "8", "--head-wind", "18 km/h", "--fmu", str(fmu)])
    return fenced(out.getvalue().rstrip())


def render(fmu=DEFAULT_FMU, native=DEFAULT_NATIVE):
    """Every block that the FMUs and the code give (the interop block comes from ``validation.interop``)."""
    from multicopter import interface
    from fmpy import extract

    from . import bad_inputs

    from ..paper import examples

    from ..design import propellers

    from ..paper import report
    from ..planning.mission import run_mission
    from ..planning.mission_file import MISSIONS, load_mission

    answers = {}
    for kind, path in (("pythonfmu", fmu), ("native", native)):
        unzipped = extract(str(path))
        answers[kind] = [bad_inputs.run_case(path, unzipped, *c) for c in bad_inputs.CASES]
    return {
        "variables": interface.markdown_table(),
        "hexacopter": hexacopter_block(native),
        "bad-inputs": bad_inputs.render_table(answers),
        "validation": validation_block(report.compare(fmu)),
        "survey-budget": budget_block(run_mission(load_mission(MISSIONS / "survey.toml"), fmu)),
        "inspection-budget": budget_block(run_mission(load_mission(MISSIONS / "inspection.toml"), fmu)),
        "calibration": calibration_block(propellers.calibrate()),
        "hover-until-reserve": hover_block(examples.hover_until_reserve(fmu)),
    }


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
    changed, shown = [], set()
    for path in DOCUMENTS:
        before = path.read_text()
        mine = {n: body for n, body in rendered.items() if n in blocks(before)}
        path.write_text(replaced(before, mine))
        changed += [n for n in mine if blocks(before)[n] != mine[n]]
        shown |= set(mine)
    missing = [n for n in rendered if n not in shown]
    if missing:
        print(f"no document has the block(s) {', '.join(missing)}", file=sys.stderr)
        return 1
    print(f"{len(DOCUMENTS)} documents: {len(rendered)} blocks rendered, {', '.join(changed) or 'none'} changed")
    return 0


if __name__ == "__main__":
    from ..fmu import leave

    leave(main())
