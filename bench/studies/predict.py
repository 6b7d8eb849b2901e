"""tadd-post predict, the whole time by the DEM (--full-dem) against a short unaccelerated window
carried to the target by the kernel-state model (the default), one after the other on this
machine: sorghum to 8.5 % (the paper's six cups) and a lab's 20 g variety to 10 % in one cup
(a preset of one's own, made by tadd-post grain new in a copy of the deck). Each command is
timed whole; its runs' set-up stages and dehulling are read from their logs apart."""

from __future__ import annotations

import datetime as dt
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

from runner import ROOT, BenchError

#: the lab's variety: 20 g a cup of kernels of 34 g per thousand (588 kernels), the paper's
#: sorghum density and seed coat (its 8.3 %: 10 % is past the coat, the endosperm's slow part)
VARIETY = ("variety20", ["--tkw", "34", "--density", "1290", "--seed-coat", "0.083",
                         "--sample-mass", "20", "--source", "bench: a 20 g lab sample"])
#: the old path of the variety: the issue's x16, long enough for 10 % past its coat
VARIETY_OLD = ["--full-dem", "--speedup", "16", "--time", "1000"]


def tadd_post() -> str:
    """The command of the venv that runs this script."""
    return str(Path(sys.executable).with_name("tadd-post"))


def variety_deck(work: Path) -> Path:
    """A copy of the deck with the variety's preset in its grains/ (tadd-post grain new)."""
    decks = work / "predict_decks"
    if not (decks / "grains" / f"{VARIETY[0]}.in").is_file():
        shutil.rmtree(decks, ignore_errors=True)
        shutil.copytree(ROOT / "decks", decks, ignore=shutil.ignore_patterns("dehuller"))
        proc = subprocess.run([tadd_post(), "grain", "new", VARIETY[0], *VARIETY[1],
                               "--deck", str(decks / "in.tadd")], cwd=ROOT,
                              capture_output=True, text=True)
        if proc.returncode != 0:
            raise BenchError(f"grain new {VARIETY[0]} failed:\n{proc.stderr[-1500:]}")
    return decks / "in.tadd"


def _runs_cost(out: Path) -> tuple:
    """(set-up s, dehulling s) of the LIGGGHTS loops of every seed run of a predict folder."""
    from tadd_post import predict
    from tadd_post.runs import Run
    setup = dehull = 0.0
    for seed in sorted(out.glob("seed*")):
        r = Run(seed)
        c = predict.run_cost(r)
        setup += c["wall_setup_s"]
        dehull += c["wall_per_sim_s"] * r.info.retention
    return setup, dehull


def timed_predict(name: str, work: Path, argv: list, reuse: bool) -> dict:
    """One predict command, timed whole; its answer (answers.csv) and its runs' cost. With
    ``reuse``, a stored timing of the same command line is given back, its date said."""
    out = work / name
    cmd = ["tadd-post", "predict", *argv, "--out", str(out.relative_to(ROOT))
           if out.is_relative_to(ROOT) else str(out)]
    store = out / "timing.json"
    if reuse and store.is_file():
        r = json.loads(store.read_text())
        if r.get("cmd") == " ".join(cmd):
            r["reused"] = r["made"] + (f" at commit {r['commit']}" if r.get("commit") else "") \
                + (f"; {r['note']}" if r.get("note") else "")
            return r
    shutil.rmtree(out, ignore_errors=True)
    from results import commit
    made_at = commit()
    load0 = os.getloadavg()[0]
    print(f"[bench] {name}: {' '.join(cmd)}", flush=True)
    t0 = time.monotonic()
    proc = subprocess.run([tadd_post(), *cmd[1:]], cwd=ROOT, capture_output=True, text=True,
                          errors="replace")
    wall = time.monotonic() - t0
    if proc.returncode != 0:
        raise BenchError(f"{name}: predict failed:\n{proc.stderr[-1500:]}")
    (out / "predict.log").write_text(proc.stdout)
    first = pd.read_csv(out / "answers.csv").iloc[0]
    setup, dehull = _runs_cost(out)
    r = {"name": name, "cmd": " ".join(cmd), "wall": wall, "setup": setup, "dehull": dehull,
         "loop": setup + dehull, "t_s": float(first["t_s"]),
         "half_width": float(first["half_width_95_s"]), "reached": bool(first["reached"]),
         "np": int(argv[argv.index("--np") + 1]) if "--np" in argv else 1,
         "load": [load0, os.getloadavg()[0]],
         "made": f"{dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M UTC}", "commit": made_at,
         "reused": False}
    store.write_text(json.dumps(r, indent=1))
    return r


def _fmt(s: float) -> str:
    return f"{s / 60:.1f} min" if s >= 120 else f"{s:.0f} s"


def _answer(r: dict) -> str:
    if not r["reached"]:
        return "not reached"
    h = r["half_width"]
    return f"{r['t_s']:.4g} s" + (f" +- {h:.3g}" if math.isfinite(h) else "")


def run(args, work):
    deck = variety_deck(work)
    rel = deck.relative_to(ROOT) if deck.is_relative_to(ROOT) else deck
    cases = [
        ("sorghum to 8.5 %, 6 cups", [
            ("predict_sorghum_full", "whole DEM, x4, 2 seeds", ["sorghum", "--target", "8.5",
                                                              "--full-dem", "--np", "1"]),
            ("predict_sorghum_window_np1", "window 10 s + model, 1 seed",
             ["sorghum", "--target", "8.5", "--np", "1"]),
            ("predict_sorghum_window_np2", "window 10 s + model, 1 seed",
             ["sorghum", "--target", "8.5", "--np", "2"])]),
        (f"{VARIETY[0]} (20 g, 588 kernels) to 10 %, one cup", [
            ("predict_variety_full", "whole DEM, x16, 1 seed",
             [VARIETY[0], "--deck", str(rel), "--cups", "1", "--target", "10", "--seeds", "1",
              *VARIETY_OLD, "--np", "1"]),
            ("predict_variety_window", "window 10 s + model, 1 seed",
             [VARIETY[0], "--deck", str(rel), "--cups", "1", "--target", "10", "--np", "1"])])]
    runs, rows = [], []
    for case, paths in cases:
        done = [(label, timed_predict(name, work, argv, args.reuse)) for name, label, argv in paths]
        runs += [r for _, r in done]
        old = done[0][1]
        for label, r in done:
            inside = "-" if r is old or not (r["reached"] and old["reached"]) else \
                ("yes" if abs(r["t_s"] - old["t_s"]) <= old["half_width"] else "NO")
            rows.append(f"| {case} | {label} | {r['np']} | {_fmt(r['wall'])} | "
                        f"{_fmt(r['setup'])} | {_fmt(r['dehull'])} | "
                        f"{_fmt(max(r['wall'] - r['loop'], 0.0))} | {_answer(r)} | {inside} | "
                        f"{old['wall'] / r['wall']:.1f} | {r['load'][0]:.1f}, {r['load'][1]:.1f} |")
    lines = ["## Predict: the whole DEM against a window and the kernel-state model",
             "",
             "`tadd-post predict` as a user runs it, each command timed whole, one after the "
             "other on this machine (`bench/studies/predict.py`): `--full-dem` simulates the "
             "whole time (sorghum: 300 s at wear_speedup 4, 2 seeds of 6 cups; the variety: "
             "1000 s at 16, one seed of one cup); the default runs a 10 s unaccelerated window "
             "of dehulling (grain dumps every 0.1 s, one seed) and carries it to the target by "
             "the kernel-state model (docs/kernel_state.md). Set-up: the LIGGGHTS loops before "
             "the dehulling (generation, consolidation, spin-up); dehulling: its loops; the "
             "rest: starting LIGGGHTS, reading the dumps and, for the window, the model's fit, "
             "Monte Carlo and bootstrap. \"inside\": the window's time within the 95 % interval "
             "of the whole DEM's. The variety's preset: `tadd-post grain new "
             f"{VARIETY[0]} {' '.join(VARIETY[1][:-2])}` in a copy of the deck.",
             "",
             "| case | path | np | wall | set-up | dehulling | the rest | time to target | "
             "inside | whole DEM's wall / this | load average before, after |",
             "|---|---|---|---|---|---|---|---|---|---|---|"] + rows
    return lines, runs
