"""Unsteady side force on the vertical tail (seed eqs. 2, 4 and 14)."""

from collections.abc import Mapping

from app.physics.aircraft import Aircraft, Value
from app.physics.effects.base import Effect, Parameter
from app.physics.terms import LateralTerms


class UnsteadyTailSideforce(Effect):
    """Side force on the tail that builds up after a change of its angle of attack (Wagner-like).

    The indicial side force (seed eq. 2) is
    ``dCy_v(t) = (Cy_beta)_ss,v [1 - y exp(-z V t / (cv / 2))]``; through Duhamel's integral
    (eq. 4), ``(Cy)_v = Hy(s) (beta - sigma)`` with (eq. 14)
    ``Hy(s) = (Cy_beta)_ss,v [1 - y s / (s + 2 z V / cv)]``.
    """

    name = "unsteady_tail_sideforce"
    description = "Lagging build-up of the tail side force, seed eq. 2 (y, z)."
    parameters = (
        Parameter("y", "1", 0.151, 0.0, 1.0, "Fraction of the side force that lags", (True, True)),
        Parameter("z", "1", 0.680, 1e-3, 20.0, "Decay rate, per semi-chord travelled cv/(2V)"),
    )
    replaces = "tail_sideforce"

    tail_fields = ("tail_chord",)

    def why_inapplicable(self, aircraft: Aircraft) -> str | None:
        reason = super().why_inapplicable(aircraft)
        if reason is None and aircraft.Cy_beta_v == 0:
            reason = "the aircraft's Cy_beta_v is 0, so the term it makes unsteady is absent"
        return reason

    def lag_time_s(self, z: float, aircraft: Aircraft) -> float:
        """The time constant of the lagging part's build-up, ``cv / (2 z V)``, s."""
        return float(aircraft.tail_chord / (2.0 * z * aircraft.V))

    def size_words(
        self, values: Mapping[str, float], std: Mapping[str, float | None], aircraft: Aircraft
    ) -> str:
        """``y`` of the fin's side force lags with time constant ``cv / (2 z V)`` (its standard
        error ``lag * sigma_z / z``)."""
        words = super().size_words(values, std, aircraft)
        if "z" not in values:
            return words
        lag = self.lag_time_s(values["z"], aircraft)
        sigma_z = std.get("z")
        spread = "" if sigma_z is None else f" +- {1e3 * lag * sigma_z / values['z']:.2g}"
        share = values.get("y", self.values["y"])
        return (
            f"{share:.0%} of the fin's side force builds up with a lag of {1e3 * lag:.3g}"
            f"{spread} ms (cv / (2 z V)); {words}"
        )

    def apply(self, terms: LateralTerms, aircraft: Aircraft, values: Mapping[str, Value]) -> None:
        s = terms.s
        pole = 2.0 * values["z"] * aircraft.V / aircraft.tail_chord
        terms.tail_sideforce = aircraft.Cy_beta_v * (1.0 - values["y"] * s / (s + pole))
