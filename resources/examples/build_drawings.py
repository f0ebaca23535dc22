"""Rebuild the two example drawings, mosfet.dxf and mosfet.svg (run from anywhere).

The same MOSFET cross-section in both formats, drawn the way a user would: a silicon
substrate, two n+ wells (half discs: a polyline arc in DXF, a path arc in SVG) sharing the
substrate's top edge, a gate oxide and a polysilicon gate, and source and drain contacts drawn
as lines over the top edge. Layers (DXF) and classes or Inkscape layers (SVG) name the
materials; see meshcore/io/drawing.py for the rules.
"""

from __future__ import annotations

import pathlib

HERE = pathlib.Path(__file__).resolve().parent

# (layer, closed polyline as (x, y, bulge)); y up, micrometres.
SHAPES = [
    ("silicon", [(0, 0, 0), (10, 0, 0), (10, 4, 0), (0, 4, 0)]),
    ("n+", [(1, 4, 1), (3.5, 4, 0)]),      # bulge 1 from (1, 4) to (3.5, 4): the lower half
    ("n+", [(6.5, 4, 1), (9, 4, 0)]),
    ("oxide", [(3, 4, 0), (7, 4, 0), (7, 4.25, 0), (3, 4.25, 0)]),
    ("poly", [(3, 4.25, 0), (7, 4.25, 0), (7, 5.25, 0), (3, 5.25, 0)]),
]
CONTACTS = [("source", (1.2, 4), (2.6, 4)), ("drain", (7.4, 4), (8.8, 4))]


def write_dxf(path: pathlib.Path) -> None:
    import ezdxf

    document = ezdxf.new("R2000")
    msp = document.modelspace()
    for layer, points in SHAPES:
        msp.add_lwpolyline(points, format="xyb", close=True, dxfattribs={"layer": layer})
    for layer, start, end in CONTACTS:
        msp.add_line(start, end, dxfattribs={"layer": layer})
    document.saveas(path)


def write_svg(path: pathlib.Path) -> None:
    # SVG's y points down: draw at y' = 6 - y, so that the reader's flip (y -> -y) gives the
    # same picture, 6 lower. The width and height only size it on screen.
    def xy(x, y):
        return f"{x:g},{6 - y:g}"

    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             "<!-- A MOSFET cross-section; rebuilt by build_drawings.py -->",
             '<svg xmlns="http://www.w3.org/2000/svg" '
             'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
             'width="500" height="300" viewBox="0 0 10 6">']
    groups: dict[str, list[str]] = {}
    for k, (layer, points) in enumerate(SHAPES):
        if len(points) == 2:
            (x0, y0, _), (x1, y1, _) = points
            radius = (x1 - x0) / 2
            # The lower half disc: on screen, below the top edge (sweep from right to left).
            shape = (f'<path id="well{k}" d="M {xy(x0, y0)} L {xy(x1, y1)} '
                     f'A {radius:g} {radius:g} 0 0 1 {xy(x0, y0)} Z"/>')
        else:
            shape = (f'<polygon id="shape{k}" points="'
                     + " ".join(xy(x, y) for x, y, _ in points) + '"/>')
        groups.setdefault(layer, []).append(shape)
    for layer, shapes in groups.items():
        lines.append(f'  <g inkscape:groupmode="layer" inkscape:label="{layer}">')
        lines += ["    " + shape for shape in shapes]
        lines.append("  </g>")
    for layer, start, end in CONTACTS:
        (x1, y1), (x2, y2) = start, end
        lines.append(f'  <line class="{layer}" x1="{x1:g}" y1="{6 - y1:g}" x2="{x2:g}" '
                     f'y2="{6 - y2:g}"/>')
    lines.append("</svg>")
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    write_dxf(HERE / "mosfet.dxf")
    write_svg(HERE / "mosfet.svg")
