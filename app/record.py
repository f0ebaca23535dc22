"""Record the refinement as an animation, for demos: File > Record steps..., and
``leppmesh gui --record FILE --steps A:B``.

From the step the session is at, the window takes real refinement steps (the stepper's Step,
or its batch-speed advance when a frame covers several steps) up to a chosen step, or to the
end of the phase the next step belongs to, or to the end; before the first step and after
every ``every`` steps it renders the canvas (the layers as they are on screen, the next step's
plan drawn) at the chosen size, with the next step's description as a caption underneath.

Formats, by the file's extension: ``.gif`` and ``.png`` (an animated PNG) through Pillow;
``.mp4`` (H.264) through ffmpeg when an encoder is installed (the imageio-ffmpeg package's, or
``ffmpeg`` on the PATH). Frames go to a temporary directory as they are made (a long recording
does not hold them all in memory) and the animation is written to a temporary file renamed
into place, so a failed or cancelled recording leaves no half-written file.
"""

from __future__ import annotations

import collections.abc
import contextlib
import os
import pathlib
import shutil
import subprocess
import tempfile
from dataclasses import dataclass

from PySide6 import QtCore, QtGui, QtWidgets

FORMATS = {".gif": "GIF", ".png": "PNG", ".apng": "PNG", ".mp4": "MP4"}
RECORD_FILTER = ("Animated GIF (*.gif);;Animated PNG (*.png);;MP4 video (*.mp4)")
# A recording longer than this many frames is refused before it starts (where the count is
# known) or stopped there: ask for more steps per frame instead. Pillow holds every frame of a
# GIF or an animated PNG in memory while it writes the file (a 640x480 frame: about 1 MB).
MAX_FRAMES = 1500
# The last frame stays on screen this long (seconds), so a looping GIF shows where it got.
HOLD_LAST = 1.5


class RecordError(Exception):
    """A recording that cannot be made; the message says why, for the user."""


@dataclass
class RecordOptions:
    """``to``: the step number to reach (the number of points inserted), "phase" (the end of
    the phase of the next step) or "end"; ``size`` (width, height) of each frame in pixels,
    caption included; ``fps`` frames per second; ``every``: steps per frame."""

    path: str
    to: int | str = "phase"
    size: tuple[int, int] = (640, 480)
    fps: float = 10.0
    every: int = 1

    def check(self) -> None:
        suffix = pathlib.Path(self.path).suffix.lower()
        if suffix not in FORMATS:
            raise RecordError(f"{self.path}: the extension says the format: .gif, .png "
                              "(animated PNG) or .mp4")
        width, height = self.size
        if not (16 <= width <= 4096 and 16 <= height <= 4096):
            raise RecordError(f"frame size {width}x{height}: each side 16 to 4096 pixels")
        if not 0.1 <= self.fps <= 100:
            raise RecordError(f"{self.fps:g} frames per second: 0.1 to 100")
        if self.every < 1:
            raise RecordError("steps per frame: at least 1")
        if isinstance(self.to, str) and self.to not in ("phase", "end"):
            raise RecordError(f"record to {self.to!r}: a step number, 'phase' or 'end'")


def parse_steps(text: str) -> tuple[int, int | str]:
    """``--steps A:B`` for a recording: start after step A (0: the triangulation), record up
    to B, a step number, ``phase`` or ``end`` (``A:`` is ``A:end``). ValueError with a message
    for the user otherwise."""
    first, sep, last = str(text).partition(":")
    if not sep:
        raise ValueError(f"--steps {text!r}: with --record give A:B (steps A to B; B may be "
                         "'phase' or 'end')")
    try:
        start = int(first) if first.strip() else 0
    except ValueError:
        raise ValueError(f"--steps {text!r}: A must be a whole number") from None
    last = last.strip() or "end"
    if last in ("phase", "end"):
        return start, last
    try:
        stop = int(last)
    except ValueError:
        raise ValueError(f"--steps {text!r}: B must be a step number, 'phase' or 'end'") \
            from None
    if start < 0 or stop <= start:
        raise ValueError(f"--steps {text!r}: need 0 <= A < B")
    return start, stop


def parse_size(text: str) -> tuple[int, int]:
    width, sep, height = str(text).lower().partition("x")
    try:
        size = (int(width), int(height))
    except ValueError:
        size = None
    if not sep or size is None:
        raise ValueError(f"--size {text!r}: WIDTHxHEIGHT in pixels, like 640x480")
    return size


def mp4_encoder() -> str | None:
    """The ffmpeg to encode MP4 with: imageio-ffmpeg's, else ``ffmpeg`` on the PATH."""
    try:
        import imageio_ffmpeg
    except ImportError:
        return shutil.which("ffmpeg")
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return shutil.which("ffmpeg")


# -- frames -----------------------------------------------------------------------------------
def caption_font(width: int) -> QtGui.QFont:
    font = QtWidgets.QApplication.font()
    font.setPixelSize(max(10, min(22, round(width / 40))))
    return font


def _coarsening_reason(removed: int, min_angle: float) -> str:
    """What the coarsening's step says when it removed ``removed`` vertices (the core's
    sentence, meshcore.refine)."""
    from meshcore.refine import coarsening_reason

    return coarsening_reason(min_angle, removed)


def longest_caption() -> str:
    """A caption as long as the longest step description (of either phase, with the longest
    case reason and kind of point of the core's tables, a seven-digit triangle, a long
    point): the caption band has room for it wrapped at the frame's width, so that no
    caption is cut short."""
    from meshcore.refinement.state import CASE_TEXT, WHERE_TEXT, Case

    from .model.stepping import describe

    lepp_cases = (Case.BAD_ANGLE, Case.TOO_LARGE)

    def longest(cases) -> str:
        return max((CASE_TEXT[case].reason.format(min_angle=29.5) for case in cases), key=len)

    how = max((phrase for _label, phrase in WHERE_TEXT.values()), key=len)
    obtuse_cases = [case for case in Case if case not in (Case.NONE, *lepp_cases)]
    candidates = [
        ("lepp", f"triangle 9999999 has {longest(lepp_cases)}; its Lepp has 9999 "
                 f"triangles; inserting {how}"),
        ("obtuse", f"triangle 9999999 has {longest(obtuse_cases)}; inserting a point on "
                   "that edge"),
        ("coarsen", _coarsening_reason(9999999, 29.5))]
    # (The coarsening's step has no point.)
    return max((describe({"step": 999999, "phase": phase, "reason": reason,
                          "point": None if phase == "coarsen" else (-0.00012345, -0.00012345)})
                for phase, reason in candidates), key=len)


CAPTION_FLAGS = int(QtCore.Qt.AlignmentFlag.AlignLeft | QtCore.Qt.AlignmentFlag.AlignTop
                    | QtCore.Qt.TextFlag.TextWordWrap)


def _caption_margin(metrics: QtGui.QFontMetrics) -> int:
    return max(4, metrics.height() // 3)


def caption_lines(width: int, height: int) -> int:
    """Lines in the caption band of a width x height frame: as many as the longest caption
    takes wrapped at that width (two at least), up to half the frame's height."""
    metrics = QtGui.QFontMetrics(caption_font(width))
    text_width = max(1, width - 2 * _caption_margin(metrics))
    needed = metrics.boundingRect(QtCore.QRect(0, 0, text_width, 100_000), CAPTION_FLAGS,
                                  longest_caption()).height()
    lines = max(2, -(-needed // metrics.lineSpacing()))
    room = (height // 2 - 2 * _caption_margin(metrics)) // metrics.lineSpacing()
    return max(1, min(lines, room))


def caption_band(width: int, height: int) -> int:
    """The height of the caption band under each frame: its lines and a margin."""
    metrics = QtGui.QFontMetrics(caption_font(width))
    return (caption_lines(width, height) * metrics.lineSpacing()
            + 2 * _caption_margin(metrics))


def fitted_caption(width: int, height: int, caption: str) -> str:
    """The caption as drawn: wrapped at the frame's width, cut short (with an ellipsis)
    only where it needs more lines than the band has."""
    metrics = QtGui.QFontMetrics(caption_font(width))
    margin = _caption_margin(metrics)
    text_width = max(1, width - 2 * margin)
    room = caption_lines(width, height) * metrics.lineSpacing() + metrics.lineSpacing() // 2
    bounds = QtCore.QRect(0, 0, text_width, 100_000)
    text = caption
    while len(text) > 8 and metrics.boundingRect(bounds, CAPTION_FLAGS, text).height() > room:
        text = text[: int(len(text) * 0.9)].rstrip() + "\N{HORIZONTAL ELLIPSIS}"
    return text


def render_frame(canvas, size: tuple[int, int], caption: str) -> QtGui.QImage:
    """The canvas's view at ``size`` (width, height), the caption (wrapped, see
    fitted_caption) in a band underneath."""
    width, height = size
    font = caption_font(width)
    metrics = QtGui.QFontMetrics(font)
    margin = _caption_margin(metrics)
    band = caption_band(width, height)
    text_rect = QtCore.QRect(margin, height - band + margin, width - 2 * margin,
                             band - 2 * margin)
    text = fitted_caption(width, height, caption)
    image = QtGui.QImage(width, height, QtGui.QImage.Format.Format_RGB32)
    image.fill(QtGui.QColor("white"))
    painter = QtGui.QPainter(image)
    try:
        painter.setRenderHint(QtGui.QPainter.RenderHint.Antialiasing)
        painter.setRenderHint(QtGui.QPainter.RenderHint.TextAntialiasing)
        target = QtCore.QRectF(0, 0, width, height - band)
        source = canvas.viewport().rect()
        canvas.render(painter, target, source, QtCore.Qt.AspectRatioMode.KeepAspectRatio)
        painter.fillRect(QtCore.QRect(0, height - band, width, band), QtGui.QColor("#f1f3f5"))
        painter.setPen(QtGui.QColor("#ced4da"))
        painter.drawLine(0, height - band, width, height - band)
        painter.setPen(QtGui.QColor("#212529"))
        painter.setFont(font)
        painter.drawText(text_rect, CAPTION_FLAGS, text)
    finally:
        painter.end()
    return image


@contextlib.contextmanager
def canvas_sized(window, size: tuple[int, int]):
    """The canvas at the frame's picture size while recording (drawn 1:1, not scaled), the
    same area of the plane shown; as it was afterwards."""
    canvas = window.canvas
    width, height = size
    picture = (width, height - caption_band(width, height))
    frame = 2 * canvas.frameWidth()
    before = (canvas.minimumSize(), canvas.maximumSize())
    # The docks give way to the fixed canvas; the window's saved state puts them back.
    window_state, window_size = window.saveState(), window.size()
    (x0, x1), (y0, y1) = canvas.view_box.viewRange()
    app = QtWidgets.QApplication.instance()
    canvas.setFixedSize(picture[0] + frame, picture[1] + frame)
    for _ in range(3):
        app.processEvents()
    canvas.view_box.setRange(xRange=(x0, x1), yRange=(y0, y1), padding=0)
    app.processEvents()
    try:
        yield
    finally:
        canvas.setMinimumSize(before[0])
        canvas.setMaximumSize(before[1])
        window.resize(window_size)
        window.restoreState(window_state)
        for _ in range(3):
            app.processEvents()
        canvas.view_box.setRange(xRange=(x0, x1), yRange=(y0, y1), padding=0)


def _to_pil(image: QtGui.QImage):
    from PIL import Image

    rgb = image.convertToFormat(QtGui.QImage.Format.Format_RGB888)
    data = bytes(rgb.constBits())[: rgb.sizeInBytes()]
    return Image.frombuffer("RGB", (rgb.width(), rgb.height()), data, "raw", "RGB",
                            rgb.bytesPerLine(), 1)


# -- writers ----------------------------------------------------------------------------------
class _PillowWriter:
    """GIF or animated PNG: frames kept as PNG files, assembled by Pillow at the end."""

    def __init__(self, path: pathlib.Path, fps: float, fmt: str):
        self.path, self.fps, self.fmt = path, fps, fmt
        self.tmp = tempfile.TemporaryDirectory(prefix="leppmesh-record-")
        self.n = 0

    def add(self, image: QtGui.QImage) -> None:
        if not image.save(os.path.join(self.tmp.name, f"{self.n:06d}.png"), "PNG", 100):
            raise RecordError("cannot keep a frame in the temporary directory")
        self.n += 1

    def _frame(self, k: int):
        from PIL import Image

        with Image.open(os.path.join(self.tmp.name, f"{k:06d}.png")) as frame:
            frame.load()
            if self.fmt == "GIF":
                # A palette of the frame's own colours, made fast (the drawing has few):
                # about 4 times quicker than Pillow's conversion when it writes an RGB frame.
                return frame.convert("RGB").quantize(255, Image.Quantize.FASTOCTREE)
            return frame.convert("RGB")

    def finish(self) -> None:
        step = round(1000 / self.fps)
        durations = [step] * self.n
        durations[-1] = max(step, round(1000 * HOLD_LAST))
        partial = self.path.with_name(f".{self.path.name}.partial")
        first = self._frame(0)
        # A sequence (Pillow's APNG writer takes no iterator) that reads each frame back
        # when Pillow gets to it.
        rest = _LazyFrames(self._frame, self.n - 1)
        options = {"save_all": True, "append_images": rest, "loop": 0,
                   "duration": durations if self.n > 1 else durations[0]}
        if self.fmt == "GIF":
            options["optimize"] = False
        first.save(partial, format=self.fmt, **options)
        os.replace(partial, self.path)
        self.tmp.cleanup()

    def abort(self) -> None:
        self.tmp.cleanup()


class _LazyFrames(collections.abc.Sequence):
    def __init__(self, load, n: int):
        self.load, self.n = load, n

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(self.n))]
        if not 0 <= k < self.n:
            raise IndexError(k)
        return self.load(k + 1)


class _FfmpegWriter:
    """MP4 (H.264): raw frames piped to ffmpeg as they come."""

    def __init__(self, path: pathlib.Path, fps: float, size: tuple[int, int]):
        exe = mp4_encoder()
        if exe is None:
            raise RecordError("MP4 needs an encoder: install imageio-ffmpeg (pip) or ffmpeg; "
                              "GIF and animated PNG need only Pillow")
        self.path = path
        self.partial = path.with_name(f".{path.name}.partial.mp4")
        # yuv420p, which every player takes, needs even sides.
        self.size = (size[0] - size[0] % 2, size[1] - size[1] % 2)
        self.fps = fps
        self.n = 0
        self.last = None
        self.process = subprocess.Popen(
            [exe, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
             "-s", f"{self.size[0]}x{self.size[1]}", "-r", f"{fps:g}", "-i", "-",
             "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart",
             str(self.partial)],
            stdin=subprocess.PIPE, stderr=subprocess.PIPE)

    def _write(self, image: QtGui.QImage) -> None:
        rgb = image.copy(0, 0, *self.size).convertToFormat(QtGui.QImage.Format.Format_RGB888)
        row = 3 * self.size[0]
        bits = bytes(rgb.constBits())
        data = b"".join(bits[y * rgb.bytesPerLine(): y * rgb.bytesPerLine() + row]
                        for y in range(self.size[1]))
        try:
            self.process.stdin.write(data)
        except BrokenPipeError:
            raise RecordError(f"ffmpeg stopped: {self._errors()}") from None

    def add(self, image: QtGui.QImage) -> None:
        self._write(image)
        self.last = image
        self.n += 1

    def _errors(self) -> str:
        try:
            return (self.process.stderr.read() or b"").decode(errors="replace").strip()[-300:]
        except (OSError, ValueError):
            return ""

    def finish(self) -> None:
        for _ in range(max(0, round(self.fps * HOLD_LAST) - 1)):
            self._write(self.last)
        self.process.stdin.close()
        if self.process.wait() != 0 or not self.partial.exists():
            errors = self._errors()
            self.partial.unlink(missing_ok=True)
            raise RecordError(f"ffmpeg failed: {errors or 'no message'}")
        os.replace(self.partial, self.path)

    def abort(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        self.partial.unlink(missing_ok=True)


def _writer(options: RecordOptions):
    path = pathlib.Path(options.path)
    fmt = FORMATS[path.suffix.lower()]
    if fmt == "MP4":
        return _FfmpegWriter(path, options.fps, options.size)
    return _PillowWriter(path, options.fps, fmt)


# -- driving the stepper ------------------------------------------------------------------------
@dataclass
class RecordResult:
    path: str
    frames: int
    first_step: int
    last_step: int
    cancelled: bool = False


def record(window, options: RecordOptions, progress=None, writing=None) -> RecordResult:
    """Record from the step the window's session is at (one is started from the geometry when
    there is none). ``progress(frames, step)`` is called after each frame; it returns True to
    stop (the frames so far are written). ``writing(frames)`` is called before the file is
    assembled (seconds, for a long GIF). Raises RecordError."""
    from .stepper import describe

    options.check()
    stepper = window.stepper
    if stepper.busy:
        raise RecordError("a run is in progress: wait for it or cancel it (Esc)")
    if stepper.session.has_session and window.meshing.is_outdated():
        stepper.clear()
    if stepper.session.refiner is None:
        if stepper.session.pending_end:
            raise RecordError("the refinement is at its end (after Mesh): nothing is left to "
                              "record; Reset (Ctrl+R) goes back to the triangulation")
        if not window.meshing.start_stepping():
            raise RecordError(window.message_label.fullText() or "no geometry to step")
    refiner = stepper.session.refiner
    first = refiner.n_inserted
    peek = refiner.peek()
    if peek is None:
        raise RecordError("the refinement is finished: nothing is left to record")
    phase = peek.get("phase")
    if isinstance(options.to, int):
        if options.to <= first:
            raise RecordError(f"the session is at step {first}: record to a later step")
        if (options.to - first) // options.every + 1 > MAX_FRAMES:
            raise RecordError(f"{options.to - first} steps at {options.every} per frame is "
                              f"more than {MAX_FRAMES} frames: take more steps per frame")

    def more() -> int:
        """Steps to take before the next frame (0: the recording is done)."""
        upcoming = refiner.peek()
        if upcoming is None:
            return 0
        if options.to == "phase" and upcoming.get("phase") != phase:
            return 0
        if isinstance(options.to, int):
            return min(options.every, options.to - refiner.n_inserted)
        return options.every

    def caption() -> str:
        upcoming = refiner.peek()
        if upcoming is None:
            return f"Refinement finished: {refiner.n_inserted} points inserted"
        if options.to == "phase" and upcoming.get("phase") != phase:
            return f"End of the phase: {refiner.n_inserted} points inserted"
        return describe(upcoming)

    app = QtWidgets.QApplication.instance()
    writer = _writer(options)
    cancelled = False
    try:
        with canvas_sized(window, options.size):
            cancelled = _frames(window, refiner, writer, options, more, caption, progress, app)
        if writing is not None:
            writing(writer.n)
        writer.finish()
    except BaseException:
        writer.abort()
        raise
    return RecordResult(options.path, writer.n, first, refiner.n_inserted, cancelled)


def _frames(window, refiner, writer, options, more, caption, progress, app) -> bool:
    """The recording loop: a frame, then the steps to the next; True when stopped early."""
    stepper = window.stepper
    while True:
        app.processEvents()
        window.meshing.preparer.finish()  # a new mesh is on screen before its frame is taken
        writer.add(render_frame(window.canvas, options.size, caption()))
        if progress is not None and progress(writer.n, refiner.n_inserted):
            return True
        n = more()
        if n <= 0 or writer.n >= MAX_FRAMES:
            return False
        if n == 1 or options.to == "phase":
            # One by one in a phase: its end shows only in the next step's plan.
            for _ in range(n):
                if stepper.step() is None or more() <= 0:
                    break
        else:
            stepper.advance(n)


# -- the dialog --------------------------------------------------------------------------------
def ask_options(parent, at_step: int, suggested: str = "") -> RecordOptions | None:
    """The Record dialog: file, up to which step, frame size, rate, steps per frame."""
    dialog = QtWidgets.QDialog(parent)
    dialog.setWindowTitle("Record steps")
    form = QtWidgets.QFormLayout(dialog)
    path_box = QtWidgets.QLineEdit(suggested or str(pathlib.Path.home() / "leppmesh.gif"))
    browse = QtWidgets.QPushButton("Browse...")
    row = QtWidgets.QHBoxLayout()
    row.addWidget(path_box, 1)
    row.addWidget(browse)

    def pick():
        path, chosen = QtWidgets.QFileDialog.getSaveFileName(dialog, "Record to",
                                                             path_box.text(), RECORD_FILTER)
        if path:
            from .dialogs import with_suffix

            path_box.setText(with_suffix(path, RECORD_FILTER, chosen)[0])

    browse.clicked.connect(pick)
    form.addRow("file", row)
    until = QtWidgets.QComboBox()
    until.addItems(["the end of the phase", "the end of the refinement", "step number"])
    step_box = QtWidgets.QSpinBox()
    step_box.setRange(at_step + 1, 100_000_000)
    step_box.setValue(at_step + 50)
    step_box.setEnabled(False)
    until.currentIndexChanged.connect(lambda i: step_box.setEnabled(i == 2))
    form.addRow(f"from step {at_step} to", until)
    form.addRow("step", step_box)
    width, height = QtWidgets.QSpinBox(), QtWidgets.QSpinBox()
    for box, value in ((width, 640), (height, 480)):
        box.setRange(16, 4096)
        box.setValue(value)
    size = QtWidgets.QHBoxLayout()
    size.addWidget(width)
    size.addWidget(QtWidgets.QLabel("x"))
    size.addWidget(height)
    form.addRow("frame size (pixels)", size)
    fps = QtWidgets.QDoubleSpinBox()
    fps.setRange(0.1, 100)
    fps.setValue(10)
    form.addRow("frames per second", fps)
    every = QtWidgets.QSpinBox()
    every.setRange(1, 1_000_000)
    every.setValue(1)
    form.addRow("steps per frame", every)
    buttons = QtWidgets.QDialogButtonBox(QtWidgets.QDialogButtonBox.StandardButton.Ok
                                         | QtWidgets.QDialogButtonBox.StandardButton.Cancel)
    buttons.accepted.connect(dialog.accept)
    buttons.rejected.connect(dialog.reject)
    form.addRow(buttons)
    if dialog.exec() != QtWidgets.QDialog.DialogCode.Accepted:
        return None
    to = {0: "phase", 1: "end"}.get(until.currentIndex(), step_box.value())
    return RecordOptions(path_box.text().strip(), to, (width.value(), height.value()),
                         fps.value(), every.value())


def record_from_window(window) -> bool:
    """File > Record steps...: ask, record with a progress dialog (Cancel keeps the frames
    made so far), report in the status bar. A file named without an extension is a GIF, as
    Save As and the exports add theirs."""
    from .dialogs import with_suffix

    stepper = window.stepper
    at = stepper.session.refiner.n_inserted if stepper.session.refiner is not None else 0
    options = window.dialogs.record_options(at)
    if options is None:
        return False
    options.path, added = with_suffix(options.path, RECORD_FILTER)
    dialog = window.dialogs.record_progress()

    def progress(frames, step):
        window.show_message(f"Recording: {frames} frames, at step {step}")
        if dialog is not None:
            dialog.setLabelText(f"Recording: {frames} frames, at step {step}")
            return dialog.wasCanceled()
        return False

    def writing(frames):
        text = f"Writing {frames} frames to {options.path}..."
        window.show_message(text)
        if dialog is not None:
            dialog.setLabelText(text)
            dialog.setCancelButton(None)
        QtWidgets.QApplication.processEvents()

    try:
        result = record(window, options, progress, writing)
    except (RecordError, OSError) as error:
        # The progress window goes first: it stood beside the error box, still "Recording...".
        if dialog is not None:
            dialog.close()
        window.show_message(f"Cannot record: {error}")
        window.dialogs.error("Cannot record", str(error))
        return False
    if dialog is not None:
        dialog.close()
    window.show_message(
        f"Recorded steps {result.first_step} to {result.last_step} ({result.frames} frames"
        f"{', stopped early' if result.cancelled else ''}) to {result.path}"
        + (f" ({added} added: no extension was given)" if added else ""))
    return True
