"""Unit parsing at the edges (pint)."""

import numpy as np
import pytest

from tractive.errors import ParameterError
from tractive.units import format_quantity, in_unit, parse_list, parse_quantity


@pytest.mark.parametrize(
    ("text", "unit", "expected"),
    [
        ("50 km/h", "m/s", 50 / 3.6),
        ("50km/h", "m/s", 50 / 3.6),
        ("12 t", "kg", 12000.0),
        ("250 kW", "W", 250000.0),
        ("5 %", "dimensionless", 0.05),
        ("5%", "dimensionless", 0.05),
        ("600/h", "1/s", 600 / 3600),
        ("100 ms", "s", 0.1),
        ("1.2 m/s^2", "m/s**2", 1.2),
        ("3 ‰", "dimensionless", 0.003),
        ("0.5", "m", 0.5),
        (7, "kg", 7.0),
    ],
)
def test_parse_quantity(text, unit, expected):
    assert parse_quantity(text, unit, "x") == pytest.approx(expected, rel=1e-12)


def test_wrong_dimension_names_field():
    with pytest.raises(ParameterError, match=r"^empty_mass: '12 m' has the wrong dimension"):
        parse_quantity("12 m", "kg", "empty_mass")


def test_garbage_names_field():
    with pytest.raises(ParameterError, match="line_speed: cannot read"):
        parse_quantity("fast", "m/s", "line_speed")
    with pytest.raises(ParameterError, match="line_speed"):
        parse_quantity(True, "m/s", "line_speed")


def test_parse_list_and_format():
    assert parse_list("0,5%,10%,18%", "dimensionless", "grades") == pytest.approx(
        [0, 0.05, 0.10, 0.18]
    )
    with pytest.raises(ParameterError, match="grades"):
        parse_list(" , ", "dimensionless", "grades")
    # an empty list names the unit a bare number is read in (was "in dimensionless")
    with pytest.raises(ParameterError, match=r"quantities in %$"):
        parse_list("", "dimensionless", "grades", bare_unit="percent")
    assert format_quantity(13.888889, "m/s", "km/h") == "50 km/h"
    # an empty item is a value left out, not a shorter list (found by a fuzz: it was dropped)
    for text, item in (("1,2,,3", 3), ("1,", 2), (",1", 1)):
        with pytest.raises(ParameterError, match=rf"grades: item {item} of .* is empty"):
            parse_list(text, "dimensionless", "grades")


# ---- the units policy of the Python API (docs/units.md) ------------------------------------------
QUANTITY_PARAMS = {
    "speed", "line_speed", "free_speed", "v_follower", "v_leader", "reaction_time", "dt",
    "emergency_deceleration", "failure_deceleration", "vehicle_length", "flow", "density",
    "jam_density", "arrival_rate", "duration", "red_time", "buffer_length", "train_length",
    "dwell_time", "grade", "max_power", "total_mass", "frontal_area", "time_headway", "gap",
}  # fmt: skip


def test_every_public_function_with_a_quantity_takes_units():
    """One helper for all: each public function of the physics and traffic modules that has a
    parameter named like a quantity is declared with @quantities for it."""
    import inspect

    from tractive.drive import batch, trip
    from tractive.physics import forces
    from tractive.traffic import arrivals, capacity, flow, los, modes, monte_carlo, rail, spacing

    missing = []
    for mod in (
        arrivals,
        batch,
        capacity,
        flow,
        forces,
        los,
        modes,
        monte_carlo,
        rail,
        spacing,
        trip,
    ):
        for name, fn in vars(mod).items():
            if name.startswith("_") or not inspect.isfunction(fn):
                continue
            if fn.__module__ != mod.__name__:
                continue
            params = set(inspect.signature(fn).parameters) & QUANTITY_PARAMS
            declared = set(getattr(fn, "__tractive_units__", {}))
            if params - declared:
                missing.append(f"{mod.__name__}.{name}: {sorted(params - declared)}")
    assert not missing, missing


def test_one_unit_per_quantity_name():
    """Every @quantities declaration in the package gives a parameter the unit QUANTITY_UNITS
    names for it (one name, one unit), and the names form reads the units from that table."""
    import importlib
    import inspect
    import pkgutil

    import tractive
    from tractive.units import QUANTITY_UNITS, quantities

    declared: dict[str, dict[str, str]] = {}
    for info in pkgutil.walk_packages(tractive.__path__, "tractive."):
        if info.name.startswith("tractive.cli") or info.name.endswith("reference"):
            continue
        for name, obj in vars(importlib.import_module(info.name)).items():
            for fn in [obj, *(vars(obj).values() if inspect.isclass(obj) else ())]:
                units = getattr(getattr(fn, "__func__", fn), "__tractive_units__", None)
                if units is not None:
                    declared[f"{info.name}.{name}"] = units
    assert len(declared) > 50
    other = {
        f"{where}({param}={unit!r})": QUANTITY_UNITS[param]
        for where, units in declared.items()
        for param, unit in units.items()
        if param in QUANTITY_UNITS and QUANTITY_UNITS[param] != unit
    }
    assert not other, other

    @quantities("line_speed", "grade", band="km/h")
    def f(line_speed: float, grade: float, band: float) -> tuple[float, float, float]:
        return line_speed, grade, band

    assert f.__tractive_units__ == {"line_speed": "m/s", "grade": "dimensionless", "band": "km/h"}
    assert f("36 km/h", "5 %", "2 km/h") == pytest.approx((10.0, 0.05, 2.0))


def test_api_strings_and_pint_quantities_equal_si():
    import tractive as tv
    from tractive import microsim
    from tractive.traffic import arrivals, flow, rail, spacing
    from tractive.units import registry

    q = registry().Quantity
    assert flow.greenshields_capacity("90 km/h", "100/km").capacity == pytest.approx(
        flow.greenshields_capacity(25.0, 0.1).capacity
    )
    assert flow.greenshields_capacity(q(90, "km/h"), q(100, "1/km")).capacity == pytest.approx(
        25.0 * 0.1 / 4
    )
    assert arrivals.overflow_probability("600 veh/h", "30 s", 10) == pytest.approx(
        arrivals.overflow_probability(600 / 3600, 30.0, 10)
    )
    assert spacing.safe_distance("72 km/h", q(20, "m/s"), "1 s", "3 m/s^2", 2.0) == pytest.approx(
        spacing.safe_distance(20.0, 20.0, 1.0, 3.0, 2.0)
    )
    assert rail.rail_line_capacity("80 km/h", 1.4, "120 m", dwell_time="0.5 min").headway == (
        pytest.approx(rail.rail_line_capacity(80 / 3.6, 1.4, 120.0, dwell_time=30.0).headway)
    )
    arr = flow.flow_from_density(q(np.array([10.0, 20.0]), "1/km"), "36 km/h")
    assert np.allclose(arr, [0.1, 0.2])
    assert tv.Route.simple("3 km", speed_limit="54 km/h").speed_limits[0] == pytest.approx(15.0)
    light = microsim.TrafficLight("1.2 km", "0.5 min", q(40, "s"))
    assert (light.position, light.red, light.green) == (1200.0, 30.0, 40.0)
    a = tv.simulate("tram", "tram-line", dt="100 ms").summary()["running_time_s"]
    b = tv.simulate("tram", "tram-line", dt=0.1).summary()["running_time_s"]
    assert a == b


def test_angles_are_not_taken_as_grades():
    """pint counts degrees as dimensionless: '20 deg' would become 0.349, not tan 20° = 0.364."""
    with pytest.raises(ParameterError, match="grade: '20 deg' is an angle"):
        parse_quantity("20 deg", "dimensionless", "grade")


def test_errors_are_requoted_for_veh_units_too():
    err = ParameterError("density", "must be >= 0 veh/m (got -0.001)")
    assert str(in_unit(err, "1/m", "veh/km")) == "density: must be >= 0 veh/km (got -1 veh/km)"


def test_interval_ranges_are_requoted_in_the_users_unit():
    """A range written as an interval ("[0, 86400] s") is quoted in the unit the value was
    given in, both ends, as the value after "got"."""
    err = ParameterError("late", "must be in [0, 86400] s (got -60 s)")
    assert str(in_unit(err, "s", "min")) == "late: must be in [0, 1440] min (got -1 min)"
    err = ParameterError("rollout", "must be in (0, 10] m (got 12.192 m)")
    assert str(in_unit(err, "m", "ft")) == "rollout: must be in (0, 32.808] ft (got 40 ft)"


def test_same_inputs_takes_the_parameters_of_its_base():
    """A function derived with same_inputs shows its base's signature and units, fills in the
    defaults, converts units and refuses what the base's signature refuses."""
    import inspect

    from tractive.units import quantities, same_inputs

    @quantities("line_speed", "train_length")
    def base(line_speed: float, train_length: float, aspects: int = 3) -> float:
        return line_speed

    @same_inputs(base)
    def derived(v: float, lt: float, n: int) -> tuple[float, float, int]:
        return v, lt, n

    assert inspect.signature(derived).parameters == inspect.signature(base).parameters
    assert derived.__tractive_units__ == base.__tractive_units__  # type: ignore[attr-defined]
    assert derived(10.0, 100.0) == (10.0, 100.0, 3)
    assert derived(10.0, 100.0, 4) == (10.0, 100.0, 4)
    assert derived("36 km/h", train_length="0.1 km", aspects=5) == pytest.approx((10.0, 100.0, 5))
    assert derived(10.0, aspects=4, train_length=100.0) == (10.0, 100.0, 4)
    with pytest.raises(TypeError):
        derived(10.0)
    with pytest.raises(TypeError):
        derived(10.0, 100.0, line_speed=5.0)  # type: ignore[misc]
    with pytest.raises(TypeError):
        derived(10.0, 100.0, gauge=1.435)  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        derived(10.0, 100.0, 3, 4)  # type: ignore[call-arg]


UNIT_TEXTS = ["50 km/h", "12 t", "250 kW", "5 %", "3 ‰", "1.2 m/s^2", "30 mph", "20 degC", "1 kWh"]


def test_cached_unit_registry_converts_as_the_parsed_one(tmp_path, monkeypatch):
    """pint's cache of its parsed definitions (a start 0.2-0.4 s faster) gives the same
    conversions as parsing the definitions file; an unusable cache folder (here a file) falls
    back to parsing, and an empty TRACTIVE_UNIT_CACHE uses no cache."""
    from tractive import units

    def convert(folder: str) -> list[float]:
        monkeypatch.setenv(units.UNIT_CACHE_ENV, folder)
        ureg = units._new_registry()
        return [float(ureg.Quantity(t).to_base_units().magnitude) for t in UNIT_TEXTS]

    plain = convert("")
    assert convert(str(tmp_path / "cache")) == plain  # writes the cache
    assert any((tmp_path / "cache").iterdir())
    assert convert(str(tmp_path / "cache")) == plain  # reads it
    (tmp_path / "file").write_text("not a folder")
    assert convert(str(tmp_path / "file")) == plain


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("2 3", "one number and a unit"),  # pint multiplied: 6
        ("2*3", "one number and a unit"),
        ("12/2", "one number and a unit"),  # 6
        ("2;3", "one number and a unit"),
        ("2,5", "decimal point"),  # read as 25
        ("1,000", "decimal point"),
        ("1:20", "one number and a unit"),  # 20
        ("2 %%", "stand alone"),  # 0.02 %
        ("85 % kW", "stand alone"),  # 0.85 kW
        ("1.3 t 2", "one number and a unit"),  # 2.6 t
        ("15 kWh/100km", "one number and a unit"),  # pint: (kWh/100)·km
        ("km/h", "no number"),
    ],
)
def test_a_quantity_pint_would_misread_is_refused(text, why):
    """Found by an audit: pint reads a second number as a factor, a decimal comma as nothing
    and ``%`` beside another unit as 0.01: ``--grade "2,5"`` ran at 25 %, ``"2 3"`` at 6 %."""
    with pytest.raises(ParameterError, match=why):
        parse_quantity(text, "dimensionless" if "W" not in text and " t" not in text else "W", "x")


@pytest.mark.parametrize(
    ("text", "unit", "si"),
    [
        ("50 km/h", "m/s", 50 / 3.6),
        ("5 %", "dimensionless", 0.05),
        ("600/h", "1/s", 1 / 6),
        ("3 ‰", "dimensionless", 0.003),
        ("0.5 m/s^2", "m/s**2", 0.5),
        ("2.2 m²", "m**2", 2.2),
        ("1e5 W", "W", 1e5),
        ("−5 %", "dimensionless", -0.05),
        ("12 1/s", "1/s", 12.0),
        ("0.3984 N*s^2/m^2", "N*s**2/m**2", 0.3984),
        ("1 lbf/mph**2", "N*s**2/m**2", 22.25838),
    ],
)
def test_the_usual_forms_still_read(text, unit, si):
    assert parse_quantity(text, unit, "x") == pytest.approx(si, rel=1e-6)
