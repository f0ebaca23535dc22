"""DXF drawings (through ezdxf): a geometry from the entities of the model space.

Read: LINE, LWPOLYLINE and POLYLINE (with their arcs, the bulges), CIRCLE, ARC, ELLIPSE,
SPLINE, and these inside blocks (INSERT, at the insert's place, scale and rotation; an entity
of a block on layer ``0`` takes the insert's layer, as in CAD). Everything else (text,
dimensions, hatches, points, images) is annotation and is skipped. Points are taken in world
coordinates, in the drawing's own units, and the drawing is seen from above: z is dropped.

The label of an entity is its layer: see :mod:`.drawing` for how labels, loops and open lines
become regions, holes, interfaces and markers. Errors name the entity by type and handle
(``LWPOLYLINE #2F on layer 'oxide'``), which CAD programs can select.
"""

from __future__ import annotations

import logging
import math
import os

import numpy as np

from ..errors import InputError
from ..geometry import Geometry
from .drawing import Arc, Curve, Polyline, Sampled, geometry_from_curves

ANNOTATION = {"TEXT", "MTEXT", "DIMENSION", "ARC_DIMENSION", "LARGE_RADIAL_DIMENSION",
              "LEADER", "MULTILEADER", "MLEADER", "HATCH", "MPOLYGON", "POINT", "IMAGE",
              "WIPEOUT", "VIEWPORT", "ATTRIB", "ATTDEF", "TOLERANCE", "SOLID", "TRACE",
              "3DFACE", "MESH", "XLINE", "RAY", "SHAPE", "UNDERLAY", "PDFUNDERLAY",
              "DWFUNDERLAY", "DGNUNDERLAY", "ACAD_TABLE", "OLE2FRAME", "REGION", "3DSOLID",
              "BODY", "SURFACE", "HELIX", "MLINE"}


_QUIET = logging.NullHandler()


def read_dxf(path: str | os.PathLike, *, check: bool = True,
             tolerance: float | None = None, strict: bool = False) -> Geometry:
    """The geometry drawn in the DXF file ``path`` (see :mod:`.drawing` for the rules).

    ``tolerance``: the largest distance between a curve and its segments (default 1/1000 of
    the drawing's size). The drawing is healed, each repair a warning, unless ``strict``
    (see :func:`.drawing.geometry_from_curves`).
    """
    path = os.fspath(path)
    document = _read(path)
    curves: list[Curve] = []
    for entity in document.modelspace():
        curves.extend(_curves(entity, path, where=None, layer=None))
    return geometry_from_curves(curves, path, tolerance=tolerance, check=check,
                                strict=strict)


def _read(path: str):
    import ezdxf

    # ezdxf logs what it repairs in a file; without a handler Python would print that to
    # stderr, where the command line promises one line per error.
    logging.getLogger("ezdxf").addHandler(_QUIET)

    if not os.path.exists(path):
        raise InputError("cannot read the file: No such file or directory", path)
    try:
        return ezdxf.readfile(path)
    except OSError as error:
        raise InputError(f"cannot read the file: {error.strerror or error}", path) from None
    except Exception as error:  # ezdxf raises DXFStructureError, ValueError, UnicodeError...
        text = str(error).strip()
        detail = text.splitlines()[0] if text else type(error).__name__
        raise InputError(f"cannot read as DXF: {detail}", path) from None


def _describe(entity, layer: str) -> str:
    return f"{entity.dxftype()} #{entity.dxf.handle} on layer {layer!r}"


def _curves(entity, path: str, where: str | None, layer: str | None) -> list[Curve]:
    """The curves of one entity; ``where``/``layer`` are those of the enclosing INSERT."""
    kind = entity.dxftype()
    own_layer = entity.dxf.get("layer", "0")
    # In CAD an entity of a block drawn on layer 0 takes the layer of the block's insert.
    label = layer if layer is not None and own_layer == "0" else own_layer
    described = where or _describe(entity, label)
    if kind == "INSERT":
        try:
            parts = list(entity.virtual_entities())
        except Exception as error:  # ezdxf refuses some transforms (non-uniform arcs...)
            raise InputError(f"{described}: cannot place the block's entities ({error})",
                             path) from None
        block = entity.dxf.get("name", "?")
        inner = where or f"{described} (block {block!r})"
        return [c for part in parts for c in _curves(part, path, inner, label)]
    if kind in ANNOTATION:
        return []
    try:
        result = _shape(entity, kind)
    except (ValueError, ZeroDivisionError, ArithmeticError) as error:
        raise InputError(f"{described}: cannot read its geometry ({error})", path) from None
    if result is None:
        return []
    pieces, closed = result
    return [Curve(pieces, closed, label, described)]


def _xy(points) -> np.ndarray:
    return np.array([(p[0], p[1]) for p in points], np.float64).reshape(-1, 2)


def _shape(entity, kind: str):
    """(pieces, closed) for a supported entity, None for one that draws nothing we read."""
    if kind == "LINE":
        return [Polyline(_xy([entity.dxf.start, entity.dxf.end]))], False
    if kind == "LWPOLYLINE":
        points = [(x, y, b) for x, y, b in entity.get_points("xyb")]
        elevation = entity.dxf.get("elevation", 0.0)
        return _bulged(points, bool(entity.closed), entity.ocs(), elevation), bool(entity.closed)
    if kind == "POLYLINE":
        closed = bool(entity.is_closed)
        if entity.is_2d_polyline:
            points = [(v.dxf.location[0], v.dxf.location[1], v.dxf.get("bulge", 0.0))
                      for v in entity.vertices]
            elevation = entity.dxf.elevation[2] if entity.dxf.hasattr("elevation") else 0.0
            return _bulged(points, closed, entity.ocs(), elevation), closed
        if entity.is_3d_polyline:
            points = _xy(entity.points())
            if closed:
                points = np.vstack([points, points[:1]])
            return [Polyline(points)], closed
        return None  # polyface and polygon meshes are surfaces
    if kind in ("CIRCLE", "ARC"):
        radius = float(entity.dxf.radius)
        if not radius > 0:
            raise ValueError(f"its radius is {radius}")
        if kind == "CIRCLE":
            start, span = 0.0, 360.0
        else:
            from ezdxf.math import arc_angle_span_deg

            start = float(entity.dxf.start_angle)
            span = arc_angle_span_deg(start, float(entity.dxf.end_angle)) or 360.0

        def point(t, entity=entity):
            return _xy(entity.vertices(np.degrees(t).tolist()))

        # The four quadrant points of the whole circle: their box holds any arc of it.
        control = _xy(entity.vertices([0.0, 90.0, 180.0, 270.0]))
        return [Arc(point, math.radians(start), math.radians(span), radius, control)], \
            kind == "CIRCLE"
    if kind == "ELLIPSE":
        major = float(np.linalg.norm(np.asarray(entity.dxf.major_axis)))
        start = float(entity.dxf.start_param)
        span = (float(entity.dxf.end_param) - start) % (2 * math.pi)
        full = span < 1e-12 or abs(span - 2 * math.pi) < 1e-12
        span = 2 * math.pi if full else span

        def point(t, entity=entity):
            return _xy(entity.vertices(t.tolist()))

        control = _xy(entity.vertices(np.linspace(0, 2 * math.pi, 9)[:8].tolist()))
        # The eight points at 45-degree steps, blown up by 1/cos(22.5 deg), hold the ellipse.
        centre = control.mean(axis=0)
        control = centre + (control - centre) / math.cos(math.pi / 8)
        return [Arc(point, start, span, major, control)], full
    if kind == "SPLINE":
        tool = entity.construction_tool()

        def points_for(tolerance, tool=tool):
            return _xy(tool.flattening(tolerance, segments=4))

        control = _xy(tool.control_points)
        return [Sampled(points_for, control)], bool(entity.closed)
    return None


def _bulged(points, closed: bool, ocs, elevation: float) -> list:
    """The pieces of a 2-D polyline: straight runs, and an arc where a vertex has a bulge.

    A bulge b on vertex i bends the segment to vertex i+1 into an arc of included angle
    4 atan(b), counter-clockwise when b > 0 (in the entity's coordinate system).
    """
    if not points:
        return []
    vertices = list(points) + ([points[0]] if closed else [])
    pieces: list = []
    run = [vertices[0][:2]]
    for (x0, y0, bulge), (x1, y1, _) in zip(vertices[:-1], vertices[1:], strict=True):
        if bulge and (x0, y0) != (x1, y1):
            pieces.append(Polyline(_to_wcs(ocs, run, elevation)))
            pieces.append(_bulge_arc((x0, y0), (x1, y1), float(bulge), ocs, elevation))
            run = [(x1, y1)]
        else:
            run.append((x1, y1))
    if len(run) > 1:
        pieces.append(Polyline(_to_wcs(ocs, run, elevation)))
    return pieces


def _bulge_arc(p0, p1, bulge: float, ocs, elevation: float) -> Arc:
    p0, p1 = np.asarray(p0, np.float64), np.asarray(p1, np.float64)
    chord = p1 - p0
    d = float(np.linalg.norm(chord))
    left = np.array([-chord[1], chord[0]]) / d
    centre = 0.5 * (p0 + p1) + left * (d / 2) * (1 - bulge * bulge) / (2 * bulge)
    radius = float(np.linalg.norm(p0 - centre))
    start = math.atan2(p0[1] - centre[1], p0[0] - centre[0])
    sweep = 4 * math.atan(bulge)

    def point(t):
        local = np.column_stack([centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)])
        return _to_wcs(ocs, local, elevation)

    box = centre + radius * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    return Arc(point, start, sweep, radius, _to_wcs(ocs, box, elevation),
               _to_wcs(ocs, np.vstack([p0, p1]), elevation))


def _to_wcs(ocs, points, elevation: float) -> np.ndarray:
    points = [(float(x), float(y), float(elevation)) for x, y in np.asarray(points).tolist()]
    if ocs.transform:
        points = list(ocs.points_to_wcs(points))
    return _xy(points)
