"""The API router: includes one router per resource (app/api/routes/)."""

from fastapi import APIRouter

from app.api.routes import (
    compare,
    diagnose,
    effects,
    fit,
    frequency_response,
    health,
    measurements,
    ops,
    presets,
    studies,
    synthesize,
    web,
)

api_router = APIRouter()
api_router.include_router(health.router)
api_router.include_router(ops.router)
api_router.include_router(frequency_response.router)
api_router.include_router(presets.router)
api_router.include_router(effects.router)
api_router.include_router(fit.router)
api_router.include_router(diagnose.router)
api_router.include_router(synthesize.router)
api_router.include_router(compare.router)
api_router.include_router(measurements.router)
api_router.include_router(studies.router)
api_router.include_router(web.router, include_in_schema=False)
