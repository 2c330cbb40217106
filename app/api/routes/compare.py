"""How far a model is from a measurement, and where it fails."""

from typing import Annotated, Any

from fastapi import APIRouter, Body, Form, HTTPException, UploadFile, status
from fastapi.exceptions import RequestValidationError
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from app.api.responses import FastJSONResponse
from app.config import get_settings
from app.schemas.compare import (
    EXAMPLE_REQUESTS,
    CompareRequest,
    CompareResponse,
    compute,
    upload_request,
)

router = APIRouter(prefix="/v1/compare", tags=["measurements"])

TOO_LARGE: dict[int | str, dict[str, Any]] = {
    status.HTTP_413_CONTENT_TOO_LARGE: {"description": "Body over MAX_BODY_BYTES."}
}


@router.post(
    "",
    response_model=CompareResponse,
    response_class=FastJSONResponse,
    summary="Compare a model with a measurement",
    responses=TOO_LARGE,
)
def compare(
    request: Annotated[CompareRequest, Body(openapi_examples=EXAMPLE_REQUESTS)],
) -> FastJSONResponse:
    """Cost J per channel and overall, RMS and largest errors, residuals at every frequency,
    the bands where the model fails beyond the measurement's noise (with the nearby mode), and
    a verdict. J <= 100 is usually acceptable, J <= 50 nearly indistinguishable."""
    return FastJSONResponse(compute(request))


class CompareUpload(BaseModel):
    """A multipart form: the model as JSON text, the measurement as CSV file(s), and the
    measurement's options (those of its kind only)."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"model": '{"aircraft": {"preset": "navion"}}', "measurement": ["fr.csv"]},
                {"model": "{}", "measurement": ["run1.csv", "run2.csv"], "points": 60},
            ]
        },
    )

    model: str = Field(description='The model as JSON: {"aircraft": ..., "effects": [...]}.')
    measurement: list[UploadFile] = Field(
        description="CSV (UTF-8, header on line 1): one file with columns omega_rad_s,channel,"
        "mag_db,phase_deg[,coherence], or one file per record with columns t,delta_a and any of "
        "beta,p,r,phi (an empty cell is a missing sample)."
    )
    averages: float | None = Field(
        None, description="Frequency response: independent averages n_d behind each point."
    )
    band_low_rad_s: float | None = Field(None, description="Time histories: band low edge, rad/s.")
    band_high_rad_s: float | None = Field(
        None, description="Time histories: band high edge, rad/s."
    )
    points: int | None = Field(None, description="Time histories: number of log-spaced bins.")
    period_s: float | None = Field(
        None, description="Time histories: period of a periodic input, s (whole periods)."
    )

    def options(self) -> dict[str, Any]:
        """The measurement's options that were given, in the JSON measurement's names."""
        options: dict[str, Any] = {
            "averages": self.averages,
            "points": self.points,
            "period_s": self.period_s,
        }
        if self.band_low_rad_s is not None or self.band_high_rad_s is not None:
            options["band_rad_s"] = [self.band_low_rad_s, self.band_high_rad_s]
        return {k: v for k, v in options.items() if v is not None}


@router.post(
    "/upload",
    response_model=CompareResponse,
    response_class=FastJSONResponse,
    summary="Compare a model with an uploaded CSV measurement",
    responses=TOO_LARGE,
)
def compare_upload(form: Annotated[CompareUpload, Form()]) -> FastJSONResponse:
    """As POST /v1/compare, with the measurement uploaded as CSV (multipart form)."""
    files = [(f.filename or f"file {i}", _text(f)) for i, f in enumerate(form.measurement)]
    try:
        request = upload_request(form.model, files, form.options())
    except ValidationError as err:
        errors = err.errors(include_url=False, include_context=False)
        raise RequestValidationError([{**e, "loc": ("body", *e["loc"])} for e in errors]) from err
    return FastJSONResponse(compute(request))


def _text(upload: UploadFile) -> str:
    """The file's text; 413 past MAX_BODY_BYTES (a body without Content-Length), 422 if it is
    not UTF-8."""
    limit = get_settings().max_body_bytes
    data = upload.file.read(limit + 1)
    if len(data) > limit:
        message = f"file {upload.filename!r} exceeds MAX_BODY_BYTES={limit}"
        raise HTTPException(status.HTTP_413_CONTENT_TOO_LARGE, message)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        loc = ("body", "measurement")
        message = f"file {upload.filename!r} is not UTF-8 text: {err}"
        raise RequestValidationError([{"loc": loc, "msg": message, "type": "value_error"}]) from err
