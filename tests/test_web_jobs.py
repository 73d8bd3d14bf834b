"""Microsimulation jobs of the JSON API (a process per run: progress, result, downloads,
cancel) and ``tractive serve``: its help, and a real uvicorn server on a free loopback port."""

from __future__ import annotations

import io
import json
import os
import socket
import subprocess
import sys
import time
import urllib.request

import pandas as pd
import pytest
from fastapi.testclient import TestClient

from tractive import microsim as ms
from tractive.web import create_app

API = "/api/v1"
LONG = {  # about 300 million vehicle-updates: seconds, so that it is cancelled mid-run
    "line": {"length": "50 km", "speed_limit": "50 km/h"},
    "classes": [{"name": "car", "vehicle": "car", "law": "driver"}],
    "demand": {"kind": "max", "vehicles": 20_000},
    "simulation": {"duration": "2 h", "dt": "0.5 s"},
}


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app()) as c:
        yield c


SERVE_WAIT = 300.0
"""Seconds ``tractive serve`` may take to answer /health: it runs a demo trip at startup, which
compiles the route kernel on a fresh cache (35-60 s on 2 busy CPUs)."""


def wait(client, job_id, until=lambda j: j["state"] not in ("queued", "running"), timeout=300):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        job = client.get(f"{API}/jobs/{job_id}").json()
        if until(job):
            return job
        time.sleep(0.05)
    raise AssertionError(f"job {job_id} still {job['state']} after {timeout} s")


def test_job_result_equals_microsim_run(client):
    r = client.post(f"{API}/jobs/microsim", json={"scenario": "car-platoon"})
    assert r.status_code == 202 and r.headers["location"].endswith(r.json()["id"])
    assert r.json()["estimate"]["vehicle_updates"] == 600 * 4500
    job = wait(client, r.json()["id"])
    assert job["state"] == "done" and job["progress"] == 1.0, job["error"]
    ref = ms.run(ms.load_scenario("car-platoon"))
    got, want = job["result"]["summary"], ref.summary()
    for key in ("vehicles_entered", "vehicles_exited", "collisions", "steps"):
        assert got[key] == want[key], key
    for key in ("traction_energy_kwh", "tank_energy_kwh", "min_gap_m", "mean_travel_time_s"):
        assert got[key] == pytest.approx(want[key], rel=1e-12), key
    flows = [d["flow_veh_per_h"] for d in job["result"]["detectors"]]
    assert flows == list(ref.detectors["flow_veh_per_h"])
    # downloads of its tables
    csv = client.get(f"{API}/jobs/{job['id']}/download?table=vehicles&format=csv")
    vehicles = pd.read_csv(io.StringIO(csv.text))
    assert len(vehicles) == len(ref.vehicles)
    pq = client.get(f"{API}/jobs/{job['id']}/download?table=trajectories&format=parquet")
    assert len(pd.read_parquet(io.BytesIO(pq.content))) == len(ref.trajectories)
    js = json.loads(
        client.get(f"{API}/jobs/{job['id']}/download?table=detectors&format=json").content
    )
    assert js["columns"]["flow_veh_per_h"] == flows
    assert job["id"] in [j["id"] for j in client.get(f"{API}/jobs").json()["jobs"]]
    # a finished job is forgotten on DELETE
    assert client.delete(f"{API}/jobs/{job['id']}").json()["state"] == "done"
    assert client.get(f"{API}/jobs/{job['id']}").status_code == 404


def test_a_running_job_is_cancelled(client):
    r = client.post(f"{API}/jobs/microsim", json={"scenario": LONG})
    assert r.status_code == 202, r.text
    job_id = r.json()["id"]
    job = wait(client, job_id, until=lambda j: j["progress"] > 0 or j["state"] != "running")
    assert job["state"] == "running" and 0 < job["progress"] < 1  # cancelled mid-run
    t0 = time.monotonic()
    gone = client.delete(f"{API}/jobs/{job_id}").json()
    assert gone["state"] == "cancelled" and time.monotonic() - t0 < 3.0
    pid = client.app.state.jobs.get(job_id).pid
    with pytest.raises(ProcessLookupError):  # its process ended (and was reaped)
        os.kill(pid, 0)
    assert client.get(f"{API}/jobs/{job_id}").json()["state"] == "cancelled"
    r = client.get(f"{API}/jobs/{job_id}/download")
    assert r.status_code == 409
    assert client.get(f"{API}/jobs/nope").status_code == 404
    assert client.delete(f"{API}/jobs/nope").status_code == 404


def test_a_full_queue_is_refused():
    with TestClient(create_app(max_queued=0, spare=False)) as c:
        r = c.post(f"{API}/jobs/microsim", json={"scenario": "car-platoon"})
    assert r.status_code == 429 and "limit is 0" in r.json()["detail"]


def _env():
    src = os.path.join(os.path.dirname(os.path.dirname(__file__)), "src")
    return {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}


def test_serve_help_and_a_lazy_web_import():
    code = "import sys; import tractive.cli.entry; print('fastapi' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True, text=True)
    assert out.stdout.strip() == "False", out.stderr  # tractive --help stays fast
    cmd = [sys.executable, "-c", "from tractive.cli import main; main()", "serve", "--help"]
    out = subprocess.run(cmd, env=_env(), capture_output=True, text=True)
    assert out.returncode == 0 and "--port" in out.stdout and "127.0.0.1" in out.stdout


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_a_real_server_on_loopback():
    port = free_port()
    cmd = [sys.executable, "-c", "from tractive.cli import main; main()", "serve", "--port",
           str(port)]  # fmt: skip
    server = subprocess.Popen(cmd, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        line = server.stdout.readline().decode()
        assert f"http://127.0.0.1:{port}/api/v1" in line
        url = f"http://127.0.0.1:{port}{API}"
        t0 = time.monotonic()
        while True:
            try:
                with urllib.request.urlopen(f"{url}/health", timeout=2) as r:
                    assert json.load(r)["status"] == "ok"
                break
            except OSError:
                assert time.monotonic() - t0 < SERVE_WAIT and server.poll() is None, "no server"
                time.sleep(0.2)
        req = urllib.request.Request(f"{url}/capacity/signal", data=b'{"lanes": 2}',
                                     headers={"Content-Type": "application/json"})  # fmt: skip
        with urllib.request.urlopen(req, timeout=10) as r:
            assert json.load(r)["capacity_veh_per_h"] == pytest.approx(1200.0)
    finally:
        server.terminate()
        server.wait(timeout=20)


def test_workers_share_the_jobs(tmp_path):
    """Two apps on one state directory, as two worker processes of ``tractive serve
    --workers 2``: a job queued by the one that is not the host runs (in the host), its status
    is seen by both, and the other one cancels it mid-run, ending a process it did not start."""
    host, other = (create_app(spare=False, state_dir=str(tmp_path)) for _ in range(2))
    with TestClient(host) as a, TestClient(other) as b:
        assert a.app.state.jobs.host_file is not None and b.app.state.jobs.host_file is None
        r = b.post(f"{API}/jobs/microsim", json={"scenario": "car-platoon"})
        assert r.status_code == 202, r.text
        job = wait(a, r.json()["id"])
        assert job["state"] == "done", job["error"]
        assert b.get(f"{API}/jobs/{job['id']}").json()["result"] == job["result"]
        csv = b.get(f"{API}/jobs/{job['id']}/download?table=vehicles&format=csv")
        assert csv.status_code == 200 and len(pd.read_csv(io.StringIO(csv.text))) > 0
        r = a.post(f"{API}/jobs/microsim", json={"scenario": LONG})
        job_id = r.json()["id"]
        job = wait(b, job_id, until=lambda j: j["progress"] > 0 or j["state"] != "running")
        assert job["state"] == "running"
        pid = a.app.state.jobs.get(job_id).pid
        assert pid not in b.app.state.jobs.processes  # not b's child
        t0 = time.monotonic()
        assert b.delete(f"{API}/jobs/{job_id}").json()["state"] == "cancelled"
        while a.app.state.jobs.processes:  # the host's watcher reaps it
            assert time.monotonic() - t0 < 3.0, "the job's process still runs"
            time.sleep(0.02)
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
        assert a.get(f"{API}/jobs/{job_id}").json()["state"] == "cancelled"


def test_a_job_of_a_script_piped_on_stdin(tmp_path):
    """The job's process is spawned without re-running the parent's ``<stdin>`` script."""
    script = (
        "from fastapi.testclient import TestClient\n"
        "import time\n"
        "from tractive.web import create_app\n"
        "with TestClient(create_app(spare=False)) as c:\n"
        "    j = c.post('/api/v1/jobs/microsim', json={'scenario': 'car-platoon'}).json()\n"
        "    for _ in range(600):\n"
        "        j = c.get('/api/v1/jobs/' + j['id']).json()\n"
        "        if j['state'] not in ('queued', 'running'):\n"
        "            break\n"
        "        time.sleep(0.1)\n"
        "    print(j['state'], j['error'])\n"
    )
    out = subprocess.run([sys.executable, "-"], input=script, env=_env(), capture_output=True,
                         text=True, timeout=120, cwd=tmp_path)  # fmt: skip
    assert out.stdout.strip() == "done None", out.stderr[-2000:]


@pytest.mark.parametrize("workers", [1, 2])
def test_a_server_of_n_workers(workers, tmp_path):
    """Each new connection goes to one of the workers; the job store's directory is removed
    when the server is stopped (SIGTERM), also with one worker, where uvicorn re-raises it."""
    port = free_port()
    cmd = [sys.executable, "-c", "from tractive.cli import main; main()", "serve", "--port",
           str(port), "--workers", str(workers)]  # fmt: skip
    env = {**_env(), "TMPDIR": str(tmp_path)}
    server = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert f"{workers} worker process" in server.stdout.readline().decode()
        url = f"http://127.0.0.1:{port}{API}"
        pids: set[int] = set()
        t0 = time.monotonic()
        while len(pids) < workers:
            assert time.monotonic() - t0 < SERVE_WAIT and server.poll() is None, f"workers {pids}"
            try:
                with urllib.request.urlopen(f"{url}/health", timeout=2) as r:
                    health = json.load(r)
                assert health["workers"] == workers
                pids.add(health["pid"])
            except OSError:
                time.sleep(0.2)
        assert len(list(tmp_path.glob("tractive-serve-*"))) == 1
    finally:
        server.terminate()
        assert server.wait(timeout=30) in (0, 128 + 15)
    assert not list(tmp_path.glob("tractive-serve-*"))
