"""``POST /v1/input-design``: orthogonal optimised multisines for the next manoeuvre."""

import csv
import io
from typing import Any

import numpy as np

from app.identification.input_design import Excitation, InputDesign, design_inputs
from app.physics.channels import INPUTS
from app.schemas.input_design import ASSUMPTIONS, InputDesignRequest, lead_in_statement


def design_of(request: InputDesignRequest) -> InputDesign:
    """The design a request asks for."""
    amplitudes = request.amplitude_rad.model_dump()
    limits = {k: v for k, v in request.limits.model_dump().items() if v is not None}
    return design_inputs(
        request.model.to_model(), request.names(), request.inputs,
        duration=request.duration_s, sample_rate=request.sample_rate_hz,
        amplitude=amplitudes, band=request.band(), limits=limits,
        noise_std=request.noise.measured(),
    )  # fmt: skip


def compute(request: InputDesignRequest) -> dict[str, Any]:
    """The :class:`InputDesignResponse` of ``request``, as plain data."""
    design = design_of(request)
    values = request.model.to_model().parameter_values()
    n = design.design.inputs.shape[1]
    return {
        "t_s": (np.arange(n) / design.sample_rate).tolist(),
        "signals_rad": {i: design.design.inputs[INPUTS.index(i)].tolist() for i in request.inputs},
        "harmonics": [
            {
                "input": i,
                "omega_rad_s": design.omega(i).tolist(),
                "power_share": design.power[i].tolist(),
                "relative_peak_factor": design.relative_peak_factor[i],
                "schroeder_relative_peak_factor": design.schroeder_peak_factor[i],
            }
            for i in request.inputs
        ],
        "design": excitation_data(design.design),
        "chirp": excitation_data(design.chirp),
        "bounds": [
            bounds_data(name, values[name], design.design.std[name], design.chirp.std[name])
            for name in design.design.std
        ],
        "band_rad_s": request.band(),
        "lead_in_periods": design.lead_in.periods,
        "noise": request.noise.measured(),
        "assumptions": [*ASSUMPTIONS, lead_in_statement(design.lead_in, request.duration_s)],
    }


def excitation_data(excitation: Excitation) -> dict[str, Any]:
    """An :class:`ExcitationOut`, as plain data."""
    return {
        "amplitude_scale": excitation.scale,
        "limited_by": excitation.limited_by,
        "peak": excitation.peaks,
        "predicted_std": excitation.std,
    }


def bounds_data(
    name: str, value: float, design: float | None, chirp: float | None
) -> dict[str, Any]:
    """A :class:`ParameterBoundsOut`, as plain data."""
    ratio = chirp / design if chirp is not None and design else None
    return {"parameter": name, "value": value, "design_std": design, "chirp_std": chirp,
            "chirp_over_design": ratio}  # fmt: skip


def csv_text(answer: dict[str, Any]) -> str:
    """The designed inputs as CSV: ``t`` (s) and one column per flown surface (rad), the
    time-history layout POST /v1/compare reads (add the measured outputs' columns)."""
    surfaces = list(answer["signals_rad"])
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["t", *surfaces])
    columns = [answer["t_s"], *(answer["signals_rad"][s] for s in surfaces)]
    writer.writerows(zip(*(map(repr, c) for c in columns), strict=True))
    return out.getvalue()
