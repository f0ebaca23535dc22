"""Small widgets: a number box that keeps what was typed, a label that elides with a tooltip.

:class:`AreaBox` replaces a QDoubleSpinBox for an area limit: a spin box rounds to its decimals
(``1e-9`` became 0, shown as "none") and reads an ``e`` as a stray character (``1e-9`` became
19). This box accepts any positive number Python's ``float`` reads (``1e-9``, ``0.000000001``,
``2.5E3``), shows it exactly as typed, reads an empty box or "none" as no limit, and refuses
anything else visibly: the box turns red and ``invalid(reason)`` says why (the window puts it
in the status bar); the last valid value stays in force until the text is valid again.
"""

from __future__ import annotations

import math

from PySide6 import QtCore, QtGui, QtWidgets

from meshcore.options import GUARANTEED_MIN_ANGLE

NO_LIMIT_WORDS = ("", "none", "no limit", "-")
INVALID_STYLE = "QLineEdit { background: #ffd6d6; border: 1px solid #d00000; }"


def parse_area(text: str) -> float:
    """The area a text stands for: 0.0 for no limit; ValueError with a reason otherwise."""
    cleaned = text.strip()
    if cleaned.lower() in NO_LIMIT_WORDS:
        return 0.0
    try:
        value = float(cleaned)
    except ValueError:
        raise ValueError(f"{cleaned!r} is not a number (examples: 0.01, 1e-9, 2.5E3; "
                         "empty or none: no limit)") from None
    if not math.isfinite(value):
        raise ValueError(f"{cleaned!r} is not a finite number")
    if value < 0:
        raise ValueError(f"{cleaned!r} is negative: an area limit must be positive "
                         "(empty or none: no limit)")
    if value == 0:
        raise ValueError(f"{cleaned!r} is zero: an area limit must be positive "
                         "(empty or none: no limit)")
    return value


class AreaBox(QtWidgets.QLineEdit):
    """An area limit as typed. ``value()`` is the limit in force (0.0: none), ``error`` the
    reason the text is refused (None when it is valid). Signals: ``valueChanged(float)`` when
    the limit in force changes, ``invalid(str)`` when the text becomes invalid, ``accepted(str)``
    when it becomes valid again."""

    valueChanged = QtCore.Signal(float)
    invalid = QtCore.Signal(str)
    # The text is valid again after a refusal: the message that replaces the refusal's (typing
    # 0.000000001 passes through "0.00000000", refused, and that stood in the status bar).
    accepted = QtCore.Signal(str)

    def __init__(self, value: float = 0.0, parent=None):
        super().__init__(parent)
        self._value = 0.0
        self.error: str | None = None
        self.setPlaceholderText("none")
        self.textChanged.connect(self._check)
        self.setValue(value)

    def value(self) -> float:
        return self._value

    def setValue(self, value: float) -> None:  # noqa: N802 - QDoubleSpinBox's name
        value = float(value)
        self.setText(_format(value) if value > 0 else "")

    def _check(self, text: str) -> None:
        try:
            value = parse_area(text)
        except ValueError as error:
            self.error = str(error)
            self.setStyleSheet(INVALID_STYLE)
            self.setToolTip(f"Refused: {error}")
            self.invalid.emit(f"Max area refused: {error}")
            return
        was_refused = self.error is not None
        self.error = None
        self.setStyleSheet("")
        self.setToolTip("Largest triangle area, in any notation (0.01, 1e-9, 2.5E3); "
                        "empty or none: no limit")
        if was_refused:
            self.accepted.emit(f"Max area {text.strip()}: accepted" if value > 0
                               else "Max area: none (no limit)")
        if value != self._value:
            self._value = value
            self.valueChanged.emit(value)


class AngleBox(QtWidgets.QDoubleSpinBox):
    """The minimum angle, in degrees: a spin box whose value changes when the typing is done
    (Enter, or the focus leaving), not at each key (typing 30 set 3 first, and said so), and
    which lets a number above its maximum be typed: a spin box refuses the key that takes
    the text beyond it, so typing 45 gave 4 without a word. Such a number becomes the
    maximum when the typing is done, and ``clamped(message)`` says so."""

    clamped = QtCore.Signal(str)
    returnPressed = QtCore.Signal()  # noqa: N815 - QLineEdit's name

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setKeyboardTracking(False)
        self._above: float | None = None

    def validate(self, text: str, pos: int):
        state, text, pos = super().validate(text, pos)
        self._above = None
        if state == QtGui.QValidator.State.Invalid:
            try:
                typed = float(text.removesuffix(self.suffix()).strip())
            except ValueError:
                return state, text, pos
            if math.isfinite(typed) and typed > self.maximum():
                self._above = typed  # typed on; the end of the typing makes it the maximum
                return QtGui.QValidator.State.Intermediate, text, pos
        return state, text, pos

    def _clamp_typed(self) -> None:
        if self._above is None:
            return
        above, self._above = self._above, None
        self.setValue(self.maximum())
        self.clamped.emit(f"Min angle {above:g}\N{DEGREE SIGN} is above "
                          f"{self.maximum():g}\N{DEGREE SIGN}, the largest the app refines "
                          f"to (above {GUARANTEED_MIN_ANGLE:g}\N{DEGREE SIGN} termination is "
                          f"not guaranteed): set to {self.value():g}\N{DEGREE SIGN}")

    def keyPressEvent(self, event) -> None:  # noqa: N802 - Qt's name
        entered = event.key() in (QtCore.Qt.Key.Key_Return, QtCore.Qt.Key.Key_Enter)
        if entered:
            self._clamp_typed()
        super().keyPressEvent(event)
        if entered:
            self.returnPressed.emit()

    def focusOutEvent(self, event) -> None:  # noqa: N802 - Qt's name
        self._clamp_typed()
        super().focusOutEvent(event)


def _format(value: float) -> str:
    """The shortest text that reads back as the same float (repr), without a trailing .0."""
    text = repr(value)
    return text[:-2] if text.endswith(".0") else text


class ElidedLabel(QtWidgets.QLabel):
    """A one-line label that shows as much of its text as fits, ending in an ellipsis, with the
    whole text in its tooltip. ``fullText()`` is the text set."""

    def __init__(self, text: str = "", parent=None):
        super().__init__(parent)
        self._full = ""
        self.setText(text)

    def fullText(self) -> str:  # noqa: N802 - Qt's naming
        return self._full

    def setText(self, text: str) -> None:  # noqa: N802 - QLabel's name
        self._full = text
        self.setToolTip(text)
        self._elide()

    def _elide(self) -> None:
        metrics = QtGui.QFontMetrics(self.font())
        width = max(0, self.contentsRect().width())
        super().setText(metrics.elidedText(self._full, QtCore.Qt.TextElideMode.ElideRight,
                                           width) if width > 0 else self._full)

    def resizeEvent(self, event) -> None:  # noqa: N802 - Qt's name
        super().resizeEvent(event)
        self._elide()

    def minimumSizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt's name
        # The text never asks for room: the status bar lays out once, not per message.
        hint = super().minimumSizeHint()
        return QtCore.QSize(0, hint.height())


def make_action(window, text, slot=None, shortcut=None, tip="", checkable=False, icon=None):
    """An action of ``window`` (its parent; its style gives the standard ``icon``)."""
    a = QtGui.QAction(text, window)
    if icon is not None:
        a.setIcon(window.style().standardIcon(icon))
    if shortcut:
        a.setShortcut(QtGui.QKeySequence(shortcut))
    a.setStatusTip(tip)
    a.setToolTip(tip or text)
    a.setCheckable(checkable)
    if slot is not None:
        a.triggered.connect(slot)
    return a
