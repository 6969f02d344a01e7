"""The package's layout, checked from its source: the layers, no import circles, a light
``import indicial`` and no oversized module.

Every module of ``indicial`` is parsed with :mod:`ast` (nothing of it is imported
here); its imports of the package, at module level and inside functions, relative
(``from ..aero import loads``) and absolute (``import indicial.cases.bridges``), are
resolved to the module that defines the imported name, through the lazy ``_NAMES``
and ``_EXPORTS`` tables of the packages' ``__init__``. The layers, lowest first:
``_support`` 0; ``aero`` and ``structure`` 1; ``plotting`` 2; ``analysis`` 3; ``wind``
and ``identify`` 4; ``cases`` 5; ``workflows`` 6; ``cli`` 7. A module imports only its
own subpackage or lower layers, so two subpackages of one layer (aero and structure,
wind and identify) do not import each other.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

import indicial

#: Violations on the branch this test was written on, being removed by the
#: restructuring; this list must end empty. Each entry is ``("layer", importer,
#: imported)``, ``("cycle", *modules)`` (sorted) or ``("size", module)``. An entry that
#: no longer occurs fails too, so that the list only shrinks.
KNOWN_VIOLATIONS = frozenset({
})

PACKAGE = Path(indicial.__file__).resolve().parent

LAYERS = {"_support": 0, "aero": 1, "structure": 1, "plotting": 2, "analysis": 3,
          "wind": 4, "identify": 4, "cases": 5, "workflows": 6, "cli": 7}

#: third-party packages that ``import indicial`` must not load
HEAVY = ("matplotlib", "scipy", "control")

MAX_LINES = 1000

#: names the package's ``__init__`` defines itself, which any module may import from it
#: (that ``__init__`` imports only ``_support``, which the layer check makes sure of)
METADATA = frozenset({"__version__"})


# --------------------------------------------------------------------------- reading


def modules(root: Path = PACKAGE) -> dict[str, Path]:
    """Dotted name -> file of every module of the package (a package by its ``__init__``)."""
    found = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def lazy_tables(sources: dict[str, str]) -> dict[str, dict[str, str]]:
    """Package -> {public name: the module or subpackage it comes from} (absolute names),
    read from the ``_NAMES``, ``_EXPORTS`` and ``_SUBMODULES`` dicts of its ``__init__``."""
    tables = {}
    for name, text in sources.items():
        table = {}
        for node in ast.parse(text).body:
            if (isinstance(node, ast.Assign) and len(node.targets) == 1
                    and isinstance(node.targets[0], ast.Name)
                    and node.targets[0].id in ("_NAMES", "_EXPORTS", "_SUBMODULES")):
                for key, value in ast.literal_eval(node.value).items():
                    table[key] = f"{name}.{value}"
        if table:
            tables[name] = table
    return tables


def _target(base: str, name: str, known, tables) -> str:
    """The module that ``from base import name`` reaches."""
    full = f"{base}.{name}"
    if full in known:
        return full
    seen = set()
    while base in tables and name in tables[base] and base not in seen:
        seen.add(base)
        where = tables[base][name]
        if where not in tables:  # a module (or a name of a module): resolved
            return where if where in known else base
        base = where  # a subpackage's own table says which of its modules
    return base


def imports(name: str, text: str, known, tables, is_package: bool = False):
    """``(imported module, line)`` of every import of the package in the source ``text``
    of module ``name``, wherever it stands (module level, functions, classes)."""
    package = name if is_package else name.rpartition(".")[0]
    root = name.split(".")[0]
    found = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == root or alias.name.startswith(root + "."):
                    parts = alias.name.split(".")
                    while ".".join(parts) not in known and len(parts) > 1:
                        parts.pop()
                    found.append((".".join(parts), node.lineno))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                up = package.split(".")
                base_parts = up[:len(up) - (node.level - 1)]
                base = ".".join(base_parts + ([node.module] if node.module else []))
            elif node.module and (node.module == root or node.module.startswith(root + ".")):
                base = node.module
            else:
                continue
            for alias in node.names:
                if base == root and alias.name in METADATA:
                    continue
                target = base if alias.name == "*" else _target(base, alias.name, known, tables)
                found.append((target, node.lineno))
    return [(t, line) for t, line in found if t != name]


def import_graph(root: Path = PACKAGE):
    """Module -> {imported module: first line} over the whole package."""
    files = modules(root)
    sources = {m: p.read_text(encoding="utf-8") for m, p in files.items()}
    tables = lazy_tables({m: s for m, s in sources.items() if files[m].name == "__init__.py"})
    graph = {}
    for m, text in sources.items():
        edges = {}
        for target, line in imports(m, text, files, tables, files[m].name == "__init__.py"):
            edges.setdefault(target, line)
        graph[m] = edges
    return graph


# --------------------------------------------------------------------------- rules


def layer_of(module: str) -> str | None:
    """The subpackage (or top-level module) a module belongs to; None for the package."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def layer_violations(graph) -> set[tuple]:
    """``("layer", importer, imported)`` for every import against the layer rule."""
    bad = set()
    for importer, edges in graph.items():
        own = layer_of(importer)
        for target in edges:
            other = layer_of(target)
            if own is None:  # the package's __init__: its lazy table, helped by _support
                if other != "_support":
                    bad.add(("layer", importer, target))
                continue
            if other == own:
                continue
            # the same layer is another subpackage's: aero/structure, wind/identify
            if (other is None or other not in LAYERS or own not in LAYERS
                    or LAYERS[other] >= LAYERS[own]):
                bad.add(("layer", importer, target))
    return bad


def cycles(graph) -> set[tuple]:
    """``("cycle", *modules)`` for every set of modules that import each other in a
    circle (the strongly connected components of more than one module)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), set()
    counter = [0]

    def visit(v):  # Tarjan's algorithm, iterative over the successors
        work = [(v, iter(graph.get(v, ())))]
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        while work:
            node, successors = work[-1]
            for w in successors:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(graph.get(w, ()))))
                    break
                if w in on_stack:
                    low[node] = min(low[node], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        component.append(w)
                        if w == node:
                            break
                    if len(component) > 1:
                        found.add(("cycle", *sorted(component)))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def oversized(files: dict[str, Path], limit: int = MAX_LINES) -> set[tuple]:
    """``("size", module)`` for every module longer than ``limit`` lines."""
    return {("size", m) for m, p in files.items()
            if len(p.read_text(encoding="utf-8").splitlines()) > limit}


def unexpected(found: set[tuple], kind: str, known=KNOWN_VIOLATIONS) -> list[str]:
    """What is wrong beyond the allow-list: new violations of ``kind``, and entries of
    that kind in the allow-list that no longer occur (fixed: remove them)."""
    listed = {v for v in known if v[0] == kind}
    return ([f"new: {v}" for v in sorted(found - listed)]
            + [f"fixed, remove from KNOWN_VIOLATIONS: {v}" for v in sorted(listed - found)])


def _where(graph, violations) -> str:
    """One line per violation, with the line of the import for the layer rule."""
    lines = []
    for v in sorted(violations):
        if v[0] == "layer" and v[1] in graph and v[2] in graph[v[1]]:
            lines.append(f"{v[1]} imports {v[2]} (line {graph[v[1]][v[2]]})")
        else:
            lines.append(str(v))
    return "\n".join(lines)


# --------------------------------------------------------------------------- the package


@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_the_layer_rule(graph):
    """A module imports only its own subpackage or lower layers; aero and structure,
    wind and identify do not import each other."""
    problems = unexpected(layer_violations(graph), "layer")
    assert not problems, "\n".join(problems) + "\n" + _where(graph, layer_violations(graph))


def test_no_import_circle(graph):
    problems = unexpected(cycles(graph), "cycle")
    assert not problems, "\n".join(problems)


def test_no_module_over_the_size_limit():
    problems = unexpected(oversized(modules()), "size")
    assert not problems, f"modules over {MAX_LINES} lines:\n" + "\n".join(problems)


def test_import_indicial_loads_no_heavy_package():
    """``import indicial`` (and so ``indicial --help``) loads none of matplotlib, SciPy and
    python-control: they are imported on first use."""
    code = ("import sys, indicial; "
            f"print(sorted({{m.split('.')[0] for m in sys.modules}} & {set(HEAVY)!r}))")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(PACKAGE.parent),
                                                      env.get("PYTHONPATH")]))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True, timeout=120)
    assert out.stdout.strip() == "[]", f"import indicial loaded {out.stdout.strip()}"


def test_the_graph_reaches_the_modules_behind_lazy_names(graph):
    """The resolution itself, on the real package: a lazy public name is followed to
    the module that defines it, and imports inside functions are seen."""
    assert "indicial.analysis.flutter" in graph["indicial.identify.guarantees"]  # in a function
    assert "indicial.analysis.pk" in graph["indicial.analysis.flutter"]  # a re-export
    assert set(graph["indicial"]) <= {"indicial._support.aliases", "indicial._support.lazy"}


# --------------------------------------------------------------------------- self-tests


def _synthetic(sources: dict[str, str]):
    """The graph of a made-up package ``indicial`` given as {module: source}; names
    ending in ``__init__`` are packages."""
    names = {m.removesuffix(".__init__"): m.endswith(".__init__") for m in sources}
    text = {m.removesuffix(".__init__"): s for m, s in sources.items()}
    tables = lazy_tables({m: text[m] for m, pkg in names.items() if pkg})
    graph = {}
    for m, pkg in names.items():
        graph[m] = {t: line for t, line in imports(m, text[m], names, tables, pkg)}
    return graph


SYNTHETIC = {
    "indicial.__init__": "from ._support import lazy\n_EXPORTS = {'simulate': 'analysis'}\n",
    "indicial._support.__init__": "",
    "indicial._support.lazy": "",
    "indicial.aero.__init__": "",
    "indicial.aero.loads": "def f():\n    from ..structure import section\n",
    "indicial.structure.__init__": "",
    "indicial.structure.section": "from .._support import lazy\n",
    "indicial.analysis.__init__": "_NAMES = {'simulate': 'response'}\n",
    "indicial.analysis.response": (
        "from ..aero.loads import f\n"
        "def g():\n    import indicial.cases.bridges\n    from indicial import __version__\n"),
    "indicial.cases.__init__": "",
    "indicial.cases.bridges": "from indicial import simulate\n",
}


def test_self_test_resolution_of_relative_absolute_and_lazy_imports():
    g = _synthetic(SYNTHETIC)
    assert set(g["indicial.aero.loads"]) == {"indicial.structure.section"}  # in a function
    assert set(g["indicial.analysis.response"]) == {"indicial.aero.loads",
                                                     "indicial.cases.bridges"}
    assert set(g["indicial.cases.bridges"]) == {"indicial.analysis.response"}  # lazy name
    assert set(g["indicial"]) == {"indicial._support.lazy"}


def test_self_test_the_checks_find_new_violations():
    """On the made-up package: aero imports structure and analysis imports cases (against
    the layers), and analysis and cases import each other (a circle)."""
    g = _synthetic(SYNTHETIC)
    layer = layer_violations(g)
    assert layer == {("layer", "indicial.aero.loads", "indicial.structure.section"),
                     ("layer", "indicial.analysis.response", "indicial.cases.bridges")}
    circle = cycles(g)
    assert circle == {("cycle", "indicial.analysis.response", "indicial.cases.bridges")}
    assert unexpected(layer, "layer", known=frozenset())  # not listed: reported
    listed = frozenset(layer | circle)
    assert not unexpected(layer, "layer", known=listed)
    assert not unexpected(circle, "cycle", known=listed)
    stale = listed | {("layer", "indicial.cases.bridges", "indicial.cli.entry")}
    assert unexpected(layer, "layer", known=stale) == [
        "fixed, remove from KNOWN_VIOLATIONS: "
        "('layer', 'indicial.cases.bridges', 'indicial.cli.entry')"]
    # the package's __init__ may lean on _support only; wind and identify stay apart
    g["indicial"]["indicial.analysis.response"] = 1
    g["indicial.wind.buffeting"] = {"indicial.identify.rational": 1}
    g["indicial.identify.rational"] = {}
    assert {("layer", "indicial", "indicial.analysis.response"),
            ("layer", "indicial.wind.buffeting", "indicial.identify.rational")} <= \
        layer_violations(g)


def test_self_test_the_size_check(tmp_path):
    (tmp_path / "indicial").mkdir()
    (tmp_path / "indicial" / "__init__.py").write_text("")
    (tmp_path / "indicial" / "big.py").write_text("x = 1\n" * (MAX_LINES + 1))
    (tmp_path / "indicial" / "small.py").write_text("x = 1\n" * MAX_LINES)
    assert oversized(modules(tmp_path / "indicial")) == {("size", "indicial.big")}


def test_no_public_name_is_also_a_module_of_its_package():
    """A name a package's table serves may not be the name of one of its modules:
    importing the module sets the package's attribute to it, and from then on the name
    is the module (``indicial.aero.formulations`` once hid the function ``thin_airfoil``)."""
    import importlib

    files = modules()
    packages = ["indicial"] + [m for m, p in files.items() if p.name == "__init__.py" and m != "indicial"]
    clashes = []
    for package in packages:
        pkg = importlib.import_module(package)
        for name in getattr(pkg, "_NAMES", getattr(pkg, "_EXPORTS", {})):
            if f"{package}.{name}" in files:
                clashes.append(f"{package}.{name}")
    assert not clashes, f"public names that are also modules: {clashes}"
