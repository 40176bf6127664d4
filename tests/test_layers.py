"""The project's layers point one way (docs/development.md, "Layers"): every module's imports, those inside
functions included, go to its own layer or a lower one, and neither modules nor folders import each other in a
circle."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# Lowest first: a module may import its own layer and the ones before it. A module's layer is that of the longest
# prefix of its name listed here.
LAYERS = (
    ("model", ("multicopter",)),
    ("FMU glue and builders", ("MulticopterPropulsion", "fmu_build")),
    ("FMU driver", ("validation.fmu", "validation.backend")),
    ("readers and shared helpers", ("validation.readers", "validation.units", "validation.tables", "validation.fitting")),
    ("problems through the FMU", ("validation.paper",)),
    ("tools: planning, design, flights, systems", ("validation.planning", "validation.design", "validation.campaign",
                                                   "validation.logfit", "validation.system", "validation.plots",
                                                   "validation.delivery")),
    ("command line and developer tools", ("validation", "validation.__main__", "validation.commands",
                                          "validation.render", "validation.dev")),
)
SOURCES = {"multicopter": ROOT / "fmu_src" / "multicopter", "fmu_build": ROOT / "fmu_src" / "fmu_build",
           "validation": ROOT / "validation"}


def modules():
    """{module name: path} of every module of the project (the tests aside)."""
    found = {"MulticopterPropulsion": ROOT / "fmu_src" / "MulticopterPropulsion.py"}
    for package, folder in SOURCES.items():
        for path in folder.rglob("*.py"):
            parts = [package, *path.relative_to(folder).with_suffix("").parts]
            found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def layer(module):
    """The index in LAYERS of a module's layer."""
    best, index = "", None
    for k, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > len(best):
                best, index = prefix, k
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
    assert all(layer(m) is not None for m in graph)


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
