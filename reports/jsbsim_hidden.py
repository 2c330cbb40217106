"""What the diagnosis says of each JSBSim flight with a hidden effect
(:mod:`tests.importers.jsbsim_hidden`): ``python -m reports.jsbsim_hidden [--turbulent]``."""

import sys

from app.identification.compare import compare_model
from app.identification.diagnose import diagnose
from app.identification.fit import fit
from app.physics.model import LateralModel
from app.schemas.model import EffectSpec
from tests.importers.jsbsim_hidden import (
    HIDDEN,
    TRIMS,
    TRUTH,
    imported_model,
    measurement,
    turbulent_measurement,
)


def report(turbulent: bool = False) -> None:
    """Print, per aircraft and hidden effect, what the diagnosis says: the verdict, what it
    names (or proposes), its size against the truth, chi-square and J before and after adding
    it, and the next verdict."""
    for trim in TRIMS:
        model = imported_model(trim)
        for hidden in (None, *HIDDEN):
            data = (turbulent_measurement if turbulent else measurement)(trim, hidden)
            d = diagnose(model, data)
            line = f"{trim:6s} {hidden or 'none':13s} {d.kind:22s}"
            accepted = next((c for c in d.ranking if c.acceptable), None)
            finding = next((f for f in d.findings if f.kind == "out_of_catalog"), None)
            if accepted is not None:
                refit, what = accepted.fit, accepted.effect
                size = {k: round(e.value, 4) for k, e in accepted.parameters.items()}
            elif finding is not None and finding.proposal is not None:
                effect = EffectSpec.model_validate(finding.proposal).to_effect()
                refit = fit(LateralModel(model.aircraft, (*model.effects, effect)), data)
                settings = finding.proposal["settings"]
                what = f"custom_transfer {settings['target']}"
                size = {"num": settings["numerator"], "den": settings["denominator"]}
            else:
                print(
                    f"{line} chi2 {d.baseline.chi_square_after:.1f} J {d.baseline_comparison.J:.2f}"
                )
                continue
            after = diagnose(refit.model, data)
            print(
                f"{line} {what} {size} truth {TRUTH.get(hidden)}; chi2 "
                f"{d.baseline.chi_square_after:.1f} -> {refit.chi_square_after:.1f}, J "
                f"{d.baseline_comparison.J:.2f} -> {compare_model(refit.model, data).J:.2f}; "
                f"next: {after.kind} {after.missing_effect}"
            )


if __name__ == "__main__":
    report(turbulent="--turbulent" in sys.argv)
