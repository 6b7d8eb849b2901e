"""Makefile: what `make validate` runs, read from `make -n` (nothing is run)."""
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def dry_run(*assignments):
    return subprocess.run(["make", "-n", "validate", *assignments], cwd=ROOT,
                          capture_output=True, text=True, errors="replace")


def long_run_line(out):
    lines = [l for l in out.splitlines() if "-var out runs/validate/long" in l]
    assert len(lines) == 1, out
    return lines[0]


def test_validate_runs_the_long_run_unaccelerated_by_default():
    proc = dry_run()
    assert proc.returncode == 0, proc.stderr
    assert "-var retention 240 -var wear_speedup 1 " in long_run_line(proc.stdout) + " "


@pytest.mark.parametrize("speedup, retention", [("4", "60"), ("16", "15"), ("3", "80")])
def test_validate_speedup_shortens_the_long_run_by_its_factor(speedup, retention):
    proc = dry_run(f"VALIDATE_SPEEDUP={speedup}")
    assert proc.returncode == 0, proc.stderr
    line = long_run_line(proc.stdout) + " "
    assert f"-var retention {retention} -var wear_speedup {speedup} " in line
    # the short run is not accelerated
    short = [l for l in proc.stdout.splitlines() if "-var out runs/validate/short" in l]
    assert short and "wear_speedup" not in short[0]


@pytest.mark.parametrize("bad", ["0.5", "0", "abc", "-4", "4x"])
def test_validate_refuses_a_bad_speedup_by_name(bad):
    proc = dry_run(f"VALIDATE_SPEEDUP={bad}")
    assert proc.returncode != 0
    assert f"VALIDATE_SPEEDUP must be a number >= 1, got '{bad}'" in proc.stderr
