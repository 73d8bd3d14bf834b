"""Slider latency of the web page: from a slider's input event to its redrawn plot.

Issue 11: "sliders update the plots within 200 ms". Starts ``tractive serve`` on a free
loopback port (as ``benchmarks/serve_load.py`` does), opens the page in headless Chromium
(Debian's ``chromium`` and ``chromium-driver``, driven by Selenium), and moves each slider of
the Capacity and Queues tabs ``--moves`` times. The page itself measures every move
(``performance.now`` from the input event to the redraw: the API's answer and plotly's
redraw, ``window.tractive.latency``); this script prints p50, p95 and the slowest move per
slider against the 200 ms goal. The first move of each slider warms up and is not counted.

    flock -x /tmp/bench.lock python benchmarks/page_latency.py [--moves 30] [--workers N]

The browser tests (``tests/test_web_page_tabs.py``) check that every move redraws and print
the same measurement; the goal is measured here, not asserted there (timed assertions fail
on a loaded machine for reasons that are not the page's).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from serve_load import free_port, start_server

GOAL_MS = 200.0
SLIDERS = {
    "capacity": [("cap.spacing.reaction_time", (0.5, 2.0)), ("cap.rail.line_speed", (60, 160))],
    "queues": [("cap.queue.red_time", (20, 60))],
}
"""Tab → (slider id, value range) moved through."""


def main() -> None:
    from conftest import find_chromium, start_chromium
    from test_web_page_tabs import MOVE_AND_WAIT, open_page

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--moves", type=int, default=30, help="moves per slider (first not counted)")
    ap.add_argument("--workers", type=int, default=None, help="server processes (default: serve's)")
    args = ap.parse_args()
    found = find_chromium()
    if isinstance(found, str):
        raise SystemExit(f"page_latency: {found}")
    port = free_port()
    server = start_server(port, args.workers)
    driver, profile = start_chromium(found)
    load = os.getloadavg()[0]
    print(f"page latency: {os.cpu_count()} CPUs, load {load:.2f}, {args.moves} moves per slider")
    print(f"{'slider':30s} {'p50 ms':>7s} {'p95 ms':>7s} {'max ms':>7s} {'API p50':>8s}  goal")
    try:
        for tab, sliders in SLIDERS.items():
            open_page(driver, f"http://127.0.0.1:{port}", f"tab={tab}", tab)
            for slider, (lo, hi) in sliders:
                values = np.round(np.linspace(lo, hi, args.moves), 2)
                values[1::2] = values[1::2][::-1]  # back and forth, every value new
                out = [driver.execute_async_script(MOVE_AND_WAIT, slider, str(v)) for v in values]
                ms = np.array([m["ms"] for m in out[1:]])
                api = np.array([m["api_ms"] for m in out[1:]])
                p50, p95, top = np.percentile(ms, 50), np.percentile(ms, 95), ms.max()
                verdict = "met" if top <= GOAL_MS else f"missed ({(ms > GOAL_MS).sum()} slower)"
                print(f"{slider:30s} {p50:7.0f} {p95:7.0f} {top:7.0f} {np.median(api):8.0f}"
                      f"  {GOAL_MS:.0f} ms {verdict}")  # fmt: skip
    finally:
        driver.quit()
        server.terminate()
        server.wait(30)
        shutil.rmtree(profile, ignore_errors=True)
    print(f"load {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
