"""app.raster's blending: a pixel written as one word (four channels in 16-bit lanes) gets,
channel for channel, what Qt's source-over of premultiplied pixels gives (qt_div_255)."""

import numpy as np

from app import raster


def premultiplied_pixels(rng, n):
    """(n, 4) uint8 (B, G, R, A) premultiplied: every channel at most the alpha."""
    alpha = rng.integers(0, 256, n)
    alpha[:8] = [0, 1, 127, 128, 254, 255, 255, 0]
    channels = (rng.random((n, 3)) * (alpha[:, None] + 1)).astype(np.int64)
    channels = np.minimum(channels, alpha[:, None])
    return np.concatenate([channels, alpha[:, None]], axis=1).astype(np.uint8)


def source_over(dst, src):
    """One channel at a time: src + dst (255 - src alpha) / 255, rounded as Qt rounds."""
    if not dst.any():
        return src.copy()
    inv = 255 - int(src[3])
    x = dst.astype(np.int64) * inv + 128
    return (src.astype(np.int64) + ((x + (x >> 8)) >> 8)).astype(np.uint8)


def test_packed_blend_is_source_over_channel_by_channel():
    rng = np.random.default_rng(15)
    n = 4000
    dst, src = premultiplied_pixels(rng, n), premultiplied_pixels(rng, n)
    src[::7] = 0  # a clear colour leaves the pixel as it is
    dst[::5] = 0  # an empty pixel takes the colour
    image = dst.reshape(1, n, 4).copy()
    pixels = image.reshape(-1).view(np.uint32).reshape(1, n)
    for i in range(n):
        raster._blend(pixels, 0, i, raster._packed(src[i]), src[i, 3])
    expected = np.stack([source_over(dst[i], src[i]) for i in range(n)])
    assert np.array_equal(image[0], expected)


def test_edges_over_a_fill_blend_once_per_line_pixel():
    """Two triangles filled, then their edges drawn over: a pixel one line crosses is the
    fill's pixel with the line's colour over it (the pixels the lines cross are those an
    empty image gets from the same lines)."""
    points = np.array([[0.0, 0.0], [40.0, 3.0], [37.0, 41.0], [2.0, 38.0]])
    triangles = np.array([[0, 1, 2], [0, 2, 3]], np.int64)
    twins = np.array([-1, -1, 3, 2, -1, -1], np.int32)
    xs, ys = raster.device_coordinates(points, 1.0, 1.0, 2.0, 2.0)
    fill = np.zeros((48, 48, 4), np.uint8)
    palette = np.stack([raster.premultiplied("#8ecae6", 150), raster.premultiplied("#ffba08", 90)])
    raster.fill_triangles(fill, xs, ys, triangles, np.array([0, 1], np.int32), palette, 0, 0,
                          48, 48)
    colour = raster.premultiplied("#495057", 200)
    lines = np.zeros_like(fill)
    no_mask = np.zeros(0, np.bool_)
    drawn = raster.draw_edges(lines, xs, ys, triangles, twins, no_mask, False, colour, 0, 0, 48,
                              48)
    assert drawn == 5  # the shared diagonal once
    both = fill.copy()
    raster.draw_edges(both, xs, ys, triangles, twins, no_mask, False, colour, 0, 0, 48, 48)
    # A pixel where two lines meet (a corner) is blended twice; elsewhere once.
    once = lines[..., 3] == colour[3]
    assert once.sum() > 100
    for j, i in zip(*np.nonzero(once), strict=True):
        assert np.array_equal(both[j, i], source_over(fill[j, i], colour))
    assert np.array_equal(both[~lines[..., 3].astype(bool)], fill[~lines[..., 3].astype(bool)])
