"""Shared fixtures of the tadd_post tests. Paths are built from this file's location."""

import shutil
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
FIXTURES = HERE / "fixtures"
RUN_SMALL = FIXTURES / "run_small"
FORMATS = FIXTURES / "formats"
REPO = HERE.parents[1]
PAPER_DATA = REPO / "data" / "experiments"


@pytest.fixture
def run_copy(tmp_path):
    """A writable copy of the committed six-cup fixture run folder."""
    dest = tmp_path / "run_small"
    shutil.copytree(RUN_SMALL, dest)
    return dest
