"""Work limits of the web API: each endpoint refuses work over its limit (HTTP 422, type
``work_limit``, a message naming the limit) so that one request cannot hold the server for long.
They are chosen so that the 2-core development machine answers in about a second at the limit
(jobs: about 20 s); the Python API and the command line have no such limits.
"""

from __future__ import annotations

MAX_TRIP_STEPS = 500_000
"""Time steps of a trip or a drive cycle, estimated before the run (``estimate_steps``; a cycle:
duration / dt). 500,000 steps: the records take about 85 MB, the run about 0.1 s."""
MAX_CYCLE_SAMPLES = 200_000
"""Samples of an inline drive cycle (``POST /cycle`` with ``cycle`` an object): 55 hours at
1 Hz; the run's time steps are limited by :data:`MAX_TRIP_STEPS` too."""
MAX_POINTS = 20_000
"""Samples per column of a returned time series (the download has every sample)."""
MAX_DOWNLOAD_STEPS = MAX_TRIP_STEPS
"""Time steps of a downloaded time series (CSV, Parquet, JSON)."""
MAX_CURVE = 1000
"""Points of a curve for a plot (``?curve=N`` of the capacity and queue endpoints)."""
MAX_FILE_CHARS = 2_000_000
"""Characters of an uploaded vehicle, route or scenario file (``POST /files/{kind}``)."""
MAX_EXPORT_CELLS = 2_000_000
"""Values of a table downloaded through ``POST /export/{stem}``."""
MAX_GRADES = 20
"""Grades of a force diagram (300 speeds each)."""
MAX_DURATIONS = 20
"""Counting intervals of the arrivals table."""
MAX_COUNT = 10_000
"""Largest n of the arrivals table (the command line's bound)."""
MAX_PMF = 20_000
"""Probabilities of the arrivals table: (max_count + 1) × durations."""
MAX_MONTE_CARLO = 2_000_000
"""Red periods of a Monte Carlo check of the queue overflow (about 0.5 s)."""
MAX_SIM_UPDATES = 1e9
"""Vehicle-updates (vehicles × steps, estimated before the run) of a microsimulation job: about
10-20 s on the development machine."""
MAX_SIM_MEMORY = 1e9
"""Memory of a microsimulation job, bytes (``microsim.estimate_size``)."""
MAX_SIM_TRAJECTORY_ROWS = 5_000_000
"""Trajectory samples of a microsimulation job."""
MAX_JOBS_QUEUED = 4
"""Microsimulation jobs waiting for a worker; more are refused (HTTP 429)."""
JOB_WORKERS = 1
"""Microsimulation jobs that run at once (each in its own process; a run uses every core)."""
JOBS_KEPT = 16
"""Finished jobs whose results are kept (the oldest are dropped first)."""

SERIES_COLUMNS = (
    "time_s",
    "position_m",
    "speed_kmh",
    "acceleration_mps2",
    "phase",
    "grade",
    "speed_limit_mps",
    "traction_force_n",
    "brake_force_n",
    "resistance_n",
    "gravity_force_n",
    "traction_power_w",
    "traction_energy_j",
)
"""The default columns of a time series (``Trip.to_pandas`` names; ``state_of_charge`` is added
for vehicles with a battery)."""
