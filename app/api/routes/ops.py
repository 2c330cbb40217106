"""Operations: liveness and readiness probes for orchestrators, and Prometheus metrics."""

import logging
from functools import lru_cache
from pathlib import Path
from typing import Any

from fastapi import APIRouter, Response, status
from fastapi.responses import JSONResponse

from app.api import workers
from app.api.deps import get_store
from app.api.liveness import ThreadProgress
from app.api.observability import metrics_text
from app.api.readiness import readiness_of
from app.api.strict_json import StrictJSONRoute
from app.config import get_settings
from app.schemas.operations import Liveness, Readiness

logger = logging.getLogger(__name__)

METRICS_MEDIA_TYPE = "text/plain; version=0.0.4; charset=utf-8"
"""Prometheus' text exposition format."""
UNAVAILABLE: dict[int | str, dict[str, Any]] = {
    503: {"model": Readiness, "description": "A dependency failed its check."}
}


router = APIRouter(route_class=StrictJSONRoute, tags=["operations"])


@lru_cache
def _progress(stall_s: float) -> ThreadProgress:
    return ThreadProgress(stall_s)


@router.get(
    "/livez",
    responses={503: {"model": Liveness, "description": "The process is wedged."}},
    summary="Liveness probe",
)
async def livez() -> Response:
    """200 while the process makes progress; 503 when it is wedged: every request thread
    held by the same requests for ``LIVENESS_STALL_S`` while others wait (an orchestrator
    then restarts it). Checks nothing outside the process: a down store is ``/readyz``'s."""
    problem = _progress(get_settings().liveness_stall_s).problem()
    if problem is not None:
        logger.error("liveness: %s", problem)
        body = Liveness(status="wedged", detail=problem)
        return JSONResponse(body.model_dump(), status_code=status.HTTP_503_SERVICE_UNAVAILABLE)
    return JSONResponse(Liveness().model_dump())


@router.get("/readyz", responses=UNAVAILABLE, summary="Readiness probe")
async def readyz() -> Response:
    """200 when the study store answers a read of its studies table within 2 s and every
    worker process that answers large bodies is ready (or busy); else 503, naming what is
    not (a load balancer then sends this replica no traffic). Once a store check failed, the
    probe answers 503 at once, each time starting the next check when none runs, until a
    check passes. A worker found dead while idle is replaced, and the probe is a 503 until
    its replacement is ready."""
    store = await readiness_of(get_settings().database_url, check_store).problem()
    pool = workers.readiness()
    if store is not None:
        logger.warning("readiness: the store failed its check: %s", store)
    checks = {"store": store or "ok", "workers": pool or "ok"}
    if store is None and pool is None:
        return JSONResponse(Readiness(status="ready", checks=checks).model_dump())
    body = Readiness(status="unavailable", checks=checks)
    return JSONResponse(body.model_dump(), status_code=status.HTTP_503_SERVICE_UNAVAILABLE)


def check_store() -> None:
    """Read one row of the studies table on a pooled connection, outside any transaction (so
    that on SQLite it takes no write lock). ``SELECT 1`` alone would pass on SQLite with the
    file deleted or overwritten: it reads nothing from it."""
    engine = get_store().engine
    database = engine.url.database
    if (
        engine.dialect.name == "sqlite"
        and database not in (None, "", ":memory:")
        and not Path(database).exists()
    ):
        raise FileNotFoundError(f"the SQLite store {database} is gone")
    connection = engine.raw_connection()
    try:
        cursor = connection.cursor()
        cursor.execute("SELECT id FROM studies LIMIT 1")
        cursor.fetchone()
        cursor.close()
    finally:
        connection.close()


@router.get(
    "/metrics",
    summary="Prometheus metrics",
    response_class=Response,
    responses={200: {"content": {METRICS_MEDIA_TYPE: {}}, "description": "The metrics."}},
)
def metrics() -> Response:
    """Request counts and latency histograms per route template, fit and diagnosis durations,
    and the process's own metrics, in Prometheus' text format."""
    return Response(metrics_text(), media_type=METRICS_MEDIA_TYPE)
