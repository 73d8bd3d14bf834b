"""One style for every plot of :mod:`tractive.plots`: axes a reader cannot misread.

* :func:`finish` — every linear axis of the figure gets plain tick labels: no offset
  (``1e-12+5e1``) and no scientific multiplier (``1e6``) above the axis; then tight layout, save
  as PNG (dpi 120) when a path is given.
* :func:`distance_unit` — distances whose range exceeds :data:`KM_ABOVE_M` are drawn in km.
* :func:`color_range` — a colour scale never spans less than a physically meaningful range
  (:data:`MIN_SPEED_SPAN_KMH` for speeds): differences below that are noise (rounding), not
  signal. A field whose values all lie within :data:`UNIFORM_SPEED_TOL_KMH` is *uniform*: it is
  drawn in one colour and the plot says so (:func:`speed_note`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import ScalarFormatter

#: Smallest span of a speed colour scale or speed axis, km/h. 5 km/h is about the resolution of
#: a speedometer and a fifth of the speed difference between two urban limits (30/50 km/h): a
#: colour change on a smaller scale would show rounding noise as if it were a slow-down.
MIN_SPEED_SPAN_KMH = 5.0

#: Speeds that all lie within this band (km/h) form a uniform field: one colour and a note.
UNIFORM_SPEED_TOL_KMH = 0.05

#: Distance ranges above this (m) are drawn in km.
KM_ABOVE_M = 3000.0


def plain_formatter() -> ScalarFormatter:
    """Tick labels written out in full: no offset, no scientific multiplier."""
    fmt = ScalarFormatter(useOffset=False)
    fmt.set_scientific(False)
    return fmt


def plain_axes(ax: Any) -> None:
    """Give each linear axis of ``ax`` that uses the default number formatter a
    :func:`plain_formatter`; log axes and axes with their own labels (categories, fixed tick
    labels) keep theirs."""
    for axis in (ax.xaxis, ax.yaxis):
        if axis.get_scale() == "linear" and type(axis.get_major_formatter()) is ScalarFormatter:
            axis.set_major_formatter(plain_formatter())


def finish(fig: Any, path: str | Path | None, close: bool | None = None) -> Any:
    """Plain tick labels on every linear axis, tight layout, save as PNG (dpi 120) when
    ``path`` is given. The figure is closed when it was saved (or when ``close`` is True); the
    returned Figure can still be drawn or saved."""
    for ax in fig.axes:
        plain_axes(ax)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
    if close if close is not None else path is not None:
        plt.close(fig)
    return fig


def distance_unit(extent_m: float) -> tuple[float, str]:
    """(factor, unit) to draw distances of range ``extent_m`` [m]: km above
    :data:`KM_ABOVE_M`, else m. Multiply metres by the factor."""
    if math.isfinite(extent_m) and abs(extent_m) > KM_ABOVE_M:
        return 1e-3, "km"
    return 1.0, "m"


def format_distance(x_m: float) -> str:
    """A position for a label: ``"1.2 km"`` from 1 km on, else ``"600 m"``."""
    if abs(x_m) >= 1000.0:
        return f"{x_m / 1000.0:.4g} km"
    return f"{x_m:.4g} m"


def color_range(
    values: Any, min_span: float, uniform_tol: float, floor: float | None = 0.0
) -> tuple[float, float, bool]:
    """Colour limits (vmin, vmax) for ``values`` and whether the field is uniform.

    The limits span the finite values but at least ``min_span``; a narrower range is widened
    about its centre (and shifted up to ``floor`` when given, e.g. 0 km/h for speeds). The field
    is uniform when all finite values lie within ``uniform_tol``; with no finite value the range
    is [floor, floor + min_span] and the field counts as uniform.
    """
    arr = np.asarray(values, dtype=float).ravel()
    arr = arr[np.isfinite(arr)]
    base = 0.0 if floor is None else floor
    if arr.size == 0:
        return base, base + min_span, True
    lo, hi = float(arr.min()), float(arr.max())
    uniform = hi - lo <= uniform_tol
    if hi - lo < min_span:
        mid = 0.5 * (lo + hi)
        lo, hi = mid - 0.5 * min_span, mid + 0.5 * min_span
        if floor is not None and lo < floor <= float(arr.min()):
            lo, hi = floor, floor + min_span
    return lo, hi, uniform


def speed_range(speeds_kmh: Any) -> tuple[float, float, bool]:
    """:func:`color_range` for speeds [km/h]: at least :data:`MIN_SPEED_SPAN_KMH`, not below 0,
    uniform within :data:`UNIFORM_SPEED_TOL_KMH`."""
    return color_range(speeds_kmh, MIN_SPEED_SPAN_KMH, UNIFORM_SPEED_TOL_KMH, floor=0.0)


def speed_note(speeds_kmh: Any) -> str:
    """``"uniform speed 50.0 km/h"`` for a uniform field (mean of the finite values)."""
    arr = np.asarray(speeds_kmh, dtype=float).ravel()
    arr = arr[np.isfinite(arr)]
    if arr.size == 0:
        return "no speeds"
    return f"uniform speed {float(arr.mean()):.1f} km/h"
