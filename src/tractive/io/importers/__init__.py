"""Vehicles from the files people already have (issue 10 item 5): a FASTSim 3 vehicle YAML
(:mod:`.fastsim`) and a row of the US EPA "Test Car List" (:mod:`.epa`). The mapping of every
field (source key or column, conversion, default and its source) is in docs/importers.md.

Units are parsed at this edge: every value goes to :class:`~tractive.physics.vehicle.Vehicle`
as text with its unit ("1644.27 kg", "34.98 lbf", "393 hp"), converted there with pint. The
powertrain goes to the Vehicle's ``[engine]``, ``[electric_drive]`` and ``[battery]`` tables
(:mod:`.powertrain`). What a file describes and tractive cannot represent yet (a hybrid's engine
power ramp, hybrid control, battery efficiency map, thermal models, ...) is never dropped
silently: :func:`import_fastsim` and :func:`import_epa_testcar` return it in
:attr:`ImportReport.not_imported`, and :func:`vehicle_from_fastsim` and
:func:`vehicle_from_epa_testcar` warn with it (:class:`NotImportedWarning`).
"""

from __future__ import annotations

from pathlib import Path

from tractive.io.importers.base import ImportReport, NotImportedWarning, warned
from tractive.io.importers.epa import import_epa_testcar
from tractive.io.importers.fastsim import import_fastsim
from tractive.physics.vehicle import Vehicle

__all__ = [
    "ImportReport",
    "NotImportedWarning",
    "import_epa_testcar",
    "import_fastsim",
    "vehicle_from_epa_testcar",
    "vehicle_from_fastsim",
]


def vehicle_from_fastsim(path_or_text: str | Path) -> Vehicle:
    """A :class:`Vehicle` from a FASTSim 3 vehicle YAML (a file, or its text); warns
    (:class:`NotImportedWarning`) with what the Vehicle cannot hold (:func:`import_fastsim`)."""
    return warned(import_fastsim(path_or_text))


def vehicle_from_epa_testcar(path: str | Path, row: int | str = 0) -> Vehicle:
    """A :class:`Vehicle` from one row of an EPA Test Car List CSV or of the compact validation
    table: ``row`` is a 0-based data row or a query ``"make=Tesla,model=Model 3 Long Range
    AWD"``; warns with what the row holds that the Vehicle cannot (:func:`import_epa_testcar`)."""
    return warned(import_epa_testcar(path, row))
