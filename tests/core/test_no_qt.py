"""meshcore never imports Qt: the core must run where no display library is installed."""

from __future__ import annotations

import pathlib
import subprocess
import sys

CORE = pathlib.Path(__file__).resolve().parents[2] / "meshcore"


def test_importing_every_core_module_loads_no_qt():
    modules = sorted(
        "meshcore." + ".".join(p.relative_to(CORE).with_suffix("").parts)
        for p in CORE.rglob("*.py") if p.name not in ("__init__.py", "__main__.py"))
    code = (
        "import importlib, sys\n"
        f"for name in {modules!r}:\n"
        "    importlib.import_module(name)\n"
        "import meshcore\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
        "('PySide6', 'PyQt5', 'PyQt6', 'pyqtgraph', 'shiboken6', 'app'))\n"
        "print(','.join(bad))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == ""


def test_no_core_source_mentions_a_qt_import():
    # The one exception: `leppmesh gui` hands over to the app, importing it only then.
    allowed = {("cli.py", "from app.main import run_gui")}
    for path in CORE.rglob("*.py"):
        for line in path.read_text().splitlines():
            stripped = line.strip()
            if (path.name, stripped) in allowed:
                continue
            if stripped.startswith(("import ", "from ")):
                assert "PySide" not in stripped and "pyqtgraph" not in stripped, (path, line)
                assert not stripped.startswith(("from app", "import app")), (path, line)
