"""Routes: TOML and CSV loaders, validation with file/line/field, queries."""

import re

import numpy as np
import pytest

from tractive.drive.route import MAX_SPEED, Route, load_route, route_names, route_preset
from tractive.errors import ParameterError, UnknownPresetError


def test_demo_route_matches_issue_requirements():
    r = route_preset("demo-urban")
    assert r.stop_positions.size >= 8
    assert r.grades.max() == pytest.approx(0.06) and r.grades.min() == pytest.approx(-0.06)
    assert set(np.round(r.speed_limits * 3.6, 6)) == {30.0, 50.0}


def test_all_presets_load():
    for name in route_names():
        r = route_preset(name)
        assert r.length > 0 and r.stop_positions[-1] == r.length


def test_queries():
    r = route_preset("demo-urban")
    assert r.grade_at(1950.0) == pytest.approx(0.06)
    assert r.speed_limit_at([100.0, 3000.0]) == pytest.approx([30 / 3.6, 30 / 3.6])
    # elevation: ∫ sin α ds, checked against a hand sum for a two-segment route
    r2 = Route(
        length=200.0,
        grade_positions=np.array([0.0, 100.0]),
        grades=np.array([0.1, -0.05]),
        limit_positions=np.zeros(1),
        speed_limits=np.array([10.0]),
        stop_positions=np.array([0.0, 200.0]),
        dwell_times=np.zeros(2),
    )
    expect = 100 * 0.1 / np.sqrt(1.01) - 100 * 0.05 / np.sqrt(1.0025)
    assert r2.elevation_at(200.0) == pytest.approx(expect, rel=1e-12)


TOML = """
name = "t"
default_dwell = "15 s"
[[stops]]
position = "0 m"
[[stops]]
position = "1 km"
dwell = "30 s"
[[stops]]
position = "2 km"
[[elevation]]
position = "0 m"
height = "0 m"
[[elevation]]
position = "1 km"
height = "20 m"
[[elevation]]
position = "2 km"
height = "10 m"
[[limits]]
from = "0 m"
speed = "50 km/h"
"""


def test_toml_with_elevation(tmp_path):
    p = tmp_path / "r.toml"
    p.write_text(TOML)
    r = load_route(str(p))
    assert r.length == 2000.0
    assert r.dwell_times.tolist() == [15.0, 30.0, 15.0]
    assert r.elevation_at(1000.0) == pytest.approx(20.0)
    assert r.elevation_at(2000.0) == pytest.approx(10.0)


CSV = """position_m,grade,speed_limit_kmh,stop,dwell_s
0,0.0,50,A,0
1200,-4%,,,
1600,,,B,30
2500,,30,,
3200,,,C,0
"""


def test_csv(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text(CSV)
    r = load_route(str(p))
    assert r.stop_names == ("A", "B", "C")
    assert r.grades.tolist() == [0.0, -0.04]
    assert r.speed_limits * 3.6 == pytest.approx([50, 30])
    assert r.length == 3200.0


def test_csv_errors_name_file_line_field(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("position_m,grade,speed_limit_kmh,stop\n0,0,50,A\n100,abc,,\n200,,,B\n")
    with pytest.raises(ParameterError, match=r"bad.csv, line 3: grade: cannot read 'abc'"):
        Route.from_csv(p)
    p.write_text("position_m,speed_limit_kmh,stop\n0,50,A\n300,,\n100,,B\n")
    with pytest.raises(ParameterError, match=r"line 4: position_m: positions must not decrease"):
        Route.from_csv(p)
    p.write_text("position_m,colour\n0,red\n")
    with pytest.raises(ParameterError, match="colour: unknown CSV column"):
        Route.from_csv(p)
    # no speed-limit column: an error, never a silent "no limit"; 'none' states it explicitly
    p.write_text("position_m,stop\n0,A\n100,B\n")
    with pytest.raises(ParameterError, match=r"line 1: speed_limit_kmh: missing CSV column"):
        Route.from_csv(p)
    p.write_text("position_m,speed_limit_kmh,stop\n0,none,A\n100,,B\n")
    assert Route.from_csv(p).speed_limits.tolist() == [MAX_SPEED]


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"grades": np.array([0.7])}, "grades"),
        ({"speed_limits": np.array([-1.0])}, "speed_limits"),
        ({"stop_positions": np.array([0.0, 50.0]), "dwell_times": np.zeros(2)}, "stops"),
        (
            {"stop_positions": np.array([0.0, 60.0, 50.0, 100.0]), "dwell_times": np.zeros(4)},
            "stops[2].position",
        ),
        (
            {"dwell_times": np.array([0.0, -1.0])},
            "stops[1].dwell: must be in [0, 86400] s",
        ),
        ({"grade_positions": np.array([5.0])}, "grades"),
    ],
)
def test_validation(change, field):
    data = dict(
        length=100.0,
        grade_positions=np.zeros(1),
        grades=np.zeros(1),
        limit_positions=np.zeros(1),
        speed_limits=np.array([10.0]),
        stop_positions=np.array([0.0, 100.0]),
        dwell_times=np.zeros(2),
    )
    data.update(change)
    with pytest.raises(ParameterError, match=field.replace("[", r"\[").replace("]", r"\]")):
        Route(**data)


def test_unknown_route_and_unknown_key(tmp_path):
    with pytest.raises(UnknownPresetError, match="demo-urban"):
        load_route("nowhere")
    p = tmp_path / "r.toml"
    p.write_text('lenght = "1 km"\n[[stops]]\nposition = "1 km"\n')
    with pytest.raises(ParameterError, match="lenght: unknown key"):
        load_route(str(p))


def test_csv_last_row_may_repeat_the_values_before(tmp_path):
    """A table with every cell filled repeats the grade and limit in its last row (the end of
    the route): no change, the same route as with the cells left blank."""
    p = tmp_path / "full.csv"
    p.write_text("position_m,grade,speed_limit_kmh,stop,dwell_s\n0,0,50,A,0\n500,2%,50,,\n"
                 "1000,2%,50,B,30\n")  # fmt: skip
    blank = tmp_path / "blank.csv"
    blank.write_text("position_m,grade,speed_limit_kmh,stop,dwell_s\n0,0,50,A,0\n500,2%,50,,\n"
                     "1000,,,B,30\n")  # fmt: skip
    full, ref = Route.from_csv(p), Route.from_csv(blank)
    assert full.length == 1000.0
    assert full.grade_positions.tolist() == ref.grade_positions.tolist() == [0.0, 500.0]
    assert full.limit_positions.tolist() == ref.limit_positions.tolist() == [0.0, 500.0]
    assert full.stop_positions.tolist() == [0.0, 1000.0]


@pytest.mark.parametrize(
    ("last_row", "message"),
    [
        ("1000,5%,50,B", r"end.csv, line 3: grade: a change in the last row .*5 % after 0 %"),
        ("1000,0,30,B", r"end.csv, line 3: speed_limit_kmh: .*30 km/h after 50 km/h"),
    ],
)
def test_csv_change_in_the_last_row_is_refused(tmp_path, last_row, message):
    """A new grade or limit in the last row would govern no metre of the route: one line with
    the file, the line and the column (before: "grades.from: must be < length", no line)."""
    p = tmp_path / "end.csv"
    p.write_text(f"position_m,grade,speed_limit_kmh,stop\n0,0,50,A\n{last_row}\n")
    with pytest.raises(ParameterError, match=message):
        Route.from_csv(p)


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('[[limits]]\nfrom = "0 m"\nspeed = "-50 km/h"\n',
         r"line 6: limits\[0\].speed: must be in \[0.0036, 540\] km/h \(got -50 km/h\)"),
        ('[[grades]]\nfrom = "0 m"\ngrade = "70 %"\n',
         r"grades\[0\].grade: must be in \[-50, 50\] % \(got 70 %\)"),
        ('dwell = "-1 min"\n',
         r"line 4: stops\[0\].dwell: must be in \[0, 86400\] s \(got -60 s\)"),
    ],
)  # fmt: skip
def test_toml_range_errors_name_the_unit_and_the_value(tmp_path, body, message):
    """A limit was quoted in m/s without a unit ("must be in [0.001, 150.0] (got -13.89)"), a
    dwell without its value, at the line of the first stop."""
    p = tmp_path / "r.toml"
    p.write_text(f'name = "r"\n[[stops]]\nposition = "1 km"\n{body}')
    with pytest.raises(ParameterError, match=message):
        load_route(str(p))


@pytest.mark.parametrize(
    ("key", "entry", "field"),
    [
        ("stops", [{"position": "0 m"}, {"position": None}, {"position": "1 km"}],
         "stops[1].position"),
        ("limits", [{"from": "0 m", "speed": "50 km/h"}, {"from": None, "speed": "30 km/h"}],
         "limits[1].from"),
        ("grades", [{"from": "0 m", "grade": "1 %"}, {"from": None, "grade": "2 %"}],
         "grades[1].from"),
        ("grades", [{"from": "0 m", "grade": None}], "grades[0].grade"),
    ],
)  # fmt: skip
def test_null_in_an_inline_route_is_refused(key, entry, field):
    """Found by a fuzz: None (JSON null, which TOML cannot write) in a route given as a dict or
    in the web API's inline routes became NaN: stop positions [0, nan, 1000] and a trip with
    status ok, or a hang of POST /trip (a NaN grade position). Now a one-line error."""
    data = {"name": "r", "length": "1 km", "stops": [{"position": "0 m"}, {"position": "1 km"}]}
    data[key] = entry
    with pytest.raises(ParameterError, match=r"must be a quantity in .* \(got null\)") as exc:
        Route.from_dict(data)
    assert exc.value.field == field


_BASE = dict(
    length=1000.0, grade_positions=[0.0], grades=[0.0], limit_positions=[0.0],
    speed_limits=[10.0], stop_positions=[0.0, 1000.0], dwell_times=[0.0, 0.0],
)  # fmt: skip


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"stop_positions": [0.0, np.nan, 1000.0], "dwell_times": [0, 30, 0]}, "stops[1].position"),
        ({"limit_positions": [0.0, np.nan], "speed_limits": [10.0, 5.0]}, "speed_limits[1].from"),
        ({"grade_positions": [0.0, np.nan], "grades": [0.0, 0.05]}, "grades[1].from"),
        ({"curve_positions": [np.nan], "curve_radii": [300.0]}, "curves[0].from"),
    ],
)
def test_a_nan_position_is_refused(change, field):
    """Found by an audit: a NaN position in the constructor dropped its stop (and its dwell),
    limit, grade or curve without a word (files refused it already)."""
    with pytest.raises(ParameterError, match=rf"^{re.escape(field)}: must be a finite position"):
        Route(**{**_BASE, **change})


def test_the_constructor_takes_quantities():
    """units.md: constructors accept quantities as text (``Route(length="1 km")`` was a
    TypeError from numpy)."""
    rt = Route(
        **{
            **_BASE,
            "length": "1 km",
            "speed_limits": ["36 km/h"],
            "stop_positions": ["0 m", "1 km"],
        }
    )
    assert rt.length == 1000.0
    assert rt.speed_limits[0] == pytest.approx(10.0)
    assert rt.stop_positions.tolist() == [0.0, 1000.0]
    with pytest.raises(ParameterError, match=r"^length: cannot read 'abc'"):
        Route(**{**_BASE, "length": "abc"})
    with pytest.raises(ParameterError, match=r"^dwell_times: must be numbers"):
        Route(**{**_BASE, "dwell_times": [0.0, {}]})


def test_a_route_shorter_than_a_metre_is_refused():
    """A 1 mm route was driven 6.7 mm (within the 0.5 m stop tolerance), per-km figures of it."""
    with pytest.raises(ParameterError, match=r"^length: must be finite and >= 1 m \(got 0.001 m\)"):
        Route.simple(0.001)
    assert Route.simple(1.0).length == 1.0


def test_stop_and_segment_errors_name_the_item_and_the_value():
    with pytest.raises(ParameterError, match=r"^stops\[1\]\.position: .*\(got 1200 m\)"):
        Route(**{**_BASE, "stop_positions": [0.0, 1200.0]})
    with pytest.raises(
        ParameterError, match=r"^speed_limits\[1\]\.from: .*length 1000 m \(got 1500 m\)"
    ):
        Route(**{**_BASE, "limit_positions": [0.0, 1500.0], "speed_limits": [10.0, 5.0]})


def test_an_elevation_profile_must_reach_the_end(tmp_path):
    """Found by an audit: a profile ending at 1000 m on a 2000 m route extended its last slope
    (a 40 m rise where the profile gives 20 m); now the last point must be at the end."""
    p = tmp_path / "short.toml"
    p.write_text(
        'length = "2 km"\n[[stops]]\nposition = "0 m"\n[[stops]]\nposition = "2 km"\n'
        '[[elevation]]\nposition = "0 m"\nheight = "100 m"\n'
        '[[elevation]]\nposition = "1 km"\nheight = "120 m"\n'
    )
    with pytest.raises(
        ParameterError, match=r"elevation\[1\]\.position: the last point must be at the end"
    ):
        Route.from_toml(p)
    p.write_text(p.read_text() + '[[elevation]]\nposition = "2 km"\nheight = "120 m"\n')
    assert Route.from_toml(p).elevation_at(2000.0) == pytest.approx(20.0)


def test_summary_gives_the_net_change_and_the_climb_and_descent():
    """``elevation_gain_m`` was the net change of height (2.24 m on demo-urban's ±6 % hills):
    now ``elevation_change_m`` with ``total_climb_m`` and ``total_descent_m`` summed over the
    grade segments (independent: the rises from the segment lengths and grades)."""
    rt = load_route("demo-urban")
    s = rt.summary()
    seg = np.diff(np.append(rt.grade_positions, rt.length))
    rise = seg * np.sin(np.arctan(rt.grades))
    assert s["total_climb_m"] == pytest.approx(rise[rise > 0].sum(), rel=1e-12)
    assert s["total_descent_m"] == pytest.approx(-rise[rise < 0].sum(), rel=1e-12)
    assert s["elevation_change_m"] == pytest.approx(s["total_climb_m"] - s["total_descent_m"])
    assert s["total_climb_m"] > 50.0 and "elevation_gain_m" not in s


def test_a_negative_stop_position_is_named_as_outside_the_route():
    """Found by a new user's trial: a stop at -1.6 km said "stop positions must increase";
    it is outside the route, and the message says so (the order is checked after)."""
    with pytest.raises(ParameterError, match=r"stops\[1\]\.position: must be within \[0, 3000\] m"):
        Route.from_dict({"name": "x", "length": "3 km",
                         "stops": [{"position": "0 m"}, {"position": "-1.6 km"},
                                   {"position": "3 km"}]})  # fmt: skip
