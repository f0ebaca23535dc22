"""Numbers as text, compiled: the rows of a text mesh file (Gmsh ASCII) in one pass.

:func:`format_rows` writes a table of integer and double columns, and constant fields, as
rows of text: fields joined by a space, each row ending in a newline. Python's own formatting
takes about a microsecond a number, numpy's vectorised tricks a pass over the text per digit;
this writes each byte once.

Doubles are written exactly: with the fewest of 15, 16 or 17 significant digits that read
back as the same double (17 always do), as Python's ``repr`` lays them out (positional from
1e-5 to 1e16, scientific outside: ``0.1``, ``1234.5``, ``1.5e-07``, ``2e+20``), except that
integral values have no ``.0`` (``3``). The digits come from the double times a power of ten
in double-double arithmetic (Dekker's exact product: about 106 bits), so the decimal is known
to far better than the half unit in the last place that decides which double it reads back
as; each shorter candidate is kept only where it lies within 0.49 of the gap to the nearest
other double, a margin far above that arithmetic's error. Powers of ten out of the double's
range are scaled by 2**200 (exactly), and the double by the inverse power of two.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ._compile import BYTES, FLOAT_ROWS, INT64_ROWS, njit

# Field kinds in a row layout (column 0 of the ``fields`` table).
INTEGER, DOUBLE, CONSTANT = 0, 1, 2

POWER_MIN, POWER_MAX = -300, 345
# Powers of ten beyond this (either way) are stored times 2**-200 (2**200 for the small).
POWER_SCALED = 230
SCALE_BITS = 200


def power_table() -> tuple[np.ndarray, np.ndarray]:
    """(hi, lo): 10**k * 2**s(k) as a double-double, k from POWER_MIN to POWER_MAX, where s is
    -200 above POWER_SCALED, 200 below -POWER_SCALED, 0 between (see :func:`_scale_bits`)."""
    hi, lo = [], []
    for k in range(POWER_MIN, POWER_MAX + 1):
        # As _scale_bits, which is a kernel (not to be called from Python).
        shift = -SCALE_BITS if k > POWER_SCALED else SCALE_BITS if k < -POWER_SCALED else 0
        exact = Fraction(10) ** k * Fraction(2) ** shift
        high = float(exact)
        hi.append(high)
        lo.append(float(exact - Fraction(high)))
    return np.array(hi), np.array(lo)


# Compiled in as constants.
_POWERS_HI, _POWERS_LO = power_table()
# 10**k as uint64, k = 0..19.
_TEN_TO = np.array([10**k for k in range(20)], np.uint64)
# "00", "01", ..., "99": two digits per division.
_PAIRS = np.frombuffer("".join(f"{k:02d}" for k in range(100)).encode(), np.uint8).copy()


@njit(cache=True, inline="always")
def _scale_bits(k):
    if k > POWER_SCALED:
        return -SCALE_BITS
    if k < -POWER_SCALED:
        return SCALE_BITS
    return 0


@njit(cache=True, inline="always")
def _split(a):
    c = 134217729.0 * a  # 2**27 + 1
    high = c - (c - a)
    return high, a - high


@njit(cache=True, inline="always")
def _scaled(magnitude, k):
    """magnitude * 10**k as a double-double (high, low), |low| <= ulp(high) / 2."""
    shift = _scale_bits(k)
    a = math.ldexp(magnitude, -shift)
    b = _POWERS_HI[k - POWER_MIN]
    product = a * b
    a_high, a_low = _split(a)
    b_high, b_low = _split(b)
    error = ((a_high * b_high - product) + a_high * b_low + a_low * b_high) + a_low * b_low
    error += a * _POWERS_LO[k - POWER_MIN]
    high = product + error
    return high, error - (high - product)


@njit(cache=True, inline="always")
def _rounded(high, low):
    """The integer nearest to high + low (a double-double below 2**62), and how far the
    integer lies from it (the signed error, in units)."""
    whole = math.floor(high)
    fraction = (high - whole) + low
    step = math.floor(fraction + 0.5)
    return np.int64(whole) + np.int64(step), step - fraction


@njit(cache=True)
def _lower_gap(magnitude):
    """The distance from a positive double to the next double below it (the smaller of its
    two gaps)."""
    if magnitude < 2.2250738585072014e-308:
        return 5e-324
    mantissa, exponent = math.frexp(magnitude)
    gap = math.ldexp(1.0, exponent - 53)
    if mantissa == 0.5:  # a power of two: the doubles below are twice as dense
        gap = max(gap * 0.5, 5e-324)
    return gap


@njit(cache=True)
def decimal(magnitude):
    """(digits, n_digits, exponent): the positive finite double ``magnitude`` is
    ``digits * 10**(exponent - n_digits + 1)`` read back, digits having no trailing zero."""
    exponent = int(math.floor(math.log10(magnitude)))
    # The 17-digit significand: magnitude * 10**(16 - exponent) = digits + residual.
    # log10 may be off by one next to a power of ten: the digits say which way.
    for _ in range(3):
        high, low = _scaled(magnitude, 16 - exponent)
        digits, error = _rounded(high, low)
        if digits >= 10**17:
            exponent += 1
        elif digits < 10**16:
            exponent -= 1
        else:
            break
    residual = -error  # magnitude * 10**(16 - exponent) - digits, in [-1/2, 1/2]
    # The gap to the nearest other double, in units of the 17th digit.
    k = 16 - exponent
    unit_gap = math.ldexp(_lower_gap(magnitude), -_scale_bits(k)) * _POWERS_HI[k - POWER_MIN]
    exact = np.uint64(digits)
    # 15 digits, else 16, where that decimal reads back as the same double: the exact value
    # over 100 (10), rounded, from the 17 digits and the residual (integers, one small
    # double). Divisions by constants, unsigned: multiplications.
    shorter, n_digits = _shorter(exact, residual, unit_gap, np.uint64(100), 100.0)
    if n_digits:
        n_digits = 15
    else:
        shorter, n_digits = _shorter(exact, residual, unit_gap, np.uint64(10), 10.0)
        n_digits = 16 if n_digits else 17
        if n_digits == 17:
            shorter = exact
    if shorter == _TEN_TO[n_digits]:  # rounded up to the next power of ten
        shorter //= np.uint64(10)
        exponent += 1
    while n_digits > 1:
        quotient = shorter // np.uint64(10)
        if shorter - quotient * np.uint64(10):
            break
        shorter = quotient
        n_digits -= 1
    return shorter, n_digits, exponent


@njit(cache=True, inline="always")
def _shorter(digits, residual, unit_gap, scale, scale_float):
    """(the decimal of 17 - log10(scale) digits nearest the exact value, 1 if it reads back
    as the same double else 0)."""
    head = digits // scale
    tail = float(digits - head * scale) + residual  # in [-1/2, scale - 1/2]
    candidate = head + np.uint64(1) if tail >= 0.5 * scale_float else head
    miss = float(candidate - head) * scale_float - tail  # candidate * scale - exact
    return candidate, 1 if abs(miss) < 0.49 * unit_gap else 0


@njit(cache=True, inline="always")
def _put_unsigned(out, position, value, n_digits):
    """The ``n_digits`` last decimal digits of ``value`` (uint64), leading zeros included,
    at ``position``; returns the position after them. Unsigned division by a constant is a
    multiplication; signed is three times slower."""
    end = position + n_digits
    k = end
    while k - position >= 2:
        quotient = value // np.uint64(100)
        pair = np.int64(value - quotient * np.uint64(100)) * 2
        out[k - 1] = _PAIRS[pair + 1]
        out[k - 2] = _PAIRS[pair]
        k -= 2
        value = quotient
    if k > position:
        out[k - 1] = np.uint8(48 + value % np.uint64(10))
    return end


@njit(cache=True, inline="always")
def _n_digits(value):
    """The number of decimal digits of ``value`` (uint64; 1 for 0)."""
    n = 1
    limit = np.uint64(10)
    while n < 20 and value >= limit:
        n += 1
        limit *= np.uint64(10)
    return n


@njit(cache=True, inline="always")
def _put_integer(out, position, value):
    if value < 0:
        out[position] = 45  # '-'
        position += 1
        magnitude = np.uint64(-(value + 1)) + np.uint64(1)
    else:
        magnitude = np.uint64(value)
    return _put_unsigned(out, position, magnitude, _n_digits(magnitude))


@njit(cache=True, inline="always")
def _put_digits(out, position, digits, n_digits):
    return _put_unsigned(out, position, digits, n_digits)


@njit(cache=True, inline="always")
def _put_point(out, position, digits, n_digits, integral):
    """The digits with a decimal point after the first ``integral`` of them (written whole,
    then the fraction moved one place right: no division by a variable power of ten)."""
    end = _put_digits(out, position, digits, n_digits)
    for k in range(end, position + integral, -1):
        out[k] = out[k - 1]
    out[position + integral] = 46  # '.'
    return end + 1


@njit(cache=True)
def _put_double(out, position, value):
    if value == 0.0:
        if math.copysign(1.0, value) < 0:
            out[position] = 45
            position += 1
        out[position] = 48
        return position + 1
    if value < 0:
        out[position] = 45
        position += 1
        value = -value
    digits, n_digits, exponent = decimal(value)
    if -5 <= exponent < 16:
        if exponent < 0:  # 0.000ddd
            out[position] = 48
            out[position + 1] = 46
            position += 2
            for _ in range(-exponent - 1):
                out[position] = 48
                position += 1
            return _put_digits(out, position, digits, n_digits)
        if n_digits <= exponent + 1:  # an integer: ddd000
            position = _put_digits(out, position, digits, n_digits)
            for _ in range(exponent + 1 - n_digits):
                out[position] = 48
                position += 1
            return position
        # ddd.ddd
        return _put_point(out, position, digits, n_digits, exponent + 1)
    # d.ddde+XX, as Python writes it
    if n_digits > 1:
        position = _put_point(out, position, digits, n_digits, 1)
    else:
        position = _put_digits(out, position, digits, 1)
    out[position] = 101  # 'e'
    out[position + 1] = 45 if exponent < 0 else 43
    position += 2
    magnitude = -exponent if exponent < 0 else exponent
    if magnitude < 10:
        out[position] = 48
        position += 1
    return _put_integer(out, position, magnitude)


@njit(cache=True, export=(INT64_ROWS, FLOAT_ROWS, INT64_ROWS, BYTES, BYTES))
def format_rows(integers, doubles, fields, constants, out):
    """Write the rows into ``out`` (uint8, large enough); return the number of bytes.

    ``integers`` (a, n) int64 and ``doubles`` (b, n) float64 hold the columns, one per row
    of the array (so that building them is a copy per column, not a transpose); ``fields``
    (m, 3) int64 lays out a row: (INTEGER, column, 0), (DOUBLE, column, 0) or (CONSTANT,
    start, length) of ``constants``. Fields are joined by a space, rows end in a newline.
    """
    n_rows = max(integers.shape[1], doubles.shape[1])
    n_fields = fields.shape[0]
    position = 0
    for row in range(n_rows):
        for f in range(n_fields):
            kind = fields[f, 0]
            if kind == 0:
                position = _put_integer(out, position, integers[fields[f, 1], row])
            elif kind == 1:
                position = _put_double(out, position, doubles[fields[f, 1], row])
            else:
                start = fields[f, 1]
                for k in range(fields[f, 2]):
                    out[position + k] = constants[start + k]
                position += fields[f, 2]
            out[position] = 32 if f < n_fields - 1 else 10
            position += 1
    return position
