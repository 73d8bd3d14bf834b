"""tractive against NREL FASTSim 3: the same cars on UDDS and HWFET, side by side.

FASTSim runs its own 2012 Ford Fusion (the resource ``2012_Ford_Fusion.yaml`` of FASTSim 3.1,
copied to tests/data/fastsim/) on its own UDDS and HWFET; tractive imports the same YAML
(``tractive.io.importers.import_fastsim``) and runs ``follow_cycle`` on its own UDDS and HWFET
at dt = 1 s. Printed per cycle:

* road-load energies: rolling, air, positive inertia work (translational and wheels, summed over
  the steps where it is positive; the net is zero from rest to rest), traction at the wheel
  (positive part), friction brake, with the relative difference (goal: within 0.1 %);
* fuel energy: tractive's engine model (``[engine]`` of the imported Fusion: FASTSim's
  efficiency map over output-power fraction, the engine delivering propulsion and auxiliaries,
  tractive.physics.engine) against FASTSim's (goal: within 3 %), and beside it the old
  constant-efficiency chain (the same vehicle without ``[engine]``: energy chain ``petrol``,
  engine efficiency 0.25), for comparison;
* a battery-electric car, FASTSim 3.1's 2022 Renault Zoe ZE50 R135 (resource
  ``2022_Renault_Zoe_ZE50_R135.yaml``, copied to tests/data/fastsim/, no thermal models): the
  battery's terminal energy (auxiliaries included), the motor's loss and the friction brake,
  tractive's import (its motor map over output-power fraction kept as FASTSim's) against
  FASTSim (goal: battery within 1 %);
* run time per cycle, best of N: FASTSim ``SimDrive(veh, cyc)`` + ``run()`` (history kept, as
  by default) and tractive ``follow_cycle`` + the ledger and tank energy (the result built),
  after a warm-up run (numba cache), and the ratio (goal: >= 20x).

FASTSim comes from PyPI (``fastsim==3.1.0``, pinned), installed by this script into its own
environment ``benchmarks/.venv-fastsim`` (created when missing; git-ignored). It is not a test:
CI never installs FASTSim. ``--skip-fastsim`` prints the tractive side only.

Run (timings on the shared 2-core machine): flock -x /tmp/bench.lock python
benchmarks/vs_fastsim.py [--repeat 20] [--skip-fastsim] [--venv PATH]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
import warnings
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
DEFAULT_VENV = HERE / ".venv-fastsim"
FASTSIM_PIN = "fastsim==3.1.0"
VEHICLE_FILE = HERE.parent / "tests" / "data" / "fastsim" / "2012_Ford_Fusion.yaml"
CYCLES = {"udds": "udds.csv", "hwfet": "hwfet.csv"}
ENERGY_ROWS = (
    ("rolling", "rolling resistance"),
    ("air", "air drag"),
    ("inertia", "inertia work (positive steps)"),
    ("traction", "traction at the wheel (positive)"),
    ("brake", "friction brake"),
)
ROAD_LOAD = tuple(label for key, label in ENERGY_ROWS if key != "brake")
"""The energies of the 0.1 % goal (the brake is printed, it is what the road load leaves)."""
GOAL_ENERGY = 1e-3
GOAL_FUEL = 0.03
FUEL_ROWS = (
    ("fuel", "fuel, tractive engine model"),
    ("fuel_chain", "fuel, old constant chain 0.25"),
)
GOAL_SPEEDUP = 20.0
BEV_FILE = HERE.parent / "tests" / "data" / "fastsim" / "2022_Renault_Zoe_ZE50_R135.yaml"
BEV_ROWS = (
    ("battery", "battery terminals (net, with aux)"),
    ("motor_loss", "motor + inverter loss"),
    ("aux", "auxiliary energy"),
    ("brake", "friction brake"),
)
GOAL_BATTERY = 0.01
HEV_FILE = BEV_FILE.with_name("2016_TOYOTA_Prius_Two.yaml")
HEV_ROWS = (*ENERGY_ROWS[:4], ("brake", "braking at the wheel (negative)"),
            ("fuel", "fuel (charge-balanced)"), ("engine", "engine output"), BEV_ROWS[1],
            ("battery_loss", "battery loss"), ("battery_out", "battery discharge (terminals)"),
            BEV_ROWS[2])  # fmt: skip
"""The hybrid's rows: road load as for the Fusion (the brake at the wheel: motor and friction),
then the powertrain's energies (motor loss and auxiliaries as for the battery car)."""
RESOURCES = {VEHICLE_FILE.name: "2012_Ford_Fusion.yaml", BEV_FILE.name: BEV_FILE.name,
             HEV_FILE.name: HEV_FILE.name}  # fmt: skip
"""FASTSim's resource name of each vehicle file."""

# The start of both workers (run inside the FASTSim environment): the vehicle file (argv 1),
# runs per cycle (argv 2), whether FASTSim reads the file as its resource (argv 4), and
# run(name): the last SimDrive of the cycle resource and its best run time.
PRELUDE = r"""
import json, sys, time, warnings
import numpy as np
import fastsim as fsim
warnings.simplefilter("ignore")
path, repeat = sys.argv[1], int(sys.argv[2])
veh = fsim.Vehicle.from_file(path)
same = veh.to_yaml() == fsim.Vehicle.from_resource(sys.argv[4]).to_yaml()


def run(name):
    cyc = fsim.Cycle.from_resource(name)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        sd = fsim.SimDrive(veh, cyc)
        sd.run()
        best = min(best, time.perf_counter() - t0)
    return sd, best


def road_load(h):  # the step lengths and the road-load energies of a vehicle history (J)
    t = np.array(h["time_seconds"])
    dt = np.diff(t, prepend=t[0])
    g = lambda k: np.array(h[k], dtype=float)
    trac = g("pwr_tractive_watts")
    inert = g("pwr_accel_watts") + g("pwr_whl_inertia_watts")
    return dt, {
        "rolling": float((g("pwr_rr_watts") * dt).sum()),
        "air": float((g("pwr_drag_watts") * dt).sum()),
        "inertia": float((np.maximum(inert, 0) * dt).sum()),
        "traction": float((np.maximum(trac, 0) * dt).sum()),
        "brake": float((np.maximum(-trac, 0) * dt).sum()),
    }


def cycles():  # per cycle: its key, best run time, the run as a dict, its history, road load
    for key, name in json.loads(sys.argv[3]).items():
        sd, best = run(name)
        d = sd.to_dict()
        h = d["veh"]["history"]
        yield (key, best, d, h, *road_load(h))
"""

# Runs inside the FASTSim environment: one JSON object for the battery-electric car (J, s).
BEV_WORKER = (
    PRELUDE
    + r"""
out = {"same_as_resource": same, "cycles": {}}
for key, name in json.loads(sys.argv[3]).items():
    sd, best = run(name)
    d = sd.to_dict()
    h = d["veh"]["history"]
    bev = d["veh"]["pt_type"]["BEV"]
    out["cycles"][key] = {
        "time_s": best,
        "battery": bev["res"]["history"]["energy_out_electrical_joules"][-1],
        "motor_loss": bev["em"]["history"]["energy_loss_joules"][-1],
        "aux": h["energy_aux_joules"][-1],
        "brake": float(sum(abs(p) for p in h["pwr_brake_watts"])),
        "trace_met": bool(d["veh"]["state"]["cyc_met_overall"]),
    }
print(json.dumps(out))
"""
)

# Runs inside the FASTSim environment: one JSON object for the hybrid (J, s): FASTSim's own
# charge-balanced run (its HEV's sim_params.balance_soc iterates the initial SOC).
HEV_WORKER = (
    PRELUDE
    + r"""
out = {"version": fsim.__version__, "same_as_resource": same, "cycles": {}}
for key, best, d, h, dt, loads in cycles():
    hev = d["veh"]["pt_type"]["HEV"]
    fc, em, res = (hev[k]["history"] for k in ("fc", "em", "res"))
    out["cycles"][key] = {
        "time_s": best,
        **loads,
        "friction_brake": float((np.abs(np.array(h["pwr_brake_watts"])) * dt).sum()),
        "fuel": float(fc["energy_fuel_joules"][-1]),
        "engine": float(fc["energy_prop_joules"][-1] + fc["energy_aux_joules"][-1]),
        "engine_on_share": float(np.mean(fc["fc_on"])),
        "motor_loss": float(em["energy_loss_joules"][-1]),
        "battery_loss": float(res["energy_loss_joules"][-1]),
        "battery_out": float((np.maximum(np.array(res["pwr_out_electrical_watts"]), 0) * dt).sum()),
        "aux": float(h["energy_aux_joules"][-1]),
        "soc_start": float(res["soc"][0]), "soc_end": float(res["soc"][-1]),
        "soc_balance_iterations": int(hev["soc_bal_iters"]),
        "trace_met": bool(d["veh"]["state"]["cyc_met_overall"]),
    }
print(json.dumps(out))
"""
)

# Runs inside the FASTSim environment: prints one JSON object (energies in J, times in s).
WORKER = (
    PRELUDE
    + r"""
out = {"version": fsim.__version__, "same_as_resource": same, "cycles": {}}
for key, best, d, h, dt, loads in cycles():
    g = lambda k: np.array(h[k], dtype=float)
    v = g("speed_ach_meters_per_second")
    vbar = 0.5 * (v[1:] + v[:-1])
    drag = g("pwr_drag_watts")[1:]
    cda = 0.5 * veh.to_dict()["chassis"]["drag_coef"] * veh.to_dict()["chassis"][
        "frontal_area_square_meters"]
    rho = drag[vbar > 1] / (cda * vbar[vbar > 1] ** 3)
    fc = d["veh"]["pt_type"]["Conv"]["fc"]["history"]
    out["cycles"][key] = {
        "time_s": best,
        **loads,
        "fuel": float(fc["energy_fuel_joules"][-1]),
        "aux": float(h["energy_aux_joules"][-1]),
        "trace_met": bool(d["veh"]["state"]["cyc_met_overall"]),
        "drag_density_min": float(rho.min()), "drag_density_max": float(rho.max()),
        "speed": v.tolist(),
    }
print(json.dumps(out))
"""
)


def ensure_venv(venv: Path, pin: str = FASTSIM_PIN) -> str | None:
    """Create ``venv`` with FASTSim (``pin``) when missing; None, or why not."""
    py = venv / "bin" / "python"
    ok = (
        py.exists()
        and subprocess.run([str(py), "-c", "import fastsim"], capture_output=True).returncode == 0
    )
    if ok:
        return None
    try:
        if not py.exists():
            print(f"creating {venv} ...", flush=True)
            subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        print(f"pip install {pin} into {venv} ...", flush=True)
        r = subprocess.run(
            [str(py), "-m", "pip", "install", "--disable-pip-version-check", "-q", pin],
            capture_output=True,
            text=True,
        )
    except (OSError, subprocess.CalledProcessError) as exc:
        return f"could not create the FASTSim environment {venv}: {exc}"
    if r.returncode != 0:
        return f"pip install {pin} failed (exit {r.returncode}): {r.stderr[-800:]}"
    return None


def run_fastsim(venv: Path, repeat: int, worker: str = WORKER,
                vehicle: Path = VEHICLE_FILE) -> dict[str, Any]:  # fmt: skip
    """FASTSim's figures (see WORKER, BEV_WORKER), from its own environment."""
    r = subprocess.run(
        [str(venv / "bin" / "python"), "-c", worker, str(vehicle), str(repeat),
         json.dumps(CYCLES), RESOURCES[vehicle.name]],
        capture_output=True,
        text=True,
        check=False,
    )  # fmt: skip
    if r.returncode != 0:
        raise RuntimeError(f"FASTSim run failed: {r.stderr[-1500:]}")
    out: dict[str, Any] = json.loads(r.stdout.strip().splitlines()[-1])
    return out


def best_of(repeat: int, run: Any) -> tuple[float, Any]:
    """The best run time (s) of ``repeat`` calls of ``run()`` (the trip with its ledger built)
    and the last trip."""
    best, trip = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        trip = run()
        _ = trip.ledger, trip.tank_energy
        best = min(best, time.perf_counter() - t0)
    return best, trip


def road_load(veh: Any, trip: Any) -> dict[str, float]:
    """tractive's road-load energies of a trip (J): rolling, air, the positive inertia work
    (½·ME·Δ(v²) over the steps where it is positive), the positive traction at the wheel."""
    led, v = trip.ledger, trip.trajectory["v"]
    dk = 0.5 * veh.equivalent_mass * np.diff(v * v)
    return {"rolling": led.rolling_energy, "air": led.air_energy,
            "inertia": float(dk[dk > 0].sum()), "traction": led.traction_energy}  # fmt: skip


def run_tractive(repeat: int) -> tuple[dict[str, Any], Any]:
    """tractive's figures on its own UDDS and HWFET (energies J, best time s) and the report."""
    from tractive.drive.cycles import load_cycle
    from tractive.drive.trip import follow_cycle
    from tractive.io.importers import import_fastsim

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        report = import_fastsim(VEHICLE_FILE)
    veh = report.vehicle
    from tractive.physics.vehicle import Vehicle

    chain = Vehicle(**{k: getattr(veh, k) for k in veh.model_fields_set if k != "engine"})
    out: dict[str, Any] = {}
    for key in CYCLES:
        cyc = load_cycle(key)
        _ = follow_cycle(veh, cyc, dt=1.0).ledger  # warm-up (numba cache, first-call costs)
        best, trip = best_of(repeat, partial(follow_cycle, veh, cyc, dt=1.0))
        led, tank = trip.ledger, trip.tank_energy
        fine = follow_cycle(veh, cyc, dt=0.1).ledger  # the step's share of the differences
        v = trip.trajectory["v"]
        out[key] = {
            "time_s": best,
            **road_load(veh, trip),
            "brake": led.brake_energy,
            "fuel": tank,
            "fuel_chain": follow_cycle(chain, cyc, dt=1.0).tank_energy,
            "aux": led.auxiliary_energy,
            "status": trip.status,
            "traction_fine": fine.traction_energy,
            "brake_fine": fine.brake_energy,
            "speed": v.tolist(),
        }
    return out, report


def run_tractive_bev(repeat: int) -> tuple[dict[str, Any], Any]:
    """tractive's figures for the battery-electric car (J, best time s) and the import report."""
    from tractive.drive.cycles import load_cycle
    from tractive.drive.trip import follow_cycle
    from tractive.io.importers import import_fastsim

    report = import_fastsim(BEV_FILE)
    veh = report.vehicle
    out: dict[str, Any] = {}
    for key in CYCLES:
        cyc = load_cycle(key)
        _ = follow_cycle(veh, cyc, dt=1.0).ledger
        best, trip = best_of(repeat, partial(follow_cycle, veh, cyc, dt=1.0))
        led = trip.ledger
        out[key] = {
            "time_s": best,
            "battery": led.battery_energy,
            "motor_loss": led.drive_loss_energy,
            "aux": led.auxiliary_energy,
            "brake": led.brake_energy,
            "status": trip.status,
            "battery_fine": follow_cycle(veh, cyc, dt=0.1).ledger.battery_energy,
        }
    return out, report


def run_tractive_hev(repeat: int) -> tuple[dict[str, Any], Any]:
    """tractive's figures for the imported hybrid (J, best time s) and the import report: the
    charge-balanced run (``follow_cycle_balanced``, SAE J1711) at dt = 1 s, and the same for
    the hand-written ``hybrid-car`` preset's fuel."""
    from tractive.drive.batch import follow_cycle_balanced
    from tractive.drive.cycles import load_cycle
    from tractive.io.importers import import_fastsim
    from tractive.physics.vehicle import preset

    report = import_fastsim(HEV_FILE)
    veh = report.vehicle
    out: dict[str, Any] = {}
    for key in CYCLES:
        cyc = load_cycle(key)
        trip = follow_cycle_balanced(veh, cyc, dt=1.0)  # warm-up; then the start SOC it found
        fixed = veh.replace(battery=veh.battery.replace(initial_soc=trip.initial_soc))
        best, trip = best_of(repeat, partial(follow_cycle_balanced, fixed, cyc, dt=1.0))
        led = trip.ledger
        tr = trip.trajectory
        out[key] = {
            "time_s": best,
            **road_load(veh, trip),
            "brake": led.brake_energy + led.electric_brake_energy,  # at the wheel, as FASTSim's
            "friction_brake": led.brake_energy,
            "fuel": trip.fuel_energy,
            "engine": led.engine_shaft_energy,
            "motor_loss": led.drive_loss_energy,
            "battery_loss": led.battery_loss_energy,
            "battery_out": float((np.maximum(tr["pbat"][1:], 0) * np.diff(tr["t"])).sum()),
            "engine_on_share": float(np.mean(tr["pfuel"][1:] > 0)),
            "aux": led.auxiliary_energy,
            "soc_start": trip.initial_soc,
            "soc_end": trip.final_soc,
            "status": trip.status,
            "preset_fuel": follow_cycle_balanced(preset("hybrid-car"), cyc, dt=1.0).fuel_energy,
        }
    return out, report


def table_rows(spec: tuple, ours: dict[str, float], theirs: dict[str, float]) -> list[tuple]:
    """(label, tractive kWh, FASTSim kWh, relative difference) per (key, label) of ``spec``
    (BEV_ROWS, HEV_ROWS); NaN where FASTSim's is 0."""
    rows = []
    for key, label in spec:
        a, b = float(ours[key]), float(theirs[key])
        rows.append((label, a / 3.6e6, b / 3.6e6, (a - b) / b if b else float("nan")))
    return rows


def bev_rows(ours: dict[str, float], theirs: dict[str, float]) -> list[tuple]:
    """:func:`table_rows` of BEV_ROWS."""
    return table_rows(BEV_ROWS, ours, theirs)


def _print_ours(spec: tuple, ours: dict[str, Any]) -> None:
    """tractive's side alone (no FASTSim), one line per (key, label) of ``spec``."""
    for k, label in spec:
        print(f"  {label:36s} {ours[k] / 3.6e6:13.5f} kWh")


def _print_bev(ours: dict[str, Any], theirs: dict[str, Any] | None) -> bool:
    """The battery-electric car's tables; True when the battery energy meets the goal."""
    ok = True
    for key in CYCLES:
        o = ours[key]
        print(f"\n{key.upper()}, battery-electric (tractive status {o['status']})")
        if theirs is None:
            _print_ours(BEV_ROWS, o)
            continue
        t = theirs["cycles"][key]
        rows = bev_rows(o, t)
        print(format_rows(rows))
        fine = (o["battery_fine"] - t["battery"]) / t["battery"]
        print(f"  battery, tractive at dt = 0.1 s: {fine * 100:+.3f} %; FASTSim met the trace: "
              f"{t['trace_met']}; run time FASTSim {t['time_s'] * 1e3:.3f} ms, tractive "
              f"{o['time_s'] * 1e3:.4f} ms")  # fmt: skip
        good = abs(rows[0][3]) <= GOAL_BATTERY
        print(f"  battery within {GOAL_BATTERY:.0%}: {'yes' if good else 'no'}")
        ok = ok and good
    return ok


def _print_hev(ours: dict[str, Any], theirs: dict[str, Any] | None) -> bool:
    """The hybrid's tables; True when its road-load energies meet the goal (the fuel is
    printed: the two energy managements differ, docs/validation.md)."""
    ok = True
    for key in CYCLES:
        o = ours[key]
        print(f"\n{key.upper()}, hybrid (tractive status {o['status']}, charge-balanced: SOC "
              f"{o['soc_start']:.4f} -> {o['soc_end']:.4f} of the window)")  # fmt: skip
        if theirs is None:
            _print_ours(HEV_ROWS, o)
            continue
        t = theirs["cycles"][key]
        rows = table_rows(HEV_ROWS, o, t)
        print(format_rows(rows))
        pre = (o["preset_fuel"] - t["fuel"]) / t["fuel"]
        print(f"  {'fuel, hand-written hybrid-car preset':36s} {o['preset_fuel'] / 3.6e6:13.5f} "
              f"{t['fuel'] / 3.6e6:13.5f} {pre * 100:+10.3f} %")  # fmt: skip
        print(f"  FASTSim: SOC {t['soc_start']:.4f} -> {t['soc_end']:.4f} of the capacity "
              f"(balance_soc, {t['soc_balance_iterations']} iterations), engine on "
              f"{t['engine_on_share']:.1%} of the steps (tractive {o['engine_on_share']:.1%}), "
              f"friction brake {t['friction_brake'] / 3.6e6:.5f} kWh (tractive "
              f"{o['friction_brake'] / 3.6e6:.5f}), met the trace: {t['trace_met']}; run "
              f"time FASTSim {t['time_s'] * 1e3:.3f} ms, tractive (balanced run) "
              f"{o['time_s'] * 1e3:.4f} ms")  # fmt: skip
        bad = [r[0] for r in rows if r[0] in ROAD_LOAD and not abs(r[3]) <= GOAL_ENERGY]
        print(f"  road-load energies within {GOAL_ENERGY:.1%}: "
              + (f"no: {', '.join(bad)}" if bad else "yes"))  # fmt: skip
        ok = ok and not bad
    return ok


def record_hev(theirs: dict[str, Any], path: Path) -> None:
    """Write FASTSim's hybrid figures as tests/data/fastsim/prius_fuel_fastsim.json."""
    cyc = theirs["cycles"]
    keys = ("fuel", "engine", "motor_loss", "battery_loss", "battery_out", "aux", "rolling",
            "air", "inertia", "traction", "brake", "friction_brake")  # fmt: skip
    data: dict[str, Any] = {
        "source": (
            f"FASTSim {theirs['version']} (PyPI {FASTSIM_PIN}, its own environment), resource "
            f"vehicle {HEV_FILE.name} (copied to tests/data/fastsim/) on its resource cycles "
            "udds.csv and hwfet.csv: fsim.SimDrive(fsim.Vehicle.from_file(the copy; the same "
            "vehicle as from_resource), fsim.Cycle.from_resource(name)).run(), the HEV's own "
            "charge-balanced run "
            "(sim_params.balance_soc true: FASTSim iterates the initial SOC); fuel = "
            "veh.pt_type.HEV.fc.history.energy_fuel_joules[-1], engine = fc energy_prop + "
            "energy_aux, motor_loss = em energy_loss, battery_loss = res energy_loss, aux = "
            "veh.history.energy_aux_joules; road load summed over the steps of veh.history as "
            "for the Fusion (traction and brake: the positive and negative parts of "
            "pwr_tractive, friction_brake: pwr_brake). Written once by "
            "`benchmarks/vs_fastsim.py --record-hev` (HEV_WORKER); FASTSim is not run in CI."
        ),
        "fastsim_version": theirs["version"],
        "soc_start": {k: c["soc_start"] for k, c in cyc.items()},
        "soc_end": {k: c["soc_end"] for k, c in cyc.items()},
    }
    for k in keys:
        data[f"{k}_energy_j"] = {c: cyc[c][k] for c in cyc}
    path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {path}")


def comparison_rows(ours: dict[str, float], theirs: dict[str, float]) -> list[tuple]:
    """(label, tractive kWh, FASTSim kWh, relative difference) per energy of ENERGY_ROWS and
    the fuel energies (FUEL_ROWS, each against FASTSim's engine map, when ``ours`` has them);
    the difference is (tractive − FASTSim)/FASTSim (NaN when FASTSim's is 0)."""
    rows = []
    for key, label in (*ENERGY_ROWS, *FUEL_ROWS):
        if key not in ours:
            continue
        a, b = float(ours[key]), float(theirs["fuel" if key.startswith("fuel") else key])
        rel = (a - b) / b if b else float("nan")
        rows.append((label, a / 3.6e6, b / 3.6e6, rel))
    return rows


def format_rows(rows: list[tuple]) -> str:
    """The side-by-side table as text."""
    lines = [f"  {'quantity':36s} {'tractive kWh':>13s} {'FASTSim kWh':>13s} {'difference':>11s}"]
    for label, a, b, rel in rows:
        lines.append(f"  {label:36s} {a:13.5f} {b:13.5f} {rel * 100:+10.3f} %")
    return "\n".join(lines)


def _print_cycle(key: str, ours: dict[str, Any], theirs: dict[str, Any] | None) -> bool:
    """One cycle's table; True when the road-load energies meet the goal."""
    print(f"\n{key.upper()} (tractive status {ours['status']})")
    if theirs is None:
        for label, value in ((lbl, ours[k]) for k, lbl in (*ENERGY_ROWS, *FUEL_ROWS)):
            print(f"  {label:36s} {value / 3.6e6:13.5f} kWh")
        print(f"  tractive run: {ours['time_s'] * 1e3:.4f} ms")
        return True
    rows = comparison_rows(ours, theirs)
    print(format_rows(rows))
    for key, label in (("traction", "traction"), ("brake", "brake")):
        a, b = ours[f"{key}_fine"], theirs[key]
        print(f"  {label + ', tractive at dt = 0.1 s':36s} {a / 3.6e6:13.5f} {b / 3.6e6:13.5f} "
              f"{(a - b) / b * 100:+10.3f} %")  # fmt: skip
    dv = np.max(np.abs(np.array(ours["speed"]) - np.array(theirs["speed"])))
    print(f"  largest speed difference of the two traces: {dv:.2e} m/s; FASTSim met the trace: "
          f"{theirs['trace_met']}; FASTSim's drag density {theirs['drag_density_min']:.6f}-"
          f"{theirs['drag_density_max']:.6f} kg/m³")  # fmt: skip
    ratio = theirs["time_s"] / ours["time_s"]
    print(f"  run time: FASTSim {theirs['time_s'] * 1e3:.3f} ms, tractive "
          f"{ours['time_s'] * 1e3:.4f} ms: {ratio:.0f}x (goal >= {GOAL_SPEEDUP:.0f}x)")  # fmt: skip
    bad = [r[0] for r in rows if r[0] in ROAD_LOAD and not abs(r[3]) <= GOAL_ENERGY]
    print(
        f"  road-load energies within {GOAL_ENERGY:.1%}: "
        + (f"no: {', '.join(bad)}" if bad else "yes")
    )
    fuel = next(r[3] for r in rows if r[0] == FUEL_ROWS[0][1])
    print(
        f"  fuel (engine model) within {GOAL_FUEL:.0%}: {'yes' if abs(fuel) <= GOAL_FUEL else 'no'}"
    )
    return not bad and abs(fuel) <= GOAL_FUEL


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20, help="runs per cycle (best is kept)")
    ap.add_argument("--venv", default=str(DEFAULT_VENV), help="environment for FASTSim")
    ap.add_argument("--skip-fastsim", action="store_true", help="tractive side only")
    ap.add_argument("--record-hev", metavar="JSON", help="write FASTSim's hybrid figures there")
    args = ap.parse_args(argv)
    ours, report = run_tractive(max(10 * args.repeat, 50))
    theirs: dict[str, Any] | None = None
    if not args.skip_fastsim:
        why = ensure_venv(Path(args.venv))
        if why:
            print(f"FASTSim not available: {why}; tractive side only")
        else:
            theirs = run_fastsim(Path(args.venv), args.repeat)
    v = report.vehicle
    eng = v.engine
    if eng is not None:
        print(f"engine: {eng.max_power:g} W, map of {len(eng.efficiency_map)} points over "
              f"power fraction, idle fuel {eng.idle_fuel_power:g} W, stop-start "
              f"{eng.stop_start}")  # fmt: skip
    print(f"vehicle {v.name}: Mtot {v.total_mass:.2f} kg, λ {v.rotating_mass_factor:.5f}, "
          f"cx·S {v.drag_area:.4f} m², r0 {v.rolling_coefficient}, ρ {v.air_density:.5f} kg/m³, "
          f"ηT {v.transmission_efficiency}, Paux {v.auxiliary_power:g} W")  # fmt: skip
    if theirs is not None:
        print(f"FASTSim {theirs['version']}; its resource and {VEHICLE_FILE.name} are the same "
              f"vehicle: {theirs['same_as_resource']}")  # fmt: skip
    ok = all(
        [_print_cycle(k, ours[k], None if theirs is None else theirs["cycles"][k]) for k in CYCLES]
    )
    bev, bev_report = run_tractive_bev(max(10 * args.repeat, 50))
    bev_theirs = None
    if theirs is not None:
        bev_theirs = run_fastsim(Path(args.venv), args.repeat, BEV_WORKER, BEV_FILE)
    d = bev_report.vehicle.electric_drive
    print(f"\nbattery-electric {bev_report.vehicle.name}: motor map over output-power fraction "
          f"{len(d.map.power_fraction)} points, generating at η(0) = {d.map.generating[0]}, "
          f"regen share {d.regen_share}, fade {d.fade_speed} m/s; FASTSim's resource and "
          f"{BEV_FILE.name} the same vehicle: "
          f"{None if bev_theirs is None else bev_theirs['same_as_resource']}")  # fmt: skip
    ok = _print_bev(bev, bev_theirs) and ok
    hev, hev_report = run_tractive_hev(max(args.repeat, 5))
    hev_theirs = None
    if theirs is not None:
        hev_theirs = run_fastsim(Path(args.venv), args.repeat, HEV_WORKER, HEV_FILE)
        if args.record_hev:
            record_hev(hev_theirs, Path(args.record_hev))
    h = hev_report.vehicle
    assert h.engine is not None and h.battery is not None
    print(
        f"\nhybrid {h.name}: hybrid = {h.hybrid}, engine {h.engine.max_power:g} W, motor "
        f"{h.max_power:g} W (FASTSim's map over output-power fraction), battery "
        f"{h.battery.capacity / 3.6e6:.4f} kWh usable, R {h.battery.pack_resistance:.4g} Ω, SOC "
        f"target {h.engine.soc_target:.4f} (window); FASTSim's resource and {HEV_FILE.name} "
        f"the same vehicle: {None if hev_theirs is None else hev_theirs['same_as_resource']}"
    )
    ok = _print_hev(hev, hev_theirs) and ok
    print(
        "\nfuel energy: tractive's engine model of the imported Fusion ([engine]: FASTSim's map "
        "of efficiency over output-power fraction, 0.10-0.36, propulsion + auxiliaries through "
        "the engine) and, for comparison, the old constant chain 'petrol' (efficiency 0.25), "
        "each against FASTSim's engine map."
    )
    print(
        "hybrid: tractive's charge-balanced fuel of the imported Prius against FASTSim's own "
        "SOC-balanced run; the rules differ (FASTSim's RGWDB drives with the motor first and "
        "runs the engine at its best-efficiency power to charge; tractive's parallel rule "
        "drives with the engine above the launch speed), docs/validation.md."
    )
    print(f"road-load energies within {GOAL_ENERGY:.1%}, fuel within {GOAL_FUEL:.0%} and the "
          f"battery-electric car's battery energy within {GOAL_BATTERY:.0%}: "
          f"{'PASS' if ok else 'FAIL'}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
