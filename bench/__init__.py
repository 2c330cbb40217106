"""Benchmarks of the service: ``python -m bench`` (``make bench``) runs every section listed in
``bench/__main__.py``, prints the tables and writes ``BENCHMARKS.md``."""
