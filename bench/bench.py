"""Benchmarks of the TADD simulator: what abrasion costs, how far one machine goes.

Runs decks/in.tadd in several variants side by side on this machine and writes
bench/RESULTS.md from the run itself (machine, commands, raw times, ratios). Not a test:
nothing here asserts a time.

    build/venv/bin/python bench/bench.py                 # the quick study (about 30 min)
    build/venv/bin/python bench/bench.py --retention 10 --repeat 3 --only overhead,stiffness

Each figure is a ratio of runs made in this one invocation. Step times are LIGGGHTS's own
"Loop time" of the dehulling run divided by its steps, so the set-up stages do not count.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAUNCHER = ROOT / "build" / "liggghts-abrasion"
STUDIES = ("overhead", "parallel", "acceleration", "stiffness")

LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


class BenchError(RuntimeError):
    pass


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="bench.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--retention", type=float, default=5.0,
                   help="dehulling time of each timed run, s (default 5)")
    p.add_argument("--repeat", type=int, default=2,
                   help="repeats of each variant, interleaved; the fastest counts (default 2)")
    p.add_argument("--only", default=",".join(STUDIES),
                   help=f"comma-separated studies to run, of {', '.join(STUDIES)}")
    p.add_argument("--acceleration-time", type=float, default=16.0,
                   help="retention of the scale-1 run of the wear-acceleration study, s (the "
                        "paper's is 240; default 16 keeps the study short)")
    p.add_argument("--work", type=Path, default=ROOT / "runs" / "bench",
                   help="folder for the runs' output (default runs/bench)")
    p.add_argument("--output", type=Path, default=ROOT / "bench" / "RESULTS.md")
    return p


def run_deck(name: str, work: Path, np: int = 1, **variables) -> dict:
    """Run decks/in.tadd once; return its dehulling loop time, steps, atoms and wall time."""
    out = work / name
    cmd = [str(LAUNCHER), "-in", "decks/in.tadd", "-log", "none", "-echo", "none",
           "-var", "out", str(out), "-var", "dump_every", "0"]
    for key, value in variables.items():
        cmd += ["-var", key, str(value)]
    if np > 1:
        cmd = ["mpirun", "--allow-run-as-root", "-np", str(np)] + cmd
    print(f"[bench] {name}: {' '.join(cmd[-2 * len(variables):])} (np {np})", flush=True)
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, errors="replace")
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise BenchError(f"{name} failed (exit {proc.returncode}):\n{proc.stdout[-2000:]}")
    log = (out / "log.liggghts").read_text(errors="replace")
    retention = float(variables.get("retention", 60))
    dtime = float(variables.get("dt", 1e-5))
    steps_wanted = round(retention / dtime)
    loops = [m for m in (LOOP.match(l) for l in log.splitlines()) if m]
    dehull = [m for m in loops if int(m.group(3)) == steps_wanted]
    if not dehull:
        raise BenchError(f"{name}: no dehulling run of {steps_wanted} steps in {out}/log.liggghts")
    m = dehull[-1]
    result = {"name": name, "np": np, "loop": float(m.group(1)), "steps": int(m.group(3)),
              "atoms": int(m.group(4)), "wall": wall, "cmd": " ".join(cmd), "out": out}
    result["step_us"] = 1e6 * result["loop"] / result["steps"]
    result["s_per_sim_s"] = result["loop"] / retention
    removal = out / "removal.txt"
    if removal.exists():
        rows = [l.split() for l in removal.read_text().splitlines() if l.strip() and not l.startswith("#")]
        result["pct_sorghum"] = float(rows[-1][-2])
        result["pct_millet"] = float(rows[-1][-1])
    return result


def fastest(runs):
    return min(runs, key=lambda r: r["loop"])


def study_overhead(args, work):
    variants = [("bare", {"abrasion": 0}), ("walls_only", {"wear_pair": "no"}), ("full", {})]
    runs = {name: [] for name, _ in variants}
    for rep in range(args.repeat):
        for name, extra in variants:
            runs[name].append(run_deck(f"overhead_{name}_{rep}", work, retention=args.retention, **extra))
    best = {name: fastest(r) for name, r in runs.items()}
    base = best["bare"]["step_us"]
    lines = ["## Overhead of fix abrasive/wear",
             "",
             f"The default 6-cup deck (3 sorghum, 3 millet, {best['full']['atoms']} grains), np 1, "
             f"{args.retention:g} s of dehulling at 1500 rpm; fastest of {args.repeat} interleaved runs. "
             "`bare` is `-var abrasion 0`: no fix, no stored contacts (LIGGGHTS alone); `walls_only` "
             "is `-var wear_pair no`. Target: full / bare <= 1.05.",
             "",
             "| variant | step time (us) | all runs (us) | ratio to bare |",
             "|---|---|---|---|"]
    for name, _ in variants:
        allr = ", ".join(f"{r['step_us']:.1f}" for r in runs[name])
        lines.append(f"| {name} | {best[name]['step_us']:.1f} | {allr} | {best[name]['step_us'] / base:.3f} |")
    return lines, [r for rs in runs.values() for r in rs]


def study_parallel(args, work):
    runs = {1: [], 2: []}
    for rep in range(args.repeat):
        for np in (1, 2):
            runs[np].append(run_deck(f"parallel_np{np}_{rep}", work, np=np, retention=args.retention))
    b1, b2 = fastest(runs[1]), fastest(runs[2])
    lines = ["## One machine: np 1 against np 2",
             "",
             f"The default deck, {args.retention:g} s of dehulling; fastest of {args.repeat}. "
             "Wall seconds per simulated second of dehulling, and what the paper's whole "
             "experiment (240 s retention) would take at that rate (an extrapolation, marked so).",
             "",
             "| np | step time (us) | s per simulated s | 240 s retention (extrapolated, min) |",
             "|---|---|---|---|"]
    for np, b in ((1, b1), (2, b2)):
        lines.append(f"| {np} | {b['step_us']:.1f} | {b['s_per_sim_s']:.2f} | {240 * b['s_per_sim_s'] / 60:.1f} |")
    lines += ["", f"Speed-up np 2 / np 1: {b1['loop'] / b2['loop']:.2f} (target >= 1.7)."]
    return lines, runs[1] + runs[2]


def study_acceleration(args, work):
    t1 = args.acceleration_time
    runs = []
    for s in (1, 4, 16):
        runs.append((s, run_deck(f"acceleration_s{s}", work, retention=t1 / s, wear_scale=s,
                                 output_every=t1 / s / 4)))
    base = runs[0][1]
    lines = ["## Wear acceleration",
             "",
             f"`-var wear_scale s -var retention {t1:g}/s`: the same removal in 1/s of the time, if "
             "the flow does not care how fast the grains shrink. % removed at the end against s = 1.",
             "",
             "| s | retention (s) | sorghum % | millet % | diff sorghum (pp) | diff millet (pp) | wall time (s) | time saved |",
             "|---|---|---|---|---|---|---|---|"]
    for s, r in runs:
        lines.append(f"| {s} | {t1 / s:g} | {r['pct_sorghum']:.4f} | {r['pct_millet']:.4f} | "
                     f"{r['pct_sorghum'] - base['pct_sorghum']:+.4f} | {r['pct_millet'] - base['pct_millet']:+.4f} | "
                     f"{r['wall']:.0f} | {base['wall'] / r['wall']:.1f}x |")
    ok = [s for s, r in runs if abs(r['pct_sorghum'] - base['pct_sorghum']) <= 0.2
          and abs(r['pct_millet'] - base['pct_millet']) <= 0.2]
    lines += ["", f"Within 0.2 percentage points of s = 1 up to s = {max(ok)} (at {t1:g} s; the "
              "answer at the paper's 240 s needs `--acceleration-time 240`)."]
    return lines, [r for _, r in runs]


def study_stiffness(args, work):
    t = min(args.retention, 1.0)
    soft = run_deck("stiffness_soft", work, retention=t)
    true = run_deck("stiffness_true", work, retention=t, youngs=2.6e9, dt=1e-6)
    lines = ["## True stiffness",
             "",
             f"E = 2.6 GPa (G = 1 GPa, nu = 0.3) needs dt = 1e-6 s; the default is E = 2e7 Pa at "
             f"dt = 1e-5 s. {t:g} s of dehulling, np 1.",
             "",
             "| run | dt (s) | step time (us) | s per simulated s | sorghum % | millet % |",
             "|---|---|---|---|---|---|"]
    for label, r, d in (("soft (default)", soft, 1e-5), ("true stiffness", true, 1e-6)):
        lines.append(f"| {label} | {d:g} | {r['step_us']:.1f} | {r['s_per_sim_s']:.1f} | "
                     f"{r['pct_sorghum']:.4f} | {r['pct_millet']:.4f} |")
    lines += ["", f"Cost of the true stiffness: {true['s_per_sim_s'] / soft['s_per_sim_s']:.1f}x the "
              "wall time per simulated second."]
    return lines, [soft, true]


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
    sections, commands = [], []
    for study in studies:
        lines, runs = globals()[f"study_{study}"](args, args.work)
        sections += lines + [""]
        commands += [f"- {r['name']}: `{r['cmd']}` (loop {r['loop']:.2f} s, wall {r['wall']:.1f} s)" for r in runs]
        args.output.write_text("\n".join(header + sections + ["## Runs", ""] + commands) + "\n")
        print(f"[bench] {study} done; {args.output} updated", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
