"""Validation against measured cars: published 0-60 mph times (``tests/data/validation/
accel_0_60.csv``, a copy of the project's shared validation data: vehicle data from NREL
FASTSim's database, times from instrumented magazine tests, see the README beside it).

Every car is built from its row with the defaults of its powertrain kind, nothing fitted to a
row: transmission efficiency 0.92 for engine cars and 0.98 for battery-electric cars (NREL
FASTSim's defaults for vehicles imported from the EPA test-car list), the adhesion defaults of
road vehicles (tyre on dry asphalt, ``data/adhesion.toml``), the row's driven wheels, and the
engine or motor power as a constant maximum power (seed §2.2.1; the motor power capped by the
battery's), reached through the power rise limit of NREL FASTSim's transient model (``RISE``:
engines 6 s from Pmax/6, motors 4 s from 0). Rotating mass: 0.10 for an engine car (seed
Tab. 2.3, car); a battery car has a single reduction and no gearbox, so FASTSim's default
wheels (4·0.815 kg·m²/(0.336 m)²/M, as the EPA importer). A battery car's motor also has its
constant-force range: at most ηT·Pmax/vb at the wheel up to the base speed vb
(``DEFAULT_BASE_SPEED``, 60 km/h, maker data).
The model's time is counted as the published one is: after a one-foot rollout (the clock starts
when the car has moved 0.3048 m, the convention of US magazine tests such as Car and Driver's,
``tractive.drive.accel.ROLLOUT_1FT``; a measurement definition, not a model constant).
Hybrids and plug-in hybrids are reported with the engine's power plus the battery-limited
motor's (a power split's limit), the fuel-cell car with its motor's power capped by fuel cell +
battery (a series powertrain); not asserted.

Measured on these 13 cars: median |error| 6.1 % over the 8 engine and battery-electric cars
(issue target 5 %, a strict xfail; 8.35 % without the power rise limit, 8.1 % before the two
battery-car defaults). The engine
cars keep the constant-power model (no gears or full-load curve: the rows do not give them);
the battery cars' errors follow the spread of the generic base speed and the masses of the
FASTSim rows (docs/validation.md explains each large error). The assertion guards that result.
The same code runs on the 26 other cars of FASTSim's own 0-60 benchmark
(``accel_0_60_fastsim_set.csv``): 4.6 % over all 26 engine and battery-electric cars of both
files (6.5 % without the power rise limit), where FASTSim 2.1.5 and 3.1 give 7.1 % and 6.5 %
(benchmarks/accel_vs_fastsim.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import tractive as T
from tractive.drive.accel import ROLLOUT_1FT, acceleration_run
from tractive.io.importers.powertrain import BEV_DEFAULTS, ENGINE_DEFAULTS, wheel_inertia_factor
from tractive.physics.powertrain import DEFAULT_BASE_SPEED

DATA = Path(__file__).parent / "data" / "validation" / "accel_0_60.csv"
OTHERS = DATA.with_name("accel_0_60_fastsim_set.csv")
"""The other 26 cars of FASTSim's own 0-60 benchmark, from FASTSim's database (README)."""
MPH60 = 60 * 0.44704
DRIVE = {"FWD": "front", "RWD": "rear", "AWD": "all"}
ETA = {"Conv": 0.92, "BEV": 0.98}  # FASTSim defaults (conventional, BEV)
ETA_OTHER = 0.95  # FASTSim default for hybrids
RISE = {
    "Conv": (ENGINE_DEFAULTS["power_rise_time"], ENGINE_DEFAULTS["power_rise_floor"]),
    "BEV": (BEV_DEFAULTS["power_rise_time"], 0.0),
}
"""Power rise limit (time to Pmax τ, floor as a share of Pmax) by kind, the importers' defaults
of the kind (``tractive.io.importers.powertrain``), NREL FASTSim's transient limit: engines as
FASTSim 3.1's fuel converter (``pwr_ramp_lag`` 6 s, FASTSim's default ``fc_sec_to_peak_pwr``;
``pwr_out_max_init`` = Pmax/τ, as in its resource vehicles, e.g. the 2012 Ford Fusion's
21.75 kW of 130.5 kW), electric motors as FASTSim 2's (``mc_sec_to_peak_pwr`` 4 s, from the
power of the step before, no floor; FASTSim 3 has none)."""
LAMBDA_CAR = 0.10  # seed Tab. 2.3, car (an engine car: gearbox and engine inertia included)


def vehicle_of(row: pd.Series) -> T.Vehicle:
    """The car of one row with its powertrain kind's defaults (module docstring)."""
    kind = row.powertrain
    if kind == "Conv":
        power = row.engine_kw
    elif kind == "BEV":
        power = min(row.motor_kw, row.battery_kw)
    elif kind == "FCEV":  # series: the fuel cell and the battery feed the one traction motor
        power = min(row.motor_kw, row.engine_kw + row.battery_kw)
    else:  # power split / parallel: the engine's power plus what the battery lets the motor add
        power = row.engine_kw + min(row.motor_kw, row.battery_kw)
    eta = ETA.get(kind, ETA_OTHER)
    bev: dict[str, object] = {}
    if kind == "BEV":
        # single reduction, no gearbox: FASTSim's wheels (as the EPA importer), and the motor's
        # constant-force range up to the base speed vb (physics.powertrain.DEFAULT_BASE_SPEED)
        bev = {
            "rotating_mass_factor": wheel_inertia_factor(row.mass_kg),
            "max_tractive_force": f"{eta * power * 1e3 / DEFAULT_BASE_SPEED} N",
        }
    rise = RISE.get(kind)
    if rise is not None:
        bev["power_rise_time"], bev["power_rise_floor"] = rise
    return T.Vehicle(
        name=row.vehicle,
        category="road",
        empty_mass=f"{row.mass_kg} kg",
        max_power=f"{power} kW",
        transmission_efficiency=eta,
        rotating_mass_factor=bev.pop("rotating_mass_factor", LAMBDA_CAR),
        drag_coefficient=row.drag_coef,
        frontal_area=f"{row.frontal_area_m2} m^2",
        rolling_coefficient=row.rolling_coef,
        drive=DRIVE[row.drive],
        line_speed="200 km/h",
        **bev,
    )


def run_file(path: Path) -> pd.DataFrame:
    """Every car of a file of the format of ``accel_0_60.csv``: model and published time."""
    rows = []
    for _, row in pd.read_csv(path).iterrows():
        run = acceleration_run(vehicle_of(row), MPH60, dt=0.02, rollout=ROLLOUT_1FT)
        rows.append(
            {
                "vehicle": row.vehicle,
                "powertrain": row.powertrain,
                "model_s": run.time,
                "published_s": row.published_0_60_s,
                "error": run.time / row.published_0_60_s - 1.0,
                "first_limit": run.bands["limit"].iloc[0],
            }
        )
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def results() -> pd.DataFrame:
    return run_file(DATA)


def main_cars(results: pd.DataFrame) -> pd.DataFrame:
    """The engine and battery-electric cars (the hybrids and the fuel-cell car are reported)."""
    main = results[results["powertrain"].isin(["Conv", "BEV"])]
    assert len(main) > 0, "no engine or battery-electric car in the file"
    return main


def test_validation_accel_0_60_against_published_times(results: pd.DataFrame) -> None:
    """Median |error| over engine and battery-electric cars against the published 0-60 mph
    times after the one-foot rollout: regression guard (measured 6.1 %, guarded at 6.5 %; 8.35 %
    without the power rise limit; 8.1 % before the BEVs got their single-reduction rotating
    mass and the motor's constant-force range, see docs/validation.md); every car reaches
    60 mph."""
    med = float(np.median(np.abs(main_cars(results)["error"])))
    print(results.round(3).to_string())
    assert med <= 0.065, med
    assert np.all(np.isfinite(results["model_s"]))


@pytest.mark.xfail(strict=True, reason="issue 10 target not met by the documented defaults")
def test_validation_accel_median_error_within_5_percent(results: pd.DataFrame) -> None:
    """Issue 10 item 6: median |error| <= 5 % over the engine and battery-electric cars."""
    assert float(np.median(np.abs(main_cars(results)["error"]))) <= 0.05


def test_validation_accel_first_band_is_traction_limited(results: pd.DataFrame) -> None:
    """At a standing start every car of the file is limited by a force (adhesion or the
    motor's force limit) or by the power rise limit, never by the full power (ηT·P/v grows
    without bound as v → 0): the slow i-MiEV on the motor's force limit (ηT·Pmax/vb below the
    adhesion limit), the front-driven Bolt on adhesion, the Corolla on its engine's power
    rising from Pmax/6, the 300 kW all-wheel-drive XC40 on its motors' power rising from 0."""
    assert set(results["first_limit"]) <= {"adhesion", "motor force", "power rise"}
    first = results.set_index("vehicle")["first_limit"]
    expected = {"2016 MITSUBISHI i-MiEV": "motor force", "2017 CHEVROLET Bolt": "adhesion",
                "2022 Volvo XC40 Recharge twin": "power rise",
                "2016 TOYOTA Corolla 4cyl 2WD": "power rise"}  # fmt: skip
    for car, limit in expected.items():
        if car in first.index:  # the cars of the shipped file (the code also runs on others)
            assert first[car] == limit, car


def test_validation_accel_on_the_26_other_cars_of_fastsims_benchmark(
    results: pd.DataFrame,
) -> None:
    """Published 0-60 mph times of the 26 other cars of NREL FASTSim's own benchmark
    (``accel_0_60_fastsim_set.csv``, rows of FASTSim's database, README), the same code and
    defaults: median |error| over the 26 engine and battery-electric cars of both files
    (measured 4.6 %, 6.5 % without the power rise limit; FASTSim 2.1.5 7.1 % and FASTSim 3.1
    6.5 % on the same cars and rows, benchmarks/accel_vs_fastsim.py); regression guard 5 %,
    and 4.5 % over the 18 of this file (measured 4.3 %, 6.1 % without; FASTSim 5.7 % and
    6.3 %)."""
    others = run_file(OTHERS)
    print(others.round(3).to_string())
    both = pd.concat([results, others], ignore_index=True)
    assert len(set(both["vehicle"])) == len(both)  # no car in both files
    assert float(np.median(np.abs(main_cars(others)["error"]))) <= 0.045
    assert float(np.median(np.abs(main_cars(both)["error"]))) <= 0.05
    assert np.all(np.isfinite(both["model_s"]))
