"""Validation against measured cars: wall energy of battery-electric cars on UDDS and HWFET
against the EPA's published test results (an independent value: the unadjusted charge-depleting
results of ``tests/data/validation/epa_bev_testcar.csv``, a copy of the shared validation file,
EPA "Data on Cars Used for Testing Fuel Economy", MY2022; README beside it).

Each car is built from its row only (mass = equivalent test weight, coast-down A, B, C in lbf
units, rated power, driven wheels) and otherwise from the documented defaults of a BEV car
(``tractive.io.importers.powertrain.BEV_DEFAULTS``, FASTSim's default wheels, and
:mod:`tractive.physics.powertrain` without the drive's iron loss, which the coast-down road load
holds already; the cars come through the EPA importer,
``vehicle_from_epa_testcar``, whose mapping is in docs/importers.md); NOTHING is fitted to
these rows: the same code is checked on other cars. Targets of issue 10 item 6: median
|error| <= 4 % on each cycle and 90 % of the cars within ±10 %. The targets are not met by the
defaults (see docs/validation.md): they are strict xfails, so that a better model has to
remove the marker;
``test_epa_bev_results_recorded`` keeps the table and guards against regressions.
"""

from __future__ import annotations

import csv
import warnings
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from tractive import Vehicle, follow_cycle
from tractive.io.importers import vehicle_from_epa_testcar

CSV = Path(__file__).resolve().parent / "data" / "validation" / "epa_bev_testcar.csv"
"""A copy of the project's shared validation file (README beside it), so that CI has it."""

MEDIAN_TARGET = 0.04
SHARE_TARGET = 0.9


def epa_vehicle(i: int) -> Vehicle:
    """Car ``i`` (0-based data row) through the EPA importer: its row and the documented
    defaults of a BEV car (tractive.io.importers.powertrain.BEV_DEFAULTS), nothing else."""
    assert CSV is not None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # plausibility notes on the EPA's suspect ratings
        return vehicle_from_epa_testcar(CSV, i)


@cache
def results() -> list[dict[str, object]]:
    """One row per car and cycle: modelled and measured wall energy (kWh/mi), error."""
    assert CSV is not None
    out: list[dict[str, object]] = []
    with CSV.open(encoding="utf-8") as f:
        for i, row in enumerate(csv.DictReader(f)):
            veh = epa_vehicle(i)
            for cycle, col in (("udds", "udds_kwh_per_mi"), ("hwfet", "hwfet_kwh_per_mi")):
                trip = follow_cycle(veh, cycle, dt=1.0)
                model = trip.wall_energy / 3.6e6 / (trip.distance / 1609.344)
                measured = float(row[col])
                out.append(
                    {"car": veh.name, "cycle": cycle, "model_kwh_per_mi": model,
                     "epa_kwh_per_mi": measured, "error": model / measured - 1.0,
                     "status": trip.status,
                     "electric_residual": trip.ledger.relative_electric_residual}
                )  # fmt: skip
    return out


def table() -> str:
    lines = ["| car | cycle | model kWh/mi | EPA kWh/mi | error |", "|---|---|---|---|---|"]
    for r in results():
        lines.append(f"| {r['car']} | {r['cycle']} | {r['model_kwh_per_mi']:.3f} | "
                     f"{r['epa_kwh_per_mi']:.3f} | {100 * float(r['error']):+.1f} % |")  # fmt: skip
    return "\n".join(lines)


def errors(cycle: str) -> np.ndarray:
    return np.array([float(r["error"]) for r in results() if r["cycle"] == cycle])


@pytest.mark.parametrize("cycle", ["udds", "hwfet"])
def test_epa_bev_results_recorded(cycle: str) -> None:
    """The whole table is computed (printed with ``-s``); every run closes its electric energy
    balance; regression guard on today's figures (median |error| 10.2 % UDDS, 6.6 % HWFET;
    15 and 23 of 31 cars within ±10 %; mean signed error −5.4 % and −6.2 %; before the drive's
    iron loss was left to the coast-down road load: 9.5 % / 7.1 %, 16 / 20, +3.1 % / +1.9 %)."""
    e = errors(cycle)
    within = int((np.abs(e) <= 0.1).sum())
    print(f"\n{cycle}: median |error| {100 * np.median(np.abs(e)):.1f} %, "
          f"{within}/{e.size} within ±10 %, mean {100 * e.mean():+.1f} %")  # fmt: skip
    if cycle == "udds":
        print(table())
    assert e.size > 0
    assert all(float(r["electric_residual"]) <= 1e-9 for r in results())
    assert np.median(np.abs(e)) <= 0.11
    assert within >= (15 if cycle == "udds" else 23)
    assert abs(e.mean()) <= 0.07


@pytest.mark.xfail(strict=True, reason="issue 10 target not met by the documented defaults")
@pytest.mark.parametrize("cycle", ["udds", "hwfet"])
def test_epa_bev_median_error_within_4_percent(cycle: str) -> None:
    """Issue 10 item 6: median |wall energy error| <= 4 % against the EPA's results."""
    assert np.median(np.abs(errors(cycle))) <= MEDIAN_TARGET


@pytest.mark.xfail(strict=True, reason="issue 10 target not met by the documented defaults")
@pytest.mark.parametrize("cycle", ["udds", "hwfet"])
def test_epa_bev_90_percent_within_10_percent(cycle: str) -> None:
    """Issue 10 item 6: 90 % of the cars within ±10 % of the EPA's wall energy."""
    assert np.mean(np.abs(errors(cycle)) <= 0.10) >= SHARE_TARGET
