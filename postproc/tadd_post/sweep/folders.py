"""The folders of a sweep: the names of its files and of a run's folder (:func:`rep_dir` builds
them, nothing else does), the reading of a run's marker and of the sweep's plan::

    DIR/sweep.json                  the plan: every case, its options, the sweep file's text
    DIR/deck/                       the sweep's own copy of the deck folder
    DIR/case_<name>/rep_<seed>/     one run: the deck's out folder, with done.json when finished
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

from ..errors import FileFormatError
from .errors import SweepError

PLAN_FILE = "sweep.json"
LOCK_FILE = ".sweep.lock"
MARKER = "done.json"
FAILED = "failed.json"
RUNNING = "running.json"
SCREEN = "screen.txt"


def value_tag(v: float) -> str:
    """A number as part of a folder name: 1500, 0.55, 2e9."""
    s = f"{float(v):.6g}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")
    return s


def rep_dir(out_dir, case_name: str, seed: int) -> Path:
    """The folder of one run: ``DIR/case_<name>/rep_<seed>`` (the one place that says so)."""
    return Path(out_dir) / f"case_{case_name}" / f"rep_{seed}"


def read_marker(rep: Path) -> Optional[dict]:
    """The rep's done.json if it is valid (parses, exit status 0), else None."""
    try:
        m = json.loads((Path(rep) / MARKER).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(m, dict) or m.get("exit_status") != 0 or "vars" not in m:
        return None
    return m



def read_plan(out_dir) -> dict:
    path = Path(out_dir) / PLAN_FILE
    try:
        plan = json.loads(path.read_text())
    except FileNotFoundError:
        raise SweepError(f"{out_dir}: no {PLAN_FILE}: not a sweep folder (written by "
                         "'tadd-post sweep run')") from None
    except ValueError as exc:
        raise FileFormatError(path, f"does not parse as JSON: {exc}") from None
    return plan

