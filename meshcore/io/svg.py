"""SVG drawings: a geometry from the shapes of an SVG file.

Read: ``path`` (every command, arcs and Bézier curves included; path data parsed by
svgelements), ``polygon``, ``polyline``, ``rect`` (rounded corners too), ``circle``,
``ellipse`` and ``line``, inside any nesting of ``g`` groups, with their ``transform``
attributes. Skipped: what is not drawn (``defs``, ``symbol``, ``clipPath``, ``mask``,
``marker``, ``pattern``, metadata, ``title``, ``desc``, ``style``), text, images, and
anything hidden with ``display: none`` (a hidden Inkscape layer). A ``use`` (a clone) is an
error: unlink it first. Coordinates are plain numbers or ``px`` (user units); other units
are an error. Fill and stroke are ignored.

y points up: the point (x, y) of the SVG's user space is (x, -y) in the geometry, so the mesh
looks like the drawing.

The label of an element (see :mod:`.drawing` for what labels decide) is its ``class``, else
that of the nearest enclosing ``g`` with a ``class`` or an Inkscape layer name
(``inkscape:label``). Errors name the element by tag and ``id``, and its line.
"""

from __future__ import annotations

import math
import os
import re
import warnings
import xml.parsers.expat
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, RepairWarning
from ..geometry import Geometry
from ._text import read_text
from .drawing import Bezier, Curve, Polyline, circle_arc, geometry_from_curves

SVG_NS = "http://www.w3.org/2000/svg"
INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
SHAPES = ("path", "polygon", "polyline", "rect", "circle", "ellipse", "line")
NOT_DRAWN = ("defs", "symbol", "clipPath", "mask", "marker", "pattern", "metadata", "title",
             "desc", "style", "script", "text", "image", "foreignObject", "linearGradient",
             "radialGradient", "filter")
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_LENGTH = re.compile(rf"\s*({_NUMBER})\s*(px)?\s*\Z")
_NUMBERS = re.compile(_NUMBER)
_TRANSFORM = re.compile(r"\s*(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^()]*)\)\s*,?")
_ARGUMENTS = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3),
              "skewX": (1,), "skewY": (1,)}
_DISPLAY_NONE = re.compile(r"(?:^|;)\s*display\s*:\s*none\s*(?:;|$)")


@dataclass
class Element:
    tag: str
    attributes: dict
    line: int
    children: list = field(default_factory=list)


def read_svg(path: str | os.PathLike, *, check: bool = True,
             tolerance: float | None = None, strict: bool = False) -> Geometry:
    """The geometry drawn in the SVG file ``path`` (see :mod:`.drawing` for the rules).

    ``tolerance``: the largest distance between a curve and its segments (default 1/1000 of
    the drawing's size). The drawing is healed, each repair a warning, unless ``strict``
    (see :func:`.drawing.geometry_from_curves`).
    """
    path = os.fspath(path)
    root = _parse(path)
    curves: list[Curve] = []
    identity = np.array([1.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    # The y flip comes last: every other transform is the file's own.
    _walk(root, path, _compose(np.array([1.0, 0.0, 0.0, -1.0, 0.0, 0.0]), identity), "",
          curves, strict)
    return geometry_from_curves(curves, path, tolerance=tolerance, check=check,
                                strict=strict)


# -- XML, with line numbers -----------------------------------------------------------------

def _parse(path: str) -> Element:
    text = read_text(path)
    parser = xml.parsers.expat.ParserCreate(namespace_separator=" ")
    stack: list[Element] = []
    roots: list[Element] = []

    def start(tag, attributes):
        element = Element(tag, attributes, parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(element)
        stack.append(element)

    def end(tag):
        stack.pop()

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(text.encode("utf-8", "surrogateescape"), True)
    except xml.parsers.expat.ExpatError as error:
        message = xml.parsers.expat.ErrorString(error.code)
        raise InputError(f"not well-formed XML: {message} (column {error.offset + 1})",
                         path, error.lineno) from None
    if not roots or _local(roots[0].tag) != "svg":
        raise InputError("not an SVG file: the root element is not <svg>", path,
                         roots[0].line if roots else 1)
    return roots[0]


def _local(tag: str) -> str:
    namespace, _, name = tag.rpartition(" ")
    return name if namespace in ("", SVG_NS) else ""


# -- walking the tree -----------------------------------------------------------------------

def _describe(element: Element) -> str:
    tag = _local(element.tag) or element.tag
    identifier = element.attributes.get("id")
    return f'<{tag} id="{identifier}">' if identifier else f"<{tag}> (no id)"


def _error(element: Element, path: str, message: str) -> InputError:
    return InputError(f"{_describe(element)}: {message}", path, element.line)


class _NotDrawn(InputError):
    """A shape of no size (a rect of zero width, a circle of zero radius): SVG does not render
    it, so a healed drawing drops it, with a warning; ``strict`` refuses it."""

    def __init__(self, element: Element, path: str, reason: str, point: np.ndarray):
        super().__init__(f"{_describe(element)}: {reason}", path, element.line)
        self.reason = reason
        self.point = (float(point[0, 0]), float(point[0, 1]))


def _hidden(element: Element) -> bool:
    style = element.attributes.get("style", "")
    return (element.attributes.get("display", "").strip() == "none"
            or bool(_DISPLAY_NONE.search(style)))


def _walk(element: Element, path: str, matrix: np.ndarray, label: str,
          curves: list[Curve], strict: bool) -> None:
    for child in element.children:
        tag = _local(child.tag)
        if not tag or tag in NOT_DRAWN or _hidden(child):
            continue
        if tag == "use":
            raise _error(child, path, "clones (<use>) are not read: unlink the clone first")
        if tag == "svg":
            raise _error(child, path, "a nested <svg> is not read: ungroup it first")
        here = _compose(matrix, _transform(child, path))
        own = child.attributes.get("class", "").strip()
        if tag in ("g", "a", "switch"):
            layer = own or child.attributes.get(f"{INKSCAPE_NS} label", "").strip()
            _walk(child, path, here, layer or label, curves, strict)
        elif tag in SHAPES:
            try:
                shapes = _shapes(child, tag, path, here)
            except _NotDrawn as error:
                if strict:
                    raise
                warnings.warn(RepairWarning(f"{_describe(child)} {error.reason}: not drawn, "
                                            "dropped", path, child.line, "zero-length",
                                            error.point), stacklevel=2)
                continue
            for curve in shapes:
                curve.label = own or label
                curves.append(curve)


def _transform(element: Element, path: str) -> np.ndarray:
    """The element's ``transform`` as (a, b, c, d, e, f)."""
    text = element.attributes.get("transform", "").strip()
    matrix = np.array([1.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    position = 0
    while position < len(text):
        match = _TRANSFORM.match(text, position)
        if match is None:
            raise _error(element, path, f"cannot read transform {text!r}")
        name, arguments = match.group(1), match.group(2)
        values = [float(v) for v in _NUMBERS.findall(arguments)]
        if len(values) not in _ARGUMENTS[name] or not all(map(math.isfinite, values)):
            raise _error(element, path, f"cannot read transform {text!r}: {name} takes "
                         + " or ".join(map(str, _ARGUMENTS[name])) + " numbers")
        matrix = _compose(matrix, _one_transform(name, values))
        position = match.end()
    return matrix


def _one_transform(name: str, v: list[float]) -> np.ndarray:
    if name == "matrix":
        return np.array(v, np.float64)
    if name == "translate":
        return np.array([1.0, 0.0, 0.0, 1.0, v[0], v[1] if len(v) > 1 else 0.0])
    if name == "scale":
        return np.array([v[0], 0.0, 0.0, v[1] if len(v) > 1 else v[0], 0.0, 0.0])
    if name == "rotate":
        a = math.radians(v[0])
        rotation = np.array([math.cos(a), math.sin(a), -math.sin(a), math.cos(a), 0.0, 0.0])
        if len(v) == 3:
            return _compose(_compose(np.array([1.0, 0, 0, 1, v[1], v[2]]), rotation),
                            np.array([1.0, 0, 0, 1, -v[1], -v[2]]))
        return rotation
    t = math.tan(math.radians(v[0]))
    return np.array([1.0, 0.0, t, 1.0, 0.0, 0.0] if name == "skewX"
                    else [1.0, t, 0.0, 1.0, 0.0, 0.0])


def _compose(outer: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """The transform that applies ``inner`` first, then ``outer``."""
    a, b, c, d, e, f = outer
    A, B, C, D, E, F = inner
    return np.array([a * A + c * B, b * A + d * B, a * C + c * D, b * C + d * D,
                     a * E + c * F + e, b * E + d * F + f])


def _apply(matrix: np.ndarray, points) -> np.ndarray:
    points = np.asarray(points, np.float64).reshape(-1, 2)
    a, b, c, d, e, f = matrix
    return np.column_stack([a * points[:, 0] + c * points[:, 1] + e,
                            b * points[:, 0] + d * points[:, 1] + f])


# -- shapes ---------------------------------------------------------------------------------

def _length(element: Element, name: str, path: str, default: float | None = None) -> float:
    raw = element.attributes.get(name)
    if raw is None or raw.strip() == "":
        if default is None:
            raise _error(element, path, f"has no {name!r}")
        return default
    match = _LENGTH.match(raw)
    if match is None:
        raise _error(element, path, f"{name}={raw!r} is not a number (only plain numbers "
                     "and px, the user unit, are read)")
    return float(match.group(1))


def _shapes(element: Element, tag: str, path: str, matrix: np.ndarray) -> list[Curve]:
    if tag == "path":
        # A path of several subpaths (a shape with holes, in Inkscape) is one curve each.
        subpaths = _path(element, path, matrix)
        where = _describe(element)
        return [Curve(pieces, closed, "", where + (f" (subpath {k + 1})"
                                                   if len(subpaths) > 1 else ""), element.line)
                for k, (pieces, closed) in enumerate(subpaths)]
    return [_shape(element, tag, path, matrix)]


def _shape(element: Element, tag: str, path: str, matrix: np.ndarray) -> Curve:
    where = _describe(element)
    if tag in ("polygon", "polyline"):
        text = element.attributes.get("points", "")
        values = _NUMBERS.findall(text)
        if len(values) % 2 or len(values) < 4 or _NUMBERS.sub("", text).strip(" \t\r\n,"):
            raise _error(element, path, f"cannot read points {_short(text)}: expected pairs "
                         "of numbers, at least two")
        points = np.array(values, np.float64).reshape(-1, 2)
        if tag == "polygon":
            points = np.vstack([points, points[:1]])
        return Curve([Polyline(_apply(matrix, points))], tag == "polygon", "", where,
                     element.line)
    if tag == "line":
        points = [[_length(element, k + "1", path, 0.0), _length(element, k + "2", path, 0.0)]
                  for k in ("x", "y")]
        return Curve([Polyline(_apply(matrix, np.array(points).T))], False, "", where,
                     element.line)
    if tag in ("circle", "ellipse"):
        cx, cy = _length(element, "cx", path, 0.0), _length(element, "cy", path, 0.0)
        if tag == "circle":
            rx = ry = _length(element, "r", path)
        else:
            rx, ry = _length(element, "rx", path), _length(element, "ry", path)
        if not (rx > 0 and ry > 0):
            raise _NotDrawn(element, path, "has a radius that is not positive",
                            _apply(matrix, [cx, cy]))
        return Curve([circle_arc((cx, cy), rx, ry, 0.0, 0.0, 2 * math.pi, matrix)], True, "",
                     where, element.line)
    return _rect(element, path, matrix, where)


def _rect(element: Element, path: str, matrix: np.ndarray, where: str) -> Curve:
    x, y = _length(element, "x", path, 0.0), _length(element, "y", path, 0.0)
    width, height = _length(element, "width", path), _length(element, "height", path)
    if not (width > 0 and height > 0):
        raise _NotDrawn(element, path, "has a width or height that is not positive",
                        _apply(matrix, [x, y]))
    has_rx = element.attributes.get("rx", "auto").strip() != "auto"
    has_ry = element.attributes.get("ry", "auto").strip() != "auto"
    rx = _length(element, "rx", path) if has_rx else None
    ry = _length(element, "ry", path) if has_ry else None
    rx = ry if rx is None else rx
    ry = rx if ry is None else ry
    rx, ry = min(rx or 0.0, width / 2), min(ry or 0.0, height / 2)
    if rx <= 0 or ry <= 0:
        corners = [[x, y], [x + width, y], [x + width, y + height], [x, y + height], [x, y]]
        return Curve([Polyline(_apply(matrix, corners))], True, "", where, element.line)
    pieces = []
    # Straight sides, with a quarter ellipse at each corner (clockwise on screen, y down).
    corners = [((x + width - rx, y + ry), -math.pi / 2), ((x + width - rx, y + height - ry), 0.0),
               ((x + rx, y + height - ry), math.pi / 2), ((x + rx, y + ry), math.pi)]
    for centre, start in corners:
        pieces.append(circle_arc(centre, rx, ry, 0.0, start, math.pi / 2, matrix))
    return Curve(pieces, True, "", where, element.line)


def _path(element: Element, path: str, matrix: np.ndarray) -> list[tuple[list, bool]]:
    """The pieces of each subpath, and whether it is closed."""
    from svgelements import Arc as SvgArc
    from svgelements import Close, CubicBezier, Line, Move, Path, QuadraticBezier

    d = element.attributes.get("d", "")
    try:
        segments = list(Path(d).segments())
    except Exception:  # svgelements raises a bare ValueError, or worse, on bad data
        raise _error(element, path, f"cannot read the path data d={_short(d)}") from None
    subpaths: list[tuple[list, bool]] = []
    pieces: list = []
    closed = False
    for segment in segments:
        if isinstance(segment, Move) or closed:
            if pieces:
                subpaths.append((pieces, closed))
            pieces, closed = [], False
            if isinstance(segment, Move):
                continue
        start = np.array([[segment.start.x, segment.start.y]])
        end = np.array([[segment.end.x, segment.end.y]])
        if isinstance(segment, Close):
            if not np.array_equal(start, end):
                pieces.append(Polyline(_apply(matrix, np.vstack([start, end]))))
            closed = True
        elif isinstance(segment, Line):
            pieces.append(Polyline(_apply(matrix, np.vstack([start, end]))))
        elif isinstance(segment, QuadraticBezier | CubicBezier):
            controls = ([segment.control] if isinstance(segment, QuadraticBezier)
                        else [segment.control1, segment.control2])
            points = np.vstack([start, [[c.x, c.y] for c in controls], end])
            pieces.append(Bezier(_apply(matrix, points)))
        elif isinstance(segment, SvgArc):
            if segment.rx == 0 or segment.ry == 0:
                pieces.append(Polyline(_apply(matrix, np.vstack([start, end]))))
                continue
            pieces.append(circle_arc(
                (segment.center.x, segment.center.y), segment.rx, segment.ry,
                float(segment.get_rotation()), float(segment.get_start_t()),
                float(segment.sweep), matrix, _apply(matrix, np.vstack([start, end]))))
        else:
            raise _error(element, path, f"has a path segment svgelements calls "
                         f"{type(segment).__name__}, which is not read")
    if pieces:
        subpaths.append((pieces, closed))
    return subpaths


def _short(text: str, limit: int = 40) -> str:
    text = " ".join(text.split())
    return repr(text if len(text) <= limit else text[:limit] + "...")
