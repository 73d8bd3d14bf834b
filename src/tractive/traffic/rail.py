"""Rail line capacity (seed §2.5.5): block length, fixed-block and moving-block headways,
station headway, and the capacity of a line with stations.

SI inside: flows in trains/s, speeds in m/s, lengths in m, times in s.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from tractive._checks import MAX_DECELERATION, check_range, float_or_array
from tractive.errors import ParameterError
from tractive.traffic.capacity import SpacingCapacity
from tractive.traffic.signalling import default
from tractive.traffic.spacing import stopping_distance
from tractive.units import parse_quantity, quantities, same_inputs

ArrayLike = Any

# The signalling defaults, written once with their sources in data/rail_signalling.toml.
LE = default("sighting_margin")
CBTC_DELAY = default("system_delay")
CBTC_MARGIN = default("safety_margin")


# ---- rail: fixed block and moving block (seed §2.5.5) -----------------------------------------
@quantities("line_speed", "emergency_deceleration")
def block_length(line_speed: ArrayLike, emergency_deceleration: float, aspects: int = 3) -> Any:
    """Block length LB, m. Three aspects (Fig. 2.20): LB(vmax) = vmax²/(2·aE) — one block is a
    full braking distance. With n aspects the braking distance is spread over n − 2 blocks:
    LB = vmax²/(2·aE·(n − 2))."""
    _check_aspects(aspects)
    check_range(emergency_deceleration, "emergency_deceleration", low=0.0, low_open=True,
                high=MAX_DECELERATION, unit="m/s²")  # fmt: skip
    v = check_range(line_speed, "line_speed", low=0.0, unit="m/s")
    out = v * v / (2.0 * emergency_deceleration * (aspects - 2))
    return float_or_array(out)


def _check_aspects(aspects: Any) -> None:
    if isinstance(aspects, bool) or not isinstance(aspects, int | float | np.integer | np.floating):
        raise ParameterError("aspects", f"must be an integer >= 3 (got {aspects!r})")
    if not np.isfinite(aspects) or int(aspects) != aspects or aspects < 3:
        raise ParameterError("aspects", f"must be an integer >= 3 (got {aspects})")


def _check_train(emergency_deceleration: float, train_length: float) -> None:
    """aE > 0 and LT > 0 (a negative deceleration gave a capacity, 0 a capacity of 0)."""
    check_range(emergency_deceleration, "emergency_deceleration", low=0.0, low_open=True,
                high=MAX_DECELERATION, unit="m/s²")  # fmt: skip
    check_range(train_length, "train_length", low=0.0, low_open=True, unit="m")


# Look-alike signature (duplicate check) of forces.air_drag: another law with its own inputs;
# the fixed-block functions below share this one (same_inputs).
@quantities("line_speed", "emergency_deceleration", "train_length", "sighting_margin")
def fixed_block_headway_distance(
    line_speed: ArrayLike,
    emergency_deceleration: float,
    train_length: float,
    sighting_margin: float = LE,
    aspects: int = 3,
) -> Any:
    """Headway distance DH = LE + LT + (n − 1)·LB, m; for three aspects DH = LE + LT + 2·LB
    (seed §2.5.5, Fig. 2.20): the smallest spacing at which every train finds its signal
    clear (the n − 1 blocks behind it free) when it sees it, LE before it, so that no train
    sees a restrictive aspect (the microsimulation's fixed-block law runs unimpeded from
    exactly this spacing on). The default LE = 150 m is the seed's (data/rail_signalling.toml)."""
    check_range(train_length, "train_length", low=0.0, low_open=True, unit="m")
    check_range(sighting_margin, "sighting_margin", low=0.0, unit="m")
    lb = block_length(line_speed, emergency_deceleration, aspects)
    return sighting_margin + train_length + (aspects - 1) * np.asarray(lb)


@same_inputs(fixed_block_headway_distance)
def fixed_block_headway(v: ArrayLike, *rest: Any) -> Any:
    """Minimum headway TH = DH/vmax, s (seed §2.5.5); the parameters of
    :func:`fixed_block_headway_distance`."""
    v = check_range(v, "line_speed", low=0.0, low_open=True, unit="m/s")
    return float_or_array(fixed_block_headway_distance(v, *rest) / v)


@same_inputs(fixed_block_headway_distance)
def fixed_block_capacity(*inputs: Any) -> Any:
    """Line capacity Q = 1/TH = vmax/(LE + LT + 2·LB(vmax)), trains/s (seed §2.5.5); the
    parameters of :func:`fixed_block_headway_distance`."""
    return 1.0 / np.asarray(fixed_block_headway(*inputs))


@quantities("emergency_deceleration", "train_length", "sighting_margin")
def fixed_block_optimum(
    emergency_deceleration: float,
    train_length: float,
    sighting_margin: float = LE,
    aspects: int = 3,
) -> SpacingCapacity:
    """Line speed that maximises the fixed-block capacity and that capacity.

    Q(v) = v/(LE + LT + k·v²/(2aE)) with k = (n − 1)/(n − 2); dQ/dv = 0 gives
    v_opt = √(2·aE·(LE + LT)/k) and Q_max = v_opt/(2·(LE + LT)).
    """
    _check_aspects(aspects)
    _check_train(emergency_deceleration, train_length)
    check_range(sighting_margin, "sighting_margin", low=0.0, unit="m")
    k = (aspects - 1) / (aspects - 2)
    d0 = sighting_margin + train_length
    v = float(np.sqrt(2.0 * emergency_deceleration * d0 / k))
    q = float(
        fixed_block_capacity(v, emergency_deceleration, train_length, sighting_margin, aspects)
    )
    return SpacingCapacity(capacity=q, critical_speed=v, space_headway=v / q, at_line_speed=False)


def _moving_block_separation(v: Any, decel: float, delay: float, margin: float) -> Any:
    """Moving-block separation behind a train, m: the braking distance with the system delay,
    TE·v + v²/(2aE), plus the safety margin (the CBTC headway and the station headway use it)."""
    check_range(decel, "emergency_deceleration", low=0.0, low_open=True,
                high=MAX_DECELERATION, unit="m/s²")  # fmt: skip
    check_range(delay, "system_delay", low=0.0, unit="s")
    check_range(margin, "safety_margin", low=0.0, unit="m")
    return stopping_distance(v, decel, delay) + margin


@quantities("emergency_deceleration", "train_length", "system_delay", "safety_margin")
def moving_block_optimum(
    emergency_deceleration: float,
    train_length: float,
    system_delay: float = CBTC_DELAY,
    safety_margin: float = CBTC_MARGIN,
) -> SpacingCapacity:
    """Line speed that maximises the moving-block (CBTC) capacity and that capacity.

    Q(v) = v/(TE·v + v²/(2aE) + M + LT) (:func:`moving_block_headway`); dQ/dv = 0 gives
    v_opt = √(2·aE·(M + LT)) and Q_max = 1/(TE + 2·√((M + LT)/(2·aE))), as the minimum
    safe distance's critical speed (seed Eq. 2.6 ff., brick wall).
    """
    _check_train(emergency_deceleration, train_length)
    check_range(system_delay, "system_delay", low=0.0, unit="s")
    check_range(safety_margin, "safety_margin", low=0.0, unit="m")
    d0 = safety_margin + train_length
    v = float(np.sqrt(2.0 * emergency_deceleration * d0))
    q = 1.0 / (system_delay + 2.0 * np.sqrt(d0 / (2.0 * emergency_deceleration)))
    return SpacingCapacity(
        capacity=float(q), critical_speed=v, space_headway=v / float(q), at_line_speed=False
    )


@quantities("line_speed", "emergency_deceleration", "train_length", "system_delay", "safety_margin")
def moving_block_headway(
    line_speed: ArrayLike,
    emergency_deceleration: float,
    train_length: float,
    system_delay: float = CBTC_DELAY,
    safety_margin: float = CBTC_MARGIN,
) -> Any:
    """Moving block / CBTC headway, s: brick-wall safe distance with the system delay
    (seed §2.5.5: "theoretical capacities of CBTC are similar to the minimum safe distance"):
    TH = (TE·v + v²/(2aE) + margin + LT)/v. The defaults of TE (``system_delay``) and the margin
    are in ``data/rail_signalling.toml`` with their sources (assumptions: no published value)."""
    v = check_range(line_speed, "line_speed", low=0.0, low_open=True, unit="m/s")
    check_range(train_length, "train_length", low=0.0, low_open=True, unit="m")
    gap = _moving_block_separation(v, emergency_deceleration, system_delay, safety_margin)
    th = (gap + train_length) / v
    return float_or_array(th)


@quantities("dwell_time", "train_length", "acceleration", "separation", "operating_margin")
def station_headway(
    dwell_time: float,
    train_length: float,
    acceleration: float,
    separation: float,
    operating_margin: float = 0.0,
) -> float:
    """Minimum headway at a station stop, s (the station is usually the bottleneck).

    Model (in the spirit of the TCQSM station-headway method): the follower can arrive unimpeded
    only after the leader has dwelt, accelerated from rest and cleared its own length plus the
    separation the signalling needs behind it: ``h = dwell + √(2·(LT + separation)/a) + margin``.
    For fixed block the separation is the sighting margin plus the blocks needed to brake
    (LE + (n − 2)·LB at the approach speed), for moving block the braking distance plus margin.
    """
    for name, value in (
        ("dwell_time", dwell_time),
        ("separation", separation),
        ("operating_margin", operating_margin),
    ):
        check_range(value, name, low=0.0, unit="m" if name == "separation" else "s")
    check_range(acceleration, "acceleration", low=0.0, low_open=True, unit="m/s²")
    check_range(train_length, "train_length", low=0.0, low_open=True, unit="m")
    return float(
        dwell_time + np.sqrt(2.0 * (train_length + separation) / acceleration) + operating_margin
    )


@dataclass(frozen=True)
class RailCapacity:
    """Capacity of a rail line (seed §2.5.5): headways in s, capacity in trains/s and pphpd."""

    line_headway: float
    station_headway: float
    headway: float
    capacity: float
    passengers_per_hour: float
    limited_by: str

    @property
    def trains_per_hour(self) -> float:
        """Capacity in trains/h."""
        return self.capacity * 3600.0


@quantities(
    "line_speed",
    "emergency_deceleration",
    "train_length",
    "sighting_margin",
    "system_delay",
    "safety_margin",
    "dwell_time",
    "acceleration",
)
def rail_line_capacity(
    line_speed: float,
    emergency_deceleration: float,
    train_length: float,
    *,
    signalling: str = "fixed-block",
    aspects: int = 3,
    sighting_margin: float = LE,
    system_delay: float = CBTC_DELAY,
    safety_margin: float = CBTC_MARGIN,
    dwell_time: float = 0.0,
    acceleration: float = 1.0,
    train_capacity: float = 0.0,
) -> RailCapacity:
    """Line headway (open line), station headway (with dwell) and the capacity they allow.

    ``signalling``: ``"fixed-block"`` (n-aspect, seed Fig. 2.20) or ``"moving-block"`` (CBTC).
    With ``dwell_time`` > 0 the station headway of :func:`station_headway` applies as well; the
    larger headway limits the line. ``train_capacity`` (passengers per train) gives pphpd.
    """
    for name, value, unit in (
        ("dwell_time", dwell_time, "s"),
        ("system_delay", system_delay, "s"),
        ("safety_margin", safety_margin, "m"),
        ("train_capacity", train_capacity, ""),
    ):
        check_range(value, name, low=0.0, unit=unit)
    check_range(acceleration, "acceleration", low=0.0, low_open=True, unit="m/s²")
    if signalling == "fixed-block":
        h_line = float(
            fixed_block_headway(
                line_speed, emergency_deceleration, train_length, sighting_margin, aspects
            )
        )
        sep = sighting_margin + (aspects - 2) * float(
            block_length(line_speed, emergency_deceleration, aspects)
        )
    elif signalling == "moving-block":
        h_line = float(
            moving_block_headway(
                line_speed, emergency_deceleration, train_length, system_delay, safety_margin
            )
        )
        sep = float(
            _moving_block_separation(
                line_speed, emergency_deceleration, system_delay, safety_margin
            )
        )
    else:
        raise ParameterError(
            "signalling", f"must be fixed-block or moving-block (got {signalling!r})"
        )
    h_station = (
        station_headway(dwell_time, train_length, acceleration, sep) if dwell_time > 0 else 0.0
    )
    h = max(h_line, h_station)
    q = 1.0 / h
    return RailCapacity(
        line_headway=h_line,
        station_headway=h_station,
        headway=h,
        capacity=q,
        passengers_per_hour=q * 3600.0 * train_capacity,
        limited_by="station" if h_station > h_line else "line",
    )


SIGNALLING_FIELDS: dict[str, tuple[str, ...]] = {
    "fixed-block": ("aspects", "sighting_margin"),
    "moving-block": ("system_delay", "safety_margin"),
}
"""The options of :func:`rail_line_capacity` that only one signalling uses (the other ignores
them)."""


def check_signalling_fields(signalling: str, given: Any, names: Any = None) -> None:
    """Refuse an option given for the other signalling, which would be ignored without a word:
    ``given`` the names of the options given (``names`` maps a name to how the caller spells
    it, e.g. ``--margin``: the error names ``margin``). Raises
    :class:`~tractive.errors.ParameterError`; an unknown signalling is left to the check that
    names it."""
    if signalling not in SIGNALLING_FIELDS:
        return
    for other, fields in SIGNALLING_FIELDS.items():
        if other == signalling:
            continue
        for name in fields:
            if name in given:
                spelt = (names or {}).get(name, name)
                raise ParameterError(
                    spelt.lstrip("-").replace("-", "_"),
                    f"{spelt} does not apply to {signalling} signalling; leave it out",
                )


RAIL_DEFAULTS = {
    name: p.default
    for name, p in inspect.signature(rail_line_capacity).parameters.items()
    if p.kind is inspect.Parameter.KEYWORD_ONLY and name != "train_capacity"
}
"""The keyword options of :func:`rail_line_capacity` with its defaults."""


@quantities("emergency_deceleration", "train_length")
def open_line_optimum(
    emergency_deceleration: float, train_length: float, **rail: Any
) -> SpacingCapacity:
    """The open-line optimum of the signalling in ``rail`` (the options of
    :func:`rail_line_capacity`, SI; default fixed block): :func:`fixed_block_optimum` or
    :func:`moving_block_optimum`."""
    opts = {**RAIL_DEFAULTS, **rail}
    if opts["signalling"] == "moving-block":
        return moving_block_optimum(
            emergency_deceleration, train_length, opts["system_delay"], opts["safety_margin"]
        )
    return fixed_block_optimum(
        emergency_deceleration, train_length, opts["sighting_margin"], opts["aspects"]
    )


@quantities("line_speed", "emergency_deceleration", "train_length")
def rail_speed_grid(
    line_speed: float, emergency_deceleration: float, train_length: float, **grid: Any
) -> np.ndarray:
    """Line speeds [m/s] for a capacity curve: ``points`` (default 400) speeds in
    (0, ``max_speed``] and the chosen ``line_speed`` itself. ``max_speed`` [m/s] defaults to the
    larger of 2 × the open-line optimum of the signalling (:func:`open_line_optimum` with the
    options of :func:`rail_line_capacity` in ``grid``) and 1.2 × ``line_speed``; another key
    is refused."""
    unknown = sorted(set(grid) - {"max_speed", "points", "train_capacity", *RAIL_DEFAULTS})
    if unknown:  # a misspelt option was ignored without a word
        raise ParameterError(
            unknown[0],
            f"is not an option (use {', '.join(['max_speed', 'points', *RAIL_DEFAULTS])})",
        )
    max_speed, points = grid.get("max_speed"), int(grid.get("points", 400))
    if max_speed is not None:
        max_speed = parse_quantity(max_speed, "m/s", "max_speed")
    else:
        opt = open_line_optimum(emergency_deceleration, train_length, **grid)
        max_speed = max(2.0 * opt.critical_speed, 1.2 * line_speed)
    if not (np.isfinite(max_speed) and max_speed > 0):
        raise ParameterError("max_speed", f"must be finite and > 0 m/s (got {max_speed})")
    return np.union1d(np.linspace(0.0, max_speed, points + 1)[1:], [line_speed])


@quantities("emergency_deceleration", "train_length", line_speeds="m/s")
def rail_capacity_curves(
    line_speeds: Any,
    emergency_deceleration: float,
    train_length: float,
    **rail: Any,
) -> pd.DataFrame:
    """:func:`rail_line_capacity` at each line speed [m/s] (the numbers that ``tractive
    capacity rail`` prints): columns ``line_speed_kmh``, ``line_trains_per_h`` (open line),
    ``station_trains_per_h`` (NaN without dwell), ``trains_per_h`` (the binding one) and
    ``limited_by``. ``rail`` are the keywords of ``rail_line_capacity``."""
    rows = []
    for v in np.asarray(line_speeds, dtype=float).ravel():
        rc = rail_line_capacity(float(v), emergency_deceleration, train_length, **rail)
        rows.append(
            {
                "line_speed_kmh": v * 3.6,
                "line_trains_per_h": 3600.0 / rc.line_headway,
                "station_trains_per_h": 3600.0 / rc.station_headway
                if rc.station_headway > 0
                else np.nan,
                "trains_per_h": rc.trains_per_hour,
                "limited_by": rc.limited_by,
            }
        )
    return pd.DataFrame(rows)
