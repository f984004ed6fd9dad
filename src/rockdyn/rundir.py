"""Run folders: where a run, a check, a sweep, a sample or a calibration writes its output."""
from __future__ import annotations

import os
from pathlib import Path

from .errors import ConfigError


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
