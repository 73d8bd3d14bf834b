"""GTFS import (tractive.gtfs): a real feed (Cairns, tests/data/gtfs/cairns, CC BY, see its
SOURCE.md), generated feeds with exact distances (tractive.gtfs.synthetic: closed-form arcs on
the WGS 84 ellipsoid, no projection), and one broken feed per kind of problem."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pyproj
import pytest

from tractive.errors import ParameterError
from tractive.gtfs import ImportOptions, load_feed
from tractive.gtfs.geometry import Shape
from tractive.gtfs.options import URBAN_LIMIT
from tractive.gtfs.synthetic import write_feed
from tractive.gtfs.tables import parse_times

CAIRNS = Path(__file__).parent / "data" / "gtfs" / "cairns"


@pytest.fixture(scope="module")
def cairns():
    return load_feed(CAIRNS)


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """A generated feed without shape_dist_traveled in shapes.txt (positions by projection),
    with the exact distances in stop_times.txt for comparison."""
    return write_feed(tmp_path_factory.mktemp("gen") / "feed", shape_unit=None)


def _copy(src: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "feed"
    shutil.copytree(src, dst)
    return dst


def _edit(feed: Path, table: str, fn) -> None:
    path = feed / f"{table}.txt"
    df = pd.read_csv(path, dtype=str, keep_default_na=False)
    fn(df).to_csv(path, index=False)


def _set_stop_time(feed: Path, trips: list[str], seq: str, column: str, value: str) -> None:
    """Set ``column`` of stop ``seq`` of ``trips`` in stop_times.txt to ``value``."""

    def change(df):
        df.loc[df.trip_id.isin(trips) & (df.stop_sequence == seq), column] = value
        return df

    _edit(feed, "stop_times", change)


# ---- the real feed --------------------------------------------------------------------------
def test_cairns_all_trips_usable_and_positions_by_projection(cairns):
    assert cairns.problems == ()
    table = cairns.table()
    assert len(table) == 66
    assert set(table.positions_from) == {"projection"}
    st = pd.read_csv(CAIRNS / "stop_times.txt", dtype=str)
    assert set(table.trip_id) == set(st.trip_id)


def test_cairns_route_length_matches_the_geodesic_length_of_the_shape(cairns):
    """Independent: the trip's length (tmerc + shapely) against pyproj.Geod's ellipsoidal
    line length of the shape between the points nearest the first and last stop."""
    trip = cairns.trips["CNS2014-CNS_MUL-Weekday-00-4166103"]
    shapes = pd.read_csv(CAIRNS / "shapes.txt", dtype={"shape_id": str})
    pts = shapes[shapes.shape_id == trip.shape_id].sort_values("shape_pt_sequence")
    geod = pyproj.Geod(ellps="WGS84")
    full = geod.line_length(pts.shape_pt_lon.to_numpy(), pts.shape_pt_lat.to_numpy())
    # the trip runs (nearly) the whole shape: its first and last stops are near its ends
    assert trip.route.length == pytest.approx(full, rel=0.01)
    assert trip.route.length > 0.97 * full


def test_cairns_times_past_midnight_are_kept(cairns):
    trip = cairns.trips["CNS2014-CNS_MUL-Weekday-00-4166103"]  # departs 24:40:00
    assert trip.departure == 24 * 3600 + 40 * 60
    assert trip.arrival > 86400
    assert trip.scheduled_running_time == trip.arrival - trip.departure > 0


def test_cairns_stop_positions_increase_and_end_at_length(cairns):
    for trip in cairns.trips.values():
        sp = trip.route.stop_positions
        assert sp[0] == 0.0 and sp[-1] == pytest.approx(trip.route.length)
        assert np.all(np.diff(sp) > 0)


def test_bus_speed_limit_by_route_type(cairns):
    trip = next(iter(cairns.trips.values()))
    assert trip.route_type == 3
    assert trip.route.speed_limits.tolist() == [pytest.approx(URBAN_LIMIT)]
    other = load_feed(CAIRNS, ImportOptions(speed_limits={3: 60 / 3.6}))
    assert next(iter(other.trips.values())).route.speed_limits[0] == pytest.approx(60 / 3.6)
    with pytest.raises(ParameterError, match=r"speed_limits\[3\]"):
        ImportOptions(speed_limits={3: -1.0})


# ---- generated feeds: positions against the exact distances ---------------------------------
def test_projected_positions_equal_the_exact_shape_dist_traveled(generated):
    """Stops 8 m off the line, projected on the shape: within 1 cm of the exact distance."""
    feed = load_feed(generated)
    st = pd.read_csv(generated / "stop_times.txt")
    assert len(feed.trips) == 16
    for trip in feed.trips.values():
        assert trip.positions_from == "projection"
        exact = st[st.trip_id == trip.trip_id].shape_dist_traveled.to_numpy()
        np.testing.assert_allclose(trip.route.stop_positions, exact - exact[0], atol=0.01)


@pytest.mark.parametrize("unit", ["m", "km", "ft", "mi"])
def test_shape_dist_traveled_in_any_unit(tmp_path, unit):
    feed_dir = write_feed(tmp_path / unit, lines=1, trips_per_direction=1, shape_unit=unit)
    feed = load_feed(feed_dir)
    ref = load_feed(write_feed(tmp_path / "proj", lines=1, trips_per_direction=1,
                               shape_unit=None))  # fmt: skip
    for tid, trip in feed.trips.items():
        assert trip.positions_from == "shape_dist_traveled"
        np.testing.assert_allclose(trip.route.stop_positions,
                                   ref.trips[tid].route.stop_positions, atol=0.01)  # fmt: skip


def test_dwell_and_scheduled_running_time(generated):
    trip = load_feed(generated).trips["L1-0-T0"]
    n = trip.route.stop_positions.size
    assert trip.route.dwell_times[0] == 0.0 and trip.route.dwell_times[-1] == 0.0
    assert trip.route.dwell_times[1:-1] == pytest.approx(np.full(n - 2, 20.0))
    # 4 km at 20 km/h plus 9 dwells of 20 s, times rounded to the second
    assert trip.scheduled_running_time == pytest.approx(4000 / (20 / 3.6) + 20 * (n - 2), abs=1)


def test_blocks_in_order_of_departure(generated):
    feed = load_feed(generated)
    assert feed.blocks["L1-B0"] == ("L1-0-T0", "L1-1-T0")
    assert len(feed.blocks) == 8


def test_missing_intermediate_times_interpolated_by_distance(tmp_path, generated):
    feed_dir = _copy(generated, tmp_path)

    def blank(df):
        inner = (df.trip_id == "L1-0-T0") & df.stop_sequence.isin(["3", "4"])
        df.loc[inner, ["arrival_time", "departure_time"]] = ""
        return df

    _edit(feed_dir, "stop_times", blank)
    feed = load_feed(feed_dir)
    assert feed.problems == ()
    trip = feed.trips["L1-0-T0"]
    s, t = trip.route.stop_positions, trip.stop_arrivals
    assert trip.route.dwell_times[2] == 0.0 and trip.route.dwell_times[3] == 0.0
    frac = (s[2] - s[1]) / (s[4] - s[1])
    assert t[2] == pytest.approx(trip.stop_departures[1] + frac * (t[4] - trip.stop_departures[1]))


def test_elevation_profile_gives_the_grades(tmp_path, generated):
    prof = tmp_path / "elev.csv"
    prof.write_text("shape_id,distance_m,elevation_m\nL1-0,0,400\nL1-0,2000,440\nL1-0,4100,440\n")
    feed = load_feed(generated, ImportOptions.with_elevation(prof))
    trip = feed.trips["L1-0-T0"]
    assert trip.route.elevation_at(trip.route.length) == pytest.approx(40.0, abs=0.05)
    assert trip.route.grades[0] == pytest.approx(0.02, rel=1e-3)
    assert feed.trips["L1-1-T0"].route.grades.tolist() == [0.0]  # no profile for L1-1


def _plane(lon, lat):
    """m: a tilted plane over the generated feed (about 2.2 % east, 5.6 % north)."""
    return 400.0 + 3000.0 * (lon - 8.0) + 5000.0 * (lat - 47.0)


def _write_dem(path, lon0, lat1, nc, nr, res=0.0005):
    """A float32 GeoTIFF in WGS 84 from its north-west corner, ``res`` degree cells, heights
    of :func:`_plane` at the cell centres."""
    rasterio = pytest.importorskip("rasterio")
    from rasterio.transform import from_origin

    lon_c = lon0 + (np.arange(nc) + 0.5) * res
    lat_c = lat1 - (np.arange(nr) + 0.5) * res
    z = _plane(lon_c[None, :], lat_c[:, None]).astype("float32")
    tr = from_origin(lon0, lat1, res, res)
    meta = {"driver": "GTiff", "width": nc, "height": nr, "count": 1, "dtype": "float32",
            "crs": "EPSG:4326", "transform": tr, "nodata": -9999.0}  # fmt: skip
    with rasterio.open(path, "w", **meta) as ds:
        ds.write(z, 1)
    return path


def test_dem_raster_gives_the_heights_along_the_shape(tmp_path, generated):
    """Bilinear interpolation reproduces a plane exactly, so the route's heights at the shape's
    points equal the plane there (to the float32 raster and the 10 m sampling at the L's
    corner)."""
    dem = _write_dem(tmp_path / "dem.tif", 7.99, 47.05, 100, 120)
    feed = load_feed(generated, ImportOptions.with_dem(dem, dem_spacing=10.0))
    assert feed.problems == ()
    shapes = pd.read_csv(generated / "shapes.txt", dtype={"shape_id": str})
    for tid in ("L1-0-T0", "L2-1-T1"):
        trip = feed.trips[tid]
        pts = shapes[shapes.shape_id == trip.shape_id]
        lat, lon = pts.shape_pt_lat.to_numpy(), pts.shape_pt_lon.to_numpy()
        d = Shape.from_points(tid, lat, lon).s  # the first stop is at the shape's start
        got = trip.route.elevation_at(d) - trip.route.elevation_at(0.0)
        want = _plane(lon, lat)
        np.testing.assert_allclose(got, want - want[0], atol=0.05)
        assert np.ptp(want) > 50.0  # the test sees real grades
    # a CSV profile of a shape wins over the DEM for that shape
    prof = tmp_path / "elev.csv"
    prof.write_text("shape_id,distance_m,elevation_m\nL1-0,0,400\nL1-0,4100,400\n")
    both = ImportOptions(elevation=ImportOptions.with_elevation(prof).elevation,
                         dem=ImportOptions.with_dem(dem).dem)  # fmt: skip
    feed = load_feed(generated, both)
    assert feed.trips["L1-0-T0"].route.grades.tolist() == [0.0]
    assert len(feed.trips["L1-1-T0"].route.grades) > 10


def test_dem_not_covering_a_shape_is_one_problem_line(tmp_path, generated):
    # the raster ends at 8.02 E: the lines' eastern legs leave it
    dem = _write_dem(tmp_path / "dem.tif", 7.99, 47.05, 60, 120)
    feed = load_feed(generated, ImportOptions.with_dem(dem))
    lines = [p for p in feed.problems if "leaves the DEM" in p]
    assert len(lines) == 1 and lines[0].endswith(")") and "trips (" in lines[0]
    assert feed.trips.keys() == load_feed(generated).trips.keys()  # kept, without elevation
    assert all(t.route.grades.tolist() == [0.0] for t in feed.trips.values())
    bad = tmp_path / "not.tif"
    bad.write_text("no raster")
    with pytest.raises(ParameterError, match=r"^dem: .*not a readable raster"):
        ImportOptions.with_dem(bad)
    with pytest.raises(ParameterError, match=r"^dem_spacing: "):
        ImportOptions(dem_spacing=0.0)


def test_parse_times_past_24_and_malformed():
    sec, bad = parse_times(pd.Series(["6:00:00", "25:10:05", "", "7:60:00", "x"]))
    assert sec[:2].tolist() == [21600.0, 90605.0]
    assert np.isnan(sec[2]) and bad.tolist() == [False, False, False, True, True]


# ---- broken feeds: one line per problem, the usable trips kept -----------------------------
def _lines(feed, text):
    return [p for p in feed.problems if text in p]


def test_missing_required_file_trips(tmp_path, generated):
    feed_dir = _copy(generated, tmp_path)
    (feed_dir / "trips.txt").unlink()
    feed = load_feed(feed_dir)
    assert feed.trips == {} and feed.problems == ("trips.txt: missing",)


def test_missing_shapes_file_gives_straight_lines(tmp_path, generated):
    feed_dir = _copy(generated, tmp_path)
    (feed_dir / "shapes.txt").unlink()
    feed = load_feed(feed_dir)
    assert len(feed.trips) == 16
    assert feed.problems[0] == "shapes.txt: missing"
    assert len(_lines(feed, "straight lines between the stops")) == 1
    trip = feed.trips["L1-0-T0"]
    assert trip.positions_from == "straight"
    # stop to stop on the L of 4 km (the stops are 8 m off the line, the corner one too)
    assert trip.route.length == pytest.approx(4000, rel=0.005)


def test_missing_column_ignores_the_table(tmp_path, generated):
    feed_dir = _copy(generated, tmp_path)
    _edit(feed_dir, "stops", lambda df: df.drop(columns="stop_lat"))
    feed = load_feed(feed_dir)
    assert feed.problems[0] == "stops.txt: required column stop_lat missing; the table is ignored"
    assert feed.trips == {}
    assert _lines(feed, "stops.txt unusable")[0].startswith("stops.txt unusable: stop positions")


def test_broken_route_reference(tmp_path, generated):
    feed_dir = _copy(generated, tmp_path)
    _edit(feed_dir, "trips", lambda df: df.assign(
        route_id=np.where(df.trip_id == "L1-0-T1", "NOPE", df.route_id)))  # fmt: skip
    feed = load_feed(feed_dir)
    assert feed.problems == ("trips.txt: route_id not in routes.txt, trip skipped: 1 trip "
                             "(L1-0-T1)",)  # fmt: skip
    assert len(feed.trips) == 15 and "L1-0-T1" not in feed.trips


def test_broken_shape_reference_uses_straight_lines(tmp_path, generated):
    feed_dir = _copy(generated, tmp_path)
    _edit(feed_dir, "trips", lambda df: df.assign(
        shape_id=np.where(df.trip_id == "L1-0-T2", "GONE", df.shape_id)))  # fmt: skip
    feed = load_feed(feed_dir)
    assert len(feed.problems) == 1 and "shape_id not in shapes.txt" in feed.problems[0]
    assert feed.problems[0].endswith("1 trip (L1-0-T2)")
    assert feed.trips["L1-0-T2"].positions_from == "straight" and len(feed.trips) == 16


def test_stop_times_of_unknown_trips(tmp_path, generated):
    feed_dir = _copy(generated, tmp_path)
    _edit(feed_dir, "trips", lambda df: df[df.trip_id != "L1-0-T3"])
    feed = load_feed(feed_dir)
    assert feed.problems[0].startswith("stop_times.txt: 11 rows of trips not in trips.txt")
    assert len(feed.trips) == 15


def test_trip_without_stop_times(tmp_path, generated):
    feed_dir = _copy(generated, tmp_path)
    _edit(feed_dir, "stop_times", lambda df: df[df.trip_id != "L2-0-T0"])
    feed = load_feed(feed_dir)
    assert feed.problems == ("trips.txt: trip has no stop_times, skipped: 1 trip (L2-0-T0)",)
    assert len(feed.trips) == 15


@pytest.mark.parametrize(
    ("trips", "seq", "column", "value", "line"),
    [
        (["L2-1-T3"], "2", "stop_id", "X",
         "stop_times.txt: stop_id not in stops.txt, trip skipped: 1 trip (L2-1-T3)"),
        (["L1-1-T1", "L2-1-T1"], "5", "arrival_time", "6:7x:00",
         "stop_times.txt: arrival_time/departure_time not H:MM:SS, trip skipped: 2 trips "
         "(L1-1-T1, L2-1-T1)"),
        (["L1-0-T0"], "5", "arrival_time", "5:00:00",
         "stop_times.txt: times go backwards, trip skipped: 1 trip (L1-0-T0)"),
    ],
    ids=["broken-stop-reference", "malformed-time", "times-backwards"],
)  # fmt: skip
def test_bad_stop_times(tmp_path, generated, trips, seq, column, value, line):
    feed_dir = _copy(generated, tmp_path)
    _set_stop_time(feed_dir, trips, seq, column, value)
    feed = load_feed(feed_dir)
    assert feed.problems == (line,)
    assert len(feed.trips) == 16 - len(trips) and not set(trips) & set(feed.trips)


def test_times_past_24_are_not_a_problem(tmp_path):
    feed = load_feed(write_feed(tmp_path / "late", first_departure=23.5 * 3600))
    assert feed.problems == ()
    assert max(t.arrival for t in feed.trips.values()) > 86400


def test_zip_feed_equals_folder(tmp_path, generated):
    archive = shutil.make_archive(str(tmp_path / "feed"), "zip", generated)
    a, b = load_feed(archive).table(), load_feed(generated).table()
    pd.testing.assert_frame_equal(a, b)


def test_not_a_feed(tmp_path):
    with pytest.raises(ParameterError, match="no such file"):
        load_feed(tmp_path / "nothing.zip")
    (tmp_path / "x.zip").write_text("not a zip")
    with pytest.raises(ParameterError, match="neither a folder nor a zip"):
        load_feed(tmp_path / "x.zip")


@pytest.mark.parametrize("route_type", ["inf", "99", "3.7", "-3", "1e30", "abc"])
def test_a_route_type_gtfs_does_not_have_skips_the_trips(tmp_path, route_type):
    """Found by a fuzz: route_type inf was a traceback (IntCastingNaNError); 99, -3 and 1e30
    (cast to -9223372036854775808) were accepted with no speed limit, 3.7 read as 3. Now a
    problem line, and the trips of that route are skipped; an extended type (700) is kept."""
    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=1)
    routes = pd.read_csv(feed_dir / "routes.txt", dtype=str)
    routes["route_type"] = route_type
    routes.to_csv(feed_dir / "routes.txt", index=False)
    feed = load_feed(feed_dir)
    assert not feed.trips
    assert any("route_type is not a GTFS route type" in p for p in feed.problems)
    routes["route_type"] = "700"
    routes.to_csv(feed_dir / "routes.txt", index=False)
    assert len(load_feed(feed_dir).trips) == 2


@pytest.mark.parametrize("lat", ["inf", "999"])
def test_a_stop_outside_wgs84_skips_its_trips(tmp_path, lat):
    """Found by a fuzz: stop_lat inf or 999 in a feed whose positions come from projecting the
    stops on the shape was a GEOSException with an empty message; now a problem line, and the
    trips through that stop are skipped."""
    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=1, shape_unit=None)
    stops = pd.read_csv(feed_dir / "stops.txt", dtype=str)
    stops.loc[1, "stop_lat"] = lat
    stops.to_csv(feed_dir / "stops.txt", index=False)
    feed = load_feed(feed_dir)
    assert any("stop_lat/stop_lon not a number in [-90, 90]" in p for p in feed.problems)
    assert len(feed.trips) < 2


@pytest.mark.parametrize(
    ("scale", "last"), [(1e-3, None), (1e3, None), (1.0, 99999.0), (1.0, -500.0)]
)
def test_stop_distances_that_do_not_fit_the_shape_are_projected(tmp_path, scale, last):
    """Found by a fuzz: shape_dist_traveled of the stop times in km beside a shape in m made
    every trip 1,000× too short (4 m), the other way round 1,000× too long, and a stop at
    99,999 m (or −500 m) on a 4 km shape lengthened the trip, all without a problem line. The
    stops are now projected on the shape (the lengths of the reference) with a problem line."""
    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=1, shape_unit="m")
    st = pd.read_csv(feed_dir / "stop_times.txt", dtype=str)
    sdt = pd.to_numeric(st["shape_dist_traveled"]) * scale
    if last is not None:
        sdt.iloc[-1 if last > 0 else 0] = last
    st["shape_dist_traveled"] = sdt.map(repr)
    st.to_csv(feed_dir / "stop_times.txt", index=False)
    feed = load_feed(feed_dir)
    ref = load_feed(write_feed(tmp_path / "proj", lines=1, trips_per_direction=1,
                               shape_unit=None))  # fmt: skip
    assert any("shape_dist_traveled outside the shape's range" in p for p in feed.problems)
    for tid in ref.trips:
        np.testing.assert_allclose(feed.trips[tid].route.length, ref.trips[tid].route.length,
                                   rtol=1e-6)  # fmt: skip


def test_a_problem_of_a_stop_pattern_names_every_trip_of_it(tmp_path):
    """Found by a fuzz: the problem line of a stop 11 km off the shape named only the first
    trip of its stop pattern; the others reused the cached positions without a word."""
    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=2, shape_unit=None)
    stops = pd.read_csv(feed_dir / "stops.txt", dtype=str)
    stops.loc[1, "stop_lat"] = repr(float(stops.loc[1, "stop_lat"]) + 0.1)  # about 11 km
    stops.to_csv(feed_dir / "stops.txt", index=False)
    st = pd.read_csv(feed_dir / "stop_times.txt", dtype=str)
    st.drop(columns="shape_dist_traveled").to_csv(feed_dir / "stop_times.txt", index=False)
    feed = load_feed(feed_dir)  # positions by projection, placed once per stop pattern
    line = next(p for p in feed.problems if p.startswith("stops farther than"))
    through = sorted(set(st.loc[st["stop_id"] == stops.loc[1, "stop_id"], "trip_id"]))
    assert len(through) == 2 and all(t in line for t in through)


def test_repeated_rows_are_named(tmp_path):
    """Found by a fuzz: a repeated route_id or stop_id used its first row, and a repeated stop
    time was kept twice, without a line. A row given twice is ignored with a line (the trips
    are those of the feed without it); a stop_sequence repeated with other values (which stop
    comes first is not known) skips its trip with a line."""
    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=1)
    ref = load_feed(feed_dir)
    for name in ("routes", "stops", "stop_times"):
        df = pd.read_csv(feed_dir / f"{name}.txt", dtype=str)
        pd.concat([df, df.iloc[[0]]]).to_csv(feed_dir / f"{name}.txt", index=False)
    feed = load_feed(feed_dir)
    first_trip = pd.read_csv(feed_dir / "stop_times.txt", dtype=str)["trip_id"].iloc[0]
    assert any(p.startswith("routes.txt: route_id repeated, the first row is used")
               for p in feed.problems)  # fmt: skip
    assert any(p.startswith("stops.txt: stop_id repeated, the first row is used")
               for p in feed.problems)  # fmt: skip
    assert f"stop_times.txt: 1 repeated rows are ignored (trips {first_trip})" in feed.problems
    pd.testing.assert_frame_equal(feed.table(), ref.table())
    st = pd.read_csv(feed_dir / "stop_times.txt", dtype=str).iloc[:-1]
    extra = st.iloc[[1]].assign(stop_id=st["stop_id"].iloc[2])  # the same sequence, another stop
    pd.concat([st, extra]).to_csv(feed_dir / "stop_times.txt", index=False)
    feed = load_feed(feed_dir)
    assert first_trip not in feed.trips and len(feed.trips) == len(ref.trips) - 1
    assert any("stop_sequence repeated with other values, trip skipped" in p and first_trip in p
               for p in feed.problems)  # fmt: skip


def test_calendar_rows_that_are_not_dates_are_named(tmp_path):
    """Found by the review: a 7-digit date ("2014063") was read as 2014-06-03, and a row with
    start_date after end_date was dropped without a line."""
    import datetime

    from tractive.gtfs import ImportOptions
    from tractive.gtfs.calendar import service_date

    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=1)
    cal = pd.read_csv(feed_dir / "calendar.txt", dtype=str)
    day = "2025-03-03"  # a Monday inside the generated calendar
    assert len(load_feed(feed_dir, ImportOptions(service_date=day)).trips) == 2
    for start, end, text in (("2025010", "20251231", "not YYYYMMDD"),
                             ("20251231", "20250101", "start_date after end_date")):  # fmt: skip
        cal.assign(start_date=start, end_date=end).to_csv(feed_dir / "calendar.txt", index=False)
        feed = load_feed(feed_dir, ImportOptions(service_date=day))
        assert not feed.trips and any(text in p for p in feed.problems), feed.problems
    assert service_date("2014-06-03") == datetime.date(2014, 6, 3)
    for bad in ("20140603", "2014-W23-2", "2014-06-31", "monday"):
        with pytest.raises(ParameterError, match="service_date: must be a date YYYY-MM-DD"):
            service_date(bad)


# ---- found by an audit ----------------------------------------------------------------------
def _frequencies(feed_dir: Path, rows: list[str]) -> None:
    (feed_dir / "frequencies.txt").write_text(
        "trip_id,start_time,end_time,headway_secs,exact_times\n" + "\n".join(rows) + "\n"
    )


def test_frequencies_define_a_trip_per_departure(tmp_path):
    """Found by an audit: frequencies.txt was ignored, a template trip counted once and no
    line said so. Per the GTFS reference its trips leave the first stop at start_time +
    n·headway_secs while before end_time (excluded), exact_times 0 or 1 alike. By hand:
    06:00-09:00 every 600 s gives 18 departures (06:00 ... 08:50), 09:00-10:00 every 1200 s
    three (09:00, 09:20, 09:40): 21 trips; each keeps the template's 900 s schedule (4 km at
    20 km/h = 720 s, 9 dwells of 20 s), its route, service, shape and block."""
    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=1)
    _frequencies(feed_dir, ["L1-0-T0,06:00:00,09:00:00,600,1", "L1-0-T0,9:00:00,10:00:00,1200,0"])
    feed = load_feed(feed_dir)
    assert feed.problems == ()
    made = sorted((t for t in feed.trips.values() if t.trip_id.startswith("L1-0-T0@")),
                  key=lambda t: t.departure)  # fmt: skip
    want = [6 * 3600 + 600 * n for n in range(18)] + [9 * 3600 + 1200 * n for n in range(3)]
    assert [t.departure for t in made] == want
    assert made[1].trip_id == "L1-0-T0@06:10:00" and made[-1].trip_id == "L1-0-T0@09:40:00"
    assert "L1-0-T0" not in feed.trips and len(feed.trips) == 21 + 1  # and the return trip
    t = made[1]
    assert t.scheduled_running_time == 900.0
    assert t.stop_arrivals[1] == 6 * 3600 + 600 + 72  # 400 m at 20 km/h after 06:10:00
    assert t.route.name == t.trip_id and t.route.length == pytest.approx(4000, abs=0.1)
    assert (t.route_id, t.service_id, t.shape_id, t.block_id) == ("L1", "WD", "L1-0", "L1-B0")
    assert len(feed.blocks["L1-B0"]) == 22


def test_frequency_rows_that_cannot_be_used_are_named(tmp_path):
    """Found by an audit (with the expansion): each unusable row of frequencies.txt is a line
    and a template without a usable row is skipped. By hand: L1-0-T0 keeps 06:00-07:00 every
    900 s (4 trips; its overlapping second row and the exact_times 2 are named), the other
    three templates have no usable row, NOPE is no trip of the feed."""
    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=2)
    _frequencies(feed_dir, [
        "L1-0-T0,06:00:00,07:00:00,900,2", "L1-0-T0,06:30:00,08:00:00,900,1",
        "L1-0-T1,06:00:00,07:00:00,0,1", "L1-1-T0,07:00:00,06:00:00,600,1",
        "L1-1-T1,6:7x:00,07:00:00,600,1", "NOPE,06:00:00,07:00:00,600,1",
    ])  # fmt: skip
    feed = load_feed(feed_dir)
    assert sorted(feed.trips) == [f"L1-0-T0@06:{m:02d}:00" for m in (0, 15, 30, 45)]
    assert set(feed.problems) == {
        "frequencies.txt: 1 rows of trips not in trips.txt are ignored (NOPE)",
        "frequencies.txt: start_time/end_time not H:MM:SS, row ignored: 1 trip (L1-1-T1)",
        "frequencies.txt: headway_secs not a positive integer of seconds, row ignored: 1 trip "
        "(L1-0-T1)",
        "frequencies.txt: start_time not before end_time, row ignored: 1 trip (L1-1-T0)",
        "frequencies.txt: exact_times not 0 or 1, read as 0 (the same departures here): 1 trip "
        "(L1-0-T0)",
        "frequencies.txt: a period overlaps an earlier one of the same trip, row ignored: 1 trip "
        "(L1-0-T0)",
        "frequencies.txt: no usable row for a template trip, trip skipped: 3 trips (L1-0-T1, "
        "L1-1-T0, L1-1-T1)",
    }
    (feed_dir / "frequencies.txt").write_text(
        "trip_id,start_time,end_time\nL1-0-T0,6:00:00,7:00:00\n"
    )
    feed = load_feed(feed_dir)
    assert feed.problems == ("frequencies.txt: column headway_secs missing; the table is ignored "
                             "(its trips count once, at their stop_times)",)  # fmt: skip
    assert len(feed.trips) == 4


def test_speed_limits_merge_into_the_defaults_and_extended_types_match(tmp_path):
    """Found by an audit: speed_limits replaced the defaults ({0: 40 km/h} left buses without
    their 50 km/h), an extended key never matched ({700: 60 km/h} gave a route_type 700 bus
    route 540 km/h, the kernel's maximum), {99: 10} was accepted, and {"bus": 10} or
    {3: "50 km/h"} raised a bare ValueError / TypeError. Now merged, an exact extended key wins
    over its basic type (700 -> 3 by its hundreds), unknown keys are refused, quantities read."""
    assert ImportOptions(speed_limits={0: 40 / 3.6}).limit_for(3) == pytest.approx(50 / 3.6)
    assert ImportOptions(speed_limits={700: 60 / 3.6}).limit_for(700) == pytest.approx(60 / 3.6)
    assert ImportOptions(speed_limits={3: 40 / 3.6}).limit_for(704) == pytest.approx(40 / 3.6)
    both = ImportOptions(speed_limits={3: 40 / 3.6, 700: 60 / 3.6})
    assert (both.limit_for(700), both.limit_for(3)) == (pytest.approx(60 / 3.6),
                                                        pytest.approx(40 / 3.6))  # fmt: skip
    assert ImportOptions(speed_limits={3: "60 km/h"}).limit_for(3) == pytest.approx(60 / 3.6)
    assert ImportOptions(speed_limits={3: None}).limit_for(3) is None
    for bad, field in (({99: 10.0}, r"speed_limits\[99\]"),
                       ({"bus": 10.0}, r"speed_limits\['bus'\]"),
                       ({3: "fast"}, r"speed_limits\[3\]"), ({3: "50 kg"}, r"speed_limits\[3\]"),
                       ({3: 200.0}, r"speed_limits\[3\]")):  # fmt: skip
        with pytest.raises(ParameterError, match=rf"^{field}: "):
            ImportOptions(speed_limits=bad)
    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=1)
    _edit(feed_dir, "routes", lambda df: df.assign(route_type="700"))
    feed = load_feed(feed_dir, ImportOptions(speed_limits={700: 60 / 3.6}))
    limits = [float(t.route.speed_limits[0]) for t in feed.trips.values()]
    assert limits == [pytest.approx(60 / 3.6)] * 2


def test_service_ids_are_checked_against_the_feed(tmp_path):
    """Found by an audit: service_ids="WD" was a TypeError from pandas, a misspelt id dropped
    its trips without a word, and a filter that left no trip on a date said "no trip runs on
    ... by the calendar" although the feed's WD trips run that day."""
    with pytest.raises(ParameterError, match=r"^service_ids: must be a list"):
        ImportOptions(service_ids="WD")
    with pytest.raises(ParameterError, match=r"^service_ids\[1\]: "):
        ImportOptions(service_ids=["WD", 3])
    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=1)
    with pytest.raises(
        ParameterError, match=r"^service_ids: WDD not a service .*did you mean 'WD'"
    ):
        load_feed(feed_dir, ImportOptions(service_ids=["WD", "WDD"]))
    cal = pd.read_csv(feed_dir / "calendar.txt", dtype=str)
    weekdays = ("monday", "tuesday", "wednesday", "thursday", "friday", "sunday")
    sat = cal.assign(service_id="SA", **dict.fromkeys(weekdays, "0"))  # Saturdays only
    pd.concat([cal, sat]).to_csv(feed_dir / "calendar.txt", index=False)
    _edit(feed_dir, "trips", lambda df: df.assign(
        service_id=np.where(df.trip_id == "L1-1-T0", "SA", df.service_id)))  # fmt: skip
    monday = load_feed(feed_dir, ImportOptions(service_ids=["SA"], service_date="2025-03-03"))
    assert monday.problems == ("the service_ids filter (SA) leaves no trip on 2025-03-03 Monday "
                               "(services that day: WD)",)  # fmt: skip
    saturday = load_feed(feed_dir, ImportOptions(service_ids=("SA",), service_date="2025-03-08"))
    assert list(saturday.trips) == ["L1-1-T0"] and saturday.problems == ()
    late = load_feed(feed_dir, ImportOptions(service_date="2026-01-05"))
    assert late.problems == ("no trip runs on 2026-01-05 Monday by the calendar (services that "
                             "day: none)",)  # fmt: skip


def test_elevation_profiles_that_miss_a_shape_are_named(tmp_path, generated):
    """Found by an audit: a CSV profile of shape "l1-0" (the feed has "L1-0") was unused and the
    route flat without a word; a profile of 0-500 m on a 4 km shape held the height of 500 m
    to the end (np.interp clamps), also silently; shapes without a profile beside others that
    have one were flat without a line. By hand: 400 m at 0, 410 m at 500 m: +10 m at the
    trip's end (the first stop is at the shape's start)."""
    prof = tmp_path / "elev.csv"
    prof.write_text("shape_id,distance_m,elevation_m\nL1-0,0,400\nL1-0,500,410\n"
                    "l1-1,0,400\nl1-1,4000,400\n")  # fmt: skip
    feed = load_feed(generated, ImportOptions.with_elevation(prof))
    trip = feed.trips["L1-0-T0"]
    assert trip.route.elevation_at(trip.route.length) - trip.route.elevation_at(0.0) == (
        pytest.approx(10.0, abs=1e-9)
    )
    assert feed.problems[0] == ("elevation CSV: shape_id not in shapes.txt, profile unused: l1-1 "
                                "(did you mean 'L1-1'?)")  # fmt: skip
    assert "elevation CSV: the profile of shape L1-0 covers 0-500 m along it, less than the " \
        "trip; the heights beyond are held constant: 4 trips (L1-0-T0, L1-0-T1, L1-0-T2 and " \
        "1 more)" in feed.problems  # fmt: skip
    assert any(p.startswith("elevation CSV: no profile for the trip's shape_id, flat: 12 trips")
               for p in feed.problems)  # fmt: skip
    prof.write_text("shape_id,distance_m,elevation_m\nL1-0,0,400\nL1-0,3995,440\n")
    near = load_feed(generated, ImportOptions.with_elevation(prof))  # 5 m short: within 10 m
    assert not any("covers" in p for p in near.problems)


def test_a_zip_with_the_feed_twice_reads_the_root(tmp_path):
    """Found by an audit: a zip holding the feed at its root and an old copy in a subfolder
    read the first file of each name in zip order (the old copy's, here 4 trips of 1 line
    instead of the root's 8 of 2), without a line. The root is read and the folder named."""
    import zipfile

    old = write_feed(tmp_path / "old", lines=1, trips_per_direction=2)
    new = write_feed(tmp_path / "new", lines=2, trips_per_direction=2)
    archive = tmp_path / "feed.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for p in sorted(old.glob("*.txt")):
            z.write(p, f"old/{p.name}")
        for p in sorted(new.glob("*.txt")):
            z.write(p, p.name)
    feed = load_feed(archive)
    assert len(feed.trips) == 8 and feed.problems == (
        "feed.zip: the tables in folder old/ are ignored (another copy of the feed?); the zip's "
        "root is read",
    )
    only_sub = tmp_path / "sub.zip"
    with zipfile.ZipFile(only_sub, "w") as z:
        for p in sorted(old.glob("*.txt")):
            z.write(p, f"gtfs/{p.name}")
    assert len(load_feed(only_sub).trips) == 4 and load_feed(only_sub).problems == ()


def test_a_shape_dist_traveled_problem_names_only_its_trips(tmp_path):
    """Found by an audit: the shape_dist_traveled problem of a stop pattern (here L1-0-T0's
    distances in km beside a shape in m) was named again for a later trip of that pattern
    without shape_dist_traveled (L1-0-T1), which reused the cached positions."""
    feed_dir = write_feed(tmp_path / "f", lines=1, trips_per_direction=2, shape_unit="m")
    st = pd.read_csv(feed_dir / "stop_times.txt", dtype=str)
    t0, t1 = st.trip_id == "L1-0-T0", st.trip_id == "L1-0-T1"
    st.loc[t0, "shape_dist_traveled"] = (pd.to_numeric(st.shape_dist_traveled[t0]) / 1e3).map(repr)
    st.loc[t1, "shape_dist_traveled"] = ""
    st.to_csv(feed_dir / "stop_times.txt", index=False)
    feed = load_feed(feed_dir)
    line = next(p for p in feed.problems if "shape_dist_traveled outside" in p)
    assert line.endswith(": 1 trip (L1-0-T0)")
    assert feed.trips["L1-0-T1"].positions_from == "projection"
