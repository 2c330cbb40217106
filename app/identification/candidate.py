"""A candidate effect as the diagnosis tests it (:mod:`app.identification.diagnose`) and the
verdict weighs it (:mod:`app.identification.verdict`): its refit, its tests, and what it is
found to be."""

from dataclasses import dataclass, field

from app.identification.compare import Comparison
from app.identification.fit import Estimate, FitResult
from app.identification.relevance import Relevance
from app.identification.replication import Replication
from app.identification.significance import ResidualStatistics
from app.physics.modes import Mode

SIGNIFICANCE = 0.01
"""Family-wise significance level of the diagnosis (after the Bonferroni correction)."""

FINDINGS = ("missing", "not_replicated", "minor", "not_determined", "aliased", "implausible")
"""What a tested candidate can be, in the order the verdict weighs them (besides
``not_significant``)."""


@dataclass(frozen=True)
class Candidate:
    """One candidate effect, fitted and tested.

    Attributes
    ----------
    effect : its name
    parameters : the effect's fitted parameters, ``"<effect>.<param>"`` -> estimate
    held : its parameters held at their defaults because the data did not determine them
    fit : the refit with the effect added
    comparison : the refit model against the measurement (J, failing bands)
    residual : what the refit leaves (chi-square, correlation along frequency)
    added_parameters : ``k``, the number of parameters the effect adds
    delta_chi_square : drop of chi-square from the baseline fit (>= 0 for nested models)
    share_of_excess : the fraction of the baseline's excess chi-square (beyond its degrees of
        freedom) that the drop removes, in [0, 1]; 0 when the baseline is within the noise
    statistic : ``"chi2"`` (likelihood ratio) or ``"F"`` (estimated scale or model error)
    p_value : Bonferroni-corrected p-value of the drop
    delta_bic : ``BIC(candidate) - BIC(baseline)`` against the diagnosis's baseline (every
        parameter freed beyond it counted), in units of the best refit's variance scale and
        correlation factor; negative when the effect is worth its parameters
    identifiable : False when the free parameters can reproduce the effect's signature
    aliases : the free parameters it cannot be told from (empty when identifiable)
    plausible : every fitted parameter inside its bounds and not pinned at one
    relevance : how much it changes the fitted model; whether that matters
    replication : its verdict on each replicate (empty with one record)
    explanation : a sentence on this candidate
    dutch_roll_without, dutch_roll_with : the Dutch roll of the baseline fit and of the refit
        with the effect (None where the model has no oscillatory Dutch roll)
    held_aliases : held derivatives that together nearly reproduce the effect's signature
        (:data:`~app.identification.diagnose.HELD_ALIAS_CORRELATION`), each with its share;
        freed for its test
    """

    effect: str
    parameters: dict[str, Estimate]
    held: tuple[str, ...]
    fit: FitResult
    comparison: Comparison
    residual: ResidualStatistics
    added_parameters: int
    delta_chi_square: float
    share_of_excess: float
    statistic: str
    p_value: float
    delta_bic: float
    identifiable: bool
    aliases: tuple[str, ...]
    plausible: bool
    relevance: Relevance
    replication: tuple[Replication, ...]
    explanation: str
    dutch_roll_without: Mode | None = None
    dutch_roll_with: Mode | None = None
    held_aliases: dict[str, float] = field(default_factory=dict)

    @property
    def significant(self) -> bool:
        return self.p_value < SIGNIFICANCE

    @property
    def finding(self) -> str:
        """``"missing"`` when the verdict may name it, else the first test it fails:
        ``not_significant``, ``aliased``, ``implausible``, ``not_determined``, ``minor`` or
        ``not_replicated``."""
        if not self.significant:
            return "not_significant"
        if not self.identifiable:
            return "aliased"
        if not self.plausible:
            return "implausible"
        if self.relevance.undetermined:
            return "not_determined"
        if not self.relevance.practical:
            return "minor"
        if any(r.verdict == "not_confirmed" for r in self.replication):
            return "not_replicated"  # an inconclusive replicate counts neither way
        return "missing"

    @property
    def acceptable(self) -> bool:
        """Passes every test (module docstring): a candidate the verdict may name."""
        return self.finding == "missing"
