"""The project's layers point one way (docs/development.md, "Layers"): every module's imports, those inside
functions included, go to its own layer or a lower one, and neither modules nor folders import each other in a
circle; every module is placed in a layer by name; and each C file of fmu_src includes only what its folder may."""
import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# Lowest first: a module may import its own layer and the ones before it. A module is placed by its name, or by
# "PACKAGE.*" (the package and every module in it); a module placed nowhere fails the test until it is.
LAYERS = (
    ("model", ("multicopter.*",)),
    ("each FMU's folder: its variables, the pythonfmu slave", ("MulticopterPropulsion.*", "MulticopterRotors.*",
                                                               "fmu_examples.*")),
    ("FMU builders", ("fmu_build.*",)),
    ("FMU driver and the native batch", ("validation.fmu", "validation.backend", "validation.batch")),
    ("readers and shared helpers", ("validation.readers.*", "validation.units", "validation.tables",
                                    "validation.fitting")),
    ("SSP packages: writing and running them", ("validation.ssp.*",)),
    ("problems through the FMU", ("validation.paper.*",)),
    ("tools: planning, design, flights, the closed-loop examples", ("validation.planning.*", "validation.design.*",
                                                                    "validation.log_inputs", "validation.replay",
                                                                    "validation.logfit", "validation.closed_loop.*",
                                                                    "validation.plots", "validation.delivery")),
    ("command line and developer tools", ("validation", "validation.__main__", "validation.commands",
                                          "validation.render", "validation.dev.*")),
)
SOURCES = {**{name: ROOT / "fmu_src" / name for name in ("multicopter", "MulticopterPropulsion", "MulticopterRotors",
                                                          "fmu_examples", "fmu_build")},
           "validation": ROOT / "validation"}


def modules():
    """{module name: path} of every module of the project (the tests aside)."""
    found = {}
    for package, folder in SOURCES.items():
        for path in folder.rglob("*.py"):
            parts = [package, *path.relative_to(folder).with_suffix("").parts]
            found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def placed(module):
    """The index in LAYERS of the layer that places ``module``, or None."""
    for k, (_, entries) in enumerate(LAYERS):
        for entry in entries:
            package = entry.removesuffix(".*")
            if module == entry or (entry.endswith(".*") and (module == package or module.startswith(package + "."))):
                return k
    return None


def layer(module):
    """The index in LAYERS of a module's layer."""
    index = placed(module)
    assert index is not None, f"{module} is in no layer: add it to LAYERS"
    return index


def imports(module, source, known):
    """The project's modules that ``source`` (of ``module``) imports, anywhere in it."""
    package = module.split(".") if known.get(module, Path()).name == "__init__.py" else module.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[:len(package) - node.level + 1] + ([node.module] if node.module else []))
            names = [f"{base}.{a.name}" for a in node.names]
        else:
            continue
        for name in names:
            while name and name not in known:
                name = name.rpartition(".")[0]
            if name and name != module:
                found.add(name)
    return found


def problems(graph):
    """Every import of a higher layer, and every circle of modules or of folders, in ``graph`` {module: imports}."""
    found = [f"{a} ({LAYERS[layer(a)][0]}) imports {b} ({LAYERS[layer(b)][0]})"
             for a, targets in sorted(graph.items()) for b in sorted(targets) if layer(b) > layer(a)]
    folders = {}
    for a, targets in graph.items():
        folders.setdefault(_folder(a), set()).update(_folder(b) for b in targets if _folder(b) != _folder(a))
    found += [f"modules in a circle: {' -> '.join(c)}" for c in _circles(graph)]
    packages = {_folder(m) for m in graph if _folder(m) != m}  # a circle of plain modules is said above
    found += [f"folders in a circle: {' -> '.join(c)}" for c in _circles(folders) if packages & set(c)]
    return found


def _folder(module):
    """A module's folder: its package for a module of a subpackage (validation.design), else the module itself."""
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 2 else module


def _circles(graph):
    """One circle through each strongly connected group of ``graph`` (Tarjan's algorithm)."""
    index, low, stack, on, groups = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(sorted(group) + [sorted(group)[0]])

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return groups


@pytest.fixture(scope="module")
def graph():
    known = modules()
    return {m: imports(m, path.read_text(), known) for m, path in known.items()}


def test_every_module_is_in_a_layer(graph):
    assert [m for m in graph if placed(m) is None] == []
    # a new module (here validation.newcomer) is in no layer until LAYERS places it: "validation" places only the
    # package itself, not what is in it
    assert placed("validation.newcomer") is None and placed("validation") == len(LAYERS) - 1
    assert placed("validation.design.newcomer") == placed("validation.design")


def test_every_package_is_installed():
    """A package left out of pyproject.toml's list imports from a checkout (the editable install maps the folder) and
    is missing from a wheel: every folder with an __init__.py is in the list."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    packages = {name for name, path in modules().items() if path.name == "__init__.py"}
    assert packages - listed == set(), "add to [tool.setuptools] packages"


def test_the_layers_point_one_way(graph):
    assert problems(graph) == []


def test_an_upward_import_or_a_circle_is_found(graph):
    planted = dict(graph)
    known = modules()
    # a function-local import of the command line in a reader
    planted["validation.readers.vehicles"] = imports("validation.readers.vehicles",
                                                     "def f():\n    from ..commands import main\n", known)
    found = problems(planted)
    assert found[0] == ("validation.readers.vehicles (readers and shared helpers) imports validation.commands "
                        "(command line and developer tools)")
    assert all(p.startswith(("modules in a circle", "folders in a circle")) for p in found[1:])  # commands imports it
    planted = dict(graph)
    planted["validation.units"] = graph["validation.units"] | {"validation.tables"}
    planted["validation.tables"] = graph["validation.tables"] | {"validation.units"}
    assert problems(planted) == ["modules in a circle: validation.tables -> validation.units -> validation.tables"]
    planted = dict(graph)
    planted["validation.design.sweep"] = graph["validation.design.sweep"] | {"validation.planning.mission"}
    planted["validation.planning.budget"] = graph["validation.planning.budget"] | {"validation.design.results"}
    assert problems(planted) == ["folders in a circle: validation.design -> validation.planning -> validation.design"]


# ---- the C sources of fmu_src -------------------------------------------------------------------------------------
# What the C files of each folder of fmu_src may include besides their own folder's headers and the headers each
# build generates: the glue knows no model (its config.h and variables.h are each FMU's, supplied by its build); the
# model (the propulsion chain in C) mirrors multicopter/ alone; the policy the chain FMUs share builds on the glue and
# the model; the examples' FMUs on the glue; and every FMU's folder (any folder not named here: a new FMU's too) on the
# glue, the model and the chain's shared policy. A header of another FMU's folder is never included.
C_SOURCES = ROOT / "fmu_src"
GENERATED = {"variables.h", "sizes.h", "messages.h"}  # fmu_build.native: variable_table, sizes_header; messages.py
STANDARD = {"fmi2Functions.h", "fmi3Functions.h"}  # the FMI standard's headers (fmpy's copy)
C_FOLDERS = {"glue": (), "model": (), "chain": ("glue", "model"), "fmu_examples": ("glue",)}
FMU_FOLDER = ("glue", "model", "chain")
HOOKS = {"glue": {"config.h"}}  # included by name, each FMU's own


def c_files():
    """{folder name: [its .c and .h files]} of every folder of fmu_src with C in it."""
    found = {}
    for path in sorted(C_SOURCES.glob("*/*.[ch]")):
        found.setdefault(path.parent.name, []).append(path)
    return found


def c_problems(files):
    """Every #include "..." of ``files`` ({folder: [paths]}) that its folder may not include."""
    owner = {}
    for folder, paths in files.items():
        for path in paths:
            owner.setdefault(path.name, set()).add(folder)
    found = []
    for folder, paths in sorted(files.items()):
        allowed = {folder, *C_FOLDERS.get(folder, FMU_FOLDER)}
        for path in paths:
            for header in re.findall(r'^\s*#\s*include\s+"([^"]+)"', path.read_text(), flags=re.M):
                if header in GENERATED | STANDARD or header in HOOKS.get(folder, ()) or owner.get(header, set()) & allowed:
                    continue
                where = ", ".join(f"fmu_src/{f}/" for f in sorted(owner.get(header, ()))) or "no folder"
                found.append(f"fmu_src/{folder}/{path.name} includes {header} (in {where}): "
                             f"{folder}/ may include only {', '.join(sorted(allowed))}")
    return found


def test_each_c_file_includes_only_what_its_folder_may():
    files = c_files()
    assert {"glue", "model", "chain", "fmu_examples", "MulticopterPropulsion", "MulticopterRotors"} <= set(files)
    assert c_problems(files) == []


def test_a_cross_fmu_include_is_refused(tmp_path):
    files = c_files()
    planted = tmp_path / "policy.c"
    planted.write_text((C_SOURCES / "MulticopterPropulsion" / "policy.c").read_text() + '\n#include "rotor.h"\n')
    files["MulticopterPropulsion"] = [p for p in files["MulticopterPropulsion"] if p.name != "policy.c"] + [planted]
    assert c_problems(files) == ["fmu_src/MulticopterPropulsion/policy.c includes rotor.h (in fmu_src/MulticopterRotors/): "
                                 "MulticopterPropulsion/ may include only MulticopterPropulsion, chain, glue, model"]
    glue = tmp_path / "glue.c"
    glue.write_text('#include "model.h"\n')  # the glue knowing the model
    files = c_files()
    files["glue"] = [p for p in files["glue"] if p.name != "glue.c"] + [glue]
    assert c_problems(files) == [
        "fmu_src/glue/glue.c includes model.h (in fmu_src/model/): glue/ may include only glue"]


def test_a_new_fmu_folder_builds(tmp_path, native_fmu):
    """A fourth FMU as docs/development.md ("Adding an FMU") says: the propulsion's folder copied, under another
    name, built on the glue with no other folder touched; its includes pass, and it computes what its original
    does."""
    import dataclasses
    import shutil

    from fmpy import simulate_fmu

    from fmu_build import native
    from fmu_build.description import guid_of, model_description
    from multicopter import messages

    folder = tmp_path / "Scratch"
    shutil.copytree(C_SOURCES / "MulticopterPropulsion", folder)
    before = {p: p.read_bytes() for p in C_SOURCES.glob("*/*.[ch]")}
    assert c_problems({**c_files(), "Scratch": sorted(folder.glob("*.[ch]"))}) == []
    fmu = dataclasses.replace(native.native_description(), name="Scratch")
    header, body = native.propulsion_variables(guid_of(model_description(fmu, 2)))
    files = native.folder_sources("model", "chain", folder)
    files.update({"variables.h": header, "variables.c": body, "sizes.h": native.sizes_header(),
                  "messages.h": messages.c_header()})
    path, _ = native.package(fmu, files, tmp_path / "Scratch.fmu")
    ours, theirs = (simulate_fmu(str(f), stop_time=2.0, output_interval=1.0, output=["battery_current"])
                    for f in (path, native_fmu))
    assert ours["battery_current"][-1] == theirs["battery_current"][-1] > 0  # the same C, the same bits
    assert {p: p.read_bytes() for p in C_SOURCES.glob("*/*.[ch]")} == before


def test_the_commands_return_data_and_render_writes_the_text():
    """commands.py prints nothing and writes no text (issue 33): each subcommand returns (status, its results), and
    render has the function of the same name that writes its lines."""
    from validation import commands, render

    source = (ROOT / "validation" / "commands.py").read_text()
    calls = {node.func.id for node in ast.walk(ast.parse(source))
             if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)}
    assert "print" not in calls and "sys.std" not in source
    run = {a.get_default("run") for a in _subparsers()}
    assert run and all(callable(getattr(render, r.__name__, None)) for r in run)
    assert {r.__name__ for r in run} == {name for name, f in vars(commands).items()
                                         if callable(f) and getattr(f, "__module__", "") == commands.__name__
                                         and not name.startswith("_")}


def _subparsers():
    from validation.__main__ import parser

    actions = [a for a in parser()._actions if a.__class__.__name__ == "_SubParsersAction"]
    return list(actions[0].choices.values())
