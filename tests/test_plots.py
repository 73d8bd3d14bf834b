"""Plots that cannot mislead (issue 8): colour scales of at least 5 km/h, light phases as bands,
the rail plot shows the numbers `capacity rail` prints, plain tick labels, km for long lines."""

import dataclasses
import itertools
import json

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.patches import Rectangle
from typer.testing import CliRunner

import tractive as tv
from tractive import microsim as ms
from tractive.cli import app
from tractive.errors import ParameterError
from tractive.microsim import layout as M
from tractive.microsim.laws import _light_red
from tractive.plots import _style
from tractive.plots.capacity import plot_min_spacing_flow, plot_modes, plot_rail_capacity
from tractive.plots.microsim import light_phases, plot_detectors, plot_time_space
from tractive.plots.trip import plot_energy, plot_force_diagram, plot_losses, plot_profile
from tractive.traffic import modes, rail

CAR = tv.preset("car")
V50 = 50 / 3.6


def driver():
    return ms.VehicleClass(
        name="car",
        vehicle=CAR,
        law="driver",
        reaction_time=1.0,
        emergency_deceleration=3.0,
        failure_deceleration=5.0,
    )


@pytest.fixture(scope="module")
def platoon():
    """20 cars released at 50 km/h, all at the line speed: a uniform speed field on 5 km."""
    sc = ms.Scenario(
        route=tv.Route.simple(5000.0, speed_limit=V50),
        classes=(driver(),),
        demand=ms.Demand(kind="platoon", vehicles=20, initial_speed=V50),
        duration=120.0,
        dt=0.5,
        detectors=(1000.0,),
        interval=20.0,
        trajectories=True,
        trajectory_every=1,
    )
    return ms.run(sc)


LIGHT = ms.TrafficLight(position=1200.0, red=20.0, green=35.0, offset=7.0)


@pytest.fixture(scope="module")
def street():
    """Poisson cars at a fixed-time light on 1.6 km (red 20 s, green 35 s, offset 7 s)."""
    sc = ms.Scenario(
        route=tv.Route.simple(1600.0, speed_limit=V50),
        classes=(driver(),),
        demand=ms.Demand(kind="flow", flow=600 / 3600, headways="poisson", seed=3),
        duration=300.0,
        dt=0.5,
        lights=(LIGHT,),
        detectors=(600.0,),
        interval=60.0,
        trajectories=True,
        trajectory_every=2,
    )
    return ms.run(sc)


def speed_collection(fig):
    (lc,) = [c for c in fig.axes[0].collections if isinstance(c, LineCollection)]
    return lc


def offsets(fig):
    """Offset / multiplier texts of every axis of a drawn figure."""
    fig.canvas.draw()
    return [
        axis.get_major_formatter().get_offset()
        for ax in fig.axes
        for axis in (ax.xaxis, ax.yaxis)
        if axis.get_scale() == "linear"
    ]


# ---- colour scale: never narrower than 5 km/h; a uniform field in one colour ----------------
def test_platoon_at_one_speed_has_a_colour_bar_of_at_least_5_kmh_in_one_colour(platoon):
    tr = platoon.trajectories
    v_kmh = tr["speed_mps"].to_numpy() * 3.6
    assert np.ptp(v_kmh) < 1e-6  # one speed up to rounding: the field of the issue
    fig = plot_time_space(platoon)
    lc = speed_collection(fig)
    lo, hi = lc.norm.vmin, lc.norm.vmax
    assert hi - lo >= 5.0  # km/h, the documented minimum span
    assert lo <= v_kmh.min() and hi >= v_kmh.max()
    colours = lc.get_array()
    assert np.unique(colours).size == 1  # one colour
    assert "uniform speed 50.0 km/h" in fig.axes[0].get_title()
    cbar_lo, cbar_hi = fig.axes[1].get_ylim()  # the colour bar shows the same span
    assert cbar_hi - cbar_lo == pytest.approx(hi - lo)
    plt.close(fig)


def test_a_varied_field_keeps_its_full_range_and_colours(street):
    v_kmh = street.trajectories["speed_mps"].to_numpy() * 3.6
    assert np.ptp(v_kmh) > 20.0  # cars stop at the light
    fig = plot_time_space(street)
    lc = speed_collection(fig)
    assert lc.norm.vmin <= v_kmh.min() + 1e-9 and lc.norm.vmax >= v_kmh.max() - 1e-9
    assert np.unique(lc.get_array()).size > 10
    assert "uniform" not in fig.axes[0].get_title()
    plt.close(fig)


def test_color_range_widens_narrow_fields_about_their_centre():
    lo, hi, uniform = _style.speed_range([50.0, 50.0 + 1e-12])
    assert (lo, hi, uniform) == pytest.approx((47.5, 52.5, True))
    lo, hi, uniform = _style.speed_range([0.0, 1.0])  # not below 0 km/h
    assert (lo, hi, uniform) == (0.0, 5.0, False)
    lo, hi, uniform = _style.speed_range([10.0, 40.0])  # wide enough: unchanged
    assert (lo, hi, uniform) == (10.0, 40.0, False)


def test_detector_speed_axis_spans_5_kmh_and_has_no_offset(platoon):
    """A detector speed series of 50 km/h with rounding noise (the issue's 1e-12 axis)."""
    det = platoon.detectors.copy()
    noise = 1e-12 * np.arange(len(det))
    det["time_mean_speed_kmh"] = 50.0 - noise
    fig = plot_detectors(dataclasses.replace(platoon, detectors=det))
    lo, hi = fig.axes[1].get_ylim()
    assert hi - lo >= 5.0
    assert fig.axes[0].get_ylim()[0] == 0.0  # flow from 0
    assert "uniform speed 50.0 km/h" in fig.axes[0].get_title()
    assert set(offsets(fig)) == {""}
    plt.close(fig)


# ---- no offset notation, km for long distances ----------------------------------------------
def test_plain_tick_labels_remove_the_offset_a_default_axis_shows():
    fig, ax = plt.subplots()
    ax.plot([0.0, 1.0], [1e6, 1e6 + 1.0])
    fig.canvas.draw()
    assert ax.yaxis.get_major_formatter().get_offset() != ""  # matplotlib's default: "+1e6"
    _style.finish(fig, None)
    assert offsets(fig) == ["", ""]
    assert "1000000" in ax.yaxis.get_ticklabels()[1].get_text().replace(",", "")
    plt.close(fig)


def test_every_plot_has_plain_axes(platoon, street):
    trip = tv.simulate(tv.preset("electric-bus"), tv.route_preset("demo-urban"))
    figs = [
        plot_time_space(platoon),
        plot_time_space(street),
        plot_detectors(platoon),
        plot_detectors(street),
        plot_profile(trip),
        plot_energy(trip),
        plot_losses(tv.follow_cycle("bev-car", "udds")),
        plot_force_diagram(tv.force_diagram(tv.preset("urban-bus"), [0, 0.05, 0.10])),
        plot_min_spacing_flow(0.5, 3.0, 5.0, 3.0),
        plot_rail_capacity(80 / 3.6, 1.4, 120.0, dwell_time=30.0),
        plot_modes(modes.compare_modes()),
    ]
    for fig in figs:
        assert set(offsets(fig)) == {""}, fig.axes[0].get_title()
        for ax in fig.axes:
            for label in (ax.get_xlabel(), ax.get_ylabel()):
                assert not label or "[" in label, label  # a unit in every axis label
        plt.close(fig)
    # the modes keep their names as tick labels
    fig = plot_modes(modes.compare_modes())
    fig.canvas.draw()
    names = [t.get_text().split("\n")[0] for t in fig.axes[0].get_yticklabels()]
    assert names == list(modes.compare_modes()["mode"])  # (and a station's dwell below)
    plt.close(fig)


def test_long_distances_in_km_short_in_m(platoon, street):
    fig = plot_time_space(platoon)  # 5 km
    assert "[km]" in fig.axes[0].get_ylabel()
    assert fig.axes[0].get_ylim() == pytest.approx((0.0, 5.0))
    plt.close(fig)
    fig = plot_time_space(street)  # 1.6 km
    assert "[m]" in fig.axes[0].get_ylabel()
    assert fig.axes[0].get_ylim() == pytest.approx((0.0, 1600.0))
    plt.close(fig)
    trip = tv.simulate(tv.preset("electric-bus"), tv.route_preset("demo-urban"))
    fig = plot_profile(trip)
    ax2 = fig.axes[1]
    assert "[km]" in ax2.get_ylabel()
    (line,) = ax2.get_lines()[:1]
    end_km = trip.to_pandas()["position_m"].iloc[-1] / 1000.0
    assert line.get_ydata()[-1] == pytest.approx(end_km)
    plt.close(fig)


# ---- light phases as red/green bands --------------------------------------------------------
def test_time_space_draws_each_light_as_red_and_green_bands(street):
    fig = plot_time_space(street)
    ax = fig.axes[0]
    bands = [p for p in ax.patches if isinstance(p, Rectangle) and p.get_gid()]
    red = sorted((p for p in bands if p.get_gid() == "light-red"), key=lambda p: p.get_x())
    green = sorted((p for p in bands if p.get_gid() == "light-green"), key=lambda p: p.get_x())
    assert red and green
    for p in bands:  # at the light's position (m on a 1.6 km line)
        assert p.get_y() + 0.5 * p.get_height() == pytest.approx(LIGHT.position)
    duration = street.scenario.duration

    def inner(ps):
        return [p for p in ps if p.get_x() > 0 and p.get_x() + p.get_width() < duration]

    assert [p.get_width() for p in inner(red)] == pytest.approx([LIGHT.red] * len(inner(red)))
    assert [p.get_width() for p in inner(green)] == pytest.approx([LIGHT.green] * len(inner(green)))
    assert len(inner(red)) >= 4 and len(inner(green)) >= 4
    # the bands tile [0, duration] and each is in the phase the kernel computes at its middle
    spans = sorted((p.get_x(), p.get_x() + p.get_width(), p.get_gid()) for p in bands)
    assert spans[0][0] == 0.0 and spans[-1][1] == pytest.approx(duration)
    assert all(a[1] == pytest.approx(b[0]) for a, b in itertools.pairwise(spans))
    row = np.array((LIGHT.position, LIGHT.red, LIGHT.green, LIGHT.offset, False), M.LIGHT)[()]
    for a, b, gid in spans:
        assert _light_red.py_func(row, 0.5 * (a + b)) == (gid == "light-red")
    plt.close(fig)


@pytest.mark.parametrize("offset", [0.0, 7.0, -13.0, 1000.0])
def test_light_phases_follow_the_kernel_rule(offset):
    lt = ms.TrafficLight(position=0.0, red=25.0, green=40.0, offset=offset)
    phases = light_phases(lt, 400.0, t_start=10.0)
    assert phases[0][0] == 10.0 and phases[-1][1] == 400.0
    assert sum(b - a for a, b, _ in phases) == pytest.approx(390.0)
    row = np.array((0.0, lt.red, lt.green, lt.offset, False), M.LIGHT)[()]
    for a, b, red in phases:
        for t in np.linspace(a, b, 7)[1:-1]:
            assert _light_red.py_func(row, t) == red
    full = [(a, b, r) for a, b, r in phases[1:-1]]
    assert all(b - a == pytest.approx(lt.red if r else lt.green) for a, b, r in full)


# ---- rail capacity plot: the numbers `capacity rail` prints ---------------------------------
def capacity_curves(fig):
    """(x [km/h], y [trains/h], gid) of the thick capacity curves."""
    out = []
    for line in fig.axes[0].get_lines():
        gid = line.get_gid() or ""
        if gid.startswith("capacity"):
            out.append((np.asarray(line.get_xdata()), np.asarray(line.get_ydata()), gid))
    return out


def value_at(fig, x_kmh):
    hits = []
    for x, y, gid in capacity_curves(fig):
        i = np.flatnonzero(np.isclose(x, x_kmh, rtol=0, atol=1e-9))
        if i.size and np.isfinite(y[i[0]]):
            hits.append((float(y[i[0]]), gid))
    assert hits
    assert len({round(h[0], 9) for h in hits}) == 1  # where the two colours join, one value
    return hits[0]


@pytest.mark.parametrize(
    ("signalling", "dwell", "speed_kmh"),
    [("fixed-block", 30.0, 80.0), ("fixed-block", 0.0, 80.0), ("moving-block", 20.0, 120.0)],
)
def test_rail_plot_at_the_line_speed_equals_rail_line_capacity(signalling, dwell, speed_kmh):
    v = speed_kmh / 3.6
    kw = dict(signalling=signalling, dwell_time=dwell, system_delay=2.0, acceleration=1.0)
    rc = rail.rail_line_capacity(v, 1.4, 120.0, **kw)
    fig = plot_rail_capacity(v, 1.4, 120.0, **kw)
    q, gid = value_at(fig, speed_kmh)
    assert q == pytest.approx(rc.trains_per_hour, rel=1e-12)
    assert gid == f"capacity-{rc.limited_by}"
    assert f"{rc.trains_per_hour:.1f} trains/h" in fig.axes[0].get_title()
    plt.close(fig)


def test_rail_plot_with_dwell_draws_the_station_limited_curve():
    """Fixed block, 3 aspects, dwell 30 s: capacity from the definitions (seed §2.5.5)
    h_line = (LE + LT + 2·v²/(2aE))/v, h_station = dwell + √(2·(LT + LE + v²/(2aE))/a),
    Q = 3600/max(h_line, h_station); above ~20 km/h the station binds."""
    ae, lt, le, dwell, acc = 1.4, 120.0, 150.0, 30.0, 1.0
    fig = plot_rail_capacity(80 / 3.6, ae, lt, sighting_margin=le, dwell_time=dwell)
    for x_kmh, y, gid in capacity_curves(fig):
        ok = np.isfinite(y)
        v = x_kmh[ok] / 3.6
        lb = v * v / (2 * ae)
        h_line = (le + lt + 2 * lb) / v
        h_station = dwell + np.sqrt(2 * (lt + le + lb) / acc)
        assert y[ok] == pytest.approx(3600 / np.maximum(h_line, h_station), rel=1e-12)
        binds = np.where(h_station > h_line, "station", "line")
        # each colour is drawn where its constraint binds (plus one joining point)
        assert np.mean(binds == gid.removeprefix("capacity-")) > 0.95
    gids = {gid for _, _, gid in capacity_curves(fig)}
    assert gids == {"capacity-line", "capacity-station"}
    plt.close(fig)


def test_rail_plot_shows_what_the_command_prints(tmp_path):
    args = ["--line-speed", "80 km/h", "--dwell", "30 s", "--plot", str(tmp_path / "r.png")]
    res = CliRunner().invoke(app, ["capacity", "rail", *args, "--json"])
    assert res.exit_code == 0, res.output
    printed = json.loads(res.stdout)
    assert printed["limited_by"] == "station"
    assert (tmp_path / "r.png").stat().st_size > 20_000
    fig = plot_rail_capacity(80 / 3.6, 1.4, 120.0, system_delay=2.0, dwell_time=30.0)
    q, gid = value_at(fig, 80.0)
    assert q == pytest.approx(printed["capacity_trains_per_h"], rel=1e-12)
    assert gid == "capacity-station"
    assert "limited by station" in fig.axes[0].get_title()
    plt.close(fig)


@pytest.mark.parametrize("vehicle", ["bev-car", "petrol-car", "hybrid-car", "series-hybrid-car"])
def test_losses_plot_draws_the_breakdown_that_adds_up_to_the_source(vehicle):
    """The losses plot draws one bar per non-zero term of the ledger's breakdown with the
    term's kWh, the bars add up to the source energy (wall, or fuel and battery) to 1e-9, and
    the kinetic and potential energy of a rest-to-rest cycle (0 up to rounding) get no bar."""
    trip = tv.follow_cycle(vehicle, "udds")
    lg = trip.ledger
    fig = plot_losses(trip)
    bars = fig.axes[0].patches
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    widths = np.array([b.get_width() for b in bars]) * 3.6e6
    assert widths.sum() == pytest.approx(lg.source_energy, rel=1e-9)
    assert "kinetic ΔWK" not in labels and "potential ΔWP" not in labels
    assert "inverter" in labels and "motor" in labels if lg.electric else "engine" in labels
    plt.close(fig)


def test_losses_plot_refuses_the_constant_chain():
    """A vehicle of the constant efficiency chain has no powertrain losses to break down."""
    with pytest.raises(ParameterError, match=r"vehicle: .*no powertrain model"):
        plot_losses(tv.follow_cycle("car", "udds"))
