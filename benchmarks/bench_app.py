"""The app's speed, offscreen, in one process: every row of issue 15's table.

Prints markdown tables:

1. A new mesh on screen, at about 1e5 and 1e6 triangles: window.meshing.set_mesh called from the
   event loop, which then goes on; the time in that call, until the canvas has painted the
   new mesh (its layers are prepared off the GUI thread, app.prepare), until the statistics
   (the angles) are in too, and the longest the event loop went without a turn meanwhile
   (the worst of the runs); beside it the same with the statistics computed beside the first
   paint (as before 79fe55d: Preparer.after_paint None), and with everything done in the GUI
   thread, as before app.prepare (then on screen and pause are one); the three alternate,
   run by run. Best of 5 (of 3 above 2e5).
2. Stepping with a redraw after each step, on meshes of about 1e4 and 1e5 triangles (the
   circles example refined to that size): Stepper.step() (refiner.step, peek, redraw of every
   visible layer, statistics) followed by processing the paint events, repeated; steps per
   second, and the time per step split up.
3. Play at 60 steps/s for 2 s on the 1e4 mesh: the rate achieved.
   (Before them: zoom and pan on the new meshes, see view_change.)
4. A long run in the worker thread (Run to end, about 1e6 triangles): the longest pause of the
   GUI thread's event loop while it runs, the result on screen (its picture prepared off the
   GUI thread and painted), and Back afterwards (the refiner's undo and the redraw, until
   the view is painted), pressed at once (the result's statistics still being computed) or
   once they are in; then when the statistics of the mesh Back shows are in.
5. The first example opened in a fresh process (a subprocess: python -m app's window, then
   the Examples menu's action, which waits for the compiled kernels when they are still
   loading): the longest pause of its event loop, and the time until it is on screen.

Run: QT_QPA_PLATFORM=offscreen .venv/bin/python benchmarks/bench_app.py [n_triangles]
[--only=new-mesh,view,stepping,play,long-run,fresh]
(n_triangles: the size of the large "new mesh" and of the long run, default 1e6; the 1e5 rows
run at a tenth of it, and the 1e5 stepping row only at the default size; --only: those
tables.)
The test meshes of table 1 come from the `triangle` package (a benchmark-only dependency).
"""

from __future__ import annotations

import os
import sys
import time

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import numpy as np  # noqa: E402


def disc_mesh(n_triangles: int):
    import triangle as tr

    from meshcore.mesh import Mesh

    n = 400
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = np.stack([np.cos(angle), np.sin(angle)], 1)
    s = np.stack([np.arange(n), (np.arange(n) + 1) % n], 1)
    area = np.pi / n_triangles * 1.5
    out = tr.triangulate({"vertices": v, "segments": s}, f"pq25a{area:.10f}")
    return Mesh.from_arrays(out["vertices"], out["triangles"],
                            np.ones(len(out["triangles"]), np.int32), out["segments"],
                            np.ones(len(out["segments"]), np.int32))


def best(f, reps=5):
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def turn(app) -> None:
    """One turn of the event loop as app.exec makes it: waiting for an event (the GIL
    released meanwhile, so that the app's worker threads run as they do in the app; a loop
    of processEvents() that returns at once would hold it), then processing what came."""
    from PySide6 import QtCore

    flags = QtCore.QEventLoop.ProcessEventsFlag
    app.processEvents(flags.AllEvents | flags.WaitForMoreEvents)


class PauseMeter:
    """Ticks of a 5 ms timer while the event loop runs: the longest gap between two is the
    longest the GUI thread went without a turn."""

    def __init__(self):
        from PySide6 import QtCore

        self.ticks = []
        self.timer = QtCore.QTimer()
        self.timer.setInterval(5)
        self.timer.timeout.connect(lambda: self.ticks.append(time.perf_counter()))

    def run(self, app, action, until, timeout=60.0):
        """Run ``action`` from the event loop, spin it until ``until()``; returns (seconds
        from the action to until(), the longest pause in seconds)."""
        from PySide6 import QtCore

        self.ticks = []
        self.timer.start()
        start = [0.0]

        def go():
            start[0] = self.started = time.perf_counter()
            action()

        QtCore.QTimer.singleShot(0, go)
        deadline = time.perf_counter() + timeout
        while (not start[0] or not until()) and time.perf_counter() < deadline:
            turn(app)
        end = time.perf_counter()
        # One more turn, so that the last pause ends with a tick.
        app.processEvents(QtCore.QEventLoop.ProcessEventsFlag.AllEvents, 5)
        self.timer.stop()
        ticks = [t for t in self.ticks if t >= start[0]]
        gaps = np.diff([start[0], *ticks, max(end, ticks[-1] if ticks else end)])
        return end - start[0], float(gaps.max()) if len(gaps) else 0.0


class PaintCounter:
    """Paints of ``widget`` (those when ``counts()`` says so, when given)."""

    def __init__(self, widget, counts=None):
        from PySide6 import QtCore

        class Filter(QtCore.QObject):
            def eventFilter(inner, obj, event):  # noqa: N805 - Qt's signature
                if event.type() == QtCore.QEvent.Type.Paint and (counts is None or counts()):
                    self.count += 1
                return False

        self.count = 0
        self.filter = Filter()
        widget.installEventFilter(self.filter)


def show_new_mesh(app, window, mesh, small, painted, meter):
    """window.meshing.set_mesh(mesh) from the event loop, after ``small`` was shown: (milliseconds
    in window.meshing.set_mesh, until on screen (the layers show it and the canvas painted it),
    until the statistics are in, the longest pause of the event loop meanwhile)."""
    window.meshing.set_mesh(small)
    while window.meshing.preparer.is_pending():
        turn(app)
    app.processEvents()
    in_call, shown, installed = [], [], []

    def on_changed():
        if window.layers.mesh_data is not None and window.layers.mesh_data.n_triangles == (
                mesh.n_triangles) and not installed:
            installed.append(painted.count)

    window.layers.changed.connect(on_changed)

    def action():
        t0 = time.perf_counter()
        window.meshing.set_mesh(mesh)
        in_call.append(time.perf_counter() - t0)

    def until():
        if installed and painted.count > installed[0] and not shown:
            shown.append(time.perf_counter())
        return bool(shown) and not window.meshing.preparer.is_pending()

    total, pause = meter.run(app, action, until)
    window.layers.changed.disconnect(on_changed)
    start = meter.started
    return 1e3 * in_call[0], 1e3 * (shown[0] - start), 1e3 * total, 1e3 * pause


def redraw(app, window, sizes) -> list[str]:
    small = disc_mesh(2000)
    window.meshing.set_mesh(small)  # warm up the compiled kernels
    window.canvas.fit((-1.05, -1.05, 1.05, 1.05))
    app.processEvents()
    painted = PaintCounter(window.canvas.viewport())
    meter = PauseMeter()
    lines = ["| triangles | in set_mesh (ms) | on screen (ms) | statistics in (ms) | "
             "longest pause (ms) | the statistics beside the paint, as before 79fe55d: on "
             "screen (ms) | all in the GUI thread: on screen = pause (ms) |",
             "|---:|---:|---:|---:|---:|---:|---:|"]
    preparer = window.meshing.preparer
    after_paint = preparer.after_paint
    off_thread = window.meshing.off_thread_triangles
    for n_target in sizes:
        mesh = disc_mesh(n_target)
        reps = 5 if n_target <= 200_000 else 3
        # The three ways alternate, run by run (the machine's load drifts).
        runs, beside, before = [], [], []
        for _ in range(reps):
            runs.append(show_new_mesh(app, window, mesh, small, painted, meter))
            preparer.after_paint = None
            beside.append(show_new_mesh(app, window, mesh, small, painted, meter))
            preparer.after_paint = after_paint
            window.meshing.off_thread_triangles = float("inf")
            before.append(show_new_mesh(app, window, mesh, small, painted, meter))
            window.meshing.off_thread_triangles = off_thread
        best_run = min(runs, key=lambda r: r[1])
        lines.append(f"| {mesh.n_triangles} | {best_run[0]:.1f} | {best_run[1]:.0f} | "
                     f"{best_run[2]:.0f} | {max(r[3] for r in runs):.0f} | "
                     f"{min(r[1] for r in beside):.0f} | {min(r[1] for r in before):.0f} |")
    return lines


def view_change(app, window, sizes, reps: int = 3) -> list[str]:
    """Zoom in (x 1.25) and pan (a tenth of the view) on a new mesh shown whole: the longest
    pause of the event loop from the change until the picture at the new view is painted,
    and that time; as the app does it (from 2e5 triangles on the picture is moved at once and
    the new one drawn in a worker, app.layers.VIEW_IN_WORKER_TRIANGLES) and redrawn in the
    GUI thread in the paint (as before), alternating; best of ``reps``."""
    layers = window.layers
    items = [layers.region_item_raster, layers.small_item, layers.mesh_item]
    painted = PaintCounter(window.canvas.viewport())
    meter = PauseMeter()
    lines = ["| triangles | change | as the app does it: on screen (ms) | longest pause (ms) "
             "| redrawn in the paint, as before: on screen = pause (ms) |",
             "|---:|---|---:|---:|---:|"]
    for n_target in sizes:
        mesh = disc_mesh(n_target)
        window.meshing.set_mesh(mesh)
        window.canvas.fit((-1.05, -1.05, 1.05, 1.05))
        while window.meshing.preparer.is_pending():
            turn(app)
        app.processEvents()
        threshold = items[0].view_in_worker_triangles
        changes = {"zoom": lambda k: window.canvas.view_box.scaleBy((0.8 ** k, 0.8 ** k)),
                   "pan": lambda k: window.canvas.view_box.translateBy(x=0.2 * k)}
        for name, change in changes.items():
            results = {True: [], False: []}
            for r in range(2 * reps):
                worker = r % 2 == 0
                for item in items:
                    item.view_in_worker_triangles = threshold if worker else float("inf")
                k = 1 if r % 4 < 2 else -1  # in and out, right and left: the same views
                start = painted.count

                def exact(start=start):
                    return painted.count > start and all(
                        item.render is None or (item._view_future is None
                                                and item._key == item.view_key())
                        for item in items)

                results[worker].append(meter.run(app, lambda k=k, c=change: c(k), exact))
            for item in items:
                item.view_in_worker_triangles = threshold
            best_worker = min(results[True])
            lines.append(f"| {mesh.n_triangles} | {name} | {1e3 * best_worker[0]:.0f} | "
                         f"{1e3 * max(p for _, p in results[True]):.0f} | "
                         f"{1e3 * min(t for t, _ in results[False]):.0f} |")
    return lines


def prepare_stepping(app, window, n_triangles: int, max_area: float):
    from meshcore.cdt import build_cdt
    from meshcore.refine import Refiner

    window.min_angle_box.setValue(30.0)
    window.max_area_box.setValue(max_area)
    window.files.open_example("circles")
    stepper = window.stepper
    # Advance (at batch speed) to the size, then step with a redraw each time.
    probe = Refiner(build_cdt(window.document.state.to_geometry()), max_area=max_area)
    while probe.mesh.n_triangles < n_triangles and probe.peek() is not None:
        probe.run_steps(max(200, n_triangles // 100))
    stepper.advance(probe.n_inserted)
    app.processEvents()
    return stepper


def stepping(app, window, targets, n_steps: int = 200) -> list[str]:
    lines = ["| triangles | steps | steps/s | refiner step+peek (ms) | redraw and statistics "
             "(ms) | paint (ms) | canvas paints |",
             "|---:|---:|---:|---:|---:|---:|---:|"]
    for n_target, max_area in targets:
        stepper = prepare_stepping(app, window, n_target, max_area)
        for _ in range(3):  # the first steps of a session pack the refiner's state
            stepper.step()
            app.processEvents()
        painted = PaintCounter(window.canvas.viewport())
        n_triangles = stepper.session.refiner.mesh.n_triangles
        parts = {"refiner": 0.0, "window": 0.0, "paint": 0.0}
        r = stepper.session.refiner
        original_step, original_peek = r.step, r.peek

        def timed(f, key, parts=parts):
            def g(*args, **kwargs):
                t0 = time.perf_counter()
                out = f(*args, **kwargs)
                parts[key] += time.perf_counter() - t0
                return out
            return g

        r.step, r.peek = timed(original_step, "refiner"), timed(original_peek, "refiner")
        t0 = time.perf_counter()
        taken = 0
        for _ in range(n_steps):
            t1 = time.perf_counter()
            if stepper.step() is None:
                break
            taken += 1
            t2 = time.perf_counter()
            parts["window"] += t2 - t1
            app.processEvents()
            parts["paint"] += time.perf_counter() - t2
        elapsed = time.perf_counter() - t0
        del r.step, r.peek
        parts["window"] -= parts["refiner"]
        per = {k: 1e3 * v / max(taken, 1) for k, v in parts.items()}
        lines.append(f"| {n_triangles} | {taken} | {taken / elapsed:.0f} | "
                     f"{per['refiner']:.2f} | {per['window']:.1f} | {per['paint']:.1f} | "
                     f"{painted.count} |")
    return lines


def play(app, window, n_target: int, max_area: float, rate: int = 60,
         seconds: float = 2.0) -> list[str]:
    from PySide6 import QtCore

    stepper = prepare_stepping(app, window, n_target, max_area)
    stepper.step()
    app.processEvents()
    stepper.speed.setValue(rate)
    start = stepper.session.refiner.n_inserted
    t0 = time.perf_counter()
    stepper.toggle_play(True)
    while time.perf_counter() - t0 < seconds and stepper.playing:
        app.processEvents(QtCore.QEventLoop.ProcessEventsFlag.AllEvents, 5)
    elapsed = time.perf_counter() - t0
    stepper.stop()
    taken = stepper.session.refiner.n_inserted - start
    stepper.speed.setValue(10)
    return ["| triangles | rate set (steps/s) | steps | seconds | rate achieved (steps/s) |",
            "|---:|---:|---:|---:|---:|",
            f"| {stepper.session.refiner.mesh.n_triangles} | {rate} | {taken} | {elapsed:.2f} | "
            f"{taken / elapsed:.1f} |"]


LONG_RUN_HEADER = [
    "| triangles | run to end in the worker (s) | longest GUI pause meanwhile (ms) "
    "| median tick gap (ms) | the result on screen after (s) | longest pause meanwhile (ms) "
    "| Back pressed | Back after it, on screen (ms) | longest pause in Back (ms) "
    "| its statistics in after (ms) |",
    "|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|",
]


def long_run(app, window, wait_statistics: bool, max_area: float = 0.00045) -> str:
    """Run to end in the worker, then Back once the result is on screen (its picture
    delivered by app.prepare and painted): at once, while its statistics are still being
    computed (``wait_statistics`` False), or once they are in. One table row."""
    from PySide6 import QtCore

    window.min_angle_box.setValue(30.0)
    window.max_area_box.setValue(max_area)
    window.files.open_example("circles")
    stepper = window.stepper
    preparer = window.meshing.preparer
    ticks = []
    timer = QtCore.QTimer()
    timer.setInterval(5)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    idle, done = [], []
    stepper.busyChanged.connect(lambda busy: None if busy else idle.append(time.perf_counter()))

    def result_shown():
        # The layers show the run's result (its picture prepared by app.prepare).
        return bool(done) and window.layers.mesh_data is window.session.mesh_data and not (
            preparer.is_pending() and "display" not in preparer.pending.delivered)

    painted = PaintCounter(window.canvas.viewport(), result_shown)
    stepper.runFinished.connect(lambda: done.append(time.perf_counter()))
    timer.start()
    t0 = time.perf_counter()
    stepper.run_to_end()
    # The result is on screen once it is shown and painted.
    while not painted.count:
        turn(app)
    on_screen = time.perf_counter()
    timer.stop()
    # Pauses of the GUI thread while the worker runs (up to the moment the result arrives);
    # the redraw of the result that follows is counted on its own.
    during = [t for t in ticks if t <= idle[0]]
    gaps = np.diff([t0, *during, idle[0]])
    drawing = np.diff([idle[0], *[t for t in ticks if idle[0] < t <= on_screen], on_screen])
    if wait_statistics:
        while preparer.is_pending():
            turn(app)
    computing = preparer.is_pending()
    n_triangles = stepper.session.refiner.mesh.n_triangles
    done.clear()
    painted = PaintCounter(window.canvas.viewport())
    target = stepper.session.refiner.n_inserted - 1
    meter = PauseMeter()
    back, back_pause = meter.run(
        app, stepper.back,
        lambda: (not stepper.busy and stepper.session.refiner.n_inserted == target
                 and painted.count > 0))
    while preparer.is_pending():
        turn(app)
    statistics = time.perf_counter() - meter.started
    window.max_area_box.setValue(0.0)
    when = "at once (statistics computing)" if computing else "once the statistics are in"
    return (f"| {n_triangles} | {idle[0] - t0:.2f} | {1e3 * gaps.max():.0f} | "
            f"{1e3 * np.median(gaps):.1f} | {on_screen - idle[0]:.2f} | "
            f"{1e3 * drawing.max():.0f} | {when} | {1e3 * back:.0f} | {1e3 * back_pause:.0f} | "
            f"{1e3 * statistics:.0f} |")


FRESH = """
import json, os, sys, time
t_start = time.perf_counter()
sys.path.insert(0, {root!r})
from PySide6 import QtCore, QtWidgets
app = QtWidgets.QApplication([])
from app.main_window import MainWindow
window = MainWindow(autosave_seconds=0)
window.resize(1280, 800)
window.show()
app.processEvents()
t_window = time.perf_counter()
try:
    from app import warmup
except ImportError:  # an app without one (the script also times older versions)
    warmup = None
if {wait!r} and warmup is not None:
    ready = []
    warmup.when_ready(lambda: ready.append(time.perf_counter()))
    while not ready:
        app.processEvents(QtCore.QEventLoop.ProcessEventsFlag.AllEvents, 20)
t_ready = time.perf_counter()
sys.path.insert(0, {bench!r})
from bench_app import PauseMeter, PaintCounter
painted = PaintCounter(window.canvas.viewport())
shown = []
def action():
    # The Examples menu's action (window.files since the controllers' split, 2848434;
    # looked for on window alone, this fell back to open_example and so timed the wait for
    # the kernels in the GUI thread, which the menu does not do).
    owner = window.files if hasattr(window, "files") else window
    opener = getattr(owner, "open_example_when_ready", None) or owner.open_example
    opener({name!r})
    shown.append(painted.count)
ready_at = []
def until():
    if not ready_at and window.stepper.session.refiner is not None:
        ready_at.append(painted.count)
    return bool(ready_at) and painted.count > ready_at[0]
on_screen, pause = PauseMeter().run(app, action, until)
window.stepper.shutdown()
window.document.set_clean()
print(json.dumps({{"window": t_window - t_start, "ready": t_ready - t_window,
                  "on_screen": on_screen, "pause": pause}}))
"""


GUI_START = """
import json, sys, time
sys.path.insert(0, {root!r})
from types import SimpleNamespace
import numpy as np
from PySide6 import QtCore, QtWidgets
app = QtWidgets.QApplication([])
t_start = time.perf_counter()
ticks, shown = [], []


def event_loop():
    # app.exec's stand-in: the event loop for 8 s, timing its pauses and the example's arrival.
    timer = QtCore.QTimer()
    timer.setInterval(5)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    timer.start()
    window = [w for w in app.topLevelWidgets() if type(w).__name__ == "MainWindow"][0]
    t0 = time.perf_counter()
    flags = QtCore.QEventLoop.ProcessEventsFlag
    while time.perf_counter() - t0 < 8.0:
        app.processEvents(flags.AllEvents | flags.WaitForMoreEvents)
        if not shown and window.stepper.session.refiner is not None:
            shown.append(time.perf_counter())
    window.stepper.shutdown()
    window.document.set_clean()
    gaps = np.diff([t0, *ticks])
    print(json.dumps({{"window": t0 - t_start, "on_screen": (shown[0] - t0) if shown else -1,
                      "pause": float(gaps.max())}}))
    return 0


app.exec = event_loop
from app.main import run_gui
run_gui(SimpleNamespace(example={name!r}, open=None, steps=None, screenshot=None, record=None,
                        layers=None, view=None, hover=None))
"""


def _warmup():
    """app.warmup, or None in an app without it (the script also times older versions)."""
    try:
        from app import warmup
    except ImportError:
        return None
    return warmup


def fresh_process(name: str = "spiral") -> list[str]:
    """The example opened at once when the window is up, opened once the background warm-up
    (app.warmup) is done, and opened as ``leppmesh gui --example`` opens it (app.main.run_gui,
    its event loop timed for 8 s), each in a fresh process."""
    import json
    import subprocess

    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    lines = ["| example | opened | window up (s) | warm-up after it (s) | example on screen, "
             "ready to step (ms) | longest pause (ms) |",
             "|---|---|---:|---:|---:|---:|"]
    for wait in (False, True, "gui"):
        code = (GUI_START.format(root=root, name=name) if wait == "gui" else
                FRESH.format(root=root, bench=os.path.dirname(os.path.abspath(__file__)),
                             name=name, wait=wait))
        env = {**os.environ, "QT_QPA_PLATFORM": "offscreen"}
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=env, timeout=600)
        if out.returncode != 0:
            raise RuntimeError(out.stderr.strip().splitlines()[-1] if out.stderr
                               else "failed")
        got = json.loads(out.stdout.strip().splitlines()[-1])
        how = {False: "from the menu at once", True: "after the warm-up",
               "gui": "by leppmesh gui"}[wait]
        ready = f"{got['ready']:.2f}" if "ready" in got else "-"
        lines.append(f"| {name} | {how} | {got['window']:.2f} | {ready} | "
                     f"{1e3 * got['on_screen']:.0f} | {1e3 * got['pause']:.0f} |")
    return lines


SECTIONS = ("new-mesh", "view", "stepping", "play", "long-run", "fresh")


def main(argv: list[str]) -> int:
    if any(a in ("-h", "--help") for a in argv[1:]):
        print(__doc__)
        return 0
    args = [a for a in argv[1:] if not a.startswith("--only=")]
    if args and not args[0].isdigit():
        print(f"bench_app.py: the size must be a number of triangles, not {args[0]!r} "
              "(see --help)", file=sys.stderr)
        return 2
    only = [a.split("=", 1)[1].split(",") for a in argv[1:] if a.startswith("--only=")]
    sections = set(only[0]) if only else set(SECTIONS)
    unknown = sections - set(SECTIONS)
    if unknown:
        print(f"bench_app.py: unknown section {sorted(unknown)[0]!r} (of {', '.join(SECTIONS)})",
              file=sys.stderr)
        return 2
    n_target = int(args[0]) if args else 1_000_000
    from PySide6 import QtWidgets

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    from app.main_window import MainWindow

    window = MainWindow(autosave_seconds=0)
    window.resize(1280, 800)
    window.show()
    app.processEvents()
    # The background warm-up (app.warmup) would share the CPU with the first rows.
    warmup = _warmup()
    while warmup is not None and not warmup.done():
        app.processEvents()
        time.sleep(0.01)
    full = n_target >= 1_000_000
    from meshcore import _compile

    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    aot = "present" if _compile.load_aot() is not None else "absent (numba's JIT serves)"
    lines = [f"Load average at the start: {load} (2 cores, shared); the ahead-of-time "
             f"module meshcore._aot: {aot}.", ""]
    if "new-mesh" in sections:
        lines += ["A new mesh on screen (best of 5; of 3 above 2e5 triangles):", "",
                  *redraw(app, window, [n_target // 10, n_target]), ""]
    if "view" in sections:
        lines += ["Zoom and pan (best of 3; each alternates with a redraw in the paint):", "",
                  *view_change(app, window, [n_target // 10, n_target]), ""]
    targets = [(10_000, 0.03)] + ([(100_000, 0.003)] if full else [])
    if "stepping" in sections:
        lines += ["Stepping with a redraw after each step:", "",
                  *stepping(app, window, targets), ""]
    if "play" in sections:
        lines += ["Play (at the rate set, for 2 s):", "", *play(app, window, 10_000, 0.03),
                  ""]
    if "long-run" in sections:
        # (About n_target triangles: the circles example at this max area gives 871,740 at
        # 1e6.)
        area = 0.00045 * 1_000_000 / n_target
        lines += ["A long run in the worker thread, then Back:", "", *LONG_RUN_HEADER,
                  long_run(app, window, wait_statistics=False, max_area=area),
                  long_run(app, window, wait_statistics=True, max_area=area), ""]
    if "fresh" in sections:
        lines += ["The first example opened in a fresh process:", "", *fresh_process()]
    print("\n".join(lines))
    window.stepper.shutdown()
    window.document.set_clean()
    window.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
