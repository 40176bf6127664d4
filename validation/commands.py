"""The subcommands of ``python -m validation``: each reads what its arguments name, asks the library, and prints.

``__main__.py`` parses the arguments and calls one of these with them and the vehicle, mission or sweep
it has read; each returns the exit status.

One piece: one function per subcommand, each short; their text is ``render``'s.
"""
import json
import math
import sys
from pathlib import Path

from multicopter import interface
from multicopter import problems as problems_layer

from . import render


# The unit of every quantity the problems return: the published data file's, and the others'.
VERIFY_TOLERANCE = 1e-9  # relative: the sweep's numbers and the FMU's are one model's
UNITS = problems_layer.UNITS  # the published data file's units are these (tests/test_validation.py holds them)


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
    print(report.text_table(rows))
    print()
    print(report.summary(rows))
    print(report.PROPELLER_NOTE)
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


def problems(args, vehicle):
    from .paper.problems import all_problems

    if args.state_of_charge is not None:
        vehicle = _with_state_of_charge(vehicle, args.state_of_charge)
    if args.propeller_family:
        vehicle = vehicle.with_propeller_family(args.propeller_family)
    result = all_problems(vehicle, args.fmu, args.head_wind, args.speed)
    margins = {f"{case}_{part}_margin": margin for case, part, _, _, margin, _ in problems_layer.rating_rows(result)}
    conditions = {"state_of_charge": args.state_of_charge, "head_wind": args.head_wind, "speed": args.speed}
    notes = render.notes(vehicle, result, args.head_wind, args.speed)
    cannot = problems_layer.not_possible(result)
    units = {k: UNITS.get(k, "A" if k.endswith("_margin") else "1") for k, v in {**result, **margins}.items()
             if not isinstance(v, bool)}
    if args.json:
        bands = {}
        if args.uncertainty:
            from .design.uncertainty import band

            bands = {"uncertainty": band(vehicle, args.uncertainty, args.seed, args.head_wind)[0]}
        quantities = {k: render.json_value(v) for k, v in {**result, **margins}.items()}
        print(json.dumps({"vehicle": vehicle.name, "propeller_model": vehicle.propeller_model, **conditions,
                          "not_possible": cannot, **quantities, **bands,
                          "units": {**units, "head_wind": "m/s", "speed": "m/s", "state_of_charge": "1"},
                          "defaults": vehicle.defaults, "warnings": list(vehicle.warnings), "notes": notes}, indent=2))
    else:
        shown = {"state_of_charge": "", "head_wind": " m/s", "speed": " m/s"}
        print(vehicle.name + "".join(f", {k.replace('_', ' ')} {v:g}{shown[k]}" for k, v in conditions.items() if v))
        print(f"  propeller model: {vehicle.propeller_model}" + (", at each problem's own speed (in the FMU)"
                                                                  if vehicle.propeller_source else ""))
        for line in render.not_possible_lines(cannot):
            print(line)
        for k, v in result.items():
            if not isinstance(v, bool) and v is not None:
                print(f"  {k:32s} {'n/a' if v != v else f'{v:.5g}':>12s}  {UNITS.get(k, '')}")
        print("\n".join(render.rating_report(result)))
        for note in notes:
            print(f"NOTE: {note}")
        if args.uncertainty:
            from .design.uncertainty import band

            summary, _, drawn = band(vehicle, args.uncertainty, args.seed, args.head_wind)
            print("uncertainty band over the propeller constants (the FMU's answer is 'nominal'):")
            print(render.band_text(vehicle, summary, drawn, args.uncertainty))
    if args.csv:
        with open(args.csv, "w") as f:
            f.write("quantity,value,unit\n")
            f.writelines(f"{k},{'' if v is None else str(v).lower() if isinstance(v, bool) else repr(v)},"
                         f"{units.get(k, '')}\n" for k, v in {**result, **margins}.items())
        print(f"written: {args.csv}", file=sys.stderr)
    if args.plot:
        from .plots import vehicle_curves

        p4 = result if "max_distance" in result else None
        path = vehicle_curves(vehicle, Path(args.out) / "plots" / f"{vehicle.key}_curves.png", args.fmu, p4,
                              result["max_pitch_rad"] if p4 else None)
        print(f"written: {path}", file=sys.stderr)
    return 0


def mission(args, mission):
    from .planning.budget import budget_json, budget_table, write_csv
    from .planning.mission import run_mission

    result = run_mission(mission, args.fmu, args.step)
    flown = mission.vehicle.with_parameters(**mission.parameters)  # what the file leaves and the mission does not set
    notes = render.defaults_notes(flown)
    if args.json:
        print(json.dumps({**budget_json(result), "defaults": flown.defaults, "notes": notes}, indent=2))
    else:
        print(budget_table(result))
        for note in notes:
            print(f"NOTE: {note}")
    stem = Path(args.file).stem
    if args.csv:
        print(f"written: {write_csv(result, args.csv)}", file=sys.stderr)
    if args.plot:
        from .plots import mission_plot

        print(f"written: {mission_plot(result, Path(args.out) / 'plots' / f'mission_{stem}.png')}",
              file=sys.stderr)
    return 1 if (args.check and not result.feasible) else 0


def uncertainty(args, vehicle):
    from .design.uncertainty import band, held_out_spread, histogram_plot

    if args.state_of_charge is not None:
        vehicle = _with_state_of_charge(vehicle, args.state_of_charge)
    summary, draws, drawn = band(vehicle, args.samples, args.seed, args.head_wind)
    if args.json:
        spread = None if drawn else held_out_spread(vehicle)
        print(json.dumps({**summary, "vehicle": vehicle.name, "propeller_model": vehicle.propeller_model,
                          "samples": args.samples, "seed": args.seed,
                          "state_of_charge": args.state_of_charge, "head_wind": args.head_wind,
                          "ranges": {k: list(v) for k, v in drawn.items()},
                          **({"log_sigma": {"propeller.thrust_coefficient": spread[0],
                                            "propeller.power_coefficient": spread[1]}} if spread else {})}, indent=2))
    else:
        print(render.band_text(vehicle, summary, drawn, args.samples))
    if args.plot:
        path = histogram_plot(vehicle, draws, summary, Path(args.out) / "plots" / f"{vehicle.key}uncertainty.png")
        print(f"written: {path}", file=sys.stderr)
    return 0


def sweep(args, sweep):
    from .design.sweep import pareto_plot, run, summary_text, verify

    if args.problem4 and sweep.base.frontal_area_missing("--problem4"):
        raise ValueError(sweep.base.frontal_area_missing("--problem4", "the base vehicle "))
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


def calibrate(args, _):
    from .design import calibration, propellers as P

    reports = P.calibrate()
    database = P.database_report()
    print(calibration.text(reports))
    print(calibration.database_line(database))
    md, plot = calibration.write_report(reports, args.out)
    print(f"written: {md}, {plot}", file=sys.stderr)
    if args.write:
        print(f"written: {P.write_calibration(reports + [database])}")
        return 0
    problems, prediction, constant = P.calibration_check(reports + [database])
    print(f"the shipped calibration ({P.CALIBRATION.name}) is {'NOT ' if problems else ''}reproduced: C_T, C_P at the "
          f"data within {prediction:.2g} of the refit tolerance (sqrt(ftol) |r|), every constant within "
          f"{constant:.2g} of its standard error (docs/validation.md)")
    for problem in problems:
        print(f"  {problem}")
    return 1 if problems else 0


def propeller(args, _):
    from .readers import propeller_data as D

    if args.data is not None and args.family is not None:
        raise ValueError("give --diameter D --pitch H [--family F], or --data FILE")
    errors = None  # the model's mean held-out |error| of C_T, C_P in the calibration's speed band
    if args.data:
        values = D.table_parameters(D.read_static(args.data))
        label = f"measured {args.data}"
    else:
        if args.diameter is None or args.pitch is None:
            raise ValueError("--diameter and --pitch [in] are needed (or --data FILE)")
        model = args.family or D.DATABASE
        values = {**D.family_parameters(model), "propeller.diameter": args.diameter * D.INCH,
                  "propeller.pitch": args.pitch * D.INCH, "propeller.blade_count": args.blades}
        entry = D.read_calibration()[model]
        errors = (entry["held_out_thrust_error"], entry["held_out_power_error"])
        label = (f"{'the database model' if model == D.DATABASE else f'family {model}'}, {args.diameter:g} x "
                 f"{args.pitch:g} in, {args.blades} blades; held out "
                 f"({'whole families' if model == D.DATABASE else 'one propeller at a time'}), its mean |error| "
                 f"3000-6000 rpm: C_T {100 * errors[0]:.1f} %, C_P {100 * errors[1]:.1f} %")
    rows = [(n, float(ct), float(cp), bool(out)) for n, ct, cp, out in zip(args.rpm, *D.coefficients_at(values, args.rpm))]
    if args.json:
        band = (lambda ct, cp: {"band": {"propeller.thrust_coefficient": [ct * (1 - errors[0]), ct * (1 + errors[0])],
                                         "propeller.power_coefficient": [cp * (1 - errors[1]), cp * (1 + errors[1])]}}
                ) if errors else (lambda ct, cp: {})
        print(json.dumps([{"rpm": n, "propeller.thrust_coefficient": ct, "propeller.power_coefficient": cp,
                           **band(ct, cp)} for n, ct, cp, _ in rows], indent=2))
    else:
        print(label)
        print(f"  {'rpm':>8s} {'C_T':>10s} {'C_P':>10s}")
        for n, ct, cp, outside in rows:
            print(f"  {n:8.0f} {ct:10.5f} {cp:10.5f}" + ("  (outside the data)" if outside else ""))
    if args.plot and args.family:
        from .design.calibration import propeller_plot

        path = propeller_plot(args.family, args.diameter, args.pitch, args.blades, args.rpm,
                              Path(args.out) / "plots" / f"propeller_{args.family}_{args.diameter:g}x{args.pitch:g}.png")
        print(f"written: {path}", file=sys.stderr)
    return 0


def parameters(args, vehicle):
    from .fmu import model_name
    from .readers.vehicles import write_ssv

    if args.propeller_family:
        vehicle = vehicle.with_propeller_family(args.propeller_family)
    rotors = model_name(args.fmu) == "MulticopterRotors"
    if rotors and args.problem:
        raise ValueError(f"--problem {args.problem}: a problem flies MulticopterPropulsion's inputs (weight, trim, "
                         f"pitch); {Path(args.fmu).name} takes a duty cycle per rotor: leave --problem out")
    if args.problem in ("max_speed", "max_range") and vehicle.frontal_area_missing(f"--problem {args.problem}"):
        raise ValueError(vehicle.frontal_area_missing(f"--problem {args.problem}"))
    settings, inputs = {}, ({} if rotors else {"weight": vehicle.weight})
    notes = render.parameter_notes(vehicle, rotors)
    if args.problem:
        settings, inputs = problems_layer.flown(args.problem, vehicle.weight, _problem_pitch(args, vehicle), args.head_wind)
        notes.append(f"Problem {args.problem}'s settings and inputs: " + ", ".join(
            f"{k} = {render.shown(v)}" for k, v in {**settings, **inputs}.items()))
    elif not rotors:
        own = {k: interface.BY_NAME[k].start for k in {**problems_layer.HOVER, **problems_layer.THRUST}}
        notes.append("the FMU's own settings (" + ", ".join(f"{k} = {render.shown(v)}" for k, v in own.items())
                     + "), which no problem flies as they are: --problem " + "|".join(problems_layer.FLOWN)
                     + " gives the set each one flies")
    values = {**vehicle.host_parameters(), **(vehicle.rotor_parameters() if rotors else {}), **settings, **inputs}
    for note in notes:
        print(f"note: {note}", file=sys.stderr)
    if args.ssv:
        print(f"written: {write_ssv(vehicle, args.ssv, {**settings, **inputs}, rotors=rotors)}", file=sys.stderr)
    if args.json or not args.ssv:
        print(json.dumps(values, indent=2))
    return 0


def _problem_pitch(args, vehicle):
    """Problem 4's pitch through the FMU: theta_max for max_speed, the best pitch for max_range [rad]; 0 else."""
    from .paper.problems import forward_flight, max_load_and_pitch

    if args.problem == "max_speed":
        return max_load_and_pitch(vehicle, args.fmu)["max_pitch_rad"]
    if args.problem == "max_range":
        return math.radians(forward_flight(vehicle, args.fmu, head_wind=args.head_wind)["max_distance_pitch"])
    return 0.0


def system(args, _):
    from . import quadrotor
    from . import system as closed_loop

    result, messages = closed_loop.simulate(args.package, args.stop_time, args.step)
    if quadrotor.is_quadrotor(result):
        return _quadrotor(args, result, messages)
    summary = closed_loop.summary(result)
    if args.plot:
        print(f"written: {closed_loop.plot(result, args.plot)}", file=sys.stderr)
    if args.json:
        print(json.dumps({"summary": summary, "messages": messages}, indent=2))
        return 0
    print(f"{args.package}: {len(result)} communication points, every {args.step:g} s, to {result['time'][-1]:g} s")
    print(f"target altitude {summary['target_altitude']:g} m held from {summary['hold_start']:g} s to "
          f"{summary['hold_end']:g} s: settled within 0.5 m after {summary['settling_time']:.2f} s, then within "
          f"{summary['hold_error']:.3f} m; highest {summary['max_altitude']:.2f} m")
    print(f"landed at {summary['landed_at']:.2f} s; energy {summary['energy'] / 3600:.3f} Wh, charge drawn "
          f"{summary['charge_drawn'] / 3.6:.1f} mAh, state of charge at the end {summary['final_state_of_charge']:.4f}")
    for message in messages:
        print(message)
    return 0


def _quadrotor(args, result, messages):
    """The 6-DOF package's answer: its flight, and the checks against Problem 1 and ``mission``."""
    from . import quadrotor

    summary = quadrotor.summary(result)
    checks = quadrotor.checks(result, args.package, args.propulsion_fmu)
    if args.plot:
        print(f"written: {quadrotor.plot(result, args.plot)}", file=sys.stderr)
    if args.json:
        print(json.dumps({"summary": summary, "checks": checks, "messages": messages}, indent=2, default=float))
        return 0 if checks["hover"]["within"] else 1
    hover, energy = checks["hover"], checks["energy"]
    print(f"{args.package}: {len(result)} communication points, every {args.step:g} s, to {result['time'][-1]:g} s")
    print(f"took off at {summary['took_off_at']:.2f} s, highest {summary['max_altitude']:.2f} m, turned to "
          f"{math.degrees(summary['max_yaw']):.1f} deg; tracking error (flown against planned position, airborne) at "
          f"most {summary['max_tracking_error']:.3f} m, mean {summary['mean_tracking_error']:.3f} m")
    print(f"landed at {summary['landed_at']:.2f} s, {summary['landed_from_start']:.3f} m from the start; energy "
          f"{summary['energy'] / 3600:.3f} Wh, charge drawn {summary['charge_drawn'] / 3.6:.1f} mAh, state of charge "
          f"at the end {summary['final_state_of_charge']:.4f}")
    print(f"settled hover against Problem 1 (MulticopterPropulsion, the same vehicle): rotor speed "
          f"{hover['loop_speed']:.2f} rpm against {hover['problem1_speed']:.2f} rpm ({hover['speed_difference']:+.2e}), "
          f"battery current {hover['loop_current']:.4f} A against {hover['problem1_current']:.4f} A "
          f"({hover['current_difference']:+.2e}); allowed {quadrotor.HOVER_TOLERANCE['speed']:g} and "
          f"{quadrotor.HOVER_TOLERANCE['current']:g} -> {'match' if hover['within'] else 'MISMATCH'}")
    print(f"energy over the plan's {energy['mission_duration']:.1f} s: {energy['loop'] / 3600:.3f} Wh in the loop, "
          f"{energy['mission'] / 3600:.3f} Wh flown quasi-steadily by `mission` ({energy['difference']:+.1%}); by "
          "segment: " + ", ".join(f"{action} {d['loop'] / 3600:.3f} against {d['mission'] / 3600:.3f} Wh "
                                  f"({d['difference']:+.1%})" for action, d in energy["by_action"].items()))
    print("  (the loop flies what the quasi-steady plan does not: the accelerations at each leg's ends, which "
          "`mission` flies as hovers, the control effort, the body's drag in the climb, and on the legs the rotors' "
          "axial inflow V sin(theta) of the tilted discs, which momentum theory charges as a climb)")
    for message in messages:
        print(message)
    return 0 if hover["within"] else 1


def fit_area(args, vehicle):
    from .paper.problems import fit_frontal_area

    speed, relative = args.max_speed
    area = fit_frontal_area(vehicle, speed, args.fmu)
    # S ~ V_max^-2 ([1] eq. (37)): one figure fits S exactly, to twice the figure's relative rounding error
    print(f"vehicle.frontal_area = {area:.6g} +- {2 * relative * area:.2g}  # m2, fitted to V_max = {speed:g} m/s "
          f"(the error: V_max's rounding to its last digit, S ~ V_max^-2)")
    return 0


def flight_log(args, read):
    from . import campaign

    vehicle, log = read
    replayed = campaign.replay(log, vehicle, args.payload, args.fmu)
    report = replayed.report()
    if args.plot:
        from .plots import power_plot

        print(f"written: {power_plot(replayed, args.plot, f'{Path(args.log).name}: {vehicle.name}')}",
              file=sys.stderr)
    if args.json:
        print(json.dumps({"log": str(args.log), "vehicle": vehicle.key, "payload_kg": args.payload, **report},
                         indent=2))
        return 0
    print(f"{args.log}: {len(log.time)} rows over {report['duration_s']:.1f} s, motors on for "
          f"{report['motors_on_s']:.1f} s; {vehicle.name} with {args.payload:g} kg, through {Path(args.fmu).name}")
    print(f"  {'':32s}{'measured':>12s}{'predicted':>12s}{'error':>10s}")
    for label, key, unit in (("mean current over the log", "mean_current_A", "A"),
                             ("mean power, motors on", "mean_power_motors_on_W", "W"),
                             ("charge", "charge_mAh", "mAh"), ("energy", "energy_Wh", "Wh")):
        m, p = report[f"measured_{key}"], report[f"predicted_{key}"]
        print(f"  {label + ' [' + unit + ']':32s}{m:12.4g}{p:12.4g}{render.percent((p - m) / m if m else None):>10s}")
    print(f"  power RMS error {report['power_rms_error_W']:.1f} W")
    return 0


def flights(args, read):
    import csv

    from . import campaign

    vehicle, recordings = read
    results = campaign.fly_campaign(recordings, vehicle, args.fmu)
    rows = campaign.flight_rows(results)
    summary = campaign.error_summary(rows)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        with open(args.out, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        print(f"written: {args.out}", file=sys.stderr)
    if args.plot:
        from .plots import parity_plot

        print(f"written: {parity_plot(rows, args.plot, vehicle.name)}", file=sys.stderr)
    if args.json:
        print(json.dumps({"vehicle": vehicle.key, "fmu": str(args.fmu), "flights": rows, "summary": summary},
                         indent=2))
        return 0
    print(f"{args.directory}: {len(rows)} recordings replayed through {Path(args.fmu).name} with {vehicle.name}")
    print(render.summary_text(summary))
    print()
    print("mean energy error (predicted - measured) / measured, by payload and commanded speed (recordings):")
    print(campaign.error_table(rows))
    return 0


def fit_vehicle(args, read):
    import tomllib

    from . import logfit
    from .readers.campaign import flies
    from .readers.vehicles import load_vehicle, vehicle_from_dict

    vehicle, recordings = read
    extensions = logfit.EXTENSIONS + (("forward_inflow",) if args.forward_inflow else ())
    fitted, fit = logfit.fit_vehicle(vehicle, recordings, extensions=extensions)
    text = logfit.vehicle_toml(fitted, vehicle.path or Path(vehicle.key), fit)
    fitted = vehicle_from_dict(tomllib.loads(text), args.out)  # what the written file reads back as
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text)
    print(f"written: {args.out}", file=sys.stderr)
    print(f"{vehicle.name} fitted to {fit['rows']} rows of {args.logs} ({fit['motors_on_rows']} with the motors on, "
          f"{fit['cruise_rows']} cruise rows); power RMS error {fit['power_rms_W']:.1f} W")
    for name in fitted.fitted:
        var = interface.BY_NAME[name]
        before = vehicle.all_parameters()[name]
        shown = f"the {vehicle.propeller_model_name} model's" if name.startswith("propeller.") and before == 0 else \
            (f"{before:g}" if name in vehicle.parameters else f"{before:g}, the FMU's default")
        print(f"  {name:32s} {fitted.parameters[name]:10.6g} +- {fit['standard_errors'][name]:<8.2g}{var.unit_suffix:4s}"
              f"  (specifications: {shown}; {fitted.fitted[name]})")
    for name, why in fit["left"].items():
        print(f"  {name:32s} left at the specifications: {why}")
    flying = [r for r in recordings if flies(r.route)]
    for label, v in (("specifications", vehicle), ("calibrated", fitted)):
        errors = list(logfit.energy_errors(flying, v).values())
        print(f"  energy error of the {label:14s} vehicle on the {len(errors)} recordings it is fitted to: mean "
              f"|error| {100 * sum(map(abs, errors)) / len(errors):.1f} %, worst {render.percent(max(errors, key=abs))}")
    status = 0
    if args.cross_validate:
        cv = logfit.cross_validation(vehicle, recordings, extensions=extensions, start=fit["values"])
        print(render.cross_validation_text(cv))
        if not logfit.goal_met(cv):
            print(f"the cross-validated error misses the goal (mean |energy error| <= {100 * logfit.GOAL_MEAN:g} %, "
                  f"none above {100 * logfit.GOAL_WORST:g} %)")
            status = 1
    if args.check:
        shipped = load_vehicle(args.check)
        problems, energy, constant = logfit.fit_check(fitted, fit, shipped, recordings)
        print(f"the shipped calibrated vehicle ({Path(args.check).name}) is {'NOT ' if problems else ''}reproduced: "
              f"each flight's predicted energy within {energy:.2g} of the fit's tolerance (sqrt(T ftol) |r|), every "
              f"parameter within {constant:.2g} of its standard error (docs/validation.md)")
        for problem in problems:
            print(f"  {problem}")
        status = 1 if problems else status
    return status


