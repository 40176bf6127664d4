"""``make interop``: every FMU in fmi-sim, an independent Rust FMI importer, against fmpy.

fmi-sim (crates.io, version 0.7.0) loads an FMU's library without Python: the
pythonfmu FMU through tools/with-fmu-python, the native FMUs as they are, with no
launcher, no preload and an empty environment. The same inputs are run in
fmi-sim and in fmpy, 0 to 20 s, and every output column is compared: the pythonfmu
FMU as Co-Simulation; the FMI 2 and the FMI 3 native FMU as Co-Simulation and as
Model Exchange (both importers' forward Euler at the same step: fmi-sim has no
other solver). (fmi-sim 0.7.0 does not implement its --initial-fmu-state-file and
writes nothing for --final-fmu-state-file, so saved states are tested with
fmpy only. Its FMI 3 reader, fmi-schema 0.8.0, refuses the standard's ``unit``
attribute and spells BaseUnit's A and K as a and k: it is given a copy of the FMI 3
FMU without its units, which no simulation uses.)

The closed-loop SSP package (``validation/systems/altitude_hold.ssp``) runs in OMSimulator as well (found as
$OMSIMULATOR or on PATH; skipped, saying so, without it): its altitude and charge drawn against ``validation
system``'s, to OMS_TOLERANCE.

Usage: python -m validation.dev.interop [--fmu FMU] [--native FMU] [--fmi3 FMU] [--fmi-sim PATH] [--ssp PACKAGE]
       [--omsimulator PATH]

One piece: ``make interop`` from its hosts' command lines to the comparisons, every foreign host in one place.
"""
import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from ..fmu import DEFAULT_FMU, DEFAULT_NATIVE, ROOT, PropulsionFmu, model_name

DEFAULT_FMI3 = ROOT / "build" / "fmi3" / "MulticopterPropulsion.fmu"

LAUNCHER = ROOT / "tools" / "with-fmu-python"
SETTINGS = {"weight": 16.0, "pitch": 0.3, "esc.loaded_supply": False, "trim": True,
            "battery.capacity": 120.0, "battery.discharge_curve": True}
# the reserve is reached at about 18.5 s: a flag changes on the way (a state event in Model Exchange)
STOP, INTERVAL = 20.0, 0.5  # [s]
# [s]: Model Exchange, in both importers: each one's forward Euler steps from one output point to the next (fmpy's
# simulate_fmu takes no smaller step_size for its Euler, seen in its calls; fmi-sim's results are the same to the bit)
EULER_STEP = INTERVAL
INTERFACES = {"co-simulation": "Co-Simulation", "model-exchange": "Model Exchange"}  # fmi-sim's commands
TOLERANCE = 1e-12  # relative: CSV round trips of doubles are exact; this allows for a last-digit print
# The rotor-level FMU: four rotors spun up from rest at different duty cycles, one in a climb's inflow, on the small
# pack on its discharge curve: the reserve is reached at about 18 s, as above
ROTOR_SETTINGS = {"rotor[1].throttle": 0.6, "rotor[2].throttle": 0.5, "rotor[3].throttle": 0.6, "rotor[4].throttle": 0.7,
                  "rotor[1].axial_speed": 2.0, "battery.capacity": 120.0, "battery.discharge_curve": True}
ROTOR_EULER_STEP = 0.01  # [s]: Model Exchange, the rotors' output interval too: a ninth of their time constant (90 ms)


def fmi_sim(executable, fmu, out_csv, start, stop, launcher, settings=SETTINGS, interface="co-simulation",
            input_file=None, interval=INTERVAL, euler_step=EULER_STEP):
    """Run fmi-sim, through the launcher or in an empty environment; returns the CompletedProcess."""
    args = [str(executable), "-q", "--model", str(fmu), *(["-i", str(input_file)] if input_file else []), "-o",
            str(out_csv), interface, "-s", repr(start), "-f", repr(stop), "--output-interval", repr(interval)]
    if interface == "model-exchange":
        args += ["--step", repr(euler_step)]
    for name, value in settings.items():
        text = str(value).lower() if isinstance(value, bool) else repr(value)
        args += ["--init-values", f"{name}={text}"]
    if launcher:
        return subprocess.run([str(LAUNCHER), "--python", sys.executable, *args], capture_output=True, text=True,
                              timeout=600)
    return subprocess.run(args, capture_output=True, text=True, timeout=600, env={})


def read_csv(path):
    """{column: [values]} of a CSV written by fmi-sim (booleans as 0/1); at a time it wrote twice (an
    event), the row after the event."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    rows = list({r["time"]: r for r in rows}.values())
    return {k.strip('"'): [1.0 if v == "true" else 0.0 if v == "false" else float(v) for v in
                           (r[k] for r in rows)] for k in rows[0]}


def readable_by_fmi_sim(fmu, folder):
    """The FMU as fmi-sim 0.7.0 can read it: an FMI 3 FMU without its units (see the module's notes)."""
    with zipfile.ZipFile(fmu) as z:
        entries = {name: z.read(name) for name in z.namelist()}
    md = entries["modelDescription.xml"].decode()
    if 'fmiVersion="3.0"' not in md:
        return fmu
    md = re.sub(r"\s*<UnitDefinitions>.*?</UnitDefinitions>", "", md, flags=re.S)
    entries["modelDescription.xml"] = re.sub(r' unit="[^"]*"', "", md).encode()
    copy = Path(folder) / Path(fmu).name
    with zipfile.ZipFile(copy, "w") as z:
        for name, data in entries.items():
            z.writestr(name, data)
    return copy


def fmpy_simulate(fmu, names, interface, settings=SETTINGS, euler_step=EULER_STEP, interval=INTERVAL):
    """The same run through fmpy's simulate_fmu: {column: [values]} at the same times (after each event)."""
    import fmpy

    options = dict(solver="Euler", step_size=euler_step) if interface == "model-exchange" else {}
    result = fmpy.simulate_fmu(str(fmu), fmi_type="ModelExchange" if interface == "model-exchange" else
                               "CoSimulation", start_values=settings, stop_time=STOP, output_interval=interval,
                               output=names, **options)
    rows = list({float(r["time"]): r for r in result}.values())
    return {k: [float(r[k]) for r in rows] for k in ["time", *names]}


def fmpy_run(fmu, names):
    """The same run through fmpy (``PropulsionFmu.fly``): {column: [values]} at the same times.

    Not fmpy's ``simulate_fmu``: in one process with the pythonfmu FMU's other instances, its instance's
    teardown made the process abort at exit now and then ("corrupted double-linked list", pythonfmu 0.7)."""
    with PropulsionFmu(SETTINGS, fmu) as p:
        records, _ = p.fly(STOP, INTERVAL)
    return {k: [float(r[k]) for r in records] for k in ["time", *names]}


def compare(a, b):
    """[(column, largest relative difference)] over the columns both runs have."""
    result = []
    for name in a:
        if name not in b or len(a[name]) != len(b[name]):
            result.append((name, math.inf))
            continue
        worst = max((abs(x - y) / max(abs(x), abs(y), 1e-300) if x != y else 0.0)
                    for x, y in zip(a[name], b[name]))
        result.append((name, worst))
    return result


def run(fmu, executable, launcher=True, interface="co-simulation", label=None, settings=SETTINGS,
        euler_step=EULER_STEP, interval=INTERVAL):
    """Run the comparison for one FMU as one interface; (report text, True when every column matches)."""
    with tempfile.TemporaryDirectory(prefix="interop_") as tmp:
        out = Path(tmp) / "fmi-sim.csv"
        done = fmi_sim(executable, readable_by_fmi_sim(fmu, tmp), out, 0.0, STOP, launcher, settings, interface,
                       interval=interval, euler_step=euler_step)
        if done.returncode != 0:
            return f"fmi-sim failed ({done.returncode}):\n{done.stderr[-3000:]}", False
        theirs = read_csv(out)
    names = [k for k in theirs if k != "time"]
    ours = fmpy_run(fmu, names) if launcher else fmpy_simulate(fmu, names, interface, settings, euler_step, interval)
    diffs = compare(theirs, ours)
    worst = max(d for _, d in diffs)
    ok = worst <= TOLERANCE
    how = "pythonfmu FMU, through tools/with-fmu-python" if launcher else \
        f"{label}, no launcher, no preload, an empty environment"
    solver = f", forward Euler at {euler_step:g} s in both" if interface == "model-exchange" else ""
    lines = [f"fmi-sim 0.7.0 vs fmpy, {how}, {INTERFACES[interface]}{solver}:",
             f"{len(theirs['time'])} output points, 0 to {STOP:g} s every {interval:g} s,",
             f"inputs {settings}",
             f"{'column':22s} {'fmi-sim at 20 s':>22s} {'fmpy at 20 s':>22s} {'max rel. diff':>14s}"]
    shown = diffs if len(diffs) <= 40 else [(n, d) for n, d in diffs if not n.startswith("rotor[") or
                                            n.startswith(("rotor[1].", "rotor[2]."))]
    lines += [f"{name:22s} {theirs[name][-1]:22.17g} {ours[name][-1]:22.17g} {d:14.3g}" for name, d in shown]
    if len(shown) < len(diffs):
        lines.append(f"(rotor[3] ... rotor[8]: {len(diffs) - len(shown)} columns more, compared alike)")
    rose = [t for t, flag in zip(ours["time"], ours["reserve_reached"]) if flag]
    lines.append(f"reserve_reached rises at t = {rose[0]:g} s in both" if rose and
                 theirs["reserve_reached"] == ours["reserve_reached"] else "reserve_reached differs")
    lines.append(f"{len(diffs)} columns: largest relative difference {worst:.3g} -> {'match' if ok else 'MISMATCH'}")
    return "\n".join(lines), ok


HANDED = "measured/table2_mas10x5"  # a vehicle with a measured propeller: the FMU's table, not eq. (6)
HANDED_TOLERANCE = 1e-9  # relative: the host's hover current against the harness's Problem 1


def handed_over(fmu, executable, launcher):
    """A vehicle handed to fmi-sim as `python -m validation parameters VEHICLE --json` prints it, with Problem 1's
    setting: its battery current at t = 0 against `problems`' hover current; (report line, True when equal)."""
    from multicopter.problems import flown

    from ..paper.fmu_problems import hover
    from ..readers.vehicles import VEHICLES, load_vehicle

    vehicle = load_vehicle(VEHICLES / f"{HANDED}.toml")
    settings, inputs = flown("hover", vehicle.weight)
    values = {**vehicle.all_parameters(), **settings, **inputs}
    with tempfile.TemporaryDirectory(prefix="interop_") as tmp:
        out = Path(tmp) / "handed.csv"
        done = fmi_sim(executable, fmu, out, 0.0, INTERVAL, launcher, values)
        if done.returncode != 0:
            return f"fmi-sim failed on the handed-over vehicle ({done.returncode}):\n{done.stderr[-3000:]}", False
        theirs = read_csv(out)["battery_current"][0]
    ours = hover(vehicle, fmu)["hover_battery_current"]
    difference = abs(theirs - ours) / abs(ours)
    ok = difference <= HANDED_TOLERANCE
    return (f"{HANDED} handed over as its {len(values)} start values: battery current {theirs:.12g} A in fmi-sim, "
            f"problems' hover current {ours:.12g} A: relative difference {difference:.3g} -> "
            f"{'match' if ok else 'MISMATCH'}"), ok


# The reference runs shipped beside each FMU (validation/delivery.py) replayed in fmi-sim and OMSimulator. fmi-sim
# reads _in.csv as the FMI cross-check does: each row handed on before the step from its time, the same doubles:
# held to TOLERANCE. OMSimulator prints 12 significant digits (held to OMS_DIGITS) and records a communication point
# after it has handed that point's inputs on, where fmpy (which wrote the reference) and fmi-sim record it before:
# at the rows where an input changes, the outputs that follow the inputs at once differ, so there only the FMU's
# states (the propulsion's charge_drawn and distance, the rotors' speeds and charge_drawn) are compared.
OMS_DIGITS = 1e-10  # relative: 12 significant digits printed


def reference_replays(fmu, fmi_sim_path, omsimulator_path, launcher):
    """The FMU's reference run (``delivery.write``'s files beside it) replayed in fmi-sim and OMSimulator:
    (report lines, True when both match)."""
    from fmu_build.folders import described

    from .. import delivery

    where = delivery.paths(fmu)
    model = model_name(fmu)
    run = delivery.reference(model)
    start, stop, step = run["start_time"], run["stop_time"], run["step_size"]
    if not where["ref"].is_file():
        return [f"{Path(fmu)}: no {where['ref'].name} beside it (make validate writes it)"], False
    ref, inputs = read_csv(where["ref"]), read_csv(where["in"])
    changes = {t for k, t in enumerate(inputs["time"][1:], 1)
               if any(inputs[n][k] != inputs[n][k - 1] for n in inputs if n != "time")}
    lines, ok = [], True
    with tempfile.TemporaryDirectory(prefix="interop_ref_") as tmp:
        out = Path(tmp) / "fmi-sim.csv"
        done = fmi_sim(fmi_sim_path, readable_by_fmi_sim(fmu, tmp), out, start, stop, launcher, {},
                       input_file=where["in"], interval=step)
        # fmi-sim 0.7.0 given an input file aborts at its exit with the pythonfmu FMU, after writing every row:
        # pythonfmu 0.7's teardown (validation/fmu.py, leave). The rows are compared, and the abort said.
        aborted = launcher and done.returncode == -6 and out.is_file()
        if done.returncode != 0 and not aborted:
            lines.append(f"fmi-sim failed on {where['in'].name} ({done.returncode}):\n{done.stderr[-2000:]}")
            ok = False
        else:
            worst = max(d for _, d in compare(ref, read_csv(out)))
            ok &= worst <= TOLERANCE
            lines.append(f"{where['ref'].name} replayed in fmi-sim from {where['in'].name}: largest relative "
                         f"difference {worst:.3g} (allowed {TOLERANCE:g}) -> {'match' if worst <= TOLERANCE else 'MISMATCH'}"
                         + ("; fmi-sim aborted at its exit after writing every row (pythonfmu 0.7's teardown)"
                            if aborted else ""))
        if not omsimulator_path:
            lines.append("OMSimulator: skipped, not found (set OMSIMULATOR or put OMSimulator on PATH)")
            return lines, ok
        result = Path(tmp) / "oms.csv"
        script = Path(tmp) / "replay.lua"
        script.write_text("\n".join([
            'oms_setCommandLineOption("--mode=cs")', f'oms_setTempDirectory("{tmp}/oms")', 'oms_newModel("m")',
            'oms_addSystem("m.root", oms_system_wc)', f'oms_addSubModel("m.root.fmu", "{Path(fmu).resolve()}")',
            f'oms_addSubModel("m.root.input", "{where["in"].resolve()}")',
            *(f'oms_addConnection("m.root.input.{n}", "m.root.fmu.{n}")' for n in inputs if n != "time"),
            f'oms_setResultFile("m", "{result}")', f'oms_setStartTime("m", {start!r})',
            f'oms_setStopTime("m", {stop!r})', f'oms_setFixedStepSize("m.root", {step!r})',
            f'oms_setLoggingInterval("m", {step!r})', 'oms_instantiate("m")', 'oms_initialize("m")',
            'oms_simulate("m")', 'oms_terminate("m")', 'oms_delete("m")', ""]))
        command = [str(omsimulator_path), str(script)]
        done = subprocess.run([str(LAUNCHER), "--python", sys.executable, *command] if launcher else command,
                              capture_output=True, text=True, timeout=600, cwd=tmp)
        if done.returncode != 0 or not result.is_file():
            lines.append(f"OMSimulator failed on {where['in'].name} ({done.returncode}):\n"
                         f"{(done.stdout + done.stderr)[-2000:]}")
            return lines, False
        theirs = {k.removeprefix("m.root.fmu."): v for k, v in read_csv(result).items()}
    kept = [k for k, t in enumerate(ref["time"]) if t not in changes]
    states = {state for state, _ in described(model).states}
    worst = max(d for name, d in compare({n: ([ref[n][k] for k in kept] if n not in states else ref[n])
                                          for n in ref},
                                         {n: ([theirs[n][k] for k in kept] if n not in states else theirs[n])
                                          for n in ref if n in theirs}))
    ok &= worst <= OMS_DIGITS
    lines.append(f"{where['ref'].name} replayed in OMSimulator: largest relative difference {worst:.3g} (allowed "
                 f"{OMS_DIGITS:g}; the outputs at the {len(changes)} input changes, which it records after handing "
                 f"them on, left out) -> {'match' if worst <= OMS_DIGITS else 'MISMATCH'}")
    return lines, ok


# OMSimulator's fixed-step master is its own: it finds a loop through the three FMUs (it reads no output dependencies)
# and solves each communication point's exchange its own way, where `validation system` hands each output on in the
# order the FMUs' dependencies allow; both step every FMU at the package's 0.01 s. Seen on the shipped package: the
# altitude 6.7 mm apart at most (while the climb starts), the charge drawn over 70 s 1.3e-4 of itself. Held to three
# times that.
OMS_TOLERANCE = {"altitude": 0.02, "charge_drawn": 4e-4}  # [m] absolute; relative


AS_IS = "run with nothing set: to its DefaultExperiment's {:g} s, no warning"  # what _oms checks


def _oms(package, executable):
    """The package in OMSimulator and in `validation system`: (ours, {column: their values at our times}), or (None,
    why not as a report line and whether that passes)."""
    import numpy as np

    from ..ssp.master import simulate

    if not executable or not Path(executable).is_file():
        return None, (("OMSimulator: skipped, not found (set OMSIMULATOR or put OMSimulator on PATH; "
                       "docs/development.md)"), True)
    prefix = f"{column_prefix(package)}."
    with tempfile.TemporaryDirectory(prefix="interop_oms_") as tmp:
        # as a user runs it: imported and simulated with nothing set, its experiment (stop time, result file) its own
        script = Path(tmp) / "run.lua"
        script.write_text(f'oms_setTempDirectory("{tmp}")\nmodel = oms_importFile("{Path(package).resolve()}")\n'
                          "oms_instantiate(model)\noms_initialize(model)\noms_simulate(model)\noms_terminate(model)\n"
                          "oms_delete(model)\n")
        out = Path(tmp) / f"{prefix.split('.')[0]}_res.csv"  # the package's resultFile
        ours, _ = simulate(package)
        done = subprocess.run([str(executable), str(script)], capture_output=True, text=True, timeout=600, cwd=tmp)
        said = [line for line in (done.stdout + done.stderr).splitlines() if line.startswith(("warning", "error"))]
        if done.returncode != 0 or not out.is_file() or said:
            return None, (f"OMSimulator failed on {package} ({done.returncode}"
                          + (f", said: {'; '.join(said)}" if said else "")
                          + f"):\n{(done.stdout + done.stderr)[-3000:]}", False)
        theirs = read_csv(out)
        if abs(theirs["time"][-1] - ours["time"][-1]) > 1e-9 * ours["time"][-1]:
            return None, (f"OMSimulator ran {package} to {theirs['time'][-1]:g} s, not to its DefaultExperiment's "
                          f"{ours['time'][-1]:g} s", False)
    time = np.array(theirs["time"])
    return ours, {name: np.interp(ours["time"], time, theirs[prefix + name]) for name in ours.dtype.names
                  if prefix + name in theirs}


def omsimulator(package, executable):
    """The SSP package in OMSimulator against `validation system`: (report line, True when within OMS_TOLERANCE)."""
    import numpy as np

    ours, theirs = _oms(package, executable)
    if ours is None:
        return theirs
    altitude, charge = theirs["vertical.altitude"], theirs["propulsion.charge_drawn"]
    apart = float(np.max(np.abs(altitude - ours["vertical.altitude"])))
    drawn = abs(charge[-1] - ours["propulsion.charge_drawn"][-1]) / ours["propulsion.charge_drawn"][-1]
    ok = bool(apart <= OMS_TOLERANCE["altitude"] and drawn <= OMS_TOLERANCE["charge_drawn"])
    return (f"{Path(package).name} in OMSimulator ({AS_IS.format(ours['time'][-1])}) against `validation system`: "
            f"altitude at most {apart:.3g} m apart "
            f"(allowed {OMS_TOLERANCE['altitude']:g} m), charge drawn {charge[-1] / 3.6:.1f} mAh against "
            f"{ours['propulsion.charge_drawn'][-1] / 3.6:.1f} mAh: {drawn:.2g} of itself (allowed "
            f"{OMS_TOLERANCE['charge_drawn']:g}) -> {'match' if ok else 'MISMATCH'}"), ok


# The 6-DOF package in OMSimulator: its master, as above, its own; every FMU stepped at the package's 0.01 s. Seen on
# the shipped package: the flown positions 8.1 mm apart at most (3-D distance, at the same times), the charge drawn
# over 80 s 1.3e-4 of itself. Held to three times that.
QUAD_TOLERANCE = {"track": 0.025, "charge_drawn": 4e-4}  # [m] absolute; relative


def omsimulator_quadrotor(package, executable):
    """quadrotor.ssp in OMSimulator against `validation system`: its track and charge drawn, (line, True within
    QUAD_TOLERANCE)."""
    import numpy as np

    ours, theirs = _oms(package, executable)
    if ours is None:
        return theirs
    axes = [f"rigid_body.{n}" for n in ("x", "y", "altitude")]
    apart = float(np.max(np.linalg.norm([theirs[a] - ours[a] for a in axes], axis=0)))
    charge, mine = theirs["rotors.charge_drawn"][-1], ours["rotors.charge_drawn"][-1]
    drawn = abs(charge - mine) / mine
    ok = bool(apart <= QUAD_TOLERANCE["track"] and drawn <= QUAD_TOLERANCE["charge_drawn"])
    return (f"{Path(package).name} in OMSimulator ({AS_IS.format(ours['time'][-1])}) against `validation system`: "
            f"the track at most {apart:.3g} m apart "
            f"(allowed {QUAD_TOLERANCE['track']:g} m), charge drawn {charge / 3.6:.1f} mAh against {mine / 3.6:.1f} "
            f"mAh: {drawn:.2g} of itself (allowed {QUAD_TOLERANCE['charge_drawn']:g}) -> "
            f"{'match' if ok else 'MISMATCH'}"), ok


def column_prefix(package):
    """OMSimulator's prefix of a package's columns: the model and its root system, both named for the system."""
    from fmpy.ssp.ssd import read_ssd

    name = read_ssd(str(package)).system.name
    return f"{name}.{name}"


def rotor_runs(rotors, rotors3, executable):
    """The rotor-level FMU, FMI 2 and FMI 3, as Co-Simulation and Model Exchange, in fmi-sim against fmpy: (text,
    True when all match)."""
    parts = [run(path, executable, launcher=False, interface=interface, label=label, settings=ROTOR_SETTINGS,
                 euler_step=ROTOR_EULER_STEP, interval=ROTOR_EULER_STEP if interface == "model-exchange" else INTERVAL)
             for path, label in ((rotors, "rotor-level FMI 2 FMU"), (rotors3, "rotor-level FMI 3 FMU"))
             for interface in INTERFACES]
    return "\n\n".join(text for text, _ in parts), all(ok for _, ok in parts)


def every(fmu, native, fmi3, executable):
    """Every FMU's comparisons, as each interface it has, and the handed-over vehicle in the FMI 2 ones, as one
    text; True when all match."""
    parts = [run(fmu, executable, launcher=True), handed_over(fmu, executable, launcher=True),
             run(native, executable, launcher=False, label="native FMI 2 FMU"),
             run(native, executable, launcher=False, interface="model-exchange", label="native FMI 2 FMU"),
             handed_over(native, executable, launcher=False),
             run(fmi3, executable, launcher=False, label="native FMI 3 FMU"),
             run(fmi3, executable, launcher=False, interface="model-exchange", label="native FMI 3 FMU")]
    return "\n\n".join(text for text, _ in parts), all(ok for _, ok in parts)


def main(argv=None):
    from .readme import fenced, stale

    parser = argparse.ArgumentParser(prog="python -m validation.dev.interop", description=__doc__.split("\n")[0])
    parser.add_argument("--fmu", default=str(DEFAULT_FMU), help="the pythonfmu FMU (default: %(default)s)")
    parser.add_argument("--native", default=str(DEFAULT_NATIVE), help="the native FMU (default: %(default)s)")
    parser.add_argument("--fmi3", default=str(DEFAULT_FMI3), help="the FMI 3 FMU (default: %(default)s)")
    parser.add_argument("--fmi-sim", default=os.environ.get("FMI_SIM") or shutil.which("fmi-sim") or "fmi-sim",
                        help="the fmi-sim executable (default: $FMI_SIM, else fmi-sim on PATH)")
    parser.add_argument("--ssp", default=str(ROOT / "validation" / "systems" / "altitude_hold.ssp"),
                        help="the SSP package to run in OMSimulator (default: %(default)s)")
    parser.add_argument("--rotors", default=str(ROOT / "build" / "native" / "MulticopterRotors.fmu"),
                        help="the rotor-level FMU, FMI 2 (default: %(default)s)")
    parser.add_argument("--rotors3", default=str(ROOT / "build" / "fmi3" / "MulticopterRotors.fmu"),
                        help="the rotor-level FMU, FMI 3 (default: %(default)s)")
    parser.add_argument("--quadrotor", default=str(ROOT / "validation" / "systems" / "quadrotor.ssp"),
                        help="the 6-DOF SSP package to run in OMSimulator (default: %(default)s)")
    parser.add_argument("--omsimulator", default=os.environ.get("OMSIMULATOR") or shutil.which("OMSimulator"),
                        help="the OMSimulator executable (default: $OMSIMULATOR, else OMSimulator on PATH)")
    args = parser.parse_args(argv)
    text, ok = every(args.fmu, args.native, args.fmi3, args.fmi_sim)
    print(text)
    rotors_text, rotors_ok = rotor_runs(args.rotors, args.rotors3, args.fmi_sim)  # beside the README's block
    print("\n" + rotors_text)
    ok &= rotors_ok
    system_text, system_ok = omsimulator(args.ssp, args.omsimulator)  # not in the README's block: it may be skipped
    print("\n" + system_text)
    quad_text, quad_ok = omsimulator_quadrotor(args.quadrotor, args.omsimulator)
    print("\n" + quad_text)
    system_ok &= quad_ok
    for fmu, launcher in ((args.fmu, True), (args.native, False), (args.fmi3, False), (args.rotors, False),
                          (args.rotors3, False)):
        lines, replayed = reference_replays(fmu, args.fmi_sim, args.omsimulator, launcher)
        print("\n".join(lines))
        system_ok &= replayed
    shown = stale({"interop": fenced(text)})
    if shown:
        print(shown, file=sys.stderr)
    return 0 if ok and system_ok and not shown else 1


if __name__ == "__main__":
    from ..fmu import leave

    leave(main())
