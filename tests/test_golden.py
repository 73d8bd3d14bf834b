"""Equivalence kept: today's outputs of every built-in route preset, drive cycle and scenario
agree with the frozen fixtures of ``tests/data/golden`` to 1e-9 (issue "One data model ...",
item 5). The fixtures and what they hold are described in ``tests/golden/outputs.py``; a
documented change of results rewrites them with ``python tests/golden/outputs.py``."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("golden_outputs", HERE / "golden" / "outputs.py")
assert _spec is not None and _spec.loader is not None
golden = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(golden)

FROZEN = sorted(p.stem for p in golden.HERE.glob("*.parquet"))

PHASES = ("accelerate", "cruise", "coast", "brake", "dwell")
RENAMED = {f"{ph}_brake_energy_kwh": f"{ph}_braking_energy_kwh" for ph in PHASES}
"""Summary keys renamed since the fixtures were frozen (same values): the per-phase braking
work at the wheel (friction + electric) had the name of the friction brakes' WB."""


@pytest.fixture(scope="module")
def outputs() -> dict[str, pd.DataFrame]:
    return golden.all_outputs()


def test_every_builtin_is_frozen(outputs) -> None:
    assert len(FROZEN) >= 30
    assert set(FROZEN) == set(outputs)


def _close(new: pd.Series, old: pd.Series, where: str, atol: float | None = None) -> None:
    """1e-9 relative; absolute 1e-9 of the column's largest value (or ``atol``), so that
    values that are zero up to rounding (a force switched off, a residual) may differ there."""
    if pd.api.types.is_numeric_dtype(old) and not pd.api.types.is_bool_dtype(old):
        a = new.to_numpy(dtype=float)
        b = old.to_numpy(dtype=float)
        if atol is None:
            finite = np.abs(b[np.isfinite(b)])  # a column may be all NaN (no vehicle exited)
            atol = 1e-9 * max(1.0, float(finite.max()) if finite.size else 1.0)
        ok = np.isclose(a, b, rtol=1e-9, atol=atol, equal_nan=True)
        assert ok.all(), (
            f"{where}: {np.flatnonzero(~ok)[:5]} differ, e.g. {a[~ok][:3]} vs {b[~ok][:3]}"
        )
    else:
        assert new.astype(str).tolist() == old.astype(str).tolist(), where


@pytest.mark.parametrize("name", FROZEN)
def test_outputs_agree_with_the_frozen_ones(name, outputs) -> None:
    old = pd.read_parquet(golden.HERE / f"{name}.parquet")
    new = outputs[name]
    if name.endswith("-summary"):  # every frozen key still there, with its value
        old = old.assign(key=old["key"].replace(RENAMED))
        merged = old.merge(new, on="key", how="left", suffixes=("_old", "_new"))
        gone = merged["value_new"].isna() & merged["value_old"].notna()
        assert not gone.any(), f"{name}: keys gone: {merged['key'][gone].tolist()}"
        # summary values have many units and sizes: each to 1e-9 of itself (1e-9 absolute at 0)
        residual = merged["key"].str.contains("residual")
        rest = merged[~residual]
        _close(rest["value_new"], rest["value_old"], name, atol=1e-9)
        # a balance residual is zero up to rounding (a compiler flag that reorders an addition
        # changes it): as in the tables, absolute 1e-9 of the largest value it is a residual
        # of, the summary's largest energy in J (kWh x 3.6e6), or 1e-9 when relative
        energy = merged["key"].str.endswith("_kwh") & ~residual
        scale = 3.6e6 * float(np.nanmax(np.abs(rest["value_old"][energy]), initial=1.0))
        grouped = merged["key"].str.endswith("_j") | merged["key"].str.endswith("residual")
        assert grouped[residual].all(), f"{name}: a residual key of another unit"
        for unit, atol in (("_j", 1e-9 * scale), ("residual", 1e-9)):
            rows = merged[residual & merged["key"].str.endswith(unit)]
            _close(rows["value_new"], rows["value_old"], f"{name} ({unit})", atol=atol)
        return
    assert len(new) == len(old), f"{name}: {len(new)} rows, frozen {len(old)}"
    for col in old.columns:
        assert col in new.columns, f"{name}: column {col} is gone"
        _close(new[col], old[col], f"{name}.{col}")
