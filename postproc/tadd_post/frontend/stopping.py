"""Stopping a run: Ctrl-C, SIGTERM and SIGHUP stop mpirun and LIGGGHTS (their own process
group) in order."""

from __future__ import annotations

import os
import signal
import subprocess
from typing import Dict, Mapping, TextIO


# --- stopping a run ------------------------------------------------------------------------
#: the signals that stop tadd-post run as Ctrl-C does: a ``kill PID`` and a closed terminal.
#: mpirun runs in a session of its own (so that Ctrl-C reaches tadd-post only and the run is
#: stopped in order), hence tadd-post passes them on: else mpirun and LIGGGHTS run on alone.
STOP_SIGNALS = (signal.SIGTERM, signal.SIGHUP)
#: exit status of a run stopped by Ctrl-C, SIGTERM or SIGHUP (128 + the signal)
STOPPED_RC = tuple(128 + s for s in (signal.SIGINT,) + STOP_SIGNALS)
#: seconds LIGGGHTS gets to end on SIGTERM before its process group is killed
STOP_GRACE_S = 20.0


class Stopped(Exception):
    """tadd-post received SIGTERM or SIGHUP while a run was going on."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _raise_stopped(signum, frame):
    raise Stopped(signum)


def _catch_stop_signals() -> Dict[int, object]:
    """SIGTERM and SIGHUP raise :class:`Stopped` in the main thread (elsewhere Python cannot
    set handlers: nothing is changed)."""
    import threading
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {s: signal.signal(s, _raise_stopped) for s in STOP_SIGNALS}


def _ignore_stop_signals() -> None:
    import threading
    if threading.current_thread() is threading.main_thread():
        for s in (signal.SIGINT,) + STOP_SIGNALS:
            signal.signal(s, signal.SIG_IGN)


def _restore_signals(old: Mapping[int, object]) -> None:
    import threading
    if threading.current_thread() is not threading.main_thread():
        return
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    for s, handler in old.items():
        signal.signal(s, handler)


def stop_run(proc: subprocess.Popen, grace_s: float = STOP_GRACE_S) -> None:
    """SIGTERM to the run's process group (mpirun and LIGGGHTS), SIGKILL after ``grace_s``."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        pass
    try:
        proc.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()


def _say(stream: TextIO, text: str) -> None:
    """Write to the user's terminal, which a SIGHUP may have closed."""
    try:
        stream.write(text)
        stream.flush()
    except (OSError, ValueError):
        pass
