"""Shared fixtures of the tadd_post tests. Paths are built from this file's location."""

import shutil

import pytest

from pp_paths import FIXTURES, FORMATS, HERE, PAPER_DATA, REPO, RUN_SMALL  # noqa: F401


@pytest.fixture
def run_copy(tmp_path):
    """A writable copy of the committed six-cup fixture run folder."""
    dest = tmp_path / "run_small"
    shutil.copytree(RUN_SMALL, dest)
    return dest
