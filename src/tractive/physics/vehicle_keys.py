"""Keys of a vehicle that contradict each other or do nothing: each is refused with the key
named, because a value given and not used is a silently wrong result (found by an audit):

* ``axles`` without ``davis_a_per_axle``: the number of axles enters only the Davis per-axle
  term;
* ``surface`` other than its default beside ``adhesion_coefficient``: the coefficient
  replaces the surface's law (the default, which every written vehicle holds, is accepted);
* ``regeneration_share`` > 0 on a diesel, petrol or food vehicle without a battery: there is
  nothing to regenerate into (it "regenerated" into the fuel tank);
* ``transmission_efficiency`` other than its default beside ``transmission_stages``: the
  stages replace it.
"""

from __future__ import annotations

import itertools
from typing import Any

from tractive.errors import ParameterError

__all__ = ["check_tables", "check_vehicle_keys", "written_keys"]

NO_STORAGE = ("diesel", "petrol", "food")
"""Energy carriers that cannot take energy back without a battery."""


def check_vehicle_keys(v: Any) -> None:
    """Raise :class:`~tractive.errors.ParameterError` for the first contradiction or unused key
    of the :class:`~tractive.physics.vehicle.Vehicle` ``v`` (see the module docstring)."""
    if v.axles is not None and v.davis_a_per_axle is None:
        raise ParameterError("axles", "is used by davis_a_per_axle only (none given)")
    defaults = type(v).model_fields
    if v.adhesion_coefficient is not None and v.surface != defaults["surface"].default:
        raise ParameterError(  # (at its default, as every written vehicle has it: no surprise)
            "surface", "is not used with adhesion_coefficient (the coefficient replaces it)"
        )
    if v.regeneration_share > 0 and v.energy_carrier in NO_STORAGE and v.battery is None:
        raise ParameterError(
            "regeneration_share",
            f"a {v.energy_carrier} vehicle without a battery has nothing to regenerate into "
            "(give 0, or a [battery] and [electric_drive])",
        )
    eta0 = defaults["transmission_efficiency"].default
    if v.transmission_stages and v.transmission_efficiency != eta0:
        raise ParameterError(
            "transmission_efficiency",
            f"is not used with transmission_stages (the stages give the efficiency); leave it "
            f"out or at its default {eta0:g}",
        )


def check_tables(v: Any) -> None:
    """The transmission stages from 0 with increasing speeds and efficiencies in (0, 1]; the
    tractive-effort curve with >= 2 points of increasing speed and forces >= 0."""
    st = v.transmission_stages
    if st:
        if st[0][0] != 0.0:
            raise ValueError("transmission_stages: the first stage must start at 0 km/h")
        if any(b[0] <= a[0] for a, b in itertools.pairwise(st)):
            raise ValueError("transmission_stages: stage speeds must increase")
        if any(not (0 < e <= 1) for _, e in st):
            raise ValueError("transmission_stages: each efficiency must be in (0, 1]")
    cu = v.tractive_effort_curve
    if cu:
        if len(cu) < 2 or any(b[0] <= a[0] for a, b in itertools.pairwise(cu)):
            raise ValueError("tractive_effort_curve: needs >= 2 points with increasing speed")
        if any(f < 0 for _, f in cu):
            raise ValueError("tractive_effort_curve: forces must be >= 0 N")


def written_keys(v: Any, dump: dict[str, Any]) -> dict[str, Any]:
    """The keys of a vehicle's dump that its file may hold: without the ones
    :func:`check_vehicle_keys` refuses beside others (``surface`` beside
    ``adhesion_coefficient``, ``transmission_efficiency`` beside ``transmission_stages``), so
    that a written vehicle loads again."""
    drop = set()
    if v.adhesion_coefficient is not None:
        drop.add("surface")
    if v.transmission_stages:
        drop.add("transmission_efficiency")
    return {k: x for k, x in dump.items() if k not in drop}
