"""The package's import structure, read from the source: modules, their imports of each other
(at module level and inside functions), cycles and arrows against the layer order.

``python tests/layers.py [src/wooedtw]`` prints it (layers, cycles, upward arrows, imports
inside functions, largest files); `tests/test_layers.py` holds the rules.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

#: the layers, lowest first: a module may import from its own layer's package and from
#: lower layers only
LAYERS = (
    ("_checks", "settings", "_messages"),
    ("dtw",),
    ("data",),
    ("live",),
    ("fitting",),
    ("study",),
    ("bench", "cli", "__main__", "__init__"),
)
#: what an app runs, from recordings to a monitor, and the commands of it (``sessions``,
#: ``templates-from``, ``monitor``, ``ingest``): none of it may reach a study module,
#: directly or through what it imports (`reached`)
LIVE_ROUTE = ("cli.templates", "cli.live", "cli.data", "live", "fitting")
#: modules that may import inside functions: the command line loads each command's code
#: only when it runs (``wooedtw --help`` stays fast)
LAZY_OK = {"cli", "bench", "__init__"}
#: modules that import matplotlib, which the stages load only when they draw a figure
#: (every workflow job imports the stages; matplotlib and seaborn cost a second or two)
PLOTTING = {"study.plots", "study.assessment_plots"}


def modules(root: Path) -> dict[str, Path]:
    """Dotted module names under the package `root` (``live.monitor``) -> file."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__" and len(parts) > 1:
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _resolve(name: str, level: int, module: str, is_package: bool, known) -> str | None:
    """The package module an import refers to (None for other packages)."""
    if level == 0:
        if not name.startswith("wooedtw"):
            return None
        target = name[len("wooedtw"):].lstrip(".")
    else:
        base = module.split(".") if module != "__init__" else []
        if not is_package:
            base = base[:-1]
        base = base[: len(base) - (level - 1)] if level > 1 else base
        target = ".".join([*base, name] if name else base)
    while target and target not in known:
        target = target.rpartition(".")[0]
    return target or "__init__"


def imports(root: Path) -> list[tuple[str, str, bool]]:
    """(importer, imported, inside a function) for every import between package modules."""
    known = modules(root)
    out = []
    for mod, path in known.items():
        tree = ast.parse(path.read_text())
        is_package = path.name == "__init__.py"
        defs = [f for f in ast.walk(tree)
                if isinstance(f, ast.FunctionDef | ast.AsyncFunctionDef)]
        funcs = {id(n) for f in defs for n in ast.walk(f)
                 if isinstance(n, ast.Import | ast.ImportFrom)}
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.ImportFrom):
                base = _resolve(node.module or "", node.level, mod, is_package, known)
                if base is None:
                    continue
                for a in node.names:  # `from . import metrics` names a module
                    sub = f"{base}.{a.name}" if base != "__init__" else a.name
                    targets.append(sub if sub in known else base)
            elif isinstance(node, ast.Import):
                for a in node.names:
                    t = _resolve(a.name, 0, mod, is_package, known)
                    if t is not None:
                        targets.append(t)
            for t in targets:
                if t != mod:
                    out.append((mod, t, id(node) in funcs))
    return out


def layer_of(module: str) -> int:
    top = module.split(".")[0]
    for rank, names in enumerate(LAYERS):
        if top in names:
            return rank
    raise ValueError(f"{module}: in no layer of tests/layers.py")


def upward(edges) -> list[tuple[str, str]]:
    """Imports from a higher layer, or from another package of the same layer."""
    bad = []
    for a, b, _ in edges:
        if a == "__init__" or a.split(".")[0] == b.split(".")[0]:
            continue
        la, lb = layer_of(a), layer_of(b)
        if la == lb == len(LAYERS) - 1:  # the entry points may call each other
            continue
        if lb >= la:
            bad.append((a, b))
    return sorted(set(bad))


def cycles(edges) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    graph: dict[str, set[str]] = {}
    for a, b, _ in edges:
        graph.setdefault(a, set()).add(b)
        graph.setdefault(b, set())
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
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
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def lazy(edges) -> list[tuple[str, str]]:
    """Imports of package modules inside functions (outside `LAZY_OK`)."""
    return sorted({(a, b) for a, b, inside in edges
                   if inside and a.split(".")[0] not in LAZY_OK and b not in PLOTTING})


def reached(edges, starts) -> set[str]:
    """Every module that the modules `starts` (or a module under one of them) import,
    directly or through others, at module level or inside functions."""
    graph: dict[str, set[str]] = {}
    for a, b, _ in edges:
        graph.setdefault(a, set()).add(b)
    todo = [m for m in graph if any(m == s or m.startswith(f"{s}.") for s in starts)]
    seen = set(todo)
    while todo:
        for b in graph.get(todo.pop(), ()):
            if b not in seen:
                seen.add(b)
                todo.append(b)
    return seen


def report(root: Path) -> str:
    edges = imports(root)
    mods = modules(root)
    lines = [f"{len(mods)} modules, {sum(len(p.read_text().splitlines()) for p in mods.values())}"
             " lines"]
    for rank, names in enumerate(LAYERS):
        members = [m for m in mods if m.split(".")[0] in names]
        lines.append(f"layer {rank} ({', '.join(names)}): {len(members)} modules")
    lines.append(f"cycles: {cycles([e for e in edges if not e[2]]) or 'none'}")
    lines.append(f"cycles counting imports inside functions: {cycles(edges) or 'none'}")
    lines.append(f"upward arrows: {upward(edges) or 'none'}")
    lines.append(f"imports inside functions: {lazy(edges) or 'none'}")
    study = sorted(m for m in reached(edges, LIVE_ROUTE) if m.split(".")[0] == "study")
    lines.append(f"study modules the live route reaches: {study or 'none'}")
    sizes = sorted(((len(p.read_text().splitlines()), m) for m, p in mods.items()), reverse=True)
    lines.append("largest: " + ", ".join(f"{m} {n}" for n, m in sizes[:6]))
    return "\n".join(lines)


if __name__ == "__main__":
    here = Path(__file__).resolve().parents[1] / "src" / "wooedtw"
    print(report(Path(sys.argv[1]) if len(sys.argv) > 1 else here))
