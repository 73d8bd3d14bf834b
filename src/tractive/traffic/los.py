"""Level of service and signalised capacity (seed §2.5.4): the HCM 2000 tables quoted in the
seed (``data/los_hcm2000.toml``), signal capacity c = N·s·g/C and the quoted urban capacities
(``data/hcm_urban_reference.csv``).
"""

from __future__ import annotations

import tomllib
from functools import cache
from importlib import resources
from typing import Any

import numpy as np
import pandas as pd

from tractive._checks import check_range
from tractive.errors import ParameterError
from tractive.traffic.flow import from_per_km, per_km
from tractive.units import quantities

ArrayLike = Any


# ---- level of service (HCM 2000 as quoted in the seed, Tab. 2.5 / 2.6) ----------------------
def _los_file() -> Any:
    return resources.files("tractive") / "data" / "los_hcm2000.toml"


@cache
def _los() -> dict[str, Any]:
    data: dict[str, Any] = tomllib.loads(_los_file().read_text(encoding="utf-8"))
    return data


def los_letters() -> tuple[str, ...]:
    """The level-of-service letters, best first: ``("A", ..., "F")``."""
    return tuple(_los()["letters"])


def los_source() -> str:
    """Source line of the LOS tables (HCM 2000 as quoted in the seed)."""
    return str(_los()["source"])


def _letter(los: str) -> str:
    key = str(los).strip().upper()
    if key not in los_letters():
        raise ParameterError(
            "los", f"unknown level of service {los!r}; choose one of {', '.join(los_letters())}"
        )
    return key


@cache
def _density_upper() -> np.ndarray:
    """Upper density bounds in veh/m, A..F (F = inf)."""
    up = _los()["density"]["upper"]
    return from_per_km([up[k] for k in los_letters()])


@cache
def _ratio_lower() -> np.ndarray:
    """Lower speed-ratio bounds, A..F (F = 0)."""
    lo = _los()["speed_ratio"]["lower"]
    return np.array([lo[k] for k in los_letters()], dtype=float)


@quantities("density")
def los_from_density(density: ArrayLike) -> np.ndarray:
    """LOS letter of uninterrupted flow from the density ρ >= 0 in veh/m (seed Tab. 2.5).

    A bound belongs to the better level: A: ρ <= 7 veh/km < B <= 11 < C <= 16 < D <= 22
    < E <= 28 < F. Returns an array of one-letter strings (0-d for a scalar; ``str()`` it).
    """
    rho = check_range(density, "density", low=0.0, unit="veh/m")
    idx = np.searchsorted(_density_upper()[:-1], rho, side="left")
    return np.asarray(los_letters())[idx]


def density_range(los: str) -> tuple[float, float]:
    """Density bounds (low, high] of a LOS letter, veh/m (seed Tab. 2.5); F has high = inf.

    A level holds ``low < ρ <= high``; A also holds ρ = 0.
    """
    i = los_letters().index(_letter(los))
    up = _density_upper()
    low = 0.0 if i == 0 else float(up[i - 1])
    return low, float(up[i])


@quantities("speed", "free_speed")
def speed_ratio(speed: ArrayLike, free_speed: ArrayLike) -> np.ndarray:
    """v/VF rounded to 12 significant digits: the speeds are converted to m/s one by one
    (20 km/h / 50 km/h = 0.39999999999999997), and a ratio at a bound of Tab. 2.6 belongs to
    the better level, so the rounding of the conversion must not move it below."""
    r = np.asarray(speed, dtype=float) / np.asarray(free_speed, dtype=float)
    normal = r > 1e-200  # (far below any bound: kept as they are, no overflow of the scale)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        scale = 10.0 ** (11 - np.floor(np.log10(np.where(normal, r, 1.0))))
        return np.where(normal, np.round(r * scale) / scale, r)


@quantities("speed", "free_speed")
def los_from_speed_ratio(speed: ArrayLike, free_speed: ArrayLike) -> np.ndarray:
    """LOS letter of an urban street from average travel speed over free-flow speed (Tab. 2.6).

    ``speed`` >= 0 and ``free_speed`` > 0 in the same unit (m/s). With r = v/VF and the bound
    belonging to the better level: A: r >= 0.9, B: 0.7 <= r < 0.9, C: 0.5 <= r < 0.7,
    D: 0.4 <= r < 0.5, E: 0.33 <= r < 0.4, F: r < 0.33 (the table's 0.25 VF for F is a
    representative value). r > 1 is A. Seed: VF = 50 km/h, v = 12 km/h → F.
    """
    v = check_range(speed, "speed", low=0.0, unit="m/s")
    vf = check_range(free_speed, "free_speed", low=0.0, low_open=True, unit="m/s")
    ratio = speed_ratio(v, vf)
    lower_ascending = _ratio_lower()[-2::-1]  # E, D, C, B, A bounds (0.33 ... 0.9)
    idx = np.searchsorted(lower_ascending, ratio, side="right")  # 0 → F ... 5 → A
    return np.asarray(los_letters()[::-1])[idx]


def speed_ratio_range(los: str) -> tuple[float, float]:
    """Speed-ratio bounds [low, high) of a LOS letter (seed Tab. 2.6).

    A has high = inf (speeds above VF are still A), F has low = 0.
    """
    i = los_letters().index(_letter(los))
    lo = _ratio_lower()
    high = np.inf if i == 0 else float(lo[i - 1])
    return float(lo[i]), high


def los_table() -> pd.DataFrame:
    """Both LOS tables in one frame, reporting units (veh/km; speed ratios as shares of VF).

    Columns: ``los``, ``description``, ``density_low_veh_per_km``, ``density_high_veh_per_km``,
    ``speed_ratio_low``, ``speed_ratio_high``, ``source``.
    """
    rows = []
    for k in los_letters():
        d_lo, d_hi = density_range(k)
        r_lo, r_hi = speed_ratio_range(k)
        rows.append(
            {
                "los": k,
                "description": _los()["descriptions"][k],
                "density_low_veh_per_km": float(per_km(d_lo)),
                "density_high_veh_per_km": float(per_km(d_hi)),
                "speed_ratio_low": r_lo,
                "speed_ratio_high": r_hi,
                "source": los_source(),
            }
        )
    return pd.DataFrame(rows)


# ---- interrupted flow -----------------------------------------------------------------------
# Look-alike signature (duplicate check) of forces.rolling_resistance: another law, own inputs.
@quantities("saturation_flow", "effective_green", "cycle_length")
def signal_capacity(
    saturation_flow: ArrayLike,
    effective_green: ArrayLike,
    cycle_length: ArrayLike,
    lanes: ArrayLike = 1,
) -> np.ndarray:
    """Capacity of a signalised approach c = N·s·g/C, veh/s (HCM standard approach, seed §2.5.4).

    ``saturation_flow`` s per lane in veh/s (e.g. 1900 veh/h/lane = 0.528 veh/s),
    ``effective_green`` g and ``cycle_length`` C in s with 0 <= g <= C, ``lanes`` N >= 1.
    """
    # bounds: a lane discharges at most one vehicle a second (3600 veh/h; HCM's base is
    # 1900), and a signal cycle is at most an hour (HCM's are 30-180 s)
    s = check_range(saturation_flow, "saturation_flow", low=0.0, high=1.0, unit="veh/s")
    g = check_range(effective_green, "effective_green", low=0.0, unit="s")
    c = check_range(cycle_length, "cycle_length", low=0.0, low_open=True, high=3600.0, unit="s")
    n = check_range(lanes, "lanes", low=1.0, high=20.0)
    if np.any(n != np.round(n)):
        raise ParameterError("lanes", f"must be a whole number of lanes (got {n.flat[0]:g})")
    if not np.all(g <= c):
        i = int(np.argmax(~(g <= c)))
        raise ParameterError(
            "effective_green",
            f"must be <= cycle_length {c.flat[i % c.size]:g} s (got {g.flat[i % g.size]:g} s)",
        )
    return n * s * g / c


def _urban_file() -> Any:
    return resources.files("tractive") / "data" / "hcm_urban_reference.csv"


def urban_reference_capacities() -> pd.DataFrame:
    """Urban capacities the seed quotes from the HCM 2000 (seed §2.5.4, Tab. 2.7 and 2.9).

    Only the five values printed in the seed's text are present; the other cells of HCM
    Tab. 2.7-2.9 (images in the seed) are NOT reproduced or interpolated. Rows: unsignalized
    two-lane road with symmetric opposing flow at 30 % (250 vphpd) and 5 % (450 vphpd) left turns;
    signalized, 10 % left turns: class III LOS C (27.5 km/h, signal every 330 m, 570 vphpd per
    lane), class IV LOS E (18.3 km/h, 830 vphpd per lane), class IV LOS E at 15 km/h (signal
    every 166 m, 780 vphpd per lane). Empty cells (NaN) mean "not stated in the seed".

    Columns: ``case``, ``control``, ``description``, ``left_turn_share``, ``opposing_flow``,
    ``street_class``, ``los``, ``average_speed_kmh``, ``signal_spacing_m``, ``capacity_veh_per_h``
    (veh/h per direction or per lane, see ``basis``), ``basis``, ``seed_reference``, ``source``.
    """
    with resources.as_file(_urban_file()) as path:
        return pd.read_csv(path)
