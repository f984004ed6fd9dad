"""The house: data flows one way. The import graph of the package has no cycle, and the independent
checker and the YADE path import nothing of each other (so the checker checks, and is no input)."""
import ast
from pathlib import Path

import rockdyn

SRC = Path(rockdyn.__file__).resolve().parent
PKG = "rockdyn"

# what the checker may use besides itself: the error family, the paper's values, the data folders
CHECKER_MAY_IMPORT = {f"{PKG}.errors", f"{PKG}.references", f"{PKG}._paths"}
YADE_PATH = (f"{PKG}.cases", f"{PKG}.engines.yade", f"{PKG}.samples", f"{PKG}.materials", f"{PKG}.analysis",
             f"{PKG}.frames", f"{PKG}.pulse")


def _modules() -> dict[str, Path]:
    mods = {}
    for path in SRC.rglob("*.py"):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join([PKG, *parts])] = path
    return mods


def _imports(name: str, path: Path, modules) -> set[str]:
    """rockdyn modules imported anywhere in the file (also inside functions)."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - node.level + 1]
                base = ".".join(anchor + ([node.module] if node.module else []))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in modules else base)
    return {m for m in found if m in modules and m != name}


def _graph():
    modules = _modules()
    return {name: _imports(name, path, modules) for name, path in modules.items()}


def _within(module: str, prefixes) -> bool:
    return any(module == p or module.startswith(p + ".") for p in prefixes)


def test_import_graph_has_no_cycle():
    graph = _graph()
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == "open":
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(n):] + [n]))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m)


def test_checker_imports_nothing_of_the_yade_path():
    for m, deps in _graph().items():
        if _within(m, [f"{PKG}.checker"]):
            foreign = {d for d in deps if not _within(d, [f"{PKG}.checker"]) and d not in CHECKER_MAY_IMPORT}
            assert not foreign, f"{m} imports {sorted(foreign)}"


def test_yade_path_imports_nothing_of_the_checker():
    for m, deps in _graph().items():
        if _within(m, YADE_PATH):
            assert not {d for d in deps if _within(d, [f"{PKG}.checker"])}, f"{m} imports the checker"


def test_the_scan_sees_imports():
    # not blind: known edges are found, relative and inside functions
    graph = _graph()
    assert f"{PKG}.analysis.waves" in graph[f"{PKG}.cases.wave1d"]        # imported inside metrics()
    assert f"{PKG}.checker.analytic" in graph[f"{PKG}.checker.lattice"]  # from . import analytic
