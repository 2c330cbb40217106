"""The aileron feedback of a closed-loop record, identified by least squares.

A rudder sweep flown with a wings-leveller moves the aileron by
``delta_a = -(k_beta beta + k_p p + k_r r + k_phi phi)`` about trim. Regressing the measured
aileron on the measured states over the records gives the gains, and how much of the aileron
they explain (``R^2``) says whether a static state feedback is what was flown.
"""

import itertools
from collections.abc import Sequence

import numpy as np

from app.identification.coloured import coloured_scatter
from app.identification.errors import MeasurementError
from app.identification.measurement import FeedbackFit, TimeRecord
from app.physics.channels import STATES
from app.physics.closed_loop import FEEDBACK_INPUT, Feedback

COLLINEAR = 10.0
"""Variance inflation factor above which a regressor counts as collinear with the others, the
usual rule of thumb (Klein and Morelli, *Aircraft System Identification*, 2006, ch. 5, on
data collinearity): noise on the states that the feedback
did not read (sensors other than the controller's) then biases the gains far beyond their
stated errors, though not the product ``K x`` along the records, which is what closes the
model's loop."""

CONDITION_LIMIT = 1e8
"""Largest condition number of the regressors' (scaled) normal matrix for which the gains are
computed: beyond, two regressors move together (or one not at all) and their gains trade off
without limit in double precision's last digits."""


def identify_feedback(
    records: Sequence[TimeRecord], *, regressors: Sequence[str] | None = None
) -> FeedbackFit:
    """The gains of ``delta_a = -(k . x)`` that fit the records best, with their errors.

    Parameters
    ----------
    records : manoeuvres holding ``delta_a`` (rad) and the states regressed on (``beta``,
        ``phi`` rad, ``p``, ``r`` rad/s)
    regressors : the states the aileron is regressed on, any of ``beta, p, r, phi``; None:
        chosen by forward selection among those every record holds (see Notes)

    Returns
    -------
    FeedbackFit

    Raises
    ------
    MeasurementError
        at ``records.<i>.delta_a`` (a record without the aileron), ``records.<i>.<state>``
        (a regressor a record lacks), ``feedback`` (no regressor, an unknown one, or
        regressors that move together: a condition number above :data:`CONDITION_LIMIT`)

    Notes
    -----
    With ``regressors`` None, the states are the subset that leaves the least residual among
    those whose variance inflation factors all stay within :data:`COLLINEAR`: the states of a
    single-input sweep move together (factors of 600 to 40000 for all four on a leveller's
    rudder sweep), and their gains then trade off, the noise of sensors the feedback did not
    read biasing them far beyond their errors (a JSBSim leveller record with 5 % sensor
    noise: ``k_phi`` 0.27 +- 0.002 for 0.5 regressed on all four, 0.499 +- 0.0004 on the
    ``p``, ``r`` and ``phi`` the subset keeps). A state left out moves with those kept, so the
    aileron along the records, and the loop the model is closed by, is reproduced without it
    (``FeedbackFit.left_out``).

    Every signal less its record's mean: an intercept per record takes each record's trims
    (the aileron's, the states') and sensor offsets out exactly. The gains are ordinary least
    squares, ``theta = (X^T X)^-1 X^T y``, ``k = -theta``. The residual (what the gains leave
    of the aileron: pilot inputs, surface noise, a lag of the actuator) is correlated along
    time, so the covariance is the sandwich
    ``(X^T X)^-1 [sum_i sum_j x_i R_vv(i - j) x_j^T] (X^T X)^-1`` over every lag
    (:func:`~app.identification.coloured.coloured_scatter`), white residuals giving
    ``sigma^2 (X^T X)^-1``. Sensor noise on the states biases the gains towards zero by the
    ratio of each state's noise variance to its variance (errors in variables), not stated.

    References
    ----------
    E. A. Morelli and V. Klein, "Accuracy of aerodynamic model parameters estimated from flight
    test data", J. Guidance, Control, and Dynamics 20(1), 1997 (the coloured-residual
    covariance of a least-squares estimate).
    """
    names = _regressors(records, regressors)
    columns, targets = [], []
    for i, record in enumerate(records):
        if record.delta_a is None:
            raise MeasurementError(
                f"records.{i} has no {FEEDBACK_INPUT} column: the feedback is the aileron's "
                "regression on the states, so every record needs it",
                field=f"records.{i}.{FEEDBACK_INPUT}",
            )
        x = np.stack([np.asarray(record.outputs[n], dtype=float) for n in names], axis=1)
        y = np.asarray(record.delta_a, dtype=float)
        columns.append(x - x.mean(axis=0))
        targets.append(y - y.mean())
    X, y = np.concatenate(columns), np.concatenate(targets)
    if regressors is None:
        kept = _best_subset(X, y)
        left_out = tuple(n for k, n in enumerate(names) if k not in kept)
        names, X = tuple(names[k] for k in kept), X[:, kept]
        columns = [c[:, kept] for c in columns]
    else:
        left_out = ()
    scale = np.sqrt(np.sum(X**2, axis=0))
    if not np.all(scale > 0) or np.linalg.cond(X / scale) ** 2 > CONDITION_LIMIT:
        raise MeasurementError(
            f"the regressors {list(names)} move together (or one does not move) in these "
            "records: their gains cannot be told apart; regress on fewer states",
            field="feedback",
        )
    inverse = np.linalg.inv(X.T @ X)
    theta = inverse @ X.T @ y
    residual = y - X @ theta
    covariance = inverse @ coloured_scatter(X, residual, [c.shape[0] for c in columns],
                                            [1] * len(columns)) @ inverse  # fmt: skip
    dof = max(y.size - len(names) - len(records), 1)
    white = np.diag(inverse) * float(residual @ residual) / dof
    gains = {f"k_{n}": -float(t) for n, t in zip(names, theta, strict=True)}
    std = {f"k_{n}": float(np.sqrt(c)) for n, c in zip(names, np.diag(covariance), strict=True)}
    return FeedbackFit(
        feedback=Feedback(**gains),
        std=std,
        regressors=names,
        r_squared=float(1.0 - (residual @ residual) / (y @ y)) if y @ y > 0 else 0.0,
        residual_rms_rad=float(np.sqrt(np.mean(residual**2))),
        samples=int(y.size),
        variance_inflation={
            f"k_{n}": float(c / w) if w > 0 else 1.0
            for n, c, w in zip(names, np.diag(covariance), white, strict=True)
        },
        collinearity={
            f"k_{n}": float(v) for n, v in zip(names, _collinearity(X / scale), strict=True)
        },
        left_out=left_out,
    )


def _best_subset(X: np.ndarray, y: np.ndarray) -> list[int]:
    """The columns of ``X`` that leave the least residual among the subsets (of every size)
    whose variance inflation factors all stay within :data:`COLLINEAR`; a column that does not
    move is in none. Four states make 15 subsets: all are tried."""
    scale = np.sqrt(np.sum(X**2, axis=0))
    moving = [k for k in range(X.shape[1]) if scale[k] > 0]
    best: list[int] = []
    least = np.inf
    for size in range(1, len(moving) + 1):
        for subset in itertools.combinations(moving, size):
            trial = X[:, list(subset)] / scale[list(subset)]
            if size > 1 and np.max(_collinearity(trial)) > COLLINEAR:
                continue
            residual = y - trial @ np.linalg.lstsq(trial, y, rcond=None)[0]
            if residual @ residual < least:
                best, least = list(subset), float(residual @ residual)
    return best


def _collinearity(X: np.ndarray) -> np.ndarray:
    """Each column's variance inflation factor: the diagonal of the inverse correlation
    matrix of the (centred) columns."""
    correlation = X.T @ X
    return np.asarray(np.diag(np.linalg.inv(correlation)) * np.diag(correlation))


def describe_fit(fit: FeedbackFit, records: int) -> str:
    """The fitted feedback in words: each gain with its standard error, ``R^2``, the
    residual and how the errors were corrected."""
    terms = " + ".join(
        f"({fit.feedback.gains[f'k_{n}']:.4g} +- {fit.std[f'k_{n}']:.2g}) {n}"
        for n in fit.regressors
    )
    inflation = max(fit.variance_inflation.values())
    collinear = [n for n in fit.regressors if fit.collinearity[f"k_{n}"] > COLLINEAR]
    caution = (
        f"; {', '.join(collinear)} move together in these records (variance inflation factor "
        f"above {COLLINEAR:g}): if the recorded states are not what the feedback read, their "
        "noise biases these gains beyond their errors, though not the aileron they predict"
        if collinear
        else ""
    )
    if fit.left_out:
        caution += (
            f"; {', '.join(fit.left_out)} left out, moving with the states kept (variance "
            f"inflation factor above {COLLINEAR:g}): their gains cannot be told from these"
        )
    return (
        f"delta_a = -[{terms}] rad, least squares over {fit.samples} samples of {records} "
        f"record(s), each signal less its record's mean: R^2 = {fit.r_squared:.4f}, residual "
        f"RMS {fit.residual_rms_rad:.3g} rad; standard errors corrected for residuals "
        f"correlated in time (variance up to {inflation:.3g} times the white-noise one)"
        f"{caution}"
    )


def _regressors(records: Sequence[TimeRecord], regressors: Sequence[str] | None) -> tuple[str, ...]:
    """The states to regress on, in state order, checked against the records."""
    if regressors is None:
        names = tuple(n for n in STATES if all(n in r.outputs for r in records))
    else:
        unknown = [n for n in regressors if n not in STATES]
        if unknown:
            raise MeasurementError(
                f"unknown regressor(s) {unknown}: the feedback acts on the states {STATES}",
                field="feedback",
            )
        names = tuple(n for n in STATES if n in regressors)
        for i, record in enumerate(records):
            lacking = [n for n in names if n not in record.outputs]
            if lacking:
                raise MeasurementError(
                    f"records.{i} has no {lacking[0]} column to regress the aileron on",
                    field=f"records.{i}.{lacking[0]}",
                )
    if not names:
        raise MeasurementError(
            f"no state ({', '.join(STATES)}) is recorded in every record: the feedback has "
            "nothing to be identified from",
            field="feedback",
        )
    return names
