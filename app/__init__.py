"""Lateral-dynamics frequency response and model improvement service (seed: J. Aircraft C80-122)."""

__version__ = "0.1.0"
