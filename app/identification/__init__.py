"""Measurements, comparison, estimation and diagnosis: plain arrays in and out."""
