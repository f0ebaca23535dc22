"""Damaged files never give an internal error (issue 13: "no input, however damaged").

test_runaway.py damages geometry; these damage whole files the way real ones are damaged:
drawings (SVG paths, rects and circles, DXF line soups, polylines, arcs and circles) whose
shapes overlap, nearly meet or have no size, and the shipped examples with numbers nudged by
ulps, blown up, made non-finite or non-integral, lines repeated, dropped or cut off. Each goes
through ``leppmesh mesh`` in process with a small point cap: it meshes (exit 0), is refused
with one line (exit 2), or stops at the cap (exit 3), never anything else. A file of this kind
found that a circle of zero radius refused a whole SVG and that a tiny area limit filled the
point cap before saying so (tests/core/test_area_budget.py).
"""

from __future__ import annotations

import contextlib
import io
import pathlib
import random
import tempfile

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from meshcheck import check_mesh

from meshcore.cli import main
from meshcore.io import read_mesh

ezdxf = pytest.importorskip("ezdxf")

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "resources" / "examples"
OPTIONS = [[], ["--min-angle", "0"], ["--min-angle", "20"], ["--no-nonobtuse"],
           ["--snap", "0"], ["--snap", "1e-6"], ["--max-area", "1e-5"], ["--strict"]]


def _coordinate(rng: random.Random) -> float:
    c = rng.choice([rng.random() * 100, float(rng.randint(0, 10) * 10)])
    return c + (rng.choice([1e-12, -1e-12, 1e-7, 1e-3]) if rng.random() < 0.2 else 0.0)


def _near(rng: random.Random, pool: list) -> tuple[float, float]:
    """A new point, or one already used nudged by nothing or by a hair."""
    if pool and rng.random() < 0.35:
        x, y = rng.choice(pool)
        hair = rng.choice([0.0, 0.0, 1e-12, 1e-9, 1e-6, 1e-3])
        return x + hair * rng.uniform(-1, 1), y + hair * rng.uniform(-1, 1)
    point = (_coordinate(rng), _coordinate(rng))
    pool.append(point)
    return point


def random_svg(rng: random.Random) -> str:
    pool: list = []
    shapes = []
    for _ in range(rng.randint(1, 6)):
        points = [_near(rng, pool) for _ in range(rng.randint(2, 7))]
        d = "M " + " L ".join(f"{x!r} {y!r}" for x, y in points)
        d += " Z" if rng.random() < 0.7 else ""
        if rng.random() < 0.2:   # a second subpath
            d += " M {!r} {!r} L {!r} {!r} Z".format(*_near(rng, pool), *_near(rng, pool))
        label = rng.choice(["", ' id="hole"', f' id="m{rng.randint(1, 3)}"'])
        shapes.append(f'<path{label} d="{d}"/>')
        if rng.random() < 0.2:
            shapes.append('<rect x="{!r}" y="{!r}" width="{}" height="{}"/>'.format(
                *_near(rng, pool), rng.choice([0, 1e-9, 5, 50]), rng.choice([0, 3, 40])))
        if rng.random() < 0.15:
            shapes.append('<circle cx="{!r}" cy="{!r}" r="{}"/>'.format(
                *_near(rng, pool), rng.choice([0, 1e-9, 1, 30])))
        if rng.random() < 0.15:
            shapes.append('<line x1="{!r}" y1="{!r}" x2="{!r}" y2="{!r}"/>'.format(
                *_near(rng, pool), *_near(rng, pool)))
    return ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
            + "".join(shapes) + "</svg>")


def random_dxf(rng: random.Random) -> str:
    document = ezdxf.new("R2010")
    space = document.modelspace()
    pool: list = []
    for _ in range(rng.randint(1, 5)):
        layer = {"layer": rng.choice(["0", "hole", "m1", "m2", "cut"])}
        kind = rng.random()
        if kind < 0.4:   # a loop as a shuffled soup of lines whose ends nearly meet
            corners = [_near(rng, pool) for _ in range(rng.randint(3, 7))]
            lines = list(zip(corners, corners[1:] + corners[:1], strict=True))
            rng.shuffle(lines)
            for a, b in lines:
                miss = rng.choice([0.0, 0.0, 1e-11, 1e-8, 1e-4])
                space.add_line(a, (b[0] + miss, b[1] - miss), dxfattribs=layer)
        elif kind < 0.7:
            space.add_lwpolyline([_near(rng, pool) for _ in range(rng.randint(2, 7))],
                                 close=rng.random() < 0.7, dxfattribs=layer)
        elif kind < 0.8:
            space.add_circle(_near(rng, pool), rng.choice([1e-9, 1, 20, 50]), dxfattribs=layer)
        elif kind < 0.9:
            space.add_arc(_near(rng, pool), rng.choice([1e-9, 1, 20]), rng.uniform(0, 360),
                          rng.uniform(0, 360), dxfattribs=layer)
        else:
            a = _near(rng, pool)
            space.add_line(a, a if rng.random() < 0.5 else _near(rng, pool), dxfattribs=layer)
    text = io.StringIO()
    document.write(text)
    return text.getvalue()


def damaged_example(rng: random.Random) -> tuple[str, str]:
    """A shipped example with some numbers and lines damaged: (text, suffix)."""
    path = rng.choice(sorted(EXAMPLES.glob("*.poly")) + sorted(EXAMPLES.glob("*.svg")))
    lines = path.read_text().split("\n")
    for i, line in enumerate(lines):
        if line.startswith("#") or rng.random() > 0.15:
            continue
        fields = line.split()
        for k, field in enumerate(fields):
            try:
                value = float(field)
            except ValueError:
                continue
            if rng.random() < 0.3:
                fields[k] = rng.choice([
                    repr(value * (1 + rng.choice([-1, 1]) * 2.2e-16 * rng.randint(1, 4))),
                    repr(value + 1e-13), repr(-value), repr(value * 1e6), "0",
                    rng.choice(["nan", "inf", "1e999", "1e300", "1e-300"]),
                    str(rng.randint(-3, 200)), repr(value + 0.5)])
        lines[i] = " ".join(fields)
    damage = rng.random()
    if damage < 0.1 and len(lines) > 3:
        lines.insert(rng.randrange(len(lines)), rng.choice(lines))
    elif damage < 0.2 and len(lines) > 3:
        del lines[rng.randrange(len(lines))]
    elif damage < 0.25:
        lines = lines[: rng.randrange(len(lines) + 1)]
    return "\n".join(lines), path.suffix


def mesh_it(text: str, suffix: str, options: list[str]):
    with tempfile.TemporaryDirectory() as directory:
        source = pathlib.Path(directory) / f"damaged{suffix}"
        source.write_text(text)
        output = pathlib.Path(directory) / "out.vtu"
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(["mesh", str(source), "-o", str(output), "--max-points", "20000",
                         *options])
        message = err.getvalue()
        assert code in (0, 2, 3), message
        assert "Traceback" not in message and "internal error" not in message, message
        if code == 2:
            assert not output.exists()
            assert message.strip().splitlines()[-1].startswith(f"leppmesh: {source}")
        else:
            check_mesh(read_mesh(output))


SLOW = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SLOW
@given(rng=st.randoms(use_true_random=False), drawing=st.sampled_from(["svg", "dxf"]),
       options=st.sampled_from(OPTIONS))
def test_a_damaged_drawing_meshes_or_is_refused_in_one_line(rng, drawing, options):
    text = random_svg(rng) if drawing == "svg" else random_dxf(rng)
    mesh_it(text, "." + drawing, options)


@SLOW
@given(rng=st.randoms(use_true_random=False), options=st.sampled_from(OPTIONS))
def test_a_damaged_example_meshes_or_is_refused_in_one_line(rng, options):
    mesh_it(*damaged_example(rng), options)



def _tiny_square(suffix: str) -> str:
    """A square with one corner at x = 5e-134: a finite coordinate no predicate can take."""
    if suffix == ".svg":
        return ('<svg xmlns="http://www.w3.org/2000/svg"><path d="M 5e-134 0 L 10 0 L 10 10 '
                'L 0 10 Z"/></svg>')
    document = ezdxf.new()
    document.modelspace().add_lwpolyline([(5e-134, 0), (10, 0), (10, 10), (0, 10)], close=True)
    text = io.StringIO()
    document.write(text)
    return text.getvalue()


@pytest.mark.parametrize("suffix", [".svg", ".dxf"])
@pytest.mark.parametrize("options", [[], ["--strict"]])
def test_a_drawing_with_a_coordinate_out_of_range_is_refused_naming_the_file(suffix, options):
    # Found by the test above in CI: a DXF polyline with a vertex at 5e-134 was refused under
    # --strict without the file's name, the strict reader having no range check of its own.
    drawing = _tiny_square(suffix)
    with tempfile.TemporaryDirectory() as directory:
        source = pathlib.Path(directory) / f"tiny{suffix}"
        source.write_text(drawing)
        output = pathlib.Path(directory) / "o.vtu"
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(["mesh", str(source), "-o", str(output), *options])
    assert code == 2 and not output.exists()
    assert err.getvalue().strip().startswith(f"leppmesh: {source}:")
    assert "out of range" in err.getvalue()
