"""EPA battery-electric test cars: tractive and NREL FASTSim 2 and 3.1 side by side.

A validation study, not a timing. The cars are the 31 rows of the project's validation file
``tests/data/validation/epa_bev_testcar.csv`` (EPA "Data on Cars Used for Testing Fuel
Economy", MY2022; README beside it). Each model builds every car from its row only (test
weight, coast-down A, B, C, rated power, driven wheels) and its own defaults for a battery car,
and the energy from the wall (kWh/mi) on UDDS and HWFET is compared with EPA's unadjusted
result:

* tractive: exactly as ``tests/test_validation_epa_bev.py`` does (its ``results``: the EPA
  importer ``vehicle_from_epa_testcar`` and the BEV defaults of docs/validation.md);
* FASTSim 2.1.5: the battery-car branch of FASTSim's own EPA importer
  (``try_make_single_vehicle`` in ``rust/fastsim-core/src/vehicle_import.rs`` of NREL/fastsim
  v2): mass override = test weight, motor = rated power, battery power 1.05 x motor, peak motor
  efficiency 0.95 (FASTSim's large-motor curve), auxiliaries 0.25 kW, transmission 0.98, centre
  of gravity +-0.53 m by drive, drag and rolling coefficients fitted to A, B, C by FASTSim's
  ``abc_to_drag_coeffs``; every other field FASTSim's default vehicle's (the importer starts
  from it). The importer needs fueleconomy.gov's record for the battery size, which the rows do
  not carry: 75 kWh (tractive's default) is used; the vehicle template is database row 43
  (a 2022 battery car, with the importer's fields set over it). Wall energy = the chemical
  energy from the battery (``battery_kwh_per_mi``) / 0.86 (FASTSim's ``chg_eff``);
* FASTSim 3.1.0: the same vehicles converted by FASTSim itself (``to_file``,
  ``fastsim.Vehicle.from_f2_file``), on its resource UDDS and HWFET; wall energy = the battery's
  chemical energy out (``energy_out_chemical_joules``) / 0.86.

Printed: the energies and errors per car, and per cycle the median |error| and the number of
cars within +-10 % (issue 10's statistics). FASTSim comes from PyPI into its own environments,
created when missing and git-ignored, as for benchmarks/accel_vs_fastsim.py. CI never installs
FASTSim. ``--skip-fastsim`` prints the tractive side only.

Run: python benchmarks/epa_bev_vs_fastsim.py [--skip-fastsim] (under a minute once the
environments exist)
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))
from accel_vs_fastsim import PIN2, VENV2, fastsim_arguments, run_worker  # noqa: E402
from test_validation_epa_bev import CSV, results  # noqa: E402  (the validation's own runs)
from vs_fastsim import FASTSIM_PIN, ensure_venv  # noqa: E402

CYCLES = ("udds", "hwfet")
CHG_EFF = 0.86
"""FASTSim's charger efficiency (``chg_eff``), wall -> battery, in both versions."""

WORKER2 = r"""
import json, sys, warnings
from pathlib import Path
warnings.filterwarnings("ignore")
import pandas as pd
import fastsim
from fastsim import cycle, simdrive, vehicle
from fastsim.fastsimrust import abc_to_drag_coeffs
rows, out = pd.read_csv(sys.argv[1]), Path(sys.argv[2])
cycles = {k: cycle.Cycle.from_file(k).to_rust() for k in ("udds", "hwfet")}
res = {"version": fastsim.__version__, "cars": []}
for i, r in rows.iterrows():
    v = vehicle.Vehicle.from_vehdb(43).to_rust()  # a 2022 battery car of the database
    kw = r["rated_hp"] / 1.34102209  # HP_PER_KW
    # the battery branch of vehicle_import.rs::try_make_single_vehicle, and the default
    # vehicle's fields where the template differs from it
    v.veh_override_kg = r["etw_lb"] / 2.20462  # LBS_PER_KG
    v.veh_cg_m = 0.53 if r["drive_code"] == "F" else -0.53
    v.mc_max_kw, v.ess_max_kw, v.ess_max_kwh = kw, 1.05 * kw, 75.0
    v.min_soc, v.max_soc, v.aux_kw, v.trans_eff = 0.0, 1.0, 0.25, 0.98
    v.mc_peak_eff_override = 0.95
    v.wheel_radius_m, v.wheel_base_m = 0.336, 2.6
    v.set_derived()
    drag, rr = abc_to_drag_coeffs(v, r["a_lbf"], r["b_lbf_per_mph"], r["c_lbf_per_mph2"],
                                  False, None, None, True, False)
    v.drag_coef, v.wheel_rr_coef = drag, rr
    v.set_derived()
    car = {"row": int(i), "drag_coef": drag, "rolling_coef": rr}
    for k, c in cycles.items():
        sd = simdrive.RustSimDrive(c, v)
        sd.sim_drive()
        car[k] = sd.battery_kwh_per_mi
    path = out / f"{i}.yaml"
    v.to_file(str(path))
    car["yaml"] = str(path)
    res["cars"].append(car)
print(json.dumps(res))
"""

WORKER3 = r"""
import json, sys, warnings
warnings.filterwarnings("ignore")
import fastsim
paths = json.loads(sys.argv[1])
cycles = {k: fastsim.Cycle.from_resource(k + ".csv") for k in ("udds", "hwfet")}
res = {"version": fastsim.__version__, "cars": []}
for path in paths:
    car = {}
    for k in cycles:
        try:
            sd = fastsim.SimDrive(fastsim.Vehicle.from_f2_file(path), cycles[k])
            sd.walk()
            d = sd.to_pydict()
            bev = d["veh"]["pt_type"]["BEV"]["res"]["state"]
            dist_mi = d["veh"]["state"]["dist_meters"] / 1609.344
            car[k] = bev["energy_out_chemical_joules"] / 3.6e6 / dist_mi
        except Exception as exc:  # FASTSim's own failure, reported per car
            car[k + "_error"] = f"{type(exc).__name__}: {str(exc).splitlines()[0][:120]}"
    res["cars"].append(car)
print(json.dumps(res))
"""


def tractive_table() -> pd.DataFrame:
    """One row per car: the validation test's modelled and EPA's wall energy (kWh/mi)."""
    df = pd.DataFrame(results())
    wide = df.pivot(index="car", columns="cycle", values=["model_kwh_per_mi", "epa_kwh_per_mi"])
    order = list(dict.fromkeys(df["car"]))
    out = pd.DataFrame({"car": order})
    for c in CYCLES:
        out[f"epa_{c}"] = wide[("epa_kwh_per_mi", c)].loc[order].to_numpy()
        out[f"tractive_{c}"] = wide[("model_kwh_per_mi", c)].loc[order].to_numpy()
    return out


def fastsim_energies(venv3: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """FASTSim 2's and 3.1's battery (chemical) energy per mile, per data row."""
    for venv, pin in ((VENV2, PIN2), (venv3, FASTSIM_PIN)):
        why = ensure_venv(venv, pin)
        if why:
            raise RuntimeError(why)
    with tempfile.TemporaryDirectory() as tmp:
        f2 = run_worker(VENV2, WORKER2, str(CSV), tmp)
        f3 = run_worker(venv3, WORKER3, json.dumps([c["yaml"] for c in f2["cars"]]))
    return f2, f3


def statistics(df: pd.DataFrame, models: list[str]) -> pd.DataFrame:
    """Median |error| (%) and cars within +-10 % per model and cycle."""
    out = {}
    for m in models:
        for c in CYCLES:
            err = df[f"{m}_{c}"] / df[f"epa_{c}"] - 1.0
            out[(m, c)] = {
                "median |error| %": round(100 * float(np.nanmedian(np.abs(err))), 1),
                "within 10 %": f"{int((np.abs(err) <= 0.1).sum())} of {int(err.notna().sum())}",
            }
    return pd.DataFrame(out).T


def main(argv: list[str] | None = None) -> int:
    args = fastsim_arguments(__doc__, argv)
    df = tractive_table()
    models = ["tractive"]
    if not args.skip_fastsim:
        f2, f3 = fastsim_energies(args.venv)
        for key, res in (("fastsim2", f2), ("fastsim3", f3)):
            for c in CYCLES:
                df[f"{key}_{c}"] = [car.get(c, np.nan) / CHG_EFF for car in res["cars"]]
            for car, name in zip(res["cars"], df["car"], strict=True):
                for c in CYCLES:
                    if f"{c}_error" in car:
                        print(f"FASTSim {res['version']}, {name}, {c}: {car[f'{c}_error']}")
        models += ["fastsim2", "fastsim3"]
        print(f"FASTSim {f2['version']} and {f3['version']}; kWh/mi from the wall")
    shown = df[["car"]].copy()
    for c in CYCLES:
        shown[f"EPA {c}"] = df[f"epa_{c}"]
        for m in models:
            shown[f"{m} {c} %"] = 100.0 * (df[f"{m}_{c}"] / df[f"epa_{c}"] - 1.0)
    with pd.option_context("display.width", 220, "display.max_colwidth", 38):
        print(shown.round(3).to_string(index=False))
    print("\nissue 10's statistics (targets: median <= 4 %, 90 % of the cars within 10 %)")
    print(statistics(df, models).to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
