"""Command line: ``python -m validation {validate,problems,fit-area} ...``; --help on each."""
import argparse
import json
import sys

from .fmu import DEFAULT_FMU, FmuError
from .vehicles import VehicleFileError, load_vehicle


def _validate(args):
    from . import report

    rows = report.compare(args.fmu)
    print(report.text_table(rows))
    print()
    print(report.summary(rows))
    md, csv_path = report.write_report(rows, args.out)
    print(f"written: {md}, {csv_path}")
    bad = report.failures(rows)
    for r in bad:
        print(f"OUT OF TOLERANCE: Table {r.table} {r.vehicle} {r.quantity}: published {r.published:g}, "
              f"ours {r.ours:.4g}", file=sys.stderr)
    return 1 if bad else 0


def _problems(args):
    from .problems import all_problems

    vehicle = load_vehicle(args.vehicle)
    result = all_problems(vehicle, args.fmu)
    if args.json:
        print(json.dumps({"vehicle": vehicle.name, **result}, indent=2))
    else:
        print(vehicle.name)
        for k, v in result.items():
            print(f"  {k:32s} {v:12.5g}")
    return 0


def _fit_area(args):
    from .problems import fit_frontal_area

    vehicle = load_vehicle(args.vehicle)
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
    v.set_defaults(run=_validate)

    pr = sub.add_parser("problems", parents=[common],
                        help="answer the four problems for one vehicle file")
    pr.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one (e.g. table2)")
    pr.add_argument("--json", action="store_true", help="print JSON instead of a table")
    pr.set_defaults(run=_problems)

    fa = sub.add_parser("fit-area", parents=[common],
                        help="fit vehicle.frontal_area S to a published maximum speed")
    fa.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one")
    fa.add_argument("max_speed", type=float, help="the published V_max [m/s]")
    fa.set_defaults(run=_fit_area)
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except (VehicleFileError, FmuError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
