"""Endpoints of flows and capacity (seed §2.5-2.6): ``tractive capacity spacing|greenshields|
bike|rail|signal``, ``los``, ``queue``, ``arrivals`` and ``modes``; the numbers are the
library's (:mod:`tractive.traffic.report`)."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query
from fastapi.responses import Response

from tractive.traffic import report as T
from tractive.traffic.rail import check_signalling_fields
from tractive.web import curves as C
from tractive.web import limits as L
from tractive.web.inputs import Inputs, check_count, check_work
from tractive.web.routes_trips import json_response
from tractive.web.schemas import (
    ArrivalsIn,
    BikeIn,
    GreenshieldsIn,
    LosIn,
    QueueIn,
    RailIn,
    SignalIn,
    SpacingIn,
)

router = APIRouter()

Curve = Annotated[
    int,
    Query(description=f"Points of a curve for a plot (``curve`` in the answer), 0 (none) or "
          f"2 to {L.MAX_CURVE:,}"),
]  # fmt: skip


@router.post("/capacity/spacing", summary="Capacity at minimum safe spacing")
def spacing(body: SpacingIn, curve: Curve = 0) -> Response:
    """Seed §2.5.3, Eq. 2.6, Figs. 2.14/2.15: Q, v_crit and the numeric check; ``curve``: f(v)
    up to the speed the numeric check searched to."""
    with Inputs() as u:
        f = u.fields(body)
        rep = T.spacing_report(**f)
        if curve:
            top = rep["numeric_search_max_speed_kmh"] / 3.6
            args = (f["reaction_time"], f["emergency_deceleration"], f["failure_deceleration"])
            rep["curve"] = C.spacing_curve(*args, f["vehicle_length"], top, curve)
        return json_response(rep)


@router.post("/capacity/greenshields", summary="Greenshields capacity")
def greenshields(body: GreenshieldsIn, curve: Curve = 0) -> Response:
    """Q = VF·ρJ/4 at v_crit = VF/2 (seed §2.5.4, Fig. 2.17), and the triangular diagram;
    ``curve``: f(v), f(ρ) and v(ρ)."""
    with Inputs() as u:
        f = u.fields(body)
        rep = T.greenshields_report(**f)
        if curve:
            rep["curve"] = C.greenshields_curve(
                f["free_speed"], f["jam_density"], f["wave_speed"], curve
            )
        return json_response(rep)


@router.post("/capacity/bike", summary="Bike-lane capacity")
def bike(body: BikeIn, curve: Curve = 0) -> Response:
    """Greenshields model of a bike lane (seed §2.5.4, Fig. 2.19); ``curve``: f(v)."""
    with Inputs() as u:
        f = u.fields(body)
        rep = T.bike_report(**f)
        if curve:
            rep["curve"] = C.bike_curve(f["width"], f["free_speed"], curve)
        return json_response(rep)


@router.post("/capacity/rail", summary="Rail line capacity")
def rail(body: RailIn, curve: Curve = 0) -> Response:
    """Fixed block (Fig. 2.20) or moving block, station headway, optimum line speed (§2.5.5);
    ``curve``: the capacity over line speed."""
    with Inputs() as u:
        check_signalling_fields(body.signalling, body.model_fields_set)
        f = u.fields(body)
        aspects = check_count(body.aspects, "aspects", 3, 10)
        pax = check_count(body.train_capacity, "train_capacity", 0, 100_000)
        rep = T.rail_report(signalling=body.signalling, aspects=aspects, train_capacity=pax, **f)
        if curve:
            vmax, ae, lt = (
                f.pop("line_speed"),
                f.pop("emergency_deceleration"),
                f.pop("train_length"),
            )
            rail = {"signalling": body.signalling, "aspects": aspects, **f}
            rep["curve"] = C.rail_curve(vmax, ae, lt, curve, **rail)
        return json_response(rep)


@router.post("/capacity/signal", summary="Signalised approach capacity")
def signal(body: SignalIn, curve: Curve = 0) -> Response:
    """c = N·s·g/C (HCM), with the HCM numbers the seed quotes; ``curve``: c over g."""
    with Inputs() as u:
        f = u.fields(body)
        lanes = check_count(body.lanes, "lanes", 1, 20)
        rep = T.signal_report(lanes=lanes, **f)
        if curve:
            rep["curve"] = C.signal_curve(f["saturation_flow"], f["cycle_length"], lanes, curve)
        return json_response(rep)


@router.post("/los", summary="HCM 2000 level of service")
def los(body: LosIn) -> Response:
    """By density (Tab. 2.5) or by the share of the free speed (Tab. 2.6); no field: the
    table."""
    with Inputs() as u:
        return json_response(T.los_report(**u.fields(body)))


@router.post("/queue", summary="Queue overflow at a red light")
def queue(body: QueueIn, curve: Curve = 0) -> Response:
    """P(n > NB) of the arrivals in a red time and the buffer for a target (seed §2.6,
    Fig. 2.23), with an optional Monte Carlo check (at most 2,000,000 red periods);
    ``curve``: P(n > NB) and P(n) over NB."""
    from tractive.traffic.arrivals import queue_report
    from tractive.traffic.monte_carlo import overflow_monte_carlo

    with Inputs() as u:
        v = u.fields(body)
        lam, tr = v["flow"], v["red_time"]
        check_work("monte_carlo", body.monte_carlo, L.MAX_MONTE_CARLO, "red periods")
        check_count(body.monte_carlo, "monte_carlo", 0, L.MAX_MONTE_CARLO)
        rep = queue_report(
            lam, tr, v["buffer_length"], v["vehicle_length"], v["target_probability"]
        )
        if body.monte_carlo > 0:
            nb = int(rep["buffer_vehicles"])
            mc = overflow_monte_carlo(lam, tr, nb, cycles=body.monte_carlo, seed=body.seed)
            rep["monte_carlo"] = T.monte_carlo_report(mc)
        if curve:
            need = rep.get("required_buffer_vehicles")
            rep["curve"] = C.queue_curve(lam, tr, int(rep["buffer_vehicles"]), need, curve)
        return json_response(rep)


@router.post("/arrivals", summary="Exponential headways and Poisson arrivals")
def arrivals(body: ArrivalsIn) -> Response:
    """Mean and variance of the headways and P(n) in each counting interval (seed §2.6); at
    most 20,000 probabilities ((max_count + 1) × durations)."""
    with Inputs() as u:
        lam = u.fields(body)["arrival_rate"]
        ts = u.q_list(body.durations, "s", "s", "durations", L.MAX_DURATIONS)
        n = check_count(body.max_count, "max_count", 0, L.MAX_COUNT)
        check_work("max_count", (n + 1) * len(ts), L.MAX_PMF, "probabilities")
        return json_response(T.arrivals_report(lam, ts, n))


@router.get("/modes", summary="Capacities of transport modes")
def modes() -> Response:
    """Theoretical capacities of modes under their spacing laws (seed §2.5, §2.7)."""
    from tractive.traffic.modes import compare_modes

    return json_response({"modes": compare_modes().to_dict(orient="records")})
