"""Where the app keeps its settings and its crash-recovery file.

Everything lives in one directory: ``$LEPPMESH_CONFIG_DIR`` when set (tests point it at a
temporary directory so they never touch the real home), else Qt's per-user config location.
"""

from __future__ import annotations

import os
import pathlib

from PySide6 import QtCore

ENV_VAR = "LEPPMESH_CONFIG_DIR"
MAX_RECENT = 8


def config_dir() -> pathlib.Path:
    env = os.environ.get(ENV_VAR)
    if env:
        path = pathlib.Path(env)
    else:
        base = QtCore.QStandardPaths.writableLocation(
            QtCore.QStandardPaths.StandardLocation.GenericConfigLocation)
        path = pathlib.Path(base or pathlib.Path.home() / ".config") / "leppmesh"
    path.mkdir(parents=True, exist_ok=True)
    return path


def settings() -> QtCore.QSettings:
    return QtCore.QSettings(str(config_dir() / "leppmesh.ini"), QtCore.QSettings.Format.IniFormat)


def recovery_path() -> pathlib.Path:
    return config_dir() / "recovery.json"


def recent_files() -> list[str]:
    value = settings().value("recent_files", [])
    if isinstance(value, str):
        value = [value]
    return [str(v) for v in (value or []) if v]


def add_recent_file(path: str) -> list[str]:
    path = str(pathlib.Path(path).resolve())
    files = [path] + [f for f in recent_files() if f != path]
    files = files[:MAX_RECENT]
    s = settings()
    s.setValue("recent_files", files)
    s.sync()
    return files


def clear_recent_files() -> None:
    s = settings()
    s.setValue("recent_files", [])
    s.sync()
