"""Exact signs of orient2d and incircle, checked against rational arithmetic (Fraction).

Every double is a rational number, so evaluating the determinants on ``Fraction(x)`` gives the
true sign of the predicate for the very doubles passed in. The naive double formulas are kept
here too, to show that the cases below do defeat plain floating point.
"""

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from meshcore.errors import InputError
from meshcore.predicates import (
    incircle,
    incircle_exact,
    incircle_many,
    orient2d,
    orient2d_exact,
    orient2d_many,
)

ORIENT2D_FUNCTIONS = [orient2d, orient2d_exact]
INCIRCLE_FUNCTIONS = [incircle, incircle_exact]

# Integer points on the circle of radius 5 about the origin, counter-clockwise from (5, 0).
CIRCLE_OF_5 = [
    (5, 0), (4, 3), (3, 4), (0, 5), (-3, 4), (-4, 3),
    (-5, 0), (-4, -3), (-3, -4), (0, -5), (3, -4), (4, -3),
]  # fmt: skip


def sign(value):
    return int(value > 0) - int(value < 0)


def orient2d_fraction(ax, ay, bx, by, cx, cy):
    ax, ay, bx, by, cx, cy = map(Fraction, (ax, ay, bx, by, cx, cy))
    return (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


def incircle_fraction(ax, ay, bx, by, cx, cy, dx, dy):
    ax, ay, bx, by, cx, cy, dx, dy = map(Fraction, (ax, ay, bx, by, cx, cy, dx, dy))
    return _incircle_formula(ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy)


def orient2d_naive(ax, ay, bx, by, cx, cy):
    return (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


def incircle_naive(ax, ay, bx, by, cx, cy, dx, dy):
    return _incircle_formula(ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy)


def _incircle_formula(adx, ady, bdx, bdy, cdx, cdy):
    return (
        (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
        + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
        + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady)
    )


def nudge(x, ulps):
    """x moved by ``ulps`` units in the last place (negative: downwards)."""
    toward = math.inf if ulps > 0 else -math.inf
    for _ in range(abs(ulps)):
        x = math.nextafter(x, toward)
    return x


def flat(points):
    return tuple(coordinate for point in points for coordinate in point)


def check_orient2d(points, functions=ORIENT2D_FUNCTIONS):
    """Every function gives the exact sign for every order of the three points."""
    for permuted in itertools.permutations(points):
        args = flat(permuted)
        expected = sign(orient2d_fraction(*args))
        for function in functions:
            assert sign(function(*args)) == expected, (function.__name__, args)


def check_incircle(points, functions=INCIRCLE_FUNCTIONS):
    """Every function gives the exact sign, for the 6 orders of a, b, c and d in each place."""
    for d_index in range(4):
        d = points[d_index]
        others = [point for k, point in enumerate(points) if k != d_index]
        for permuted in itertools.permutations(others):
            args = flat([*permuted, d])
            expected = sign(incircle_fraction(*args))
            for function in functions:
                assert sign(function(*args)) == expected, (function.__name__, args)


def kettner_grid(n):
    """Kettner et al.'s classroom example: the line through q = (12, 12) and r = (24, 24), and
    p on an n x n grid of ulps at (0.5, 0.5), nearly on it. Ordered (q, r, p), so the naive
    formula takes its differences from p, as in the paper."""
    ulp = 2.0**-53
    return [((12.0, 12.0), (24.0, 24.0), (0.5 + i * ulp, 0.5 + j * ulp))
            for i in range(n) for j in range(n)]  # fmt: skip


def integer_circle(radius):
    """All integer points on the circle x*x + y*y = radius**2, counter-clockwise from -pi."""
    points = set()
    for x in range(radius + 1):
        y = math.isqrt(radius * radius - x * x)
        if x * x + y * y == radius * radius:
            points |= {(sx * x, sy * y) for sx in (-1, 1) for sy in (-1, 1)}
    return sorted(((float(x), float(y)) for x, y in points), key=lambda p: math.atan2(p[1], p[0]))


def translated_circle(offset, scale):
    return [(offset + x * scale, offset + y * scale) for x, y in CIRCLE_OF_5]


# --- orient2d ----------------------------------------------------------------------------------


@pytest.mark.nojit
@pytest.mark.parametrize("function", ORIENT2D_FUNCTIONS)
def test_orient2d_signs_of_plain_triangles(function):
    assert function(0.0, 0.0, 1.0, 0.0, 0.0, 1.0) > 0
    assert function(0.0, 0.0, 0.0, 1.0, 1.0, 0.0) < 0
    assert function(0.0, 0.0, 1.0, 1.0, 3.0, 3.0) == 0.0
    assert function(2.0, 5.0, 2.0, 5.0, -1.0, 7.0) == 0.0
    assert function(2.0, 5.0, 2.0, 5.0, 2.0, 5.0) == 0.0
    assert function(0.0, 0.0, 1.0, 0.0, 0.0, 1.0) == pytest.approx(1.0)


@pytest.mark.parametrize("angle_step", range(16))
@pytest.mark.parametrize("length", [1.0, 1e3, 1e6])
@pytest.mark.parametrize("origin", [(0.0, 0.0), (1e6, -1e6), (0.1, 0.3)])
def test_orient2d_one_ulp_off_a_line(angle_step, length, origin):
    """A point on a line (as far as rounding allows) and its neighbours one ulp away in x and
    in y, for lines of every direction, short and long, near the origin and far from it."""
    angle = angle_step * math.pi / 8
    ax, ay = origin
    bx, by = ax + length * math.cos(angle), ay + length * math.sin(angle)
    for t in (0.25, 1 / 3, 0.5, 2.0):
        px, py = ax + t * (bx - ax), ay + t * (by - ay)
        candidates = [(px, py)]
        candidates += [(nudge(px, u), py) for u in (-1, 1)]
        candidates += [(px, nudge(py, u)) for u in (-1, 1)]
        for p in candidates:
            check_orient2d([(ax, ay), (bx, by), p])


@pytest.mark.nojit
def test_orient2d_naive_formula_gets_the_sign_wrong_and_ours_does_not():
    ulp = 2.0**-53
    args = (12.0, 12.0, 24.0, 24.0, 0.5 + 41 * ulp, 0.5 + 48 * ulp)
    expected = sign(orient2d_fraction(*args))
    assert expected != 0
    assert sign(orient2d_naive(*args)) == -expected, "the naive formula flips this sign"
    assert sign(orient2d(*args)) == expected
    assert sign(orient2d_exact(*args)) == expected


def test_orient2d_on_the_whole_kettner_grid():
    naive_flipped = 0
    for points in kettner_grid(64):
        check_orient2d(list(points))
        args = flat(points)
        naive_flipped += sign(orient2d_naive(*args)) == -sign(orient2d_fraction(*args)) != 0
    assert naive_flipped > 0


def test_orient2d_near_1e6_with_features_of_1e_minus_3():
    """Nearly collinear triples 1e-3 apart around (1e6, 1e6): the third point is a rounded
    multiple of the first step, moved by up to two ulps. (The naive formula happens to be exact
    here: the differences are exact and short, so are their products; incircle is not so lucky,
    see test_incircle_near_1e6_with_features_of_1e_minus_3.)"""
    rng = np.random.default_rng(20240601)
    for _ in range(300):
        ax, ay = 1e6 + rng.integers(-1000, 1000, size=2) * 0.37
        step_x, step_y = rng.integers(-5, 6, size=2) * 1e-3
        k = int(rng.integers(2, 7))
        cx = nudge(ax + k * step_x, int(rng.integers(-2, 3)))
        cy = nudge(ay + k * step_y, int(rng.integers(-2, 3)))
        check_orient2d([(ax, ay), (ax + step_x, ay + step_y), (cx, cy)])


# --- incircle ----------------------------------------------------------------------------------


@pytest.mark.nojit
@pytest.mark.parametrize("function", INCIRCLE_FUNCTIONS)
def test_incircle_signs_of_plain_configurations(function):
    a, b, c = (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)
    assert function(*a, *b, *c, 0.0, 0.0) > 0
    assert function(*a, *b, *c, 0.0, 2.0) < 0
    assert function(*a, *b, *c, 0.0, -1.0) == 0.0
    assert function(*c, *b, *a, 0.0, 0.0) < 0, "clockwise a, b, c flip the sign"
    assert function(*a, *b, *c, 0.0, 0.0) == pytest.approx(2.0)


@pytest.mark.nojit
@pytest.mark.parametrize("function", INCIRCLE_FUNCTIONS)
def test_incircle_is_zero_on_integer_cocircular_points(function):
    points = CIRCLE_OF_5
    for i, j, k, m in [(0, 1, 2, 3), (0, 4, 8, 11), (2, 5, 9, 6), (1, 3, 7, 10)]:
        assert function(*flat([points[i], points[j], points[k], points[m]])) == 0.0


@pytest.mark.parametrize(
    "offset, scale",
    [(0.0, 1.0), (0.0, 2.0**-30), (2.0**20, 2.0**-10), (-(2.0**20), 2.0**-10), (3e5, 0.25)],
)
def test_incircle_on_translated_cocircular_grids(offset, scale):
    """Power-of-two scales and offsets that keep the points exactly cocircular (every
    coordinate fits in 53 bits): zero on every quadruple, and the exact sign one ulp away."""
    points = translated_circle(offset, scale)
    for quadruple in itertools.combinations(points, 4):
        args = flat(quadruple)
        for function in INCIRCLE_FUNCTIONS:
            assert function(*args) == 0.0, (function.__name__, args)
    for a, b, c, d in itertools.combinations(points[::2] + points[1:4], 4):
        for moved in [(nudge(d[0], u), d[1]) for u in (-1, 1)] + [
            (d[0], nudge(d[1], u)) for u in (-1, 1)
        ]:
            check_incircle([a, b, c, moved])


@pytest.mark.parametrize("offset, scale", [(0.0, 1.0), (2.0**20, 2.0**-10)])
def test_incircle_one_ulp_inside_is_inside_and_outside_is_outside(offset, scale):
    """The sign agrees with the geometry (squared distance to the centre against the squared
    radius), not only with the determinant: a, b, c counter-clockwise, d nudged by one ulp."""
    points = translated_circle(offset, scale)
    radius_squared = Fraction(5 * scale) ** 2
    for a, b, c in itertools.combinations(points[:7], 3):
        for d in points[7:]:
            for u in (-1, 1):
                for moved in [(nudge(d[0], u), d[1]), (d[0], nudge(d[1], u))]:
                    distance_squared = (Fraction(moved[0]) - Fraction(offset)) ** 2 + (
                        Fraction(moved[1]) - Fraction(offset)
                    ) ** 2
                    inside = sign(radius_squared - distance_squared)
                    assert inside != 0
                    for function in INCIRCLE_FUNCTIONS:
                        assert sign(function(*a, *b, *c, *moved)) == inside


@pytest.mark.nojit
def test_incircle_naive_formula_gets_the_sign_wrong_and_ours_does_not():
    # Integer points on the circle of radius 5**8, the last moved one ulp outwards.
    args = (-329375.0, -210000.0, -312500.0, -234375.0, -293825.0, -257400.0,
            math.nextafter(-234375.0, -math.inf), -312500.0)  # fmt: skip
    expected = sign(incircle_fraction(*args))
    assert expected == -1
    assert sign(incircle_naive(*args)) == 1, "the naive formula flips this sign"
    assert sign(incircle(*args)) == expected
    assert sign(incircle_exact(*args)) == expected


def test_incircle_one_ulp_off_large_integer_circles():
    for radius in (65 * 5**4, 5**8):
        points = integer_circle(radius)
        naive_flipped = 0
        for a, b, c, d in itertools.combinations(points[:8], 4):
            for u in (-1, 1):
                for moved in [(nudge(d[0], u), d[1]), (d[0], nudge(d[1], u))]:
                    check_incircle([a, b, c, moved])
                    args = flat([a, b, c, moved])
                    expected = sign(incircle_fraction(*args))
                    naive_flipped += sign(incircle_naive(*args)) == -expected != 0
        assert naive_flipped > 0


@pytest.mark.parametrize("offset", [1e6, 1e6 + 0.5, -123456.789])
@pytest.mark.parametrize("scale", [1e-3, 1e-4])
def test_incircle_near_1e6_with_features_of_1e_minus_3(offset, scale):
    points = translated_circle(offset, scale)
    naive_wrong = 0
    for quadruple in itertools.combinations(points, 4):
        check_incircle(list(quadruple))
        args = flat(quadruple)
        naive_wrong += sign(incircle_naive(*args)) != sign(incircle_fraction(*args))
    assert naive_wrong > 0


def test_incircle_near_1e6_random_features_of_1e_minus_3():
    rng = np.random.default_rng(7)
    base = 1e6 + rng.integers(-1000, 1000, size=(300, 1, 2)) * 0.37
    offsets = rng.integers(-5, 6, size=(300, 4, 2)) * 1e-3
    for quadruple in base + offsets:
        check_incircle([tuple(map(float, point)) for point in quadruple])


@pytest.mark.parametrize("centre", [(0.5, 0.0), (1.0, 1.0), (3.0, -0.75), (1e-3, 2e-3)])
def test_incircle_near_circles_across_binades(centre):
    # Stage B (the determinant of the rounded differences, exact as an expansion) decides
    # when the differences were exact, which points on a circle that crosses a power of two
    # do not give: a difference of coordinates in two binades rounds. A few ulps off such
    # circles, its error bound and the exact stage must take over where it cannot decide.
    rng = np.random.default_rng(11)
    cx, cy = centre
    radius = math.hypot(cx, cy) if cx * cy != 0 else abs(cx) + abs(cy)
    for _ in range(120):
        angles = rng.uniform(0, 2 * math.pi, 4)
        points = []
        for angle in angles:
            x = cx + radius * math.cos(angle)
            y = cy + radius * math.sin(angle)
            for _ in range(int(rng.integers(0, 3))):
                x = math.nextafter(x, math.inf if rng.random() < 0.5 else -math.inf)
                y = math.nextafter(y, math.inf if rng.random() < 0.5 else -math.inf)
            points.append((x, y))
        check_incircle(points)


def test_stage_b_decides_cocircular_points_with_exact_differences_and_only_then():
    from meshcore.predicates import _incircle_stage_b

    # Integer points on a circle of radius 5 around (1024, 1024): every difference is exact.
    a, b, c, d = (1027.0, 1028.0), (1019.0, 1024.0), (1024.0, 1029.0), (1028.0, 1021.0)
    det, certain = _incircle_stage_b(*a, *b, *c, *d, 1.0)
    assert certain and det == 0.0
    # A difference that rounds (1 + 2**-52 minus 2**-60): an undecided determinant (the
    # bound made huge) is not trusted.
    a, b, c, d = (1.0 + 2.0**-52, 0.0), (0.0, 1.0), (-1.0, 0.0), (2.0**-60, -0.75)
    det, certain = _incircle_stage_b(*a, *b, *c, *d, 1e300)
    assert not certain


@st.composite
def nearly_collinear_with_exact_differences(draw):
    """Three points on or within a few ulps of a line through nearby points of one binade
    (so a - c and b - c are exact by Sterbenz's lemma), as along a straight boundary."""
    base = draw(st.sampled_from([1.0, 1024.0, 3.0 * 2.0**40, 2.0**-30]))
    step = base * 2.0**-draw(st.integers(4, 40))
    ulp = math.ulp(base)
    a = (base, base)
    i, j = draw(st.integers(1, 8)), draw(st.integers(1, 8))  # all within [base, 1.5 base]
    b = (base + i * step, base + i * step + draw(st.integers(-3, 3)) * ulp)
    c = (base + j * step + draw(st.integers(-3, 3)) * ulp, base + j * step)
    return a, b, c


@settings(max_examples=500, deadline=None)
@given(nearly_collinear_with_exact_differences())
def test_orient2d_stage_b_decides_nearly_collinear_points_exactly(points):
    from meshcore.predicates import _orient2d_stage_b

    a, b, c = points
    assume(all(math.isfinite(v) for p in points for v in p))
    exact = orient2d_fraction(*a, *b, *c)
    det, certain = _orient2d_stage_b(*a, *b, *c)
    # The differences are exact here, so the stage must decide, and rightly.
    assert certain, points
    assert sign(det) == sign(exact), points
    assert sign(orient2d(*a, *b, *c)) == sign(exact), points


def test_orient2d_stage_b_does_not_trust_rounded_differences():
    from meshcore.predicates import _orient2d_stage_b

    # 1 + 2**-52 minus 2**-60 rounds: the stage leaves it to the exact one.
    det, certain = _orient2d_stage_b(1.0 + 2.0**-52, 0.0, 0.5, 0.5, 2.0**-60, 1.0)
    assert not certain
    # Points collinear on a boundary line, differences exact: decided as zero.
    det, certain = _orient2d_stage_b(0.0, 0.25, 0.0, 0.75, 0.0, 0.5)
    assert certain and det == 0.0


def test_exact_stages_use_stack_scratch_in_compiled_code():
    """The exact stages' scratch arrays live on the kernel's stack, not the heap: compiled
    incircle_exact, stage B and orient2d_exact allocate nothing (numba's allocator is never
    called), and still give exact signs on cocircular and collinear input."""
    import numba

    from meshcore import predicates

    if numba.config.DISABLE_JIT:
        pytest.skip("compiled code only")
    for kernel in (predicates.incircle_exact, predicates._incircle_stage_b,
                   predicates.orient2d_exact):
        copy = numba.njit(kernel.py_func)
        copy.compile((numba.float64,) * kernel.py_func.__code__.co_argcount)
        body = next(iter(copy.inspect_llvm().values()))
        # The kernel's own function (not its Python or C wrappers), by its mangled name.
        mangled = f"@_ZN8meshcore10predicates{len(kernel.__name__)}{kernel.__name__}B"
        own = [f for f in body.split("\ndefine ") if mangled in f.split("\n", 1)[0]]
        assert own and not any("NRT_MemInfo_alloc" in f for f in own), kernel.__name__
    assert incircle_exact(5, 0, 0, 5, -5, 0, 3, -4) == 0.0
    assert orient2d_exact(0.0, 0.25, 0.0, 0.75, 0.0, 0.5) == 0.0


# --- the double-double stage (before stage B's expansion) --------------------------------------


def filter_permanent(adx, ady, bdx, bdy, cdx, cdy):
    """The permanent incircle's filter computes, in the same double operations."""
    return ((abs(bdx * cdy) + abs(cdx * bdy)) * (adx * adx + ady * ady)
            + (abs(cdx * ady) + abs(adx * cdy)) * (bdx * bdx + bdy * bdy)
            + (abs(adx * bdy) + abs(bdx * ady)) * (cdx * cdx + cdy * cdy))


def assert_double_double_sound(differences):
    """Where the double-double stage says it is certain, its sign is the exact one; on an
    exact zero it never is. Returns whether it was certain."""
    from meshcore.predicates import _incircle_double_double

    det, certain = _incircle_double_double(*differences, filter_permanent(*differences))
    exact = _incircle_formula(*map(Fraction, differences))
    if certain:
        assert sign(det) == sign(exact), differences
    if exact == 0:
        assert not certain, differences
    return certain


def in_stage_range(values):
    """The stage's precondition: every difference 0 or in [2**-200, 2**200] in magnitude."""
    return all(v == 0.0 or 2.0**-200 <= abs(v) <= 2.0**200 for v in values)


@st.composite
def circle_differences(draw):
    """(a - d, b - d, c - d) for four points rounded onto a circle through d = the origin,
    each moved by a few ulps, and scaled by a power of two (exactly): the nearly cocircular
    input this stage is for."""
    centre = (draw(st.floats(-10.0, 10.0)), draw(st.floats(-10.0, 10.0)))
    radius = math.hypot(*centre)
    assume(radius > 1e-3)
    scale = 2.0 ** draw(st.integers(min_value=-150, max_value=150))
    values = []
    for _ in range(3):
        angle = draw(st.floats(0.0, 2 * math.pi))
        x = centre[0] + radius * math.cos(angle)
        y = centre[1] + radius * math.sin(angle)
        values += [nudge(x, draw(ulp_steps)) * scale, nudge(y, draw(ulp_steps)) * scale]
    assume(in_stage_range(values))
    return tuple(values)


@st.composite
def spread_differences(draw):
    """Six differences of unrelated magnitudes across the stage's whole range (2**-200 to
    2**200, or zero): the error bound's products and roundings at their extremes."""
    values = []
    for _ in range(6):
        if draw(st.integers(0, 7)) == 0:
            values.append(0.0)
            continue
        mantissa = draw(st.floats(0.5, 1.0, exclude_max=True))
        exponent = draw(st.integers(min_value=-199, max_value=200))
        values.append(draw(st.sampled_from([-1.0, 1.0])) * math.ldexp(mantissa, exponent))
    return tuple(values)


@st.composite
def exactly_cocircular_differences(draw):
    """Differences of four points of an integer circle (exactly cocircular: the determinant is
    zero), scaled by a power of two, one of them perhaps moved by a few ulps."""
    radius = draw(st.sampled_from([5, 25, 65, 325, 1105]))
    quadruple = draw(st.permutations(integer_circle(radius)))[:4]
    scale = 2.0 ** draw(st.integers(min_value=-150, max_value=150))
    (dx, dy) = quadruple[3]
    values = []
    for x, y in quadruple[:3]:
        values += [(x - dx) * scale, (y - dy) * scale]
    values[0] = nudge(values[0], draw(ulp_steps))
    assume(in_stage_range(values))
    return tuple(values)


@settings(max_examples=600, deadline=None)
@given(circle_differences())
def test_double_double_stage_matches_fraction_near_cocircular(differences):
    assert_double_double_sound(differences)


@settings(max_examples=400, deadline=None)
@given(spread_differences())
def test_double_double_stage_matches_fraction_across_its_range(differences):
    assert_double_double_sound(differences)


@settings(max_examples=300, deadline=None)
@given(exactly_cocircular_differences())
def test_double_double_stage_matches_fraction_on_exact_circles(differences):
    assert_double_double_sound(differences)


@pytest.mark.nojit
def test_double_double_stage_decides_rounded_points_on_a_small_circle():
    # The benchmark's cocircular input: points rounded onto a circle of radius 1/80, whose
    # differences are exact (Sterbenz) and whose determinants lie below the filter's bound.
    # The double-double stage must decide nearly all of them (else the expansion runs), and
    # rightly.
    from meshcore.predicates import _ICC_FILTER

    rng = np.random.default_rng(5)
    centre, radius = (0.3125, 0.6875), 1.0 / 80.0
    undecided_by_filter = decided = 0
    for _ in range(400):
        angles = np.sort(rng.uniform(0.0, 2 * math.pi, 4))
        quadruple = [(centre[0] + radius * math.cos(t), centre[1] + radius * math.sin(t))
                     for t in angles]
        (dx, dy) = quadruple[3]
        differences = tuple(v for x, y in quadruple[:3] for v in (x - dx, y - dy))
        exact_differences = all(Fraction(x) - Fraction(dx) == Fraction(x - dx)
                                and Fraction(y) - Fraction(dy) == Fraction(y - dy)
                                for x, y in quadruple[:3])
        naive = _incircle_formula(*differences)
        if not exact_differences or abs(naive) > _ICC_FILTER * filter_permanent(*differences):
            continue
        undecided_by_filter += 1
        decided += assert_double_double_sound(differences)
    assert undecided_by_filter >= 100
    assert decided >= 0.95 * undecided_by_filter


# --- extreme magnitudes ------------------------------------------------------------------------


@pytest.mark.nojit
def test_subnormal_coordinates():
    tiny = 2.0**-1074
    for function in ORIENT2D_FUNCTIONS:
        assert function(0.0, 0.0, 3 * tiny, 0.0, 0.0, 7 * tiny) > 0
        assert function(0.0, 0.0, 0.0, 7 * tiny, 3 * tiny, 0.0) < 0
        assert function(tiny, tiny, 2 * tiny, 2 * tiny, 5 * tiny, 5 * tiny) == 0.0
    circle = [(x * tiny, y * tiny) for x, y in CIRCLE_OF_5]
    a, b, c, d = circle[0], circle[2], circle[5], circle[9]
    for function in INCIRCLE_FUNCTIONS:
        assert function(*a, *b, *c, *d) == 0.0
        assert function(*a, *b, *c, d[0], d[1] + tiny) > 0
        assert function(*a, *b, *c, d[0], d[1] - tiny) < 0


@pytest.mark.parametrize("exponent", [-1000, -700, -300, 300, 700, 950])
def test_uniformly_tiny_and_huge_configurations(exponent):
    """Scaling by 2**k is exact and keeps every sign; the double filter under- or overflows
    here, so this exercises the guard and the scaling of the exact stage."""
    scale = 2.0**exponent
    for points in kettner_grid(4):
        check_orient2d([(x * scale, y * scale) for x, y in points])
    circle = translated_circle(2.0**20, 2.0**-10)
    for a, b, c, d in itertools.combinations(circle[:6], 4):
        moved = (nudge(d[0], 1), d[1])
        check_incircle([(x * scale, y * scale) for x, y in (a, b, c, moved)])


def test_coordinates_whose_differences_overflow():
    big = 1.5e308
    y = 1e200
    for u in (-1, 0, 1):
        check_orient2d([(-big, -big), (big, big), (y, nudge(y, u))])
    check_incircle([(big, 0.0), (0.0, big), (-big, 0.0), (0.0, nudge(-big, 1))])
    check_incircle([(big, 0.0), (0.0, big), (-big, 0.0), (1e200, 1e200)])


@pytest.mark.parametrize("exponent", [150, 199, 200, 201, 450, 451, 600, 1074])
def test_coordinates_far_smaller_than_the_largest(exponent):
    """One coordinate 2**-k times the largest, in configurations whose sign it decides: the
    expansions handle the narrower spreads, the rational fallback the wider ones."""
    x = 2.0**-exponent
    check_incircle([(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (x, -1.0)])
    check_incircle([(x, 1.0), (-1.0, 0.0), (x, -1.0), (1.0, x)])
    check_orient2d([(x, 2 * x), (3 * x, 5 * x), (1.0, 1.0)])
    check_orient2d([(0.0, 0.0), (1.0, 0.0), (0.25, -x)])
    check_orient2d([(0.0, x), (1.0, 0.0), (-1.0, 0.0)])


@pytest.mark.nojit
def test_one_subnormal_off_the_x_axis():
    for function in ORIENT2D_FUNCTIONS:
        assert function(0.0, 0.0, 1.0, 0.0, 0.25, -(2.0**-1074)) < 0
        assert function(0.0, 0.0, 1.0, 0.0, 0.25, 2.0**-1074) > 0
    for function in INCIRCLE_FUNCTIONS:
        assert function(1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 2.0**-1074, -1.0) < 0


# --- property tests ----------------------------------------------------------------------------

# Coordinates a mesh meets (|x| <= 1e6, and 0 or >= 1e-30), and any finite double at all.
coordinates = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False).map(
    lambda x: 0.0 if abs(x) < 1e-30 else x
)
points = st.tuples(coordinates, coordinates)
any_finite = st.floats(allow_nan=False, allow_infinity=False)
any_points = st.tuples(any_finite, any_finite)
offsets = st.sampled_from([0.0, 1.0, 1e6, -123456.789, 2.0**20])
ulp_steps = st.integers(min_value=-3, max_value=3)


@st.composite
def near_collinear_triples(draw):
    """a, b and a point rounded onto their line (between, beyond or before), moved by a few ulps."""
    offset = draw(offsets)
    (ax, ay), (bx, by) = draw(points), draw(points)
    ax, ay, bx, by = ax + offset, ay + offset, bx + offset, by + offset
    t = draw(st.floats(min_value=-2.0, max_value=3.0))
    px = nudge(ax + t * (bx - ax), draw(ulp_steps))
    py = nudge(ay + t * (by - ay), draw(ulp_steps))
    return draw(st.permutations([(ax, ay), (bx, by), (px, py)]))


@st.composite
def near_cocircular_quadruples(draw):
    """Four points rounded onto one circle, the last moved by a few ulps."""
    offset = draw(offsets)
    radius = draw(st.floats(min_value=1e-3, max_value=1e3))
    angles = draw(st.lists(st.floats(min_value=0.0, max_value=2 * math.pi), min_size=4, max_size=4))
    quadruple = [
        (offset + radius * math.cos(angle), offset + radius * math.sin(angle)) for angle in angles
    ]
    dx, dy = quadruple[3]
    quadruple[3] = (nudge(dx, draw(ulp_steps)), nudge(dy, draw(ulp_steps)))
    return quadruple


@st.composite
def exactly_cocircular_quadruples(draw):
    """Four points of CIRCLE_OF_5, scaled and offset exactly, the last moved by a few ulps."""
    scale = 2.0 ** draw(st.integers(min_value=-40, max_value=10))
    offset = draw(st.sampled_from([0.0, 2.0**20, -(2.0**15), 12345.0]))
    quadruple = draw(st.permutations(CIRCLE_OF_5))[:4]
    quadruple = [(offset + x * scale, offset + y * scale) for x, y in quadruple]
    dx, dy = quadruple[3]
    quadruple[3] = (nudge(dx, draw(ulp_steps)), nudge(dy, draw(ulp_steps)))
    return quadruple


def assert_orient2d_matches_fraction(triple):
    args = flat(triple)
    exact = orient2d_fraction(*args)
    assert sign(orient2d(*args)) == sign(exact)
    value = orient2d_exact(*args)
    assert sign(value) == sign(exact)
    if 1e-290 < abs(exact) < 1e290:
        assert math.isclose(value, float(exact), rel_tol=1e-12)


def assert_incircle_matches_fraction(quadruple):
    args = flat(quadruple)
    exact = incircle_fraction(*args)
    assert sign(incircle(*args)) == sign(exact)
    value = incircle_exact(*args)
    assert sign(value) == sign(exact)
    if 1e-290 < abs(exact) < 1e290:
        assert math.isclose(value, float(exact), rel_tol=1e-12)


@settings(max_examples=300, deadline=None)
@given(st.tuples(points, points, points))
def test_orient2d_matches_fraction_on_random_points(triple):
    assert_orient2d_matches_fraction(triple)


@settings(max_examples=300, deadline=None)
@given(st.tuples(any_points, any_points, any_points))
def test_orient2d_matches_fraction_on_any_finite_doubles(triple):
    assert_orient2d_matches_fraction(triple)


@settings(max_examples=500, deadline=None)
@given(near_collinear_triples())
def test_orient2d_matches_fraction_near_collinear(triple):
    assert_orient2d_matches_fraction(triple)


@settings(max_examples=300, deadline=None)
@given(st.tuples(points, points, points, points))
def test_incircle_matches_fraction_on_random_points(quadruple):
    assert_incircle_matches_fraction(quadruple)


@settings(max_examples=300, deadline=None)
@given(st.tuples(any_points, any_points, any_points, any_points))
def test_incircle_matches_fraction_on_any_finite_doubles(quadruple):
    assert_incircle_matches_fraction(quadruple)


@settings(max_examples=500, deadline=None)
@given(near_cocircular_quadruples())
def test_incircle_matches_fraction_near_cocircular(quadruple):
    assert_incircle_matches_fraction(quadruple)


@settings(max_examples=300, deadline=None)
@given(exactly_cocircular_quadruples())
def test_incircle_matches_fraction_near_exactly_cocircular(quadruple):
    assert_incircle_matches_fraction(quadruple)


@settings(max_examples=200, deadline=None)
@given(
    near_collinear_triples(),
    near_cocircular_quadruples(),
    st.integers(min_value=-1000, max_value=950),
)
def test_signs_survive_power_of_two_scaling(triple, quadruple, exponent):
    """Scaling every coordinate by 2**k keeps each sign, as long as no coordinate underflows;
    and whatever the scaling did, the sign is that of the scaled doubles."""
    scale = 2.0**exponent

    def exactly_scaled(points):
        return all(x == 0.0 or abs(x * scale) >= 2.0**-1022 for x in flat(points))

    scaled = flat([(x * scale, y * scale) for x, y in triple])
    assert sign(orient2d(*scaled)) == sign(orient2d_fraction(*scaled))
    if exactly_scaled(triple):
        assert sign(orient2d(*scaled)) == sign(orient2d_fraction(*flat(triple)))
    scaled = flat([(x * scale, y * scale) for x, y in quadruple])
    assert sign(incircle(*scaled)) == sign(incircle_fraction(*scaled))
    if exactly_scaled(quadruple):
        assert sign(incircle(*scaled)) == sign(incircle_fraction(*flat(quadruple)))


# --- vectorised helpers ------------------------------------------------------------------------


@pytest.mark.nojit
def test_many_helpers_match_the_scalar_predicates():
    rng = np.random.default_rng(3)
    a, b, c, d = (rng.integers(-3, 4, size=(40, 2)).astype(float) for _ in range(4))
    orientations = orient2d_many(a, b, c)
    assert orientations.shape == (40,) and orientations.dtype == np.float64
    for i in range(40):
        assert orientations[i] == orient2d(*a[i], *b[i], *c[i])
    circles = incircle_many(a, b, c, d)
    for i in range(40):
        assert circles[i] == incircle(*a[i], *b[i], *c[i], *d[i])
    assert np.array_equal(orient2d_many(a, b, [0.0, 0.0]), orient2d_many(a, b, np.zeros((40, 2))))
    assert orient2d_many(np.empty((0, 2)), np.empty((0, 2)), np.empty((0, 2))).shape == (0,)


def test_many_helpers_reject_bad_input():
    points = np.zeros((5, 2))
    with pytest.raises(InputError, match=r"shape \(n, 2\)"):
        orient2d_many(np.zeros((5, 3)), np.zeros((5, 3)), np.zeros((5, 3)))
    with pytest.raises(InputError, match="one shape"):
        incircle_many(np.zeros((4, 2)), points, points, points)
    with pytest.raises(InputError, match="finite"):
        orient2d_many(np.full((5, 2), np.nan), points, points)
    with pytest.raises(InputError, match="numeric"):
        orient2d_many([["a", "b"]], points[:1], points[:1])
