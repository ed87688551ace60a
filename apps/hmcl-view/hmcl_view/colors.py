"""Small colour maps (no matplotlib in the venv)."""
import numpy as np

# Turbo-like anchors: blue, cyan, green, yellow, red.
_ANCHORS = np.array([[48, 18, 59], [40, 160, 240], [60, 220, 120], [240, 210, 40], [200, 30, 20]], dtype=float)
# Fit: green (on the map), yellow, red (far from any occupied cell).
_FIT = np.array([[30, 200, 60], [250, 210, 30], [230, 30, 30]], dtype=float)


def _interpolate(anchors, t):
    t = np.clip(np.nan_to_num(np.asarray(t, dtype=float), nan=1.0), 0.0, 1.0) * (len(anchors) - 1)
    i = np.minimum(t.astype(int), len(anchors) - 2)
    f = (t - i)[:, None]
    return ((1 - f) * anchors[i] + f * anchors[i + 1]).astype(np.uint8)


def height_colors(z):
    """Colour by height, stretched over the 2nd..98th percentile so floors and levels separate."""
    z = np.asarray(z, dtype=float)
    if len(z) == 0:
        return np.zeros((0, 3), dtype=np.uint8)
    lo, hi = np.percentile(z, [2, 98])
    vivid = _interpolate(_ANCHORS, (z - lo) / max(hi - lo, 1e-6)).astype(float)
    # Muted (mixed with light grey) so particles, trails and scans stand out in front of the map.
    return (0.45 * vivid + 0.55 * 215.0).astype(np.uint8)


def weight_colors(log_weights, decades=3.0):
    """Colour by weight relative to the best particle, log scale over `decades` decades."""
    lw = np.asarray(log_weights, dtype=float)
    if len(lw) == 0:
        return np.zeros((0, 3), dtype=np.uint8)
    t = 1.0 + (lw - np.max(lw)) / (decades * np.log(10.0))
    return _interpolate(_ANCHORS, t)


def fit_colors(distances, sigma):
    """Green at 0, yellow at 1.5 sigma, red at >= 3 sigma from the nearest occupied cell centre."""
    return _interpolate(_FIT, np.asarray(distances, dtype=float) / (3.0 * sigma))
