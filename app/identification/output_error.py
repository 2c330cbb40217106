"""Estimate a model's parameters from time histories by output error: the measured surface
histories drive the model's exact simulation, and the parameters minimise the weighted squared
difference between the simulated and the measured outputs.

Output error (Maine and Iliff 1986; Morelli and Klein, *Aircraft System Identification*, 2nd
ed., 2016, ch. 6; SIDPAC's ``oe``) needs no separation of the inputs: a rudder sweep flown
with a wings-leveller on the aileron, whose two inputs are too correlated for a frequency
response, is fitted as flown. With ``y_m`` the measured outputs of a record, ``u`` its inputs
less their trim and ``y(theta)`` the response of the model to ``u`` from trim
(:func:`app.physics.simulation.simulate`, exact for the held input, the non-rational unsteady
terms included), the cost is

    J(theta) = sum_records sum_c sum_k (y_c(t_k; theta) + b_c - y_mc(t_k))^2 / R_c

plus one term per prior. ``b_c`` is a constant bias per output and record (trim and sensor
offset); it is eliminated exactly, each residual less its record mean (variable projection:
the constants do not depend on ``theta``), which also makes the covariance of ``theta`` the
one marginal over the biases. ``R_c`` is the noise variance of output ``c``, estimated as the
mean squared residual (``R = diag(v v^T) / N``, SIDPAC's ``oe``) and re-estimated after each
minimisation until it changes by less than :data:`NOISE_TOLERANCE`: the maximum-likelihood
estimate with unknown diagonal ``R``. Each minimisation is :func:`app.identification.fit.solve`
(trust-region reflective least squares within the fit's bounds) with the sensitivities
``dy / dtheta`` by central differences of the exact simulation.

Standard errors: output-error residuals are seldom white (model error, turbulence, a sensor's
lag); the Cramer-Rao bound ``M^-1``, ``M = sum S^T R^-1 S``, is then optimistic. They come from
Morelli and Klein's correction for coloured residuals (J. Guidance 20(1), 1997; SIDPAC's
``m_colores``): ``Cov = M^-1 [sum_i sum_j S_i^T R^-1 R_vv(i - j) R^-1 S_j] M^-1``, with
``R_vv(k)`` the residuals' biased auto- and cross-correlation over every lag, computed by FFT.
White residuals give ``M^-1``.
"""

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from app.identification.coloured import coloured_scatter
from app.identification.equation_error import equation_error_start
from app.identification.errors import MeasurementError
from app.identification.fit import (
    Budget,
    FitResult,
    ParameterProblem,
    Prior,
    default_free,
    estimates_of,
    parameter_problems,
    sandwich,
    solve,
)
from app.identification.measurement import TimeRecord
from app.identification.model_error import halves_model_error_variance
from app.identification.records import check_record
from app.identification.significance import ResidualStatistics, residual_correlation
from app.identification.trim import Trim, input_trims
from app.physics.channels import INPUTS, OUTPUTS
from app.physics.errors import ParameterError, PhysicsError
from app.physics.model import LateralModel
from app.physics.simulation import EXACT_ERROR, HOLDS, simulate

DEFAULT_HOLD = "foh"
"""Measured surfaces are samples of continuous signals: joined by straight lines by default."""

NOISE_TOLERANCE = 1e-3
"""The noise variances are re-estimated until none changes by more than this fraction."""

MAX_NOISE_ITERATIONS = 10
"""Most minimisations run to convergence, each with the noise variances of the last."""

RELAXATION_JACOBIANS = 1
"""Jacobians per minimisation before the noise variances are re-estimated, until one
minimisation converges within them: the relaxation of Maine and Iliff (RP-1168) and SIDPAC's
``oe``, which re-estimate ``R`` at every Gauss-Newton step. From a poor start the first ``R``
is the start's misfit, not the noise: on a JSBSim leveller record it weighted ``p`` and ``phi``
some 2000 times too little, and a minimisation run to convergence in those weights wandered
down the roll derivatives' valley (89 Jacobians, then 137 more in the right weights)."""

DIFFERENCE_STEP = 1e-4
"""Central-difference step of a parameter, relative to ``max(|theta|, DIFFERENCE_FLOOR)``:
the simulation is exact to round-off (1e-12 of its RMS), so the truncation error ``~ step^2``
(1e-8) and the round-off ``~ 1e-16 / step`` are both far below any noise."""
DIFFERENCE_FLOOR = 1e-2


@dataclass(frozen=True)
class OutputResidual:
    """What the fit leaves on one output, pooled over the records.

    Attributes
    ----------
    noise_std : ``sqrt(R_c)``, the RMS residual at the estimate (the output's unit): the
        estimated noise, with any model error
    lag_one_correlation : ``sum v_k v_(k+1) / sum v_k^2`` of its residuals (dimensionless):
        near 0 for white residuals, near 1 for a slow residual
    biases : the fitted constant per record, in the output's unit (measured less simulated)
    samples : residuals of this output
    """

    noise_std: float
    lag_one_correlation: float
    biases: tuple[float | None, ...]
    samples: int


@dataclass(frozen=True)
class OutputErrorResult:
    """The outcome of :func:`fit_output_error`.

    Attributes
    ----------
    fit : estimates and statistics as the frequency-domain fit gives them; its chi-square is
        ``sum v^2 / R`` at the final noise variances, ``noise_scale_estimated`` is True
    outputs : output name -> :class:`OutputResidual`
    trims : per record, the input trims subtracted, rad
    trim_found : per record, how each input's trim was found (:class:`~app.identification.
        trim.Trim`: stated, the quiet stretch's mean with its standard error, or the record's
        mean)
    held_inputs : per record, the inputs it lacks, taken as held at trim
    hold : the input hold of the simulation
    noise_iterations : minimisations run (each with re-estimated noise variances)
    variance_inflation : per parameter, the coloured-residual variance over the white
        Cramer-Rao one (dimensionless); None where the parameter has no standard error
    start : where the minimisation started: ``"given"`` (the model's values) or
        ``"equation_error"`` (:mod:`app.identification.equation_error`), whichever had the
        lower output-error cost
    model_error_std : per parameter, the model-error standard error from the two halves'
        disagreement (:mod:`app.identification.model_error`), the parameter's unit, included
        in each estimate's ``std``; None where a half does not determine the parameter; empty
        when not estimated (``model_error=False``, or a fit or a half's fit that did not
        converge within the budget)
    """

    fit: FitResult
    outputs: dict[str, OutputResidual]
    trims: tuple[dict[str, float], ...]
    trim_found: tuple[dict[str, Trim], ...]
    held_inputs: tuple[tuple[str, ...], ...]
    hold: str
    noise_iterations: int
    variance_inflation: dict[str, float | None]
    start: str = "given"
    model_error_std: dict[str, float | None] = field(default_factory=dict)


@dataclass(frozen=True)
class _Record:
    """One record ready to simulate: the inputs less their trim, the measured outputs."""

    dt: float
    inputs: np.ndarray  # (2, n), rad
    outputs: tuple[str, ...]
    measured: np.ndarray  # (len(outputs), n)
    rows: np.ndarray  # indices of ``outputs`` in OUTPUTS


def fit_output_error(
    model: LateralModel,
    records: Sequence[TimeRecord],
    free: Sequence[str] | None = None,
    priors: Mapping[str, Prior] | None = None,
    *,
    trim: Mapping[str, float] | None = None,
    hold: str = DEFAULT_HOLD,
    max_iterations: int = 100,
    time_limit_s: float = 10.0,
    model_error: bool = True,
) -> OutputErrorResult:
    """Estimate the free parameters of ``model`` from time histories by output error.

    Parameters
    ----------
    model : the model; its parameter values are the start
    records : the manoeuvres, each from trim; inputs ``delta_a``, ``delta_r`` rad (one a record
        lacks is held at trim), outputs any of ``beta`` rad, ``p``, ``r`` rad/s, ``phi`` rad,
        ``ay`` ft/s^2 (m/s^2)
    free : parameters to estimate; None: :func:`app.identification.fit.default_free` for the
        recorded outputs and inputs
    priors : parameter name -> :class:`Prior`, each on a free parameter
    trim : input name -> its trim, rad, subtracted from every record; an input not named:
        each record's estimate (:func:`app.identification.trim.input_trim`: the mean of the
        quiet stretch before the excitation, else the record's mean)
    hold : the simulation's input hold, ``"zoh"`` or ``"foh"``
    max_iterations : most Jacobian evaluations over all minimisations (>= 1)
    time_limit_s : wall-clock budget, s
    model_error : add to each standard error the model-error term of the two halves of the
        records fitted alone (:mod:`app.identification.model_error`; two more fits, from the
        estimate, within the same budget)

    Raises
    ------
    MeasurementError
        A record with a gap, non-uniform time, fewer than 16 samples, no input, or no output
        (``field`` ``records.<i>.<signal>``); a trim not finite (``trim.<input>``).
    ParameterError
        For the problems of :func:`app.identification.fit.parameter_problems`, or fewer
        residuals than free parameters and biases.
    PhysicsError
        When the starting model's response overflows over a record (``field`` ``model``).

    Examples
    --------
    Two aileron doublets of 0.02 rad from trim, simulated with a zero-order hold and measured
    with noise, refitted for the roll damping and the aileron power:

    >>> import numpy as np
    >>> from app.physics import NAVION, LateralModel, simulate
    >>> from app.identification import TimeRecord, fit_output_error
    >>> model, t = LateralModel(NAVION), np.arange(0.0, 30.0, 0.02)  # s
    >>> def doublet(start):
    ...     up, down = (t > start) & (t < start + 1), (t >= start + 1) & (t < start + 2)
    ...     return 0.02 * (up * 1.0 - down)
    >>> aileron = doublet(2.0) + doublet(17.0)  # rad
    >>> clean = simulate(model, 0.02, np.vstack([aileron, 0.0 * t])).outputs
    >>> rng = np.random.default_rng(0)
    >>> noise = {"beta": 2e-4, "p": 1e-3, "r": 5e-4, "phi": 5e-4}  # rad, rad/s
    >>> outputs = {c: y + s * rng.standard_normal(t.size)
    ...            for (c, s), y in zip(noise.items(), clean)}
    >>> result = fit_output_error(model, [TimeRecord(t, aileron, outputs)], ["Cl_p", "Cl_da"],
    ...                           hold="zoh")
    >>> for name, e in result.fit.estimates.items():
    ...     print(f"{name} = {e.value:.4f} +- {e.std:.4f} (Navion {NAVION.derivative(name)})")
    Cl_p = -0.4911 +- 0.0009 (Navion -0.49)
    Cl_da = 0.1544 +- 0.0002 (Navion 0.154)
    """
    trim = dict(trim or {})
    prepared, found, held = _prepare(records, trim)
    trims = tuple({name: t.value for name, t in levels.items()} for levels in found)
    names = tuple(default_free(model, recorded_pairs(records)) if free is None else free)
    priors = dict(priors or {})
    for location, message in parameter_problems(model, names, priors):
        raise ParameterError(message, field=".".join(str(part) for part in location))
    problem = _OutputErrorProblem(model, prepared, names, priors, hold)
    if problem.size <= len(names) + problem.biases:
        raise ParameterError(
            f"{len(names)} free parameters and {problem.biases} biases need more than "
            f"{problem.size} residuals",
            field="free",
        )
    given = np.array([model.parameter_values()[name] for name in names])
    budget = Budget(max_iterations, time_limit_s)
    theta, start = _start(problem, np.clip(given, *problem.bounds), budget)
    theta, status, message, rounds = _minimise(problem, theta, budget)
    iterations = budget.iterations
    extra = _halves_variance(problem, theta, budget) if model_error and status == "converged" \
        else None  # fmt: skip
    return _result(problem, given, theta, status, message, iterations, rounds,
                   trims=trims, trim_found=found, held=held, hold=hold, start=start,
                   model_error=extra)  # fmt: skip


def _minimise(
    problem: "_OutputErrorProblem", theta: np.ndarray, budget: Budget
) -> tuple[np.ndarray, str, str, int]:
    """Minimise, re-estimating the noise variances after each minimisation until they
    settle (:data:`NOISE_TOLERANCE`): ``(theta, status, message, minimisations)``."""
    status, message, rounds, settled = "converged", "no free parameters", 0, 0
    while problem.names and settled < MAX_NOISE_ITERATIONS:
        left = budget.max_iterations - budget.iterations
        step = Budget(min(RELAXATION_JACOBIANS, left), budget.deadline - time.perf_counter())
        step.jacobian_s = budget.jacobian_s
        theta, status, message = solve(problem, theta, step)
        budget.iterations += step.iterations
        budget.jacobian_s = max(budget.jacobian_s, step.jacobian_s)
        rounds += 1
        change = problem.estimate_noise(theta)
        if status == "max_iterations" and budget.iterations < budget.max_iterations:
            continue  # a relaxation step: the noise re-estimated, the minimisation goes on
        if status == "max_iterations":
            message = f"stopped after {budget.max_iterations} iterations"
        settled += 1
        if status != "converged" or change <= NOISE_TOLERANCE:
            break
    return theta, status, message, rounds


def _halves_variance(
    problem: "_OutputErrorProblem", theta: np.ndarray, budget: Budget
) -> np.ndarray | None:
    """The model-error variance per parameter from the two halves of every record, each
    fitted alone from ``theta`` (:mod:`app.identification.model_error`); None when a half's
    fit does not converge within the budget. NaN where a half does not determine one."""
    fits = []
    for half in (0, 1):
        spans = [slice(0, r.measured.shape[1] // 2) if half == 0
                 else slice(r.measured.shape[1] // 2, None) for r in problem.records]  # fmt: skip
        segment = problem.segment(spans)
        if segment.size <= len(problem.names) + segment.biases:
            return None
        segment.estimate_noise(theta)
        estimate, status, _, _ = _minimise(segment, theta.copy(), budget)
        if status != "converged":
            return None
        covariance, _, _, _ = _covariance_at(segment, estimate)
        fits.append((estimate, np.sqrt(np.diag(covariance))))
    (first, first_std), (second, second_std) = fits
    return halves_model_error_variance(first, first_std, second, second_std)


def _covariance_at(
    problem: "_OutputErrorProblem", theta: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """At ``theta``: the coloured-residual covariance, the white Cramer-Rao one, the data's
    information and the weighted residuals (module docstring)."""
    differences = problem.differences(theta)
    residuals = problem.weighted([e - e.mean(axis=1, keepdims=True) for e in differences])
    data_jacobian, prior_jacobian = problem.jacobians(theta)
    information = data_jacobian.T @ data_jacobian
    prior_information = prior_jacobian.T @ prior_jacobian
    channels = [len(r.outputs) for r in problem.records]
    scatter = coloured_scatter(data_jacobian, residuals, problem.runs, channels)
    covariance = sandwich(information + prior_information, scatter + prior_information)
    white = sandwich(information + prior_information, information + prior_information)
    return covariance, white, information, residuals


def _start(
    problem: "_OutputErrorProblem", given: np.ndarray, budget: Budget
) -> tuple[np.ndarray, str]:
    """The start of the minimisation and its source, ``"given"`` or ``"equation_error"``
    (:mod:`app.identification.equation_error`): whichever has the lower output-error cost, the
    noise variances estimated at each (the cost of each in its own maximum-likelihood weights,
    ``sum_c N_c log R_c``). The noise variances are left at the chosen start's."""
    records = [(r.dt, r.inputs, dict(zip(r.outputs, r.measured, strict=True)))
               for r in problem.records]  # fmt: skip
    estimate = equation_error_start(problem.model, records, problem.names, problem.priors, budget)
    candidates = [(given, "given")] + ([] if estimate is None else [(estimate, "equation_error")])
    best: tuple[float, np.ndarray, str] | None = None
    for theta, source in candidates:
        try:
            problem.estimate_noise(theta)
        except PhysicsError:
            if source == "given":
                raise
            continue
        cost = problem.log_likelihood_cost(theta)
        if best is None or cost < best[0]:
            best = (cost, theta, source)
    assert best is not None
    problem.estimate_noise(best[1])
    return best[1], best[2]


def recorded_pairs(records: Sequence[TimeRecord]) -> list[str]:
    """Every ``"<output>/<input>"`` pair of a recorded output and a recorded input."""
    return sorted({f"{o}/{i}" for r in records for o in r.outputs for i in r.inputs})


def _prepare(
    records: Sequence[TimeRecord], trim: Mapping[str, float]
) -> tuple[list[_Record], tuple[dict[str, Trim], ...], tuple[tuple[str, ...], ...]]:
    """Checked records with their inputs less trim; the trims and the held inputs of each."""
    if not records:
        raise MeasurementError("at least one record is needed", field="records")
    for name, value in trim.items():
        if name not in INPUTS or not math.isfinite(value):
            raise MeasurementError(
                f"a trim must be a finite deflection, rad, of one of {INPUTS}",
                field=f"trim.{name}",
            )
    prepared, trims, held = [], [], []
    for i, record in enumerate(records):
        check_record(record, f"records.{i}")
        if not record.outputs:
            raise MeasurementError("the record has no output signal", field=f"records.{i}")
        dt = record.step
        levels = input_trims(np.asarray(record.t, dtype=float), record.inputs, trim)
        u = record.input_array() - np.array(
            [[levels[name].value if name in levels else 0.0] for name in INPUTS]
        )
        outputs = tuple(o for o in OUTPUTS if o in record.outputs)
        measured = np.stack([np.asarray(record.outputs[o], dtype=float) for o in outputs])
        rows = np.array([OUTPUTS.index(o) for o in outputs])
        prepared.append(_Record(dt, u, outputs, measured, rows))
        trims.append(levels)
        held.append(tuple(name for name in INPUTS if name not in record.inputs))
    return prepared, tuple(trims), tuple(held)


class _OutputErrorProblem(ParameterProblem):
    """The output-error residuals ``(y(theta) - y_m - mean) / sqrt(R_c)``, record by record and
    output by output."""

    trial_errors = (PhysicsError,)  # a trial model that diverges over a record is rejected

    def __init__(
        self,
        model: LateralModel,
        records: list[_Record],
        names: tuple[str, ...],
        priors: Mapping[str, Prior],
        hold: str = DEFAULT_HOLD,
        spans: Sequence[slice] | None = None,
    ) -> None:
        super().__init__(model, names, priors)
        if hold not in HOLDS:
            raise PhysicsError(f"{hold=} must be one of {HOLDS}", field="hold")
        self.records, self.hold = records, hold
        # the samples of each record scored (simulated from its start all the same)
        self.spans = list(spans or [slice(None)] * len(records))
        self.noise = {o: 1.0 for r in records for o in r.outputs}  # R_c, output unit squared
        self.priors = dict(priors)

    def segment(self, spans: Sequence[slice]) -> "_OutputErrorProblem":
        """The same problem scoring only the samples ``spans`` of each record, at the current
        noise variances."""
        problem = _OutputErrorProblem(self.model, self.records, self.names, self.priors,
                                      self.hold, spans)  # fmt: skip
        problem.noise = dict(self.noise)
        return problem

    def _length(self, k: int) -> int:
        return len(range(*self.spans[k].indices(self.records[k].measured.shape[1])))

    @property
    def size(self) -> int:
        return sum(len(r.outputs) * self._length(k) for k, r in enumerate(self.records))

    @property
    def biases(self) -> int:
        """Number of biases eliminated: one per output and record."""
        return sum(len(r.outputs) for r in self.records)

    @property
    def runs(self) -> tuple[int, ...]:
        """Lengths of the consecutive residual blocks that follow one output in time."""
        return tuple(self._length(k) for k, r in enumerate(self.records) for _ in r.outputs)

    def differences(self, theta: np.ndarray) -> list[np.ndarray]:
        """Per record, ``(outputs, n)``: simulated less measured (the output's unit)."""
        model = self.model.with_values(dict(zip(self.names, theta.tolist(), strict=True)))
        return [
            (simulate(model, r.dt, r.inputs, hold=self.hold).outputs[r.rows] - r.measured)[:, span]
            for r, span in zip(self.records, self.spans, strict=True)
        ]

    def errors(self, theta: np.ndarray) -> list[np.ndarray]:
        """:meth:`differences`, each row less its mean (the bias eliminated)."""
        return [e - e.mean(axis=1, keepdims=True) for e in self.differences(theta)]

    def _weights(self, record: _Record) -> np.ndarray:
        return np.array([1.0 / math.sqrt(self.noise[o]) for o in record.outputs])[:, None]

    def weighted(self, errors: list[np.ndarray]) -> np.ndarray:
        """``errors`` over ``sqrt(R_c)``, concatenated record by record, output by output."""
        return np.concatenate(
            [(e * self._weights(r)).ravel() for e, r in zip(errors, self.records, strict=True)]
        )

    def data_residuals(self, theta: np.ndarray) -> np.ndarray:
        return self.weighted(self.errors(theta))

    def data_jacobian(self, theta: np.ndarray) -> np.ndarray:
        """Central differences of :meth:`data_residuals` (one-sided at a bound)."""
        columns = []
        lower, upper = self.bounds
        for k in range(theta.size):
            h = DIFFERENCE_STEP * max(abs(theta[k]), DIFFERENCE_FLOOR)
            high, low = theta.copy(), theta.copy()
            high[k], low[k] = min(theta[k] + h, upper[k]), max(theta[k] - h, lower[k])
            step = high[k] - low[k]
            columns.append((self.data_residuals(high) - self.data_residuals(low)) / step)
        return np.stack(columns, axis=1)

    def log_likelihood_cost(self, theta: np.ndarray) -> float:
        """``sum_c N_c log R_c`` at the current noise variances, plus the priors' squared
        residuals at ``theta``: twice the negative log-likelihood, up to a constant, with each
        ``R_c`` at its maximum-likelihood value (estimated at ``theta``)."""
        prior = (theta[self.prior_index] - self.prior_mean) / self.prior_std
        counts: dict[str, int] = {o: 0 for o in self.noise}
        for k, record in enumerate(self.records):
            for name in record.outputs:
                counts[name] += self._length(k)
        data = sum(counts[o] * math.log(self.noise[o]) for o in self.noise)
        return data + float(prior @ prior)

    def estimate_noise(self, theta: np.ndarray) -> float:
        """Set ``R_c`` to the mean squared residual of each output at ``theta`` (floored at
        :data:`EXACT_ERROR` of the output's RMS); return the largest relative change."""
        squares: dict[str, list[float]] = {o: [] for o in self.noise}
        scale: dict[str, list[float]] = {o: [] for o in self.noise}
        for e, record, span in zip(self.errors(theta), self.records, self.spans, strict=True):
            for row, name in enumerate(record.outputs):
                squares[name].extend(e[row] ** 2)
                scale[name].extend(record.measured[row, span] ** 2)
        change = 0.0
        for name in self.noise:
            floor = EXACT_ERROR**2 * max(float(np.mean(scale[name])), 1e-300)
            value = max(float(np.mean(squares[name])), floor)
            change = max(change, abs(value / self.noise[name] - 1.0))
            self.noise[name] = value
        self._last = None  # the weighted Jacobian changes with the weights
        return change


def _result(
    problem: _OutputErrorProblem,
    given: np.ndarray,
    theta: np.ndarray,
    status: str,
    message: str,
    iterations: int,
    rounds: int,
    *,
    trims: tuple[dict[str, float], ...],
    trim_found: tuple[dict[str, Trim], ...],
    held: tuple[tuple[str, ...], ...],
    hold: str,
    start: str,
    model_error: np.ndarray | None,
) -> OutputErrorResult:
    """Statistics at the estimate, with the noise variances estimated there; the
    model-error variances, where known, added to the coloured-residual ones."""
    differences = problem.differences(theta)
    covariance, white, information, residuals = _covariance_at(problem, theta)
    before = float(np.sum(problem.data_residuals(np.clip(given, *problem.bounds)) ** 2))
    after = float(residuals @ residuals)
    dof = max(problem.size - theta.size - problem.biases, 1)
    inflation = np.diag(covariance) / np.diag(white)
    extra = np.zeros(theta.size) if model_error is None else np.nan_to_num(model_error)
    total = covariance + np.diag(extra)
    estimates, correlation = estimates_of(problem, theta, total, information)
    statistics = ResidualStatistics(
        chi_square=after, degrees_of_freedom=dof,
        correlation=residual_correlation(residuals, problem.runs), scale_known=False,
    )  # fmt: skip
    fit = FitResult(
        status=status, message=message,
        model=problem.model.with_values(dict(zip(problem.names, theta.tolist(), strict=True))),
        estimates=estimates, correlation=correlation, chi_square_before=before,
        chi_square_after=after, degrees_of_freedom=dof, noise_scale_estimated=True,
        noise_variance_factor=after / dof, residual=statistics, iterations=iterations,
    )  # fmt: skip
    return OutputErrorResult(
        fit=fit,
        outputs=_output_residuals(problem, differences),
        trims=trims,
        trim_found=trim_found,
        held_inputs=held,
        hold=hold,
        noise_iterations=rounds,
        start=start,
        model_error_std={} if model_error is None else
            {name: float(math.sqrt(x)) if math.isfinite(x) else None
             for name, x in zip(problem.names, model_error, strict=True)},
        variance_inflation={name: float(x) if math.isfinite(x) else None
                            for name, x in zip(problem.names, inflation, strict=True)},
    )  # fmt: skip


def _output_residuals(
    problem: _OutputErrorProblem, differences: list[np.ndarray]
) -> dict[str, OutputResidual]:
    """Per output: the noise, the residuals' lag-one correlation and the biases per record
    (measured less simulated, the mean of ``-differences``)."""
    out = {}
    for name in problem.noise:
        pieces: list[np.ndarray] = []
        biases: list[float | None] = []
        for e, record in zip(differences, problem.records, strict=True):
            if name not in record.outputs:
                biases.append(None)
                continue
            row = e[record.outputs.index(name)]
            biases.append(-float(np.mean(row)))
            pieces.append(row - row.mean())
        values = np.concatenate(pieces)
        out[name] = OutputResidual(
            noise_std=math.sqrt(problem.noise[name]),
            lag_one_correlation=residual_correlation(values, [p.size for p in pieces]),
            biases=tuple(biases),
            samples=values.size,
        )
    return out
