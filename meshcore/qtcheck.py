"""Print the Debian packages that Qt needs here but cannot find (nothing when all is well).

``python -m meshcore.qtcheck PLATFORM...`` checks Qt's GUI library and the named platform
plugins (``offscreen`` for the headless tests, ``xcb`` for the app on an X display). Used by
``make``: PySide6 wheels bring Qt itself, not the system libraries it loads (OpenGL,
fontconfig, xkbcommon, the xcb family). This module never imports Qt, so it runs where Qt
cannot start.
"""

from __future__ import annotations

import importlib.util
import pathlib
import subprocess
import sys

# shared library -> Debian package providing it
PACKAGES = {
    "libGL.so.1": "libgl1",
    "libEGL.so.1": "libegl1",
    "libOpenGL.so.0": "libopengl0",
    "libglib-2.0.so.0": "libglib2.0-0",
    "libgthread-2.0.so.0": "libglib2.0-0",
    "libfontconfig.so.1": "libfontconfig1",
    "libfreetype.so.6": "libfreetype6",
    "libxkbcommon.so.0": "libxkbcommon0",
    "libxkbcommon-x11.so.0": "libxkbcommon-x11-0",
    "libdbus-1.so.3": "libdbus-1-3",
    "libX11.so.6": "libx11-6",
    "libX11-xcb.so.1": "libx11-xcb1",
    "libxcb.so.1": "libxcb1",
    "libxcb-cursor.so.0": "libxcb-cursor0",
    "libxcb-icccm.so.4": "libxcb-icccm4",
    "libxcb-keysyms.so.1": "libxcb-keysyms1",
    "libxcb-shape.so.0": "libxcb-shape0",
    "libxcb-xinerama.so.0": "libxcb-xinerama0",
    "libxcb-randr.so.0": "libxcb-randr0",
    "libxcb-render-util.so.0": "libxcb-render-util0",
    "libxcb-image.so.0": "libxcb-image0",
    "libxcb-xkb.so.1": "libxcb-xkb1",
    "libxcb-shm.so.0": "libxcb-shm0",
    "libxcb-sync.so.1": "libxcb-sync1",
    "libxcb-xfixes.so.0": "libxcb-xfixes0",
    "libxcb-render.so.0": "libxcb-render0",
    "libxcb-randr.so": "libxcb-randr0",
    "libSM.so.6": "libsm6",
    "libICE.so.6": "libice6",
    "libXext.so.6": "libxext6",
    "libXrender.so.1": "libxrender1",
    "libwayland-cursor.so.0": "libwayland-cursor0",
    "libwayland-client.so.0": "libwayland-client0",
    "libwayland-egl.so.1": "libwayland-egl1",
}


def missing_packages(platforms=("offscreen",)) -> list[str]:
    """Debian packages providing the libraries that Qt's GUI library and the given platform
    plugins cannot find (a library with no known package is named as it is)."""
    spec = importlib.util.find_spec("PySide6")
    if spec is None or not spec.submodule_search_locations:
        return []
    root = pathlib.Path(list(spec.submodule_search_locations)[0])
    targets = [root / "Qt" / "lib" / "libQt6Gui.so.6", root / "QtGui.abi3.so"]
    targets += [root / "Qt" / "plugins" / "platforms" / f"libq{name}.so" for name in platforms]
    missing: set[str] = set()
    for target in targets:
        if not target.exists():
            continue
        try:
            out = subprocess.run(["ldd", str(target)], capture_output=True, text=True).stdout
        except OSError:
            return []
        for line in out.splitlines():
            if "not found" in line:
                lib = line.split("=>")[0].strip()
                missing.add(PACKAGES.get(lib, lib))
    return sorted(missing)


if __name__ == "__main__":
    pkgs = missing_packages(tuple(sys.argv[1:]) or ("offscreen",))
    if pkgs:
        print(" ".join(pkgs))
    sys.exit(0)
