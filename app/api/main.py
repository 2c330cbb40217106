"""The API router: includes one router per resource (app/api/routes/)."""

from typing import Any

from fastapi import APIRouter, Depends

from app.api import auth
from app.api.documented import BUSY, LIMITS
from app.api.routes import (
    channels,
    compare,
    diagnose,
    effects,
    fit,
    fit_time_domain,
    frequency_response,
    health,
    imports,
    input_design,
    measurements,
    ops,
    presets,
    simulation,
    state_space,
    studies,
    synthesize,
    verification,
    web,
)

COMPUTE: dict[str, Any] = {
    "dependencies": [Depends(auth.compute_access)],
    "responses": {**auth.COMPUTE_UNAUTHORIZED, **LIMITS, **BUSY},
}
"""Inclusion options of the stateless routers: open unless REQUIRE_KEY_FOR_COMPUTE. The
studies always need a key when keys are configured; health, probes, metrics and the dashboard
page never do."""

api_router = APIRouter()
api_router.include_router(health.router, responses=LIMITS)
api_router.include_router(ops.router, responses=LIMITS)
api_router.include_router(frequency_response.router, **COMPUTE)
api_router.include_router(presets.router, **COMPUTE)
api_router.include_router(imports.router, **COMPUTE)
api_router.include_router(effects.router, **COMPUTE)
api_router.include_router(channels.router, **COMPUTE)
api_router.include_router(fit.router, **COMPUTE)
api_router.include_router(fit_time_domain.router, **COMPUTE)
api_router.include_router(input_design.router, **COMPUTE)
api_router.include_router(diagnose.router, **COMPUTE)
api_router.include_router(synthesize.router, **COMPUTE)
api_router.include_router(compare.router, **COMPUTE)
api_router.include_router(measurements.router, **COMPUTE)
api_router.include_router(simulation.router, **COMPUTE)
api_router.include_router(verification.router, **COMPUTE)
api_router.include_router(state_space.router, **COMPUTE)
api_router.include_router(studies.router, responses=LIMITS)
api_router.include_router(web.router, include_in_schema=False)
