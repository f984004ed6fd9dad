"""The house: data flows one way. The import graph of the package has no cycle, and the independent
checker and the YADE path import nothing of each other (so the checker checks, and is no input)."""
import ast
from pathlib import Path

import rockdyn

SRC = Path(rockdyn.__file__).resolve().parent
PKG = "rockdyn"

# what the checker may use besides itself: the error family, the paper's values, the data folders, the generic
# validator and the one reader of material files (neither imports anything of the YADE path: checked below)
CHECKER_MAY_IMPORT = {f"{PKG}.errors", f"{PKG}.references", f"{PKG}._paths", f"{PKG}.config", f"{PKG}.materialfile"}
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


def test_what_the_checker_may_import_is_neutral():
    graph = _graph()
    for m in CHECKER_MAY_IMPORT:
        assert graph[m] <= CHECKER_MAY_IMPORT, f"{m} imports {sorted(graph[m] - CHECKER_MAY_IMPORT)}"


def test_yade_path_imports_nothing_of_the_checker():
    for m, deps in _graph().items():
        if _within(m, YADE_PATH):
            assert not {d for d in deps if _within(d, [f"{PKG}.checker"])}, f"{m} imports the checker"


def test_the_scan_sees_imports():
    # not blind: known edges are found, relative and inside functions
    graph = _graph()
    assert f"{PKG}.analysis.waves" in graph[f"{PKG}.cases.wave1d"]        # imported inside metrics()
    assert f"{PKG}.checker.analytic" in graph[f"{PKG}.checker.lattice"]  # from . import analytic


TOY_SCRIPT = """import os, sys
sys.path.insert(0, os.getcwd())
import rdyade
from yade import O, utils
from yade.wrapper import ForceResetter, NewtonIntegrator
P = rdyade.load_params()
O.bodies.append(utils.sphere((0, 0, 0), 0.1))
O.engines = [ForceResetter(), NewtonIntegrator(damping=0.0, gravity=(0, -9.81, 0))]
O.dt = P["dt"]
O.run(P["steps"], True)
rdyade.save_table("histories.csv", {"t": [O.time], "vy": [O.bodies[0].state.vel[1]]})
rdyade.finish()
"""


def _toy_kind(script_path):
    """A case kind made of one module object and one register() call: a sphere falling for n steps."""
    import types

    from rockdyn.config import Field, number

    toy = types.ModuleType("toy")
    toy.KIND = "toy"
    toy.SOURCES = ()
    toy.SCHEMA = {"kind": Field("str", choices=("toy",), doc="case kind"), "name": Field("str", doc="case name"),
                  "run": Field("table", {}, table={"steps": Field("int", 10, lo=1, hi=1000, doc="steps"),
                                                   "dt": number(1e-3, lo=0, lo_open=True, unit="s", doc="time step"),
                                                   "threads": Field("int", 1, lo=1, hi=2, doc="threads"),
                                                   "timeout": number(120.0, lo=0, lo_open=True, unit="s", doc="limit")})}
    toy.check = lambda p: None
    toy.SCRIPT = str(script_path)
    toy.spec = lambda case: {"case": case.params, **case.params["run"]}

    def metrics(run_dir, params):
        import pandas as pd

        return {"fall_velocity": float(pd.read_csv(f"{run_dir}/histories.csv")["vy"].iloc[-1])}
    toy.metrics = metrics
    return toy


def test_a_toy_kind_joins_through_the_registry_alone(tmp_path):
    import pytest

    from rockdyn import ConfigError, cases, engines, run_case
    from rockdyn.config import field_reference

    (tmp_path / "toy.py").write_text(TOY_SCRIPT)
    cases.register(_toy_kind(tmp_path / "toy.py"))
    try:
        case = cases.validate({"kind": "toy", "name": "falling-sphere", "run": {"steps": 20}})
        assert "`run.steps`" in field_reference("toy", cases.get("toy").SCHEMA)
        with pytest.raises(ConfigError, match=r"run.steps: must be in \[1, 1000\]"):
            cases.validate({"kind": "toy", "name": "x", "run": {"steps": 0}})
        with pytest.raises(ConfigError, match=r"kind: the checker engine models kinds 'wave1d', 'bar2d', not 'toy'"):
            run_case(case, tmp_path / "checker", engine="checker")
        assert "toy" in engines.get("yade").kinds()
        m = run_case(case, tmp_path / "run")              # real YADE: 20 steps of 1 ms under gravity
        assert m["fall_velocity"] == pytest.approx(-9.81 * 0.020, rel=1e-9) and m["steps"] == 20
    finally:
        cases._REGISTRY.pop("toy", None)
