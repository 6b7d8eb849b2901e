"""``tadd-post run``: one run of ``decks/in.tadd`` from start to report, as a user wants it.

- the options are checked before anything starts: their names against the deck's options
  (:func:`tadd_post.deck.options`; a misspelled ``-var retension 5`` would otherwise be ignored
  by LIGGGHTS and the run go on with the default), their values by the deck's own checks
  (``-var check_only 1``: the deck stops after its checks, having written nothing);
- a fresh output folder, ``runs/<name>-<date>-<time>``, unless ``--out`` names one (a folder
  holding a run is refused by the deck unless ``--overwrite``);
- the command line of :mod:`tadd_post.launch` (the one sweeps, bench and the tests use);
- a progress bar through the deck's four stages (generation, consolidation, spin-up,
  dehulling) read from the LIGGGHTS screen output: simulated seconds done, % removed so far,
  wall time and an estimate of the time left;
- the screen output kept in ``OUT/screen.txt``, then the report (:mod:`tadd_post.report`);
- Ctrl-C, SIGTERM (``kill PID``) and SIGHUP (a closed terminal) stop the run, mpirun and
  LIGGGHTS (their own process group), and say where the unfinished run stays; exit status
  128 + the signal.

One module per concern: :mod:`.options` (the checks before anything starts, the output
folder), :mod:`.progress` (the progress bar and the following of the screen output),
:mod:`.stopping` (the signals that stop a run); :func:`run` here puts them together. Every
name is importable from ``tadd_post.frontend``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Mapping, Optional, TextIO, Tuple

from .. import deck, launch, paths
from .options import (REPLACE_HINT, RESERVED, OptionError, _CUP_OPTION, check_grains,
                      check_names, check_values, fresh_out_dir, parse_assignments,
                      tadd_post_words)
from .progress import (MIN_RATE_STEPS, PLAN_KEYS, REDRAW_S, STAGE_WHAT, STAGES, Progress,
                       _fmt_wall, follow, plan_of)
from .resuming import CHECKPOINT, ResumeError, checkpoint_of
from .stopping import (STOP_GRACE_S, STOP_SIGNALS, STOPPED_RC, Stopped, _catch_stop_signals,
                       _ignore_stop_signals, _restore_signals, _say, stop_run)

__all__ = ["SCREEN", "REPLACE_HINT", "RESERVED", "OptionError", "check_grains", "check_names",
           "check_values", "fresh_out_dir", "parse_assignments", "tadd_post_words",
           "MIN_RATE_STEPS", "PLAN_KEYS", "REDRAW_S", "STAGE_WHAT", "STAGES", "Progress",
           "follow", "plan_of", "STOP_GRACE_S", "STOP_SIGNALS", "STOPPED_RC", "Stopped",
           "stop_run", "run", "CHECKPOINT", "ResumeError", "checkpoint_of", "resume"]

#: the screen output of a run, kept in its folder
SCREEN = "screen.txt"


def run(variables: Mapping[str, str], out: Optional[Path] = None, name: str = "tadd",
        runs_dir: Path = Path("runs"), np: int = 1, mpirun: Optional[str] = None,
        overwrite: bool = False, deck_path: Path = deck.DECK, dry_run: bool = False,
        stream: TextIO = sys.stdout, tty: Optional[bool] = None,
        launcher: Path = launch.LAUNCHER, replace_hint: str = "",
        resume: bool = False) -> Tuple[int, Path]:
    """Check, launch and follow one run; returns (exit status, output folder).
    ``replace_hint``: what to say of an ``out`` holding a run (:func:`check_values`).
    ``resume``: the run in ``out`` goes on from its newest checkpoint (``-var resume 1``;
    :func:`tadd_post.frontend.resuming.resume` checks it has one); its screen output is
    appended to the stopped run's."""
    deck_path = Path(deck_path).resolve()
    options = deck.options(deck_path)
    check_names(variables, options, deck_path)
    check_grains(variables, deck_path)
    plan = plan_of(options, variables, deck_path)
    variables = dict(variables)
    for key in ("deck_dir", "mesh_dir"):  # the deck runs in the source tree: paths made absolute
        if key in variables and not os.path.isabs(variables[key]):
            variables[key] = str(Path(variables[key]).resolve())
    out = Path(out) if out is not None else fresh_out_dir(Path(runs_dir), name)
    out = out.resolve()
    cwd = deck.SOURCE_ROOT
    # an installed package (meshes in $TADD_BUILD_DIR) or a deck of its own folder: the folders
    # the deck's relative defaults would miss are given
    defaults = {k: options[k].default for k in ("deck_dir", "mesh_dir")
                if k in options and k not in variables}
    variables.update(paths.run_dirs(deck_path, cwd, defaults))
    launch.check_launcher(launcher, Path(variables.get("mesh_dir", launch.MESH_DIR)))
    if resume:
        variables["resume"] = "1"
    check_values(deck_path, out, variables, overwrite, cwd, launcher, replace_hint)
    if overwrite:
        variables["overwrite"] = "1"
    cmd = launch.command(deck_path, out, variables, np=np, mpirun=mpirun, launcher=launcher)
    if dry_run:
        stream.write(launch.shell_text(cmd) + "\n")
        return 0, out
    stream.write(f"run: {launch.shell_text(cmd)}\noutput: {out}\n")
    stream.flush()
    tty = stream.isatty() if tty is None else tty
    cups = {int(n[3:]): variables.get(n, o.default) for n, o in options.items()
            if _CUP_OPTION.fullmatch(n)}
    progress, screen = Progress(plan, grains=deck.run_grains(cups)), []
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, text=True, errors="replace", bufsize=1,
                            start_new_session=True)
    old_handlers = _catch_stop_signals()
    try:
        follow(proc, progress, screen, stream, tty)
        rc = proc.wait()
    except (KeyboardInterrupt, Stopped) as exc:
        signum = exc.signum if isinstance(exc, Stopped) else signal.SIGINT
        _ignore_stop_signals()          # a second signal must not cut the stopping short
        stop_run(proc)
        said = "interrupted" if signum == signal.SIGINT else \
            f"stopped by {signal.Signals(signum).name}"
        _say(stream, f"\n{said}: the unfinished run stays in {out}; 'tadd-post report "
                     f"{out}' reports what it reached\n")
        rc = 128 + signum
    finally:
        _restore_signals(old_handlers)
        if out.is_dir():
            with open(out / SCREEN, "a" if resume else "w") as f:
                f.write("".join(screen))
    if rc != 0 and rc not in STOPPED_RC:
        tail = "".join(screen[-15:])
        stream.write(f"LIGGGHTS stopped with exit status {rc}; last lines:\n{tail}")
    elif rc == 0:
        stream.write(f"done in {_fmt_wall(progress.clock() - progress.t0)}: {out}\n")
    return rc, out


def resume(run_dir: Path, np: int = 1, mpirun: Optional[str] = None,
           stream: TextIO = sys.stdout, tty: Optional[bool] = None,
           launcher: Path = launch.LAUNCHER) -> Tuple[int, Path]:
    """Resume the stopped run in ``run_dir`` from its newest checkpoint, with the options it
    was run with (``RUN/deck/in.tadd`` has them as its defaults); the progress as for a new
    run. A folder without a checkpoint is refused (:func:`checkpoint_of`)."""
    run_dir = Path(run_dir).resolve()
    restart, step = checkpoint_of(run_dir)
    stream.write(f"resume: {run_dir} from {restart.relative_to(run_dir)} (step {step})\n")
    return run({}, out=run_dir, np=np, mpirun=mpirun, deck_path=run_dir / "deck" / "in.tadd",
               stream=stream, tty=tty, launcher=launcher, resume=True)
