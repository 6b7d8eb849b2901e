"""Fixtures of the deck tests; the helpers live in tadd_runner.py."""
from tadd_runner import tadd  # noqa: F401  (the fixture)
