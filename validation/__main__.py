"""Command line: ``python -m validation {validate,problems,fit-area} ...``; --help on each."""
import argparse
import json
import sys
from pathlib import Path

from .fmu import DEFAULT_FMU, FmuError
from .mission_file import MissionFileError, load_mission
from .report import load_published
from .vehicles import VehicleFileError, load_vehicle

# The unit of every quantity the problems return: the published data file's, and the others'.
UNITS = {**load_published()["units"], "max_pitch_rad": "rad", "max_speed_pitch": "deg", "max_distance_pitch": "deg",
         "hover_battery_voltage": "V", "hover_motor_current": "A", "full_throttle_motor_current": "A",
         "motor_max_current": "A", "esc_max_current": "A", "battery_max_current": "A"}
PART_NAMES = {"motor": "motor", "esc": "ESC", "battery": "battery"}


def _rating_report(result):
    """The ratings block of the problems table: current, rating and margin per case and part, and a
    warning line for every rating exceeded."""
    from .problems import rating_rows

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


def _with_state_of_charge(vehicle, state_of_charge):
    """The vehicle with the discharge curve on from ``state_of_charge``; ValueError when it is not in (0, 1]."""
    if not 0 < state_of_charge <= 1:
        raise ValueError(f"--state-of-charge = {state_of_charge!r}: allowed (0, 1]")
    return vehicle.with_parameters(**{"battery.discharge_curve": True,
                                      "battery.initial_state_of_charge": state_of_charge})


def _validate(args, _):
    from . import report
    from .plots import validation_plots
    from .vehicles import shipped_vehicles

    rows, results = report.compare(args.fmu, with_results=True)
    print(report.text_table(rows))
    print()
    print(report.summary(rows))
    vehicles = shipped_vehicles()
    plots = validation_plots(vehicles, {k: results[(k, ())] for k in vehicles if (k, ()) in results},
                             Path(args.out) / "plots", args.fmu)
    md, csv_path = report.write_report(rows, args.out, plots, args.fmu)
    print(f"written: {md}, {csv_path}")
    bad = report.failures(rows)
    for r in bad:
        print(f"OUT OF TOLERANCE: Table {r.table} {r.vehicle} {r.quantity}: published {r.published:g}, "
              f"ours {r.ours:.4g}", file=sys.stderr)
    return 1 if bad else 0


def _problems(args, vehicle):
    from .problems import all_problems, rating_rows

    if args.state_of_charge is not None:
        vehicle = _with_state_of_charge(vehicle, args.state_of_charge)
    result = all_problems(vehicle, args.fmu, args.head_wind)
    margins = {f"{case}_{part}_margin": margin for case, part, _, _, margin, _ in rating_rows(result)}
    conditions = {"state_of_charge": args.state_of_charge, "head_wind": args.head_wind}
    if args.json:
        print(json.dumps({"vehicle": vehicle.name, **conditions, **result, **margins}, indent=2))
    else:
        print(vehicle.name + "".join(f", {k.replace('_', ' ')} {v:g}" for k, v in conditions.items() if v))
        for k, v in result.items():
            if not isinstance(v, bool) and v is not None:
                print(f"  {k:32s} {v:12.5g}  {UNITS.get(k, '')}")
        print("\n".join(_rating_report(result)))
    if args.csv:
        with open(args.csv, "w") as f:
            f.write("quantity,value,unit\n")
            f.writelines(f"{k},{'' if v is None else str(v).lower() if isinstance(v, bool) else repr(v)},"
                         f"{UNITS.get(k, 'A' if k.endswith('_margin') else '')}\n"
                         for k, v in {**result, **margins}.items())
        print(f"written: {args.csv}", file=sys.stderr)
    if args.plot:
        from .plots import vehicle_curves

        p4 = result if "max_distance" in result else None
        path = vehicle_curves(vehicle, Path(args.out) / "plots" / f"{vehicle.key}_curves.png", args.fmu, p4,
                              result["max_pitch_rad"] if p4 else None)
        print(f"written: {path}", file=sys.stderr)
    return 0


def _mission(args, mission):
    from .budget import budget_json, budget_table, write_csv
    from .mission import run_mission

    result = run_mission(mission, args.fmu, args.step)
    if args.json:
        print(json.dumps(budget_json(result), indent=2))
    else:
        print(budget_table(result))
    stem = Path(args.file).stem
    if args.csv:
        print(f"written: {write_csv(result, args.csv)}", file=sys.stderr)
    if args.plot:
        from .plots import mission_plot

        print(f"written: {mission_plot(result, Path(args.out) / 'plots' / f'mission_{stem}.png')}",
              file=sys.stderr)
    return 1 if (args.check and not result.feasible) else 0


def _fit_area(args, vehicle):
    from .problems import fit_frontal_area

    area = fit_frontal_area(vehicle, args.max_speed, args.fmu)
    print(f"vehicle.frontal_area = {area:.6g}  # m2, fitted to V_max = {args.max_speed:g} m/s")
    return 0


def parser():
    p = argparse.ArgumentParser(prog="python -m validation",
                                description="Drive the multicopter propulsion FMU through the problems of "
                                            "Shi et al. (2017) and compare with the published tables.")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--fmu", default=str(DEFAULT_FMU), help="the FMU to drive (default: %(default)s)")
    sub = p.add_subparsers(dest="command", required=True)

    v = sub.add_parser("validate", parents=[common],
                       help="run every published configuration and compare with the tables")
    v.add_argument("--out", default="build", help="folder for validation.md and validation.csv "
                                                   "(default: %(default)s)")
    v.set_defaults(run=_validate, read=lambda a: None)

    pr = sub.add_parser("problems", parents=[common],
                        help="answer the four problems for one vehicle file")
    pr.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one (e.g. table2)")
    pr.add_argument("--json", action="store_true", help="print JSON instead of a table")
    pr.add_argument("--csv", metavar="OUT", help="also write quantity,value,unit rows to OUT")
    pr.add_argument("--plot", action="store_true",
                    help="write the thrust-speed, current-speed, V(theta) and Z(theta) curves as PNG under OUTDIR/plots")
    pr.add_argument("--out", metavar="OUTDIR", default="build", help="folder for plots (default: %(default)s)")
    pr.add_argument("--state-of-charge", type=float, metavar="S",
                    help="answer with the battery's discharge curve from state of charge S in (0, 1]: Problem 1 "
                         "flown to the reserve, Problems 2-4 at U_b(S)")
    pr.add_argument("--head-wind", type=float, default=0.0, metavar="W",
                    help="head wind [m/s] for Problem 4: the maximum distance over the ground, and its pitch")
    pr.set_defaults(run=_problems, read=lambda a: load_vehicle(a.vehicle))

    mi = sub.add_parser("mission", parents=[common], help="fly a mission file through the FMU: energy budget")
    mi.add_argument("file", help="a mission TOML file (see validation/missions/)")
    mi.add_argument("--step", type=float, default=None,
                    help="communication step size [s] (default: the file's step, else 1)")
    mi.add_argument("--json", action="store_true", help="print the budget as JSON instead of a table")
    mi.add_argument("--csv", metavar="OUT", help="write every recorded FMU output, one row per step, to OUT")
    mi.add_argument("--plot", action="store_true", help="write the mission's time series as PNG under OUTDIR/plots")
    mi.add_argument("--out", metavar="OUTDIR", default="build", help="folder for plots (default: %(default)s)")
    mi.add_argument("--check", action="store_true", help="exit with status 1 when the mission is infeasible")
    mi.set_defaults(run=_mission, read=lambda a: load_mission(a.file))

    fa = sub.add_parser("fit-area", parents=[common],
                        help="fit vehicle.frontal_area S to a published maximum speed")
    fa.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one")
    fa.add_argument("max_speed", type=float, help="the published V_max [m/s]")
    fa.set_defaults(run=_fit_area, read=lambda a: load_vehicle(a.vehicle))
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        subject = args.read(args)  # a bad vehicle or mission file is refused before any FMU is looked at
        if not Path(args.fmu).is_file():
            print(f"error: no FMU at {args.fmu}: build it with `make fmu` (or give --fmu)", file=sys.stderr)
            return 2
        return args.run(args, subject)
    except (VehicleFileError, MissionFileError, FmuError, KeyError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
