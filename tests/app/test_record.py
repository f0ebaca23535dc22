"""Recording the refinement as an animation (app/record.py): from the window's File > Record
steps... (the dialog scripted) and from ``leppmesh gui --record FILE --steps A:B``; the files
are opened with Pillow (frame count, size, frames that differ) or counted by ffmpeg."""

import numpy as np
import pytest
from PIL import Image, ImageSequence

from app.record import RecordOptions, mp4_encoder, parse_steps
from meshcore import cli


def frames_of(path):
    with Image.open(path) as im:
        frames = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(im)]
        return frames, im.size, im.format


def assert_all_differ(frames):
    for a, b in zip(frames, frames[1:], strict=False):
        assert a.shape == b.shape and (a != b).any()


def test_record_from_the_window_to_a_step(qtbot, window, dialogs, tmp_path):
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    stepper = window.stepper
    before = window.canvas.size()
    path = tmp_path / "steps.gif"
    dialogs.record_answer = RecordOptions(str(path), to=5, size=(320, 240), fps=5)
    window.record_action.trigger()
    assert dialogs.asked[-1] == "record"
    frames, size, fmt = frames_of(path)
    assert fmt == "GIF" and size == (320, 240)
    assert len(frames) == 6  # the triangulation, then after each of the 5 steps
    assert_all_differ(frames)
    assert stepper.session.refiner.n_inserted == 5
    assert "Recorded steps 0 to 5 (6 frames)" in window.message_label.toolTip()
    qtbot.wait(50)
    assert window.canvas.size() == before  # the canvas is given back its size
    with Image.open(path) as im:
        assert im.info["duration"] == 200 and im.info["loop"] == 0


def test_record_an_animated_png_several_steps_a_frame_to_the_end_of_the_phase(
        qtbot, window, dialogs, tmp_path):
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    stepper = window.stepper
    stepper.advance(100)
    path = tmp_path / "phase.png"
    dialogs.record_answer = RecordOptions(str(path), to="phase", size=(240, 200), fps=20,
                                          every=4)
    window.record_action.trigger()
    frames, size, fmt = frames_of(path)
    assert fmt == "PNG" and size == (240, 200) and len(frames) >= 3
    assert_all_differ(frames)
    r = stepper.session.refiner
    # It stopped where the Lepp stage ends: the next step is the postprocess's (or none).
    upcoming = r.peek()
    assert upcoming is None or upcoming["phase"] != "lepp"
    assert (len(frames) - 2) * 4 < r.n_inserted - 100 <= (len(frames) - 1) * 4


def test_record_refuses_what_it_cannot_do_and_leaves_no_file(qtbot, window, dialogs, tmp_path):
    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    window.stepper.advance(3)
    for options, why in ((RecordOptions(str(tmp_path / "x.avi"), to=9), "extension"),
                         (RecordOptions(str(tmp_path / "x.gif"), to=2), "later step"),
                         (RecordOptions(str(tmp_path / "x.gif"), size=(4, 4)), "frame size")):
        dialogs.record_answer = options
        window.record_action.trigger()
        assert why in window.message_label.toolTip()
        assert dialogs.errors and why in dialogs.errors[-1][1]
    assert not list(tmp_path.glob("x.*")) and not list(tmp_path.glob(".x.*"))
    assert window.stepper.session.refiner.n_inserted == 3


def test_gui_record_command(qtbot, tmp_path):
    path = tmp_path / "cli.gif"
    code = cli.main(["gui", "--example", "circles", "--record", str(path), "--steps", "3:7",
                     "--size", "200x160", "--fps", "8", "--layers=-boundary-centres"])
    assert code == 0
    frames, size, _ = frames_of(path)
    assert len(frames) == 5 and size == (200, 160)
    assert_all_differ(frames)


@pytest.mark.parametrize("argv, why", [
    (["--record", "r.gif", "--steps", "5"], "A:B"),
    (["--steps", "3:7"], "is for --record"),
    (["--record", "r.gif", "--steps", "7:3"], "A < B"),
    (["--record", "r.gif", "--steps", "0:3", "--size", "big"], "WIDTHxHEIGHT"),
])
def test_gui_record_usage_errors(qtbot, tmp_path, capsys, monkeypatch, argv, why):
    monkeypatch.chdir(tmp_path)
    assert cli.main(["gui", "--example", "circles", *argv]) == 2
    assert why in capsys.readouterr().err
    assert not (tmp_path / "r.gif").exists()


def test_parse_steps():
    assert parse_steps("3:7") == (3, 7)
    assert parse_steps(":phase") == (0, "phase")
    assert parse_steps("10:") == (10, "end")


@pytest.mark.skipif(mp4_encoder() is None, reason="no MP4 encoder (imageio-ffmpeg, ffmpeg)")
def test_record_mp4_when_an_encoder_is_installed(qtbot, window, dialogs, tmp_path):
    import subprocess

    window.min_angle_box.setValue(30.0)
    assert window.files.open_example("circles")
    path = tmp_path / "steps.mp4"
    dialogs.record_answer = RecordOptions(str(path), to=6, size=(321, 241), fps=10)
    window.record_action.trigger()
    assert path.exists(), window.message_label.toolTip()
    # ffmpeg decodes it: 7 frames, then the last held for 1.5 s (15 frames at 10/s) in all.
    probe = subprocess.run([mp4_encoder(), "-i", str(path), "-map", "0:v:0", "-f", "null",
                            "-"], capture_output=True, text=True)
    assert probe.returncode == 0
    assert "320x240" in probe.stderr
    counted = [line for line in probe.stderr.replace("\r", "\n").splitlines()
               if line.startswith("frame=")]
    assert int(counted[-1].split("=")[1].split()[0]) == 7 + 14


def test_gui_record_runs_headless_without_a_display(tmp_path):
    """No DISPLAY and no QT_QPA_PLATFORM: the command goes offscreen by itself."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items()
           if k not in ("DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM")}
    path = tmp_path / "headless.gif"
    done = subprocess.run([sys.executable, "-m", "meshcore", "gui", "--example", "circles",
                           "--record", str(path), "--steps", "0:2", "--size", "96x80"],
                          env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "3 frames" in done.stdout
    frames, size, _ = frames_of(path)
    assert len(frames) == 3 and size == (96, 80)


@pytest.mark.parametrize("size", [(240, 180), (320, 240), (480, 360), (1280, 720)])
def test_captions_wrap_whole_at_every_frame_size(qapp, size):
    """The caption band has room for the longest step description wrapped at the frame's
    width: at small sizes it takes more lines, and no description is cut short."""
    from PySide6 import QtCore, QtGui

    from app.record import (
        CAPTION_FLAGS,
        caption_band,
        caption_font,
        caption_lines,
        fitted_caption,
        longest_caption,
    )

    width, height = size
    caption = longest_caption()
    assert fitted_caption(width, height, caption) == caption
    metrics = QtGui.QFontMetrics(caption_font(width))
    wrapped = metrics.boundingRect(QtCore.QRect(0, 0, width - 2 * max(4, metrics.height() // 3),
                                                100_000), CAPTION_FLAGS, caption).height()
    assert caption_lines(width, height) * metrics.lineSpacing() >= wrapped
    assert caption_band(width, height) <= height // 2
    if width <= 320:
        assert caption_lines(width, height) > 2  # it wraps onto more lines than the usual two
