"""Fixtures of the browser tests (tests/test_web_page_tabs.py): tractive's server (uvicorn on a
free loopback port, in a thread) and a headless Chromium driven by Selenium through
chromedriver (Debian: ``apt-get install chromium chromium-driver``). Without a Chromium, its
driver or Selenium the browser tests skip, and the report header says why.

Also :func:`assert_mean_speed_law`, the check of the recorded resistances of a trip shared by
the road-load, Davis and wind tests."""

from __future__ import annotations

import os
import shutil
import socket
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pytest


def assert_mean_speed_law(v, got, law, min_exact: float = 0.9, accel=None, dt=None) -> None:
    """The resistance recorded for each step (``got[k]``: the row at the step's end, N) against
    ``law(speed)`` (N, increasing in speed), the speeds ``v`` of the rows (tractive.physics.step:
    the resistances at the step's mean speed). A cycle (``accel`` None): every moving step's
    force lies between the law at its start and end speeds, and in at least ``min_exact`` of
    them (the steps that meet their demand) it is the law at (v0 + v1)/2 to 1e-12. A route
    trip (``accel``: the rows' acceleration, ``dt`` the step): the route driver takes the mean
    speed predicted from the previous step's acceleration, max(v0 + a_prev·dt/2, v0/2); in at
    least ``min_exact`` of the moving steps the force is the law there to 1e-12."""
    v = np.asarray(v, dtype=float)
    v0, v1, g = v[:-1], v[1:], np.asarray(got, dtype=float)[1:]
    moving = (v0 > 0) | (v1 > 0)
    if accel is None:
        lo, hi = law(np.minimum(v0, v1)), law(np.maximum(v0, v1))
        tol = 1e-9 + 1e-12 * np.abs(hi)
        inside = (g >= lo - tol) & (g <= hi + tol)
        assert inside[moving].all(), np.flatnonzero(moving & ~inside)[:10]
        speed = 0.5 * (v0 + v1)
    else:
        a_prev = np.asarray(accel, dtype=float)[:-1]
        speed = np.maximum(v0 + 0.5 * a_prev * dt, 0.5 * v0)
    exact = np.isclose(g, law(speed), rtol=1e-12, atol=1e-9)
    assert exact[moving].mean() >= min_exact, exact[moving].mean()


ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts"
"""Screenshots of the browser tests (git-ignored)."""
BROWSERS = ("chromium", "chromium-browser", "google-chrome")
DRIVERS = ("chromedriver", "/usr/lib/chromium/chromedriver")
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--window-size=1500,1100",
)
"""Chromium as root on a closed network: without the background-networking flags it tries to
reach the internet and the machine refuses the connections."""


def find_chromium() -> tuple[str, str] | str:
    """(browser, chromedriver) paths, or the reason the browser tests cannot run.
    ``TRACTIVE_CHROMIUM`` and ``TRACTIVE_CHROMEDRIVER`` name them explicitly."""
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install -e '.[test]')"
    browser = os.environ.get("TRACTIVE_CHROMIUM") or next(
        (p for p in map(shutil.which, BROWSERS) if p), None
    )
    if not browser:
        return "no Chromium found (apt-get install chromium chromium-driver)"
    driver = os.environ.get("TRACTIVE_CHROMEDRIVER") or next(
        (p for p in map(shutil.which, DRIVERS) if p), None
    )
    if not driver:
        return "no chromedriver found (apt-get install chromium-driver)"
    return browser, driver


def pytest_report_header(config: pytest.Config) -> str:
    found = find_chromium()
    if isinstance(found, str):
        return f"browser tests: skipped, {found}"
    return f"browser tests: headless {found[0]} with {found[1]}"


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    """Say whether the browser tests ran, also under ``-q`` (which hides the header)."""
    terminalreporter.write_line(pytest_report_header(terminalreporter.config))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="session")
def page_server():
    """The URL of a tractive server (the page and the API) on a free loopback port."""
    pytest.importorskip("uvicorn")
    import uvicorn

    from tractive.web import create_app

    port = free_port()
    config = uvicorn.Config(create_app(), host="127.0.0.1", port=port, log_level="warning")
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the server did not start")
        time.sleep(0.05)
    yield f"http://127.0.0.1:{port}"
    server.should_exit = True
    thread.join(timeout=30)


def start_chromium(found: tuple[str, str]):
    """(a headless Chromium WebDriver, its fresh profile directory) for the (browser,
    chromedriver) paths of :func:`find_chromium`; the browser tests and
    ``benchmarks/page_latency.py`` start it so."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="tractive-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = found[0]
    for flag in (*CHROMIUM_FLAGS, f"--user-data-dir={profile}"):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(executable_path=found[1]), options=options)
    driver.set_script_timeout(300)  # a first request may wait for a kernel compile
    return driver, profile


@pytest.fixture(scope="session")
def browser():
    """A headless Chromium (Selenium WebDriver); skips with the reason when there is none."""
    found = find_chromium()
    if isinstance(found, str):
        pytest.skip(f"browser tests: {found}")
    driver, profile = start_chromium(found)
    ARTIFACTS.mkdir(exist_ok=True)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)
