"""A model-error standard error from the disagreement of a record's two halves.

A model a little wrong (the linear lateral model against a nonlinear 6-DOF flight) biases an
output-error estimate, and no correction built from the fit's residuals can see most of that
bias: the fit absorbs the part of the model error that its sensitivities span, and leaves only
the rest in the residuals. On a JSBSim leveller flight the fit absorbs 92 % (``p``) and 96 %
(``phi``) of the model error's energy (docs/estimation.md), and the Morelli-Klein
coloured-residual standard errors, built from what is left, are 11-12.5 times smaller than
the roll derivatives' bias.

Where the model error varies along the record (a sweep puts different frequencies, and a
nonlinearity different amplitudes, in different parts of it), the two halves of the record,
fitted alone, disagree by more than their noise. With ``d = theta_1 - theta_2`` and
``v = sigma_1^2 + sigma_2^2`` the halves' noise variances (disjoint samples: independent noise),
``E[d^2] = v + 2 s^2`` if each half's bias has variance ``s^2`` about a common value, and the
bias of the whole record's estimate, about the mean of the halves', has variance
``s^2 / 2 = E[d^2 - v] / 4``: the model-error variance is ``max(d^2 - v, 0) / 4``.

What it does not see: a bias the two halves share. It is one comparison per parameter (a
chi-square of one degree of freedom), so it is noisy: with a right model it adds on average
``2 phi(1) v / 4 = 0.12 v`` (about half the whole record's noise variance, as each half has
about twice it; ``phi`` the normal density), and sometimes much more; it never lowers a
standard error.
"""

from typing import cast

import numpy as np


def halves_model_error_variance(
    first: np.ndarray, first_std: np.ndarray, second: np.ndarray, second_std: np.ndarray
) -> np.ndarray:
    """Per parameter, ``max(d^2 - v, 0) / 4`` (module docstring), in the parameter's unit
    squared: ``first``, ``second`` the two halves' estimates, ``*_std`` their standard errors
    (NaN where a half does not determine the parameter: the result is NaN there)."""
    d = np.asarray(first, dtype=float) - np.asarray(second, dtype=float)
    v = np.asarray(first_std, dtype=float) ** 2 + np.asarray(second_std, dtype=float) ** 2
    # cast, not np.asarray: scalar estimates give a numpy scalar, returned as such
    return cast(np.ndarray, np.maximum(d**2 - v, 0.0) / 4.0)
