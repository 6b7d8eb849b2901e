"""Paths of the tadd_post tests, built from this file's location (imported by the tests;
conftest.py is not importable by name when several test folders have one)."""
from pathlib import Path

HERE = Path(__file__).resolve().parent
FIXTURES = HERE / "fixtures"
RUN_SMALL = FIXTURES / "run_small"
FORMATS = FIXTURES / "formats"
REPO = HERE.parents[1]
PAPER_DATA = REPO / "data" / "experiments"
