"""Command line: ``python -m validation COMMAND ...``; ``--help`` on each. The commands are ``commands.py``'s, the text
they print ``render.py``'s."""
import argparse
import os
import sys
from pathlib import Path

from . import commands, render
from fmu_build.batch import BuildError
from .commands import VERIFY_TOLERANCE
from .readers.catalogues import load_sweep
from .readers.campaign import read_campaign
from .readers.flightlog import read_log
from .readers.log_record import LogError
from .fmu import DEFAULT_FMU, DEFAULT_NATIVE, FmuError, check_fmu2, missing_fmu, shown_path
from multicopter.problems import FLOWN
from .readers.mission_file import MissionFileError, load_mission
from .units import unit_option
from .readers.vehicles import Vehicle, VehicleFileError, load_vehicle


def parser():
    p = argparse.ArgumentParser(prog=Path(sys.argv[0]).name if Path(sys.argv[0]).name == "multicopter"
                                else "python -m validation",
                                description="Drive the multicopter propulsion FMU through the problems of "
                                            "Shi et al. (2017) and compare with the published tables.")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--fmu", default=str(DEFAULT_FMU),
                        help=f"the MulticopterPropulsion FMU to drive, FMI 2.0 Co-Simulation (default: "
                             f"{shown_path(DEFAULT_FMU)}, in the project)")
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
    pr.add_argument("--state-of-charge", type=fraction, metavar="S",
                    help="answer with the battery's discharge curve from state of charge S in (0, 1]: Problem 1 "
                         "flown to the reserve, Problems 2-4 at U_b(S)")
    pr.add_argument("--head-wind", type=unit_option("m/s"), default=0.0, metavar="W",
                    help="head wind [m/s, or with a unit: '18 km/h'] for Problem 4: the maximum distance over the "
                         "ground, and its pitch")
    pr.add_argument("--speed", type=positive("m/s", unit_option("m/s"), low=0.0), metavar="V",
                    help="also the flight time and range at airspeed V [m/s, or with a unit] (in the head wind)")
    pr.add_argument("--propeller-family", metavar="F",
                    help="take C_T, C_P calibrated for the propeller's family (see `calibrate`) at each problem's speed")
    pr.add_argument("--uncertainty", type=count(0), default=0, metavar="N",
                    help="add the 5-95 %% band of Problems 1-3 over N draws of the propeller constants")
    pr.add_argument("--seed", type=int, default=0, help="the draws of --uncertainty (default: %(default)s)")
    backend_option(pr, "the draws of --uncertainty")
    pr.set_defaults(run=commands.problems, read=lambda a: load_vehicle(a.vehicle))

    un = sub.add_parser("uncertainty", parents=[common],
                        help="the band of Problems 1-3 over the propeller constants' ranges ([1] eq. 8)")
    un.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one")
    un.add_argument("--samples", type=count(1), default=10000, help="draws, >= 1 (default: %(default)s)")
    un.add_argument("--seed", type=int, default=0, help="random seed (default: %(default)s)")
    un.add_argument("--json", action="store_true", help="print JSON: {quantity: {p5, p50, p95, mean, nominal}}")
    un.add_argument("--state-of-charge", type=fraction, metavar="S",
                    help="with the battery's discharge curve from state of charge S in (0, 1], as `problems` takes it")
    un.add_argument("--head-wind", type=unit_option("m/s"), default=0.0, metavar="W",
                    help="head wind [m/s] for Problem 4, as `problems` takes it (where the vehicle has a frontal area)")
    un.add_argument("--plot", action="store_true", help="write the histograms as PNG under OUTDIR/plots")
    un.add_argument("--out", metavar="OUTDIR", default="build", help="folder for plots (default: %(default)s)")
    backend_option(un, "the draws")
    un.set_defaults(run=commands.uncertainty, read=lambda a: load_vehicle(a.vehicle), needs_fmu=lambda a: False)

    mi = sub.add_parser("mission", parents=[common], help="fly a mission file through the FMU: energy budget")
    mi.add_argument("file", help="a mission TOML file (see validation/missions/)")
    mi.add_argument("--step", type=positive("s"), default=None,
                    help="communication step size [s] (default: the file's step, else 1)")
    mi.add_argument("--json", action="store_true", help="print the budget as JSON instead of a table")
    mi.add_argument("--csv", metavar="OUT", help="write every recorded FMU output, one row per step, to OUT")
    mi.add_argument("--plot", action="store_true", help="write the mission's time series as PNG under OUTDIR/plots")
    mi.add_argument("--out", metavar="OUTDIR", default="build", help="folder for plots (default: %(default)s)")
    mi.add_argument("--check", action="store_true", help="exit with status 1 when the mission is infeasible")
    mi.add_argument("--vehicle", help="fly the plan on this vehicle file (or shipped stem) instead of the file's")
    mi.set_defaults(run=commands.mission, read=lambda a: load_mission(a.file, a.vehicle))

    sw = sub.add_parser("sweep", parents=[common],
                        help="evaluate every design of component catalogues at once (vectorised model)")
    sw.add_argument("file", help="a sweep TOML file (see validation/sweeps/)")
    sw.add_argument("--out", metavar="RESULT",
                    help="write one row per design to RESULT.parquet or RESULT.csv, or, for a RESULT without a "
                         "suffix, to a Parquet dataset: the directory RESULT, one file per chunk (on Dask each "
                         "worker writes its own)")
    sw.add_argument("--problem4", action="store_true", help="add Problem 4: max_speed [m/s], max_distance [m]")
    sw.add_argument("--workers", type=count(1), metavar="N", help="run on a dask.distributed LocalCluster of N workers")
    sw.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster at ADDRESS")
    sw.add_argument("--verify", type=count(0), default=0, metavar="N",
                    help=f"fly N random designs through the FMU (--fmu) and print the largest deviation "
                         f"(exit 1 above {VERIFY_TOLERANCE:g})")
    sw.add_argument("--seed", type=int, default=0, help="the random designs of --verify (default: %(default)s)")
    sw.add_argument("--plot", action="store_true", help="write the Pareto plot under PLOT_DIR")
    sw.add_argument("--plot-dir", default="build/plots", help="folder for the plot (default: %(default)s)")
    backend_option(sw, "the designs", "python")
    sw.set_defaults(run=commands.sweep, read=lambda a: load_sweep(a.file), needs_fmu=lambda a: bool(a.verify))

    ca = sub.add_parser("calibrate", parents=[common],
                        help="fit the propeller model per family on the UIUC data and cross-validate it")
    ca.add_argument("--write", action="store_true", help="rewrite validation/data/propeller_calibration.toml")
    ca.add_argument("--out", default="build", help="folder for calibration.md and the plot (default: %(default)s)")
    ca.set_defaults(run=commands.calibrate, read=lambda a: None, needs_fmu=lambda a: False)

    pp = sub.add_parser("propeller", parents=[common],
                        help="C_T and C_P of a propeller: the database model, calibrated for its family, or from its "
                             "measured data")
    pp.add_argument("--family", help="a calibrated family (UIUC code, e.g. apcsf); default: the database model, "
                                     "calibrated on every propeller")
    pp.add_argument("--diameter", type=positive("in", unit_option("in")),
                    help="[in], as propellers are sold (or with a unit: '330 mm')")
    pp.add_argument("--pitch", type=positive("in", unit_option("in")), help="[in] (or with a unit)")
    pp.add_argument("--blades", type=count(1), default=2, help="blade count (default: %(default)s)")
    pp.add_argument("--data", help="a measured static data file (UIUC format RPM CT CP, or CSV rpm,ct,cp)")
    pp.add_argument("--rpm", type=positive("rpm"), nargs="+", required=True, help="speeds [rpm]")
    pp.add_argument("--json", action="store_true")
    pp.add_argument("--plot", action="store_true", help="C_T, C_P against rpm: prediction, generic, measured")
    pp.add_argument("--out", metavar="OUTDIR", default="build")
    pp.set_defaults(run=commands.propeller, read=lambda a: None, needs_fmu=lambda a: False)

    pa = sub.add_parser("parameters", parents=[common],
                        help="the FMU parameter values a vehicle file stands for (JSON, or an SSP parameter set) for "
                             "any FMI host; with --fmu build/native/MulticopterRotors.fmu (or build/fmi3/'s), the set "
                             "of the rotor-level FMU")
    pa.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one")
    pa.add_argument("--json", action="store_true",
                    help="print every FMU parameter by name in the FMU's units, and the weight input (the default)")
    pa.add_argument("--ssv", metavar="FILE", help="write them as an SSP 1.0 parameter set (.ssv)")
    pa.add_argument("--propeller-family", metavar="F", help="with the model calibrated for the propeller's family")
    pa.add_argument("--problem", choices=FLOWN, help="the parameter settings and inputs this problem flies (without "
                                                     "it: the FMU's own settings, which no problem flies as they are)")
    pa.add_argument("--head-wind", type=unit_option("m/s"), default=0.0, metavar="W",
                    help="with --problem max_range: the head wind [m/s, or with a unit]")
    pa.set_defaults(run=commands.parameters, read=lambda a: load_vehicle(a.vehicle),
                    needs_fmu=lambda a: a.problem in ("max_speed", "max_range"))

    sy = sub.add_parser("system", help="run an SSP package of FMUs (validation/systems/altitude_hold.ssp: the "
                                       "propulsion FMU in a closed altitude loop; quadrotor.ssp: the rotor-level FMU "
                                       "flown in 6 DOF) with a fixed-step master over fmpy")
    sy.add_argument("package", help="an SSP 1.0 file (.ssp)")
    sy.add_argument("--stop-time", type=positive("s", unit_option("s")), default=None,
                    help="the end of the run [s, or with a unit] (default: the package's)")
    sy.add_argument("--step", type=positive("s", unit_option("s")), default=0.01,
                    help="the communication step [s] (default: %(default)s)")
    sy.add_argument("--plot", metavar="FILE", help="altitude, throttle, battery current and state of charge")
    sy.add_argument("--json", action="store_true", help="the summary as JSON")
    sy.add_argument("--propulsion-fmu", default=str(DEFAULT_NATIVE),
                    help="quadrotor.ssp: the propulsion FMU its hover and energy are checked with (default: "
                         f"{shown_path(DEFAULT_NATIVE)}, in the project)")
    sy.set_defaults(run=commands.system, read=lambda a: None, needs_fmu=lambda a: False)

    native = argparse.ArgumentParser(add_help=False)
    native.add_argument("--fmu", default=str(DEFAULT_NATIVE),
                        help=f"the MulticopterPropulsion FMU to drive, FMI 2.0 Co-Simulation (default: "
                             f"{shown_path(DEFAULT_NATIVE)}, in the project)")
    fl = sub.add_parser("flight-log", parents=[native],
                        help="replay one flight log through the FMU: measured against predicted power and energy")
    fl.add_argument("log", help="a recording: an ArduPilot DataFlash log (.bin), a PX4 ULog (.ulg), or a CSV file in "
                                "the CMU dataset's form or the plain form (.csv or .csv.gz)")
    fl.add_argument("--vehicle", required=True, help="a vehicle TOML file, or the stem of a shipped one")
    fl.add_argument("--payload", type=positive("kg", unit_option("kg"), low=0.0), default=0.0, metavar="KG",
                    help="payload carried [kg, or with a unit] (default: %(default)s)")
    fl.add_argument("--json", action="store_true", help="print the comparison as JSON")
    fl.add_argument("--plot", metavar="FILE", help="write the measured and predicted power against time")
    fl.add_argument("--battery", type=count(0), metavar="N", help=BATTERY_HELP)
    fl.set_defaults(run=commands.flight_log, read=lambda a: (load_vehicle(a.vehicle), read_log(a.log, a.battery)))

    fs = sub.add_parser("flights", parents=[native],
                        help="replay a campaign of recordings (the CMU dataset's layout) and report the energy error")
    fs.add_argument("directory", help="a directory of logs (.bin, .ulg, .csv, .csv.gz; or flights/ with them, or the "
                                      "shipped flights.npz), with parameters.csv naming each log's flight (its file "
                                      "stem) and payload [g] where they carry payloads")
    fs.add_argument("--vehicle", required=True, help="a vehicle TOML file, or the stem of a shipped one")
    fs.add_argument("--json", action="store_true", help='print {"flights": [...], "summary": {...}}')
    fs.add_argument("--plot", metavar="FILE", help="write the parity plot: predicted against measured energy")
    fs.add_argument("--out", metavar="FILE", help="write one row per recording to FILE.csv")
    fs.add_argument("--battery", type=count(0), metavar="N", help=BATTERY_HELP)
    fs.set_defaults(run=commands.flights,
                    read=lambda a: (load_vehicle(a.vehicle), read_campaign(a.directory, battery=a.battery)))

    fv = sub.add_parser("fit-vehicle", help="fit a vehicle's FMU parameters to its flight logs and write a vehicle file")
    fv.add_argument("vehicle", help="the vehicle from its specifications: a TOML file or a shipped stem")
    fv.add_argument("--logs", required=True, help="a campaign directory, as `flights` takes it: the logs (.bin, .ulg, "
                                                  ".csv, .csv.gz), and parameters.csv with each log's flight and "
                                                  "payload [g] where they carry payloads")
    fv.add_argument("--battery", type=count(0), metavar="N", help=BATTERY_HELP)
    fv.add_argument("--out", required=True, metavar="FILE", help="the vehicle file to write (.toml)")
    fv.add_argument("--check", metavar="SHIPPED", help="exit 1 unless the fit reproduces this vehicle file's fitted "
                                                       "parameters")
    fv.add_argument("--forward-inflow", action="store_true",
                    help="also fit vehicle.inflow_factor with vehicle.forward_inflow on (momentum theory in forward "
                         "flight)")
    fv.add_argument("--cross-validate", action="store_true",
                    help="also fit on parts of the logs and predict the rest: by payload, by date")
    fv.set_defaults(run=commands.fit_vehicle,
                    read=lambda a: (load_vehicle(a.vehicle), read_campaign(a.logs, battery=a.battery)),
                    needs_fmu=lambda a: False)

    pt = sub.add_parser("propulsion-test", help="what a vehicle's thrust-stand or manufacturer's table pins down: C_T, "
                                               "C_P and the motor's constants, with standard errors and residuals")
    pt.add_argument("vehicle", help="a vehicle file with [propulsion] test = \"FILE.csv\"")
    pt.add_argument("--json", action="store_true")
    pt.add_argument("--plot", metavar="FILE", help="write the table's points against the fitted curves")
    pt.set_defaults(run=commands.propulsion_test, read=lambda a: load_vehicle(a.vehicle), needs_fmu=lambda a: False)

    fa = sub.add_parser("fit-area", parents=[common],
                        help="fit vehicle.frontal_area S to a published maximum speed")
    fa.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one")
    fa.add_argument("max_speed", type=published(positive("m/s", unit_option("m/s"))),
                    help="the published V_max [m/s, or with a unit]; its last digit sets the fit's uncertainty")
    fa.set_defaults(run=commands.fit_area, read=lambda a: load_vehicle(a.vehicle))
    return p


BATTERY_HELP = ("an autopilot log's battery monitor instance (BAT Inst, battery_status instance; default: the first "
                "that measures a current)")


def published(parse):
    """An argparse type: a published figure, as (value, relative standard error of its rounding). A figure given to
    d decimals is uniform within half a unit of its last digit: a standard error of 0.5 10^-d / sqrt(3) of it."""
    def figure(text):
        value = parse(text)
        number = text.strip().split()[0]
        decimals = len(number.split(".")[1]) if "." in number else 0
        try:
            written = abs(float(number))
        except ValueError:
            written = abs(value)
        return value, 0.5 * 10.0 ** -decimals / 3 ** 0.5 / written

    return figure


def backend_option(parser, what, default=None):
    """--backend: what evaluates ``what``, the native chain (batch.NativeModel) or the vectorised Python model; by
    default ``default``, or (None) the faster for the vehicle (batch.faster_backend)."""
    from .batch import BACKENDS

    said = (f"default: {default}" if default else "default: the faster for the vehicle, native where the hover is "
            "flown to the reserve (the discharge curve), python elsewhere")
    parser.add_argument("--backend", choices=BACKENDS, default=default,
                        help=f"what evaluates {what}: python, the vectorised Python model (multicopter.problems.Model), "
                             "or native, the native FMU's chain on whole arrays, bit for bit the native FMU's (it "
                             f"needs a C compiler the first time); {said}")


def count(low):
    """An argparse type: a whole number >= low."""
    def parse(text):
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: a whole number >= {low} is required") from None
        if n < low:
            raise argparse.ArgumentTypeError(f"{text}: allowed >= {low}")
        return n
    return parse


def positive(unit, parse=float, low=None):
    """An argparse type: a number > 0 (>= ``low`` where given) in ``unit``, read by ``parse``."""
    def check(text):
        try:
            x = parse(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: a number [{unit}] is required") from None
        if not (x >= low if low is not None else x > 0) or x != x or x == float("inf"):
            raise argparse.ArgumentTypeError(f"{text}: allowed {'>= %g' % low if low is not None else '> 0'} {unit}")
        return x
    return check


def fraction(text):
    """An argparse type: a state of charge in (0, 1]."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: a number in (0, 1] is required") from None
    if not 0 < x <= 1:
        raise argparse.ArgumentTypeError(f"{text}: allowed (0, 1]")
    return x


def console():
    """The ``multicopter`` console command: ``main``, then the process ends as ``fmu.leave`` ends it."""
    from .fmu import leave

    leave(main())


def main(argv=None):
    """Run one command; every problem ends as one line ``error: ...`` on stderr and exit status 2."""
    args = parser().parse_args(argv)
    try:
        subject = args.read(args)  # a bad vehicle or mission file is refused before any FMU is looked at
        for vehicle in (s for s in (subject if isinstance(subject, tuple) else (subject,)) if isinstance(s, Vehicle)):
            for warning in vehicle.warnings:
                print(f"warning: {warning}", file=sys.stderr)
        if getattr(args, "needs_fmu", lambda a: True)(args):
            if not Path(args.fmu).is_file():
                print(f"error: {missing_fmu(args.fmu)}", file=sys.stderr)
                return 2
            check_fmu2(args.fmu)
        status, answer = args.run(args, subject)
        out, err = getattr(render, args.run.__name__)(answer, args)  # each command's text: its namesake's in render
        for line in out:
            print(line)
        for line in err:
            print(line, file=sys.stderr)
        sys.stdout.flush()  # a closed pipe shows here, not at the interpreter's exit
        return status
    except BrokenPipeError:
        # the reader went away (`| head`): say so once, and send what is left to nowhere
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        print("error: the output was closed before the command finished", file=sys.stderr)
        return 2
    except OSError as exc:  # a file that cannot be read or written: its path and why
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    # sweep and propeller errors are ValueErrors too
    except (VehicleFileError, MissionFileError, FmuError, LogError, KeyError, ValueError, BuildError) as exc:
        print(f"error: {exc}".splitlines()[0] if isinstance(exc, KeyError) else f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    from .fmu import leave

    leave(main())
