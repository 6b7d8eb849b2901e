"""The progress of a run through the deck's four stages, read from the LIGGGHTS screen output
(:class:`Progress`, :func:`plan_of`), and the following of the run's output to its end
(:func:`follow`)."""

from __future__ import annotations

import math
import os
import re
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, TextIO, Tuple

from .. import deck
from .options import OptionError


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
            if self.t_dehull is not None:   # by the clock: a resumed run starts mid-retention
                return max(ret - self._steps(self.t_dehull), 0.0)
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
