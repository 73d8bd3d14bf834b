"""The rail signalling defaults (data/rail_signalling.toml): one value each, with its source, the
same in the library, `tractive capacity rail`, the web API's schema and the page."""

import inspect
import json
import re
from importlib import resources

import pytest
import typer
from typer.testing import CliRunner

from tractive.cli import app
from tractive.cli.capacity import capacity_app
from tractive.traffic import modes, rail
from tractive.traffic.signalling import SIGNALLING, default, default_text
from tractive.units import parse_quantity
from tractive.web.schemas import RailIn

NAMES = ("sighting_margin", "system_delay", "safety_margin")
CLI_OPTION = {"sighting_margin": "sighting_margin", "system_delay": "system_delay",
              "safety_margin": "margin"}  # fmt: skip


def test_each_default_has_a_unit_and_a_source():
    assert set(SIGNALLING) == set(NAMES)
    le = SIGNALLING["sighting_margin"]
    assert (le.value, le.unit) == (150.0, "m") and "seed §2.5.5" in le.source  # "LE 150m"
    for name in NAMES:
        d = SIGNALLING[name]
        assert d.source and parse_quantity(d.text, d.unit, name) == d.value == default(name)
    # no published value was found for the CBTC values: they say so
    for name in ("system_delay", "safety_margin"):
        assert SIGNALLING[name].source.startswith("assumption")


def _library_defaults():
    """(function, parameter, default) of every rail function taking a signalling default."""
    for fn in (rail.fixed_block_headway_distance, rail.fixed_block_headway,
               rail.fixed_block_capacity, rail.fixed_block_optimum, rail.moving_block_headway,
               rail.rail_line_capacity):  # fmt: skip
        for name, p in inspect.signature(fn).parameters.items():
            if name in NAMES:
                yield fn.__name__, name, p.default


def test_library_cli_web_and_page_agree():
    seen = {name for _, name, _ in _library_defaults()}
    assert seen == set(NAMES)
    for fn, name, value in _library_defaults():
        assert value == default(name), (fn, name)
    assert {k: rail.RAIL_DEFAULTS[k] for k in NAMES} == {k: default(k) for k in NAMES}
    command = typer.main.get_command(capacity_app).commands["rail"]
    # the options default to None (an option of the other signalling is refused when given)
    # and show the library's default, which the command fills in
    options = {p.name: p.show_default for p in command.params}
    fields = RailIn.model_fields
    for name in NAMES:
        assert options[CLI_OPTION[name]] == default_text(name)
        assert fields[name].default == default_text(name)
    # the microsimulation's fixed-block classes see the signal LE before it, as the capacity does
    from tractive.microsim.model import VehicleClass

    train = VehicleClass("metro", "metro", law="fixed-block")
    assert train.LE == default("sighting_margin") == train.law_record()["sight"]
    # the page's sliders take these three from the API's schema (null default in capacity.js)
    js = (resources.files("tractive") / "web" / "static" / "capacity.js").read_text("utf-8")
    assert 'schema: "RailIn"' in js
    for name in NAMES:
        row = re.search(rf'\["{name}", [^\]]*\]', js)
        assert row and row.group(0).endswith(", null]"), row


def test_cli_moving_block_uses_the_library_default():
    res = CliRunner().invoke(app, ["capacity", "rail", "--signalling", "moving-block", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    ref = rail.rail_line_capacity(80 / 3.6, 1.4, 120.0, signalling="moving-block")
    assert out["capacity_trains_per_h"] == pytest.approx(ref.trains_per_hour, rel=1e-12)
    # the closed form TH = (TE·v + v²/(2aE) + margin + LT)/v with the file's TE and margin
    v = 80 / 3.6
    th = (default("system_delay") * v + v * v / 2.8 + default("safety_margin") + 120.0) / v
    assert out["headway_s"] == pytest.approx(th, rel=1e-12)


def test_modes_take_the_signalling_defaults():
    """No mode states a value of its own that the signalling file already gives with its
    source (metro-cbtc's unsourced 2 s system delay went: it takes the file's)."""
    m = modes._modes()
    assert "system_delay" not in m["metro-cbtc"] and "safety_margin" not in m["metro-cbtc"]
    assert "sighting_margin" in m["metro-fixed-block"]
    for name, mode in m.items():
        if mode["law"] == "moving-block":
            assert "reaction_time" not in mode, name  # the CBTC delay is system_delay
    # the CBTC metro's capacity is the moving-block closed form with the file's TE and margin
    import tractive as tv

    metro = tv.preset("metro")
    row = modes.compare_modes(["metro-cbtc"]).iloc[0]
    ref = rail.rail_line_capacity(
        metro.line_speed, metro.emergency_deceleration, metro.vehicle_length,
        signalling="moving-block", system_delay=default("system_delay"),
        safety_margin=default("safety_margin"), dwell_time=30.0,
        acceleration=metro.comfort_acceleration,
    )  # fmt: skip
    assert row["capacity_veh_per_h"] == pytest.approx(ref.capacity * 3600.0, rel=1e-12)


@pytest.mark.parametrize("speed", ["0 km/h", "0", "-5 km/h"])
def test_spacing_line_speed_zero_or_negative_is_an_error(speed):
    res = CliRunner().invoke(app, ["capacity", "spacing", "--line-speed", speed, "--json"])
    assert res.exit_code == 2
    err = json.loads(res.stdout)["error"]
    assert err["field"] == "line_speed" and "> 0 km/h" in err["message"]
