"""The tables of a GTFS feed (a zip file or a folder), read with pandas, and GTFS times.

pandas reads the feed's CSV tables directly (every column as text, so that ids such as ``007``
keep their zeros): the import needs five tables and a handful of columns, and a GTFS reader
library (gtfs-kit, partridge) would add a dependency for the same ``read_csv`` calls plus
validation rules of its own that would decide which trips survive. The problems found here
(missing files, missing columns, malformed times) are one line each, collected in a list.
"""

from __future__ import annotations

import io
import re
import zipfile
from pathlib import Path, PurePosixPath

import numpy as np
import pandas as pd

from tractive.errors import ParameterError

REQUIRED: dict[str, tuple[str, ...]] = {
    "routes": ("route_id", "route_type"),
    "trips": ("route_id", "service_id", "trip_id"),
    "stop_times": ("trip_id", "arrival_time", "departure_time", "stop_id", "stop_sequence"),
    "stops": ("stop_id", "stop_lat", "stop_lon"),
    "shapes": ("shape_id", "shape_pt_lat", "shape_pt_lon", "shape_pt_sequence"),
}
"""The tables the import reads and their required columns (GTFS Schedule reference)."""
OPTIONAL = ("calendar", "calendar_dates", "agency", "frequencies")
"""The tables read when the feed has them (their columns are checked where they are used)."""

_TIME = re.compile(r"^\s*(\d{1,3}):([0-5]\d):([0-5]\d)\s*$")


def parse_times(values: pd.Series) -> tuple[np.ndarray, np.ndarray]:
    """GTFS times ``H:MM:SS`` as seconds after noon minus 12 h of the service day (s).

    Hours past 23 are valid (a trip that runs after midnight of its service day: ``25:10:00``
    is 1:10 the next morning, GTFS Schedule reference, "Time" field type). Returns the seconds
    (NaN where the cell is empty) and a mask of cells that are not empty and not a time.
    """
    text = values.fillna("").astype(str).str.strip()
    parts = text.str.extract(_TIME)
    ok = parts[0].notna().to_numpy()
    empty = (text == "").to_numpy()
    sec = np.full(len(text), np.nan)
    if ok.any():
        p = parts[ok].astype(int).to_numpy()
        sec[ok] = p[:, 0] * 3600.0 + p[:, 1] * 60.0 + p[:, 2]
    return sec, ~ok & ~empty


def format_time(seconds: float) -> str:
    """A time of the service day (s) as GTFS writes it, ``HH:MM:SS`` (hours past 23 kept:
    ``25:10:00``); the inverse of :func:`parse_times` for whole seconds."""
    s = int(round(seconds))
    return f"{s // 3600:02d}:{s % 3600 // 60:02d}:{s % 60:02d}"


class FeedTables:
    """The tables of one feed as text DataFrames, and the problems found reading them."""

    def __init__(self, source: str | Path) -> None:
        self.source = Path(source)
        self.problems: list[str] = []
        self.tables: dict[str, pd.DataFrame] = {}
        raw = _read_raw(self.source, self.problems)
        for name in (*REQUIRED, *OPTIONAL):
            if name not in raw:
                if name in REQUIRED:
                    self.problems.append(f"{name}.txt: missing")
                continue
            try:
                df = pd.read_csv(
                    io.BytesIO(raw[name]), dtype=str, keep_default_na=False, encoding="utf-8-sig"
                )
            except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError) as exc:
                msg = " ".join(str(exc).split())
                self.problems.append(f"{name}.txt: cannot be read as CSV ({msg})")
                continue
            df.columns = [c.strip() for c in df.columns]
            missing = [c for c in REQUIRED.get(name, ()) if c not in df.columns]
            if missing:
                self.problems.append(
                    f"{name}.txt: required column{'s' if len(missing) > 1 else ''} "
                    f"{', '.join(missing)} missing; the table is ignored"
                )
                continue
            self.tables[name] = df.apply(lambda c: c.str.strip())

    def get(self, name: str) -> pd.DataFrame | None:
        """A table, or None when the feed lacks it (or it could not be used)."""
        return self.tables.get(name)


def _read_raw(source: Path, problems: list[str]) -> dict[str, bytes]:
    """The ``*.txt`` files of a feed, by table name. A zip may hold them in a folder; when
    several folders hold tables (a feed at the root and an old copy in a subfolder), the one
    with the most required tables is read, the shallowest of those (the root first), and each
    folder left out is a line of ``problems``."""
    if not source.exists():
        raise ParameterError("feed", f"no such file or folder: {source}")
    if source.is_dir():
        return {p.stem: p.read_bytes() for p in source.glob("*.txt")}
    try:
        with zipfile.ZipFile(source) as z:
            folders: dict[PurePosixPath, list[zipfile.ZipInfo]] = {}
            for info in z.infolist():
                path = PurePosixPath(info.filename)
                if path.suffix == ".txt" and "__MACOSX" not in path.parts:
                    folders.setdefault(path.parent, []).append(info)
            chosen = _feed_folder(folders)
            for other in folders:
                if other != chosen and _tables_in(folders[other]):
                    where = "the zip's root" if chosen == PurePosixPath(".") else f"{chosen}/"
                    problems.append(f"{source.name}: the tables in folder {other}/ are ignored "
                                    f"(another copy of the feed?); {where} is read")  # fmt: skip
            out: dict[str, bytes] = {}
            for info in folders.get(chosen, []) if chosen is not None else []:
                out.setdefault(PurePosixPath(info.filename).stem, z.read(info))
            return out
    except zipfile.BadZipFile:
        raise ParameterError("feed", f"{source} is neither a folder nor a zip file") from None


def _tables_in(infos: list[zipfile.ZipInfo]) -> set[str]:
    """The table names (``trips``, ``calendar``, ...) among files of a zip."""
    names = {PurePosixPath(i.filename).stem for i in infos}
    return names & {*REQUIRED, *OPTIONAL}


def _feed_folder(folders: dict[PurePosixPath, list[zipfile.ZipInfo]]) -> PurePosixPath | None:
    """The folder of a zip that holds the feed: the most required tables, then the shallowest
    (the root before a subfolder), then the first in the zip; None for a zip without tables."""
    ranked = [
        (-len(_tables_in(infos) & set(REQUIRED)), len(folder.parts), k, folder)
        for k, (folder, infos) in enumerate(folders.items())
        if _tables_in(infos)
    ]
    return min(ranked)[3] if ranked else None


def listed(ids: pd.Series | list[str], limit: int = 3) -> str:
    """``"a, b, c and 4 more"``: a short list of ids for a problem line."""
    uniq = list(dict.fromkeys(str(i) for i in ids))
    head = ", ".join(uniq[:limit])
    return head if len(uniq) <= limit else f"{head} and {len(uniq) - limit} more"
