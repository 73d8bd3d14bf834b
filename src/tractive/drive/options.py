"""Options of the route driver, and the check of the time step."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Literal

from tractive.errors import ParameterError, RoundedInputWarning
from tractive.units import quantities

Scheme = Literal["exact", "euler"]


@dataclass(frozen=True)
class DriverOptions:
    """Options of the route driver.

    coast_distance : m; coast (no traction, no brake) once the next stop is closer than this
        (0 = never coast).
    coast_min_share : stop coasting when the speed falls below this share of the target speed.
    scheme : ``"exact"`` (mean-speed position update, closes the energy balance) or ``"euler"``
        (the seed's explicit Euler of §2.3.2).
    max_time : s; give up after this simulated time.
    head_wind : m/s; wind against the direction of travel (negative: tail wind). The air drag
        is ½·ρ·cx·S·(v + w)·|v + w| (C·(v + w)·|v + w| with coast-down or Davis coefficients).
    """

    coast_distance: float = 0.0
    coast_min_share: float = 0.6
    scheme: Scheme = "exact"
    max_time: float = 86400.0
    head_wind: float = 0.0

    def __post_init__(self) -> None:
        from tractive._checks import check_range  # numpy: not at import (tractive --help)

        check_range(self.head_wind, "head_wind", low=-50.0, high=50.0, unit="m/s")
        check_range(self.coast_distance, "coast_distance", low=0.0, high=1e6, unit="m")
        check_range(self.coast_min_share, "coast_min_share", low=0.0, high=1.0)
        if self.scheme not in ("exact", "euler"):
            raise ParameterError("scheme", f"must be 'exact' or 'euler' (got {self.scheme!r})")
        check_range(self.max_time, "max_time", low=0.0, low_open=True, high=1e7, unit="s")


def dt_checked(dt: float) -> float:
    """The time step ``dt`` (s, a number) if it lies in the allowed range [0.0001, 10] s."""
    if not (isinstance(dt, float | int) and 1e-4 <= dt <= 10.0 and math.isfinite(dt)):
        return _refuse_or_convert(dt)
    return float(dt)


def _refuse_or_convert(dt: object) -> float:
    import numpy as np

    try:
        value = float(np.asarray(dt, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError("dt", f"must be a time step in s (got {dt!r})") from None
    if not np.isfinite(value) or not (1e-4 <= value <= 10.0):
        raise ParameterError("dt", f"must be in [0.0001, 10] s (got {value:g} s)")
    return value


@quantities(dt="s")
def check_dt(dt: float) -> float:
    """The time step ``dt`` (s) if it lies in the allowed range [0.0001, 10] s."""
    return dt_checked(dt)


COARSE_ROUTE_STEP = 0.5
"""s: the largest step of a route trip without a warning. The driver's comfort acceleration and
jerk act per step; against dt = 0.01 s the four route presets (their vehicles) take +0.1..0.2 %
running time and −0.2..−0.7 % energy at the default 0.1 s, +0.5..1.7 % and −1.3..−3.4 % at
0.5 s, +1.2..4.1 % and −2.4..−5.1 % at 1 s, +4..16 % and −5..−10 % at 5 s (measured)."""


def warn_coarse_route_step(dt: float) -> None:
    """Warn (:class:`~tractive.errors.RoundedInputWarning`) when a route trip's step ``dt`` (s)
    is above :data:`COARSE_ROUTE_STEP` (a review: the demo at dt 5 s ran 16 % longer, status
    ok, without a word)."""
    if dt > COARSE_ROUTE_STEP * (1.0 + 1e-9):
        warnings.warn(
            f"dt: {dt:g} s is coarse for the driver's acceleration and jerk limits: running "
            f"time and energy differ from a fine step by per cents (the demo route at 1 s: "
            f"+4 % time, -2 % energy; at 5 s: +16 %, -6 %); use dt <= {COARSE_ROUTE_STEP:g} s",
            RoundedInputWarning,
            stacklevel=3,
        )
