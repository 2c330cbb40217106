"""The ASGI application: ``uvicorn app.main:app``."""

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware

from app.api import auth, errors
from app.api.main import api_router
from app.api.middleware import BodyReadTimeout, BodySizeLimit, HeaderSizeLimit
from app.api.observability import RequestObservation, configure_logging
from app.config import get_settings

DESCRIPTION = """Frequency response and modes of an aircraft's lateral-directional motion to
aileron input, with and without unsteady vertical-tail aerodynamics, after the seed paper
(J. Aircraft synoptic C80-122, "Model for Unsteadiness in Lateral Dynamics for Use in Parameter
Estimation"). A model is an aircraft (a preset plus overrides) and a list of physical effects
(GET /v1/effects). Every bad input is a 422 whose `detail[].loc` names the field."""


def create_worker_app() -> FastAPI:
    """The application with its routers and error handlers: what a worker process
    (:mod:`app.api.workers`) runs on a request that the server's process has read and bounded
    through the middleware of :func:`create_app`."""
    settings = get_settings()
    configure_logging(access_log=settings.access_log)
    auth.configured_key_hashes()  # a keys file without keys stops the start, not a request
    app = FastAPI(title="Lateral dynamics", version="0.1.0", description=DESCRIPTION)
    app.include_router(api_router)
    errors.install(app)
    return app


def create_app() -> FastAPI:
    """The application with its routers, error handlers and middleware."""
    settings = get_settings()
    app = create_worker_app()
    app.add_middleware(BodyReadTimeout, timeout_s=settings.body_read_timeout_s)
    app.add_middleware(BodySizeLimit, max_bytes=settings.max_body_bytes)
    app.add_middleware(HeaderSizeLimit, max_bytes=settings.max_header_bytes)
    if settings.cors_origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=settings.cors_origins,
            allow_methods=["GET", "POST", "DELETE"],
            allow_headers=["Authorization", "Content-Type", "X-API-Key", "X-Request-ID"],
            expose_headers=["Retry-After", "X-Request-ID"],
        )
    app.add_middleware(RequestObservation)  # outermost: sees every answer, 413s included
    return app


app = create_app()
