"""The checkpoint a stopped run resumes from (``tadd-post run --resume RUN``): the newest that
the deck's ``-var checkpoint_every S`` wrote into ``RUN/restart/``, named by its
``latest.txt`` (the checkpoint's file, its step, the dehulling clock's start step and the
simulated time, a line each after a comment)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Tuple

from ..errors import TaddPostError

#: the file of a run folder that names its newest checkpoint (decks/in.tadd, section 8)
CHECKPOINT = Path("restart") / "latest.txt"
_NAMED = re.compile(r"checkpoint_(\d+)\.restart")


class ResumeError(TaddPostError):
    """A run folder that cannot be resumed: not a run folder, or no checkpoint in it."""


def checkpoint_of(run_dir: Path) -> Tuple[Path, int]:
    """The newest checkpoint of the run in ``run_dir`` and its step; a clear error when the
    folder is no run folder or holds no checkpoint."""
    run_dir = Path(run_dir)
    if not (run_dir / "deck" / "in.tadd").is_file():
        raise ResumeError(f"--resume {run_dir}: not a run folder (no deck/in.tadd)")
    latest = run_dir / CHECKPOINT
    if not latest.is_file():
        raise ResumeError(f"--resume {run_dir}: the run holds no checkpoint ({CHECKPOINT}); a "
                          "run writes them with checkpoint_every=S (seconds of retention)")
    lines = [ln.strip() for ln in latest.read_text().splitlines()
             if ln.strip() and not ln.startswith("#")]
    m = _NAMED.fullmatch(lines[0]) if lines else None
    if not m:
        raise ResumeError(f"--resume {run_dir}: {CHECKPOINT} names no checkpoint "
                          "(its first line: checkpoint_STEP.restart)")
    restart = run_dir / "restart" / lines[0]
    if not restart.is_file():
        raise ResumeError(f"--resume {run_dir}: its newest checkpoint, restart/{lines[0]}, "
                          "is missing")
    return restart, int(m.group(1))
