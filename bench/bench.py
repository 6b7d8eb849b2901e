"""Benchmarks of the TADD simulator: what abrasion costs, how far one machine goes, how it grows.

Runs decks/in.tadd and bench/in.bed in variants on this machine and writes bench/RESULTS.md
from the run itself (machine, commands, raw times, ratios). Not a test: nothing here asserts
a time.

    build/venv/bin/python bench/bench.py                       # every study (about 2 h)
    build/venv/bin/python bench/bench.py --only overhead,growth --repeat 3

Step times are LIGGGHTS's own "Loop time" of the timed run (the dehulling of the TADD deck,
the timed run of the bed) divided by its steps, so set-up stages do not count. Costs that
are compared (with and without the fix) are measured side by side: both runs at once, one
per core, so that whatever else slows the machine slows both alike.
"""

from __future__ import annotations

import argparse
import datetime as dt
import math
import os
import platform
import re
import statistics
import shutil
import subprocess
import sys
import time
from pathlib import Path

from tadd_post import deck, launch, readers   # build/venv has tadd-post (make venv)
from tadd_post.errors import FileFormatError

ROOT = Path(__file__).resolve().parents[1]
SECTION_ORDER = ("speed", "overhead", "profile", "parallel", "whole", "acceleration", "growth",
                 "triangles", "figure", "stiffness")   # of RESULTS.md; the growth figure after its tables
LAUNCHER = launch.LAUNCHER
TADD = "decks/in.tadd"
BED = "bench/in.bed"
STUDIES = ("speed", "overhead", "profile", "parallel", "whole", "acceleration", "growth", "triangles",
           "stiffness")
SORGHUM_RADIUS = deck.preset("sorghum")["grain_radius"]   # m; bench/in.bed uses the same grain
TADD_TRIANGLES = 168 + 144   # disk and six cups of the default deck; its plate is a plane (meshes/README.md)


class BenchError(RuntimeError):
    pass


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="bench.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--retention", type=float, default=2.0,
                   help="dehulling time of each short timed TADD run, s (default 2)")
    p.add_argument("--repeat", type=int, default=2,
                   help="repeats of each comparison; ratios are given for each and their median (default 2)")
    p.add_argument("--only", default=",".join(STUDIES),
                   help=f"comma-separated studies to run, of {', '.join(STUDIES)}")
    p.add_argument("--whole-time", type=float, default=240.0,
                   help="retention of the paper's whole experiment, s (default 240)")
    p.add_argument("--acceleration-time", type=float, default=240.0,
                   help="retention of the scale-1 run of the wear-acceleration study, s (default 240: "
                        "the whole experiment's np 2 run is reused when it is there)")
    p.add_argument("--growth-time", type=float, default=0.5,
                   help="dehulling time of the TADD growth runs, s (default 0.5)")
    p.add_argument("--grains-per-cup", default="63,250,1000",
                   help="grains per cup of the TADD growth runs, all six cups sorghum (default 63,250,1000)")
    p.add_argument("--bed-grains", default="10000,100000",
                   help="grains of the single beds of the growth study (default 10000,100000)")
    p.add_argument("--parallel-repeat", type=int, default=4,
                   help="rounds of np 1 and np 2 runs in the parallel study (default 4)")
    p.add_argument("--speed-time", type=float, default=20.0,
                   help="dehulling time of the speed study's stiffness runs, s (default 20)")
    p.add_argument("--speed-seeds", default="1,2,3",
                   help="replicate seeds of the speed study's stiffness runs (default 1,2,3)")
    p.add_argument("--speed-youngs", default="2e7,1e7,5e6,2e6",
                   help="Young's moduli of the speed study, Pa, the first the reference; dt is "
                        "scaled to the same fraction of the Rayleigh time (default 2e7,1e7,5e6,2e6)")
    p.add_argument("--speed-dt", default="2.5e-5,3.125e-5",
                   help="time steps of the speed study's time-step series, s, at the fast stiffness "
                        "and meshes, beyond the scaled one (default 2.5e-5,3.125e-5: 1 ms / 40, / 32)")
    p.add_argument("--speed-whole-repeat", type=int, default=2,
                   help="rounds of the whole experiment, reference then fast, in the speed study "
                        "(default 2; 0 skips them)")
    p.add_argument("--reuse", action="store_true",
                   help="reuse a finished run found in --work under the same name and options "
                        "(for resuming long studies; the table says which runs were reused)")
    p.add_argument("--work", type=Path, default=ROOT / "runs" / "bench",
                   help="folder for the runs' output (default runs/bench)")
    p.add_argument("--output", type=Path, default=ROOT / "bench" / "RESULTS.md")
    return p


# --- running LIGGGHTS ------------------------------------------------------------------------

def command(deck_file: str, out: Path, np: int, variables: dict, mpirun: bool = True) -> list[str]:
    """The run's command line (tadd_post.launch); without mpirun for perf, which must see the
    LIGGGHTS process itself."""
    extra = {"dump_every": 0} if deck_file == TADD else {}
    extra.update(variables)
    if not mpirun:
        return launch.deck_command(deck_file, out, extra, LAUNCHER)
    return launch.command(deck_file, out, extra, np=np, launcher=LAUNCHER)


def steps_wanted(deck_file: str, variables: dict) -> int:
    if deck_file == BED:
        return int(variables.get("steps", 1000))
    # the run's dt: given, or its speed preset's default
    dt_run = variables.get("dt", deck.effective_defaults({k: str(v) for k, v in variables.items()},
                                                        ROOT / TADD)["dt"])
    return round(float(variables.get("retention", 60)) / float(dt_run))


def parse_run(name: str, deck_file: str, np: int, variables: dict, out: Path, wall: float, cmd) -> dict:
    want = steps_wanted(deck_file, variables)
    loops = readers.read_loop_times(out / "log.liggghts")
    timed = loops[loops["steps"] == want]
    if timed.empty:
        raise BenchError(f"{name}: no timed run of {want} steps in {out}/log.liggghts")
    m = timed.iloc[-1]
    result = {"name": name, "np": np, "loop": float(m["loop_s"]), "steps": int(m["steps"]),
              "atoms": int(m["atoms"]), "wall": wall, "cmd": " ".join(cmd).replace(f"{ROOT}/", ""), "out": out,
              "reused": False}
    result["step_us"] = 1e6 * result["loop"] / result["steps"]
    # the grains each process held at the end of the timed run
    if not math.isnan(m["nlocal_ave"]):
        result["nlocal_ave"], result["nlocal_max"] = float(m["nlocal_ave"]), float(m["nlocal_max"])
    # particle-steps per second per core
    result["throughput"] = result["atoms"] * result["steps"] / result["loop"] / np
    if deck_file == TADD:
        result["s_per_sim_s"] = result["loop"] / float(variables.get("retention", 60))
        removal = out / "removal.txt"
        if removal.exists():
            last = readers.read_ave_time(removal).iloc[-1]
            result["pct_sorghum"] = float(last["v_pct_sorghum"])
            result["pct_millet"] = float(last["v_pct_millet"])
    return result


class Run:
    """One LIGGGHTS process; start() it, then finish() it (several may run at once)."""

    def __init__(self, name, work, deck=TADD, np=1, reuse=False, **variables):
        self.name, self.deck, self.np, self.variables = name, deck, np, variables
        self.out = work / name
        self.cmd = command(deck, self.out, np, variables)
        self.reuse = reuse
        self.proc = None

    def _reusable(self):
        marker = self.out / "bench_cmd.txt"
        return (self.reuse and marker.exists() and (self.out / "wall_seconds.txt").exists()
                and marker.read_text().split("\n")[0] == " ".join(self.cmd[self.cmd.index("-in"):]))

    def start(self):
        if self._reusable():
            return self
        print(f"[bench] {self.name}: {' '.join(self.cmd[self.cmd.index('-in'):])} (np {self.np})", flush=True)
        # a run again from scratch: the deck refuses a folder holding a run, and nothing of the
        # old one may mix with the new (a run killed now is never reused)
        shutil.rmtree(self.out, ignore_errors=True)
        self.out.mkdir(parents=True)
        self.log = open(self.out / "stdout.txt", "w")
        self.t0 = time.perf_counter()
        self.proc = subprocess.Popen(self.cmd, cwd=ROOT, stdout=self.log, stderr=subprocess.STDOUT)
        return self

    def progress(self) -> str:
        if self.deck != TADD:
            return "running"
        try:
            stage = list(readers.read_key_values(self.out / "stages.txt", "stages file"))[-1]
        except FileFormatError:
            stage = ""
        if stage != "dehulling":
            return f"setting up ({stage or 'starting'})"
        # the dehulling thermo rows (also without the fix, which writes no removal.txt)
        try:
            log = readers.read_log(self.out / "log.liggghts", allow_unfinished=True)
            t = log["t_dehull"].dropna() if "t_dehull" in log.columns else []
        except FileFormatError:
            t = []
        if len(t):
            return f"{float(t.iloc[-1]):g} of {self.variables.get('retention', 60)} s of dehulling"
        return "dehulling"

    def finish(self) -> dict:
        if self.proc is None:
            wall = float((self.out / "wall_seconds.txt").read_text())
            r = parse_run(self.name, self.deck, self.np, self.variables, self.out, wall, self.cmd)
            note = self.out / "bench_note.txt"
            r["reused"] = note.read_text().strip() if note.exists() else True
            return r
        while True:   # long runs: say how far they are, once a minute
            try:
                code = self.proc.wait(timeout=60)
                break
            except subprocess.TimeoutExpired:
                print(f"[bench] {self.name}: {self.progress()} after {time.perf_counter() - self.t0:.0f} s",
                      flush=True)
        wall = time.perf_counter() - self.t0
        self.log.close()
        if code != 0:
            tail = (self.out / "stdout.txt").read_text(errors="replace")[-2000:]
            raise BenchError(f"{self.name} failed (exit {code}):\n{tail}")
        (self.out / "bench_cmd.txt").write_text(" ".join(self.cmd[self.cmd.index("-in"):]) + "\n")
        (self.out / "wall_seconds.txt").write_text(f"{wall:.3f}\n")
        return parse_run(self.name, self.deck, self.np, self.variables, self.out, wall, self.cmd)


def run_one(name, work, **kw) -> dict:
    return Run(name, work, **kw).start().finish()


def side_by_side(a: Run, b: Run) -> tuple[dict, dict]:
    """Both runs at once, one per core: the machine's ups and downs hit both alike."""
    if not (a._reusable() and b._reusable()):   # half a pair is never reused: both run again
        a.reuse = b.reuse = False
    a.start(), b.start()
    return a.finish(), b.finish()


def fastest(runs):
    return min(runs, key=lambda r: r["loop"])


def step_text(runs):
    return ", ".join(f"{r['step_us']:.1f}" for r in runs)


def ratio_text(ratios):
    return ", ".join(f"{x:.3f}" for x in ratios)


# --- studies -----------------------------------------------------------------------------------

def study_overhead(args, work):
    variants = [("full", {}), ("walls_only", {"wear_pair": "no"}),
                ("every_step", {"wear_every": 1})]
    pairs = {name: [] for name, _ in variants}
    for rep in range(args.repeat):
        for name, extra in variants:
            fix, bare = side_by_side(
                Run(f"overhead_{name}_{rep}", work, reuse=args.reuse, retention=args.retention, **extra),
                Run(f"overhead_bare_for_{name}_{rep}", work, reuse=args.reuse, retention=args.retention,
                    abrasion=0))
            pairs[name].append((fix, bare))
    atoms = pairs["full"][0][0]["atoms"]
    lines = ["## Overhead of fix abrasive/wear",
             "",
             f"The default 6-cup deck (3 sorghum, 3 millet, {atoms} grains), np 1, {args.retention:g} s "
             "of dehulling at 1500 rpm. Each variant ran side by side with `bare` (`-var abrasion 0`: "
             "no fix, no stored contacts, LIGGGHTS alone), one per core, "
             f"{args.repeat} times. `full` is the deck as it is (removal every 10 steps, "
             "`-var wear_every 10`: the walls and the pair style store contacts only on those steps); "
             "`walls_only` is `-var wear_pair no`; `every_step` is `-var wear_every 1` (every contact "
             "stored and read every step). Target: full / bare <= 1.05.",
             "",
             "| variant | step time (us) | bare beside it (us) | ratios of the pairs | median ratio |",
             "|---|---|---|---|---|"]
    for name, _ in variants:
        ratios = [f["loop"] / b["loop"] for f, b in pairs[name]]
        fix_us = ", ".join(f"{f['step_us']:.1f}" for f, _ in pairs[name])
        bare_us = ", ".join(f"{b['step_us']:.1f}" for _, b in pairs[name])
        lines.append(f"| {name} | {fix_us} | {bare_us} | {ratio_text(ratios)} | {statistics.median(ratios):.3f} |")
    return lines, [r for ps in pairs.values() for p in ps for r in p]


# symbols of this project, and LIGGGHTS's storage of contacts done for it
FIX_SYMBOLS = ("FixAbrasiveWear", "Abrasion::", "cbrt", "FixContactPropertyAtom::add_partner",
               "add_contactforce_stress_wall", "FixContactPropertyAtom::pack_comm",
               "FixContactPropertyAtom::unpack_comm")


def perf_profile(name, work, seconds, **variables):
    """perf record one np 1 run; returns (top symbols [(share %, symbol)], share of FIX_SYMBOLS)."""
    out = work / name
    shutil.rmtree(out, ignore_errors=True)   # the deck refuses a folder holding a run
    out.mkdir(parents=True)
    data = out / "perf.data"
    cmd = ["perf", "record", "-F", "499", "-g", "-o", str(data), "--"] + command(TADD, out, 1, dict(
        retention=seconds, **variables), mpirun=False)
    print(f"[bench] {name}: perf record, {seconds:g} s of dehulling", flush=True)
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, errors="replace")
    if proc.returncode != 0:
        raise BenchError(f"{name}: perf record failed:\n{proc.stderr[-1500:]}")
    report = subprocess.run(["perf", "report", "-i", str(data), "--no-children", "--sort", "symbol",
                             "--stdio", "-g", "none"], capture_output=True, text=True, errors="replace")
    rows = []
    for line in report.stdout.splitlines():
        m = re.match(r"^\s+([0-9.]+)%\s+\[\.\]\s+(.+?)\s*$", line)
        if m:
            rows.append((float(m.group(1)), re.sub(r"(\s+-)+\s*$", "", m.group(2)).strip()))
    ours = sum(share for share, sym in rows if any(k in sym for k in FIX_SYMBOLS))
    return rows, ours


def study_profile(args, work):
    if shutil.which("perf") is None:
        return ["## Profile", "", "Skipped: `perf` is not installed (Debian package linux-perf)."], []
    seconds = max(args.retention, 5.0)
    profiles = {label: perf_profile(f"profile_{label}", work, seconds, wear_every=every)
                for label, every in (("every_step", 1), ("every_10", 10))}
    lines = ["## Profile of the fix (perf)",
             "",
             f"`perf record -g` of the default deck at np 1, {seconds:g} s of dehulling (the set-up "
             "stages are in the profile too, alike in both). Share of the samples in this project's "
             "code and in LIGGGHTS's storage of contacts made for it "
             f"({', '.join(f'`{k}`' for k in FIX_SYMBOLS)}): before, with every contact stored and "
             "read every step (`-var wear_every 1`, what the first version did), and after, the "
             "default (`wear_every 10`; the walls store contacts only on the fix's steps).",
             "",
             "| run | share in the fix and its storage | top symbols |",
             "|---|---|---|"]
    for label, (rows, ours) in profiles.items():
        top = "; ".join(f"{sym.split('(')[0][-60:]} {share:.1f} %" for share, sym in rows[:6])
        lines.append(f"| {label} | {ours:.1f} % | {top} |")
        fix_rows = [(share, sym) for share, sym in rows if any(k in sym for k in FIX_SYMBOLS)]
        lines.append(f"| {label}: the fix's symbols | | " + "; ".join(
            f"{sym.split('(')[0][-60:]} {share:.2f} %" for share, sym in fix_rows[:6]) + " |")
    return lines, []


ALL_SORGHUM = {f"cup{k}": "sorghum" for k in range(1, 7)}


def study_parallel(args, work):
    """np 1 against np 2, interleaved; and what this machine gives any two processes at once."""
    decks = (("default", {}), ("sorghum", ALL_SORGHUM))
    runs = {(d, np): [] for d, _ in decks for np in (1, 2)}
    twice = []
    for rep in range(args.parallel_repeat):
        for d, extra in decks:
            for np in (1, 2):
                runs[d, np].append(run_one(f"parallel_{d}_np{np}_{rep}", work, np=np, reuse=args.reuse,
                                           retention=args.retention, **extra))
        # two independent np 1 runs at once: the most two processes can get out of this machine
        twice.append(side_by_side(Run(f"parallel_twice_a_{rep}", work, reuse=args.reuse, retention=args.retention),
                                  Run(f"parallel_twice_b_{rep}", work, reuse=args.reuse, retention=args.retention)))
    solo = runs["default", 1]
    # each ratio from runs made one right after the other: the VM's speed drifts between minutes
    cap = [2 * s["loop"] / ((a["loop"] + b["loop"]) / 2) for s, (a, b) in zip(solo, twice)]
    lines = ["## One machine: np 1 against np 2 (short runs)",
             "",
             f"{args.retention:g} s of dehulling, np 1 and np 2 one right after the other, "
             f"{args.parallel_repeat} times in turn (this VM's speed drifts by 20-30 % over minutes, "
             "so each ratio comes from neighbouring runs, and the median of them is given). With two "
             "processes the mill is cut at x = 0, between the cups (`processors * * 1` and a box a "
             "little longer in x): cups 1, 2, 6 against 3, 4, 5. `default` is the deck as it is "
             "(cups 1-3 sorghum, 4-6 millet: one process gets two millet cups); `sorghum` has all six "
             "cups sorghum (three cups each). `machine` is what this machine gives any two processes: "
             "two independent np 1 runs of the default deck at once against one alone "
             "(2 x time alone / time of each beside the other).",
             "",
             "| deck | grains per process (largest, mean) | np 1 step (us) | np 2 step (us) | "
             "speed-up of each pair | median speed-up | machine x balance |",
             "|---|---|---|---|---|---|---|"]
    summary = {}
    for d, _ in decks:
        one, two = runs[d, 1], runs[d, 2]
        ups = [a["loop"] / b["loop"] for a, b in zip(one, two)]
        split = two[-1]
        balance = split["nlocal_ave"] / split["nlocal_max"]
        summary[d] = statistics.median(ups)
        lines.append(f"| {d} | {split['nlocal_max']:g}, {split['nlocal_ave']:g} | {step_text(one)} | "
                     f"{step_text(two)} | {ratio_text(ups)} | {summary[d]:.2f} | "
                     f"{statistics.median(cap) * balance:.2f} |")
    beside = ", ".join(f"{(a['step_us'] + b['step_us']) / 2:.1f}" for a, b in twice)
    lines.append(f"| machine | - | alone: {step_text(solo)} | beside each other: {beside} | "
                 f"{ratio_text(cap)} | {statistics.median(cap):.2f} | - |")
    lines += ["", f"Speed-up np 2 / np 1: default deck {summary['default']:.2f}, all sorghum "
              f"{summary['sorghum']:.2f} (target >= 1.7); this machine gives two processes "
              f"{statistics.median(cap):.2f} at most. `machine x balance` is what a perfect parallel "
              "code would reach with that split of the grains (mean / largest share)."]
    return lines, [r for rs in runs.values() for r in rs] + [r for p in twice for r in p]


def whole_run(args, work, np):
    return Run(f"whole_np{np}", work, np=np, reuse=args.reuse, retention=args.whole_time)


def preset_value(grain: str, name: str) -> float:
    """A number of a grain preset, decks/grains/<grain>.in (tadd_post.deck)."""
    return float(deck.preset(grain, ROOT / TADD)[name])


def deck_default(name: str) -> float:
    """The default of a -var of decks/in.tadd (tadd_post.deck)."""
    return float(deck.defaults(ROOT / TADD)[name])


def rayleigh_time(radius: float, density: float, youngs: float, poisson: float) -> float:
    """Rayleigh time of a grain, s: the usual bound on a DEM time step (a fraction of it)."""
    shear = youngs / (2 * (1 + poisson))
    return math.pi * radius * math.sqrt(density / shear) / (0.1631 * poisson + 0.8766)


def study_whole(args, work):
    t = args.whole_time
    r2 = whole_run(args, work, 2).start().finish()
    r1 = whole_run(args, work, 1).start().finish()
    # LIGGGHTS alone on the same deck (no fix, no stored contacts): the floor of any fix
    bare = Run("whole_bare_np2", work, np=2, reuse=args.reuse, retention=t, abrasion=0).start().finish()
    lines = [f"## The paper's whole experiment: 6 cups, {t:g} s retention",
             "",
             "The default deck (3 sorghum, 3 millet cups, calibrated abrasive) run to the end, "
             "np 1 and np 2, and LIGGGHTS alone (`-var abrasion 0`: no fix, no stored contacts) at "
             "np 2. Wall time is the whole run (generation, consolidation, spin-up, dehulling, "
             "output); step time is the dehulling's.",
             "",
             "| run | np | wall time (min) | dehulling step time (us) | sorghum % | millet % | run |",
             "|---|---|---|---|---|---|---|"]
    for label, np, r in (("with the fix", 1, r1), ("with the fix", 2, r2), ("LIGGGHTS alone", 2, bare)):
        pct = (f"{r['pct_sorghum']:.3f} | {r['pct_millet']:.3f}" if label == "with the fix"
               else "- | -")
        lines.append(f"| {label} | {np} | {r['wall'] / 60:.1f} | {r['step_us']:.1f} | {pct} | "
                     f"{'reused' if r['reused'] else 'this invocation'} |")
    dt_deck, youngs = deck_default("dt"), deck_default("youngs")
    steps = round(t / dt_deck)
    radius, density = preset_value("millet", "grain_radius"), preset_value("millet", "grain_density")
    t_r = rayleigh_time(radius, density, youngs, preset_value("millet", "grain_poisson"))
    met = r2["wall"] < 600
    lines += ["", f"Speed-up np 2 / np 1 (dehulling loop): {r1['loop'] / r2['loop']:.2f}, whole run: "
              f"{r1['wall'] / r2['wall']:.2f} (target >= 1.7). Target: under 10 minutes at np 2 "
              f"({'met' if met else 'not met'}: {r2['wall'] / 60:.1f} min). "
              f"LIGGGHTS alone takes {bare['wall'] / 60:.1f} min for the same {steps:,} steps (loop with "
              f"the fix / alone {r2['loop'] / bare['loop']:.2f}, from runs made at different times, so "
              "with the VM's drift in it; the overhead study measures the fix's cost side by side). "
              f"The deck's dt = {dt_deck:g} s is {dt_deck / t_r:.0%} of the Rayleigh time of millet "
              f"({t_r * 1e6:.0f} us at the softened E = {youngs:g} Pa; the speed study says why)."
              + ("" if met else " The wear acceleration below is the way to the 10 minutes.")]
    return lines, [r1, r2, bare]


def study_acceleration(args, work):
    t1 = args.acceleration_time
    runs = []
    for s in (1, 4, 16):
        if s == 1 and t1 == args.whole_time:
            run = whole_run(args, work, 2)
            run.reuse = True      # the whole experiment's np 2 run, if it was made
        else:
            run = Run(f"acceleration_s{s}", work, np=2, reuse=args.reuse, retention=t1 / s, wear_speedup=s)
        runs.append((s, run.start().finish()))
    base = runs[0][1]
    lines = ["## Wear acceleration",
             "",
             f"`-var wear_speedup s -var retention {t1:g}/s` at np 2: the same removal in 1/s of the "
             "time, if the flow does not care how fast the grains shrink (`wear_speedup` multiplies the "
             "calibrated scale of decks/calibration.in). % removed at the end against s = 1.",
             "",
             "| s | retention (s) | sorghum % | millet % | diff sorghum (pp) | diff millet (pp) | wall time (min) | time saved |",
             "|---|---|---|---|---|---|---|---|"]
    for s, r in runs:
        lines.append(f"| {s} | {t1 / s:g} | {r['pct_sorghum']:.3f} | {r['pct_millet']:.3f} | "
                     f"{r['pct_sorghum'] - base['pct_sorghum']:+.3f} | {r['pct_millet'] - base['pct_millet']:+.3f} | "
                     f"{r['wall'] / 60:.1f} | {base['wall'] / r['wall']:.1f}x |")
    ok = [s for s, r in runs if abs(r['pct_sorghum'] - base['pct_sorghum']) <= 0.2
          and abs(r['pct_millet'] - base['pct_millet']) <= 0.2]
    top = max(s for s in ok if all(x in ok for x in (1, 4, 16) if x <= s))
    lines += ["", f"Within 0.2 percentage points of s = 1 up to s = {top} at {t1:g} s."]
    return lines, [r for _, r in runs]


def bed_radius(grains: int, layers: int = 10) -> float:
    """The wall radius bench/in.bed computes for this many grains (same formula)."""
    a = 2 * 1.02 * SORGHUM_RADIUS
    return a * (math.sqrt(grains / (layers * math.pi)) + 1)


def bed_meshes(work: Path, grains: int, refine: int = 1, layers: int = 10) -> tuple[Path, float, int]:
    """Disk and wall of a bed, from meshes/disk.geo and meshes/cups.geo; returns (folder,
    radius, triangles). refine k makes the triangles k times smaller each way."""
    radius = bed_radius(grains, layers)
    folder = work / f"meshes_bed{grains}_refine{refine}"
    folder.mkdir(parents=True, exist_ok=True)
    height = (layers + 2) * 2 * 1.02 * SORGHUM_RADIUS
    jobs = [("bed_disk.stl", "disk.geo", ["disk_radius", radius, "disk_segments", 24 * refine,
                                           "disk_rings", 4 * refine]),
            ("bed_wall.stl", "cups.geo", ["n_cups", 1, "cup_circle_radius", 0, "cup_radius", radius,
                                           "cup_height", height, "gap", 0,
                                           "cup_segments", 24 * refine, "cup_rows", 2 * refine])]
    triangles = 0
    for stl, geo, numbers in jobs:
        flags = []
        for k in range(0, len(numbers), 2):
            flags += ["-setnumber", str(numbers[k]), repr(numbers[k + 1])]
        target = folder / stl
        proc = subprocess.run(["gmsh", "-2", "-format", "stl", "-v", "1"] + flags
                              + [str(ROOT / "meshes" / geo), "-o", str(target)],
                              capture_output=True, text=True)
        if proc.returncode != 0 or not target.exists():
            raise BenchError(f"gmsh failed on {geo}: {proc.stdout[-500:]}{proc.stderr[-500:]}")
        triangles += target.read_text().count("facet normal")
    return folder, radius, triangles


def bed_pair(args, work, grains, refine, tag, rep):
    folder, radius, triangles = bed_meshes(work, grains, refine)
    # time at least 1e8 particle-steps (10 s or so), so that the side-by-side runs overlap
    steps = min(20000, max(1000, round(1e8 / grains)))
    common = dict(deck=BED, grains=grains, steps=steps, mesh_dir=folder, bed_radius=f"{radius:.9g}")
    fix, bare = side_by_side(Run(f"{tag}_full_{rep}", work, reuse=args.reuse, **common),
                             Run(f"{tag}_bare_{rep}", work, reuse=args.reuse, abrasion=0, **common))
    fix["triangles"] = bare["triangles"] = triangles
    return fix, bare


def growth_row(label, grains, triangles, pairs):
    full = [f for f, _ in pairs]
    bare = [b for _, b in pairs]
    ratios = [f["loop"] / b["loop"] for f, b in pairs]
    return (f"| {label} | {grains} | {triangles} | {statistics.median(f['step_us'] for f in full):.0f} | "
            f"{statistics.median(f['throughput'] for f in full) / 1e6:.2f} | "
            f"{statistics.median(b['throughput'] for b in bare) / 1e6:.2f} | {ratio_text(ratios)} |")


def growth_exponent(points) -> str:
    """Step time ~ x^p between the first and the last of (x, step time) points: p."""
    (x0, t0), (x1, t1) = points[0], points[-1]
    if len(points) < 2 or x1 == x0:
        return "n/a"
    return f"{math.log(t1 / t0) / math.log(x1 / x0):.2f}"


GROWTH_HEADER = ["| bed | grains | triangles | step time, fix (us) | fix: M particle-steps/s/core | "
                 "bare LIGGGHTS: M particle-steps/s/core | fix / bare (each pair) |",
                 "|---|---|---|---|---|---|---|"]


PLOT_DATA: dict = {}     # (x, step time) series of the growth studies, for bench/growth.png


def median_bare(pairs, key="atoms"):
    return pairs[0][1][key], statistics.median(b["step_us"] for _, b in pairs)


def median_point(pairs, key="atoms"):
    """(grains or triangles, median step time with the fix) of a row of pairs."""
    return pairs[0][0][key], statistics.median(f["step_us"] for f, _ in pairs)


def study_growth(args, work):
    rows, runs, tadd_points, bed_points, tadd_pairs, bed_pairs = [], [], [], [], [], []
    for n in [int(x) for x in args.grains_per_cup.split(",")]:
        pairs = []
        six = {f"cup{k}": "sorghum" for k in range(1, 7)}
        for rep in range(args.repeat):
            pairs.append(side_by_side(
                Run(f"growth_tadd{n}_full_{rep}", work, reuse=args.reuse, grains=n,
                    retention=args.growth_time, **six),
                Run(f"growth_tadd{n}_bare_{rep}", work, reuse=args.reuse, grains=n,
                    retention=args.growth_time, abrasion=0, **six)))
        rows.append(growth_row(f"TADD, {n} per cup", pairs[0][0]["atoms"], TADD_TRIANGLES, pairs))
        runs += [r for p in pairs for r in p]
        tadd_points.append(median_point(pairs))
        tadd_pairs.append(pairs)
    for n in [int(x) for x in args.bed_grains.split(",")]:
        pairs = [bed_pair(args, work, n, 1, f"growth_bed{n}", rep) for rep in range(args.repeat)]
        rows.append(growth_row("one bed on a disk", pairs[0][0]["atoms"], pairs[0][0]["triangles"], pairs))
        runs += [r for p in pairs for r in p]
        bed_points.append(median_point(pairs))
        bed_pairs.append(pairs)
    lines = ["## Growth: grains",
             "",
             f"np 1, fix and bare LIGGGHTS side by side, {args.repeat} pairs (medians; ratios of each "
             f"pair). TADD: all six cups sorghum, {args.growth_time:g} s of dehulling at 1500 rpm "
             "(1000 per cup is the paper's 30 g sample; more than one wave of generation). Beds: "
             "bench/in.bed, sorghum on a lattice 10 layers deep in one cylindrical wall on a disk at "
             "300 rpm, 1e8 particle-steps timed (1000 steps at 10^5 grains) after 2500 steps; the same "
             "168 + 96 triangles whatever the bed's size.",
             ""] + GROWTH_HEADER + rows
    PLOT_DATA["grains"] = {"TADD": tadd_points, "bed": bed_points,
                           "TADD bare": [median_bare(p) for p in tadd_pairs],
                           "bed bare": [median_bare(p) for p in bed_pairs]}
    lines += ["", f"Step time with the fix grows as grains^p: p = {growth_exponent(tadd_points)} over the "
              f"TADD rows, p = {growth_exponent(bed_points)} over the beds (p = 1: constant cost per "
              "grain)."]
    return lines, runs


def study_triangles(args, work):
    n = int(args.bed_grains.split(",")[0])
    rows, runs, points, bare_points = [], [], [], []
    for refine in (1, 2, 4, 8):
        pairs = [bed_pair(args, work, n, refine, f"triangles_bed{n}_refine{refine}", rep)
                 for rep in range(args.repeat)]
        rows.append(growth_row(f"refine {refine}", pairs[0][0]["atoms"], pairs[0][0]["triangles"], pairs))
        runs += [r for p in pairs for r in p]
        points.append(median_point(pairs, "triangles"))
        bare_points.append(median_bare(pairs, "triangles"))
    lines = ["## Growth: mesh triangles",
             "",
             f"The bed of {n} grains with its disk and wall meshed k times finer each way "
             "(k^2 times the triangles), np 1, fix and bare side by side.",
             ""] + GROWTH_HEADER + rows
    PLOT_DATA["triangles"] = {"bed": points, "bed bare": bare_points}
    lines += ["", f"Step time with the fix grows as triangles^p: p = {growth_exponent(points)} "
              "(first to last row)."]
    return lines, runs


# --- speed settings (issue 16) ------------------------------------------------------------------

def scaled_dt(youngs: float, ref_youngs: float, ref_dt: float) -> float:
    """The time step at the same fraction of the Rayleigh time as ref_dt at ref_youngs (T_R goes
    as 1/sqrt(E)), rounded down to 1 ms / n with n = 2^a 5^b: every output time is then a whole
    number of steps and dt a short decimal."""
    raw = ref_dt * math.sqrt(ref_youngs / youngs)
    n = min(2 ** a * 5 ** b for a in range(12) for b in range(6) if 2 ** a * 5 ** b >= 1e-3 / raw * (1 - 1e-9))
    return 1e-3 / n


def coarse_cup_meshes(work: Path, segments: int = 12, rows: int = 1) -> Path:
    """The deck's meshes with coarser cups (segments x rows x 2 triangles a cup, 96 in the
    deck's), the disk, the plate and geometry.in copied from build/meshes."""
    folder = work / f"meshes_cups{segments}x{rows}"
    folder.mkdir(parents=True, exist_ok=True)
    built = ROOT / "build" / "meshes"
    for name in ("disk.stl", "plate.stl", "geometry.in"):
        shutil.copyfile(built / name, folder / name)
    flags = (built / "cups.flags").read_text().split()
    for name, value in (("cup_segments", segments), ("cup_rows", rows)):
        flags[flags.index(name) + 1] = str(value)
    target = folder / "cups.stl"
    proc = subprocess.run(["gmsh", "-2", "-format", "stl", "-v", "1"] + flags
                          + [str(ROOT / "meshes" / "cups.geo"), "-o", str(target)],
                          capture_output=True, text=True)
    if proc.returncode != 0 or not target.exists():
        raise BenchError(f"gmsh failed on cups.geo: {proc.stdout[-500:]}{proc.stderr[-500:]}")
    return folder


def e_label(youngs: float) -> str:
    """2e7 for 2e+07: the short form used in run names."""
    mantissa, exponent = f"{youngs:.6e}".split("e")
    return f"{float(mantissa):g}e{int(exponent)}"


def validation_numbers(out: Path) -> dict:
    """Per grain, from a TADD run folder: % removed at the end and at 60 and 240 s of the
    experiment (if reached), the removal rate after the first second (least squares, %/s),
    grains within 0.1 mm of the disk and the bed's speed (means over the dehulling)."""
    from tadd_post import runs as tadd_runs   # pandas: only the studies that read results need it
    run = tadd_runs.Run(out)
    pooled = run.removal_pooled()
    disk = run.disk_counts()
    numbers = {}
    for grain, g in pooled.groupby("grain"):
        t, pct = g["t_s"].to_numpy(float), g["pct_removed"].to_numpy(float)
        late = t >= 1.0
        slope = float(((t[late] - t[late].mean()) * (pct[late] - pct[late].mean())).sum()
                      / ((t[late] - t[late].mean()) ** 2).sum()) if late.sum() >= 2 else float("nan")
        row = {"end": float(pct[-1]), "t_end": float(t[-1]), "rate": slope}
        for at in (60.0, 240.0):
            hit = abs(t - at) < 1e-6
            if hit.any():
                row[f"at{at:g}"] = float(pct[hit][0])
        d = disk[disk["grain"] == grain]
        row["on_disk"] = float(d[d["quantity"] == "within_0.1mm"]["value"].mean())
        row["bed_speed"] = float(d[d["quantity"] == "bed_speed_m_s"]["value"].mean())
        numbers[grain] = row
    return numbers


def fed_numbers(out: Path) -> dict:
    """What the wear law is fed in a TADD run: sliding contacts at the fix's updates and their
    mean shear stress (means over the dehulling, sliding.txt), and the share of the removal by
    grain-grain contacts at the end (wear_split.txt), where impacts count most."""
    from tadd_post import runs as tadd_runs
    run = tadd_runs.Run(out)
    sliding = run.sliding()
    split = run.wear_split()
    last = split[split["t_s"] == split["t_s"].max()]
    share = last.set_index("source")["share_pct"]
    return {"sliding": float(sliding["sliding_contacts"].mean()),
            "shear_mpa": float(sliding["shear_stress_pa"].mean()) / 1e6,
            "grain_share": float(share.get("grain-grain", float("nan"))),
            "wall_share": float(share.get("cup walls", float("nan")))}


def mean_sd(values):
    values = [v for v in values if not math.isnan(v)]
    if not values:
        return float("nan"), float("nan")
    return statistics.mean(values), (statistics.stdev(values) if len(values) > 1 else 0.0)


def replicate_series(prefix, work, seeds, reuse, T, **variables):
    """One setting with replicate seeds, np 1, two runs at a time; each run with its
    validation numbers and what the wear law was fed."""
    done_all = []
    for i in range(0, len(seeds), 2):
        pair = [Run(f"{prefix}_s{seed}", work, reuse=reuse, retention=T, seed=seed, **variables)
                for seed in seeds[i:i + 2]]
        done = side_by_side(*pair) if len(pair) == 2 else (pair[0].start().finish(),)
        for r in done:
            r["numbers"] = validation_numbers(r["out"])
            r["fed"] = fed_numbers(r["out"])
            done_all.append(r)
    return done_all


def series_rows(label, rs, grains):
    """A table row of a replicate series: rate, grains on the disk, bed speed per grain (mean +-
    sd over the seeds), the cup walls' share and the cost."""
    cells = []
    for g in grains:
        cells += [f"{m:.{p}f} +- {sd:.{p}f}" for (m, sd), p in (
            (mean_sd([r["numbers"][g][k] for r in rs]), p) for k, p in (("rate", 5), ("on_disk", 1), ("bed_speed", 3)))]
    wall = mean_sd([r["fed"]["wall_share"] for r in rs])
    return (f"| {label} | " + " | ".join(cells) + f" | {wall[0]:.2f} +- {wall[1]:.2f} | "
            f"{statistics.mean(r['s_per_sim_s'] for r in rs):.2f} |")


def series_against(rs, ref, grains):
    """(holds, text): a series against its reference, by the stiffness series' rule: within 0.1 pp
    at 60 s and the grains on the disk within one grain or twice the standard error."""
    ok, notes = True, []
    for g in grains:
        d60 = 60 * (mean_sd([r["numbers"][g]["rate"] for r in rs])[0]
                    - mean_sd([r["numbers"][g]["rate"] for r in ref])[0])
        disk, ref_disk = (mean_sd([r["numbers"][g]["on_disk"] for r in x]) for x in (rs, ref))
        speed, ref_speed = (mean_sd([r["numbers"][g]["bed_speed"] for r in x])[0] for x in (rs, ref))
        spread = 2 * math.hypot(ref_disk[1], disk[1]) / math.sqrt(len(rs))
        ok &= abs(d60) <= 0.1 and abs(disk[0] - ref_disk[0]) <= max(spread, 1.0)
        notes.append(f"{g} {d60:+.3f} pp at 60 s, {disk[0] - ref_disk[0]:+.1f} grains on the disk, "
                     f"bed speed {100 * (speed / ref_speed - 1):+.1f} %")
    return ok, "; ".join(notes)


SERIES_TAIL = " | cup walls share (%) | s per simulated s |"


CUT_THROUGH_CUPS = -0.0186   # m: 274 of the 549 grains on each side (bench/README.md), through cups 3 and 5


def study_speed(args, work):
    """Each speed lever alone and all together against the reference (-var speed reference):
    the stiffness series with replicate seeds (np 1, two at a time), short timed runs of each
    lever at np 2, and the paper's whole experiment at np 2, reference and fast in turn."""
    reference = deck.speed_preset("reference", ROOT / TADD)
    fast = {k: deck.defaults(ROOT / TADD)[k] for k in reference}
    ref_e, ref_dt = float(reference["youngs"]), float(reference["dt"])
    moduli = [float(x) for x in args.speed_youngs.split(",")]
    seeds = [int(x) for x in args.speed_seeds.split(",")]
    T = args.speed_time
    # 1. the stiffness: E with dt scaled, replicate seeds, np 1 side by side
    series = {}
    for seed in seeds:
        for i in range(0, len(moduli), 2):
            pair = [Run(f"speed_E{e_label(e)}_s{seed}", work, reuse=args.reuse, retention=T, seed=seed,
                        speed="reference", youngs=f"{e:g}", dt=f"{scaled_dt(e, ref_e, ref_dt):g}")
                    for e in moduli[i:i + 2]]
            done = side_by_side(*pair) if len(pair) == 2 else (pair[0].start().finish(),)
            for e, r in zip(moduli[i:i + 2], done):
                r["numbers"] = validation_numbers(r["out"])
                r["fed"] = fed_numbers(r["out"])
                series.setdefault(e, []).append(r)
    grains = sorted(series[moduli[0]][0]["numbers"])
    lines = ["## Speed settings",
             "",
             "What `-var speed fast` (the default) changes against `-var speed reference` (the deck "
             f"before: {', '.join(f'{k} {v}' for k, v in reference.items())}), each lever measured "
             f"alone and all together. Fast: {', '.join(f'{k} {v}' for k, v in fast.items())}.",
             "",
             f"### Stiffness and time step ({T:g} s of dehulling, seeds {args.speed_seeds}, np 1)",
             "",
             "Young's modulus softened further, dt scaled to the same fraction of the Rayleigh time "
             "(T_R goes as 1/sqrt(E); dt rounded down to 1 ms / 2^a 5^b). Each seed's value is the "
             "mean of its three cups; mean +- sd over the seeds. Rate: least squares over 1 s to the "
             "end. Grains on the disk: within 0.1 mm (validation/flow/README.md). Cost: wall time of "
             "the dehulling loop per simulated second, two runs at once (one per core).",
             "",
             "| E (Pa) | dt (s) | dt / T_R millet | " + " | ".join(
                 f"{g} rate (%/s) | {g} on disk | {g} bed speed (m/s)" for g in grains)
             + " | s per simulated s | speed-up |",
             "|---|---|---|" + "---|---|---|" * len(grains) + "---|---|"]
    radius, density = preset_value("millet", "grain_radius"), preset_value("millet", "grain_density")
    poisson = preset_value("millet", "grain_poisson")
    ref_cost = statistics.mean(r["s_per_sim_s"] for r in series[moduli[0]])
    verdicts = []
    for e in moduli:
        rs = series[e]
        d = scaled_dt(e, ref_e, ref_dt)
        cells = []
        for g in grains:
            rate = mean_sd([r["numbers"][g]["rate"] for r in rs])
            disk = mean_sd([r["numbers"][g]["on_disk"] for r in rs])
            speed = mean_sd([r["numbers"][g]["bed_speed"] for r in rs])
            cells.append(f"{rate[0]:.5f} +- {rate[1]:.5f} | {disk[0]:.1f} +- {disk[1]:.1f} | "
                         f"{speed[0]:.3f} +- {speed[1]:.3f}")
        cost = statistics.mean(r["s_per_sim_s"] for r in rs)
        lines.append(f"| {e:g} | {d:g} | {d / rayleigh_time(radius, density, e, poisson):.2f} | "
                     + " | ".join(cells) + f" | {cost:.2f} | {ref_cost / cost:.2f} |")
        # against the reference: within 0.1 pp at 60 s and within the seeds' spread
        verdicts.append((e,) + series_against(rs, series[moduli[0]], grains))
    lines += ["", "What the wear law is fed (it keeps the true modulus of rigidity; only the forces and "
              "the contacts come from the softened dynamics): sliding contacts at the fix's updates, "
              "their mean shear stress |F_t| / (pi a^2), and the share of the removal by grain-grain "
              "contacts (impacts) and by the cup walls; mean +- sd over the seeds.", "",
              "| E (Pa) | sliding contacts | mean shear stress (MPa) | grain-grain share (%) | "
              "cup walls share (%) |", "|---|---|---|---|---|"]
    for e in moduli:
        cells = [mean_sd([r["fed"][k] for r in series[e]]) for k in ("sliding", "shear_mpa", "grain_share", "wall_share")]
        lines.append(f"| {e:g} | " + " | ".join(f"{m:.{p}f} +- {sd:.{p}f}" for (m, sd), p in zip(cells, (1, 3, 2, 2))) + " |")
    lines += ["", "Against the reference. Holds: the removal within 0.1 pp at 60 s (rate difference x "
              "60 s; the accuracy asked of a prediction) and the grains on the disk within one grain "
              "or twice the standard error of the difference over the seeds, whichever is larger (the "
              "flow study's settings move the count by +-1 grain: validation/flow/README.md). The bed's "
              "speed is given, not judged: every softening slows it by more than the seeds' spread.", ""]
    for e, ok, note in verdicts[1:]:
        lines.append(f"- E = {e:g} Pa: {note}: {'holds' if ok else 'does not hold'}")
    # 1b. the coarser cups, at the fast stiffness: against the same stiffness with the reference cups;
    # 1c. the coarser disk on top; 1d. longer time steps at the fast stiffness and meshes
    e_fast = float(fast["youngs"])
    dt_scaled = scaled_dt(e_fast, ref_e, ref_dt)
    at_fast_e = {"speed": "reference", "youngs": fast["youngs"], "dt": e_label(dt_scaled)}
    coarse = replicate_series("speed_cups", work, seeds, args.reuse, T, **at_fast_e, cup_mesh=fast["cup_mesh"])
    meshes_fast = dict(at_fast_e, cup_mesh=fast["cup_mesh"], disk_mesh=fast["disk_mesh"])
    disk = replicate_series("speed_disk", work, seeds, args.reuse, T, **meshes_fast)
    steps = [float(x) for x in args.speed_dt.split(",") if x.strip()]
    by_dt = {dt_scaled: disk}
    for d in steps:
        by_dt[d] = replicate_series(f"speed_dt{e_label(d)}", work, seeds, args.reuse, T,
                                    **dict(meshes_fast, dt=e_label(d)))
    head = " | ".join(f"{g} rate (%/s) | {g} on disk | {g} bed speed (m/s)" for g in grains)
    rule = "|---|" + "---|---|---|" * len(grains) + "---|---|"
    if e_fast in series:
        lines += ["", f"### Coarser meshes (E = {e_fast:g} Pa, dt = {dt_scaled:g} s, {T:g} s, seeds "
                  f"{args.speed_seeds}, np 1)", "",
                  f"Cups: `{fast['cup_mesh']}` (12 segments x 1 row, 24 triangles a cup) against "
                  f"`{reference['cup_mesh']}` (24 x 2, 96), both with `curvature cups cylinder` in "
                  "the fix (the wear law's contact geometry is the round cup's). Disk, with the coarse "
                  f"cups: `{fast['disk_mesh']}` (12 sectors x 2 rings, 36 triangles) against "
                  f"`{reference['disk_mesh']}` (24 x 4, 168); the disk is flat and spins as the "
                  "mesh's surface velocity, so both are the same surface.", "",
                  "| meshes | " + head + SERIES_TAIL, rule]
        for label, rs in ((f"{reference['cup_mesh']}, {reference['disk_mesh']}", series[e_fast]),
                          (f"{fast['cup_mesh']}, {reference['disk_mesh']}", coarse),
                          (f"{fast['cup_mesh']}, {fast['disk_mesh']}", disk)):
            lines.append(series_rows(label, rs, grains))
        lines += ["", "Coarser cups against the reference cups: " + series_against(coarse, series[e_fast], grains)[1] + ".",
                  "Coarser disk against the reference disk (both with the coarser cups): "
                  + series_against(disk, coarse, grains)[1] + "."]
    lines += ["", f"### Time step at E = {e_fast:g} Pa ({T:g} s, seeds {args.speed_seeds}, np 1, the "
              "coarser meshes)", "",
              f"dt beyond the {dt_scaled:g} s of the scaled series, against it; dt / T_R as above (LIGGGHTS's "
              "own `fix check/timestep/gran` gives 23.6 % at 2e-5 s for the smallest millet grain of the "
              "size spread). DEM practice keeps dt at 20-40 % of the Rayleigh time, the lower end for "
              "dense beds.", "",
              "| dt (s) | dt / T_R millet | " + head + SERIES_TAIL, rule]
    for d, rs in by_dt.items():
        lines.append(series_rows(f"{d:g} | {d / rayleigh_time(radius, density, e_fast, poisson):.2f}", rs, grains))
    lines.append("")
    for d in steps:
        ok, note = series_against(by_dt[d], disk, grains)
        lines.append(f"- dt = {d:g} s: {note}: {'holds' if ok else 'does not hold'}")
    fast_dt = float(fast["dt"])
    if fast_dt in by_dt:
        ok, note = series_against(by_dt[fast_dt], series[moduli[0]], grains)
        cost = statistics.mean(r["s_per_sim_s"] for r in by_dt[fast_dt])
        lines += ["", f"All the fast settings together (E {fast['youngs']} Pa, dt {fast['dt']} s, the "
                  "coarser meshes; the plate a mesh here, the plane of the fast deck removes nothing) "
                  f"against the reference (E {reference['youngs']} Pa, dt {reference['dt']} s): {note}: "
                  f"{'holds' if ok else 'does not hold'}; a simulated second {ref_cost / cost:.2f}x cheaper."]
    # 2. each lever alone, short timed runs at np 2 (one after the other, twice)
    levers = [("reference", {"speed": "reference"}),
              ("stiffness", dict(at_fast_e))]
    if float(fast["dt"]) != dt_scaled:   # a time step beyond the scaled one is a lever of its own
        levers.append(("time_step", {"speed": "reference", "youngs": fast["youngs"], "dt": fast["dt"]}))
    levers += [
              ("plate", {"speed": "reference", "plate": fast["plate"]}),
              ("cut", {"speed": "reference", "cut_x": CUT_THROUGH_CUPS}),
              ("coarse_cups", {"speed": "reference", "cup_mesh": fast["cup_mesh"]}),
              ("coarse_disk", {"speed": "reference", "disk_mesh": fast["disk_mesh"]}),
              ("fast", {"speed": "fast"})]
    timed = {name: [] for name, _ in levers}
    for rep in range(args.repeat):
        for name, extra in levers:
            timed[name].append(run_one(f"speed_lever_{name}_{rep}", work, np=2, reuse=args.reuse,
                                       retention=args.retention, **extra))
    lines += ["", f"### Each lever alone ({args.retention:g} s of dehulling, np 2, one after the other, "
              f"{args.repeat} rounds)", "",
              "| lever | settings | s per simulated s | grains per process (largest, mean) | "
              "speed-up against the reference of the same round |",
              "|---|---|---|---|---|"]
    for name, extra in levers if args.repeat > 0 else ():   # --repeat 0: the series only
        rs = timed[name]
        ups = [ref["s_per_sim_s"] / r["s_per_sim_s"] for ref, r in zip(timed["reference"], rs)]
        split = rs[-1]
        lines.append(f"| {name} | {' '.join(f'{k} {v}' for k, v in extra.items())} | "
                     f"{', '.join(format(r['s_per_sim_s'], '.2f') for r in rs)} | "
                     f"{split.get('nlocal_max', float('nan')):g}, {split.get('nlocal_ave', float('nan')):g} | "
                     f"{ratio_text(ups)} (median {statistics.median(ups):.2f}) |")
    all_runs = ([r for rs in series.values() for r in rs] + coarse
                + [r for rs in by_dt.values() for r in rs if r not in disk] + disk
                + [r for rs in timed.values() for r in rs])
    # 3. the paper's whole experiment at np 2: reference and fast in turn, and fast at wear_speedup 4
    if args.speed_whole_repeat > 0:
        whole = {"reference": [], "fast": []}
        for rep in range(args.speed_whole_repeat):
            for name in ("reference", "fast"):
                whole[name].append(run_one(f"speed_whole_{name}_{rep}", work, np=2, reuse=args.reuse,
                                           retention=240, speed=name))
        accel = run_one("speed_whole_fast_x4", work, np=2, reuse=args.reuse, retention=60,
                        speed="fast", wear_speedup=4)
        lines += ["", "### The paper's whole experiment: 6 cups, 240 s, np 2", "",
                  "Reference and fast one after the other, "
                  f"{args.speed_whole_repeat} round(s), and fast with `-var wear_speedup 4 -var retention 60`. "
                  "Wall time is the whole run (set-up stages included).", "",
                  "| run | round | wall time (min) | sorghum % at 60 s | at 240 s | millet % at 60 s | "
                  "at 240 s | sorghum on disk | millet on disk |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for name, rs in list(whole.items()) + [("fast, wear_speedup 4", [accel])]:
            for rep, r in enumerate(rs):
                n = validation_numbers(r["out"])
                cells = " | ".join(f"{n[g].get('at60', float('nan')):.3f} | {n[g].get('at240', float('nan')):.3f}"
                                   for g in ("sorghum", "millet"))
                lines.append(f"| {name} | {rep + 1} | {r['wall'] / 60:.1f} | {cells} | "
                             f"{n['sorghum']['on_disk']:.1f} | {n['millet']['on_disk']:.1f} |")
        ups = [a["wall"] / b["wall"] for a, b in zip(whole["reference"], whole["fast"])]
        best = min(r["wall"] for r in whole["fast"]) / 60
        lines += ["", f"Fast against the reference, whole run: {ratio_text(ups)} (target >= 2.5x); "
                  f"fast 240 s at np 2: {best:.1f} min (target <= 10 min: "
                  f"{'met' if best <= 10 else 'not met'}); at wear_speedup 4: {accel['wall'] / 60:.1f} min "
                  f"(target < 3 min: {'met' if accel['wall'] < 180 else 'not met'})."]
        all_runs += [r for rs in whole.values() for r in rs] + [accel]
    return lines, all_runs


def study_stiffness(args, work):
    t = min(args.retention, 1.0)
    soft = run_one("stiffness_soft", work, reuse=args.reuse, retention=t)
    true = run_one("stiffness_true", work, reuse=args.reuse, retention=t, youngs=2.6e9, dt=1e-6)
    lines = ["## True stiffness",
             "",
             f"E = 2.6 GPa (G = 1 GPa, nu = 0.3) needs dt = 1e-6 s; the default is E = 2e7 Pa at "
             f"dt = 1e-5 s. {t:g} s of dehulling, np 1, one after the other.",
             "",
             "| run | dt (s) | step time (us) | s per simulated s | sorghum % | millet % |",
             "|---|---|---|---|---|---|"]
    for label, r, d in (("soft (default)", soft, 1e-5), ("true stiffness", true, 1e-6)):
        lines.append(f"| {label} | {d:g} | {r['step_us']:.1f} | {r['s_per_sim_s']:.1f} | "
                     f"{r['pct_sorghum']:.4f} | {r['pct_millet']:.4f} |")
    lines += ["", f"Cost of the true stiffness: {true['s_per_sim_s'] / soft['s_per_sim_s']:.1f}x the "
              "wall time per simulated second; the paper's 240 s would take "
              f"{240 * true['s_per_sim_s'] / 3600:.1f} h at np 1."]
    return lines, [soft, true]


def growth_plot(path: Path) -> bool:
    """Step time against grains and against triangles (log-log), if those studies ran."""
    if not PLOT_DATA:
        return False
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = [k for k in ("grains", "triangles") if k in PLOT_DATA]
    fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4.2), squeeze=False)
    for ax, key in zip(axes[0], panels):
        for label, pts in PLOT_DATA[key].items():
            if pts:
                xs, ys = zip(*pts)
                ax.plot(xs, [y / 1000 for y in ys], "o--" if "bare" in label else "o-", label=label)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("grains" if key == "grains" else "mesh triangles")
        ax.set_ylabel("step time at np 1 (ms)")
        ax.set_title(f"cost against {key}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def reused_text(r) -> str:
    if not r["reused"]:
        return ""
    return ", reused: " + (r["reused"] if isinstance(r["reused"], str) else "made by an earlier invocation")


def machine_lines():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()
    return [f"- machine: {platform.node()}, {os.cpu_count()} cores, {cpu}",
            f"- load average at the start: {load[0]:.2f} (other work on the machine slows every run alike)",
            f"- date: {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M UTC}",
            f"- command: `{' '.join(sys.argv)}`"]


def earlier_sections(path: Path):
    """The sections of an earlier RESULTS.md, by study (``<!-- study: NAME -->`` before each),
    its run list, and the date and command it was made with: a study not run again keeps its
    section. Kept sections lose their earlier 'kept' note (it is written anew)."""
    if not path.exists():
        return {}, [], ""
    sections, current, skip_blank = {}, None, False
    text = path.read_text()
    made = re.findall(r"^- (date|command): (.*)$", text.split("<!-- study:")[0], re.M)
    for line in text.splitlines():
        m = re.match(r"^<!-- study: (\w+) -->$", line)
        if m:
            current = m.group(1)
            sections[current] = []
        elif line.startswith("*Kept from an earlier invocation"):
            skip_blank = True             # the note and its blank line are written anew
        elif current is not None and not (skip_blank and line == ""):
            sections[current].append(line)
            skip_blank = False
        else:
            skip_blank = False
    runs = [l for l in sections.pop("runs", []) if l.startswith("- ")]
    return sections, runs, ", ".join(v for _, v in made)


def main(argv=None) -> int:
    args = get_parser().parse_args(argv)
    studies = [s.strip() for s in args.only.split(",") if s.strip()]
    unknown = [s for s in studies if s not in STUDIES]
    if unknown:
        raise SystemExit(f"bench.py: unknown study {', '.join(unknown)}; known: {', '.join(STUDIES)}")
    if not LAUNCHER.exists():
        raise SystemExit(f"bench.py: {LAUNCHER} missing: run 'make build' first")
    args.work.mkdir(parents=True, exist_ok=True)
    header = ["# Benchmark results", "", "Written by `bench/bench.py` from the runs it made; "
              "re-run with `make bench`.", ""] + machine_lines() + [""]
    kept, kept_runs, kept_from = earlier_sections(args.output)
    done, commands = {}, []
    plot = args.output.with_name("growth.png")
    for study in studies:           # in the order asked for; written in the order of STUDIES
        lines, runs = globals()[f"study_{study}"](args, args.work)
        done[study] = lines + [""]
        if study in ("growth", "triangles") and growth_plot(plot):
            done["figure"] = [f"![cost against grains and triangles]({plot.name})", ""]
        listed = {line.split(":")[0] for line in commands}
        commands += [f"- {r['name']}: `{r['cmd']}` (loop {r['loop']:.2f} s, wall {r['wall']:.1f} s"
                     f"{reused_text(r)})" for r in runs if f"- {r['name']}" not in listed]
        sections = []
        for s in SECTION_ORDER:
            if s in done:
                sections += [f"<!-- study: {s} -->"] + done[s]
            elif s in kept and not (s == "figure" and ("growth" in done or "triangles" in done)):
                # a study not run this time keeps its section, saying so
                sections += [f"<!-- study: {s} -->", kept[s][0], "",
                             f"*Kept from an earlier invocation ({kept_from}); not rerun by this one.*"] + kept[s][1:]
        listed = {line.split(":")[0] for line in commands}
        old = [l for l in kept_runs if l.split(":")[0] not in listed]
        args.output.write_text("\n".join(header + sections + ["<!-- study: runs -->", "## Runs", ""]
                                         + commands + old) + "\n")
        print(f"[bench] {study} done; {args.output} updated", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
