"""The bodies of the operations endpoints: liveness and readiness probes."""

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class Liveness(BaseModel):
    """Whether the process makes progress: ``alive`` (HTTP 200), or ``wedged`` (503) when its
    request threads have all been held by the same requests past ``LIVENESS_STALL_S``."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"status": "alive", "detail": None},
                {
                    "status": "wedged",
                    "detail": "wedged: all 40 request threads have been held by the same "
                    "requests for 125 s while 3 requests wait for one (LIVENESS_STALL_S=120)",
                },
            ]
        }
    )

    status: Literal["alive", "wedged"] = Field(
        "alive", description="``alive`` (HTTP 200) or ``wedged`` (503: restart the process)."
    )
    detail: str | None = Field(None, description="Why the process is wedged; null when alive.")


class Readiness(BaseModel):
    """Whether the service can serve every endpoint: each dependency checked, and the verdict."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"status": "ready", "checks": {"store": "ok", "workers": "ok"}},
                {
                    "status": "unavailable",
                    "checks": {
                        "store": "unreachable (OperationalError)",
                        "workers": "starting: 1 of 2 worker processes ready",
                    },
                },
            ]
        }
    )

    status: Literal["ready", "unavailable"] = Field(
        description="``ready`` when every check passed (HTTP 200), else ``unavailable`` (503)."
    )
    checks: dict[str, str] = Field(
        description="Per dependency (``store``: the study database; ``workers``: the worker "
        "processes that answer large bodies), ``ok`` or what failed."
    )
