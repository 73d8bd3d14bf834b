"""Vehicle spacing: minimum safe distance, comfort distance, spacing policies (seed §2.5.2–2.5.3).

Pure vectorised functions; SI units (m, m/s, m/s², s). Decelerations are positive numbers;
``failure_deceleration = inf`` is the brick-wall case (the leader stops instantly).

The same functions serve the capacity calculator (:mod:`tractive.traffic.capacity`) and the
control laws of the microsimulation, so that a simulated platoon and the closed-form capacity agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tractive._checks import (
    MAX_DECELERATION,
    MAX_REACTION_TIME,
    check_range,
    float_or_array,
)
from tractive._jit import jit_for
from tractive.units import quantities, same_inputs

njit, _ = jit_for(__name__)

ArrayLike = Any


def _check_positive(name: str, value: ArrayLike, allow_inf: bool = False) -> np.ndarray:
    """> 0; a deceleration other than the failure deceleration (inf: a brick wall) at most
    MAX_DECELERATION."""
    unit = "m/s²" if "deceleration" in name else ""
    high = MAX_DECELERATION if unit and not allow_inf else None
    return check_range(
        value, name, low=0.0, low_open=True, high=high, unit=unit, allow_inf=allow_inf
    )


def _check_nonneg(name: str, value: ArrayLike) -> np.ndarray:
    """>= 0."""
    return check_range(value, name, low=0.0)


def _check_reaction_time(value: ArrayLike) -> np.ndarray:
    """A reaction time TE in [0, MAX_REACTION_TIME] s."""
    return check_range(value, "reaction_time", low=0.0, high=MAX_REACTION_TIME, unit="s")


@quantities("speed", "deceleration", "delay")
def stopping_distance(speed: ArrayLike, deceleration: ArrayLike, delay: ArrayLike = 0.0) -> Any:
    """Distance to stop from ``speed`` after ``delay`` s at constant ``deceleration``, m:
    delay·v + v²/(2a). ``deceleration = inf`` gives delay·v."""
    v = np.asarray(speed, dtype=float)
    a = np.asarray(deceleration, dtype=float)
    with np.errstate(divide="ignore"):
        brake = np.where(np.isinf(a), 0.0, v * v / (2.0 * a))
    return np.asarray(delay, dtype=float) * v + brake


@njit(cache=True)
def worst_case_gap(v2: float, v1: float, te: float, ae: float, af: float) -> float:
    """Exact worst-case safe gap of seed Eq. 2.6 / §2.5.3 for scalars, m (numba-compiled; the one
    implementation behind :func:`safe_distance` and the microsimulation's control laws).

    Parameters
    ----------
    v2, v1 : float
        Speeds of the follower and of the leader [m/s], >= 0.
    te : float
        Reaction time TE of the follower [s], >= 0.
    ae : float
        Emergency deceleration aE of the follower [m/s²], > 0.
    af : float
        Failure deceleration aF of the leader [m/s²], > 0; ``inf`` is the brick wall.

    Returns
    -------
    float
        The largest closing distance max_t (x2(t) − x1(t)) [m], >= 0, of the manoeuvre in
        which the leader brakes at aF from now and the follower brakes at aE after TE.

    Notes
    -----
    The relative speed u(t) = v2(t) − v1(t) grows while the follower reacts. For aF >= aE
    (and the brick wall) it keeps growing or stays positive until the follower stops, so the
    closest approach is at standstill: Eq. 2.6, dS = TE·v2 + v2²/(2aE) − v1²/(2aF). For
    aF < aE it falls at aE − aF once both brake; when it reaches 0 with both still moving
    (u(TE) >= 0 and the follower stops first, TE + v2/aE <= v1/aF) the closest approach is
    at the common speed w = (aE·v1 − aF·v2 − aE·aF·TE)/(aE − aF), and
    dS = Eq. 2.6 + w²·(1/aF − 1/aE)/2 (the two vehicles still need v²/(2a) each to stop).
    """
    d = te * v2 + v2 * v2 / (2.0 * ae)
    if math.isinf(af):
        return d
    d -= v1 * v1 / (2.0 * af)  # Eq. 2.6: closest approach at standstill
    if af < ae and v2 - v1 + af * te >= 0.0 and te + v2 / ae <= v1 / af:
        w = (ae * v1 - af * v2 - ae * af * te) / (ae - af)  # common speed while both brake
        d += 0.5 * w * w * (1.0 / af - 1.0 / ae)
    return max(d, 0.0)


@njit(cache=True)
def _worst_case_gaps(
    v2: np.ndarray, v1: np.ndarray, te: np.ndarray, ae: np.ndarray, af: np.ndarray
) -> np.ndarray:
    out = np.empty(v2.size)
    for k in range(v2.size):
        out[k] = worst_case_gap(v2[k], v1[k], te[k], ae[k], af[k])
    return out


@quantities(
    "v_follower", "v_leader", "reaction_time", "emergency_deceleration", "failure_deceleration"
)
def safe_distance(
    v_follower: ArrayLike,
    v_leader: ArrayLike,
    reaction_time: ArrayLike,
    emergency_deceleration: ArrayLike,
    failure_deceleration: ArrayLike,
) -> Any:
    """Minimum safe gap (rear of leader to nose of follower), m (seed Eq. 2.6, §2.5.3).

    Worst case of the seed: the leader (speed v1) brakes at the failure deceleration aF, the
    follower (v2) reacts after TE and brakes at its emergency deceleration aE. The result is the
    largest closing distance over that manoeuvre, so a gap at least this large excludes a
    collision. Where the closest approach is at standstill this equals Eq. 2.6,
    ``TE·v2 + v2²/(2aE) − v1²/(2aF)`` (always so for aF >= aE and for the brick wall
    aF = inf); when the leader brakes more gently than the follower (aF < aE) the closest approach
    can happen while both still move and the result exceeds Eq. 2.6. Never negative.

    Vectorised (broadcasting) over :func:`worst_case_gap`, the same compiled function the
    microsimulation's control laws use.
    """
    v2 = _check_nonneg("v_follower", v_follower)
    v1 = _check_nonneg("v_leader", v_leader)
    te = _check_reaction_time(reaction_time)
    ae = _check_positive("emergency_deceleration", emergency_deceleration)
    af = _check_positive("failure_deceleration", failure_deceleration, allow_inf=True)
    arrays = np.broadcast_arrays(v2, v1, te, ae, af)
    shape = arrays[0].shape
    flat = [np.ascontiguousarray(a, dtype=float).ravel() for a in arrays]
    best = _worst_case_gaps(*flat).reshape(shape)
    return float_or_array(best)


@same_inputs(safe_distance)
def safe_distance_seed(
    v2: ArrayLike, v1: ArrayLike, te: ArrayLike, ae: ArrayLike, af: ArrayLike
) -> Any:
    """The printed minimum safe distance criterion, seed Eq. 2.6, m:

    dS(v2, v1) = TE·v2 + v2²/(2·aE) − v1²/(2·aF)   (v2 follower, v1 leader; aF = inf allowed).

    It compares the stopping points of both vehicles; it can be negative. :func:`safe_distance`
    is the gap to keep (never negative, and also safe when aF < aE); both take the same
    parameters.
    """
    return stopping_distance(v2, ae, te) - stopping_distance(v1, af)


@quantities("v_follower", "v_leader", "comfort_time", "comfort_deceleration")
def comfort_distance(
    v_follower: ArrayLike,
    v_leader: ArrayLike,
    comfort_time: ArrayLike,
    comfort_deceleration: ArrayLike,
) -> Any:
    """Comfort distance, seed Eq. 2.7, m: dC = TC·v2 + (v2² − v1²)/(2·aC), floored at 0.

    A gap at least dC lets the follower match the leader's speed within the comfort
    deceleration aC after the time TC.
    """
    v2 = _check_nonneg("v_follower", v_follower)
    v1 = _check_nonneg("v_leader", v_leader)
    tc = _check_nonneg("comfort_time", comfort_time)
    ac = _check_positive("comfort_deceleration", comfort_deceleration)
    d = tc * v2 + (v2 * v2 - v1 * v1) / (2.0 * ac)
    out = np.maximum(d, 0.0)
    return float_or_array(out)


@dataclass(frozen=True)
class SpacingPolicy:
    """A distance control law (seed §2.5.2): the gap a follower keeps to its leader.

    required gap = max(safe distance (Eq. 2.6), comfort distance (Eq. 2.7) when
    ``comfort_deceleration`` is given, ``min_gap``). Units: s, m/s², m.
    """

    reaction_time: float
    emergency_deceleration: float
    failure_deceleration: float = float("inf")
    comfort_time: float = 0.0
    comfort_deceleration: float | None = None
    min_gap: float = 0.0
    name: str = "policy"

    def __post_init__(self) -> None:
        _check_reaction_time(self.reaction_time)
        _check_positive("emergency_deceleration", self.emergency_deceleration)
        _check_positive("failure_deceleration", self.failure_deceleration, allow_inf=True)
        _check_nonneg("comfort_time", self.comfort_time)
        _check_nonneg("min_gap", self.min_gap)
        if self.comfort_deceleration is not None:
            _check_positive("comfort_deceleration", self.comfort_deceleration)

    def required_gap(self, v_follower: ArrayLike, v_leader: ArrayLike) -> Any:
        """The gap (m) the follower keeps at these speeds."""
        gap = np.maximum(
            safe_distance(
                v_follower,
                v_leader,
                self.reaction_time,
                self.emergency_deceleration,
                self.failure_deceleration,
            ),
            self.min_gap,
        )
        if self.comfort_deceleration is not None:
            gap = np.maximum(
                gap,
                comfort_distance(
                    v_follower, v_leader, self.comfort_time, self.comfort_deceleration
                ),
            )
        return float_or_array(gap)
