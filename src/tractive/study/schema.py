"""Study files (TOML): the feed or routes, the vehicles, the conditions and the design.

```toml
name = "cairns-winter"
vehicles = ["electric-bus"]
dt = "0.5 s"
chunk_size = 2000                 # simulations per chunk (one Parquet part each)

[feed]                            # or: routes = ["demo-urban", "my-line.toml"]
path = "cairns.zip"               # relative to the study file
service_ids = []                  # all services if empty
service_date = 2014-06-03         # optional: the trips that run that day (calendar.txt)
route_ids = []                    # all routes if empty
elevation = "elevation.csv"       # optional (tractive.gtfs.read_elevation)
dem = "dem.tif"                   # optional DEM raster for shapes without a CSV profile

[design]
kind = "grid"                     # or "monte-carlo" with samples and seed
[conditions]
passengers = [10, 40, 70]         # grid: values; monte-carlo: {low = 10, high = 70}
temperature = [-10, 20]           # °C; auxiliary power from [[auxiliary]]
aggressiveness = [0.5, 1.0]
[[auxiliary]]                     # auxiliary power by temperature (linear between points)
temperature = -10
power = "24 kW"
```

Every table is a frozen pydantic model with unknown keys refused ("did you mean ...?").
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BeforeValidator,
    Field,
    StrictInt,
    StrictStr,
    field_validator,
    model_validator,
)

from tractive._model import FileTable, FiniteNumber, quantity, validate
from tractive.io.files import read_toml

Number = FiniteNumber | StrictInt
"""A finite number (NaN and inf are refused: a condition of NaN passengers was a traceback)."""


class Uniform(FileTable):
    """A uniform range of a Monte Carlo design, low <= high."""

    low: Number
    high: Number

    @model_validator(mode="after")
    def _ordered(self) -> Uniform:
        if self.low > self.high:
            raise ValueError(f"high: must be >= low (got low {self.low:g}, high {self.high:g})")
        return self


Condition = Annotated[list[Number], Field(min_length=1)] | Uniform | None


def _a_date(value: Any) -> dt.date | None:
    """A TOML date or a text ``YYYY-MM-DD`` as a date (before the strict date check)."""
    from tractive.errors import ParameterError
    from tractive.gtfs.calendar import service_date

    if value is None:
        return None
    try:
        return service_date(value)
    except ParameterError as exc:
        raise ValueError(exc.message) from None


class FeedSection(FileTable):
    path: StrictStr
    service_ids: list[StrictStr] = Field(default_factory=list)
    service_date: Annotated[dt.date | None, BeforeValidator(_a_date)] = None
    route_ids: list[StrictStr] = Field(default_factory=list)
    elevation: StrictStr | None = None
    dem: StrictStr | None = None
    max_trips: StrictInt | None = Field(default=None, ge=1)


class DesignSection(FileTable):
    kind: Literal["grid", "monte-carlo"] = "grid"
    samples: StrictInt | None = Field(default=None, ge=1, le=10_000_000)
    seed: StrictInt = Field(default=0, ge=0, lt=2**63)


class ConditionsSection(FileTable):
    passengers: Condition = None
    temperature: Condition = None
    auxiliary_power: list[quantity("W")] | Uniform | None = None  # type: ignore[valid-type]
    aggressiveness: Condition = None


class AuxiliaryPoint(FileTable):
    temperature: Number
    power: quantity("W")  # type: ignore[valid-type]


class StudyFile(FileTable):
    name: StrictStr = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    vehicles: list[StrictStr] = Field(min_length=1)
    feed: FeedSection | None = None
    routes: list[StrictStr] | None = None
    dt: quantity("s") = 0.1  # type: ignore[valid-type]
    chunk_size: StrictInt = Field(default=2000, ge=1, le=1_000_000)
    design: DesignSection = DesignSection()
    conditions: ConditionsSection = ConditionsSection()
    auxiliary: list[AuxiliaryPoint] | None = None

    @field_validator("vehicles")
    @classmethod
    def _unique(cls, names: list[str]) -> list[str]:
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:  # each would run every trip again and count it twice in the totals
            raise ValueError(f"each vehicle once (given twice: {', '.join(twice)})")
        return names


def read_study(path: str | Path) -> tuple[StudyFile, Path]:
    """The validated study file and its folder (paths in it are relative to the folder)."""
    data, text = read_toml(path, "study")
    study = validate(StudyFile, data, str(path), text)
    return study, Path(path).resolve().parent


def study_dict(data: dict[str, Any], where: str = "study") -> StudyFile:
    """A study from a parsed dict (tests, Python use)."""
    return validate(StudyFile, data, where)
