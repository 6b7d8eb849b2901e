"""The one writer of bench/RESULTS.md: a section per study, each naming what made its figures
(date, commit, command, machine, the deck's defaults), the sections of studies not run again
kept as they are, and the list of runs with their commands.

``<!-- study: NAME -->`` comments delimit the sections, so that a later invocation finds them.
"""

from __future__ import annotations

import datetime as dt
import os
import platform
import re
import subprocess
from pathlib import Path

from tadd_post import deck

from runner import ROOT, TADD

# of RESULTS.md; the growth figure after its tables
SECTION_ORDER = ("speed", "overhead", "profile", "parallel", "whole", "acceleration", "growth",
                 "triangles", "figure", "stiffness", "loads", "predict")
FIGURE_STUDIES = ("growth", "triangles")   # the studies that draw the figure
HEADER = ["# Benchmark results", "",
          "Written by `bench/bench.py` (`make bench`, options through `BENCH_ARGS`) from the runs it "
          "made. Each section says when, at which commit, by which command, on which machine and with "
          "which defaults of decks/in.tadd its figures were made: sections made with other deck "
          "settings or another calibration give other % removed, so compare figures within a section. "
          "A study not run again keeps its section as it stands; `## Runs` lists every run's command "
          "line, and the date of those reused from stored runs (`--reuse`).", ""]
_INDEX = re.compile(r"^\s*variable\s+(\w+)\s+index\s+(\S+)")


def commit() -> str:
    """The commit of the checkout, and whether what the runs run (decks, fix, meshes, the bed
    deck) differs from it."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "decks", "fix_abrasion", "meshes",
                                "bench/in.bed"], cwd=ROOT, capture_output=True, text=True,
                               check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return head + (" with uncommitted changes to decks/, fix_abrasion/ or meshes/" if dirty else "")


def machine() -> str:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{platform.node()}, {os.cpu_count()} cores, {cpu}; load average {os.getloadavg()[0]:.2f} "
            "at the start (other work on the machine slows every run alike)")


def deck_settings(deck_file: Path = ROOT / TADD) -> str:
    """The defaults of the deck that the studies' figures depend on: the speed settings (the
    options -var speed sets) and the calibrated abrasive (calibration.in beside the deck)."""
    defaults = deck.defaults(deck_file)
    calibration = deck_file.parent / "calibration.in"
    speed = [k for k in deck.speed_preset("reference", deck_file) if k in defaults]
    calibrated = []
    if calibration.is_file():
        calibrated = [m.group(1) for m in map(_INDEX.match, calibration.read_text().splitlines())
                      if m and m.group(1) in defaults]
    text = f"speed {defaults.get('speed', 'fast')}: " + ", ".join(f"{k} {defaults[k]}" for k in speed)
    if calibrated:
        text += (f"; {deck_file.parent.name}/{calibration.name}: "
                 + ", ".join(f"{k} {defaults[k]}" for k in calibrated))
    return text


def made_lines(command: str, when: dt.datetime | None = None) -> list[str]:
    """What made the sections of this invocation: date, commit, command, machine, deck."""
    when = when or dt.datetime.now(dt.timezone.utc)
    return [f"- made: {when:%Y-%m-%d %H:%M UTC} at commit {commit()} by `{command}`",
            f"- machine: {machine()}",
            f"- deck defaults: {deck_settings()}"]


def read_sections(path: Path) -> tuple[dict, list[str]]:
    """The sections of a RESULTS.md by study (each as its lines after the marker) and its run
    list; nothing if there is none."""
    if not path.exists():
        return {}, []
    sections, current = {}, None
    for line in path.read_text().splitlines():
        m = re.match(r"^<!-- study: (\w+) -->$", line)
        if m:
            current = m.group(1)
            sections[current] = []
        elif current is not None:
            sections[current].append(line)
    runs = [line for line in sections.pop("runs", []) if line.startswith("- ")]
    return sections, runs


def run_line(r: dict) -> str:
    reused = f", reused: {r['reused']}" if r["reused"] else ""
    return f"- {r['name']}: `{r['cmd']}` (loop {r['loop']:.2f} s, wall {r['wall']:.1f} s{reused})"


class Results:
    """RESULTS.md being written: the sections of this invocation's studies, those of the file
    before it for the studies not run, and the runs of both."""

    def __init__(self, path: Path, made: list[str]):
        self.path = path
        self.made = made
        self.kept, self.kept_runs = read_sections(path)
        self.done: dict[str, list[str]] = {}
        self.runs: list[str] = []

    def add(self, study: str, lines: list[str], runs: list[dict]) -> None:
        """A study's section (its title first) and its runs; a run already listed stays once."""
        self.done[study] = lines[:1] + [""] + self.made + lines[1:] + [""]
        listed = {line.split(":")[0] for line in self.runs}
        self.runs += [run_line(r) for r in runs if f"- {r['name']}" not in listed]

    def add_figure(self, image: str, alt: str) -> None:
        self.done["figure"] = [f"![{alt}]({image})", ""]

    def text(self) -> str:
        sections = []
        for s in SECTION_ORDER:
            if s in self.done:
                sections += [f"<!-- study: {s} -->"] + self.done[s]
            elif s in self.kept and not (s == "figure" and any(f in self.done for f in FIGURE_STUDIES)):
                sections += [f"<!-- study: {s} -->"] + self.kept[s]
        listed = {line.split(":")[0] for line in self.runs}
        kept_runs = [line for line in self.kept_runs if line.split(":")[0] not in listed]
        return "\n".join(HEADER + sections + ["<!-- study: runs -->", "## Runs", ""]
                         + self.runs + kept_runs) + "\n"

    def write(self) -> None:
        self.path.write_text(self.text())
