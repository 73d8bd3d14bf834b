"""The outputs frozen as golden fixtures (issue "One data model ...", item 5).

Before the kernels and the data model are redesigned, today's outputs of every built-in route
preset (with the vehicle it is made for), drive cycle and scenario are frozen in
``tests/data/golden/``; ``tests/test_golden.py`` recomputes them and asks for agreement to 1e-9.
``python tests/golden/outputs.py`` writes the fixtures anew (only after a documented change of
results; say so in the commit).

Frozen: every numeric summary key (the whole energy ledger included), the trip records every
10th step (time, position, speed, acceleration, traction, brake and gravity force), and of each
scenario the vehicles table (times, per-vehicle ledgers, smallest gaps), the detector, section
and queue tables and the trajectories every 5th sample.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

import tractive as tv
from tractive import microsim as ms

HERE = Path(__file__).resolve().parents[1] / "data" / "golden"
ROUTE_VEHICLES = {
    "demo-urban": "electric-bus",
    "tram-line": "tram",
    "metro-line": "metro",
    "regional-line": "regional-train",
}
CYCLE_VEHICLE = "car"
RECORD_COLUMNS = [
    "time_s",
    "position_m",
    "speed_mps",
    "acceleration_mps2",
    "traction_force_n",
    "brake_force_n",
    "gravity_force_n",
]


def _numeric(summary: dict) -> pd.DataFrame:
    rows = [
        (k, float(v))
        for k, v in summary.items()
        if isinstance(v, int | float | np.floating) and not isinstance(v, bool)
    ]
    return pd.DataFrame(rows, columns=["key", "value"])


def trip_outputs() -> dict[str, pd.DataFrame]:
    """name -> table of every trip output that is frozen."""
    out: dict[str, pd.DataFrame] = {}
    runs = [(f"route-{r}", tv.simulate(v, r, dt=0.1)) for r, v in ROUTE_VEHICLES.items()]
    runs += [(f"cycle-{c}", tv.follow_cycle(CYCLE_VEHICLE, c)) for c in tv.cycle_names()]
    for name, trip in runs:
        out[f"{name}-summary"] = _numeric(trip.summary())
        df = trip.to_pandas()
        out[f"{name}-records"] = df[RECORD_COLUMNS].iloc[::10].reset_index(drop=True)
    return out


def scenario_outputs() -> dict[str, pd.DataFrame]:
    """name -> table of every microsimulation output that is frozen."""
    out: dict[str, pd.DataFrame] = {}
    for name in ms.scenario_names():
        res = ms.run(ms.load_scenario(name))
        veh = res.vehicles.copy()
        veh["class"] = veh["class"].astype(str)
        out[f"scenario-{name}-vehicles"] = veh
        for table in ("detectors", "sections", "queues"):
            frame = getattr(res, table)
            if len(frame):
                out[f"scenario-{name}-{table}"] = frame.reset_index(drop=True)
        if res.trajectories is not None:
            out[f"scenario-{name}-trajectories"] = res.trajectories.iloc[::5].reset_index(drop=True)
    return out


def all_outputs() -> dict[str, pd.DataFrame]:
    return {**trip_outputs(), **scenario_outputs()}


def write(directory: Path = HERE) -> list[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, frame in all_outputs().items():
        p = directory / f"{name}.parquet"
        frame.to_parquet(p, index=False, compression="zstd")
        paths.append(p)
    return paths


if __name__ == "__main__":
    for p in write(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE):
        print(p)
