"""Command line: ``python -m validation COMMAND ...``; ``--help`` on each. The commands are ``commands.py``'s."""
import argparse
import sys
from pathlib import Path

from . import commands
from .commands import VERIFY_TOLERANCE
from .design.catalogues import load_sweep
from .fmu import DEFAULT_FMU, FmuError
from .planning.mission_file import MissionFileError, load_mission
from .vehicles import VehicleFileError, load_vehicle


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
    v.set_defaults(run=commands.validate, read=lambda a: None)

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
    pr.add_argument("--propeller-family", metavar="F",
                    help="take C_T, C_P calibrated for the propeller's family (see `calibrate`) at each problem's speed")
    pr.add_argument("--uncertainty", type=int, default=0, metavar="N",
                    help="add the 5-95 %% band of Problems 1-3 over N draws of the propeller constants")
    pr.add_argument("--seed", type=int, default=0, help="the draws of --uncertainty (default: %(default)s)")
    pr.set_defaults(run=commands.problems, read=lambda a: load_vehicle(a.vehicle))

    un = sub.add_parser("uncertainty", parents=[common],
                        help="the band of Problems 1-3 over the propeller constants' ranges ([1] eq. 8)")
    un.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one")
    un.add_argument("--samples", type=int, default=10000, help="draws (default: %(default)s)")
    un.add_argument("--seed", type=int, default=0, help="random seed (default: %(default)s)")
    un.add_argument("--json", action="store_true", help="print JSON: {quantity: {p5, p50, p95, mean, nominal}}")
    un.add_argument("--state-of-charge", type=float, metavar="S",
                    help="with the battery's discharge curve from state of charge S in (0, 1], as `problems` takes it")
    un.add_argument("--head-wind", type=float, default=0.0, metavar="W",
                    help="head wind [m/s] for Problem 4, as `problems` takes it (where the vehicle has a frontal area)")
    un.add_argument("--plot", action="store_true", help="write the histograms as PNG under OUTDIR/plots")
    un.add_argument("--out", metavar="OUTDIR", default="build", help="folder for plots (default: %(default)s)")
    un.set_defaults(run=commands.uncertainty, read=lambda a: load_vehicle(a.vehicle), needs_fmu=lambda a: False)

    mi = sub.add_parser("mission", parents=[common], help="fly a mission file through the FMU: energy budget")
    mi.add_argument("file", help="a mission TOML file (see validation/missions/)")
    mi.add_argument("--step", type=float, default=None,
                    help="communication step size [s] (default: the file's step, else 1)")
    mi.add_argument("--json", action="store_true", help="print the budget as JSON instead of a table")
    mi.add_argument("--csv", metavar="OUT", help="write every recorded FMU output, one row per step, to OUT")
    mi.add_argument("--plot", action="store_true", help="write the mission's time series as PNG under OUTDIR/plots")
    mi.add_argument("--out", metavar="OUTDIR", default="build", help="folder for plots (default: %(default)s)")
    mi.add_argument("--check", action="store_true", help="exit with status 1 when the mission is infeasible")
    mi.set_defaults(run=commands.mission, read=lambda a: load_mission(a.file))

    sw = sub.add_parser("sweep", parents=[common],
                        help="evaluate every design of component catalogues at once (vectorised model)")
    sw.add_argument("file", help="a sweep TOML file (see validation/sweeps/)")
    sw.add_argument("--out", metavar="RESULT", help="write one row per design to RESULT.parquet or RESULT.csv")
    sw.add_argument("--problem4", action="store_true", help="add Problem 4: max_speed [m/s], max_distance [m]")
    sw.add_argument("--workers", type=int, metavar="N", help="run on a dask.distributed LocalCluster of N workers")
    sw.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster at ADDRESS")
    sw.add_argument("--verify", type=int, default=0, metavar="N",
                    help=f"fly N random designs through the FMU (--fmu) and print the largest deviation "
                         f"(exit 1 above {VERIFY_TOLERANCE:g})")
    sw.add_argument("--seed", type=int, default=0, help="the random designs of --verify (default: %(default)s)")
    sw.add_argument("--plot", action="store_true", help="write the Pareto plot under PLOT_DIR")
    sw.add_argument("--plot-dir", default="build/plots", help="folder for the plot (default: %(default)s)")
    sw.set_defaults(run=commands.sweep, read=lambda a: load_sweep(a.file), needs_fmu=lambda a: bool(a.verify))

    ca = sub.add_parser("calibrate", parents=[common],
                        help="fit the propeller model per family on the UIUC data and cross-validate it")
    ca.add_argument("--write", action="store_true", help="rewrite validation/data/propeller_calibration.toml")
    ca.add_argument("--out", default="build", help="folder for calibration.md and the plot (default: %(default)s)")
    ca.set_defaults(run=commands.calibrate, read=lambda a: None, needs_fmu=lambda a: False)

    pp = sub.add_parser("propeller", parents=[common],
                        help="C_T and C_P of a propeller: calibrated for its family, or from its measured data")
    pp.add_argument("--family", help="a calibrated family (UIUC code, e.g. apcsf)")
    pp.add_argument("--diameter", type=float, help="[in], as propellers are sold")
    pp.add_argument("--pitch", type=float, help="[in]")
    pp.add_argument("--blades", type=int, default=2)
    pp.add_argument("--data", help="a measured static data file (UIUC format RPM CT CP, or CSV rpm,ct,cp)")
    pp.add_argument("--rpm", type=float, nargs="+", required=True, help="speeds [rpm]")
    pp.add_argument("--json", action="store_true")
    pp.add_argument("--plot", action="store_true", help="C_T, C_P against rpm: prediction, generic, measured")
    pp.add_argument("--out", metavar="OUTDIR", default="build")
    pp.set_defaults(run=commands.propeller, read=lambda a: None, needs_fmu=lambda a: False)

    pa = sub.add_parser("parameters", help="the FMU parameter values a vehicle file stands for (JSON, or an SSP "
                                           "parameter set) for any FMI host")
    pa.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one")
    pa.add_argument("--json", action="store_true",
                    help="print every FMU parameter by name in the FMU's units, and the weight input (the default)")
    pa.add_argument("--ssv", metavar="FILE", help="write them as an SSP 1.0 parameter set (.ssv)")
    pa.add_argument("--propeller-family", metavar="F", help="with the model calibrated for the propeller's family")
    pa.set_defaults(run=commands.parameters, read=lambda a: load_vehicle(a.vehicle), needs_fmu=lambda a: False)

    fa = sub.add_parser("fit-area", parents=[common],
                        help="fit vehicle.frontal_area S to a published maximum speed")
    fa.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one")
    fa.add_argument("max_speed", type=float, help="the published V_max [m/s]")
    fa.set_defaults(run=commands.fit_area, read=lambda a: load_vehicle(a.vehicle))
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        subject = args.read(args)  # a bad vehicle or mission file is refused before any FMU is looked at
        if getattr(args, "needs_fmu", lambda a: True)(args) and not Path(args.fmu).is_file():
            print(f"error: no FMU at {args.fmu}: build it with `make fmu` (or give --fmu)", file=sys.stderr)
            return 2
        return args.run(args, subject)
    except (VehicleFileError, MissionFileError, FmuError, KeyError, ValueError) as exc:  # sweep, propeller errors too
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
