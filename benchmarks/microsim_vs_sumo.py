"""Line microsimulation against Eclipse SUMO: vehicle updates per second, memory, scaling, flow.

The same scenario runs in tractive (``tractive.microsim``) and in SUMO: one lane, a straight road
long enough that no vehicle leaves, N = 1,000 / 10,000 / 100,000 vehicles present from t = 0,
1 s steps, a fixed number of steps, no outputs. Printed: vehicle updates per second of both and
their ratio, the cost per vehicle-step of tractive for several N and step counts (linear cost),
the memory per vehicle, and a flow check (deterministic car following: SUMO Krauss with
sigma = 0 and tractive law 1 with the equivalent parameters give the same steady-state flow).

Goals (issue, on a 2-core machine): >= 50x SUMO's vehicle updates per second at N = 100,000
(SUMO does about 1.1 million per second), <= 200 bytes per vehicle without trajectories, cost
linear in vehicles x steps, steady-state flows of both within 5 %.

SUMO comes from PyPI (``eclipse-sumo``), installed by this script into its own environment
``benchmarks/.sumo-venv`` (created when missing; ``--sumo PATH`` uses another ``sumo`` binary,
``--skip-sumo`` runs the tractive part only; without a working SUMO the script says why and runs
the tractive part only).

The common vehicle and its mapping (see also docs/microsim.md, "Mapping to SUMO's Krauss model"):

=================  ==========================  ==============================================
quantity           SUMO vType / lane           tractive
=================  ==========================  ==============================================
length             length = 5 m                Vehicle.vehicle_length = 5 m
standstill gap     minGap = 2.5 m              VehicleClass.min_gap = 2.5 m
reaction time      tau = 1 s                   VehicleClass.reaction_time = 1 s (TE)
acceleration       accel = 2.6 m/s²            Vehicle.comfort_acceleration = 2.6 m/s²
                                               (no resistances, power and force large enough)
deceleration       decel = 4.5 m/s²            VehicleClass.emergency_deceleration (aE) =
                                               failure_deceleration (aF) = 4.5 m/s²,
                                               Vehicle.service_deceleration = 4.5 m/s²
emergency brake    emergencyDecel = 9 m/s²     Vehicle.emergency_deceleration = 9 m/s²
randomness         sigma = 0, speedDev = 0     (deterministic)
speed              lane speed = 13.89 m/s,     Route.simple(speed_limit=13.89 m/s),
                   maxSpeed = 55.56 m/s        Vehicle.line_speed = 55.56 m/s
=================  ==========================  ==============================================

Krauss keeps gap >= tau·v_f + (v_f² − v_l²)/(2·decel) + minGap: the follower and its leader
brake with the same decel, which is Eq. 2.6 with TE = tau and aE = aF = decel. At equal speeds
both keep tau·v + minGap, so the steady flow at speed v is v / (tau·v + minGap + length).

How SUMO is timed: inserting N vehicles on one lane at t = 0 from a route file costs SUMO
O(N²) (2.4 s for 10,000 vehicles, about 6 minutes for 100,000), so the speed runs load the
platoon from a SUMO state file (``--load-state``), written from a template that SUMO itself
saves for a two-vehicle run on the same network. The per-step rate is differential: SUMO's own
"Duration" of a run of 1 + S steps minus that of a run of 1 step, divided by S (the first step
after loading carries a one-off cost linear in N), best of 2 each; SUMO's own whole-run "UPS"
and the wall-clock rate of the whole subprocess are printed too. tractive is timed after a
warm-up run (numba cache), best of 5: ``extra["updates"] / wall_time`` (kernel loop) and the
wall clock of ``microsim.run`` (with building the arrays and the result tables).

The machine is a shared 2-core VM: the script prints the CPU used by other processes and
stolen by the hypervisor; repeated runs vary by tens of per cent (SUMO at N = 100,000 measured
0.35 to 0.98 million updates/s).

Run: python benchmarks/microsim_vs_sumo.py [--sizes 1000 10000 100000] [--steps S]
     [--skip-sumo] [--sumo PATH] [--no-flow-check]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import tracemalloc
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numba
import numpy as np

import tractive as tv
from tractive import microsim as ms
from tractive.microsim import layout as M

HERE = Path(__file__).resolve().parent
DEFAULT_VENV = HERE / ".sumo-venv"

# ---- the common vehicle ----------------------------------------------------------------------
SPEED = 13.89  # lane speed limit, m/s (50 km/h)
MAX_SPEED = 55.56  # vehicle maximum speed (SUMO's passenger default); the lane limit binds
LENGTH = 5.0
MIN_GAP = 2.5
TAU = 1.0
ACCEL = 2.6
DECEL = 4.5
EMERGENCY_DECEL = 9.0
FREE_MARGIN = 3.0  # speed runs: gap over the equilibrium gap tau·v + minGap, m
LANE = "e_0"

SUMO_VTYPE = (
    f'<vType id="car" length="{LENGTH}" minGap="{MIN_GAP}" accel="{ACCEL}" decel="{DECEL}" '
    f'emergencyDecel="{EMERGENCY_DECEL}" sigma="0" tau="{TAU}" speedFactor="1" speedDev="0" '
    f'maxSpeed="{MAX_SPEED}" carFollowModel="Krauss"/>'
)


def tractive_class() -> ms.VehicleClass:
    """Law 1 with the parameters of the SUMO vType (see the module docstring)."""
    vehicle = tv.Vehicle(
        name="sumo-passenger",
        empty_mass=1000.0,
        rotating_mass_factor=0.0,
        max_power=500e3,  # 2.6 m/s² needs 1000·2.6·13.89/0.9 = 40 kW: never power-limited
        max_tractive_force=20e3,  # >= ME·accel = 2.6 kN
        rolling_coefficient=0.0,  # SUMO has no driving resistances
        drag_coefficient=0.0,
        line_speed=MAX_SPEED,
        comfort_acceleration=ACCEL,
        service_deceleration=DECEL,
        emergency_deceleration=EMERGENCY_DECEL,
        reaction_time=TAU,
        vehicle_length=LENGTH,
    )
    return ms.VehicleClass(
        name="krauss-equivalent",
        vehicle=vehicle,
        law="driver",
        reaction_time=TAU,
        emergency_deceleration=DECEL,
        failure_deceleration=DECEL,
        min_gap=MIN_GAP,
    )


def closed_form_flow(v: float = SPEED) -> float:
    """Equilibrium flow of both models at speed v, veh/h."""
    return 3600.0 * v / (TAU * v + MIN_GAP + LENGTH)


def default_steps(n: int) -> int:
    """About 10 million vehicle updates per size, at least 100 steps."""
    return max(100, 10_000_000 // n)


# ---- tractive ----------------------------------------------------------------------------------
def speed_gap() -> float:
    return TAU * SPEED + MIN_GAP + FREE_MARGIN


def speed_road_length(n: int, steps: int) -> float:
    """The platoon, the distance its front covers in the run, and 5 km."""
    return (n - 1) * (LENGTH + speed_gap()) + SPEED * steps + 5000.0


def speed_scenario(n: int, steps: int) -> ms.Scenario:
    """N vehicles at the speed limit, tau·v + minGap + 3 m apart, the last one's front at 0."""
    return ms.Scenario(
        route=tv.Route.simple(speed_road_length(n, steps), speed_limit=SPEED),
        classes=(tractive_class(),),
        demand=ms.Demand(kind="platoon", vehicles=n, initial_speed=SPEED, initial_gap=speed_gap()),
        duration=float(steps),
        dt=1.0,
        name=f"speed-{n}",
    )


@dataclass
class TractiveTiming:
    updates: float
    kernel_s: float
    run_s: float

    @property
    def kernel_ups(self) -> float:
        return self.updates / self.kernel_s

    @property
    def run_ups(self) -> float:
        return self.updates / self.run_s


def time_tractive(n: int, steps: int, repeat: int = 3, specialise: bool = True) -> TractiveTiming:
    """Best of ``repeat`` runs (kernel loop and wall clock of microsim.run; at least 2 runs,
    fewer than ``repeat`` when they take more than 4 s together). ``specialise=False`` forces
    the general update (the one lines with lights, stops, signals or several limits take)."""
    sc = speed_scenario(n, steps)
    kernel, wall, updates = [], [], 0.0
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = ms.run(sc, specialise=specialise)
        wall.append(time.perf_counter() - t0)
        kernel.append(res.wall_time)
        updates = float(res.extra["updates"])
        if res.collisions or len(res.vehicles) != n or res.vehicles["exit_time_s"].notna().any():
            raise RuntimeError(f"tractive speed run N={n}: collisions or vehicles left the line")
        if len(wall) >= 2 and sum(wall) > 4.0:  # long runs: 2 are enough (time budget)
            break
    return TractiveTiming(updates, min(kernel), min(wall))


def state_bytes_per_vehicle() -> tuple[int, str]:
    """Bytes per vehicle of the per-vehicle arrays microsim.run allocates (without trajectories)."""
    parts = {
        f"X ({M.NX}×f8)": M.NX * 8,
        f"XN ({M.NX}×f8)": M.NX * 8,
        f"vstate ({M.VSTATE.itemsize} B) + min gap (f8)": M.VSTATE.itemsize + 8,
        f"ledger (MLEDGER, {M.MLEDGER.itemsize} B)": M.MLEDGER.itemsize,
        "cls (i8)": 8,
        "entry_time (f8)": 8,
    }
    text = " + ".join(f"{k} {v}" for k, v in parts.items())
    return sum(parts.values()), text


def _rss_kib(field: str) -> int | None:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


class OtherLoad:
    """CPU used by other processes since construction, in cores (from /proc/stat minus this
    process and its children); None where /proc/stat is missing."""

    def __init__(self) -> None:
        self.t0 = time.perf_counter()
        self.cpu0 = self._busy()
        self.own0 = self._own()

    @staticmethod
    def _busy() -> tuple[float, float] | None:
        try:
            f = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:9]]
        except (OSError, ValueError):
            return None
        tick = os.sysconf("SC_CLK_TCK")
        busy = f[0] + f[1] + f[2] + f[5] + f[6]  # user nice system irq softirq
        return busy / tick, f[7] / tick  # busy and steal seconds

    @staticmethod
    def _own() -> float:
        t = os.times()
        return t.user + t.system + t.children_user + t.children_system

    def cores(self) -> float | None:
        """Average number of cores busy with other work."""
        now = self._busy()
        if now is None or self.cpu0 is None:
            return None
        wall = max(time.perf_counter() - self.t0, 1e-9)
        other = now[0] - self.cpu0[0] - (self._own() - self.own0)
        return max(other, 0.0) / wall

    def steal(self) -> float | None:
        """Cores stolen by the hypervisor (average)."""
        now = self._busy()
        if now is None or self.cpu0 is None:
            return None
        return (now[1] - self.cpu0[1]) / max(time.perf_counter() - self.t0, 1e-9)


def measure_memory(n: int, steps: int = 10) -> dict[str, float]:
    """tracemalloc peak and retained bytes of microsim.run, and the peak-RSS increase."""
    sc = speed_scenario(n, steps)
    out: dict[str, float] = {}
    # peak RSS: reset the high-water mark (Linux >= 4.0), run, read it back
    rss0 = _rss_kib("VmRSS")
    try:
        Path("/proc/self/clear_refs").write_text("5")
        reset = True
    except OSError:
        reset = False
    res = ms.run(sc)
    hwm = _rss_kib("VmHWM")
    if reset and rss0 is not None and hwm is not None:
        out["rss_peak_delta"] = (hwm - rss0) * 1024.0 / n
    del res
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    res = ms.run(sc)
    cur, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    out["traced_peak"] = (peak - base) / n
    out["traced_retained"] = (cur - base) / n
    vt = res.vehicles.memory_usage(index=True, deep=False).sum()
    out["vehicles_table"] = float(vt) / n
    return out


# ---- SUMO --------------------------------------------------------------------------------------
@dataclass
class Sumo:
    sumo: Path
    netconvert: Path
    version: str
    env: dict[str, str]


@dataclass
class SumoRun:
    duration_s: float  # SUMO's own "Duration" of the simulation loop
    ups: float  # SUMO's own "UPS"
    wall_s: float  # the whole subprocess
    maxrss_kib: int
    inserted: int
    running: int
    collisions: int
    teleports: int
    output: str


def ensure_venv(venv: Path) -> str | None:
    """Create ``venv`` and pip-install eclipse-sumo into it when missing; None or why not."""
    py = venv / "bin" / "python"
    if list(venv.glob("lib/python3*/site-packages/sumo/bin/sumo")):
        return None
    try:
        if not py.exists():
            print(f"creating {venv} ...", flush=True)
            subprocess.run(
                [sys.executable, "-m", "venv", str(venv)],
                check=True,
                capture_output=True,
                text=True,
                timeout=300,
            )
        print(f"pip install eclipse-sumo into {venv} ...", flush=True)
        r = subprocess.run(
            [str(py), "-m", "pip", "install", "--disable-pip-version-check", "-q", "eclipse-sumo"],
            capture_output=True,
            text=True,
            timeout=1200,
        )
    except (OSError, subprocess.SubprocessError) as exc:
        return f"could not create the SUMO environment {venv}: {exc}"
    if r.returncode != 0:
        tail = "\n".join((r.stderr or r.stdout).strip().splitlines()[-5:])
        return f"pip install eclipse-sumo failed (exit {r.returncode}):\n{tail}"
    return None


def find_sumo(sumo_path: str | None, venv: Path) -> tuple[Sumo | None, str]:
    """The sumo and netconvert binaries (installing SUMO when needed); (None, why) on failure."""
    if sumo_path:
        binary = Path(sumo_path)
        if binary.is_dir():
            binary = binary / "sumo"
        if not binary.exists():
            found = shutil.which(sumo_path)
            if not found:
                return None, f"--sumo {sumo_path}: not found"
            binary = Path(found)
    else:
        why = ensure_venv(venv)
        if why:
            return None, why
        found_bins = sorted(venv.glob("lib/python3*/site-packages/sumo/bin/sumo"))
        if not found_bins:
            return None, f"no sumo binary under {venv}/lib/python3*/site-packages/sumo/bin"
        binary = found_bins[-1]
    binary = binary.resolve()
    netconvert = binary.with_name("netconvert")
    if not netconvert.exists():
        nc = shutil.which("netconvert")
        if nc is None:
            return None, f"no netconvert next to {binary} nor on PATH"
        netconvert = Path(nc)
    env = os.environ.copy()
    home = binary.parent.parent
    if "SUMO_HOME" not in env and (home / "data").is_dir():
        env["SUMO_HOME"] = str(home)
    try:
        r = subprocess.run(
            [str(binary), "--version"], capture_output=True, text=True, timeout=60, env=env
        )
    except (OSError, subprocess.SubprocessError) as exc:
        return None, f"{binary} does not run: {exc}"
    if r.returncode != 0:
        return None, f"{binary} --version failed: {r.stderr.strip()[:300]}"
    version = r.stdout.strip().splitlines()[0] if r.stdout.strip() else "unknown version"
    return Sumo(binary, netconvert, version, env), ""


def _run(
    cmd: list[str], env: dict[str, str], cwd: Path, timeout: float
) -> tuple[int, str, float, int]:
    """Run a command; (exit code, output, wall seconds, max RSS KiB of that child)."""
    log = cwd / "run.log"
    t0 = time.perf_counter()
    with log.open("w") as fh:
        p = subprocess.Popen(cmd, stdout=fh, stderr=subprocess.STDOUT, cwd=cwd, env=env)
        timer = threading.Timer(timeout, p.kill)
        timer.start()
        try:
            _, status, usage = os.wait4(p.pid, 0)
        finally:
            timer.cancel()
        p.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - t0
    return p.returncode, log.read_text(errors="replace"), wall, int(usage.ru_maxrss)


def _stat(pattern: str, text: str, default: float = 0.0) -> float:
    m = re.search(pattern, text)
    return float(m.group(1)) if m else default


def run_sumo(s: Sumo, args: list[str], cwd: Path, timeout: float = 900.0) -> SumoRun:
    cmd = [
        str(s.sumo),
        *args,
        "--no-step-log",
        "--no-warnings",
        "--duration-log.statistics",
        "true",
    ]
    code, out, wall, rss = _run(cmd, s.env, cwd, timeout)
    if code != 0:
        raise RuntimeError(f"sumo failed (exit {code}): {' '.join(cmd)}\n{out[-1500:]}")
    m = re.search(r"Duration: ([\d.]+)(ms|s)\b", out)
    if not m:
        raise RuntimeError(f"no 'Duration' in SUMO's performance log:\n{out[-1500:]}")
    dur = float(m.group(1)) / (1000.0 if m.group(2) == "ms" else 1.0)
    return SumoRun(
        duration_s=dur,
        ups=_stat(r"UPS: ([\d.]+)", out),
        wall_s=wall,
        maxrss_kib=rss,
        inserted=int(_stat(r"Inserted: (\d+)", out)),
        running=int(_stat(r"Running: (\d+)", out)),
        collisions=int(_stat(r"Collisions: (\d+)", out)),
        teleports=int(_stat(r"Teleports: (\d+)", out)),
        output=out,
    )


def build_net(s: Sumo, d: Path, length: float, name: str = "road") -> Path:
    """A single-lane straight edge 'e' of ``length`` m at the speed limit."""
    (d / f"{name}.nod.xml").write_text(
        f'<nodes><node id="a" x="0" y="0"/><node id="b" x="{length:.2f}" y="0"/></nodes>\n'
    )
    (d / f"{name}.edg.xml").write_text(
        f'<edges><edge id="e" from="a" to="b" numLanes="1" speed="{SPEED}"/></edges>\n'
    )
    net = d / f"{name}.net.xml"
    code, out, _, _ = _run(
        [
            str(s.netconvert),
            "--node-files",
            f"{name}.nod.xml",
            "--edge-files",
            f"{name}.edg.xml",
            "--no-turnarounds",
            "true",
            "--no-warnings",
            "true",
            "-o",
            net.name,
        ],
        s.env,
        d,
        300.0,
    )
    if code != 0:
        raise RuntimeError(f"netconvert failed (exit {code}):\n{out[-1500:]}")
    return net


def _routes(body: str) -> str:
    return f'<routes>\n{SUMO_VTYPE}\n<route id="r" edges="e"/>\n{body}</routes>\n'


def state_template(s: Sumo, d: Path, net: Path) -> ET.Element:
    """SUMO's own state file of two vehicles at the speed limit, saved at t = 1 s."""
    body = "".join(
        f'<vehicle id="{i}" type="car" route="r" depart="0" departPos="{x}" '
        f'departSpeed="{SPEED}"/>\n'
        for i, x in ((0, 105.0), (1, 55.0))
    )
    (d / "tmpl.rou.xml").write_text(_routes(body))
    run_sumo(
        s,
        [
            *("-n", net.name, "-r", "tmpl.rou.xml", "--step-length", "1", "--end", "2"),
            *("--save-state.times", "1", "--save-state.files", "tmpl.state.xml"),
        ],
        d,
    )
    root = ET.parse(d / "tmpl.state.xml").getroot()
    vehs = [c for c in root if c.tag == "vehicle"]
    if len(vehs) != 2 or float(root.get("time", "nan")) != 1.0:
        raise RuntimeError("unexpected SUMO state template (vehicles or time)")
    a = vehs[0].attrib
    if a.get("departPos") != "105.00" or a["state"].split()[3] != "105.00":
        raise RuntimeError(f"unexpected SUMO state template vehicle: {a}")
    if [float(x) for x in a["pos"].split()[:2]] != [105.0, 105.0 - LENGTH]:
        raise RuntimeError(f"unexpected SUMO state template pos: {a['pos']}")
    return root


def write_state(template: ET.Element, path: Path, positions: np.ndarray) -> None:
    """A state file with vehicles 0..N-1 at lane positions ``positions`` (fronts, downstream
    first) moving at the speed limit, built from SUMO's template."""
    n = positions.size
    va = next(c for c in template if c.tag == "vehicle").attrib
    parts = []
    for k, v in va.items():
        if k == "id":
            parts.append('id="{i}"')
        elif k == "departPos":
            parts.append('departPos="{x}"')
        elif k == "state":
            st = v.split()
            st[3] = "{x}"
            parts.append(f'state="{" ".join(st)}"')
        elif k == "pos":
            p = v.split()
            p[0], p[1] = "{x}", "{xb}"
            parts.append(f'pos="{" ".join(p)}"')
        else:
            parts.append(f"{k}={quoteattr(v).replace('{', '{{').replace('}', '}}')}")
    line = "    <vehicle " + " ".join(parts) + "/>\n"
    root_attrs = " ".join(f"{k}={quoteattr(v)}" for k, v in template.attrib.items() if "{" not in k)
    with path.open("w") as f:
        f.write(f'<?xml version="1.0" encoding="UTF-8"?>\n<snapshot {root_attrs}>\n')
        for child in template:
            if child.tag in ("vehicle", "lane"):
                continue
            if child.tag == "delay":  # vehicle counters: running, loaded
                child = ET.Element(child.tag, dict(child.attrib))
                child.set("number", str(n))
                child.set("begin", str(n))
            child.tail = "\n"
            f.write("    " + ET.tostring(child, encoding="unicode"))
        f.writelines(
            line.format(i=i, x=f"{x:.2f}", xb=f"{x - LENGTH:.2f}") for i, x in enumerate(positions)
        )
        ids = " ".join(str(i) for i in range(n - 1, -1, -1))  # upstream first
        f.write(f'    <lane id="{LANE}">\n        <vehicles value="{ids}"/>\n    </lane>\n')
        f.write("</snapshot>\n")


@dataclass
class SumoTiming:
    n: int
    steps: int
    per_step_ups: float  # differential
    own_ups: float  # SUMO's UPS of the whole 1 + steps run
    wall_ups: float  # updates / wall clock of the whole subprocess
    maxrss_kib: int
    coarse: bool  # the differential duration is < 1 s (SUMO logs durations to 10 ms)


def time_sumo(s: Sumo, d: Path, n: int, steps: int, repeat: int = 2) -> SumoTiming:
    """SUMO on the speed scenario: a 1-step and a (1 + steps)-step run from the same state
    (best of ``repeat`` each)."""
    net = build_net(s, d, speed_road_length(n, steps) + LENGTH, name=f"speed{n}")
    tmpl = state_template(s, d, net)
    spacing = LENGTH + speed_gap()
    # SUMO lane positions = tractive positions + LENGTH (the last vehicle's back at 0)
    positions = LENGTH + spacing * np.arange(n - 1, -1, -1, dtype=float)
    state = d / f"state{n}.xml"
    write_state(tmpl, state, positions)
    t_begin = 1.0
    common = ["-n", net.name, "--load-state", state.name, "--step-length", "1"]
    refs, fulls = [], []
    for _ in range(repeat):  # best of: the machine is shared
        refs.append(run_sumo(s, [*common, "--end", f"{t_begin + 1:g}"], d))
        fulls.append(run_sumo(s, [*common, "--end", f"{t_begin + 1 + steps:g}"], d))
    for r in refs + fulls:
        if r.running != n or r.collisions or r.teleports:
            raise RuntimeError(
                f"SUMO speed run N={n}: running {r.running}, collisions {r.collisions}, "
                f"teleports {r.teleports}\n{r.output[-800:]}"
            )
    ref = min(refs, key=lambda r: r.duration_s)
    full = min(fulls, key=lambda r: r.duration_s)
    per_step = (full.duration_s - ref.duration_s) / steps
    state.unlink()
    return SumoTiming(
        n=n,
        steps=steps,
        per_step_ups=n / per_step if per_step > 0 else float("inf"),
        own_ups=full.ups,
        wall_ups=n * (steps + 1) / min(r.wall_s for r in fulls),
        maxrss_kib=full.maxrss_kib,
        coarse=full.duration_s - ref.duration_s < 1.0,
    )


# ---- flow check --------------------------------------------------------------------------------
@dataclass
class FlowCase:
    name: str
    why: str
    dt: float
    duration: float
    detector: float  # tractive position; SUMO's is + LENGTH
    window: tuple[float, float]  # steady intervals [start, end), s
    road: float
    platoon: int  # > 0: standing platoon at jam density; 0: entry as fast as possible


def flow_cases() -> list[FlowCase]:
    n = 1200
    front = (n - 1) * (LENGTH + MIN_GAP)
    h = 3600.0 / closed_form_flow()
    end = 60.0 * int(0.85 * n * h / 60.0)
    return [
        FlowCase(
            name="queue discharge, dt = 1 s",
            why=(
                f"{n} vehicles standing at jam spacing (length + minGap) start together; the "
                "downstream flow is set by the car following alone (no insertion logic)"
            ),
            dt=1.0,
            duration=60.0 * int(n * h / 60.0 + 5),
            detector=front + 500.0,
            window=(300.0, end),
            road=front + 2500.0,
            platoon=n,
        ),
        FlowCase(
            name="saturated entry, dt = 0.5 s",
            why=(
                "entries as fast as each model admits (tractive demand 'max', SUMO flow with "
                "departPos=base departSpeed=max); 0.5 s because SUMO inserts only at step "
                "boundaries: with 1 s steps its entry headways round up from 1.54 s towards 2 s"
            ),
            dt=0.5,
            duration=1200.0,
            detector=2000.0,
            window=(300.0, 1200.0),
            road=4000.0,
            platoon=0,
        ),
    ]


def tractive_flow(case: FlowCase) -> np.ndarray:
    """Flows (veh/h) per 60 s interval at the detector."""
    if case.platoon:
        demand = ms.Demand(kind="platoon", vehicles=case.platoon, initial_speed=0.0)
    else:
        demand = ms.Demand(kind="max", vehicles=int(case.duration))
    sc = ms.Scenario(
        route=tv.Route.simple(case.road, speed_limit=SPEED),
        classes=(tractive_class(),),
        demand=demand,
        duration=case.duration,
        dt=case.dt,
        detectors=(case.detector,),
        interval=60.0,
        name=case.name,
    )
    res = ms.run(sc)
    if res.collisions:
        raise RuntimeError(f"tractive flow case {case.name}: {res.collisions} collisions")
    return res.detectors["flow_veh_per_h"].to_numpy()


def sumo_flow(s: Sumo, d: Path, case: FlowCase) -> np.ndarray:
    """Flows (veh/h) per 60 s interval at an induction loop (E1)."""
    tag = "discharge" if case.platoon else "entry"
    net = build_net(s, d, case.road + LENGTH, name=f"flow-{tag}")
    if case.platoon:
        spacing = LENGTH + MIN_GAP
        body = "".join(
            f'<vehicle id="{i}" type="car" route="r" depart="0" '
            f'departPos="{LENGTH + spacing * (case.platoon - 1 - i):.2f}" departSpeed="0"/>\n'
            for i in range(case.platoon)  # front vehicle first
        )
    else:
        body = (
            f'<flow id="f" type="car" route="r" begin="0" end="{case.duration:g}" '
            'vehsPerHour="7200" departPos="base" departSpeed="max"/>\n'
        )
    (d / f"{tag}.rou.xml").write_text(_routes(body))
    (d / f"{tag}.add.xml").write_text(
        f'<additional><inductionLoop id="loop" lane="{LANE}" pos="{case.detector + LENGTH:.2f}" '
        f'period="60" file="{tag}.e1.xml"/></additional>\n'
    )
    r = run_sumo(
        s,
        [
            *("-n", net.name, "-r", f"{tag}.rou.xml", "-a", f"{tag}.add.xml"),
            *("--step-length", f"{case.dt:g}", "--end", f"{case.duration:g}"),
        ],
        d,
    )
    if r.collisions or r.teleports:
        raise RuntimeError(f"SUMO flow case {case.name}: collisions/teleports\n{r.output[-800:]}")
    if case.platoon and r.inserted != case.platoon:
        raise RuntimeError(f"SUMO inserted {r.inserted} of {case.platoon} platoon vehicles")
    root = ET.parse(d / f"{tag}.e1.xml").getroot()
    counts = [
        (float(iv.get("begin", "0")), float(iv.get("nVehContrib", "0")))
        for iv in root.iter("interval")
    ]
    counts.sort()
    return np.array([c * 60.0 for _, c in counts])  # veh per 60 s -> veh/h


def steady(flows: np.ndarray, window: tuple[float, float]) -> float:
    starts = 60.0 * np.arange(flows.size)
    sel = (starts >= window[0]) & (starts + 60.0 <= window[1])
    return float(flows[sel].mean())


# ---- main --------------------------------------------------------------------------------------
def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    ap.add_argument("--steps", type=int, default=None, help="steps for every size")
    ap.add_argument("--skip-sumo", action="store_true", help="tractive only")
    ap.add_argument("--sumo", default=None, help="path of a sumo binary (skips the venv)")
    ap.add_argument("--sumo-venv", default=str(DEFAULT_VENV), help="venv for eclipse-sumo")
    ap.add_argument("--no-flow-check", action="store_true")
    args = ap.parse_args()
    sizes = sorted(set(args.sizes))
    steps_of = {n: args.steps or default_steps(n) for n in sizes}
    t_start = time.perf_counter()
    load_all = OtherLoad()

    print("microsim vs SUMO: one lane, straight road, vehicles present from t = 0, 1 s steps")
    lavg = Path("/proc/loadavg").read_text().split()[0] if Path("/proc/loadavg").exists() else "?"
    print(
        f"machine: {os.cpu_count()} CPUs (load average {lavg}), numba {numba.__version__} with "
        f"{numba.get_num_threads()} threads, Python {sys.version.split()[0]}"
    )
    sumo: Sumo | None = None
    if args.skip_sumo:
        print("SUMO: skipped (--skip-sumo)")
    else:
        sumo, why = find_sumo(args.sumo, Path(args.sumo_venv))
        if sumo is None:
            print(f"SUMO: not available, running the tractive part only. Reason: {why}")
        else:
            print(f"SUMO: {sumo.version} ({sumo.sumo}); single-threaded simulation loop")
    print(
        f"scenario: platoon at {SPEED} m/s, gap tau·v + minGap + {FREE_MARGIN:g} m "
        f"= {speed_gap():.2f} m, length {LENGTH:g} m; no outputs, no detectors"
    )

    # warm-up: numba compile or cache load
    t0 = time.perf_counter()
    ms.run(speed_scenario(100, 10))
    print(f"tractive warm-up (numba compile / cache load): {time.perf_counter() - t0:.2f} s\n")

    work = Path(tempfile.mkdtemp(prefix="tractive-sumo-"))
    try:
        # ---- 1. vehicle updates per second
        rows = []
        general: TractiveTiming | None = None
        for n in sizes:
            steps = steps_of[n]
            load = OtherLoad()
            tt = time_tractive(n, steps, repeat=5)
            if n == max(sizes):
                general = time_tractive(n, steps, repeat=3, specialise=False)
            numba.set_num_threads(1)
            try:
                t1 = time_tractive(n, steps, repeat=2)
            finally:
                numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
            st: SumoTiming | None = None
            if sumo is not None:
                try:
                    st = time_sumo(sumo, work, n, steps)
                except (RuntimeError, OSError, ET.ParseError) as exc:
                    print(f"SUMO run N={n} failed: {exc}")
            rows.append((n, steps, tt, t1, st, load.cores()))
            print(f"  done N = {n:,} ({steps} steps)", flush=True)
        print("\n1. Vehicle updates per second (M = 10^6)")
        hdr = (
            f"{'N':>9} {'steps':>6} | {'tractive':>9} {'1 thread':>9} {'run()':>8} | "
            f"{'SUMO':>7} {'SUMO UPS':>8} {'wall':>7} | {'ratio':>6} {'1 thr':>6} {'wall':>6} | "
            f"{'other':>5}"
        )
        print(hdr)
        print("-" * len(hdr))
        for n, steps, tt, t1, st, other in rows:
            line = (
                f"{n:>9,} {steps:>6} | {tt.kernel_ups / 1e6:>8.1f}M {t1.kernel_ups / 1e6:>8.1f}M "
                f"{tt.run_ups / 1e6:>7.1f}M | "
            )
            if st is None:
                line += f"{'-':>7} {'-':>8} {'-':>7} | {'-':>6} {'-':>6} {'-':>6}"
            else:
                line += (
                    f"{st.per_step_ups / 1e6:>6.2f}{'~' if st.coarse else 'M'} "
                    f"{st.own_ups / 1e6:>7.2f}M "
                    f"{st.wall_ups / 1e6:>6.2f}M | {tt.kernel_ups / st.per_step_ups:>5.1f}x "
                    f"{t1.kernel_ups / st.per_step_ups:>5.1f}x {tt.run_ups / st.wall_ups:>5.1f}x"
                )
            print(line + (f" | {other:>5.2f}" if other is not None else " |     -"))
        print(
            "tractive = extra['updates'] / wall_time (kernel loop, default threads); 1 thread = "
            "the same with numba.set_num_threads(1);\nrun() = updates / wall clock of "
            "microsim.run. SUMO = per-step rate (Duration of 1 + S steps minus 1 step, from a "
            "state file);\nSUMO UPS = SUMO's own UPS of the whole run; wall = updates / wall "
            "clock of the SUMO process (loading included).\nratio = tractive / SUMO; 1 thr = "
            "tractive 1 thread / SUMO; wall = run() / SUMO wall.\nother = cores used by other "
            "processes meanwhile (of 2; numba's 2 threads slow down a lot when one core is busy)."
        )
        if any(r[4] is not None and r[4].coarse for r in rows):
            print(
                "~ = SUMO's differential time is under 1 s (10 ms log resolution): use more steps"
            )
        big = [r for r in rows if r[0] == 100_000 and r[4] is not None]
        if big:
            ratio = big[0][2].kernel_ups / big[0][4].per_step_ups
            verdict = "met" if ratio >= 50 else "NOT met"
            print(f"goal >= 50x SUMO at N = 100,000: {ratio:.1f}x -> {verdict}")
        if general is not None:
            n_big, _, _, _, st_big, _ = rows[-1]
            text = (
                f", {general.kernel_ups / st_big.per_step_ups:.1f}x SUMO"
                if st_big is not None
                else ""
            )
            print(
                f"this scenario takes the streamlined update (driver law, no lights, one limit, "
                f"one grade); the general update\n(specialise=False, as on lines with lights, "
                f"several limits or grades, or timetable and fixed-block classes) at "
                f"N = {n_big:,}: {general.kernel_ups / 1e6:.1f}M{text}"
            )

        # ---- 2. scaling
        print("\n2. Cost of tractive per vehicle-step (kernel loop; run() in brackets)")
        scale_sizes = list(sizes)
        if max(sizes) * 10 <= 1_000_000:
            scale_sizes.append(max(sizes) * 10)
        print(f"{'N':>10} {'steps':>6} {'updates':>12} {'kernel s':>9} {'ns/veh-step':>18}")
        per = []
        for n in scale_sizes:
            base = steps_of.get(n, max(10, default_steps(n)))
            for steps in (base, 2 * base):
                tt = time_tractive(n, steps, repeat=3)
                ns_k = tt.kernel_s / tt.updates * 1e9
                ns_r = tt.run_s / tt.updates * 1e9
                per.append(ns_k)
                print(
                    f"{n:>10,} {steps:>6} {tt.updates:>12,.0f} {tt.kernel_s:>9.3f} "
                    f"{ns_k:>8.1f} ({ns_r:>6.1f})"
                )
        print(
            f"kernel cost per vehicle-step: {min(per):.1f} to {max(per):.1f} ns "
            f"(max/min {max(per) / min(per):.2f}; linear cost = constant)"
        )

        # ---- 3. memory
        print("\n3. Memory of tractive per vehicle (no trajectories)")
        b, text = state_bytes_per_vehicle()
        print(f"per-vehicle arrays of microsim.run: {text} = {b} bytes/vehicle (goal <= 200)")
        n_mem = max(sizes)
        mem = measure_memory(n_mem)
        print(
            f"N = {n_mem:,}, measured: tracemalloc peak {mem['traced_peak']:.0f} B/vehicle, "
            f"retained with the result {mem['traced_retained']:.0f} B/vehicle (vehicles table "
            f"{mem['vehicles_table']:.0f} B/vehicle)"
        )
        if "rss_peak_delta" in mem:
            print(f"peak RSS increase during microsim.run: {mem['rss_peak_delta']:.0f} B/vehicle")
        sr = [r[4] for r in rows if r[4] is not None]
        if len(sr) >= 2:
            lo, hi = sr[0], sr[-1]
            marginal = (hi.maxrss_kib - lo.maxrss_kib) * 1024.0 / (hi.n - lo.n)
            print(
                f"SUMO for comparison: max RSS {lo.maxrss_kib / 1024:.0f} MiB at N = {lo.n:,}, "
                f"{hi.maxrss_kib / 1024:.0f} MiB at N = {hi.n:,}: {marginal:.0f} B/vehicle"
            )

        # ---- 4. flow check
        ok = True
        if not args.no_flow_check:
            qc = closed_form_flow()
            print(
                f"\n4. Flow check (SUMO Krauss sigma = 0 vs tractive law 1, aE = aF = decel); "
                f"closed form v/(tau·v + minGap + length) at {SPEED} m/s = {qc:.1f} veh/h"
            )
            for case in flow_cases():
                qt = tractive_flow(case)
                q_t = steady(qt, case.window)
                w0, w1 = case.window
                print(f"- {case.name}: {case.why}")
                print(
                    f"  detector at {case.detector:.0f} m, 60 s intervals, steady window "
                    f"[{w0:.0f}, {w1:.0f}) s"
                )
                print(f"  tractive: {q_t:.1f} veh/h ({(q_t / qc - 1) * 100:+.2f} % vs closed form)")
                if sumo is None:
                    ok_t = abs(q_t / qc - 1) <= 0.05
                    print(
                        f"  SUMO: not run (tractive vs closed form: {'PASS' if ok_t else 'FAIL'})"
                    )
                    continue
                try:
                    qs = sumo_flow(sumo, work, case)
                except (RuntimeError, OSError, ET.ParseError) as exc:
                    print(f"  SUMO: failed: {exc}")
                    ok = False
                    continue
                q_s = steady(qs, case.window)
                dev = abs(q_t - q_s) / q_s
                verdict = "PASS" if dev <= 0.05 else "FAIL"
                ok = ok and dev <= 0.05
                print(f"  SUMO:     {q_s:.1f} veh/h ({(q_s / qc - 1) * 100:+.2f} % vs closed form)")
                print(f"  tractive vs SUMO: {dev * 100:.2f} % -> {verdict} (within 5 %)")
                sel = slice(int(w0 // 60), int(w1 // 60))
                print(f"  per interval, tractive: {np.round(qt[sel]).astype(int).tolist()}")
                print(f"  per interval, SUMO:     {np.round(qs[sel]).astype(int).tolist()}")
            if sumo is not None:
                print(f"flow check: {'PASS' if ok else 'FAIL'}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    oc, sc_ = load_all.cores(), load_all.steal()
    if oc is not None and sc_ is not None:
        hint = " (timings of a loaded 2-core machine are low: rerun)" if oc + sc_ > 0.2 else ""
        print(
            f"other processes used {oc:.2f} cores and the hypervisor stole {sc_:.2f} cores on "
            f"average during the run{hint}"
        )
    print(f"total time: {time.perf_counter() - t_start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
