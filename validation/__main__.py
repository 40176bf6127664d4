"""Command line: ``python -m validation {validate,problems,fit-area} ...``; --help on each."""
import argparse
import json
import sys
from pathlib import Path

from .fmu import DEFAULT_FMU, FmuError
from .mission_file import MissionFileError, load_mission
from .report import load_published
from .sweep import load_sweep
from .vehicles import VehicleFileError, load_vehicle

# The unit of every quantity the problems return: the published data file's, and the others'.
VERIFY_TOLERANCE = 1e-9  # relative: the sweep's numbers and the FMU's are one model's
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
    if args.propeller_family:
        vehicle = vehicle.with_propeller_family(args.propeller_family)
    result = all_problems(vehicle, args.fmu, args.head_wind)
    margins = {f"{case}_{part}_margin": margin for case, part, _, _, margin, _ in rating_rows(result)}
    conditions = {"state_of_charge": args.state_of_charge, "head_wind": args.head_wind}
    if args.json:
        bands = {}
        if args.uncertainty:
            from .uncertainty import band

            bands = {"uncertainty": band(vehicle, args.uncertainty, args.seed, args.head_wind)[0]}
        print(json.dumps({"vehicle": vehicle.name, **conditions, **result, **margins, **bands}, indent=2))
    else:
        print(vehicle.name + "".join(f", {k.replace('_', ' ')} {v:g}" for k, v in conditions.items() if v))
        if vehicle.propeller_source:
            print(f"  propeller C_T and C_P: {vehicle.propeller_source}, at each problem's own speed (in the FMU)")
        for k, v in result.items():
            if not isinstance(v, bool) and v is not None:
                print(f"  {k:32s} {v:12.5g}  {UNITS.get(k, '')}")
        print("\n".join(_rating_report(result)))
        for key, outside in result.items():
            if key.endswith("_propeller_extrapolated") and outside:
                case = key.removesuffix("_propeller_extrapolated").replace("_", " ")
                print(f"NOTE: for {case} the propeller turns outside the speeds its coefficients come from: "
                      f"{vehicle.propeller_source or 'the propeller model'} is extrapolated there (measured data: the "
                      f"nearest end held)")
        if args.uncertainty:
            from .uncertainty import band

            summary, _, drawn = band(vehicle, args.uncertainty, args.seed, args.head_wind)
            print("uncertainty band of Problems 1-3 over the propeller constants (the FMU's answer is 'nominal'):")
            print(_band_text(vehicle, summary, drawn, args.uncertainty))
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


def _uncertainty(args, vehicle):
    from .uncertainty import band, histogram_plot

    if args.state_of_charge is not None:
        vehicle = _with_state_of_charge(vehicle, args.state_of_charge)
    summary, draws, drawn = band(vehicle, args.samples, args.seed, args.head_wind)
    if args.json:
        print(json.dumps({**summary, "vehicle": vehicle.name, "samples": args.samples, "seed": args.seed,
                          "state_of_charge": args.state_of_charge, "head_wind": args.head_wind,
                          "ranges": {k: list(v) for k, v in drawn.items()}}, indent=2))
    else:
        print(_band_text(vehicle, summary, drawn, args.samples))
    if args.plot:
        path = histogram_plot(vehicle, draws, summary, Path(args.out) / "plots" / f"{vehicle.key}_uncertainty.png")
        print(f"written: {path}", file=sys.stderr)
    return 0


def _band_text(vehicle, summary, drawn, samples):
    from .report import fixed_width

    rows = [(k, UNITS.get(k, ""), f"{s['nominal']:.5g}", f"{s['p5']:.5g}", f"{s['p50']:.5g}", f"{s['p95']:.5g}",
             f"{s['mean']:.5g}") for k, s in summary.items()]
    return (f"{vehicle.name}: {samples} draws, uniform over " + ", ".join(f"{k.split('.')[1]} [{a:g}, {b:g}]"
                                                                        for k, (a, b) in drawn.items())
            + "\n" + fixed_width(("quantity", "unit", "nominal", "p5", "p50", "p95", "mean"), rows))


def _sweep(args, sweep):
    from .sweep import pareto_plot, run, summary_text, verify

    summary = run(sweep, args.out, args.problem4, args.workers, args.scheduler)
    print(summary_text(summary))
    if args.out:
        print(f"written: {args.out}", file=sys.stderr)
    if args.plot:
        path = pareto_plot(summary, Path(args.plot_dir) / f"sweep_{Path(args.file).stem}.png")
        print(f"written: {path}", file=sys.stderr)
    if args.verify:
        worst, quantity, design, flags = verify(sweep, args.verify, args.fmu, args.problem4, args.seed)
        print(f"verified {min(args.verify, sweep.size)} random designs through {Path(args.fmu).name} ({args.fmu}): "
              f"largest relative deviation {worst:.3g}" + (f" ({quantity}, design {design})" if quantity else "")
              + f"; flags that differ: {flags}")
        return 1 if worst > VERIFY_TOLERANCE or flags else 0
    return 0


CALIBRATION_TOLERANCE = 1e-6  # relative: a fresh fit must reproduce the shipped constants to this


def _calibrate(args, _):
    from . import propellers as P
    from .report import fixed_width

    reports = P.calibrate()
    for band, label in ((P.BAND, f"{P.BAND[0]:g}-{P.BAND[1]:g} rpm"), (None, "all points")):
        print(f"leave-one-out |error| [%], each propeller predicted by its family's fit without it, {label}:")
        print(fixed_width(P.REPORT_COLUMNS, P.report_rows(reports, band)) + "\n")
    print("\n".join(P.summary_lines(reports)))
    out = Path(args.out)
    plot = P.calibration_plot(reports, out / "plots" / "calibration.png")
    md = out / "calibration.md"
    md.write_text("# The propeller model calibrated on the UIUC static database\n\n" + "\n\n".join(
        f"Leave-one-out |error| [%], {label}:\n\n" + _markdown(P.REPORT_COLUMNS, P.report_rows(reports, band))
        for band, label in ((P.BAND, f"{P.BAND[0]:g}-{P.BAND[1]:g} rpm"), (None, "all points")))
        + "\n\n" + "\n".join(f"- {line}" for line in P.summary_lines(reports))
        + f"\n\n![predicted against measured](plots/{plot.name})\n")
    print(f"written: {md}, {plot}", file=sys.stderr)
    if args.write:
        print(f"written: {P.write_calibration(reports)}")
        return 0
    difference = P.calibration_difference(reports)
    print(f"the shipped calibration ({P.CALIBRATION.name}) is {'reproduced' if difference <= CALIBRATION_TOLERANCE else 'NOT reproduced'}: "
          f"largest relative difference of a fresh fit {difference:.2g}")
    return 0 if difference <= CALIBRATION_TOLERANCE else 1


def _markdown(columns, rows):
    return "\n".join(["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
                     + ["| " + " | ".join(r) + " |" for r in rows])


def _propeller(args, _):
    from . import propellers as P

    if (args.data is None) == (args.family is None):
        raise ValueError("give --family F --diameter D --pitch H, or --data FILE")
    if args.data:
        values = P.table_parameters(P.read_static(args.data))
        label = f"measured {args.data}"
    else:
        if args.diameter is None or args.pitch is None:
            raise ValueError("--family needs --diameter and --pitch [in]")
        values = {**P.family_parameters(args.family), "propeller.diameter": args.diameter * P.INCH,
                  "propeller.pitch": args.pitch * P.INCH, "propeller.blade_count": args.blades}
        label = f"family {args.family}, {args.diameter:g} x {args.pitch:g} in, {args.blades} blades"
    rows = [(n, float(ct), float(cp), bool(out)) for n, ct, cp, out in zip(args.rpm, *P.coefficients_at(values, args.rpm))]
    if args.json:
        print(json.dumps([{"rpm": n, "propeller.thrust_coefficient": ct, "propeller.power_coefficient": cp}
                          for n, ct, cp, _ in rows], indent=2))
    else:
        print(label)
        print(f"  {'rpm':>8s} {'C_T':>10s} {'C_P':>10s}")
        for n, ct, cp, outside in rows:
            print(f"  {n:8.0f} {ct:10.5f} {cp:10.5f}" + ("  (outside the data)" if outside else ""))
    if args.plot and args.family:
        path = _propeller_plot(args, Path(args.out) / "plots" / f"propeller_{args.family}_{args.diameter:g}x{args.pitch:g}.png")
        print(f"written: {path}", file=sys.stderr)
    return 0


def _propeller_plot(args, path):
    import numpy as np

    from . import propellers as P
    from .plots import plt, save

    d, h = args.diameter * P.INCH, args.pitch * P.INCH
    rpm = np.linspace(min(args.rpm + [2000]), max(args.rpm + [8000]), 100)
    ours = P.predict(P.family_constants(args.family), d, h, args.blades, rpm)
    generic = P.predict({}, d, h, args.blades, rpm)
    database, _ = P.load_database()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, k, name in ((axes[0], 0, "C_T"), (axes[1], 1, "C_P")):
        ax.plot(rpm, ours[k], label=f"calibrated ({args.family})")
        ax.plot(rpm, generic[k], "--", label="generic model")
        for p in database.get(args.family, []):
            if (p.diameter_in, p.pitch_in, p.blades) == (args.diameter, args.pitch, args.blades):
                ax.plot(p.rpm, p.ct if k == 0 else p.cp, "o", ms=3, label="measured (UIUC)")
        ax.set(xlabel="rpm", ylabel=name, title=f"{args.diameter:g}x{args.pitch:g} {name}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return save(fig, path)


def _parameters(args, vehicle):
    from .vehicles import write_ssv

    if args.propeller_family:
        vehicle = vehicle.with_propeller_family(args.propeller_family)
    values = {**vehicle.all_parameters(), "weight": vehicle.weight}
    if args.ssv:
        print(f"written: {write_ssv(vehicle, args.ssv)}", file=sys.stderr)
    if args.json or not args.ssv:
        print(json.dumps(values, indent=2))
    return 0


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
    pr.add_argument("--propeller-family", metavar="F",
                    help="take C_T, C_P calibrated for the propeller's family (see `calibrate`) at each problem's speed")
    pr.add_argument("--uncertainty", type=int, default=0, metavar="N",
                    help="add the 5-95 %% band of Problems 1-3 over N draws of the propeller constants")
    pr.add_argument("--seed", type=int, default=0, help="the draws of --uncertainty (default: %(default)s)")
    pr.set_defaults(run=_problems, read=lambda a: load_vehicle(a.vehicle))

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
    un.set_defaults(run=_uncertainty, read=lambda a: load_vehicle(a.vehicle), needs_fmu=lambda a: False)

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
    sw.set_defaults(run=_sweep, read=lambda a: load_sweep(a.file), needs_fmu=lambda a: bool(a.verify))

    ca = sub.add_parser("calibrate", parents=[common],
                        help="fit the propeller model per family on the UIUC data and cross-validate it")
    ca.add_argument("--write", action="store_true", help="rewrite validation/data/propeller_calibration.toml")
    ca.add_argument("--out", default="build", help="folder for calibration.md and the plot (default: %(default)s)")
    ca.set_defaults(run=_calibrate, read=lambda a: None, needs_fmu=lambda a: False)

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
    pp.set_defaults(run=_propeller, read=lambda a: None, needs_fmu=lambda a: False)

    pa = sub.add_parser("parameters", help="the FMU parameter values a vehicle file stands for (JSON, or an SSP "
                                           "parameter set) for any FMI host")
    pa.add_argument("vehicle", help="a vehicle TOML file, or the stem of a shipped one")
    pa.add_argument("--json", action="store_true",
                    help="print every FMU parameter by name in the FMU's units, and the weight input (the default)")
    pa.add_argument("--ssv", metavar="FILE", help="write them as an SSP 1.0 parameter set (.ssv)")
    pa.add_argument("--propeller-family", metavar="F", help="with the model calibrated for the propeller's family")
    pa.set_defaults(run=_parameters, read=lambda a: load_vehicle(a.vehicle), needs_fmu=lambda a: False)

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
        if getattr(args, "needs_fmu", lambda a: True)(args) and not Path(args.fmu).is_file():
            print(f"error: no FMU at {args.fmu}: build it with `make fmu` (or give --fmu)", file=sys.stderr)
            return 2
        return args.run(args, subject)
    except (VehicleFileError, MissionFileError, FmuError, KeyError, ValueError) as exc:  # sweep, propeller errors too
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
