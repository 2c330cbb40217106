"""The ASGI application: ``uvicorn app.main:app``."""

from fastapi import FastAPI

from app.api.main import api_router

app = FastAPI(
    title="Lateral dynamics",
    version="0.1.0",
    description=(
        "Frequency response and modes of an aircraft's lateral-directional motion to aileron "
        "input, with and without unsteady vertical-tail aerodynamics (seed: J. Aircraft "
        "C80-122)."
    ),
)
app.include_router(api_router)
