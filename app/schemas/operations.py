"""The bodies of the operations endpoints: liveness and readiness probes."""

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class Liveness(BaseModel):
    """The process is up and serving requests."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"status": "alive"}]})

    status: Literal["alive"] = Field("alive", description="Always ``alive`` when it answers.")


class Readiness(BaseModel):
    """Whether the service can serve every endpoint: each dependency checked, and the verdict."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"status": "ready", "checks": {"store": "ok"}},
                {"status": "unavailable", "checks": {"store": "unreachable (OperationalError)"}},
            ]
        }
    )

    status: Literal["ready", "unavailable"] = Field(
        description="``ready`` when every check passed (HTTP 200), else ``unavailable`` (503)."
    )
    checks: dict[str, str] = Field(
        description="Per dependency (``store``: the study database), ``ok`` or what failed."
    )
