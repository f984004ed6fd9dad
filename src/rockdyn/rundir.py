"""Run folders: where a run, a check, a sweep, a sample or a calibration writes its output, and one run of
one case per folder, never two runs mixed.

A run folder starts with ``run.json`` (case, kind, engine). Preparing a folder for a run empties it
when it holds an earlier run of the same case on the same engine (nothing of the old run can then be
read as the new one's: histories, sample.npz, frames/, frames_raw/ ...). A folder holding another
case's run, or files rockdyn did not write, is refused unless ``replace`` is given (and a folder that
is not a run folder is never emptied).
"""
from __future__ import annotations

import json
import os
import shutil
import time
from pathlib import Path

from .errors import ConfigError

IDENTITY = "run.json"
ROOT = Path("runs")
_RESULT_FILES = ("run.json", "params.json", "metrics.json", "failed.json", "done.json", "histories.csv")


def default(engine: str, case: str, root: Path | str = ROOT) -> Path:
    """The run folder of `case` on `engine`: runs/<engine>/<case>."""
    return Path(root) / engine / case


def check_out(path, option: str = "--out") -> Path:
    """The output folder `path` as a Path, once it is known that it can be made or used; nothing is created.

    Refused (ConfigError naming `option`): an empty path, an existing file (or anything else that is not a
    folder), a path below a file, and a place whose nearest existing folder is not writable (no write or
    search permission for this user, or a read-only or virtual file system such as /proc).
    """
    if path is None or str(path).strip() == "":
        raise ConfigError(option, "must name an output folder, got an empty path")
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ConfigError(option, f"must be a folder (existing or new), got {out}, which is an existing file")
    ancestor = out
    while not ancestor.exists():
        if ancestor.is_symlink():
            raise ConfigError(option, f"must be a folder, got {out}: {ancestor} is a broken symbolic link")
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ConfigError(option, f"must be a folder, got {out}: {ancestor} is a file, not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK) or _read_only(ancestor):
        raise ConfigError(option, f"must be a place this user can write, got {out}: {ancestor} is not writable")
    return out


def _read_only(folder: Path) -> bool:
    """True when `folder` lies on a file system mounted read-only or on one that holds no user files
    (/proc, /sys: os.access says writable to root there, yet nothing can be made)."""
    try:
        st = os.statvfs(folder)
    except OSError:
        return True
    if st.f_flag & os.ST_RDONLY:
        return True
    resolved = folder.resolve()
    return any(resolved == Path(v) or Path(v) in resolved.parents for v in ("/proc", "/sys"))


def identity(folder: Path) -> dict | None:
    """Which run a folder holds: {case, kind, engine} from run.json (or an older run's metrics.json,
    failed.json or params.json); None when the folder holds no rockdyn run."""
    folder = Path(folder)
    for name, pick in ((IDENTITY, lambda d: d),
                       ("metrics.json", lambda d: d),
                       ("failed.json", lambda d: {"case": d.get("case")}),
                       ("params.json", lambda d: {"case": d.get("case", {}).get("name"), "kind": d.get("case", {}).get("kind")})):
        path = folder / name
        if path.is_file():
            try:
                data = json.loads(path.read_text())
            except (OSError, ValueError):
                continue
            if isinstance(data, dict):
                found = pick(data)
                return {k: found.get(k) for k in ("case", "kind", "engine")}
    if any((folder / name).exists() for name in _RESULT_FILES):
        return {"case": None, "kind": None, "engine": None}
    return None


def prepare(folder: Path, case: str, kind: str, engine: str, replace: bool = False) -> Path:
    """Make `folder` an empty run folder of (case, kind, engine) and write its run.json.

    Refuses (ConfigError naming --out) a folder that holds another case's run or files rockdyn did not
    write, unless `replace` (which empties only rockdyn run folders). Call it after every check that
    can refuse the run, so a refused run leaves the folder as it was.
    """
    folder = Path(folder)
    if folder.exists() and any(folder.iterdir()):
        held = identity(folder)
        if held is None:
            raise ConfigError("--out", f"{folder} is not empty and holds no rockdyn run; give an empty or new folder")
        same = held.get("case") == case and held.get("kind") in (None, kind) and held.get("engine") in (None, engine)
        if not same and not replace:
            what = f"case {held.get('case')!r}" + (f" ({held['kind']}, {held['engine']})" if held.get("kind") else "")
            raise ConfigError("--out", f"{folder} holds a run of {what}, not of {case!r} ({kind}, {engine}); "
                                       "give another folder, or --replace to empty it first")
        for entry in folder.iterdir():
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()
    folder.mkdir(parents=True, exist_ok=True)
    (folder / IDENTITY).write_text(json.dumps({"case": case, "kind": kind, "engine": engine}, indent=1) + "\n")
    return folder


def mark_failed(folder: Path, case: str, exc: BaseException, log: str = "yade.log") -> None:
    """failed.json: why the run in `folder` has no result (read by the report; removed by the next run);
    `log`: the engine's log in the folder."""
    why = str(exc) or type(exc).__name__
    info = {"case": case, "error": type(exc).__name__, "reason": why.splitlines()[0], "message": why,
            "log": log, "time": time.strftime("%Y-%m-%dT%H:%M:%S")}
    _write_whole(Path(folder) / "failed.json", json.dumps(info, indent=2))


def write_metrics(folder: Path, metrics: dict) -> None:
    """metrics.json, written whole or not at all."""
    write_json(Path(folder) / "metrics.json", metrics)


def write_spec(folder: Path, params: dict) -> None:
    """A run spec into its run folder: params.json (its code-neutral Model as plain lists under "model"; keys
    starting with "_" left out) and, when the spec holds the Voronoi-clustered sample ("_sample"), sample.npz
    (for plots and frames)."""
    from .model import Model

    plain = {k: v.to_json() if isinstance(v, Model) else v for k, v in params.items() if not k.startswith("_")}
    (Path(folder) / "params.json").write_text(json.dumps(plain, indent=1, allow_nan=True))
    if "_sample" in params:
        params["_sample"].save(Path(folder) / "sample.npz")


def write_json(path: Path, obj: dict) -> None:
    """A JSON file, written whole or not at all."""
    _write_whole(Path(path), json.dumps(obj, indent=2, allow_nan=True))


def _write_whole(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)
