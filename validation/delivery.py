"""What ships beside each FMU, as the Reference FMUs and the FMI cross-check lay it out: ``README.md`` (what the FMU
computes, its interfaces, an example start-value set), a reference run ``<model>_ref.csv`` with its inputs
``<model>_in.csv`` and options ``<model>_ref.opt`` (start, stop, step, tolerance).

The reference run is the FMU's own, through fmpy as Co-Simulation: the vehicle of [1] Tables II-V at its start
values, in trim mode, its inputs held over stretches and changed between them (a heavier vehicle, a pitch, a
climb, a head wind, a descent), so that a host that replays ``_in.csv`` must hand each input on at the
communication point it changes. ``make interop`` replays it in fmi-sim and OMSimulator and compares
(``validation/dev/interop.py``).

Usage: python -m validation.delivery FMU [FMU ...]
"""
import csv
import json
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

from multicopter import interface, problems

from .fmu import input_signals

START, STOP, STEP = 0.0, 20.0, 0.5  # [s]
TOLERANCE = 1e-6  # the relative tolerance of a Model Exchange host's solver (the Co-Simulation FMU steps itself)
# (from time [s], the inputs from then on): held between the rows, every STEP in _in.csv
STRETCHES = ((0.0, {"weight": 14.7, "pitch": 0.0, "climb_rate": 0.0, "head_wind": 0.0}),
             (4.0, {"weight": 16.0}), (8.0, {"pitch": 0.3}), (12.0, {"climb_rate": 2.0, "head_wind": 3.0}),
             (16.0, {"climb_rate": -1.0, "pitch": 0.1}))
INPUTS = tuple(STRETCHES[0][1])


def input_rows():
    """The inputs at every communication point: a structured array (time, then INPUTS)."""
    times = np.arange(START, STOP + STEP / 2, STEP)
    rows = np.zeros(len(times), dtype=[("time", float)] + [(n, float) for n in INPUTS])
    rows["time"] = times
    for start, values in STRETCHES:
        for name, value in values.items():
            rows[name][times >= start] = value
    return rows


def paths(fmu):
    """{kind: path} of the files beside ``fmu``: "in", "ref", "opt", "readme"."""
    fmu = Path(fmu)
    stem = read_model_description(str(fmu), validate=False).coSimulation.modelIdentifier
    return {"in": fmu.parent / f"{stem}_in.csv", "ref": fmu.parent / f"{stem}_ref.csv",
            "opt": fmu.parent / f"{stem}_ref.opt", "readme": fmu.parent / "README.md"}


def write(fmu):
    """Write the four files beside ``fmu``; their paths."""
    where = paths(fmu)
    rows = input_rows()
    _write_csv(where["in"], rows.dtype.names, rows.tolist())
    where["opt"].write_text(f"StartTime,    {START!r}\nStopTime,     {STOP!r}\nStepSize,     {STEP!r}\n"
                            f"RelTol,       {TOLERANCE!r}\n")
    outputs = [v.name for v in interface.OUTPUTS]
    result = simulate_fmu(str(fmu), start_time=START, stop_time=STOP, output_interval=STEP,
                          input=input_signals(fmu, rows), output=outputs, fmi_type="CoSimulation")
    _write_csv(where["ref"], ("time", *outputs), [[float(r[n]) for n in ("time", *outputs)] for r in result])
    where["readme"].write_text(readme(fmu))
    return list(where.values())


def _write_csv(path, names, rows):
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(names)
        writer.writerows([[repr(float(x)) for x in row] for row in rows])  # repr: the doubles exactly


def readme(fmu):
    """README.md of an FMU: what it computes, its interfaces, its variables, an example start-value set."""
    md = read_model_description(str(fmu), validate=False)
    kinds = [k for k, present in (("Co-Simulation", md.coSimulation), ("Model Exchange", md.modelExchange))
             if present]
    names = _names(fmu)
    platforms = sorted({p.split("/")[1] for p in names if p.startswith("binaries/") and p.count("/") >= 2})
    where = paths(fmu)
    settings, inputs = problems.flown("hover", interface.BY_NAME["weight"].start)
    example = {**settings, **inputs}
    lines = [f"# {md.modelName}", "", md.description, "",
             f"FMI {md.fmiVersion}, {' and '.join(kinds)}; binaries for {', '.join(platforms) or 'none'}"
             + (", and the C sources" if any(p.startswith("sources/") for p in names) else "") + ".",
             "", "It answers, from the manufacturer specs of propeller, motor, ESC and battery (every one a parameter), "
             "the propulsion chain's operating point at the inputs: in trim mode the duty cycle that holds steady "
             "level flight at `pitch` with `weight` (Problems 1 and 4 of [1]), in throttle mode the chain at "
             "`throttle` (Problems 2 and 3); the battery's charge integrates over the steps, and "
             "`remaining_endurance` is [1] eq. (22) at the present current.", "",
             "## Inputs", "", "| name | unit | start | range |", "|---|---|---|---|"]
    lines += [f"| `{v.name}` | {v.unit or '-'} | {_shown(v.start)} | {v.allowed() if v.type == 'Real' else '-'} |"
              for v in interface.INPUTS]
    lines += ["", "## Outputs", "", "| name | unit | what |", "|---|---|---|"]
    lines += [f"| `{v.name}` | {v.unit or '-'} | {v.description} |" for v in interface.OUTPUTS]
    lines += ["", f"Parameters: {len(interface.PARAMETERS)}, every one with its unit and range in the "
              "modelDescription (docs/variables.md in the project).", "",
              "## An example start-value set", "",
              "Problem 1's hover of the vehicle of [1] Tables II-V (the parameters' start values): "
              "`multicopter parameters table2 --problem hover` gives it with every parameter.", "", "```json",
              json.dumps(example, indent=2), "```", "",
              "## The reference run", "",
              f"`{where['ref'].name}` is this FMU's output every {STEP:g} s from {START:g} to {STOP:g} s "
              f"(`{where['opt'].name}`) as Co-Simulation at its start values, with the inputs of "
              f"`{where['in'].name}`: each held over a stretch and changed at a communication point. "
              "A host that replays them hands each row on before the step from its time; each row of the reference "
              "is recorded at the end of the step before it, before that row's inputs are handed on (as fmpy and "
              "fmi-sim record), so an input's change shows one row after it.", ""]
    return "\n".join(lines)


def _names(fmu):
    import zipfile

    with zipfile.ZipFile(fmu) as z:
        return z.namelist()


def _shown(value):
    return str(value).lower() if isinstance(value, bool) else f"{value:g}"


if __name__ == "__main__":
    import argparse

    cli = argparse.ArgumentParser(prog="python -m validation.delivery",
                                  description="Write README.md, the reference run and its inputs and options beside "
                                              "each FMU.")
    cli.add_argument("fmu", nargs="+", help="the FMUs (FMI 2 or FMI 3, Co-Simulation)")
    for fmu in cli.parse_args().fmu:
        for path in write(fmu):
            print(path)
    from .fmu import leave

    leave(0)  # past the pythonfmu FMU's teardown (validation/fmu.py, leave)
