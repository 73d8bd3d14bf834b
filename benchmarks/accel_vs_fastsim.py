"""0-60 mph against published times: tractive and NREL FASTSim 2 and 3.1 side by side.

A validation study, not a timing. The cars are the 39 of FASTSim's own 0-60 benchmark
(NREL/fastsim ``benchmarks/bench_accel_0_to_60.py``, PR #256, which also collected the published
times): the 13 of the project's validation file ``tests/data/validation/accel_0_60.csv`` and the
26 others, ``tests/data/validation/accel_0_60_fastsim_set.csv`` (README beside them). Every car
is a row of FASTSim 2's vehicle database (``FASTSim_py_veh_db.csv``, shipped in the PyPI package
``fastsim==2.1.5``).

For each car this script

* checks the row of the data file against FASTSim's database: the mass FASTSim uses (its mass
  model, or the row's override), drag coefficient, frontal area, rolling coefficient, engine,
  motor and battery power (so that the data files are what their README says they are);
* runs tractive's acceleration test exactly as ``tests/test_validation_accel.py`` builds it
  (the row and the defaults of its powertrain kind, timed after the one-foot rollout);
* runs FASTSim 2.1.5's own 0-60 test (the acceleration cycle of its label calculation,
  ``simdrivelabel.get_label_fe``: a trace of 90 mph from standstill at dt = 0.1 s, the time
  interpolated at 60 mph, counted from standstill) on the database row, with the row's own
  traction parameters (μ, drive-axle weight share, centre-of-gravity height, wheelbase) and
  power ramps (``fc_sec_to_peak_pwr``, ``mc_sec_to_peak_pwr``), which the data files do not
  carry;
* runs FASTSim 3.1.0 on the same vehicle converted by FASTSim itself (``to_rust().to_file``,
  ``fastsim.Vehicle.from_f2_file``) and takes ``net_accel`` of its ``get_label_fe``;

and prints the times, the errors against the published time, and the median |error| over the
engine and battery-electric cars (the issue's statistic) for the validation file's cars, the
others, and all.

FASTSim comes from PyPI into its own environments, created when missing and git-ignored:
``benchmarks/.venv-fastsim2`` (``fastsim==2.1.5``) and ``benchmarks/.venv-fastsim``
(``fastsim==3.1.0``, as benchmarks/vs_fastsim.py). CI never installs FASTSim.
``--skip-fastsim`` prints the tractive side only (the database check needs FASTSim 2).

Run: python benchmarks/accel_vs_fastsim.py [--skip-fastsim] (about a minute once the
environments exist)
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))
from test_validation_accel import run_file  # noqa: E402  (the validation's own runs)
from vs_fastsim import DEFAULT_VENV, ensure_venv  # noqa: E402

DATA = HERE.parent / "tests" / "data" / "validation"
FILES = {"validation file": DATA / "accel_0_60.csv", "others": DATA / "accel_0_60_fastsim_set.csv"}
VENV2 = HERE / ".venv-fastsim2"
PIN2 = "fastsim==2.1.5"
CHECKED = {  # data-file column: FASTSim 2 vehicle attribute
    "mass_kg": "veh_kg",
    "drag_coef": "drag_coef",
    "frontal_area_m2": "frontal_area_m2",
    "rolling_coef": "wheel_rr_coef",
    "engine_kw": "fc_max_kw",
    "motor_kw": "mc_max_kw",
    "battery_kw": "ess_max_kw",
}

WORKER2 = r"""
import json, sys, warnings
from pathlib import Path
import numpy as np, pandas as pd
warnings.filterwarnings("ignore")
import fastsim
from fastsim import cycle, params, simdrive, vehicle
names, out, attrs = json.loads(sys.argv[1]), Path(sys.argv[2]), json.loads(sys.argv[3])
db_path = Path(fastsim.__file__).parent / "resources" / "FASTSim_py_veh_db.csv"
db = pd.read_csv(db_path)
secs = np.arange(0, 300, 0.1)  # get_label_fe's acceleration cycle
mps = np.append([0.0], np.ones(len(secs) - 1) * 90 / params.MPH_PER_MPS)
cyc = cycle.Cycle.from_dict({"time_s": secs, "mps": mps}).to_rust()
res = {"version": fastsim.__version__, "cars": {}}
for name in names:
    rows = db[db["Scenario name"] == name]
    if len(rows) != 1:
        res["cars"][name] = {"error": f"{len(rows)} rows of that name in the database"}
        continue
    sel = int(rows["selection"].iloc[0])
    veh = vehicle.Vehicle.from_vehdb(sel, veh_file=str(db_path)).to_rust()
    sd = simdrive.RustSimDrive(cyc, veh)
    simdrive.run_simdrive_for_accel_test(sd)
    mph = np.array(sd.mph_ach)
    t = float(np.interp(60, mph, secs)) if (mph >= 60).any() else float("nan")
    path = out / f"{sel}.yaml"
    veh.to_file(str(path))
    car = {a: float(getattr(veh, a)) for a in attrs}
    car.update(time=t, yaml=str(path))
    res["cars"][name] = car
print(json.dumps(res))
"""

WORKER3 = r"""
import json, sys, warnings
warnings.filterwarnings("ignore")
import fastsim
cars = json.loads(sys.argv[1])
res = {"version": fastsim.__version__, "cars": {}}
for name, path in cars.items():
    try:
        veh = fastsim.Vehicle.from_f2_file(path)
        res["cars"][name] = {"time": json.loads(fastsim.get_label_fe(veh).to_json())["net_accel"]}
    except Exception as exc:  # FASTSim's own failure, reported per car
        res["cars"][name] = {"error": f"{type(exc).__name__}: {str(exc).splitlines()[0][:120]}"}
print(json.dumps(res))
"""


def cars() -> pd.DataFrame:
    """The rows of both data files, with the file each comes from and tractive's 0-60 mph time
    (s) as the validation test runs it (its ``run_file``)."""
    frames = [
        pd.read_csv(path).assign(file=key, tractive_s=run_file(path)["model_s"].to_numpy())
        for key, path in FILES.items()
    ]
    return pd.concat(frames, ignore_index=True)


def run_worker(venv: Path, code: str, *args: str) -> dict[str, Any]:
    r = subprocess.run([str(venv / "bin" / "python"), "-c", code, *args], capture_output=True,
                       text=True)  # fmt: skip
    if r.returncode != 0:
        raise RuntimeError(f"FASTSim worker failed (exit {r.returncode}): {r.stderr[-800:]}")
    return dict(json.loads(r.stdout.strip().splitlines()[-1]))


def fastsim_times(df: pd.DataFrame, venv3: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """FASTSim 2's and FASTSim 3.1's results per car name (module docstring)."""
    for venv, pin in ((VENV2, PIN2), (venv3, "fastsim==3.1.0")):
        why = ensure_venv(venv, pin)
        if why:
            raise RuntimeError(why)
    with tempfile.TemporaryDirectory() as tmp:
        f2 = run_worker(VENV2, WORKER2, json.dumps(list(df["vehicle"])), tmp,
                        json.dumps(sorted(set(CHECKED.values()))))  # fmt: skip
        yamls = {n: c["yaml"] for n, c in f2["cars"].items() if "yaml" in c}
        f3 = run_worker(venv3, WORKER3, json.dumps(yamls))
    return f2, f3


def check_rows(df: pd.DataFrame, f2: dict[str, Any]) -> list[str]:
    """The data files' columns that differ from FASTSim's database (relative 1e-4, 0.1 kg)."""
    bad = []
    for _, row in df.iterrows():
        car = f2["cars"].get(row["vehicle"], {})
        if "error" in car:
            bad.append(f"{row['vehicle']}: {car['error']}")
            continue
        for col, attr in CHECKED.items():
            ours, theirs = float(row[col]), car[attr]
            tol = 0.1 if col == "mass_kg" else 1e-4 * max(abs(theirs), 1.0)
            if abs(ours - theirs) > tol:
                bad.append(f"{row['vehicle']}: {col} {ours:g} in the file, FASTSim {theirs:g}")
    return bad


def medians(df: pd.DataFrame, columns: list[str]) -> pd.DataFrame:
    """Median |error| (%) over the engine and battery-electric cars, per file and in all."""
    main = df[df["powertrain"].isin(["Conv", "BEV"])]
    out = {}
    for label, part in (*main.groupby("file", sort=False), ("all", main)):
        out[f"{label} ({len(part)} cars)"] = {
            c: float(np.nanmedian(np.abs(part[c]))) for c in columns
        }
    return pd.DataFrame(out).T.round(1)


def fastsim_arguments(doc: str, argv: list[str] | None) -> argparse.Namespace:
    """``--skip-fastsim`` and ``--venv`` (FASTSim 3.1's environment) of a study beside FASTSim,
    described by the first line of ``doc``."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--skip-fastsim", action="store_true", help="tractive only")
    ap.add_argument("--venv", type=Path, default=DEFAULT_VENV, help="FASTSim 3.1's environment")
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = fastsim_arguments(__doc__, argv)
    df = cars()
    errs = ["tractive %"]
    if not args.skip_fastsim:
        f2, f3 = fastsim_times(df, args.venv)
        bad = check_rows(df, f2)
        found = "every column agrees" if not bad else "DIFFERENCES\n  " + "\n  ".join(bad)
        print(f"data files against FASTSim {f2['version']}'s database: {found}")
        for key, res in (("fastsim2_s", f2), ("fastsim3_s", f3)):
            df[key] = [res["cars"].get(n, {}).get("time", np.nan) for n in df["vehicle"]]
            for n, c in res["cars"].items():
                if "error" in c:
                    print(f"FASTSim {res['version']}, {n}: {c['error']}")
        errs += [f"FASTSim {f2['version']} %", f"FASTSim {f3['version']} %"]
    for key, col in zip(("tractive_s", "fastsim2_s", "fastsim3_s"), errs, strict=False):
        df[col] = 100.0 * (df[key] / df["published_0_60_s"] - 1.0)
    shown = ["vehicle", "powertrain", "file", "published_0_60_s", "tractive_s", *errs[:1]]
    if len(errs) > 1:
        shown += ["fastsim2_s", errs[1], "fastsim3_s", errs[2]]
    print(df[shown].round(2).to_string(index=False))
    print("\nmedian |error| over the engine and battery-electric cars, %")
    print(medians(df, errs).to_string())
    print("\n(tractive counts after the one-foot rollout, as the published times are measured;"
          " FASTSim from standstill, as its label does.)")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
