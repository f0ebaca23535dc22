"""Robust geometric predicates: ``orient2d`` and ``incircle`` with exact signs.

The scheme is Shewchuk's ("Adaptive Precision Floating-Point Arithmetic and Fast Robust
Geometric Predicates", 1997), in two stages instead of his four:

1. Filter. Evaluate the determinant in plain double arithmetic together with an a-priori bound
   on its rounding error (Shewchuk's ``ccwerrboundA`` and ``iccerrboundA``, times the permanent,
   the same sum with every product taken in absolute value). When ``|det|`` exceeds the bound,
   the sign is certain and the double is returned. This is the path of almost every call; it
   costs a few flops and one well-predicted branch (about 2 ns for orient2d, 6 ns for
   incircle, inside a numba loop).
2. Exact. Otherwise evaluate the determinant exactly as a floating-point *expansion*: a sum of
   doubles, sorted by magnitude and nonoverlapping, whose largest component has the sign of the
   whole sum. ``two_sum``/``two_diff`` give the exact rounding error of an addition, and
   ``two_product`` (Dekker's split; Python 3.11 has no ``math.fma``) that of a product, so the
   expansion arithmetic below (sum of expansions, expansion times double, zero components
   dropped) loses nothing. ``incircle`` uses the lifted 4x4 determinant on the original
   coordinates (Shewchuk's ``incircleexact``), so no rounded difference ever enters it.

Over- and underflow, which plain expansion arithmetic does not survive:

- The filter sends every call whose double evaluation overflowed (an ``inf`` or ``nan``
  reaches the determinant and the permanent) to the exact stage, and its bound carries an
  absolute term for products that fell into the subnormal range, so a tiny determinant is never
  trusted blindly.
- The exact stage first scales all coordinates by one power of two (exact, and it keeps the
  sign of a homogeneous determinant) so that the largest magnitude lies in [0.5, 1). Then
  nothing overflows, and nothing underflows as long as every nonzero coordinate is at least
  ``2**-450`` (orient2d) or ``2**-200`` (incircle, about 6e-61) times the largest one of the
  call, whatever their absolute scale (1e-300 and 1e300 included).
- Coordinates spread wider than that (a 5e-324 next to a 1.0, say) fall back to rational
  arithmetic in Python (``fractions``, called from compiled code through
  :func:`meshcore._compile.interpreted`): slow, but exact, and practically never needed. So the
  sign is exact for any finite doubles; Shewchuk's code, which has neither the scaling nor the
  fallback, can be wrong there.

Only the sign is guaranteed. The magnitude is approximate: the exact stage gives it to a
relative 1e-15 or so (saturating at +-inf and +-5e-324 rather than losing the sign); the
filter's double is only known to lie within its error bound of the truth, which near a
degeneracy may leave few correct digits.

Every function runs compiled (``njit``) and, unchanged, as plain Python under
``NUMBA_DISABLE_JIT=1``. Numba must not be given ``fastmath`` here: the error-free
transformations rely on strict IEEE round-to-nearest evaluation in source order.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from meshcore.errors import InputError

from ._compile import FLOAT64, POINTS, interpreted, njit
from ._compile.stack import stack_doubles

# Half an ulp of 1.0: the relative error of one rounded operation (Shewchuk's epsilon).
_EPSILON = 2.0**-53
# Dekker's splitter for 53-bit doubles: 2**ceil(53/2) + 1.
_SPLITTER = 2.0**27 + 1.0
# Relative error bounds of the double evaluations below (Shewchuk's ccwerrboundA, iccerrboundA).
CCW_ERRBOUND_A = (3.0 + 16.0 * _EPSILON) * _EPSILON
ICC_ERRBOUND_A = (10.0 + 96.0 * _EPSILON) * _EPSILON
ICC_ERRBOUND_B = (4.0 + 48.0 * _EPSILON) * _EPSILON
# The filters use bounds a hair (2**-30, relative) above Shewchuk's, so that the underflow
# terms added to them below survive the rounding of the bound itself.
_CCW_FILTER = CCW_ERRBOUND_A * (1.0 + 2.0**-30)
_ICC_FILTER = ICC_ERRBOUND_A * (1.0 + 2.0**-30)
# A product that underflows loses up to eta = 2**-1075 (half the smallest subnormal), an
# absolute error that relative bounds miss; in incircle the other factors of its term multiply
# it, and the lifts bound those factors. The worst total is about 3 eta in orient2d and
# (6 * lifts + 15) eta in incircle; times the filter constants, the terms below give more than
# 40 eta and 600 eta per unit of (lifts + 1). They sit inside the parentheses so that every
# operand stays a normal number: an error term added outside, itself subnormal, made incircle
# three times slower (subnormal arithmetic costs some 100 cycles on x86).
_ORIENT2D_UNDERFLOW = 2.0**-1018
_INCIRCLE_UNDERFLOW = 2.0**-1016
_SMALLEST_SUBNORMAL = 2.0**-1074
# Once the largest coordinate magnitude is scaled into [0.5, 1), expansion arithmetic is exact if
# every nonzero coordinate is at least this large: then every product of the determinant's
# degree (2 or 4) and all its rounding errors are multiples of 2**-1008 or more, never subnormal.
_ORIENT2D_SMALLEST = 2.0**-450
_INCIRCLE_SMALLEST = 2.0**-200

# Scratch sizes (doubles) of the exact stages; the layout is spelled out where they are used.
_ORIENT_WORK = 32
_INCIRCLE_WORK = 1308
# Stage B works on the rounded differences, exact as expansions when every difference lies in
# [2**-200, 2**200] in magnitude (or is zero): then no product of four of them, nor any of
# their rounding errors, leaves the normal range.
_STAGE_B_LOW = 2.0**-200
_STAGE_B_HIGH = 2.0**200
_STAGE_B_WORK = 456
# The double-double stage's bound on its own error, relative to the permanent: the analysis
# at _incircle_double_double gives 53 eps^2 of the exact permanent; 256 eps^2 of the rounded one
# leaves a margin of four.
_ICC_ERRBOUND_DD = 256.0 * _EPSILON * _EPSILON


# --- error-free transformations ----------------------------------------------------------------
# Each returns (x, y) with x the rounded result and y its exact rounding error: x + y is exact.


@njit(cache=True)
def _two_sum(a, b):
    x = a + b
    b_virtual = x - a
    a_virtual = x - b_virtual
    return x, (a - a_virtual) + (b - b_virtual)


@njit(cache=True)
def _fast_two_sum(a, b):
    """Precondition: |a| >= |b| (or a == 0)."""
    x = a + b
    return x, b - (x - a)


@njit(cache=True)
def _two_diff(a, b):
    x = a - b
    b_virtual = a - x
    a_virtual = x + b_virtual
    return x, (a - a_virtual) + (b_virtual - b)


@njit(cache=True)
def _split(a):
    """a = hi + lo exactly, each half with at most 26 significant bits."""
    c = _SPLITTER * a
    hi = c - (c - a)
    return hi, a - hi


@njit(cache=True)
def _two_product_presplit(a, b, b_hi, b_lo):
    x = a * b
    a_hi, a_lo = _split(a)
    error = x - a_hi * b_hi - a_lo * b_hi - a_hi * b_lo
    return x, a_lo * b_lo - error


@njit(cache=True)
def _two_product(a, b):
    b_hi, b_lo = _split(b)
    return _two_product_presplit(a, b, b_hi, b_lo)


@njit(cache=True)
def _two_one_diff(a1, a0, b):
    """(a1 + a0) - b as a 3-component expansion, largest first."""
    i, x0 = _two_diff(a0, b)
    x2, x1 = _two_sum(a1, i)
    return x2, x1, x0


@njit(cache=True)
def _two_two_diff(a1, a0, b1, b0):
    """(a1 + a0) - (b1 + b0) as a 4-component expansion, largest first."""
    j, z, x0 = _two_one_diff(a1, a0, b0)
    x3, x2, x1 = _two_one_diff(j, z, b1)
    return x3, x2, x1, x0


# --- expansion arithmetic ----------------------------------------------------------------------
# An expansion is e[0:n], nonoverlapping and sorted by increasing magnitude (zeros allowed);
# its value is the exact sum of its components and its sign is that of e[n - 1].


@njit(cache=True)
def _expansion_sum(e, e_len, f, f_len, h):
    """h = e + f exactly (Shewchuk's fast_expansion_sum_zeroelim); returns len(h) >= 1.

    Merges the components by magnitude and accumulates them with two_sum, keeping every
    nonzero rounding error. Needs round-to-nearest-even. h has room for e_len + f_len
    components and must not alias e or f.
    """
    i = 0
    j = 0
    n = 0
    q = 0.0
    while i < e_len or j < f_len:
        if j == f_len or (i < e_len and abs(e[i]) <= abs(f[j])):
            g = e[i]
            i += 1
        else:
            g = f[j]
            j += 1
        q, error = _two_sum(q, g)
        if error != 0.0:
            h[n] = error
            n += 1
    if q != 0.0 or n == 0:
        h[n] = q
        n += 1
    return n


@njit(cache=True)
def _scale_expansion(e, e_len, b, h):
    """h = b * e exactly (Shewchuk's scale_expansion_zeroelim); returns len(h) >= 1.

    h has room for 2 * e_len components and must not alias e.
    """
    b_hi, b_lo = _split(b)
    q, error = _two_product_presplit(e[0], b, b_hi, b_lo)
    n = 0
    if error != 0.0:
        h[n] = error
        n += 1
    for i in range(1, e_len):
        product_hi, product_lo = _two_product_presplit(e[i], b, b_hi, b_lo)
        partial, error = _two_sum(q, product_lo)
        if error != 0.0:
            h[n] = error
            n += 1
        q, error = _fast_two_sum(product_hi, partial)
        if error != 0.0:
            h[n] = error
            n += 1
    if q != 0.0 or n == 0:
        h[n] = q
        n += 1
    return n


@njit(cache=True)
def _estimate(e, e_len):
    """A double close to the value of e, with its exact sign.

    The plain sum of the components is accurate to a few ulps, but it may round to zero or
    across it when the largest component is a power of two; then the largest component,
    whose sign is the expansion's, is returned instead (accurate to a factor of 2).
    """
    total = 0.0
    for i in range(e_len):
        total += e[i]
    largest = e[e_len - 1]
    if total == 0.0 or (total > 0.0) != (largest > 0.0):
        return largest
    return total


@njit(cache=True)
def _cross(px, py, qx, qy, h):
    """h[0:4] = px * qy - qx * py exactly."""
    s1, s0 = _two_product(px, qy)
    t1, t0 = _two_product(qx, py)
    h[3], h[2], h[1], h[0] = _two_two_diff(s1, s0, t1, t0)


@njit(cache=True)
def _orientation_expansion(ax, ay, bx, by, cx, cy, h, work):
    """h = det [[ax, ay, 1], [bx, by, 1], [cx, cy, 1]] exactly; returns len(h) <= 12.

    That is twice the signed area of triangle abc, as cross(a, b) + cross(b, c) + cross(c, a).
    work holds 20 doubles: three 4-component cross products, then their 8-component partial sum.
    """
    _cross(ax, ay, bx, by, work[0:4])
    _cross(bx, by, cx, cy, work[4:8])
    _cross(cx, cy, ax, ay, work[8:12])
    n = _expansion_sum(work[0:4], 4, work[4:8], 4, work[12:20])
    return _expansion_sum(work[12:20], n, work[8:12], 4, h)


@njit(cache=True)
def _lifted(e, e_len, x, y, h, work):
    """h = (x*x + y*y) * e exactly, for len(e) <= 12; returns len(h) <= 96.

    work holds 144 doubles: e*x (24), e*x*x (48), e*y (24), e*y*y (48).
    """
    n_x = _scale_expansion(e, e_len, x, work[0:24])
    n_xx = _scale_expansion(work[0:24], n_x, x, work[24:72])
    n_y = _scale_expansion(e, e_len, y, work[72:96])
    n_yy = _scale_expansion(work[72:96], n_y, y, work[96:144])
    return _expansion_sum(work[24:72], n_xx, work[96:144], n_yy, h)


# --- scaling for the exact stage, and its rational fallback ------------------------------------


@njit(cache=True)
def _scale_shift(largest):
    """The k for which largest * 2**k lies in [0.5, 1); largest > 0 and finite."""
    return -math.frexp(largest)[1]


@njit(cache=True)
def _smallest_nonzero_magnitude(values):
    smallest = math.inf
    for value in values:
        if value != 0.0 and abs(value) < smallest:
            smallest = abs(value)
    return smallest


def _saturated_float(value):
    """A double with the sign of the Fraction value and about its magnitude (+-inf or
    +-smallest subnormal where it does not fit, so the sign survives)."""
    if value == 0:
        return 0.0
    direction = 1.0 if value > 0 else -1.0
    try:
        result = float(value)
    except OverflowError:
        return direction * math.inf
    return result if result != 0.0 else direction * _SMALLEST_SUBNORMAL


@interpreted("float64(float64, float64, float64, float64, float64, float64)")
def _orient2d_rational(ax, ay, bx, by, cx, cy):
    """orient2d in rational arithmetic (plain Python; the fallback for wide-spread input)."""
    ax, ay, bx, by, cx, cy = map(Fraction, (ax, ay, bx, by, cx, cy))
    return _saturated_float((ax - cx) * (by - cy) - (ay - cy) * (bx - cx))


@interpreted("float64(float64, float64, float64, float64, float64, float64, float64, float64)")
def _incircle_rational(ax, ay, bx, by, cx, cy, dx, dy):
    """incircle in rational arithmetic (plain Python; the fallback for wide-spread input)."""
    ax, ay, bx, by, cx, cy, dx, dy = map(Fraction, (ax, ay, bx, by, cx, cy, dx, dy))
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    det = (
        (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
        + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
        + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady)
    )
    return _saturated_float(det)


@njit(cache=True)
def _unscale(value, exponent):
    """value * 2**exponent, saturating to +-inf or +-smallest subnormal so the sign survives."""
    if value == 0.0:
        return 0.0
    value_exponent = math.frexp(value)[1]
    if value_exponent + exponent > 1024:
        return math.copysign(math.inf, value)
    if value_exponent + exponent < -1073:
        return math.copysign(_SMALLEST_SUBNORMAL, value)
    return math.ldexp(value, exponent)


# --- orient2d ----------------------------------------------------------------------------------


@njit("float64(float64, float64, float64, float64, float64, float64)", cache=True)
def orient2d_exact(ax, ay, bx, by, cx, cy):
    """Twice the signed area of triangle abc, evaluated exactly (the slow path of orient2d).

    Precondition: finite coordinates. The sign is exact; the magnitude is correct to about
    1e-15 (saturating at +-inf and +-5e-324).
    """
    largest = max(abs(ax), abs(ay), abs(bx), abs(by), abs(cx), abs(cy))
    if largest == 0.0:
        return 0.0
    shift = _scale_shift(largest)
    smallest = _smallest_nonzero_magnitude((ax, ay, bx, by, cx, cy))
    if math.ldexp(smallest, shift) < _ORIENT2D_SMALLEST:
        return _orient2d_rational(ax, ay, bx, by, cx, cy)
    work = stack_doubles(_ORIENT_WORK)
    # work[0:12]: the determinant; work[12:32]: scratch of _orientation_expansion.
    n = _orientation_expansion(
        math.ldexp(ax, shift),
        math.ldexp(ay, shift),
        math.ldexp(bx, shift),
        math.ldexp(by, shift),
        math.ldexp(cx, shift),
        math.ldexp(cy, shift),
        work[0:12],
        work[12:32],
    )
    return _unscale(_estimate(work[0:12], n), -2 * shift)


@njit(cache=True)
def _two_diff_tail(a, b, x):
    """The rounding error of x = a - b."""
    b_virtual = a - x
    a_virtual = x + b_virtual
    return (a - a_virtual) + (b_virtual - b)


@njit(cache=True)
def _in_stage_b_range(v):
    a = abs(v)
    return a == 0.0 or _STAGE_B_LOW <= a <= _STAGE_B_HIGH


@njit(cache=True)
def _orient2d_stage_b(ax, ay, bx, by, cx, cy):
    """orient2d from exact differences, without an array: when a - c and b - c are exact
    (nearby points, by Sterbenz's lemma: the collinear points along a straight boundary),
    (a - c) x (b - c) is the determinant, and its four-component expansion is exact. Returns
    (determinant, certain); not certain when a difference was rounded or out of the range
    in which the products' rounding errors are exact."""
    acx = ax - cx
    bcx = bx - cx
    acy = ay - cy
    bcy = by - cy
    if not (_in_stage_b_range(acx) and _in_stage_b_range(bcx) and _in_stage_b_range(acy)
            and _in_stage_b_range(bcy)):
        return 0.0, False
    if (_two_diff_tail(ax, cx, acx) != 0.0 or _two_diff_tail(bx, cx, bcx) != 0.0
            or _two_diff_tail(ay, cy, acy) != 0.0 or _two_diff_tail(by, cy, bcy) != 0.0):
        return 0.0, False
    s1, s0 = _two_product(acx, bcy)
    t1, t0 = _two_product(acy, bcx)
    x3, x2, x1, x0 = _two_two_diff(s1, s0, t1, t0)
    # A nonoverlapping expansion summed from its smallest component keeps its sign.
    return ((x0 + x1) + x2) + x3, True


@njit("float64(float64, float64, float64, float64, float64, float64)", cache=True,
      export=(FLOAT64,) * 6)
def orient2d(ax, ay, bx, by, cx, cy):
    """Twice the signed area of triangle abc: > 0 if a, b, c turn counter-clockwise, < 0 if
    clockwise, 0 exactly when they are collinear (coincident points included).

    Precondition: finite coordinates. The sign is exact; the magnitude is approximate.
    """
    det_left = (ax - cx) * (by - cy)
    det_right = (ay - cy) * (bx - cx)
    det = det_left - det_right
    error_bound = _CCW_FILTER * (abs(det_left) + abs(det_right) + _ORIENT2D_UNDERFLOW)
    # One comparison, hence one well-predicted branch (``det > b or -det > b`` branches on the
    # sign, a coin toss, and costs five times more). It is strict and false for a nan, so an
    # exact zero and every overflow go to the exact stage.
    if abs(det) > error_bound:
        return det
    det, certain = _orient2d_stage_b(ax, ay, bx, by, cx, cy)
    if certain:
        return det
    return orient2d_exact(ax, ay, bx, by, cx, cy)


# --- incircle ----------------------------------------------------------------------------------


@njit("float64(float64, float64, float64, float64, float64, float64, float64, float64)", cache=True)
def incircle_exact(ax, ay, bx, by, cx, cy, dx, dy):
    """The incircle determinant of a, b, c, d evaluated exactly (the slow path of incircle).

    Evaluates the lifted determinant det [[x, y, x*x + y*y, 1] for a, b, c, d] along its lift
    column: |a|^2 O(b,c,d) + |b|^2 O(a,d,c) + |c|^2 O(d,a,b) + |d|^2 O(b,a,c), where O is the
    3x3 orientation determinant. Precondition: finite coordinates. The sign is exact; the
    magnitude is correct to about 1e-15 (saturating at +-inf and +-5e-324).
    """
    largest = max(abs(ax), abs(ay), abs(bx), abs(by), abs(cx), abs(cy), abs(dx), abs(dy))
    if largest == 0.0:
        return 0.0
    shift = _scale_shift(largest)
    smallest = _smallest_nonzero_magnitude((ax, ay, bx, by, cx, cy, dx, dy))
    if math.ldexp(smallest, shift) < _INCIRCLE_SMALLEST:
        return _incircle_rational(ax, ay, bx, by, cx, cy, dx, dy)
    ax = math.ldexp(ax, shift)
    ay = math.ldexp(ay, shift)
    bx = math.ldexp(bx, shift)
    by = math.ldexp(by, shift)
    cx = math.ldexp(cx, shift)
    cy = math.ldexp(cy, shift)
    dx = math.ldexp(dx, shift)
    dy = math.ldexp(dy, shift)

    work = stack_doubles(_INCIRCLE_WORK)
    orientation = work[0:12]
    scratch = work[12:156]
    term_a = work[156:252]
    term_b = work[252:348]
    term_c = work[348:444]
    term_d = work[444:540]
    sum_ab = work[540:732]
    sum_cd = work[732:924]
    total = work[924:1308]

    n = _orientation_expansion(bx, by, cx, cy, dx, dy, orientation, scratch)
    n_a = _lifted(orientation, n, ax, ay, term_a, scratch)
    n = _orientation_expansion(ax, ay, dx, dy, cx, cy, orientation, scratch)
    n_b = _lifted(orientation, n, bx, by, term_b, scratch)
    n = _orientation_expansion(dx, dy, ax, ay, bx, by, orientation, scratch)
    n_c = _lifted(orientation, n, cx, cy, term_c, scratch)
    n = _orientation_expansion(bx, by, ax, ay, cx, cy, orientation, scratch)
    n_d = _lifted(orientation, n, dx, dy, term_d, scratch)

    n_ab = _expansion_sum(term_a, n_a, term_b, n_b, sum_ab)
    n_cd = _expansion_sum(term_c, n_c, term_d, n_d, sum_cd)
    n = _expansion_sum(sum_ab, n_ab, sum_cd, n_cd, total)
    return _unscale(_estimate(total, n), -4 * shift)


@njit(cache=True)
def _lifted_minor(px, py, qx, qy, sx, sy, cross, work, out):
    """(sx^2 + sy^2) (px qy - qx py) exactly, as an expansion in ``out``; returns its length.
    ``cross`` (4) and ``work`` (48) are scratch."""
    p1, p0 = _two_product(px, qy)
    q1, q0 = _two_product(qx, py)
    cross[3], cross[2], cross[1], cross[0] = _two_two_diff(p1, p0, q1, q0)
    n_x = _scale_expansion(cross, 4, sx, work[0:8])
    n_xx = _scale_expansion(work[0:8], n_x, sx, work[8:24])
    n_y = _scale_expansion(cross, 4, sy, work[24:32])
    n_yy = _scale_expansion(work[24:32], n_y, sy, work[32:48])
    return _expansion_sum(work[8:24], n_xx, work[32:48], n_yy, out)


@njit(cache=True, inline="always")
def _dd_cross(px, py, qx, qy):
    """px * qy - qx * py as (hi, lo): |hi + lo - exact| <= 4.01 eps^2 (|px qy| + |qx py|),
    |lo| <= 2.01 eps (|px qy| + |qx py|)."""
    p1, p0 = _two_product(px, qy)
    q1, q0 = _two_product(qx, py)
    s, t = _two_diff(p1, q1)
    return s, (t + p0) - q0


@njit(cache=True, inline="always")
def _dd_lift(x, y):
    """x^2 + y^2 as (hi, lo): |hi + lo - exact| <= 4.01 eps^2 (x^2 + y^2), |lo| <= 2.01 eps of
    it."""
    a1, a0 = _two_product(x, x)
    b1, b0 = _two_product(y, y)
    h, l = _two_sum(a1, b1)
    return h, (l + a0) + b0


@njit(cache=True, inline="always")
def _dd_product(h, m, s, r):
    """(h + m)(s + r) as (hi, lo), for the outputs of _dd_lift and _dd_cross: hi + lo is the
    exact h s plus the rounded h r + m s (m r, of order eps^2, dropped)."""
    z1, z0 = _two_product(h, s)
    return z1, z0 + (h * r + m * s)


@njit(cache=True)
def _incircle_double_double(adx, ady, bdx, bdy, cdx, cdy, permanent):
    """The incircle determinant of exact differences (a - d, b - d, c - d) in double-double
    arithmetic, without an array. Returns (determinant, certain): certain when its sign is
    the exact one. This is the stage that decides nearly cocircular points on a small circle
    (the differences exact by Sterbenz's lemma, the determinant a relative 1e-16 or so of the
    permanent: below the filter's bound, far above this one's), some ten times cheaper than
    the exact expansion of stage B, which it comes before.

    Preconditions: every difference is zero or in [2**-200, 2**200] in magnitude (so every
    product below and every rounding error is a normal number or zero), ``permanent`` is the
    filter's (finite).

    Error, eps = 2**-53, T_i = lift_i * (|cross_i| permanent), the three terms of the
    permanent: each cross product and lift is exact but for its last rounding (4 eps^2 of
    its permanent, _dd_cross, _dd_lift), the product of the two adds 17 eps^2 T_i (the
    roundings of h r, m s and their sum, the dropped m r), 25 eps^2 T_i per term with
    the first two. The three high parts sum exactly (two_sum twice); the five low parts
    (two rounding errors, three low parts of at most 5 eps T_i each) are summed in four
    roundings, within 4 eps (7 eps sum T) = 28 eps^2 sum T. In all 53 eps^2 sum T, against
    the bound's 256 eps^2 of the permanent, which is within 7 eps of sum T. Rounding the
    final sum to one double keeps its sign.
    """
    lift_hi, lift_lo = _dd_lift(adx, ady)
    cross_hi, cross_lo = _dd_cross(bdx, bdy, cdx, cdy)
    a_hi, a_lo = _dd_product(lift_hi, lift_lo, cross_hi, cross_lo)
    lift_hi, lift_lo = _dd_lift(bdx, bdy)
    cross_hi, cross_lo = _dd_cross(cdx, cdy, adx, ady)
    b_hi, b_lo = _dd_product(lift_hi, lift_lo, cross_hi, cross_lo)
    lift_hi, lift_lo = _dd_lift(cdx, cdy)
    cross_hi, cross_lo = _dd_cross(adx, ady, bdx, bdy)
    c_hi, c_lo = _dd_product(lift_hi, lift_lo, cross_hi, cross_lo)
    ab, ab_error = _two_sum(a_hi, b_hi)
    high, high_error = _two_sum(ab, c_hi)
    low = (((ab_error + high_error) + a_lo) + b_lo) + c_lo
    det = high + low
    bound = _ICC_ERRBOUND_DD * permanent
    return det, (det > bound or -det > bound)


@njit(cache=True)
def _incircle_stage_b(ax, ay, bx, by, cx, cy, dx, dy, permanent):
    """Shewchuk's stage B of incircle: the determinant of the rounded differences evaluated
    exactly. Its sign is the true one when the determinant clears the bound
    ICC_ERRBOUND_B * permanent (the differences' rounding errors cannot flip it), or when
    every difference was exact (the common case of nearby points, by Sterbenz's lemma:
    cocircular points on a small circle). Returns (determinant, certain)."""
    adx = ax - dx
    bdx = bx - dx
    cdx = cx - dx
    ady = ay - dy
    bdy = by - dy
    cdy = cy - dy
    if not (_in_stage_b_range(adx) and _in_stage_b_range(bdx) and _in_stage_b_range(cdx)
            and _in_stage_b_range(ady) and _in_stage_b_range(bdy)
            and _in_stage_b_range(cdy)):
        return 0.0, False
    exact = (_two_diff_tail(ax, dx, adx) == 0.0 and _two_diff_tail(bx, dx, bdx) == 0.0
             and _two_diff_tail(cx, dx, cdx) == 0.0 and _two_diff_tail(ay, dy, ady) == 0.0
             and _two_diff_tail(by, dy, bdy) == 0.0 and _two_diff_tail(cy, dy, cdy) == 0.0)
    if exact:
        # The differences are the points' own: the cheap stage decides all but the (nearly)
        # exactly cocircular cases.
        det, certain = _incircle_double_double(adx, ady, bdx, bdy, cdx, cdy, permanent)
        if certain:
            return det, True
    work = stack_doubles(_STAGE_B_WORK)
    cross = work[0:4]
    scratch = work[4:52]
    a_det = work[52:84]
    b_det = work[84:116]
    c_det = work[116:148]
    ab_det = work[148:212]
    total = work[212:308]
    n_a = _lifted_minor(bdx, bdy, cdx, cdy, adx, ady, cross, scratch, a_det)
    n_b = _lifted_minor(cdx, cdy, adx, ady, bdx, bdy, cross, scratch, b_det)
    n_c = _lifted_minor(adx, ady, bdx, bdy, cdx, cdy, cross, scratch, c_det)
    n_ab = _expansion_sum(a_det, n_a, b_det, n_b, ab_det)
    n = _expansion_sum(ab_det, n_ab, c_det, n_c, total)
    det = _estimate(total, n)
    bound = ICC_ERRBOUND_B * permanent
    if det >= bound or -det >= bound:
        return det, True
    return det, exact


@njit(cache=True, inline="always")
def _incircle_filter(ax, ay, bx, by, cx, cy, dx, dy):
    """:func:`incircle`'s determinant in floating point: ``(det, permanent, certain)``, certain
    when its sign is beyond the rounding errors' bound."""
    adx = ax - dx
    bdx = bx - dx
    cdx = cx - dx
    ady = ay - dy
    bdy = by - dy
    cdy = cy - dy

    bdxcdy = bdx * cdy
    cdxbdy = cdx * bdy
    a_lift = adx * adx + ady * ady
    cdxady = cdx * ady
    adxcdy = adx * cdy
    b_lift = bdx * bdx + bdy * bdy
    adxbdy = adx * bdy
    bdxady = bdx * ady
    c_lift = cdx * cdx + cdy * cdy

    det = a_lift * (bdxcdy - cdxbdy) + b_lift * (cdxady - adxcdy) + c_lift * (adxbdy - bdxady)
    permanent = (
        (abs(bdxcdy) + abs(cdxbdy)) * a_lift
        + (abs(cdxady) + abs(adxcdy)) * b_lift
        + (abs(adxbdy) + abs(bdxady)) * c_lift
    )
    lifts = a_lift + b_lift + c_lift + 1.0
    error_bound = _ICC_FILTER * (permanent + _INCIRCLE_UNDERFLOW * lifts)
    # One comparison, hence one well-predicted branch (``det > b or -det > b`` branches on the
    # sign, a coin toss, and costs five times more). It is strict and false for a nan, so an
    # exact zero and every overflow go to the exact stage.
    return det, permanent, abs(det) > error_bound


# An explicit signature, so that it is compiled as it is declared, with numba's runtime (its
# stages take their scratch from stack_doubles): the refinement loop's core, which has no
# runtime, calls it.
@njit("float64(float64, float64, float64, float64, float64, float64, float64, float64, float64)",
      cache=True)
def _incircle_beyond_filter(ax, ay, bx, by, cx, cy, dx, dy, permanent):
    """:func:`incircle` where its filter cannot tell: the adaptive stage, then the exact one."""
    if permanent < np.inf:
        det, certain = _incircle_stage_b(ax, ay, bx, by, cx, cy, dx, dy, permanent)
        if certain:
            return det
    return incircle_exact(ax, ay, bx, by, cx, cy, dx, dy)


@njit("float64(float64, float64, float64, float64, float64, float64, float64, float64)", cache=True)
def incircle(ax, ay, bx, by, cx, cy, dx, dy):
    """> 0 if d lies strictly inside the circle through a, b, c, < 0 if outside, 0 exactly when
    the four points are cocircular (or a, b, c collinear and d on their line).

    Precondition: finite coordinates; a, b, c counter-clockwise (for clockwise a, b, c the sign
    flips). The sign is exact; the magnitude is approximate.
    """
    det, permanent, certain = _incircle_filter(ax, ay, bx, by, cx, cy, dx, dy)
    if certain:
        return det
    return _incircle_beyond_filter(ax, ay, bx, by, cx, cy, dx, dy, permanent)


@njit(cache=True, inline="always")
def incircle_inline(ax, ay, bx, by, cx, cy, dx, dy):
    """:func:`incircle`, its floating-point filter inlined into the caller (the refinement
    loop's flips, one test per suspect edge, where the call was 7.6% of the loop's samples
    at 1e6 triangles); the same value, the stages beyond the filter called."""
    det, permanent, certain = _incircle_filter(ax, ay, bx, by, cx, cy, dx, dy)
    if certain:
        return det
    return _incircle_beyond_filter(ax, ay, bx, by, cx, cy, dx, dy, permanent)


# --- vectorised helpers for numpy callers ------------------------------------------------------


@njit(cache=True, export=(POINTS,) * 3)
def _orient2d_many(a, b, c):
    out = np.empty(a.shape[0])
    for i in range(a.shape[0]):
        out[i] = orient2d(a[i, 0], a[i, 1], b[i, 0], b[i, 1], c[i, 0], c[i, 1])
    return out


@njit(cache=True)
def _incircle_many(a, b, c, d):
    out = np.empty(a.shape[0])
    for i in range(a.shape[0]):
        out[i] = incircle(a[i, 0], a[i, 1], b[i, 0], b[i, 1], c[i, 0], c[i, 1], d[i, 0], d[i, 1])
    return out


def _point_arrays(name, *arrays):
    """The arrays broadcast to one (n, 2) shape, as C-contiguous float64 copies."""
    try:
        arrays = [np.asarray(array, dtype=np.float64) for array in arrays]
        arrays = np.broadcast_arrays(*arrays)
    except (TypeError, ValueError) as error:
        message = f"{name}: the point arrays must be numeric, of one shape: {error}"
        raise InputError(message) from None
    shape = arrays[0].shape
    if len(shape) != 2 or shape[1] != 2:
        raise InputError(f"{name}: expected point arrays of shape (n, 2), got {shape}")
    arrays = [np.ascontiguousarray(array) for array in arrays]
    for array in arrays:
        if not np.isfinite(array).all():
            raise InputError(f"{name}: point coordinates must be finite")
    return arrays


def orient2d_many(a, b, c):
    """orient2d of each row: a, b, c are (n, 2) float64 point arrays (or broadcast to one
    shape, e.g. a single (2,) point). Returns (n,) float64. Raises InputError for bad shapes or
    non-finite coordinates."""
    return _orient2d_many(*_point_arrays("orient2d_many", a, b, c))


def incircle_many(a, b, c, d):
    """incircle of each row: a, b, c, d are (n, 2) float64 point arrays (or broadcast to one
    shape). Returns (n,) float64. Raises InputError for bad shapes or non-finite coordinates."""
    return _incircle_many(*_point_arrays("incircle_many", a, b, c, d))
