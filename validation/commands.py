"""The subcommands of ``python -m validation``: each reads what its arguments name, asks the library, writes the files
asked for, and returns what it found.

``__main__.py`` parses the arguments, calls one of these with them and the vehicle, mission or sweep it has read,
and prints what ``render`` makes of the answer: each returns (exit status, a dict of its results; ``"written"``, the
files it wrote). No text here: every line the command line prints is ``render``'s.
"""
import csv
import math
import tomllib
from pathlib import Path

from multicopter import interface
from multicopter.problems import FLOWN, HOVER, THRUST, UNITS, flown, not_possible, rating_rows

VERIFY_TOLERANCE = 1e-9  # relative: the sweep's numbers and the FMU's are one model's


def _with_state_of_charge(vehicle, state_of_charge):
    """The vehicle with the discharge curve on from ``state_of_charge``; ValueError when it is not in (0, 1]."""
    if not 0 < state_of_charge <= 1:
        raise ValueError(f"--state-of-charge = {state_of_charge!r}: allowed (0, 1]")
    return vehicle.with_parameters(**{"battery.discharge_curve": True,
                                      "battery.initial_state_of_charge": state_of_charge})


def validate(args, _):
    from .paper import report
    from .plots import validation_plots
    from .readers.vehicles import shipped_vehicles

    rows, results = report.compare(args.fmu, with_results=True)
    vehicles = shipped_vehicles()
    plots = validation_plots(vehicles, {k: results[(k, ())] for k in vehicles if (k, ()) in results},
                             Path(args.out) / "plots", args.fmu)
    written = report.write_report(rows, args.out, plots, args.fmu)
    bad = report.failures(rows)
    return (1 if bad else 0), {"rows": rows, "failures": bad, "written": list(written)}


def problems(args, vehicle):
    from .paper.fmu_problems import all_problems

    if args.state_of_charge is not None:
        vehicle = _with_state_of_charge(vehicle, args.state_of_charge)
    if args.propeller_family:
        vehicle = vehicle.with_propeller_family(args.propeller_family)
    result = all_problems(vehicle, args.fmu, args.head_wind, args.speed)
    margins = {f"{case}_{part}_margin": margin for case, part, _, _, margin, _ in rating_rows(result)}
    units = {k: UNITS.get(k, "A" if k.endswith("_margin") else "1") for k, v in {**result, **margins}.items()
             if not isinstance(v, bool)}
    band = None
    if args.uncertainty:
        from .design.uncertainty import band as uncertainty_band

        band = uncertainty_band(vehicle, args.uncertainty, args.seed, args.head_wind, args.backend)
    written = []
    if args.csv:
        with open(args.csv, "w") as f:
            f.write("quantity,value,unit\n")
            f.writelines(f"{k},{'' if v is None else str(v).lower() if isinstance(v, bool) else repr(v)},"
                         f"{units.get(k, '')}\n" for k, v in {**result, **margins}.items())
        written.append(args.csv)
    if args.plot:
        from .plots import vehicle_curves

        p4 = result if "max_distance" in result else None
        written.append(vehicle_curves(vehicle, Path(args.out) / "plots" / f"{vehicle.key}_curves.png", args.fmu, p4,
                                      result["max_pitch_rad"] if p4 else None))
    return 0, {"vehicle": vehicle, "result": result, "margins": margins, "units": units, "band": band,
               "not_possible": not_possible(result), "written": written}


def mission(args, mission):
    from .planning.mission import run_mission

    result = run_mission(mission, args.fmu, args.step)
    as_flown = mission.vehicle.with_parameters(**mission.parameters)  # what the file leaves and the mission does not set
    written = []
    if args.csv:
        from .planning.budget import write_csv

        written.append(write_csv(result, args.csv))
    if args.plot:
        from .plots import mission_plot

        written.append(mission_plot(result, Path(args.out) / "plots" / f"mission_{Path(args.file).stem}.png"))
    return (1 if (args.check and not result.feasible) else 0), {"result": result, "vehicle": as_flown,
                                                                "written": written}


def uncertainty(args, vehicle):
    from .design.uncertainty import band, histogram_plot

    if args.state_of_charge is not None:
        vehicle = _with_state_of_charge(vehicle, args.state_of_charge)
    summary, draws, drawn, spread = band(vehicle, args.samples, args.seed, args.head_wind, args.backend)
    written = []
    if args.plot:
        written.append(histogram_plot(vehicle, draws, summary,
                                      Path(args.out) / "plots" / f"{vehicle.key}uncertainty.png"))
    return 0, {"vehicle": vehicle, "summary": summary, "drawn": drawn,
               "spread": spread, "written": written}


def sweep(args, sweep):
    from .design.sweep import pareto_plot, run, verify

    if args.problem4 and sweep.base.frontal_area_missing("--problem4"):
        raise ValueError(sweep.base.frontal_area_missing("--problem4", "the base vehicle "))
    summary = run(sweep, args.out, args.problem4, args.workers, args.scheduler, backend=args.backend)
    written = [args.out] if args.out else []
    if args.plot:
        written.append(pareto_plot(summary, Path(args.plot_dir) / f"sweep_{Path(args.file).stem}.png"))
    answer = {"summary": summary, "written": written, "verified": None}
    if not args.verify:
        return 0, answer
    worst, quantity, design, flags = verify(sweep, args.verify, args.fmu, args.problem4, args.seed, args.backend)
    answer["verified"] = {"designs": min(args.verify, sweep.size), "worst": worst, "quantity": quantity,
                          "design": design, "flags": flags}
    return (1 if worst > VERIFY_TOLERANCE or flags else 0), answer


def calibrate(args, _):
    from .design import calibration, propellers

    reports = propellers.calibrate()
    database = propellers.database_report()
    reach = propellers.reach_slopes(propellers.reach_study())
    answer = {"reports": reports, "database": database, "reach": reach,
              "written": list(calibration.write_report(reports, args.out)), "shipped": None, "check": None}
    if args.write:
        answer["shipped"] = propellers.write_calibration(reports + [database], reach)
        return 0, answer
    answer["check"] = propellers.calibration_check(reports + [database])
    answer["reach_check"] = propellers.reach_check(reach)
    return (1 if answer["check"][0] or answer["reach_check"][0] else 0), answer


def propeller(args, _):
    from .readers import propeller_data

    if args.data is not None and args.family is not None:
        raise ValueError("give --diameter D --pitch H [--family F], or --data FILE")
    errors = model = None  # the model's mean held-out |error| of C_T, C_P in the calibration's speed band
    if args.data:
        values = propeller_data.table_parameters(propeller_data.read_static(args.data))
    else:
        if args.diameter is None or args.pitch is None:
            raise ValueError("--diameter and --pitch [in] are needed (or --data FILE)")
        model = args.family or propeller_data.DATABASE
        values = {**propeller_data.family_parameters(model), "propeller.diameter": args.diameter * propeller_data.INCH,
                  "propeller.pitch": args.pitch * propeller_data.INCH, "propeller.blade_count": args.blades}
        entry = propeller_data.read_calibration()[model]
        errors = (entry["held_out_thrust_error"], entry["held_out_power_error"])
    rows = [(n, float(ct), float(cp), bool(out))
            for n, ct, cp, out in zip(args.rpm, *propeller_data.coefficients_at(values, args.rpm))]
    written = []
    if args.plot and args.family:
        from .design.calibration import propeller_plot

        written.append(propeller_plot(args.family, args.diameter, args.pitch, args.blades, args.rpm,
                                      Path(args.out) / "plots"
                                      / f"propeller_{args.family}_{args.diameter:g}x{args.pitch:g}.png"))
    return 0, {"rows": rows, "errors": errors, "model": model, "database": model == propeller_data.DATABASE,
               "written": written}


def parameters(args, vehicle):
    from .fmu import model_name
    from .ssp.writer import write_ssv

    if args.propeller_family:
        vehicle = vehicle.with_propeller_family(args.propeller_family)
    rotors = model_name(args.fmu) == "MulticopterRotors"
    if rotors and args.problem:
        raise ValueError(f"--problem {args.problem}: a problem flies MulticopterPropulsion's inputs (weight, trim, "
                         f"pitch); {Path(args.fmu).name} takes a duty cycle per rotor: leave --problem out")
    if args.problem in ("max_speed", "max_range") and vehicle.frontal_area_missing(f"--problem {args.problem}"):
        raise ValueError(vehicle.frontal_area_missing(f"--problem {args.problem}"))
    settings, inputs = {}, ({} if rotors else {"weight": vehicle.weight})
    own = {}  # the FMU's own settings, which no problem flies as they are
    if args.problem:
        settings, inputs = flown(args.problem, vehicle.weight, _problem_pitch(args, vehicle), args.head_wind)
    elif not rotors:
        own = {k: interface.BY_NAME[k].start for k in {**HOVER, **THRUST}}
    values = {**vehicle.host_parameters(), **(vehicle.rotor_parameters() if rotors else {}), **settings, **inputs}
    written = [write_ssv(vehicle, args.ssv, {**settings, **inputs}, rotors=rotors)] if args.ssv else []
    return 0, {"vehicle": vehicle, "rotors": rotors, "values": values, "flown": {**settings, **inputs}, "own": own,
               "problems": FLOWN, "written": written}


def _problem_pitch(args, vehicle):
    """Problem 4's pitch through the FMU: theta_max for max_speed, the best pitch for max_range [rad]; 0 else."""
    from .paper.fmu_problems import forward_flight, max_load_and_pitch

    if args.problem == "max_speed":
        return max_load_and_pitch(vehicle, args.fmu)["max_pitch_rad"]
    if args.problem == "max_range":
        return math.radians(forward_flight(vehicle, args.fmu, head_wind=args.head_wind)["max_distance_pitch"])
    return 0.0


def system(args, _):
    from .closed_loop import altitude_hold, quadrotor
    from .ssp.master import simulate

    result, messages = simulate(args.package, args.stop_time, args.step)
    if quadrotor.is_quadrotor(result):
        checks = quadrotor.checks(result, args.package, args.propulsion_fmu)
        written = [quadrotor.plot(result, args.plot)] if args.plot else []
        return (0 if checks["hover"]["within"] else 1), {"example": "quadrotor", "result": result,
                                                         "summary": quadrotor.summary(result), "checks": checks,
                                                         "messages": messages, "written": written}
    written = [altitude_hold.plot(result, args.plot)] if args.plot else []
    return 0, {"example": "altitude_hold", "result": result, "summary": altitude_hold.summary(result),
               "messages": messages, "written": written}


def propulsion_test(args, vehicle):
    if not vehicle.propulsion_test:
        raise ValueError(f"{vehicle.path or vehicle.key}: no [propulsion] test = \"FILE.csv\" to show")
    written = []
    if args.plot:
        from .plots import propulsion_test_plot

        written.append(propulsion_test_plot(vehicle, args.plot))
    return 0, {"vehicle": vehicle, "test": vehicle.propulsion_test, "written": written}


def fit_area(args, vehicle):
    from .paper.fmu_problems import fit_frontal_area

    speed, relative = args.max_speed
    return 0, {"area": fit_frontal_area(vehicle, speed, args.fmu), "speed": speed, "relative": relative,
               "written": []}


def flight_log(args, read):
    from . import replay

    vehicle, log = read
    replayed = replay.replay(log, vehicle, args.payload, args.fmu)
    written = []
    if args.plot:
        from .plots import power_plot

        written.append(power_plot(replayed, args.plot, f"{Path(args.log).name}: {vehicle.name}"))
    report = replayed.report()
    return 0, {"vehicle": vehicle, "log": log, "report": report, "written": written,
               "mismatch": replay.power_mismatch(report["measured_mean_power_motors_on_W"],
                                                 report["predicted_mean_power_motors_on_W"])}


def _no_recordings(directory, recordings):
    """The answer of a campaign command with no log to work on: every log's reason."""
    return {"error": f"{directory}: no log could be replayed ({len(recordings.left_out)} left out)",
            "left_out": recordings.left_out, "written": []}


def flights(args, read):
    from . import replay

    vehicle, recordings = read
    if not recordings:
        return 2, _no_recordings(args.directory, recordings)
    rows = replay.flight_rows(replay.fly_campaign(recordings, vehicle, args.fmu))
    if not rows:
        return 2, _no_recordings(args.directory, recordings)
    if vehicle.baseline:
        rows = replay.with_baseline(rows, vehicle.baseline)
    written = []
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        with open(args.out, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        written.append(args.out)
    if args.plot:
        from .plots import parity_plot

        written.append(parity_plot(rows, args.plot, vehicle.name))
    summary = replay.error_summary(rows, recordings.left_out, vehicle.baseline)
    summary["notes"] = {r.flight: list(r.log.notes) for r in recordings if r.log.notes}
    return 0, {"vehicle": vehicle, "rows": rows, "summary": summary, "written": written}


def fit_vehicle(args, read):
    from . import logfit
    from .log_inputs import unit_problem
    from .readers.campaign import SHIPPED, Campaign, flies
    from .readers.vehicles import load_vehicle, vehicle_from_dict

    vehicle, recordings = read  # a log its vehicle cannot have (a unit, the pack) is left out, as `flights` does
    parameters = vehicle.all_parameters()
    problems = {r.flight: unit_problem(r.log, parameters) for r in recordings}
    recordings = Campaign([r for r in recordings if not problems[r.flight]],
                          recordings.left_out + [(f, why) for f, why in problems.items() if why])
    if not recordings:
        return 2, _no_recordings(args.logs, recordings)
    extensions = logfit.EXTENSIONS + (("forward_inflow",) if args.forward_inflow else ())
    fitted, fit = logfit.fit_vehicle(vehicle, recordings, extensions=extensions)
    logs = "the CMU Matrice 100 recordings" if Path(args.logs).resolve() == SHIPPED else \
        f"the logs of {Path(args.logs).resolve().name}"
    text = logfit.vehicle_toml(fitted, vehicle.path or Path(vehicle.key), fit, logs)
    fitted = vehicle_from_dict(tomllib.loads(text), args.out)  # what the written file reads back as
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text)
    flying = [r for r in recordings if flies(r.route)]
    answer = {"vehicle": vehicle, "fitted": fitted, "fit": fit, "written": [args.out],
              "left_out": recordings.left_out,
              "energy_errors": {label: list(logfit.energy_errors(flying, v).values())
                                for label, v in (("specifications", vehicle), ("calibrated", fitted))},
              "cross_validation": None, "check": None}
    status = 0
    if args.cross_validate:
        cv = logfit.cross_validation(vehicle, recordings, extensions=extensions, start=fit["values"])
        answer["cross_validation"] = cv
        status = 0 if logfit.goal_met(cv) and all(c["beats_baseline"] for c in cv.values()) else 1
    if args.check:
        answer["check"] = logfit.fit_check(fitted, fit, load_vehicle(args.check), recordings)
        status = 1 if answer["check"][0] else status
    return status, answer
