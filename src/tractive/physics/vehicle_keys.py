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


REPLACED = (
    ("surface", "adhesion_coefficient", "the coefficient replaces the surface's law"),
    ("transmission_efficiency", "transmission_stages", "the stages give the efficiency"),
)
"""(key, the key that replaces it, why): the key is refused beside the other unless it is at its
default (as every vehicle file written before holds it), and a written vehicle leaves it out."""


def _set(v: Any, key: str) -> bool:
    value = getattr(v, key)
    return value is not None and value != ()


def check_vehicle_keys(v: Any) -> None:
    """Raise :class:`~tractive.errors.ParameterError` for the first contradiction or unused key
    of the :class:`~tractive.physics.vehicle.Vehicle` ``v`` (see the module docstring)."""
    if v.axles is not None and v.davis_a_per_axle is None:
        raise ParameterError("axles", "is used by davis_a_per_axle only (none given)")
    if v.regeneration_share > 0 and v.energy_carrier in NO_STORAGE and v.battery is None:
        raise ParameterError(
            "regeneration_share",
            f"a {v.energy_carrier} vehicle without a battery has nothing to regenerate into "
            "(give 0, or a [battery] and [electric_drive])",
        )
    for key, by, why in REPLACED:
        default = type(v).model_fields[key].default
        if _set(v, by) and getattr(v, key) != default:
            raise ParameterError(
                key, f"is not used with {by} ({why}); leave it out or at its default {default}"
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
    """The keys of a vehicle's dump that its file may hold: without those of :data:`REPLACED`
    whose replacing key is given, so that a written vehicle loads again."""
    drop = {key for key, by, _ in REPLACED if _set(v, by)}
    return {k: x for k, x in dump.items() if k not in drop}
