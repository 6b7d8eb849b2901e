"""Fixtures of the fix tests; the helpers live in liggghts_runner.py (a unique module name:
every test folder has a conftest.py)."""
from liggghts_runner import run_deck  # noqa: F401  (the fixture)
