"""Checks of an effect's settings: the data that define some effects and are never fitted
(a transfer function's coefficients, a tabulated indicial response)."""

from collections.abc import Mapping
from typing import Any

import numpy as np

from app.physics.errors import ParameterError


def check_names(
    effect: str,
    settings: Mapping[str, Any],
    *,
    required: tuple[str, ...],
    optional: tuple[str, ...],
) -> None:
    """Raise ``ParameterError`` for an unknown setting or a missing required one."""
    known = required + optional
    for key in settings:
        if key not in known:
            raise ParameterError(
                f"unknown setting {key!r} for effect {effect!r}; expected one of {sorted(known)}",
                field=f"{effect}.{key}",
            )
    for key in required:
        if key not in settings:
            raise ParameterError(f"{effect}.{key} is required", field=f"{effect}.{key}")


def finite_vector(value: Any, *, field: str, min_length: int, max_length: int) -> np.ndarray:
    """``value`` as a 1-D float array of finite numbers with ``min_length..max_length`` entries."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise ParameterError(f"{field} must be a list of numbers", field=field) from err
    if array.ndim != 1 or not min_length <= array.size <= max_length:
        count = f"{min_length}" if min_length == max_length else f"{min_length} to {max_length}"
        raise ParameterError(
            f"{field} must be a list of {count} numbers, got shape {array.shape}", field=field
        )
    if not np.all(np.isfinite(array)):
        raise ParameterError(f"{field} must hold finite numbers only", field=field)
    return array


def finite_number(value: Any, *, field: str, lower: float, upper: float, unit: str) -> float:
    """``value`` as a float inside ``[lower, upper]`` (in ``unit``)."""
    if isinstance(value, bool):
        raise ParameterError(f"{field} must be a number, got {value!r}", field=field)
    try:
        number = float(value)
    except (TypeError, ValueError) as err:
        raise ParameterError(f"{field} must be a number, got {value!r}", field=field) from err
    if not lower <= number <= upper:  # also rejects NaN
        raise ParameterError(f"{field}={number} must lie in [{lower}, {upper}] {unit}", field=field)
    return number


def choice(value: Any, *, field: str, options: tuple[str, ...]) -> str:
    """``value`` if it is one of ``options``."""
    if value not in options:
        raise ParameterError(f"{field}={value!r} must be one of {list(options)}", field=field)
    return str(value)
