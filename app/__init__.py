"""Lateral-dynamics frequency response and model improvement (seed: J. Aircraft C80-122).

The core, on numpy and scipy alone: :mod:`app.physics` (the lateral model, its responses and
modes), :mod:`app.identification` (estimating frequency responses from flight records, fitting,
diagnosing a missing effect) and :mod:`app.importers` (aircraft from JSBSim). The web service
(:mod:`app.main`, the ``service`` extra) is built on them; docs/architecture.md maps the layers.
"""

__version__ = "0.1.0"
