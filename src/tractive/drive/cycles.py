"""Prescribed speed traces (drive cycles) v(t) with optional grade.

Built in: the US EPA cycles UDDS (FTP-72), HWFET and US06 (public domain) and WLTC class 3b
(UN GTR No. 15), sampled at 1 s, in ``tractive/data/cycles/``. CSV columns: ``time_s,
speed_mps`` and optionally ``grade``. The phases of the test (WLTC low/medium/high/extra-high,
the UDDS transient and stabilized bags) are data too: ``tractive/data/cycles/phases.toml``.
"""

from __future__ import annotations

import csv
import io
import tomllib
import warnings
import weakref
from dataclasses import dataclass, replace
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from tractive._checks import check_grade, check_name
from tractive.drive.route_csv import MAX_SPEED
from tractive.errors import ParameterError, RoundedInputWarning, did_you_mean
from tractive.io import files as _files
from tractive.io.files import read_text
from tractive.units import parse_quantity

CSV_COLUMNS = ("time_s", "speed_mps", "grade")
"""Columns of a cycle CSV (``grade`` optional, tan α; limits:
``tractive._checks.MAX_GRADE``)."""


class CyclePhase(NamedTuple):
    """A phase of a test cycle (e.g. WLTC ``low``): name, start and end, s from the trace's
    start."""

    name: str
    start: float
    end: float


MAX_TRACE_SPEED = MAX_SPEED
"""Fastest trace speed, m/s (540 km/h): the highest speed limit of routes."""


@dataclass(frozen=True, eq=False)
class DriveCycle:
    """A speed trace: times (s, increasing), speeds (m/s, >= 0) and grades (tan α) per sample.

    ``phases``: the phases of the test, contiguous from 0 to :attr:`duration` (empty for a
    cycle without phases)."""

    time: np.ndarray
    speed: np.ndarray
    grade: np.ndarray
    name: str = "cycle"
    where: str | None = None
    phases: tuple[CyclePhase, ...] = ()

    def __post_init__(self) -> None:
        w = self.where
        object.__setattr__(self, "name", check_name(self.name, where=w))
        for attr in ("time", "speed", "grade"):
            a = np.array(getattr(self, attr), dtype=float).reshape(-1)
            a.setflags(write=False)
            object.__setattr__(self, attr, a)
        if self.grade.size == 0:
            object.__setattr__(self, "grade", np.zeros_like(self.time))
        n = self.time.size
        if n < 2:
            raise ParameterError("time_s", "a cycle needs at least 2 samples", w)
        if self.speed.size != n or self.grade.size != n:
            raise ParameterError("speed_mps", "time, speed and grade need the same length", w)
        if not np.all(np.isfinite(self.time)) or np.any(np.diff(self.time) <= 0):
            raise ParameterError("time_s", "times must be finite and increasing", w)
        if not np.all(np.isfinite(self.speed)) or np.any(self.speed < 0):
            raise ParameterError("speed_mps", "speeds must be finite and >= 0 m/s", w)
        if np.any(self.speed > MAX_TRACE_SPEED):  # a unit slip (km/h in the m/s column)
            i = int(np.argmax(self.speed > MAX_TRACE_SPEED))
            slip = ": km/h in the m/s column?" if self.speed[i] <= MAX_TRACE_SPEED * 3.6 else ""
            raise ParameterError(
                f"speed_mps[{i}]",
                f"must be <= {MAX_TRACE_SPEED:g} m/s = {MAX_TRACE_SPEED * 3.6:g} km/h (got "
                f"{self.speed[i]:g} m/s{slip})",
                w,
            )
        check_grade(self.grade, "grade", w)
        object.__setattr__(self, "phases", _checked_phases(self.phases, self.duration, w))

    @property
    def duration(self) -> float:
        """Duration, s."""
        return float(self.time[-1] - self.time[0])

    @property
    def distance(self) -> float:
        """Distance of the trace (trapezoidal integral of speed), m."""
        return float(np.trapezoid(self.speed, self.time))

    @classmethod
    def from_csv(cls, path: str | Path, name: str | None = None) -> DriveCycle:
        """Load a cycle from CSV with columns ``time_s, speed_mps[, grade]``.

        Cells are numbers (``grade`` may also be ``"5 %"``); errors name the file, the line
        and the column.
        """
        p = Path(path)
        text = read_text(p, "cycle")
        return cls.from_csv_text(text, name=name or p.stem, where=str(p))

    @classmethod
    def from_csv_text(cls, text: str, name: str = "cycle", where: str | None = None) -> DriveCycle:
        """Parse cycle CSV text (see :meth:`from_csv`)."""
        w = where or "csv"
        try:
            rows = [(i, r) for i, r in enumerate(csv.reader(io.StringIO(text)), start=1)]
        except csv.Error as exc:
            raise ParameterError("cycle", f"invalid CSV: {exc}", w) from None
        rows = [(i, r) for i, r in rows if any(c.strip() for c in r)]
        if not rows:
            raise ParameterError(
                "time_s", "empty CSV; needs the columns time_s, speed_mps[, grade]", w
            )
        (hline, header), body = rows[0], rows[1:]  # header: first non-blank row
        for i, cells in body:
            if len(cells) != len(header):
                raise ParameterError(
                    "row", f"{len(cells)} cells but {len(header)} columns", f"{w}, line {i}"
                )
        df = pd.DataFrame([cells for _, cells in body], columns=header, dtype=object)
        return cls.from_frame(df, name=name, where=where, lines=[hline] + [i for i, _ in body])

    @classmethod
    def from_frame(
        cls,
        df: pd.DataFrame,
        name: str = "cycle",
        where: str | None = None,
        lines: list[int] | None = None,
    ) -> Any:
        """Build from a DataFrame with columns ``time_s, speed_mps[, grade]``.

        Cells may be numbers or text (as read from CSV). ``lines`` are the line numbers of
        the header and of each row in ``where`` (default: 1, 2, 3, ...).
        """
        w = where or "table"
        lines = lines if lines is not None else list(range(1, len(df) + 2))
        wh, rows = f"{w}, line {lines[0]}", lines[1:]
        cols = [str(c).strip() for c in df.columns]
        df = df.set_axis(cols, axis=1)
        for col in ("time_s", "speed_mps"):
            if col not in cols:
                raise ParameterError(col, "missing column (need time_s, speed_mps[, grade])", wh)
        for col in cols:
            if col not in CSV_COLUMNS:
                raise ParameterError(
                    col or "(blank)", f"unknown CSV column; {did_you_mean(col, CSV_COLUMNS)}", wh
                )
        if len(set(cols)) != len(cols):
            raise ParameterError("columns", f"a column is given twice ({cols})", wh)
        units = {"time_s": "s", "speed_mps": "m/s", "grade": "dimensionless"}
        arrays = {c: _column(df[c], c, units[c], w, rows) for c in units if c in cols}
        t, v = arrays["time_s"], arrays["speed_mps"]
        back = np.flatnonzero(np.diff(t) <= 0)
        if back.size:
            i = int(back[0]) + 1
            raise ParameterError(
                "time_s",
                f"times must be finite and increasing (got {t[i]} after {t[i - 1]})",
                f"{w}, line {rows[i]}",
            )
        neg = np.flatnonzero(v < 0)
        if neg.size:
            i = int(neg[0])
            raise ParameterError(
                "speed_mps", f"must be >= 0 m/s (got {v[i]})", f"{w}, line {rows[i]}"
            )
        for i, g in enumerate(arrays.get("grade", ())):
            check_grade(g, "grade", f"{w}, line {rows[i]}")
        return cls(
            time=arrays["time_s"],
            speed=arrays["speed_mps"],
            grade=arrays.get("grade", np.zeros(len(df))),
            name=name,
            where=where,
        )


def _column(series: pd.Series, col: str, unit: str, where: str, lines: list[int]) -> np.ndarray:
    """A column as finite floats; the first bad cell is reported with its line."""
    out = np.empty(len(series))
    for i, cell in enumerate(series.tolist()):
        wl = f"{where}, line {lines[i]}"
        if isinstance(cell, str):
            cell = cell.strip()
            if not cell:
                raise ParameterError(col, "empty cell (a number is needed)", wl)
            try:
                x = float(cell)
            except ValueError:
                x = parse_quantity(cell, unit, col, wl) if col == "grade" else _bad(cell, col, wl)
        else:
            x = parse_quantity(cell, unit, col, wl)
        if not np.isfinite(x):
            raise ParameterError(col, f"must be finite (got {cell!r})", wl)
        out[i] = x
    return out


def _bad(cell: str, col: str, where: str) -> float:
    raise ParameterError(col, f"cannot read {cell!r} as a number", where)


def _checked_phases(phases: Any, duration: float, where: str | None) -> tuple[CyclePhase, ...]:
    """Phases as :class:`CyclePhase`, checked: contiguous, increasing, from 0 to ``duration``."""
    out = tuple(CyclePhase(str(n), float(a), float(b)) for n, a, b in phases)
    if not out:
        return out
    bounds = [out[0].start] + [p.end for p in out]
    gaps = any(p.start != q.end for p, q in zip(out[1:], out[:-1], strict=True))
    if gaps or bounds[0] != 0.0 or np.any(np.diff(bounds) <= 0) or bounds[-1] != duration:
        raise ParameterError(
            "phases",
            f"phases must be contiguous and increasing from 0 to the duration {duration:g} s "
            f"(got {bounds})",
            where,
        )
    return out


@cache
def _phase_data() -> dict[str, Any]:
    root = resources.files("tractive") / "data" / "cycles"
    return tomllib.loads((root / "phases.toml").read_text(encoding="utf-8"))


def preset_phases(name: str) -> tuple[CyclePhase, ...]:
    """The phases of a built-in cycle from ``tractive/data/cycles/phases.toml`` (empty when it
    has none)."""
    spec = _phase_data().get(name)
    if spec is None:
        return ()
    b = [float(x) for x in spec["bounds_s"]]
    return tuple(CyclePhase(n, b[i], b[i + 1]) for i, n in enumerate(spec["names"]))


def cycle_names() -> list[str]:
    """Names of the built-in drive cycles (``tractive/data/cycles``)."""
    return _files.preset_names("cycles", ".csv")


@cache
def cycle_preset(name: str) -> DriveCycle:
    """A built-in drive cycle (``udds``, ``hwfet``, ``us06``, ``wltc``) with its phases
    (:func:`preset_phases`)."""
    key, text = _files.preset_text("cycle", "cycles", name, ".csv")
    cyc = DriveCycle.from_csv_text(text, name=key, where=f"cycle preset {key}")
    return replace(cyc, phases=preset_phases(key))


def load_cycle(spec: str | Path | DriveCycle) -> DriveCycle:
    """A cycle from a preset name, a CSV path, or a :class:`DriveCycle`."""
    cycle: DriveCycle = _files.load_spec(
        spec,
        DriveCycle,
        cycle_preset,
        {".csv": DriveCycle.from_csv},
        DriveCycle.from_csv,
        field="cycle",
    )
    return cycle


_SPACING: weakref.WeakKeyDictionary[DriveCycle, float] = weakref.WeakKeyDictionary()


def warn_coarse_step(cycle: DriveCycle, dt: float) -> None:
    """Warn (:class:`~tractive.errors.RoundedInputWarning`) when the time step ``dt`` (s) is
    coarser than the cycle's samples: the trace is then followed at every dt only, and the
    distance and energies are not the test's (WLTC at dt 10 s: traction −7 %, status ok)."""
    spacing = _SPACING.get(cycle)
    if spacing is None:  # (the trace is frozen: its smallest spacing once)
        spacing = _SPACING[cycle] = float(np.min(np.diff(cycle.time)))
    if dt > spacing * (1.0 + 1e-9):
        warnings.warn(
            f"dt: {dt:g} s is coarser than the samples of cycle {cycle.name} ({spacing:g} s): "
            f"the trace is followed at every {dt:g} s only, its distance and energies are not "
            f"the cycle's; use dt <= {spacing:g} s",
            RoundedInputWarning,
            stacklevel=3,
        )
