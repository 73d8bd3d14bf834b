"""The result of a microsimulation run (:class:`SimResult`) and its tables, made from the kernel's
arrays at the end of the run (:func:`make_result`): per-vehicle travel times and energy ledgers,
detector, section and queue tables per interval, and the trajectories when asked. Plots of a
result are functions of :mod:`tractive.plots.microsim` (a result does not import plots).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tractive.errors import ParameterError
from tractive.microsim import layout as M
from tractive.microsim.build import Arrays
from tractive.microsim.model import Scenario
from tractive.physics import records as K
from tractive.physics.energy import J_PER_KWH, EnergyLedger

DETECTOR_COLUMNS = (
    "detector_position_m",
    "interval_start_s",
    "count",
    "flow_veh_per_h",
    "time_mean_speed_kmh",
    "occupancy",
)
SECTION_COLUMNS = (
    "section_start_m",
    "section_end_m",
    "interval_start_s",
    "density_veh_per_km",
    "flow_veh_per_h",
    "space_mean_speed_kmh",
)
QUEUE_COLUMNS = ("light_position_m", "interval_start_s", "max_queue_veh")


@dataclass(frozen=True, eq=False)
class SimResult:
    """Result of :func:`~tractive.microsim.runner.run`: tables in SI with unit suffixes (see
    :meth:`to_pandas`); ``collisions`` is the number of vehicles whose gap to their leader was
    ever negative; ``wall_time`` the time of the stepping loop, s (without compiling the kernel
    on a first run and without building the tables)."""

    scenario: Scenario
    vehicles: pd.DataFrame
    detectors: pd.DataFrame
    sections: pd.DataFrame
    queues: pd.DataFrame
    trajectories: pd.DataFrame | None
    collisions: int
    steps: int
    wall_time: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def status(self) -> str:
        """``ok``; ``collisions`` when a vehicle's gap to its leader was ever negative (the
        run's figures are then not those of its laws: e.g. a law with failure_deceleration aF
        below emergency_deceleration aE is safe only against leaders braking within aF,
        docs/microsim.md); ``no-vehicles`` when no vehicle entered the line."""
        if self.collisions > 0:
            return "collisions"
        return "ok" if len(self.vehicles) else "no-vehicles"

    def status_line(self) -> str:
        """One line saying why the status is not ``ok`` ('' when it is)."""
        if self.status == "collisions":
            gap = float(self.vehicles["min_gap_m"].min())
            return (f"{self.collisions} vehicles came closer to their leader than 0 m (smallest "
                    f"gap {gap:.3g} m): a law safe only against a leader braking within its "
                    "failure_deceleration, or a margin of 0 (docs/microsim.md)")  # fmt: skip
        if self.status == "no-vehicles":
            return "no vehicle entered the line within the duration (see [demand])"
        return ""

    def to_pandas(self, table: str = "vehicles") -> pd.DataFrame:
        """One of the tables: ``vehicles``, ``detectors``, ``sections``, ``queues``,
        ``trajectories``."""
        if table == "trajectories":
            if self.trajectories is None:
                raise ParameterError("trajectories", "run the scenario with trajectories = true")
            return self.trajectories
        if table not in ("vehicles", "detectors", "sections", "queues"):
            raise ParameterError(
                "table", "must be vehicles, detectors, sections, queues or trajectories"
            )
        frame: pd.DataFrame = getattr(self, table)
        return frame

    def summary(self) -> dict[str, Any]:
        """Counts, mean travel time, flows at the detectors, energies and the balance check."""
        v = self.vehicles
        done = v[v["exit_time_s"].notna()]
        out: dict[str, Any] = {
            "scenario": self.scenario.name,
            "status": self.status,
            "vehicles_entered": len(v),
            "vehicles_exited": len(done),
            "steps": self.steps,
            "collisions": self.collisions,
            "min_gap_m": float(v["min_gap_m"].min()) if len(v) else float("nan"),
            "mean_travel_time_s": float(done["travel_time_s"].mean()) if len(done) else None,
            "traction_energy_kwh": float(v["traction_energy_kwh"].sum()),
            "tank_energy_kwh": float(v["tank_energy_kwh"].sum())
            if "tank_energy_kwh" in v
            else None,
            "max_relative_balance_residual": float(v["relative_balance_residual"].max())
            if len(v)
            else 0.0,
            "wall_time_s": self.wall_time,
            "vehicle_updates_per_s": self.extra.get("updates", 0) / max(self.wall_time, 1e-12),
        }
        if len(self.detectors):
            # vehicles over the whole duration (a mean of the intervals' flows would weigh a
            # short last interval as a whole one)
            dur = self.scenario.duration
            g = self.detectors.groupby("detector_position_m")["count"].sum() / dur * 3600.0
            out["detector_flows"] = [
                {"position_m": float(k), "mean_flow_veh_per_h": float(x)} for k, x in g.items()
            ]
        return out

    def write(self, directory: str, trajectory_format: str = "parquet") -> list[str]:
        """Write the tables (CSV and Parquet) and the trajectories (Parquet, or CSV with
        ``trajectory_format="csv"``, or both with ``"both"``); returns the paths."""
        if trajectory_format not in ("parquet", "csv", "both"):
            raise ParameterError(
                "trajectory_format", f"must be parquet, csv or both (got {trajectory_format!r})"
            )
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        paths = []
        for name in ("vehicles", "detectors", "sections", "queues", "trajectories"):
            df = getattr(self, name)
            if df is None or len(df) == 0:
                continue
            exts: tuple[str, ...] = ("csv", "parquet")
            if name == "trajectories" and trajectory_format != "both":
                exts = (trajectory_format,)
            for ext in exts:
                p = d / f"{name}.{ext}"
                if ext == "csv":
                    df.to_csv(p, index=False)
                else:
                    df.to_parquet(p, index=False)
                paths.append(str(p))
        return paths


def _warn_unserved(sc: Scenario, a: Arrays, n_in: int) -> None:
    """Warn when vehicles of a flow or a timetable were due within the duration but could not
    enter (the line full at its entry: demand above capacity); they were dropped without a
    word, and their waiting is in no travel time."""
    if sc.demand.kind not in ("flow", "timetable"):
        return
    late = int(np.count_nonzero(a.entry_time[n_in:] < sc.duration - sc.dt))
    if late:
        import warnings

        from tractive.errors import ScenarioWarning

        warnings.warn(
            f"demand: {late} of the {n_in + late} vehicles due within the duration could not "
            "enter (the line was full at its entry: demand above its capacity); they are not "
            "in the tables, and no travel time holds their wait",
            ScenarioWarning,
            stacklevel=3,
        )


def make_result(sc: Scenario, a: Arrays, wall: float) -> SimResult:
    """The result of the run of ``sc`` whose final state is in ``a``; ``wall``: the time of the
    stepping loop, s."""
    run = a.state[()]
    n_in = int(run["next"])
    _check_final_gaps(sc, a)
    _warn_unserved(sc, a, n_in)
    starts = np.arange(a.det.queues.shape[1]) * sc.interval
    trajectories = None
    if sc.trajectories:
        trajectories = _trajectory_table(a.traj[: int(run["traj_rows"])])
    return SimResult(
        scenario=sc,
        vehicles=_vehicle_table(sc, a, n_in),
        detectors=_detector_table(sc, a.det, starts),
        sections=_section_table(sc, a.det, starts),
        queues=_queue_table(sc, a.det.queues, starts),
        trajectories=trajectories,
        collisions=int(np.count_nonzero(a.min_gap[:n_in] < -1e-9)),
        steps=a.nsteps,
        wall_time=wall,
        extra={"updates": float(run["updates"]), "entry_time": a.entry_time},
    )


def _check_final_gaps(sc: Scenario, a: Arrays) -> None:
    """The kernel checks gaps at the start of each step: check the final state as well (into
    the smallest gap of each follower)."""
    first, last = int(a.state["first"]), int(a.state["last"])
    if last - first <= 1:
        return
    xa = a.X[M.X_X, first:last]
    tails = xa - np.array([c.vehicle.vehicle_length for c in sc.classes])[a.cls[first:last]]
    gaps = tails[:-1] - xa[1:]
    if sc.ring:
        gaps = np.append(gaps, tails[-1] + sc.route.length - xa[0])
        followers = np.append(np.arange(first + 1, last), first)
    else:
        followers = np.arange(first + 1, last)
    np.minimum.at(a.min_gap, followers, gaps)


def full_ledger(works: np.ndarray) -> np.ndarray:
    """:data:`~tractive.physics.records.LEDGER` records of the kernel's
    :data:`~tractive.microsim.layout.MLEDGER` works (the other fields zero)."""
    led = np.zeros(works.shape, dtype=K.LEDGER)
    for name in works.dtype.names or ():
        led[name] = works[name]
    return led


def _energies(sc: Scenario, a: Arrays, n_in: int) -> tuple[EnergyLedger, np.ndarray]:
    """The energy ledger of the ``n_in`` vehicles that entered (the derived entries
    regenerated = ηrec × electric braking and auxiliary = Paux × time are filled in here; ΔWK
    from the entry speed to the current or exit speed) and their tank energies, J."""
    from tractive.drive.result import chain_for

    veh, cls, s, x = a.fleet.vehicles, a.cls[:n_in], a.vstate[:n_in], a.X[:, :n_in]
    led = full_ledger(a.ledger[:n_in])
    mine = veh[cls]  # the VEHICLE record of each vehicle's class
    if sc.demand.kind == "platoon":
        v_in = np.full(n_in, sc.demand.initial_speed)
    else:
        entry = a.fleet.laws["entry_speed"][cls]
        v_in = np.minimum(np.minimum(entry, mine["vl"]), sc.route.speed_limits[0])
    t_end = np.where(np.isnan(s["t_out"]), float(a.state["now"]), s["t_out"])
    led["regen"] = mine["eta_rec"] * led["ebrake"]
    led["aux"] = mine["paux"] * (t_end - s["t_in"])
    lg = EnergyLedger.from_kernel(
        K.as_floats(led, K.NLEDGER), mine["me"], mine["mtot"], v_in, x[M.X_V]
    )
    tank = np.zeros(n_in)
    for k, c in enumerate(sc.classes):
        m = cls == k
        chain = chain_for(c.vehicle)
        tank[m] = chain.tank_energy(led["motor"][m], led["aux"][m], led["regen"][m])
    return lg, tank


def _vehicle_table(sc: Scenario, a: Arrays, n_in: int) -> pd.DataFrame:
    """One row per vehicle that entered: class, times, final state, smallest gap, stop error,
    energies."""
    s, x, min_gap = a.vstate[:n_in], a.X[:, :n_in], a.min_gap[:n_in]
    # the class column as a categorical (one byte per vehicle instead of a string each)
    class_col = pd.Categorical.from_codes(a.cls[:n_in], categories=[c.name for c in sc.classes])
    lg, tank = _energies(sc, a, n_in)
    # the float columns are written into one block that the frame uses without a copy (the
    # peak memory stays near the state plus the table)
    kwh = 1.0 / J_PER_KWH
    float_cols: dict[str, Callable[[], Any]] = {
        "entry_time_s": lambda: s["t_in"],
        "exit_time_s": lambda: s["t_out"],
        "travel_time_s": lambda: s["t_out"] - s["t_in"],
        "position_m": lambda: x[M.X_X],
        "speed_mps": lambda: x[M.X_V],
        # a rounding below 0 (-3.6e-15 at a zero gap) is 0: only a gap < -1e-9 is a collision
        "min_gap_m": lambda: np.where(
            np.isinf(min_gap), np.nan, np.where((min_gap < 0) & (min_gap >= -1e-9), 0.0, min_gap)
        ),
        "max_stop_error_m": lambda: s["stop_error"],
        "tank_energy_kwh": lambda: tank * kwh,
    }
    for name, col in lg.columns().items():
        float_cols[name] = functools.partial(np.asarray, col)
    block = np.empty((len(float_cols), n_in))
    for k, fill in enumerate(float_cols.values()):
        block[k] = fill()
    vehicles = pd.DataFrame(block.T, columns=list(float_cols), copy=False)
    vehicles.insert(0, "class", class_col)
    vehicles.insert(0, "vehicle", np.arange(n_in))
    return vehicles


def _concat(frames: list[pd.DataFrame], columns: tuple[str, ...]) -> pd.DataFrame:
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=list(columns))


def _interval_lengths(sc: Scenario, starts: np.ndarray) -> np.ndarray:
    """The simulated length of each counting interval, s: ``interval``, and what is left of
    the duration for the last one (a 30 s remainder of a 60 s interval was divided by 60 s:
    half the flow; an interval longer than the run, by the whole interval)."""
    return np.minimum(sc.interval, sc.duration - starts)


def _detector_table(sc: Scenario, det: M.Detectors, starts: np.ndarray) -> pd.DataFrame:
    """Point detectors per interval: count, flow, time-mean speed, occupancy."""
    det_pos, counts = det.points["pos"], det.counts
    interval = _interval_lengths(sc, starts)
    rows = []
    for d in range(det_pos.size):
        cnt = counts["count"][d]
        with np.errstate(invalid="ignore", divide="ignore"):
            rows.append(
                pd.DataFrame(
                    {
                        "detector_position_m": det_pos[d],
                        "interval_start_s": starts,
                        "count": cnt.astype(int),
                        "flow_veh_per_h": cnt / interval * 3600.0,
                        "time_mean_speed_kmh": np.where(
                            cnt > 0, counts["speed"][d] / cnt * 3.6, np.nan
                        ),
                        "occupancy": counts["occupancy"][d] / interval,
                    }
                )
            )
    return _concat(rows, DETECTOR_COLUMNS)


def _section_table(sc: Scenario, det: M.Detectors, starts: np.ndarray) -> pd.DataFrame:
    """Sections per interval (Edie): density, flow and space-mean speed."""
    sec_ttd, sec_tts = det.travel["dist"], det.travel["time"]
    srows = []
    for q in range(det.sections.shape[0]):
        a, b = float(det.sections[q]["start"]), float(det.sections[q]["end"])
        area = (b - a) * _interval_lengths(sc, starts)
        with np.errstate(invalid="ignore", divide="ignore"):
            srows.append(
                pd.DataFrame(
                    {
                        "section_start_m": a,
                        "section_end_m": b,
                        "interval_start_s": starts,
                        "density_veh_per_km": sec_tts[q] / area * 1000.0,
                        "flow_veh_per_h": sec_ttd[q] / area * 3600.0,
                        "space_mean_speed_kmh": np.where(
                            sec_tts[q] > 0, sec_ttd[q] / sec_tts[q] * 3.6, np.nan
                        ),
                    }
                )
            )
    return _concat(srows, SECTION_COLUMNS)


def _queue_table(sc: Scenario, queue_max: np.ndarray, starts: np.ndarray) -> pd.DataFrame:
    """The longest queue behind each light per interval, vehicles."""
    qrows = [
        pd.DataFrame(
            {
                "light_position_m": sc.lights[k].position,
                "interval_start_s": starts,
                "max_queue_veh": queue_max[k].astype(int),
            }
        )
        for k in range(queue_max.shape[0])
    ]
    return _concat(qrows, QUEUE_COLUMNS)


def _trajectory_table(tr: np.ndarray) -> pd.DataFrame:
    """The trajectory samples (SAMPLE records) as a frame."""
    return pd.DataFrame(
        {
            "time_s": tr["t"],
            "vehicle": tr["vehicle"].astype(int),
            "position_m": tr["x"],
            "speed_mps": tr["v"],
            "acceleration_mps2": tr["a"],
        }
    )
