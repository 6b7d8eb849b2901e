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
"""

from __future__ import annotations

import datetime as _dt
import difflib
import math
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, TextIO, Tuple

from . import deck, launch, paths
from .errors import TaddPostError

#: the screen output of a run, kept in its folder
SCREEN = "screen.txt"
#: options the front end sets itself
RESERVED = {"out": "use --out DIR (or --name)", "overwrite": "use --overwrite",
            "check_only": "set by tadd-post run to check the options"}
STAGES = ("generation", "consolidation", "spin-up", "dehulling")
_STAGE_LINE = re.compile(r"^=== Stage (\d)/4")
#: the options the progress needs (each an option of the model)
PLAN_KEYS = ("dt", "spinup", "retention", "min_consolidation", "wear_speedup", "output_every",
             "rpm")
#: what each stage of decks/in.tadd is, said once as it begins
STAGE_WHAT = {1: "the grains are placed in the cups",
              2: "the bed settles on the still disk until every grain rests",
              3: "the clock must start on a whole output interval: the wait for that is spent "
                 "on the still disk (up to one output_every), then the disk is brought to "
                 "speed in four steps",
              4: "the disk at speed abrades the grains; the retention clock runs"}
#: seconds between redraws of the progress line when the run prints nothing (a terminal)
REDRAW_S = 2.0
#: fewest steps between two thermo rows from which the speed (and the ETA) is told
MIN_RATE_STEPS = 100


class OptionError(TaddPostError):
    """A -var option of the deck that does not exist, is given twice or is reserved."""


def parse_assignments(pairs: Sequence[Tuple[str, str]], words: Sequence[str]) -> Dict[str, str]:
    """``-var NAME VALUE`` pairs and ``NAME=VALUE`` words as one dict; a name given twice is an
    error (LIGGGHTS would keep the first and drop the second without a word)."""
    out: Dict[str, str] = {}
    items = list(pairs)
    for w in words:
        name, eq, value = w.partition("=")
        if not eq or not name:
            raise OptionError(f"{w!r}: expected NAME=VALUE (or -var NAME VALUE)")
        items.append((name, value))
    for name, value in items:
        if name in out:
            raise OptionError(f"-var {name} given twice ({out[name]} and {value})")
        out[name] = value
    return out


def check_names(variables: Mapping[str, str], options: Mapping[str, object],
                deck_path: Path) -> None:
    """Every name must be an option of the deck; the error suggests the closest ones."""
    for name in variables:
        if name in RESERVED:
            raise OptionError(f"-var {name}: {RESERVED[name]}")
        if name not in options:
            close = difflib.get_close_matches(name, list(options), n=3, cutoff=0.6)
            hint = f"; did you mean {' or '.join(close)}?" if close else \
                "; 'tadd-post run --list' shows them all"
            raise OptionError(f"-var {name}: {deck_path.name} has no such option{hint}")


_CUP_OPTION = re.compile(r"cup\d+")


def check_grains(variables: Mapping[str, str], deck_path: Path) -> None:
    """A cup's grain must be a preset of the deck (``decks/grains/NAME.in``, or of the
    ``deck_dir`` given) or empty; the error suggests the closest names (the deck's own check
    names the missing file only)."""
    folder = Path(variables["deck_dir"]) if "deck_dir" in variables else Path(deck_path).parent
    known = None
    for name, value in variables.items():
        if not _CUP_OPTION.fullmatch(name) or value == deck.EMPTY:
            continue
        known = deck.grains(folder / deck_path.name) if known is None else known
        if value not in known:
            raise OptionError(f"-var {name}: unknown grain {value}: there is no preset "
                              f"{folder.name}/grains/{value}.in{deck.grain_hint(value, known)}")


def fresh_out_dir(runs_dir: Path, name: str, now: Optional[_dt.datetime] = None) -> Path:
    """``runs_dir/<name>-<YYYYmmdd-HHMMSS>``, with -2, -3 ... if that exists already."""
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name):
        raise OptionError(f"--name {name!r}: letters, digits, '_', '.' and '-' only")
    stamp = (now or _dt.datetime.now()).strftime("%Y%m%d-%H%M%S")
    out = runs_dir / f"{name}-{stamp}"
    k = 2
    while out.exists():
        out = runs_dir / f"{name}-{stamp}-{k}"
        k += 1
    return out


def check_values(deck_path: Path, out: Path, variables: Mapping[str, str], overwrite: bool,
                 cwd: Path, launcher: Path = launch.LAUNCHER,
                 replace_hint: str = "") -> None:
    """Run the deck's own checks of every option (and of the out folder) and nothing else:
    ``-var check_only 1`` makes it stop before it writes anything. A folder holding a run is
    refused in tadd-post's words (:func:`tadd_post_words`, ``replace_hint``: what the command
    offers instead, default :data:`REPLACE_HINT`)."""
    replace_hint = replace_hint or REPLACE_HINT
    extra = dict(variables, check_only=1, overwrite=int(overwrite))
    cmd = launch.deck_command(deck_path, out, extra, launcher)
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, errors="replace",
                          stdin=subprocess.DEVNULL)
    errors = [l.strip() for l in (proc.stdout + proc.stderr).splitlines()
              if l.startswith("ERROR")]
    if proc.returncode != 0 or errors:
        msg = errors[0] if errors else (proc.stdout + proc.stderr).strip()[-500:]
        raise OptionError(tadd_post_words(re.sub(r"^ERROR: | \([^()]*\.cpp:\d+\)$", "", msg),
                                          replace_hint))


#: the deck's words for the output folder (decks/in.tadd), for a direct deck run
_DECK_OUT_REFUSED = re.compile(r"^-var out (\S+) holds a previous run \(([^)]*)\): give another "
                               r"-var out, or -var overwrite 1 to replace it$")
#: what tadd-post run offers instead of -var overwrite 1
REPLACE_HINT = "give another --out (or --name for a fresh folder), or --overwrite to replace it"


def tadd_post_words(message: str, replace_hint: str = REPLACE_HINT) -> str:
    """The deck's refusal of a folder holding a run, in the words of tadd-post's options (its
    -var out and -var overwrite are set by tadd-post from --out and --overwrite)."""
    m = _DECK_OUT_REFUSED.match(message)
    if not m:
        return message
    return f"--out {m.group(1)} holds a previous run ({m.group(2)}): {replace_hint}"


def _fmt_wall(seconds: float) -> str:
    seconds = int(round(max(seconds, 0.0)))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


@dataclass
class Progress:
    """What the screen output of decks/in.tadd says about how far a run is.

    ``plan`` holds the run's dt, spinup, retention, min_consolidation (s) and wear_speedup.
    :meth:`feed` takes screen lines one by one; :meth:`line` renders the state."""

    plan: Mapping[str, float]
    clock: Callable[[], float] = time.monotonic
    #: the run's grains in the order of their pooled columns (:func:`tadd_post.deck.run_grains`)
    grains: Sequence[str] = ()
    stage: int = 0                       # 1..4 once the deck announced a stage, 5 when done
    stage_step0: Optional[int] = None    # first thermo step of the current stage
    step: Optional[int] = None
    t_dehull: Optional[float] = None
    removed: Dict[str, float] = field(default_factory=dict)
    header: List[str] = field(default_factory=list)
    _samples: List[Tuple[float, int, int]] = field(default_factory=list)
    t0: float = 0.0

    def __post_init__(self):
        self.t0 = self.clock()

    def feed(self, raw: str) -> bool:
        """One screen line; True if it moved the run on (a new stage or a thermo row)."""
        line = raw.strip()
        m = _STAGE_LINE.match(line)
        if m:
            self.stage, self.stage_step0 = int(m.group(1)), None
            return True
        if line.startswith("=== Done"):
            self.stage = 5
            return True
        words = line.split()
        if words and words[0] == "Step":
            self.header = words
            return False
        if not self.header or len(words) != len(self.header) or not words[0].isdigit():
            return False
        try:
            values = [float(w) for w in words]
        except ValueError:
            return False
        self.step = int(values[0])
        if self.stage_step0 is None:
            self.stage_step0 = self.step
        self._samples.append((self.clock(), self.step, self.stage))
        del self._samples[:-50]
        row = dict(zip(self.header, values))
        if "t_dehull" in row and self.stage == 4:
            self.t_dehull = row["t_dehull"]
            self.removed.update(self._pooled(words))
        return True

    def _pooled(self, words: Sequence[str]) -> Dict[str, float]:
        """Each grain's pooled % removed of a dehulling thermo row. LIGGGHTS cuts the column
        names to 8 characters (pct_hard for hard_sorghum), so the grains are told by position:
        the deck prints their columns in the order of :attr:`grains`."""
        cols = [i for i, h in enumerate(self.header) if h.startswith("pct_")]
        names = list(self.grains)
        if len(names) != len(cols):  # grains not known: the (cut) name, completed if it can be
            names = [next((g for g in deck.POOLED_GRAINS if g.startswith(self.header[i][4:])),
                          self.header[i][4:]) for i in cols]
        return {g: float(words[i]) for g, i in zip(names, cols)}

    # --- how far, how long -----------------------------------------------------------------
    def _steps(self, seconds: float) -> float:
        return seconds / self.plan["dt"]

    def steps_left(self) -> Optional[float]:
        """Steps still to run (at least: the consolidation may last longer than its minimum);
        None before the first thermo row."""
        if self.step is None or self.stage == 0:
            return None
        spin, ret = self._steps(self.plan["spinup"]), self._steps(self.plan["retention"])
        done = self.step - (self.stage_step0 if self.stage_step0 is not None else self.step)
        if self.stage <= 1:
            return self._steps(self.plan["min_consolidation"]) + spin + ret
        if self.stage == 2:
            return max(self._steps(self.plan["min_consolidation"]) - done, 0.0) + spin + ret
        if self.stage == 3:
            return max(self.wait_steps() + spin - done, 0.0) + ret
        if self.stage == 4:
            return max(ret - done, 0.0)
        return 0.0

    def wait_steps(self) -> float:
        """Steps of stage 3 spent on the still disk before the ramp (decks/in.tadd: the
        pad that makes the clock start on a multiple of output_every); 0 where the plan lacks
        output_every or the stage's first step is not known."""
        out = self.plan.get("output_every")
        if not out or self.stage_step0 is None:
            return 0.0
        out_steps = round(out / self.plan["dt"])
        ramp = 4 * round(self.plan["spinup"] / self.plan["dt"] / 4)
        end = self.stage_step0 + ramp
        return float(out_steps * math.ceil(end / out_steps) - end) if out_steps > 0 else 0.0

    def describe(self) -> str:
        """What the current stage is, in a sentence ('' before the first, after the last)."""
        what = STAGE_WHAT.get(self.stage)
        return f"stage {self.stage}/4 {STAGES[self.stage - 1]}: {what}" if what else ""

    def steps_per_second(self) -> Optional[float]:
        """Speed over the thermo rows of the current stage (its steps cost what the next ones
        will), or of the last rows if it has too few; None until MIN_RATE_STEPS steps are seen
        (a step or two of the generation say nothing of the speed)."""
        samples = [x for x in self._samples if x[2] == self.stage]
        if len(samples) < 2 or samples[-1][1] - samples[0][1] < MIN_RATE_STEPS:
            samples = self._samples
        if len(samples) < 2:
            return None
        (ta, sa, _), (tb, sb, _) = samples[0], samples[-1]
        if tb <= ta or sb - sa < MIN_RATE_STEPS:
            return None
        return (sb - sa) / (tb - ta)

    def eta(self) -> Optional[float]:
        left, rate = self.steps_left(), self.steps_per_second()
        return left / rate if left is not None and rate else None

    def fraction(self) -> float:
        """Share of the run done, by steps (the dehulling is nearly all of it)."""
        left = self.steps_left()
        if left is None or self.step is None:
            return 0.0
        return min(max(self.step / (self.step + left), 0.0), 1.0) if self.stage < 5 else 1.0

    def stage_text(self) -> str:
        if self.stage == 0:
            return "starting"
        if self.stage == 5:
            return "done" + (", removed " + ", ".join(f"{g} {v:.3g} %" for g, v in
                                                      self.removed.items()) if self.removed else "")
        name = f"{self.stage}/4 {STAGES[self.stage - 1]}"
        done = 0.0 if self.step is None or self.stage_step0 is None else \
            (self.step - self.stage_step0) * self.plan["dt"]
        if self.stage == 2:
            return f"{name} {done:.3g} s (>= {self.plan['min_consolidation']:g} s, until the bed rests)"
        if self.stage == 3:
            rpm = self.plan.get("rpm")
            to = f" to {rpm:g} rpm" if rpm else ""
            if "output_every" not in self.plan:
                return f"{name} {done:.3g} s (up to one output interval waiting on the still " \
                       f"disk, then {self.plan['spinup']:g} s{to})"
            wait = self.wait_steps() * self.plan["dt"]
            if done < wait - 1e-12:
                return (f"{name}: waiting {done:.3g}/{wait:.3g} s on the still disk, then "
                        f"{self.plan['spinup']:g} s{to}")
            return f"{name}: {done - wait:.3g}/{self.plan['spinup']:g} s{to} (after {wait:.3g} s " \
                   "waiting on the still disk)"
        if self.stage == 4:
            t = self.t_dehull if self.t_dehull is not None else 0.0
            text = f"{name} {t:.4g}/{self.plan['retention']:g} s"
            s = self.plan.get("wear_speedup", 1.0)
            if s != 1:
                text += f" (experiment {t * s:.4g}/{self.plan['retention'] * s:g} s)"
            if self.removed:
                text += ", removed " + ", ".join(f"{g} {v:.3g} %" for g, v in self.removed.items())
            return text
        return name

    def line(self, width: int = 24) -> str:
        f = self.fraction()
        bar = "#" * int(round(f * width))
        eta = self.eta()
        eta_text = "ETA -" if eta is None else \
            f"ETA {'>= ' if self.stage <= 2 else ''}{_fmt_wall(eta)}"
        return (f"[{bar:<{width}}] {100 * f:3.0f}%  {self.stage_text()}  "
                f"wall {_fmt_wall(self.clock() - self.t0)}  {eta_text}")


def plan_of(options: Mapping[str, "deck.Option"], variables: Mapping[str, str],
            deck_path: Path = deck.DECK) -> Dict[str, float]:
    """The numbers the progress needs, from the options' defaults (those of the speed preset
    asked for, e.g. its time step) and the values given."""
    defaults = {name: o.default for name, o in options.items()}
    defaults.update(deck.speed_preset(variables.get("speed", defaults["speed"]), deck_path))
    out = {}
    for key in PLAN_KEYS:
        text = variables.get(key, defaults[key])
        try:
            out[key] = float(text)
        except ValueError:
            raise OptionError(f"-var {key} {text}: not a number") from None
    return out


def _lines(stdout, timeout: float):
    """The run's screen lines as they come; None each time ``timeout`` s pass without one (so
    that the progress is redrawn while LIGGGHTS is busy). A stream without a file descriptor
    (a list in the tests) gives its lines alone."""
    try:
        fd = stdout.fileno()
    except (AttributeError, OSError, ValueError):
        yield from stdout
        return
    import codecs
    import selectors
    decoder = codecs.getincrementaldecoder("utf-8")(errors="replace")
    sel = selectors.DefaultSelector()
    sel.register(fd, selectors.EVENT_READ)
    buf = ""
    try:
        while True:
            if not sel.select(timeout):
                yield None
                continue
            chunk = os.read(fd, 65536)
            if not chunk:
                break
            buf += decoder.decode(chunk)
            *whole, buf = buf.split("\n")
            for line in whole:
                yield line + "\n"
        buf += decoder.decode(b"", final=True)
        if buf:
            yield buf
    finally:
        sel.close()


def follow(proc: subprocess.Popen, progress: Progress, screen: List[str], stream: TextIO,
           tty: bool, every_s: float = 10.0, redraw_s: float = REDRAW_S) -> None:
    """Read the run's screen output to its end, showing the progress: one line redrawn in
    place on a terminal (at every row, and every ``redraw_s`` s of wall time while the run
    prints nothing, with the wall clock and the ETA), else a line at each stage and every
    ``every_s`` seconds; what each stage is, once as it begins."""
    last_print, last_stage, told = -1e9, -1, 0
    for raw in _lines(proc.stdout, redraw_s):
        now = progress.clock()
        if raw is None:            # nothing printed for redraw_s: the clock and ETA move on
            if tty and progress.stage:
                stream.write("\r" + progress.line() + "\x1b[K")
            elif not tty and progress.stage and now - last_print >= every_s:
                stream.write(progress.line() + "\n")
                last_print = now
            stream.flush()
            continue
        screen.append(raw)
        if raw.startswith("ERROR") or raw.startswith("WARNING: the bed did not"):
            stream.write(("\n" if tty else "") + raw)
        if not progress.feed(raw):
            continue
        if progress.stage != told and progress.describe():
            stream.write(("\r\x1b[K" if tty else "") + progress.describe() + "\n")
            told = progress.stage
        if tty:
            stream.write("\r" + progress.line() + "\x1b[K")
        elif (progress.stage != last_stage and (progress.stage_step0 is not None
                                                 or progress.stage == 5)) \
                or now - last_print >= every_s:
            stream.write(progress.line() + "\n")
            last_print, last_stage = now, progress.stage
        stream.flush()
    if tty:
        stream.write("\n")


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


def run(variables: Mapping[str, str], out: Optional[Path] = None, name: str = "tadd",
        runs_dir: Path = Path("runs"), np: int = 1, mpirun: Optional[str] = None,
        overwrite: bool = False, deck_path: Path = deck.DECK, dry_run: bool = False,
        stream: TextIO = sys.stdout, tty: Optional[bool] = None,
        launcher: Path = launch.LAUNCHER, replace_hint: str = "") -> Tuple[int, Path]:
    """Check, launch and follow one run; returns (exit status, output folder).
    ``replace_hint``: what to say of an ``out`` holding a run (:func:`check_values`)."""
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
            (out / SCREEN).write_text("".join(screen))
    if rc != 0 and rc not in STOPPED_RC:
        tail = "".join(screen[-15:])
        stream.write(f"LIGGGHTS stopped with exit status {rc}; last lines:\n{tail}")
    elif rc == 0:
        stream.write(f"done in {_fmt_wall(progress.clock() - progress.t0)}: {out}\n")
    return rc, out
