"""The web page in a headless Chromium (fixtures in tests/conftest.py): one test per tab loads
the page, changes a parameter, runs, and checks that the numbers shown are the API's for the
same request (the cells carry the API's value in ``data-value``; the text is that value
rounded) and that the plots redrew; a link with the state in its hash reproduces the study;
every capacity slider move redraws its plot (the 200 ms goal is measured by
benchmarks/page_latency.py). Screenshots go to test-artifacts/."""

from __future__ import annotations

import json
import time
import urllib.request

import pytest
from conftest import ARTIFACTS

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def api(server: str, path: str, body: dict | None = None) -> dict:
    """The API's answer (a plain HTTP client, not the page)."""
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(f"{server}/api/v1{path}", data=data,
                                 headers={"Content-Type": "application/json"})  # fmt: skip
    with urllib.request.urlopen(req, timeout=COMPILE_WAIT) as r:
        return json.loads(r.read())


COMPILE_WAIT = 300.0
"""Seconds a page may take for an answer: the first request of a kind compiles its kernel
(up to a minute or two on 2 busy CPUs, while another test worker compiles others); an answer
that never comes still fails, only later."""


def wait(browser, script: str, timeout: float = COMPILE_WAIT, what: str = ""):
    """Poll a JavaScript expression until it is truthy; returns its value."""
    deadline = time.monotonic() + timeout
    while True:
        value = browser.execute_script(f"return ({script});")
        if value:
            return value
        if time.monotonic() > deadline:
            errors = browser.execute_script(
                "return [...document.querySelectorAll('.error')].filter(e => !e.hidden)"
                ".map(e => e.textContent)"
            )
            raise AssertionError(f"timed out waiting for {what or script}; page errors: {errors}")
        time.sleep(0.05)


def open_page(browser, server: str, state: str, tab: str) -> None:
    """Load the page with ``state`` in its hash and wait until ``tab`` has run."""
    browser.get("about:blank")  # a new hash alone would not reload the page
    browser.get(f"{server}/#{state}")
    wait(browser, f"document.querySelector('#tab-{tab}')?.dataset.ready === '1'", what=tab)


def redraws(browser, plot_id: str) -> int:
    return int(browser.execute_script(
        f"return Number(document.getElementById('{plot_id}').dataset.redraws || 0)"))  # fmt: skip


def value(browser, cell_id: str):
    """The API value a cell shows (``data-value``) and its text."""
    raw, text = browser.execute_script(
        f"const c = document.getElementById('{cell_id}'); return [c.dataset.value, c.textContent];"
    )
    try:
        return float(raw), text
    except ValueError:
        return raw, text


def assert_shown(browser, prefix: str, expected: dict, keys) -> None:
    """Each cell ``prefix-key`` holds the API's value exactly, its text rounded to 4 digits."""
    for k in keys:
        got, text = value(browser, f"{prefix}-{k}")
        want = expected[k]
        if isinstance(want, str):
            assert got == want == text, k
            continue
        assert got == pytest.approx(want, rel=1e-15, abs=0), k
        shown = float(text.replace(",", "")) if text != "–" else None
        assert shown == pytest.approx(want, rel=1e-3, abs=1e-12), (k, text)


def set_field(browser, field_id: str, text: str) -> None:
    """Type into a field and fire its change event (as leaving the field does)."""
    browser.execute_script(
        "const e = document.getElementById(arguments[0]); e.value = arguments[1];"
        "e.dispatchEvent(new Event('change'));",
        field_id,
        text,
    )


def screenshot(browser, name: str) -> None:
    """The window as test-artifacts/<name>.png and the whole page as <name>-full.png."""
    browser.execute_script("window.scrollTo(0, 0)")
    browser.save_screenshot(str(ARTIFACTS / f"{name}.png"))
    for _ in range(2):  # the plots resize to the window, which changes the page's height
        height = browser.execute_script("return document.body.scrollHeight")
        browser.set_window_size(1500, min(max(height, 900), 5000))
        time.sleep(0.3)
    browser.save_screenshot(str(ARTIFACTS / f"{name}-full.png"))
    browser.set_window_size(1500, 1100)


TRIP_KEYS = ("status", "running_time_s", "distance_m", "tank_energy_kwh_per_km",
             "tank_energy_kwh_per_pkm", "primary_energy_kwh", "balance_residual_j")  # fmt: skip


def test_trip_tab(browser, page_server):
    open_page(browser, page_server, "tab=trip", "trip")
    lib = api(page_server, "/trip", {"points": 0})
    assert_shown(browser, "trip-sum-A", lib["summary"], TRIP_KEYS)
    before = {p: redraws(browser, p) for p in ("trip-profile", "trip-energy", "trip-forces")}
    assert all(before.values())
    # change two parameters of setting A: the time step and the occupancy
    set_field(browser, "a.dt", "0.2 s")
    set_field(browser, "a.passengers", "60")
    wait(browser, "document.getElementById('trip-profile').dataset.redraws > "
         f"{before['trip-profile']}", what="the profile to redraw")  # fmt: skip
    wait(browser, "!document.querySelector('#tab-trip').classList.contains('busy')")
    lib = api(page_server, "/trip", {"dt": "0.2 s", "passengers": 60, "points": 4000})
    assert_shown(browser, "trip-sum-A", lib["summary"], TRIP_KEYS)
    got, _ = value(browser, "trip-ledger-A-balance_residual_j")
    assert got == lib["ledger"]["balance_residual_j"]
    # the acceleration run of the vehicle (POST /accel), per speed band
    acc = api(page_server, "/accel", {"vehicle": "electric-bus", "to_speed": "50 km/h"})
    assert value(browser, "trip-accel-A-time_s")[0] == acc["time_s"]
    for i, band in enumerate(acc["bands"]):
        assert value(browser, f"trip-accel-A-{i}-time_s")[0] == band["time_s"]
    # the profile shows the API's series: speed over time, as many points
    speed = browser.execute_script("return document.getElementById('trip-profile').data[0].y")
    assert speed == pytest.approx(lib["series"]["columns"]["speed_kmh"], rel=1e-15)
    assert all(redraws(browser, p) > n for p, n in before.items())
    # every plot has axis titles with units
    for p in before:
        titles = browser.execute_script(
            f"const l = document.getElementById('{p}').layout;"
            "return [l.xaxis.title.text, l.yaxis.title.text];")  # fmt: skip
        assert all("[" in t and "]" in t for t in titles), (p, titles)
    assert "a.dt=0.2" in browser.current_url and "a.passengers=60" in browser.current_url
    screenshot(browser, "trip")


def test_trip_link_reproduces_a_comparison(browser, page_server):
    """A link with two settings: the page shows them and the API's numbers for both."""
    state = ("tab=trip&trip.compare=1&a.vehicle=tram&a.route=tram-line&a.coast_distance=400%20m"
             "&b.vehicle=tram&b.route=tram-line")  # fmt: skip
    open_page(browser, page_server, state, "trip")
    assert browser.execute_script("return document.getElementById('a.vehicle').value") == "tram"
    assert browser.execute_script(
        "return document.getElementById('a.coast_distance').value") == "400 m"  # fmt: skip
    a = api(page_server, "/trip", {"vehicle": "tram", "route": "tram-line",
                                   "coast_distance": "400 m", "points": 0})  # fmt: skip
    b = api(page_server, "/trip", {"vehicle": "tram", "route": "tram-line", "points": 0})
    assert_shown(browser, "trip-sum-A", a["summary"], TRIP_KEYS)
    assert_shown(browser, "trip-sum-B", b["summary"], TRIP_KEYS)
    # a route table edited on the page: the dwell of the second stop
    set_field(browser, "a.r-stops-1-dwell", "60 s")
    wait(browser, "location.hash.includes('a.rtable')", what="the edited route in the URL")
    time.sleep(0.3)
    wait(browser, "!document.querySelector('#tab-trip').classList.contains('busy')")
    route = api(page_server, "/presets/routes/tram-line")["route"]
    route["stops"][1]["dwell"] = "60 s"
    lib = api(page_server, "/trip", {"vehicle": "tram", "route": route,
                                     "coast_distance": "400 m", "points": 0})  # fmt: skip
    want = lib["summary"]["running_time_s"]
    cell = "document.getElementById('trip-sum-A-running_time_s')"
    wait(browser, f"Number({cell}.dataset.value) === {want!r}", what="the trip with the new dwell")
    screenshot(browser, "trip-compare")


def choose(browser, select_id: str, option: str) -> None:
    """Pick an option of a select and fire its change event."""
    set_field(browser, select_id, option)


def idle(browser, tab: str) -> None:
    wait(browser, f"!document.querySelector('#tab-{tab}').classList.contains('busy')")


CYCLE_KEYS = ("status", "running_time_s", "distance_m", "tank_energy_kwh_per_km",
              "trace_missed_samples", "max_speed_deficit_kmh")  # fmt: skip


def test_cycle_tab(browser, page_server):
    open_page(browser, page_server, "tab=cycle", "cycle")
    lib = api(page_server, "/cycle", {"points": 0})
    assert_shown(browser, "cycle-sum-value", lib["summary"], CYCLE_KEYS)
    n = redraws(browser, "cycle-speed")
    # a bus on US06 cannot follow every sample: they are marked
    choose(browser, "c.cycle", "us06")
    wait(browser, f"document.getElementById('cycle-speed').dataset.redraws > {n}")
    choose(browser, "c.vehicle", "urban-bus")
    wait(browser, "document.getElementById('c.v-empty_mass')?.value.length > 0")
    wait(browser, f"document.getElementById('cycle-speed').dataset.redraws > {n + 1}")
    idle(browser, "cycle")
    cols = ["time_s", "feasible"]
    lib = api(page_server, "/cycle", {"vehicle": "urban-bus", "cycle": "us06",
                                      "points": 20000, "columns": cols})  # fmt: skip
    assert lib["summary"]["trace_missed_samples"] > 0
    assert_shown(browser, "cycle-sum-value", lib["summary"], CYCLE_KEYS)
    missed = browser.execute_script("return document.getElementById('cycle-speed').data[2].x")
    series = lib["series"]["columns"]
    want = [t for t, ok in zip(series["time_s"], series["feasible"], strict=True) if not ok]
    assert missed == want and len(want) == lib["summary"]["trace_missed_samples"]
    assert "c.cycle=us06" in browser.current_url and "c.vehicle=urban-bus" in browser.current_url
    screenshot(browser, "cycle")


def test_cycle_tab_shows_where_the_energy_goes(browser, page_server):
    """A battery car on the cycle tab: the losses plot draws the API's loss breakdown (labels
    and kWh, terms adding up to the energy from the wall); a car of the constant efficiency
    chain has no breakdown and the plot is hidden."""
    open_page(browser, page_server, "tab=cycle&c.vehicle=bev-car", "cycle")
    wait(browser, "document.getElementById('cycle-losses').dataset.redraws > 0")
    idle(browser, "cycle")
    lib = api(page_server, "/cycle", {"vehicle": "bev-car", "points": 0})
    losses = lib["losses"]
    data = browser.execute_script("const d = document.getElementById('cycle-losses').data[0];"
                                  "return [d.y, d.x];")  # fmt: skip
    assert data[0] == [t["label"] for t in reversed(losses["terms"])]
    assert data[1] == pytest.approx([t["energy_kwh"] for t in reversed(losses["terms"])])
    assert sum(data[1]) == pytest.approx(losses["source_energy_kwh"], rel=1e-9)
    assert "inverter" in data[0] and "charger" in data[0]
    screenshot(browser, "cycle-losses")
    choose(browser, "c.vehicle", "car")
    wait(browser, "document.getElementById('cycle-losses').hidden === true")
    assert "losses" not in api(page_server, "/cycle", {"vehicle": "car", "points": 0})


def test_cycle_tab_runs_an_uploaded_csv(browser, page_server, tmp_path):
    """A cycle CSV chosen in the file input is checked by the API (POST /files/cycle), run,
    shown with the API's numbers for that inline cycle, and kept in the link."""
    csv = tmp_path / "ramp.csv"
    rows = [(t, min(t, 60 - t, 12.0) if t <= 60 else 0.0) for t in range(0, 71)]
    csv.write_text("time_s,speed_mps\n" + "".join(f"{t},{max(v, 0.0)}\n" for t, v in rows))
    open_page(browser, page_server, "tab=cycle", "cycle")
    n = redraws(browser, "cycle-speed")
    browser.find_element("id", "c.cycle-file").send_keys(str(csv))
    wait(browser, f"document.getElementById('cycle-speed').dataset.redraws > {n}")
    idle(browser, "cycle")
    cycle = api(page_server, "/files/cycle", {"text": csv.read_text(), "filename": "ramp.csv"})
    lib = api(page_server, "/cycle", {"cycle": cycle["cycle"], "points": 0})
    assert lib["summary"]["route"] == "ramp" and lib["summary"]["distance_m"] > 400
    assert_shown(browser, "cycle-sum-value", lib["summary"], CYCLE_KEYS)
    assert browser.execute_script("return document.getElementById('c.cycle').value") == "upload"
    assert "c.cycle=upload" in browser.current_url and "c.cfile=" in browser.current_url
    link = browser.current_url.split("#", 1)[1]
    open_page(browser, page_server, link, "cycle")  # the link runs the uploaded cycle again
    assert_shown(browser, "cycle-sum-value", lib["summary"], CYCLE_KEYS)
    # a file the API refuses: its one-line message on the page, the cycle shown unchanged
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,speed_mps\n0,0\n1,-3\n")
    browser.find_element("id", "c.cycle-file").send_keys(str(bad))
    msg = wait(browser, "[...document.querySelectorAll('#tab-cycle .error')].filter(e => "
               "!e.hidden).map(e => e.textContent).join(' ')")  # fmt: skip
    assert "bad.csv" in msg and ">= 0 m/s" in msg
    assert "c.cycle=upload" in browser.current_url
    screenshot(browser, "cycle-upload")


MOVE_AND_WAIT = """
const [id, value, done] = arguments;
const last = () => done(window.tractive.latency.at(-1));
window.addEventListener("tractive-latency", last, {once: true});
const e = document.getElementById(id);
e.value = value;
e.dispatchEvent(new Event("input"));
"""
"""Move a slider and wait in the page for its redrawn plot (no polling from the test)."""


def latency_of_moves(browser, slider_id: str, values) -> list[float]:
    """Milliseconds from each slider move (its input event, as dragging fires) to its redrawn
    plot, as the page measures them (``performance.now``: the API's answer and the redraw),
    printed; the first move warms up and is not counted."""
    out = [browser.execute_async_script(MOVE_AND_WAIT, slider_id, str(v)) for v in values]
    text = ", ".join(f"{m['ms']:.0f} ({m['api_ms']:.0f} + {m['draw_ms']:.0f})" for m in out)
    print(f"{slider_id}: move -> redrawn plot (API + redraw) {text} ms")
    return [m["ms"] for m in out[1:]]


SANE_MS = 2000.0
"""A move's redraw slower than this is a page fault (requests piling up, a redraw of the whole
tab), not load: the issue's 200 ms goal is measured by ``benchmarks/page_latency.py`` (timed
assertions are not tests here: they fail on a loaded machine for reasons not the page's)."""


def assert_redrawn(browser, moves) -> None:
    """Every slider move of ``moves`` ((slider, values) pairs) redraws its plot (the page's
    latency record of each move arrives: MOVE_AND_WAIT waits for it), each within
    :data:`SANE_MS`; the measured times are printed against the 200 ms goal."""
    ms = [m for slider, values in moves for m in latency_of_moves(browser, slider, values)]
    assert len(ms) == sum(len(values) - 1 for _, values in moves)
    print(f"slowest move {max(ms):.0f} ms (goal 200 ms, measured by benchmarks/page_latency.py)")
    assert max(ms) <= SANE_MS, ms


def test_capacity_tab(browser, page_server):
    state = "tab=capacity&cap.rail.signalling=moving-block&cap.rail.dwell_time=30"
    open_page(browser, page_server, state, "capacity")
    spacing = api(page_server, "/capacity/spacing", {
        "reaction_time": "0.5 s", "emergency_deceleration": "3 m/s^2",
        "failure_deceleration": "5 m/s^2", "vehicle_length": "3 m"})  # fmt: skip
    keys = ("capacity_veh_per_h", "critical_speed_kmh", "space_headway_m")
    assert_shown(browser, "cap-spacing", spacing, keys)
    rail = api(page_server, "/capacity/rail", {"signalling": "moving-block", "dwell_time": "30 s"})
    signalling = "return document.getElementById('cap.rail.signalling').value"
    assert browser.execute_script(signalling) == "moving-block"
    assert_shown(browser, "cap-rail", rail, ("capacity_trains_per_h", "headway_s", "limited_by"))
    # sliders: each move redraws its plot (the reaction time of Fig. 2.15's curve)
    n = redraws(browser, "cap-spacing-plot")
    assert_redrawn(browser, [("cap.spacing.reaction_time", [0.6, 0.8, 1.0, 1.2, 1.5, 1.0, 0.7]),
                          ("cap.rail.line_speed", [90, 100, 120, 140, 160])])  # fmt: skip
    assert redraws(browser, "cap-spacing-plot") >= n + 6
    spacing = api(page_server, "/capacity/spacing?curve=200", {
        "reaction_time": "0.7 s", "emergency_deceleration": "3 m/s^2",
        "failure_deceleration": "5 m/s^2", "vehicle_length": "3 m"})  # fmt: skip
    assert_shown(browser, "cap-spacing", spacing, keys)
    curve = browser.execute_script("return document.getElementById('cap-spacing-plot').data[0].y")
    assert curve == pytest.approx(spacing["curve"]["flow_veh_per_h"], rel=1e-15)
    assert "cap.spacing.reaction_time=0.7" in browser.current_url
    los = api(page_server, "/los", {"density": "15 veh/km"})
    assert (
        browser.execute_script("return document.getElementById('cap-los').dataset.los")
        == (los["los"])
    )
    screenshot(browser, "capacity")


def test_capacity_panels_start_at_the_api_defaults(browser, page_server):
    # the sliders take their defaults from the request schema (capacity.js withApiDefaults): each
    # panel first shows the API's answer to an empty body (the bike's free speed, 12 mph in the
    # API, is 19.3 km/h on its km/h slider)
    open_page(browser, page_server, "tab=capacity", "capacity")
    panels = {
        "spacing": ({}, ("capacity_veh_per_h", "critical_speed_kmh", "space_headway_m")),
        "greenshields": ({}, ("capacity_veh_per_h", "critical_speed_kmh")),
        "bike": ({"free_speed": "19.3 km/h"}, ("capacity_bikes_per_h", "jam_density_bikes_per_km")),
        "rail": ({}, ("capacity_trains_per_h", "headway_s", "limited_by")),
        "signal": ({}, ("capacity_veh_per_h",)),
    }
    for panel, (body, keys) in panels.items():
        assert_shown(browser, f"cap-{panel}", api(page_server, f"/capacity/{panel}", body), keys)


def test_queues_tab(browser, page_server):
    open_page(browser, page_server, "tab=queues", "queues")
    body = {"flow": "600 veh/h", "red_time": "30 s", "buffer_length": "60 m",
            "vehicle_length": "6 m", "target_probability": 0.001}  # fmt: skip
    keys = ("mean_arrivals", "buffer_vehicles", "overflow_probability",
            "required_buffer_vehicles", "required_buffer_length_m")  # fmt: skip
    assert_shown(browser, "cap-queue", api(page_server, "/queue", body), keys)
    assert_redrawn(browser, [("cap.queue.red_time", [40, 35, 45])])
    lib = api(page_server, "/queue?curve=200", {**body, "red_time": "45 s"})
    assert_shown(browser, "cap-queue", lib, keys)
    plotted = browser.execute_script("return document.getElementById('cap-queue-plot').data[0].y")
    assert plotted == pytest.approx(lib["curve"]["arrival_probability"], rel=1e-15)
    assert "cap.queue.red_time=45" in browser.current_url
    screenshot(browser, "queues")


def test_microsim_tab(browser, page_server):
    open_page(browser, page_server, "tab=microsim&sim.scenario=signalised-street", "microsim")
    assert not browser.execute_script("return document.querySelector('#tab-microsim').dataset.job")
    browser.execute_script("document.getElementById('sim-run').click()")
    job = wait(browser, "document.querySelector('#tab-microsim').dataset.done", what="the job")
    lib = api(page_server, f"/jobs/{job}")
    assert lib["state"] == "done"
    s = lib["result"]["summary"]
    assert s["collisions"] == 0
    for k in ("collisions", "vehicles_entered", "vehicles_exited", "min_gap_m"):
        got, _ = value(browser, f"sim-sum-{k}")
        assert got == s[k], k
    layout = api(page_server, "/microsim/layout", {"scenario": "signalised-street"})
    shapes = browser.execute_script(
        "return document.getElementById('sim-timespace').layout.shapes"
        ".filter(s => s.type === 'rect').map(s => [s.x0, s.x1, s.fillcolor])")  # fmt: skip
    want = [[p["start_s"], p["end_s"], "#d62728" if p["red"] else "#2ca02c"]
            for p in layout["lights"][0]["phases"]]  # fmt: skip
    assert shapes == want
    for p in ("sim-timespace", "sim-detectors", "sim-fundamental"):
        assert redraws(browser, p) >= 1, p
    flows = browser.execute_script("return document.getElementById('sim-detectors').data[0].y")
    first = [d["flow_veh_per_h"] for d in lib["result"]["detectors"]
             if d["detector_position_m"] == layout["detectors_m"][0]]  # fmt: skip
    # each interval's step, the last one drawn to its end too (it had no width: an audit)
    assert flows == [*first, first[-1]]
    x = browser.execute_script("return document.getElementById('sim-detectors').data[0].x")
    assert x[-1] == min(x[-2] + layout["interval_s"], layout["duration_s"])
    assert "sim.run=1" in browser.current_url
    screenshot(browser, "microsim")


def test_the_page_shows_the_answers_warnings(browser, page_server):
    """The API's warnings (here the issue's unit mistake, 85 W meant as 85 kW) are shown above
    the tabs as the command line prints them, until that endpoint answers without them."""
    open_page(browser, page_server, "tab=trip", "trip")
    call = """const [body, done] = arguments;
      import('/static/core.js').then((m) => m.api('/vmax', body)).then(() => {
        const box = document.getElementById('page-warnings');
        done([box.hidden, box.textContent]);
      }).catch((e) => done([null, String(e)]));"""
    car = {"name": "my-car", "empty_mass": "1.3 t", "max_power": "85 W", "line_speed": "130 km/h"}
    want = api(page_server, "/vmax", {"vehicle": car})["warnings"]
    hidden, text = browser.execute_async_script(call, {"vehicle": car})
    assert hidden is False and text.split("\n") == [f"warning: {w}" for w in want]
    hidden, text = browser.execute_async_script(call, {"vehicle": "car"})
    assert hidden is True and text == ""
    # two requests out at once (settings A and B of a comparison): both answers' warnings,
    # whichever comes last
    both = """const [a, b, done] = arguments;
      import('/static/core.js').then((m) => Promise.all([m.api('/vmax', a), m.api('/vmax', b)]))
        .then(() => done(document.getElementById('page-warnings').textContent));"""
    for pair in (({"vehicle": car}, {"vehicle": "car"}), ({"vehicle": "car"}, {"vehicle": car})):
        assert browser.execute_async_script(both, *pair).split("\n") == [
            f"warning: {w}" for w in want
        ]


MOVE = """
const [id, value] = arguments;
const e = document.getElementById(id);
e.value = value;
e.dispatchEvent(new Event("input"));
"""


def test_a_refused_slider_keeps_its_error_and_dims_the_panel(browser, page_server):
    """Found by an audit of the page: with g > C the signal panel's error went to the tab's box
    only, the next answer of another panel cleared it, and the panel kept showing its last
    (other inputs') capacity at full strength. Now the panel holds its own error, its numbers
    and plot are dimmed (class stale) until its next answer, and other panels leave both."""
    open_page(browser, page_server, "tab=capacity", "capacity")
    err = "document.getElementById('cap-signal-error')"
    browser.execute_script(MOVE, "cap.signal.cycle_length", "40")
    browser.execute_script(MOVE, "cap.signal.effective_green", "60")
    msg = wait(browser, f"!{err}.hidden && {err}.textContent")
    assert "effective_green" in msg and "must be <=" in msg
    assert msg.count("effective_green:") == 1  # the field named once, not "x: x: ..."
    stale = "document.getElementById('cap-signal').classList.contains('stale')"
    assert browser.execute_script(f"return {stale}")
    browser.execute_async_script(MOVE_AND_WAIT, "cap.bike.width", "2.5")  # another panel answers
    assert browser.execute_script(f"return !{err}.hidden && {stale}")
    browser.execute_async_script(MOVE_AND_WAIT, "cap.signal.effective_green", "30")  # g < C again
    wait(browser, f"{err}.hidden && !{stale}")
    body = {"effective_green": "30 s", "cycle_length": "40 s"}
    shown = api(page_server, "/capacity/signal", body)
    assert_shown(browser, "cap-signal", shown, ("capacity_veh_per_h",))


def test_a_refused_trip_input_dims_the_results_before_it(browser, page_server):
    """Found by an audit of the page: a time step of -0.1 s showed its error line, and the
    summary and plots of the run before stayed at full strength under it. They are now dimmed
    (the tab's class stale) until the next run that the API answers."""
    open_page(browser, page_server, "tab=trip", "trip")
    tab = "document.querySelector('#tab-trip')"
    assert not browser.execute_script(f"return {tab}.classList.contains('stale')")
    set_field(browser, "a.dt", "-0.1 s")
    msg = wait(browser, "[...document.querySelectorAll('#tab-trip .error')].filter(e => "
               "!e.hidden).map(e => e.textContent).join(' ')")  # fmt: skip
    assert "dt: must be in [0.0001, 10] s" in msg and "dt: dt:" not in msg
    wait(browser, f"{tab}.classList.contains('stale') && !{tab}.classList.contains('busy')")
    set_field(browser, "a.dt", "0.1 s")
    wait(browser, f"!{tab}.classList.contains('stale') && !{tab}.classList.contains('busy')")


def test_the_force_diagram_names_the_equilibria_it_cannot_draw(browser, page_server):
    """Found by an audit of the page: the bus's 0 % equilibrium (128 km/h, beyond the drawn
    speeds) was dropped from the force diagram without a word; the title now names it."""
    import re

    open_page(browser, page_server, "tab=trip", "trip")
    title = wait(browser, "document.getElementById('trip-forces').layout?.title?.text")
    found = re.search(r"equilibria not drawn: 0 %: ([\d.]+) km/h, off the axis", title)
    drawn = browser.execute_script("return document.getElementById('trip-forces').data[0].x")
    assert found and float(found.group(1)) > max(drawn), title  # beyond the drawn speeds


def test_the_sliders_of_the_other_signalling_are_disabled(browser, page_server):
    """Found by an audit of the page: with moving block the fixed-block sliders (aspects,
    sighting margin) stayed active though not sent, so moving them changed nothing; they are
    disabled now, and the CBTC ones with fixed block."""
    open_page(browser, page_server, "tab=capacity&cap.rail.signalling=moving-block", "capacity")
    off = (
        "return ['aspects', 'sighting_margin', 'system_delay', 'safety_margin'].map(k => "
        "document.getElementById('cap.rail.' + k).disabled)"
    )
    wait(browser, "document.getElementById('cap.rail.aspects').disabled")
    assert browser.execute_script(off) == [True, True, False, False]
    pick = "const e = document.getElementById('cap.rail.signalling'); e.value = 'fixed-block';"
    browser.execute_script(pick + " e.dispatchEvent(new Event('change'));")
    wait(browser, "!document.getElementById('cap.rail.aspects').disabled")
    assert browser.execute_script(off) == [False, False, True, True]
