"""One row of the US EPA "Test Car List" (Data on Cars Used for Testing Fuel Economy, e.g.
``22-tstcar.csv``, EPA's column names) or of the compact validation table of battery-electric
test cars (``epa_bev_testcar.csv``: ``make``, ``model``, ``etw_lb``, ``a_lbf``, ...) into a
:class:`~tractive.physics.vehicle.Vehicle`; the mapping of every column is in docs/importers.md.

A row is chosen by its 0-based data row number or by a query ``"make=Tesla,model=Model 3 Long
Range AWD"`` (keys: the short names of :data:`QUERY_KEYS` or any column name; values match
whole, ignoring case and repeated spaces). EPA lists one car once per test procedure with the
same coefficients: several matching rows that give the same vehicle are one match; rows that
give different vehicles are an error that lists them.
"""

from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path
from typing import Any

from tractive.errors import ParameterError, did_you_mean
from tractive.io.files import read_text
from tractive.io.importers.base import BATTERY_CHAIN, Builder, ImportReport
from tractive.io.importers.powertrain import default_powertrain

LB = 0.45359237
"""kg per avoirdupois pound (exact)."""

MIN_ETW_LB = 1000.0
"""lb: the lightest equivalent test weight class of the EPA's dynamometer tests (40 CFR
1066.805, Table 1: loaded vehicle weight up to 1062 lb); a lighter row is a data error (at a few
pounds the wheels' inertia alone would exceed the test mass)."""

# short name -> (column of EPA's Test Car List, column of the compact validation table)
COLUMNS: dict[str, tuple[str, str | None]] = {
    "make": ("Represented Test Veh Make", "make"),
    "model": ("Represented Test Veh Model", "model"),
    "year": ("Model Year", None),
    "etw": ("Equivalent Test Weight (lbs.)", "etw_lb"),
    "a": ("Target Coef A (lbf)", "a_lbf"),
    "b": ("Target Coef B (lbf/mph)", "b_lbf_per_mph"),
    "c": ("Target Coef C (lbf/mph**2)", "c_lbf_per_mph2"),
    "hp": ("Rated Horsepower", "rated_hp"),
    "drive": ("Drive System Code", "drive_code"),
    "fuel": ("Test Fuel Type Description", None),
    "test": ("Test Procedure Description", None),
    "id": ("Test Vehicle ID", None),
    "testgroup": ("Actual Tested Testgroup", None),
}
QUERY_KEYS = tuple(COLUMNS)
"""Short names a row query may use (or any column name of the file)."""
REQUIRED = ("make", "model", "etw", "a", "b", "c", "hp", "drive")

DRIVE_CODES = {"F": "front", "R": "rear", "A": "all", "4": "all", "P": "all"}
"""EPA Drive System Code: F 2-wheel front, R 2-wheel rear, A all-wheel, 4 4-wheel,
P part-time 4-wheel (driven as all wheels in the test)."""

ENGINE_COLUMNS = (
    "Test Veh Displacement (L)",
    "# of Cylinders and Rotors",
    "Tested Transmission Type",
    "# of Gears",
    "Axle Ratio",
    "N/V Ratio",
)
"""Columns describing the engine and gearbox, which the Vehicle cannot hold yet."""

HYBRID_NAMES = re.compile(
    r"HYBRID|\bHEV\b|PHEV|PLUG-IN|ENERGI|PRIME|\b\w+ ?\d{3}H\b|E-TRON|4XE"
    r"|\bPRIUS\b|\bINSIGHT\b|\bNSX\b|\bSIENNA\b|\bVENZA\b|\bIONIQ\b|\bNIRO\b"
)
"""Model names (upper case) of engine-fuelled rows that say hybrid or plug-in hybrid, and the
MY2022 nameplates sold only as hybrids in the US (Prius, Insight, NSX, Sienna, Venza, Ioniq,
Niro). The Test Car List has no powertrain type; a hybrid under a shared name (the Ford
Maverick's 2.5 L hybrid) is not found by its name."""
CHARGE_DEPLETING = "Charge Depleting"
"""Test procedures of a plug-in car (``Charge Depleting UDDS``, ``... Highway``): an
engine-fuelled test vehicle with such a test is a plug-in hybrid (BMW 330e, Ferrari SF90)."""


def _carrier(fuel: str, i: int, where: str) -> str:
    """Energy carrier from EPA's Test Fuel Type Description (of data row ``i`` in ``where``)."""
    f = fuel.lower()
    if "electric" in f:
        return "electricity"
    if "diesel" in f:
        return "diesel"
    if "hydrogen" in f:
        return "hydrogen"
    if any(w in f for w in ("gasoline", "e85", "ethanol", "regular", "premium", "e10")):
        return "petrol"
    raise ParameterError(
        "Test Fuel Type Description",
        f"data row {i}: unknown fuel {fuel!r}; tractive reads electricity, diesel, hydrogen and "
        "gasoline (also E10, E85, ethanol, regular, premium)",
        where,
    )


def _read_table(path: str | Path) -> tuple[Any, str, str]:
    """(table of strings, "full" or "compact", file name)."""
    import pandas as pd

    try:
        text = read_text(path, "file")
    except ParameterError as exc:  # older EPA files are Windows-1252
        if "not UTF-8" not in exc.message:
            raise
        text = Path(path).read_bytes().decode("latin-1")
    where = str(Path(path))
    try:
        table = pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ParameterError("file", f"not a CSV table: {exc}", where) from None
    header = next(csv.reader(io.StringIO(text)), [])  # pandas renames a repeat "X.1"
    heads = [h.strip().lstrip("\ufeff") for h in header]
    read = {c for cols in COLUMNS.values() for c in cols if c}
    twice = sorted({h for h in heads if heads.count(h) > 1 and h in read})
    if twice:
        raise ParameterError(twice[0], "column given twice (which one holds the data?)", where)
    table.columns = [str(c).strip() for c in table.columns]
    for kind, pick in (("full", 0), ("compact", 1)):
        names = [COLUMNS[k][pick] for k in REQUIRED]
        if all(n in table.columns for n in names):
            return table, kind, where
    full = ", ".join(repr(COLUMNS[k][0]) for k in REQUIRED)
    raise ParameterError(
        "file", f"not an EPA Test Car List (needs the columns {full}) nor the compact table", where
    )


def _norm(text: Any) -> str:
    return " ".join(str(text).split()).casefold()


def _query(spec: str, table: Any, kind: str, where: str) -> dict[str, str]:
    """``"make=Tesla,model=Model 3"`` -> {column: value}."""
    pairs = re.split(r",(?=[^,=]+=)", spec)
    out: dict[str, str] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ParameterError("row", f"expected key=value pairs, got {pair!r}", where)
        col = _column_of(key, table, kind)
        if col is None:
            raise ParameterError(
                "row", f"unknown key {key!r}; {did_you_mean(key, QUERY_KEYS)}", where
            )
        if col in out:  # the second would replace the first without a word
            raise ParameterError("row", f"{key!r} given twice (column {col!r})", where)
        out[col] = value.strip()
    return out


def _column_of(key: str, table: Any, kind: str) -> str | None:
    short = key.lower()
    if short in COLUMNS:
        col = COLUMNS[short][0 if kind == "full" else 1]
        return col if col in table.columns else None
    return next((c for c in table.columns if c.casefold() == key.casefold()), None)


def _facts(table: Any, kind: str, i: int, where: str) -> dict[str, Any]:
    """The values of row ``i`` that make the vehicle (numbers parsed, drive and fuel mapped)."""
    row = table.iloc[i]
    pick = 0 if kind == "full" else 1

    def cell(key: str) -> str:
        col = COLUMNS[key][pick]
        return str(row[col]).strip() if col and col in table.columns else ""

    def number(key: str) -> float:
        text = cell(key)
        col = COLUMNS[key][pick]
        try:
            value = float(text)
        except ValueError:
            raise ParameterError(
                str(col), f"data row {i}: expected a number, got {text!r}", where
            ) from None
        if not math.isfinite(value):
            raise ParameterError(str(col), f"data row {i}: must be finite (got {text!r})", where)
        if key == "etw" and value < MIN_ETW_LB:
            raise ParameterError(
                str(col),
                f"data row {i}: must be >= {MIN_ETW_LB:g} lb, the lightest equivalent test "
                f"weight class (40 CFR 1066.805; got {text})",
                where,
            )
        return value

    drive = cell("drive").upper()
    if drive not in DRIVE_CODES:
        col = str(COLUMNS["drive"][pick])
        raise ParameterError(
            col, f"data row {i}: expected one of {', '.join(DRIVE_CODES)}, got {drive!r}", where
        )
    fuel = cell("fuel")
    return {
        "make": cell("make"),
        "model": cell("model"),
        "year": cell("year"),
        "etw": number("etw"),
        "a": number("a"),
        "b": number("b"),
        "c": number("c"),
        "hp": number("hp"),
        "drive": DRIVE_CODES[drive],
        "carrier": _carrier(fuel, i, where) if kind == "full" else "electricity",
    }


def _describe(i: int, f: dict[str, Any]) -> str:
    return (
        f"row {i}: {f['make']} {f['model']} ({f['etw']:g} lb, A {f['a']:g}, B {f['b']:g}, "
        f"C {f['c']:g}, {f['hp']:g} hp, {f['drive']}, {f['carrier']})"
    )


def _select(table: Any, kind: str, where: str, row: int | str) -> tuple[list[int], dict]:
    """The matching rows (all giving the same vehicle) and their facts."""
    n = len(table)
    text = str(row).strip()
    if isinstance(row, bool) or not isinstance(row, int | str):
        raise ParameterError("row", f"expected a row number or key=value pairs, got {row!r}", where)
    if re.fullmatch(r"[-+]?\d*\.\d*(e[-+]?\d+)?", text, re.IGNORECASE) and "=" not in text:
        raise ParameterError("row", f"a row number is a whole number (got {text!r})", where)
    if isinstance(row, int) or text.isdigit() or (text[:1] == "-" and text[1:].isdigit()):
        i = int(text)
        if not 0 <= i < n:
            raise ParameterError("row", f"must be a data row in [0, {n - 1}] (got {i})", where)
        return [i], _facts(table, kind, i, where)
    query = _query(text, table, kind, where)
    hits = [
        i for i in range(n) if all(_norm(table.iloc[i][c]) == _norm(v) for c, v in query.items())
    ]
    if not hits:
        raise ParameterError("row", f"no row matches {text!r}; {_near(table, query)}", where)
    facts = {i: _facts(table, kind, i, where) for i in hits}
    distinct: dict[tuple[Any, ...], int] = {}
    for i, f in facts.items():
        distinct.setdefault(tuple(f.values()), i)
    if len(distinct) > 1:
        shown = [_describe(i, facts[i]) for i in list(distinct.values())[:8]]
        more = f"; and {len(distinct) - 8} more" if len(distinct) > 8 else ""
        raise ParameterError(
            "row",
            f"{text!r} matches {len(distinct)} different vehicles; add a key "
            f"(e.g. model=, drive=, etw=) or give a row number: {'; '.join(shown)}{more}",
            where,
        )
    return hits, facts[hits[0]]


def _near(table: Any, query: dict[str, str]) -> str:
    """Candidates for an empty match: rows whose cells contain each queried text."""
    rows = [
        i
        for i in range(len(table))
        if all(_norm(v) in _norm(table.iloc[i][c]) for c, v in query.items())
    ]
    if not rows:
        first = next(iter(query))
        rows = [i for i in range(len(table)) if _norm(query[first]) in _norm(table.iloc[i][first])]
    if not rows:
        return "no row contains the values either"
    cols = list(query)
    names = sorted({" | ".join(str(table.iloc[i][c]) for c in cols) for i in rows})
    more = f" and {len(names) - 8} more" if len(names) > 8 else ""
    return f"candidates ({', '.join(cols)}): " + "; ".join(names[:8]) + more


def import_epa_testcar(path: str | Path, row: int | str = 0) -> ImportReport:
    """Read one row of an EPA Test Car List CSV (or the compact validation table) into a
    :class:`Vehicle`, with the mapping and what was not imported (docs/importers.md)."""
    table, kind, where = _read_table(path)
    hits, f = _select(table, kind, where, row)
    b = Builder(where)
    year = f"{f['year']} " if f["year"] and not f["make"].startswith(f["year"]) else ""
    rows = ", ".join(str(i) for i in hits[:12]) + (" ..." if len(hits) > 12 else "")
    b.set("name", f"{year}{f['make']} {f['model']}".strip(), "Model Year, Make, Model")
    what = "EPA Test Car List" if kind == "full" else "compact table of EPA test cars"
    b.set("description", f"{what}, data row(s) {rows}", "row")
    b.set(
        "source",
        f"US EPA, Data on Cars Used for Testing Fuel Economy: {Path(where).name}, data row(s) "
        f"{rows} (0-based); imported by tractive (docs/importers.md)",
        "file name, row",
    )
    b.set("category", "road", "light-duty vehicles")
    src = "Test Fuel Type Description" if kind == "full" else "the compact table: BEVs only"
    b.set("energy_carrier", f["carrier"], src)
    if f["carrier"] == "electricity":
        b.set("energy_chain", BATTERY_CHAIN, "electric test car: energy stored on board")
    col = 0 if kind == "full" else 1
    mass = f["etw"] * LB  # lb -> kg here: etw·0.45359237 exactly (pint may differ by 1 ulp)
    b.set("empty_mass", f"{mass!r} kg", f"{COLUMNS['etw'][col]} lb · 0.45359237 (Mtot = ETW)")
    for key in ("a", "b", "c"):
        unit = {"a": "lbf", "b": "lbf/mph", "c": "lbf/mph^2"}[key]
        b.set(f"road_load_{key}", f"{f[key]!r} {unit}", str(COLUMNS[key][col]))
    default_powertrain(b, f["carrier"], f"{f['hp']!r} hp", mass, str(COLUMNS["hp"][col]))
    b.pending("drive", f["drive"], str(COLUMNS["drive"][col]))
    _engine_not_imported(b, table, hits[0], kind)
    hybrid = hybrid_evidence(table, kind, hits[0]) if f["carrier"] != "electricity" else ""
    if hybrid:
        b.not_imported.append(
            f"hybrid powertrain ({hybrid}): the Test Car List gives no powertrain type, so the "
            "row is an engine-only car of its rated power whose fuel use is overestimated, most "
            'on city cycles; give [electric_drive], [battery] and hybrid = "parallel" '
            "(docs/importers.md), or import the car's FASTSim HEV file"
        )
    b.defaults.append(
        "transmission_efficiency, auxiliary_power, powertrain: not in the row (the defaults of "
        "the vehicle kind, docs/importers.md)"
    )
    return b.report()


def hybrid_evidence(table: Any, kind: str, i: int) -> str:
    """Why row ``i`` of an EPA Test Car List is a hybrid ("" when nothing says so): its model
    name (:data:`HYBRID_NAMES`) or a charge-depleting test of the same test vehicle
    (:data:`CHARGE_DEPLETING`)."""
    if kind != "full":
        return ""
    row = table.iloc[i]
    model = str(row.get(COLUMNS["model"][0], "")).upper()
    found = HYBRID_NAMES.search(model)
    if found:
        return f"the model name says {found.group(0).strip()!r}"
    test, vid = COLUMNS["test"][0], COLUMNS["id"][0]
    if test in table.columns and vid in table.columns:
        same = table[vid].astype(str) == str(row[vid])
        if table.loc[same, test].astype(str).str.contains(CHARGE_DEPLETING).any():
            return "the test vehicle has charge-depleting tests: a plug-in hybrid"
    return ""


def _engine_not_imported(b: Builder, table: Any, i: int, kind: str) -> None:
    if kind != "full":
        return
    row = table.iloc[i]
    given = [f"{c} = {row[c]}" for c in ENGINE_COLUMNS if c in table.columns and str(row[c])]
    if given:
        b.not_imported.append("engine and gearbox: " + ", ".join(given))
