"""Line-oriented reading of whitespace-separated numeric text (Triangle's file family).

:class:`TextSource` reads a whole file once, drops ``#`` comments and blank lines, and hands out
headers and blocks of rows by *content line*, always remembering the 1-based line number in
the file so that every error can name it. Blocks are parsed by :func:`numpy.loadtxt` (compiled,
about a second per million rows); when that fails, a pure-Python pass over the same rows finds
the first bad line and says what is wrong with it.
"""

from __future__ import annotations

import os

import numpy as np

from ..errors import InputError

_INT32 = np.iinfo(np.int32)


def read_text(path: str) -> str:
    """The file's text; an unreadable file is an :class:`InputError` naming it."""
    try:
        with open(path, "rb") as handle:
            raw = handle.read()
    except OSError as error:
        raise InputError(f"cannot read the file: {error.strerror or error}", path) from None
    # surrogateescape never fails: stray bytes in comments are harmless, and stray bytes in
    # data become tokens that fail to parse, with their line named.
    return raw.decode("utf-8", errors="surrogateescape")


class TextSource:
    """The content lines of one file, consumed front to back."""

    def __init__(self, path: str | os.PathLike, text: str | None = None):
        self.path = os.fspath(path)
        if text is None:
            text = read_text(self.path)
        # split("\n"), not splitlines(): editors number lines by "\n" alone, while
        # splitlines() also breaks at form feeds and other rare separators.
        lines = text.split("\n")
        if "#" in text:
            lines = [line.partition("#")[0] for line in lines]
        self.lines = lines
        self.content = [i for i, line in enumerate(lines) if line and not line.isspace()]
        self.position = 0
        # Fields present on each row of the last block (rows may omit optional fields).
        self.last_field_counts = np.zeros(0, np.int64)

    # -- where we are --------------------------------------------------------------------
    @property
    def remaining(self) -> int:
        return len(self.content) - self.position

    def last_line(self) -> int:
        """1-based number of the last line of the file (for errors at the end of it)."""
        text_lines = len(self.lines)
        if text_lines > 1 and self.lines[-1] == "":
            text_lines -= 1
        return max(text_lines, 1)

    def error(self, message: str, line: int | None) -> InputError:
        return InputError(message, self.path, line)

    # -- headers -----------------------------------------------------------------------
    def header(self, what: str, names: tuple[str, ...],
               defaults: tuple[int | None, ...]) -> tuple[list[int], int]:
        """Read one line of counts; return them, missing trailing ones defaulted, and its line.

        ``names`` names the fields for messages, e.g. ``("vertex count", "dimension")``;
        ``defaults`` gives the value of each field when the line stops early (None: required).
        """
        layout = " ".join("<" + name + ">" for name in names)
        if self.position >= len(self.content):
            if not self.content:
                raise self.error(f"the file is empty: expected the {what} line ({layout})", 1)
            raise self.error(f"unexpected end of file: expected the {what} line ({layout})",
                             self.last_line())
        index = self.content[self.position]
        self.position += 1
        line = index + 1
        tokens = self.lines[index].split()
        n_required = sum(d is None for d in defaults)
        if not n_required <= len(tokens) <= len(names):
            expected = (f"{len(names)}" if n_required == len(names)
                        else f"{n_required} to {len(names)}")
            raise self.error(
                f"the {what} line has {len(tokens)} fields, expected {expected} ({layout}); "
                "a count earlier in the file may not match the lines that follow it", line)
        values = []
        for name, token in zip(names, tokens, strict=False):
            try:
                value = int(token)
            except ValueError:
                raise self.error(f"the {name} must be a whole number, found {_shown(token)}",
                                 line) from None
            if value < 0:
                raise self.error(f"the {name} must not be negative, found {value}", line)
            values.append(value)
        values.extend(defaults[len(values):])
        return values, line

    # -- blocks ------------------------------------------------------------------------
    def block(self, count: int, fields: tuple[str, ...], what: str, header_line: int,
              n_optional: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Read ``count`` rows of ``len(fields)`` numbers (the last ``n_optional`` may be missing).

        Returns ``(values, lines)``: ``(count, len(fields))`` float64 (NaN where an optional
        field is missing) and the (count,) int64 1-based line numbers. A count larger than the
        number of lines left is refused before anything is allocated.
        """
        if count > self.remaining:
            raise self.error(
                f"the header promises {count} {_plural(what, count)} but only "
                f"{self.remaining} line{'s' if self.remaining != 1 else ''} of data follow "
                "(truncated file, or a wrong count)", header_line)
        start = self.position
        self.position += count
        indexes = self.content[start:start + count]
        n_fields = len(fields)
        self.last_field_counts = np.full(count, n_fields, np.int64)
        if count == 0:
            return np.zeros((0, n_fields)), np.zeros(0, np.int64)
        first, last = indexes[0], indexes[-1]
        rows = (self.lines[first:last + 1] if last - first == count - 1
                else [self.lines[i] for i in indexes])
        values = None
        if n_optional == 0:
            try:
                values = np.loadtxt(rows, dtype=np.float64, ndmin=2, comments=None)
            except (ValueError, TypeError, UnicodeError):
                values = None
            if values is not None and values.shape != (count, n_fields):
                values = None
        if values is None:
            values = self._parse_slowly(rows, indexes, fields, what, n_optional)
        lines = np.asarray(indexes, dtype=np.int64) + 1
        return values, lines

    def _parse_slowly(self, rows, indexes, fields, what, n_optional) -> np.ndarray:
        """Parse row by row, raising at the first bad line with what is wrong with it."""
        n_fields = len(fields)
        n_required = n_fields - n_optional
        values = np.full((len(rows), n_fields), np.nan)
        layout = " ".join("<" + f + ">" for f in fields)
        for r, row in enumerate(rows):
            tokens = row.split()
            self.last_field_counts[r] = len(tokens)
            if not n_required <= len(tokens) <= n_fields:
                expected = (str(n_fields) if n_optional == 0
                            else f"{n_required} to {n_fields}")
                raise self.error(
                    f"{what} line has {len(tokens)} field{'s' if len(tokens) != 1 else ''}, "
                    f"expected {expected} ({layout}); the count in the header may not match "
                    "the lines that follow it", indexes[r] + 1)
            for c, token in enumerate(tokens):
                try:
                    values[r, c] = float(token)
                except ValueError:
                    raise self.error(
                        f"{what} {fields[c]} is not a number: {_shown(token)}",
                        indexes[r] + 1) from None
        return values

    def expect_end(self, after: str) -> None:
        if self.position < len(self.content):
            index = self.content[self.position]
            raise self.error(
                f"unexpected data after the {after} ({_shown(self.lines[index].strip())}); "
                "a count earlier in the file may be too small", index + 1)


def require_integers(values: np.ndarray, lines: np.ndarray, path: str, what: str,
                     field: str, int32: bool = True) -> np.ndarray:
    """The column as int64, or an :class:`InputError` at the first non-integer entry."""
    column = np.asarray(values, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(column) | (column != np.floor(column))
        if int32:
            bad |= (column < _INT32.min) | (column > _INT32.max)
        else:
            bad |= np.abs(column) > 2.0**53
    if bad.any():
        r = int(np.argmax(bad))
        raise InputError(f"{what} {field} must be an integer, found {_number(column[r])}",
                         path, int(lines[r]))
    return column.astype(np.int64)


def require_finite(values: np.ndarray, lines: np.ndarray, path: str, what: str) -> None:
    """An :class:`InputError` at the first row holding NaN or an infinity."""
    bad = ~np.isfinite(values).all(axis=1)
    if bad.any():
        r = int(np.argmax(bad))
        coordinates = ", ".join(_number(v) for v in values[r])
        raise InputError(f"{what} has a non-finite coordinate ({coordinates}); coordinates "
                         "must be finite numbers", path, int(lines[r]))


def _plural(noun: str, count: int) -> str:
    if count == 1:
        return noun
    return "vertices" if noun == "vertex" else noun + "s"


def _number(value: float) -> str:
    return repr(int(value)) if np.isfinite(value) and value == int(value) else repr(float(value))


def _shown(token: str, limit: int = 40) -> str:
    token = token.encode("utf-8", "surrogateescape").decode("utf-8", "replace")
    return repr(token if len(token) <= limit else token[:limit] + "...")
