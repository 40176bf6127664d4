"""What ships beside each FMU, as the Reference FMUs and the FMI cross-check lay it out: ``<model>_README.md`` (what the
FMU computes, its interfaces, an example start-value set), a reference run ``<model>_ref.csv`` with its inputs
``<model>_in.csv`` and options ``<model>_ref.opt`` (start, stop, step, tolerance).

Each comes from the FMU's folder, ``fmu_src/<model>/``: its ``README.md`` (what it computes and its example, beside
the interfaces written here from its variable table) and its ``reference.toml`` (the run's times and the inputs held
over stretches, changed between them, so that a host that replays ``_in.csv`` must hand each input on at the
communication point it changes). The reference run is the FMU's own, through fmpy as Co-Simulation, at its start
values. ``make interop`` replays it in fmi-sim and OMSimulator and compares (``validation/dev/interop.py``).

Usage: python -m validation.delivery FMU [FMU ...]
"""
import csv
import tomllib
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

from fmu_build.folders import described, folder_of

from .fmu import input_signals, model_name


def reference(model):
    """The reference run of ``model`` (its folder's reference.toml): {"start_time", "stop_time", "step_size",
    "tolerance", "stretch": [{"at": time, input: value, ...}, ...]}."""
    with open(folder_of(model) / "reference.toml", "rb") as f:
        return tomllib.load(f)


def input_rows(model, run=None):
    """The inputs of ``model``'s reference run (``run``: its ``reference``, read when not given) at every communication
    point: a structured array (time, then the inputs of its first stretch)."""
    run = run or reference(model)
    names = [n for n in run["stretch"][0] if n != "at"]
    inputs = [v.name for v in described(model).variables if v.causality == "input"]
    where = folder_of(model) / "reference.toml"
    for k, stretch in enumerate(run["stretch"], 1):
        for name in stretch:
            if name != "at" and (name not in inputs or name not in names):
                raise ValueError(f"{where}: stretch {k}: {name!r} is " + (
                    f"no input of {model} (its inputs: {', '.join(inputs)})" if name not in inputs else
                    "not in the first stretch, which names every input _in.csv holds"))
    times = np.arange(run["start_time"], run["stop_time"] + run["step_size"] / 2, run["step_size"])
    rows = np.zeros(len(times), dtype=[("time", float)] + [(n, float) for n in names])
    rows["time"] = times
    for stretch in run["stretch"]:
        for name, value in stretch.items():
            if name != "at":
                rows[name][times >= stretch["at"]] = value
    return rows


def paths(fmu):
    """{kind: path} of the files beside ``fmu``: "in", "ref", "opt", "readme"."""
    fmu = Path(fmu)
    stem = model_name(fmu)
    return {"in": fmu.parent / f"{stem}_in.csv", "ref": fmu.parent / f"{stem}_ref.csv",
            "opt": fmu.parent / f"{stem}_ref.opt", "readme": fmu.parent / f"{stem}_README.md"}


def write(fmu):
    """Write the four files beside ``fmu``; their paths."""
    where = paths(fmu)
    model = model_name(fmu)
    run = reference(model)
    rows = input_rows(model, run)
    _write_csv(where["in"], rows.dtype.names, rows.tolist())
    where["opt"].write_text(f"StartTime,    {run['start_time']!r}\nStopTime,     {run['stop_time']!r}\n"
                            f"StepSize,     {run['step_size']!r}\nRelTol,       {run['tolerance']!r}\n")
    outputs = [v.name for v in described(model).variables if v.causality == "output"]
    result = simulate_fmu(str(fmu), start_time=run["start_time"], stop_time=run["stop_time"],
                          output_interval=run["step_size"], input=input_signals(fmu, rows), output=outputs,
                          fmi_type="CoSimulation")
    _write_csv(where["ref"], ("time", *outputs), [[float(r[n]) for n in ("time", *outputs)] for r in result])
    where["readme"].write_text(readme(fmu, run))
    return list(where.values())


def _write_csv(path, names, rows):
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(names)
        writer.writerows([[repr(float(x)) for x in row] for row in rows])  # repr: the doubles exactly


def readme(fmu, run):
    """<model>_README.md of an FMU: its folder's README.md (what it computes, its example start-value set) with its
    interfaces, inputs, outputs and parameters from its variable table, and its reference run ``run``."""
    md = read_model_description(str(fmu), validate=False)
    kinds = [k for k, present in (("Co-Simulation", md.coSimulation), ("Model Exchange", md.modelExchange))
             if present]
    names = _names(fmu)
    platforms = sorted({p.split("/")[1] for p in names if p.startswith("binaries/") and p.count("/") >= 2})
    where = paths(fmu)
    own = (folder_of(md.modelName) / "README.md").read_text()
    intro, _, sections = own.partition("\n## ")
    variables = described(md.modelName).variables
    inputs = [v for v in variables if v.causality == "input"]
    lines = [f"# {md.modelName}", "", md.description, "",
             f"FMI {md.fmiVersion}, {' and '.join(kinds)}; binaries for {', '.join(platforms) or 'none'}"
             + (", and the C sources" if any(p.startswith("sources/") for p in names) else "") + ".",
             "", intro.partition("\n")[2].strip(), "",
             "## Inputs", "", "| name | unit | start | range |", "|---|---|---|---|"]
    lines += [f"| `{v.name}` | {v.unit or '-'} | {_shown(v.start)} | {v.allowed() if v.type == 'Real' else '-'} |"
              for v in inputs]
    lines += ["", "## Outputs", "", "| name | unit | what |", "|---|---|---|"]
    lines += [f"| `{v.name}` | {v.unit or '-'} | {v.description} |" for v in variables if v.causality == "output"]
    lines += ["", f"Parameters: {sum(v.causality == 'parameter' for v in variables)}, every one with its unit and "
              "range in the modelDescription (docs/variables.md in the project).", ""]
    if sections:
        lines += ["## " + sections.strip(), ""]
    lines += ["## The reference run", "",
              f"`{where['ref'].name}` is this FMU's output every {run['step_size']:g} s from {run['start_time']:g} to "
              f"{run['stop_time']:g} s (`{where['opt'].name}`) as Co-Simulation at its start values, with the inputs of "
              f"`{where['in'].name}`: each held over a stretch and changed at a communication point. "
              "A host that replays them hands each row on before the step from its time; each row of the reference "
              "is recorded at the end of the step before it, before that row's inputs are handed on (as fmpy and "
              "fmi-sim record), so an input's change shows one row after it.", ""]
    return "\n".join(lines)


def _names(fmu):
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
