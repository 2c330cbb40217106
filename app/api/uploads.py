"""Measurements uploaded as CSV in a multipart form (POST /v1/compare/upload,
POST /v1/studies/upload), and validation errors found after parsing, as 422s of the body."""

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from fastapi import Form, HTTPException, UploadFile, status
from fastapi.exceptions import RequestValidationError
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from app.config import get_settings
from app.schemas.channels import InputName
from app.schemas.compare import CompareRequest
from app.services.compare import upload_records, upload_request

MULTIPART = Form(media_type="multipart/form-data")
"""How an upload route declares its form: multipart (files), which its OpenAPI then says,
rather than FastAPI's default for a form model, application/x-www-form-urlencoded."""


@contextmanager
def body_errors() -> Iterator[None]:
    """A ``ValidationError`` raised after FastAPI parsed the body, as the body's 422."""
    try:
        yield
    except ValidationError as err:
        errors = err.errors(include_url=False, include_context=False)
        raise RequestValidationError([{**e, "loc": ("body", *e["loc"])} for e in errors]) from err


class MeasurementUpload(BaseModel):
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
        description="CSV (UTF-8, header on line 1). A frequency response is one file, its "
        "frequency in omega_rad_s (rad/s) or freq_hz (or frequency_hz; Hz, read as 2 pi f), "
        "then either one row per channel and frequency with the columns channel,mag_db,"
        "phase_deg[,coherence] or input,output,mag_db,phase_deg[,coherence] (input delta_a, "
        "delta_r or da, dr), or one row per frequency with per channel the columns "
        "<channel>_mag_db,<channel>_phase_deg[,<channel>_coherence] (e.g. p/da_mag_db); phase "
        "in deg, wrapped or unwrapped; an empty or nan coherence cell is unknown (1). Time "
        "histories are one file per record with columns t, delta_a and/or delta_r, and any of "
        "beta,p,r,phi,ay (an empty cell is a missing sample)."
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

    held: list[InputName] | None = Field(
        None,
        description="Time histories: inputs held at trim in the records (files) that lack "
        "their column, as the JSON measurement's held (repeat the field for both).",
    )

    def options(self) -> dict[str, Any]:
        """The measurement's options that were given, in the JSON measurement's names."""
        options: dict[str, Any] = {
            "averages": self.averages,
            "points": self.points,
            "period_s": self.period_s,
            "held": self.held,
        }
        if self.band_low_rad_s is not None or self.band_high_rad_s is not None:
            options["band_rad_s"] = [self.band_low_rad_s, self.band_high_rad_s]
        return {k: v for k, v in options.items() if v is not None}

    def parsed(self) -> CompareRequest:
        """The model and the measurement, validated as the JSON body would be (a 413 past
        MAX_BODY_BYTES, a 422 located in the form otherwise)."""
        files = [(f.filename or f"file {i}", _text(f)) for i, f in enumerate(self.measurement)]
        with body_errors():
            return upload_request(self.model, files, self.options())


def records_of(uploads: list[UploadFile], field: str) -> list[dict[str, list[float]]]:
    """The time-history records of the files of form field ``field``, one per file (a 413
    past MAX_BODY_BYTES, a 422 at ``<field>.<index>``)."""
    files = [(f.filename or f"file {i}", _text(f)) for i, f in enumerate(uploads)]
    return upload_records(files, field)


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
