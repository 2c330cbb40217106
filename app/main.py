"""The ASGI application: ``uvicorn app.main:app``."""

import logging
from collections.abc import AsyncIterator, Callable
from contextlib import AbstractAsyncContextManager, asynccontextmanager

from anyio.to_thread import current_default_thread_limiter
from fastapi import FastAPI
from fastapi.concurrency import run_in_threadpool
from fastapi.middleware.cors import CORSMiddleware

from app import __version__
from app.api import auth, errors, workers
from app.api.collector import freeze_start_up_objects
from app.api.deps import close_stores, get_store
from app.api.main import api_router
from app.api.middleware import BodyReadTimeout, BodySizeLimit, HeaderSizeLimit
from app.api.observability import RequestObservation, UnhandledErrors, configure_logging
from app.api.threads import one_blas_thread
from app.config import get_settings
from app.store import StoreUnavailableError

logger = logging.getLogger(__name__)

Lifespan = Callable[[FastAPI], AbstractAsyncContextManager[None]]

DESCRIPTION = """Frequency response and modes of an aircraft's lateral-directional motion to
aileron input, with and without unsteady vertical-tail aerodynamics, after the seed paper
(J. Aircraft synoptic C80-122, "Model for Unsteadiness in Lateral Dynamics for Use in Parameter
Estimation"). A model is an aircraft (a preset plus overrides) and a list of physical effects
(GET /v1/effects). Every bad input is a 422 whose `detail[].loc` names the field."""


def create_worker_app() -> FastAPI:
    """The application with its routers and error handlers: what a worker process
    (:mod:`app.api.workers`) runs on a request that the server's process has read and bounded
    through the middleware of :func:`create_app`."""
    return _application()


def _application(lifespan: Lifespan | None = None) -> FastAPI:
    settings = get_settings()
    configure_logging(access_log=settings.access_log)
    auth.configured_key_hashes()  # a keys file without keys stops the start, not a request
    app = FastAPI(
        title="Lateral dynamics", version=__version__, description=DESCRIPTION, lifespan=lifespan
    )
    app.include_router(api_router)
    errors.install(app)
    return app


@asynccontextmanager
async def lifespan(_app: FastAPI) -> AsyncIterator[None]:
    """The server's start and stop: BLAS on one thread; the pool of request threads sized
    (``REQUEST_THREADS``); the worker processes that answer large bodies started; the study
    store opened, its schema created or migrated (when the database is down, the service
    starts anyway, ``/readyz`` says not ready, and the store opens on first use); the objects
    of the start frozen out of the garbage collector (:func:`freeze_start_up_objects`). At the
    stop, the workers are stopped and the stores' connections closed."""
    one_blas_thread()
    current_default_thread_limiter().total_tokens = get_settings().request_threads
    workers.start()
    try:
        await run_in_threadpool(get_store)
    except StoreUnavailableError as err:
        logger.warning("starting without the study store: %s", err)
    freeze_start_up_objects()
    try:
        yield
    finally:
        workers.stop_pool()
        close_stores()


def create_app() -> FastAPI:
    """The application with its routers, error handlers, middleware and lifespan; its large
    bodies are answered by worker processes running :func:`create_worker_app`."""
    settings = get_settings()
    workers.use(create_worker_app)
    app = _application(lifespan)
    app.add_middleware(UnhandledErrors)  # innermost: its 500 passes through the CORS middleware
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
