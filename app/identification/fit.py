"""Estimate a model's parameters from a measured frequency response: weighted least squares on
log-magnitude and phase residuals, with Cramer-Rao standard errors corrected for what the fit
leaves.

The cost is ``chi^2 = sum r^2`` over the residuals of :mod:`app.identification.residuals`, plus
one residual ``(theta_k - mean_k) / std_k`` per prior. It is minimised by scipy's trust-region
reflective least squares (a Levenberg-Marquardt-like method that keeps every iterate inside the
bounds), with the Jacobian of :mod:`app.identification.jacobian` (exact to about 1e-12) and the
variables scaled by the Jacobian's columns. It starts from the model's own values; a fit that
stops early (iterations, time) or fails returns its best point and says so.

The Cramer-Rao bound ``M^-1`` holds when the residuals are independent and as large as their
stated standard deviations. A windowed estimate correlates neighbouring frequencies, and a model
a little wrong leaves a smooth residual beyond the noise; both make ``M^-1`` optimistic (on a
JSBSim record in turbulence, 1.5 times). The standard errors are therefore those of the
sandwich ``M^-1 (s^2 J^T R J) M^-1``, with ``R`` the AR(1) correlation of the residuals' own
lag-one correlation along frequency and ``s^2`` their variance beyond the noise
(:mod:`app.identification.significance`; Morelli and Klein 1997). White residuals within the
noise give ``R = I``, ``s^2 = 1``: the Cramer-Rao bound.
"""

import contextlib
import math
import time
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from app.identification.compare import NO_CONTROL_POWER, inputs_without_control_power
from app.identification.jacobian import log_response, log_response_derivatives
from app.identification.measurement import FrequencyMeasurement
from app.identification.residuals import WeightedData
from app.identification.significance import (
    ResidualStatistics,
    correlated_information,
    statistics_of,
)
from app.physics.aircraft import SEED_NAMES, Aircraft
from app.physics.channels import pair_name, split_pair
from app.physics.effects import CATALOG, Effect
from app.physics.errors import ParameterError, PhysicsError, SingularFrequencyError
from app.physics.model import LateralModel

DEFAULT_FREE_DERIVATIVES = (
    "Cl_p", "Cl_r", "Cl_da", "Cn_p", "Cn_r", "Cn_da", "Cy_p", "Cy_r", "Cl_beta_wf", "Cn_beta_wf",
)  # fmt: skip
"""The aircraft derivatives free by default: those that aileron-input responses identify.

The roll, yaw and side-force rate derivatives, the aileron control derivatives and the
wing-fuselage sideslip moments. On the Navion, with 4 channels x 100 frequencies from 0.1 to
20 rad/s, they are well conditioned (largest correlation 0.89, ``Cl_p`` with ``Cl_da``). Held
at the model's values: ``dsigma_dbeta``, which in the steady model enters only through the
product ``Cy_beta_v (1 - dsigma_dbeta)`` (exactly aliased with ``Cy_beta_v``), and
``Cy_beta_v``, whose only effect besides ``Cn_beta_wf`` and ``Cl_beta_wf`` is the small
sideslip side force: freed with them it correlates at 0.9999 with ``Cn_beta_wf`` (standard
errors of 25 to 50 % at coherence 0.9 and 20 averages, against 1 to 9 % without it)."""

DERIVATIVE_BOUND = 50.0
"""Aircraft derivatives (non-dimensional, per rad) are kept within +-50: ten times the seed's
largest (``Cy_r = 5.24``), wide enough for any aircraft, and narrow enough to stop a model that
cannot fit the data from running its derivatives to absurd values (a fit of the steady model
to data with an actuator lead otherwise drives ``Cl_p`` to -8000)."""

MIN_CONDITION = 1e-10
"""Eigenvalues of the (unit-diagonal) information matrix below this fraction of the largest
are directions the data do not determine; a parameter with a component above
``NULL_COMPONENT`` in one of them gets no standard error."""
NULL_COMPONENT = 1e-2

MIN_PRIOR_STD = 1e-9
"""Smallest prior standard deviation, relative to ``max(1, |mean|)``: a tighter prior is a
fixed parameter, and its weight ``1 / std`` would swamp the data's in floating point."""


@dataclass(frozen=True)
class Prior:
    """Prior knowledge of one parameter: a normal distribution (parameter's unit)."""

    mean: float
    std: float


@dataclass(frozen=True)
class Estimate:
    """One estimated parameter.

    Attributes
    ----------
    value : the estimate, in the parameter's unit
    std : standard error (data and priors; the Cramer-Rao bound corrected for the residuals'
        correlation and model error, module docstring), same unit; None when the data and
        priors do not determine the parameter (singular information)
    std_percent : ``100 std / |value|``; None when ``std`` is None or the value is 0
    insensitivity_percent : ``100 / (|value| sqrt(M_kk))`` with ``M`` the information of the
        data alone (Maine and Iliff): the standard error if every other parameter were known;
        None when the data do not depend on it or the value is 0
    prior_tension_sigma : ``(value - prior mean) / prior std``; None without a prior
    """

    value: float
    std: float | None
    std_percent: float | None
    insensitivity_percent: float | None
    prior_tension_sigma: float | None


@dataclass(frozen=True)
class FitResult:
    """The outcome of :func:`fit`.

    Attributes
    ----------
    status : ``"converged"``, ``"max_iterations"``, ``"time_limit"`` or ``"failed"``
    message : what the optimiser said, in words
    model : the model with the estimates
    estimates : parameter name -> :class:`Estimate`, in the order of the free set
    correlation : ``(P, P)`` correlation of the estimates; NaN in the rows and columns of
        parameters without a standard error
    chi_square_before, chi_square_after : ``sum r^2`` over the data residuals (priors
        excluded) at the start and at the estimate, in the measurement's weights (with ``n_d = 1``
        when the number of averages is unknown)
    degrees_of_freedom : number of data residuals minus number of free parameters
    noise_scale_estimated : True when the measurement's noise scale was unknown: standard errors
        are then scaled by ``sqrt(noise_variance_factor)`` and significance tests must use F
        rather than chi-square statistics
    noise_variance_factor : ``chi_square_after / degrees_of_freedom`` when estimated, else 1
    residual : what the fit leaves: chi-square, degrees of freedom, and the residuals' lag-one
        correlation along frequency, by which the standard errors are corrected
    iterations : Jacobian evaluations (accepted steps, plus one)
    """

    status: str
    message: str
    model: LateralModel
    estimates: dict[str, Estimate]
    correlation: np.ndarray
    chi_square_before: float
    chi_square_after: float
    degrees_of_freedom: int
    noise_scale_estimated: bool
    noise_variance_factor: float
    residual: ResidualStatistics
    iterations: int

    @property
    def covariance(self) -> np.ndarray:
        """``(P, P)`` covariance of the estimates, in their units (the sandwich whose diagonal
        gives each ``std``); NaN in the rows and columns of parameters without one."""
        std = np.array([np.nan if e.std is None else e.std for e in self.estimates.values()])
        return np.asarray(self.correlation * np.outer(std, std))

    @property
    def reduced_chi_square_before(self) -> float:
        """The starting model's reduced chi-square: its parameters are given, not fitted, so
        ``chi_square_before`` over every data residual (``degrees_of_freedom`` plus the free
        parameters), as a study reports the same model before any fit."""
        return self.chi_square_before / (self.degrees_of_freedom + len(self.estimates))

    @property
    def reduced_chi_square_after(self) -> float:
        """``chi_square_after / degrees_of_freedom``: about 1 when the model is within the noise
        (when the noise scale is known)."""
        return self.chi_square_after / self.degrees_of_freedom


def default_free(model: LateralModel, channels: Collection[str] | None = None) -> tuple[str, ...]:
    """The parameters a fit frees when none are named, for the measured ``channels``.

    The derivatives the measured pairs identify (:func:`default_free_derivatives`), then every
    parameter of every effect in the model (the effects a user adds are what the fit is asked
    to estimate; the correlation matrix shows when two of them cannot be told apart).
    ``channels`` None: aileron responses of the states only.
    """
    derivatives = default_free_derivatives(model.aircraft, channels or ("beta",))
    return derivatives + tuple(name for name in model.parameter_values() if "." in name)


def default_free_derivatives(aircraft: Aircraft, channels: Collection[str]) -> tuple[str, ...]:
    """The aircraft derivatives free by default for the measured ``channels`` (pair names).

    With aileron responses: :data:`DEFAULT_FREE_DERIVATIVES` (the whole-airframe form's own
    sideslip moments in place of the seed's wing-fuselage ones). With rudder responses, also
    the rudder's control derivatives; with a lateral acceleration, which measures the side
    force directly, also ``Cy_beta`` and ``Cy_da`` of a whole airframe (its sideslip side force
    then is no longer nearly aliased with ``Cn_beta``, as the seed tail's is).
    """
    pairs = {pair_name(c) for c in channels}
    inputs = {split_pair(p)[1] for p in pairs}
    has_ay = any(p.startswith("ay/") for p in pairs)
    whole = not aircraft.has_seed_tail
    free = [SEED_NAMES.get(n, n) if whole else n for n in DEFAULT_FREE_DERIVATIVES]
    if not inputs & {"delta_a"}:
        free = [n for n in free if not n.endswith("_da")]
    if "delta_r" in inputs:
        free += ["Cl_dr", "Cn_dr", "Cy_dr"]
    if whole and has_ay:
        free += ["Cy_beta"] + (["Cy_da"] if "delta_a" in inputs else [])
    return tuple(free)


def parameter_problems(
    model: LateralModel, free: Sequence[str], priors: Mapping[str, Prior]
) -> list[tuple[tuple[str | int, ...], str]]:
    """Every problem with a free set and priors, each ``(location, message)``.

    Locations are ``("free", i)`` or ``("priors", name[, "mean" | "std"])``: unknown or
    duplicated names, parameters not in the model, priors on parameters that are not free,
    non-finite means and non-positive standard deviations.
    """
    known = model.parameter_values()
    problems: list[tuple[tuple[str | int, ...], str]] = []
    for i, name in enumerate(free):
        if name not in known:
            problems.append((("free", i), _not_in_model(model, name)))
        elif name in free[:i]:
            problems.append((("free", i), f"{name!r} is listed twice"))
    effects = {e.name: e for e in model.effects}
    for name, prior in priors.items():
        if name not in known:
            problems.append((("priors", name), _not_in_model(model, name)))
            continue
        if name not in free:
            problems.append((("priors", name), f"prior on {name!r}, which is not free"))
        problems += [(("priors", name, key), why) for key, why in _prior_problems(
            prior, _bounds(effects, name))]  # fmt: skip
    return problems


def _prior_problems(prior: Prior, bounds: tuple[float, float]) -> list[tuple[str, str]]:
    """What is wrong with one prior: a mean outside the parameter's bounds, or a standard
    deviation that is not positive or so small against the mean that its weight overflows."""
    lower, upper = bounds
    problems = []
    if not (math.isfinite(prior.mean) and lower <= prior.mean <= upper):
        problems.append(("mean", f"mean={prior.mean} must lie in the parameter's bounds "
                                 f"[{lower}, {upper}]"))  # fmt: skip
    floor = MIN_PRIOR_STD * max(1.0, abs(prior.mean) if math.isfinite(prior.mean) else 1.0)
    if not (math.isfinite(prior.std) and prior.std >= floor):
        problems.append(("std", f"std={prior.std} must be finite and >= {floor:.3g} "
                                "(1e-9 of max(1, |mean|)): to hold a parameter, leave it out "
                                "of free"))  # fmt: skip
    return problems


def _not_in_model(model: LateralModel, name: str) -> str:
    """Why ``name`` is not a parameter of the model."""
    effect, _, param = name.rpartition(".")
    if effect in CATALOG and param in {p.name for p in CATALOG[effect].parameters}:
        return f"{name!r} is not in the model: add the effect {effect!r} to free it"
    return (
        f"unknown parameter {name!r}: expected an aircraft derivative "
        f"{model.aircraft.derivative_names} or "
        "<effect>.<param> of an effect in the model"
    )


def fit(
    model: LateralModel,
    measurement: FrequencyMeasurement,
    free: Sequence[str] | None = None,
    priors: Mapping[str, Prior] | None = None,
    *,
    max_iterations: int = 100,
    time_limit_s: float = 10.0,
) -> FitResult:
    """Estimate the free parameters of ``model`` from ``measurement``.

    Parameters
    ----------
    model : the model to fit; its parameter values are the starting point
    measurement : the measured frequency response (any subset of channels)
    free : parameters to estimate (names as in :meth:`LateralModel.parameter_values`); None:
        :func:`default_free`
    priors : parameter name -> :class:`Prior`, each on a free parameter
    max_iterations : most Jacobian evaluations (>= 1)
    time_limit_s : wall-clock budget, s

    Returns
    -------
    FitResult; a fit that does not converge returns its best point with its status.

    Raises
    ------
    ParameterError
        For the problems of :func:`parameter_problems` (field ``"free"`` or ``"priors"``), or
        when there are no more residuals than free parameters.
    SingularFrequencyError
        When the starting model has a pole on a measured frequency.
    PhysicsError
        When the starting model's response is not finite (field ``"model.aircraft"``), or is
        zero on a measured pair (field ``"model"``: no control power in its input).

    Notes
    -----
    Bounds: an effect's parameters stay inside their physical bounds, aircraft derivatives
    inside +-:data:`DERIVATIVE_BOUND`; the start is clipped into them. With priors, the fit is
    repeated once with the data's variances scaled by what the first fit leaves, ``s^2 kappa``
    (the noise scale when it is unknown, the model error beyond the noise, and the residuals'
    correlation: :class:`~app.identification.significance.ResidualStatistics`), so that data
    and priors are weighed by the information each really holds.

    Examples
    --------
    The Navion's default derivatives, refitted to a noisy chirp of itself:

    >>> from app.physics import NAVION, LateralModel
    >>> from app.identification import chirp, estimate_frequency_response, fit
    >>> from app.identification import noisy_time_histories
    >>> model = LateralModel(NAVION)
    >>> aileron = chirp(0.02, (0.3, 12.0), duration=120.0, sample_rate=50.0)
    >>> noise = {"beta": 2e-4, "p": 1e-3, "r": 5e-4, "phi": 5e-4}
    >>> records = noisy_time_histories(model, aileron, 50.0, noise, seed=1)
    >>> result = fit(model, estimate_frequency_response(records))
    >>> result.status
    'converged'
    >>> for name in ("Cl_p", "Cn_r"):
    ...     e = result.estimates[name]
    ...     print(f"{name} = {e.value:.3f} +- {e.std:.3f} (Navion {NAVION.derivative(name)})")
    Cl_p = -0.493 +- 0.002 (Navion -0.49)
    Cn_r = -0.092 +- 0.001 (Navion -0.09)
    """
    names = tuple(default_free(model, measurement.channels) if free is None else free)
    priors = dict(priors or {})
    for location, message in parameter_problems(model, names, priors):
        raise ParameterError(message, field=".".join(str(part) for part in location))
    data = WeightedData.from_measurement(measurement)
    if data.size <= len(names):
        raise ParameterError(
            f"{len(names)} free parameters need more than {data.size} residuals "
            "(two per usable point)",
            field="free",
        )
    problem = _Problem(model, data, names, priors)
    given = np.array([model.parameter_values()[name] for name in names])
    start = np.clip(given, *problem.bounds)
    before = _starting_cost(problem, given, start)
    for name in inputs_without_control_power(model, measurement):
        raise PhysicsError(
            f"the measurement holds responses to {name}, and the model's are zero: "
            + NO_CONTROL_POWER.format(input=name),
            field="model",
        )
    if not math.isfinite(before):
        raise PhysicsError(
            "the starting model's response is not finite at the measured frequencies (inputs "
            "that overflow double precision): check the magnitudes of the aircraft values",
            field="model.aircraft",
        )
    if not names:  # the model as given: its statistics, nothing estimated
        return _result(problem, given, before, "converged", "no free parameters", 0)
    budget = Budget(max_iterations, time_limit_s)
    theta, status, message = solve(problem, start, budget)
    if priors and status == "converged":
        first = statistics_of(problem.data_residuals(theta), data, len(names))
        problem.noise_variance = first.variance_scale * first.correlation_factor
        if problem.noise_variance != 1.0:
            theta, status, message = solve(problem, theta, budget)
    return _result(problem, theta, before, status, message, budget.iterations)


class ParameterProblem:
    """The cost of a weighted least-squares fit in the parameters ``names``: the data residuals
    (in their own weights, scaled by ``noise_variance``), then one residual per prior.

    A subclass supplies :meth:`data_residuals`, :meth:`data_jacobian` and :attr:`size`; the
    priors, the bounds and the assembled cost are shared by the frequency-domain fit and the
    time-domain output-error fit (:mod:`app.identification.output_error`).
    """

    trial_errors: tuple[type[Exception], ...] = (SingularFrequencyError,)
    """Errors of a trial point the optimiser rejects (its cost is infinite) rather than fails on."""

    def __init__(
        self, model: LateralModel, names: tuple[str, ...], priors: Mapping[str, Prior]
    ) -> None:
        self.model, self.names = model, names
        self.noise_variance = 1.0  # the data weights' scale factor (only ever != 1 with priors)
        self.prior_index = np.array([names.index(name) for name in priors], dtype=int)
        self.prior_mean = np.array([p.mean for p in priors.values()], dtype=float)
        self.prior_std = np.array([p.std for p in priors.values()], dtype=float)
        effects = {e.name: e for e in model.effects}
        self.bounds = np.array([_bounds(effects, name) for name in names]).T
        self._last: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    @property
    def size(self) -> int:
        """Number of data residuals."""
        raise NotImplementedError

    def data_residuals(self, theta: np.ndarray) -> np.ndarray:
        """The data's weighted residuals at ``theta`` (in their own weights), ``(size,)``."""
        raise NotImplementedError

    def data_jacobian(self, theta: np.ndarray) -> np.ndarray:
        """Their derivatives, ``(size, P)`` (per unit of each parameter)."""
        raise NotImplementedError

    def residuals(self, theta: np.ndarray) -> np.ndarray:
        """The cost's residuals: data (rescaled), then priors."""
        data = self.data_residuals(theta) / math.sqrt(self.noise_variance)
        prior = (theta[self.prior_index] - self.prior_mean) / self.prior_std
        return np.concatenate([data, prior])

    def jacobians(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Jacobians of the data residuals (own weights) and of the prior residuals.

        The last one is kept: the optimiser's final Jacobian serves the statistics.
        """
        if not self.names:  # nothing free: empty Jacobians
            return np.zeros((self.size, 0)), np.zeros((0, 0))
        if self._last is None or not np.array_equal(self._last[0], theta):
            prior = np.eye(theta.size)[self.prior_index] / self.prior_std[:, None]
            self._last = (theta.copy(), self.data_jacobian(theta), prior)
        return self._last[1], self._last[2]

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        """Jacobian of :meth:`residuals`."""
        data, prior = self.jacobians(theta)
        return np.vstack([data / math.sqrt(self.noise_variance), prior])

    def tension(self, theta: np.ndarray) -> np.ndarray:
        """``(theta - prior mean) / prior std`` per parameter; NaN without a prior."""
        tension = np.full(theta.size, np.nan)
        tension[self.prior_index] = (theta[self.prior_index] - self.prior_mean) / self.prior_std
        return tension


class _Problem(ParameterProblem):
    """The frequency-domain fit: log-magnitude and phase residuals of :class:`WeightedData`."""

    def __init__(
        self,
        model: LateralModel,
        data: WeightedData,
        names: tuple[str, ...],
        priors: Mapping[str, Prior],
    ) -> None:
        super().__init__(model, names, priors)
        self.data = data

    @property
    def size(self) -> int:
        return self.data.size

    def data_residuals(self, theta: np.ndarray) -> np.ndarray:
        """The measurement's weighted residuals at ``theta`` (in its own weights)."""
        values = dict(zip(self.names, theta, strict=True))
        return self.data.residuals(
            log_response(self.model, self.data.omega, values, self.data.pairs)
        )

    def data_jacobian(self, theta: np.ndarray) -> np.ndarray:
        """Exact derivatives of the log response (:mod:`app.identification.jacobian`)."""
        _, derivatives = log_response_derivatives(
            self.model, self.data.omega, self.names, theta, self.data.pairs
        )
        return self.data.jacobian(derivatives)


def _bounds(effects: Mapping[str, Effect], name: str) -> tuple[float, float]:
    """An effect parameter's physical bounds; +-DERIVATIVE_BOUND for an aircraft derivative."""
    effect, _, param = name.rpartition(".")
    if not effect:
        return -DERIVATIVE_BOUND, DERIVATIVE_BOUND
    spec = next(p for p in effects[effect].parameters if p.name == param)
    return spec.lower, spec.upper


def _chi_square(problem: ParameterProblem, theta: np.ndarray) -> float:
    return float(np.sum(problem.data_residuals(theta) ** 2))


def _starting_cost(problem: ParameterProblem, given: np.ndarray, start: np.ndarray) -> float:
    """``chi^2`` at the model's own values ``given``, once the model's response there and its
    derivatives at the clipped start ``start`` are found to be computed without overflow.

    Raises
    ------
    PhysicsError
        At ``model`` when either overflows double precision: values of extreme magnitude (a
        control derivative of 1e300, whose response's sensitivities overflow; a roll damping
        of 1e300, whose ``s I - A`` overflows in its norms), which would hand the optimiser
        infinities.
    """
    try:
        with np.errstate(over="raise", divide="ignore", invalid="ignore"):
            before = _chi_square(problem, given)
            with contextlib.suppress(*problem.trial_errors):  # solve's to meet, as a trial's
                problem.jacobians(start)
    except FloatingPointError as err:
        raise PhysicsError(
            f"the model's response at the measured frequencies, or its derivatives with respect "
            f"to the free parameters, overflow double precision ({err}): values of extreme "
            "magnitude; check the magnitudes of the aircraft's values and of the effects' "
            "parameters",
            field="model",
        ) from err
    return before


class _BudgetSpentError(Exception):
    """Raised inside the optimiser's callbacks when the budget is spent."""

    def __init__(self, status: str, message: str) -> None:
        super().__init__(message)
        self.status, self.message = status, message


class Budget:
    """Iterations and time left, and the best point evaluated so far.

    The time limit covers the closing statistics too: the optimiser is stopped while there is
    still time for one more Jacobian (the longest seen), which the statistics need.
    """

    def __init__(self, max_iterations: int, time_limit_s: float) -> None:
        self.max_iterations = max_iterations
        self.time_limit_s = time_limit_s
        self.deadline = time.perf_counter() + time_limit_s
        self.iterations = 0
        self.jacobian_s = 0.0  # the longest Jacobian evaluation so far, s
        self.begin(np.empty(0))

    def begin(self, start: np.ndarray) -> None:
        """Start a new minimisation (its costs are not comparable with the last one's)."""
        self.best_cost, self.best_theta = math.inf, start.copy()

    def record(self, theta: np.ndarray, residuals: np.ndarray) -> None:
        """Remember ``theta`` if it is the best so far; stop when time is up."""
        cost = float(residuals @ residuals)
        if cost < self.best_cost:
            self.best_cost, self.best_theta = cost, theta.copy()
        if time.perf_counter() + self.jacobian_s > self.deadline:
            raise _BudgetSpentError(
                "time_limit", f"stopped at the time limit of {self.time_limit_s} s"
            )

    def iterate(self) -> None:
        """Count one Jacobian evaluation; stop when the iterations are spent."""
        if self.iterations >= self.max_iterations:
            raise _BudgetSpentError(
                "max_iterations", f"stopped after {self.max_iterations} iterations"
            )
        self.iterations += 1

    def timed(self, jacobian: np.ndarray, started: float) -> np.ndarray:
        """``jacobian``, after noting how long it took since ``started`` (perf_counter)."""
        self.jacobian_s = max(self.jacobian_s, time.perf_counter() - started)
        return jacobian


def solve(
    problem: ParameterProblem, start: np.ndarray, budget: Budget
) -> tuple[np.ndarray, str, str]:
    """Minimise the cost from ``start``: ``(best theta, status, message)``."""
    budget.begin(start)

    def residuals(theta: np.ndarray) -> np.ndarray:
        try:
            r = problem.residuals(theta)
        except problem.trial_errors:  # a trial step put a pole on a frequency: reject it
            return np.full(problem.size + problem.prior_index.size, np.inf)
        budget.record(theta, r)
        return r

    def jacobian(theta: np.ndarray) -> np.ndarray:
        budget.iterate()
        started = time.perf_counter()
        return budget.timed(problem.jacobian(theta), started)

    try:
        result = least_squares(
            residuals, start, jac=jacobian, bounds=problem.bounds, method="trf",
            x_scale="jac", max_nfev=20 * budget.max_iterations,
        )  # fmt: skip
    except _BudgetSpentError as stop:
        return budget.best_theta, stop.status, stop.message
    except problem.trial_errors + (np.linalg.LinAlgError,) as err:
        return budget.best_theta, "failed", f"the optimiser failed: {err}"
    status = (
        "failed" if result.status < 0 else "max_iterations" if result.status == 0 else "converged"
    )
    return result.x, status, str(result.message)


def _result(
    problem: _Problem, theta: np.ndarray, before: float, status: str, message: str, iterations: int
) -> FitResult:
    """Statistics at the estimate ``theta``."""
    data = problem.data
    dof = data.size - theta.size
    residual = statistics_of(problem.data_residuals(theta), data, theta.size)
    after = residual.chi_square
    estimated = not data.scale_known
    factor = after / dof if estimated else 1.0
    data_jacobian, prior_jacobian = problem.jacobians(theta)
    data_information = data_jacobian.T @ data_jacobian / factor
    prior_information = prior_jacobian.T @ prior_jacobian
    weight = problem.noise_variance  # the data's variance scale in the cost
    covariance = sandwich(
        data_jacobian.T @ data_jacobian / weight + prior_information,
        correlated_information(data_jacobian, data.runs, residual.correlation)
        * (residual.variance_scale / weight**2)
        + prior_information,
    )
    estimates, correlation = estimates_of(problem, theta, covariance, data_information)
    return FitResult(
        status=status, message=message,
        model=problem.model.with_values(dict(zip(problem.names, theta.tolist(), strict=True))),
        estimates=estimates, correlation=correlation,
        chi_square_before=before, chi_square_after=after, degrees_of_freedom=dof,
        noise_scale_estimated=estimated, noise_variance_factor=factor, residual=residual,
        iterations=iterations,
    )  # fmt: skip


def estimates_of(
    problem: ParameterProblem,
    theta: np.ndarray,
    covariance: np.ndarray,
    data_information: np.ndarray,
) -> tuple[dict[str, Estimate], np.ndarray]:
    """The :class:`Estimate` of each parameter and the correlation of the estimates, from
    their ``covariance`` and the information of the data alone (for the insensitivities)."""
    std = np.sqrt(np.diag(covariance))
    with np.errstate(divide="ignore"):
        insensitivity = 1.0 / np.sqrt(np.diag(data_information))
    tension = problem.tension(theta)
    estimates = {
        name: _estimate(theta[k], std[k], insensitivity[k], tension[k])
        for k, name in enumerate(problem.names)
    }
    return estimates, covariance / np.outer(std, std)


def _estimate(value: float, std: float, insensitivity: float, tension: float) -> Estimate:
    """One :class:`Estimate`; NaN or infinite figures become None."""
    percent = 100.0 / abs(value) if value else math.nan
    return Estimate(
        value=float(value),
        std=_finite(std),
        std_percent=_finite(std * percent),
        insensitivity_percent=_finite(insensitivity * percent),
        prior_tension_sigma=_finite(tension),
    )


def _covariance(information: np.ndarray) -> np.ndarray:
    """Inverse of the information matrix on the directions it determines.

    Rows and columns of parameters in an undetermined direction (see :data:`MIN_CONDITION`),
    or on which nothing depends, are NaN.
    """
    scale = np.sqrt(np.diag(information))
    covariance = np.full_like(information, np.nan)
    known = np.flatnonzero(scale > 0)
    if not known.size:  # nothing the data depend on (a degenerate aircraft): all undetermined
        return covariance
    unit = information[np.ix_(known, known)] / np.outer(scale[known], scale[known])
    eigenvalues, vectors = np.linalg.eigh(unit)
    null = eigenvalues < MIN_CONDITION * eigenvalues[-1]
    determined = ~np.any(np.abs(vectors[:, null]) > NULL_COMPONENT, axis=1)
    kept = vectors[:, ~null]
    inverse = (kept / eigenvalues[~null]) @ kept.T / np.outer(scale[known], scale[known])
    keep = known[determined]
    covariance[np.ix_(keep, keep)] = inverse[np.ix_(determined, determined)]
    return covariance


def sandwich(information: np.ndarray, scatter: np.ndarray) -> np.ndarray:
    """``M^-1 S M^-1``: the covariance of an estimate of information ``M`` whose score has the
    covariance ``S``, on the directions ``M`` determines (NaN elsewhere, :func:`_covariance`)."""
    if not information.size:  # nothing free
        return information.copy()
    inverse = _covariance(information)
    keep = np.flatnonzero(np.isfinite(np.diag(inverse)))
    covariance = np.full_like(inverse, np.nan)
    block = inverse[np.ix_(keep, keep)]
    covariance[np.ix_(keep, keep)] = block @ scatter[np.ix_(keep, keep)] @ block
    return covariance


def _finite(value: float) -> float | None:
    """``value`` as a float, or None when it is not finite."""
    return float(value) if math.isfinite(value) else None
