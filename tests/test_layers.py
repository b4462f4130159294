"""The package's layers point only down, and its imports form no cycle -- imports inside functions
included (an import hidden in a function is still a dependency; ``test_every_module_imports_alone``
cannot see it).  The folders are the layers (``ARCHITECTURE.md`` is the map; a test keeps the two
equal): ``core/``, the domains ``model/``, ``robot/`` and ``infants/``, then ``study/`` and
``publish/``, each of those two split into the layers :data:`LAYERS` lists, lowest first.  A
module may import its own layer and the layers below it, never above; the package root holds no
module but ``__init__`` and ``__main__``.

Imports inside functions are allowed for the standard library and, of third-party modules, only
for the heavy ones in :data:`LAZY_THIRD_PARTY` (their import costs seconds or needs a display).
"""
from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "replication"

LAYERS = (
    ("core", ("replication", "replication.core")),
    ("model", ("replication.model",)),
    ("robot", ("replication.robot",)),
    ("infants", ("replication.infants",)),
    ("study: protocol", ("replication.study", "replication.study.protocol", "replication.study.presentations")),
    ("study: experiments", ("replication.study.experiments", "replication.study.readings",
                            "replication.study.results", "replication.study.views")),
    ("study: verdicts and sensitivity", ("replication.study.scorecard", "replication.study.scorecard_rows",
                                         "replication.study.sensitivity", "replication.study.multiverse")),
    ("publish: outputs", ("replication.publish", "replication.publish.figures", "replication.publish.figcheck",
                          "replication.publish.figdata", "replication.publish.labelcheck",
                          "replication.publish.sentences", "replication.publish.context",
                          "replication.publish.reproduce", "replication.publish.outputs",
                          "replication.publish.citation", "replication.publish.explorer",
                          "replication.publish.pdf")),
    ("publish: chapter reports", ("replication.publish.report",)),
    ("publish: command line and book", ("replication.__main__", "replication.publish.multiverse_command",
                                        "replication.publish.book", "replication.publish.sphinx_ext")),
)

#: The folders split into several layers: their own ``__init__`` sits in one layer, and a module
#: inside them has a layer only where :data:`LAYERS` names it (a new module there must be placed).
SPLIT_FOLDERS = frozenset({"replication", "replication.study", "replication.publish"})

#: Third-party modules that may be imported inside a function (to keep ``import replication.x``
#: and the command line's start light); any other third-party import belongs at the module's top.
LAZY_THIRD_PARTY = frozenset({"pybullet", "pybullet_data", "matplotlib", "pandas", "scipy", "statsmodels",
                              "patsy", "jsonschema", "frictionless", "tqdm", "distributed", "dask",
                              "IPython", "myst_nb", "nbformat", "docutils"})


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(root: Path = PACKAGE) -> list[tuple[str, str, int, bool]]:
    """Every import statement of the package under ``root``: ``(module, imported, line, in_function)``.
    ``imported`` is a module of the package when the import names one (``from . import figures``),
    else the named module (``from .config import X`` -> ``replication.core.config``; third-party and
    standard-library names as written)."""
    files = {module_name(p, root): p for p in sorted(root.rglob("*.py"))}
    out = []
    for mod, path in files.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        in_function = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
                       for n in ast.walk(f)}
        package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - node.level + 1]
                    parent = ".".join(base + ([node.module] if node.module else []))
                else:
                    parent = node.module
                names = [f"{parent}.{a.name}" if f"{parent}.{a.name}" in files else parent for a in node.names]
            else:
                continue
            out += [(mod, name, node.lineno, id(node) in in_function) for name in names]
    return out


def layer_of(mod: str) -> int:
    """The layer of a package module: the longest matching prefix in :data:`LAYERS` (a folder of
    :data:`SPLIT_FOLDERS` matches only itself, its ``__init__``)."""
    best, best_len = None, -1
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            hit = mod == p or (mod.startswith(p + ".") and p not in SPLIT_FOLDERS)
            if hit and len(p) > best_len:
                best, best_len = i, len(p)
    if best is None:
        raise KeyError(f"module {mod} has no layer: add it to LAYERS in {Path(__file__).name} "
                       "and to ARCHITECTURE.md")
    return best


def graph(edges) -> dict[str, set[str]]:
    g: dict[str, set[str]] = {}
    for mod, name, _, _ in edges:
        g.setdefault(mod, set())
        if name == "replication" or name.startswith("replication."):
            if name != mod:
                g[mod].add(name)
    return g


def upward_edges(edges) -> list[str]:
    """Package imports from a lower layer into a higher one, as ``'module:line -> module (why)'``."""
    bad = set()
    for mod, name, line, lazy in edges:
        if (name == "replication" or name.startswith("replication.")) and layer_of(name) > layer_of(mod):
            bad.add(f"{mod}:{line} -> {name} ({LAYERS[layer_of(mod)][0]} imports "
                    f"{LAYERS[layer_of(name)][0]}{', inside a function' if lazy else ''})")
    return sorted(bad)


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(g.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return found


def lazy_third_party(edges) -> list[str]:
    return sorted({f"{mod}:{line} imports {name} inside a function" for mod, name, line, lazy in edges
                   if lazy and not (name == "replication" or name.startswith("replication."))
                   and name.split(".")[0] not in sys.stdlib_module_names
                   and name.split(".")[0] not in LAZY_THIRD_PARTY})


def modules(root: Path = PACKAGE) -> list[str]:
    """Every module of the package under ``root``, whether or not it imports anything."""
    return [module_name(p, root) for p in sorted(root.rglob("*.py"))]


def test_every_module_has_a_layer():
    for mod in modules():
        layer_of(mod)


def test_no_import_points_up_a_layer():
    assert upward_edges(imports()) == []


def test_the_imports_form_no_cycle():
    assert cycles(graph(imports())) == []


def test_only_heavy_third_party_modules_are_imported_inside_functions():
    assert lazy_third_party(imports()) == []


def _plant(tmp_path, files: dict[str, str]) -> Path:
    root = tmp_path / "replication"
    for name, text in {"__init__.py": "", **files}.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    return root


def test_a_planted_upward_import_inside_a_function_fails(tmp_path):
    root = _plant(tmp_path, {"core/__init__.py": "", "publish/__init__.py": "",
                             "core/config.py": "def f():\n    from ..publish.figures import fig\n    return fig\n",
                             "publish/figures.py": "from ..core.config import f\n", "model/__init__.py": "",
                             "model/training.py": "from ..core.config import f\n"})
    edges = imports(root)
    assert upward_edges(edges) == ["replication.core.config:2 -> replication.publish.figures (core imports publish: outputs, "
                                   "inside a function)"]
    assert cycles(graph(edges)) == [["replication.core.config", "replication.publish.figures"]]


def test_a_planted_cycle_within_a_layer_fails(tmp_path):
    root = _plant(tmp_path, {"model/__init__.py": "", "model/rows.py": "from . import training\n",
                             "model/training.py": "def train():\n    from .rows import train_rows\n"})
    edges = imports(root)
    assert upward_edges(edges) == []
    assert cycles(graph(edges)) == [["replication.model.rows", "replication.model.training"]]


def test_a_light_third_party_import_inside_a_function_fails(tmp_path):
    root = _plant(tmp_path, {"core/__init__.py": "", "core/io.py": "import json\n\ndef f():\n    import numpy as np\n    import re\n"
                                      "    import matplotlib\n"})
    assert lazy_third_party(imports(root)) == ["replication.core.io:4 imports numpy inside a function"]


def test_a_module_without_a_layer_is_named(tmp_path):
    root = _plant(tmp_path, {"newthing.py": "from .core import config\n", "core/__init__.py": "",
                             "core/config.py": ""})
    with pytest.raises(KeyError, match="replication.newthing has no layer"):
        [layer_of(m) for m in modules(root)]
    root = _plant(tmp_path / "b", {"study/__init__.py": "", "study/newthing.py": "", "core/__init__.py": ""})
    with pytest.raises(KeyError, match="replication.study.newthing has no layer"):
        [layer_of(m) for m in modules(root)]


def test_the_package_root_holds_no_module_but_its_init_and_main():
    assert sorted(p.name for p in PACKAGE.glob("*.py")) == ["__init__.py", "__main__.py"]


def _architecture_map() -> list[tuple[str, set[str]]]:
    """ARCHITECTURE.md's layers in order, each with the modules its list items name (backticked
    names before the dash, as paths: ``study/protocol`` is ``replication.study.protocol``, a folder
    ``x/`` its package, ``replication`` the package itself)."""
    import re

    text = (PACKAGE.parent / "ARCHITECTURE.md").read_text(encoding="utf-8")
    layers: list[tuple[str, set[str]]] = []
    for line in text.splitlines():
        m = re.match(r"## \d+\. (.+)", line)
        if m:
            layers.append((m.group(1).strip(), set()))
        elif line.startswith("- ") and layers:
            names = re.findall(r"`([^`]+)`", line.split(" — ")[0])
            layers[-1][1].update("replication" if n == "replication" else "replication." + n.rstrip("/").replace("/", ".")
                                 for n in names)
    return layers


def test_the_architecture_map_names_every_layer_and_module_as_the_layer_test_does():
    """ARCHITECTURE.md (the newcomer's map) and :data:`LAYERS` (what this test enforces) agree:
    the same layers in the same order, each naming the same modules, and every module of the
    package is in one."""
    mapped = _architecture_map()
    assert [name for name, _ in mapped] == [name for name, _ in LAYERS]
    for (name, mods), (_, enforced) in zip(mapped, LAYERS):
        assert mods == set(enforced), (name, sorted(mods ^ set(enforced)))
    named = set().union(*(m for _, m in mapped))
    top = {module_name(p, PACKAGE) for p in PACKAGE.glob("*.py")} | {
        "replication." + p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert top <= named, sorted(top - named)


#: String references to a higher layer that import nothing: ``core.errors`` looks its user-error
#: types up in ``sys.modules`` only (an error of a type can exist only if its module was imported).
STRING_REFERENCES_UP = {("replication.core.errors", "replication.infants.checks"),
                        ("replication.core.errors", "replication.study.results")}


def string_references(root: Path = PACKAGE) -> list[tuple[str, str, int]]:
    """Every string constant of the package naming one of its modules (``replication.x.y`` or
    ``replication.x.y:function``, as lazy imports, registries and ``importlib`` take them):
    ``(module, named module, line)``; a name ``module.attribute`` is its module."""
    import re

    files = {module_name(p, root): p for p in sorted(root.rglob("*.py"))}
    out = []
    for mod, path in files.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                    and re.fullmatch(r"replication(\.\w+)+(:\w+)?", node.value):
                name = node.value.split(":")[0]
                while name not in files and "." in name:
                    name = name.rpartition(".")[0]
                out.append((mod, name, node.lineno))
    return out


def test_no_string_reference_points_up_a_layer():
    """A module named in a string (a LazyModule, a registry) is a dependency the import graph does
    not see: it too points down, unless it imports nothing (:data:`STRING_REFERENCES_UP`)."""
    refs = string_references()
    assert refs, "no string reference found: the scan is broken"
    up = sorted(f"{m}:{line} -> {n}" for m, n, line in refs
                if layer_of(n) > layer_of(m) and (m, n) not in STRING_REFERENCES_UP)
    assert up == []
    assert STRING_REFERENCES_UP <= {(m, n) for m, n, _ in refs}  # the exemptions are still needed


def test_a_planted_string_reference_up_a_layer_fails(tmp_path):
    root = _plant(tmp_path, {"core/__init__.py": "", "core/cache.py": 'V = {"r": "replication.study.results:validate"}\n',
                             "study/__init__.py": "", "study/results.py": ""})
    refs = string_references(root)
    assert refs == [("replication.core.cache", "replication.study.results", 1)]
    assert layer_of("replication.study.results") > layer_of("replication.core.cache")
