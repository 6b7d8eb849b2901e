"""Convergence of the loads of fix abrasive/wear with the softened stiffness and the sampling.

The default TADD deck (decks/in.tadd) at Young's moduli 5e6, 2e7 and 1e8 Pa, dt at the same
fraction of the Rayleigh time (dt = 3.125e-5 s sqrt(5e6 Pa / E), the deck's default at 5e6;
rounded to 1 ms over a whole number of steps: 3.125e-5, 1.5625e-5 and 6.993e-6 s),
3 seeds a modulus. Each run measures the loads twice in the same trajectory: the deck's fix
(removal, every 10 steps) and a second fix abrasive/wear with every 1 and scale 0 (it removes
nothing, so the trajectory is the deck's: the check of --check). The second fix is added to a
copy of decks/ (WORK/decks_every1: its in.tadd with the lines of `every1_lines` after the
deck's fix abrasive/wear and before its last summary), which the runs run, with -var deck_dir.

Per grain and kind of contact (disk, cup walls, cover plate, grain-grain): the loadings per
kernel per second above 1e-8 ... 1e-4 J, the median and 99th percentile of each kernel's
largest F_true and E_n, the median E_sum, and the share of the every-1 loadings that every 10
misses; then, per quantity, whether it agrees across the moduli (within 25 %, or within the
seeds' spread: twice the standard error of the difference).

    build/venv/bin/python validation/loads/convergence.py                  # runs + table + plot
    build/venv/bin/python validation/loads/convergence.py --analyse-only   # from WORK's runs
    build/venv/bin/python validation/loads/convergence.py --check          # the trajectory check
"""
from __future__ import annotations

import argparse
import itertools
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
LAUNCHER = ROOT / "build" / "liggghts-abrasion"
DT_AT_5E6 = 3.125e-5
THRESHOLDS = (1e-8, 1e-7, 1e-6, 1e-5, 1e-4)
# the second fix's array: 3 + 7 columns a kind (4 kinds with the cover plate a mesh, 3 with it a plane)
NCOLS = {"mesh": 3 + 7 * 4, "plane": 3 + 7 * 3}


#: the deck's fix abrasive/wear: from its first line to the end of its command (decks/in.tadd)
WEAR_FIX = ("fix wear all abrasive/wear", "every ${wear_every}")


def _wear_fix(text: str) -> str:
    start = text.index(WEAR_FIX[0])
    return text[start:text.index(WEAR_FIX[1], start) + len(WEAR_FIX[1])]


def every1_lines() -> tuple[str, str]:
    """The lines added to the deck copy: the second fix after the deck's, and its per-kernel
    loads and histograms before the deck's last summary."""
    block = _wear_fix((ROOT / "decks" / "in.tadd").read_text())
    for a, b in (("fix wear all", "fix wear1 all"), ("scale ${scale_run}", "scale 0"),
                 ("every ${wear_every}", "every 1")):
        if a not in block:
            raise SystemExit(f"decks/in.tadd: '{a}' not found in its fix abrasive/wear; the copy "
                             "cannot add the every-1 fix")
        block = block.replace(a, b)
    columns = {k: " ".join(f"f_wear1[{c}]" for c in range(1, n + 1)) for k, n in NCOLS.items()}
    end_lines = ("write_dump all custom ${out}/forces_final_every1.txt id type v_cup "
                 + " ".join(f"f_wear1[{c}]" for c in range(6, 14)) + "\n"
                 + f'if "${{plate_is_plane}} == 0" then "variable loads1_columns string \'{columns["mesh"]}\'" '
                 + f'else "variable loads1_columns string \'{columns["plane"]}\'"\n'
                 + "fix loads_every1 all ave/time 1 1 1 ${loads1_columns} mode vector file ${out}/forces_every1.txt\n")
    return "\n# the loads every step, removing nothing (validation/loads/convergence.py)\n" + block + "\n", end_lines


def deck_copy(work: Path) -> Path:
    """decks/ copied to WORK/decks_every1 with the second fix."""
    target = work / "decks_every1"
    shutil.rmtree(target, ignore_errors=True)
    shutil.copytree(ROOT / "decks", target)
    fix_lines, end_lines = every1_lines()
    deck = target / "in.tadd"
    text = deck.read_text()
    at = text.index(_wear_fix(text)) + len(_wear_fix(text))
    text = text[:at] + fix_lines + text[at:]
    at = text.index('print "=== Done')
    deck.write_text(text[:at] + end_lines + text[at:])
    return target


def dt_of(youngs: float) -> float:
    """dt at the same fraction of the Rayleigh time (which goes as E^-1/2), rounded to 1 ms over
    a whole number of steps: the deck samples its tables every ms (decks/in.tadd, section 8)."""
    return 1e-3 / round(1e-3 / (DT_AT_5E6 * math.sqrt(5e6 / youngs)))


def command(out: Path, youngs: float, seed: int, retention: float, deck_dir: Path | None) -> list[str]:
    deck = "decks/in.tadd" if deck_dir is None else str(deck_dir / "in.tadd")
    cmd = [str(LAUNCHER), "-in", deck, "-log", "none", "-echo", "none", "-var", "out", str(out),
           "-var", "retention", f"{retention:g}", "-var", "youngs", f"{youngs:g}", "-var", "dt", f"{dt_of(youngs):.10g}",
           "-var", "seed", str(seed), "-var", "dump_every", "0"]
    if deck_dir is not None:
        cmd += ["-var", "deck_dir", str(deck_dir)]
    return cmd


def run_all(jobs: list[tuple[Path, list[str]]], parallel: int) -> None:
    """Run the commands, `parallel` at a time, skipping folders that hold a finished run."""
    todo = [(out, cmd) for out, cmd in jobs if not (out / "forces_final.txt").exists()]
    running: list[tuple[Path, subprocess.Popen]] = []
    while todo or running:
        while todo and len(running) < parallel:
            out, cmd = todo.pop(0)
            shutil.rmtree(out, ignore_errors=True)        # the deck refuses a folder holding a run
            out.parent.mkdir(parents=True, exist_ok=True)
            print("[loads]", " ".join(cmd[1:]).replace(str(ROOT) + "/", ""), flush=True)
            log = open(str(out) + ".stdout", "w")
            running.append((out, subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)))
        for out, proc in list(running):
            if proc.poll() is not None:
                running.remove((out, proc))
                if proc.returncode != 0:
                    raise SystemExit(f"run {out} failed (exit {proc.returncode}): see {out}.stdout")
        if running:
            time.sleep(2)


def read_dump(path: Path) -> pd.DataFrame:
    lines = path.read_text().splitlines()
    at = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    names = lines[at].split()[2:]
    rows = [list(map(float, l.split())) for l in lines[at + 1:] if l.strip()]
    return pd.DataFrame(rows, columns=names)


def measure(out: Path, youngs: float, seed: int) -> pd.DataFrame:
    """The quantities of one run, tidy: youngs seed every grain kind quantity value."""
    sys.path.insert(0, str(ROOT / "postproc"))
    from tadd_post.readers import read_loads
    from tadd_post.runs import Run
    run = Run(out)
    stages = run.stages()
    seconds = (stages["end"] - stages["spinup"]) * run.info.dt      # since the fixes were defined
    cups = run.info.cups
    kernels = {g: sum(run.info.grains_per_cup[c] for c in run.info.cups_of(g)) for g in run.info.grain_types}
    rows = []
    hists = {10: run.loads(), 1: read_loads(out / "forces_every1.txt")}
    for every, df in hists.items():
        df = df[(df["step"] == df["step"].max()) & (df["quantity"] == "loading_energy_j")
                & df["cup"].isin(run.info.filled_cups)].copy()
        df["grain"] = df["cup"].map(cups)
        df["loadings"] = df["value"] * np.where(df["kind"] == "grain-grain", 2.0, 1.0)   # kernels' side
        for (grain, kind), d in df.groupby(["grain", "kind"]):
            for thr in THRESHOLDS:
                n = d.loc[d["low"] >= thr * (1 - 1e-9), "loadings"].sum()
                rows.append((every, grain, kind, f"loadings/kernel/s > {thr:g} J", n / kernels[grain] / seconds))
            rows.append((every, grain, kind, "loadings (all)", d["loadings"].sum()))
    finals = {10: (read_dump(out / "forces_final.txt"), "f_wear"), 1: (read_dump(out / "forces_final_every1.txt"), "f_wear1")}
    for every, (df, f) in finals.items():
        df["grain"] = df["v_cup"].round().astype(int).map(cups)
        for grain, d in df.dropna(subset=["grain"]).groupby("grain"):
            for col, name in ((f"{f}[7]", "F_true max"), (f"{f}[8]", "E_n max")):
                rows.append((every, grain, "all", f"median {name}", float(d[col].median())))
                rows.append((every, grain, "all", f"p99 {name}", float(d[col].quantile(0.99))))
            rows.append((every, grain, "all", "median E_sum", float(d[f"{f}[10]"].median())))
    out_df = pd.DataFrame(rows, columns=["every", "grain", "kind", "quantity", "value"])
    out_df.insert(0, "seed", seed)
    out_df.insert(0, "youngs", youngs)
    # the share of the every-1 loadings that every 10 misses
    n = out_df[out_df["quantity"] == "loadings (all)"].pivot_table(index=["grain", "kind"], columns="every", values="value")
    missed = (1.0 - n[10] / n[1]).reset_index(name="value")
    missed["quantity"] = "share of every-1 loadings every 10 misses"
    missed["every"] = 10
    missed["youngs"], missed["seed"] = youngs, seed
    return pd.concat([out_df[out_df["quantity"] != "loadings (all)"], missed[out_df.columns]], ignore_index=True)


def verdicts(data: pd.DataFrame) -> pd.DataFrame:
    """Per quantity (grain, kind, every): the mean and standard deviation over the seeds at each
    modulus, the largest ratio between moduli, and the verdict."""
    keys = ["grain", "kind", "every", "quantity"]
    stats = data.groupby(keys + ["youngs"])["value"].agg(["mean", "std", "count"]).reset_index()
    rows = []
    for key, d in stats.groupby(keys):
        d = d.sort_values("youngs")
        means, sds, counts = d["mean"].to_numpy(), d["std"].fillna(0).to_numpy(), d["count"].to_numpy()
        row = dict(zip(keys, key))
        for y, m, s in zip(d["youngs"], means, sds):
            row[f"mean {y:g}"], row[f"sd {y:g}"] = m, s
        lo, hi = np.argmin(means), np.argmax(means)
        ratio = means[hi] / means[lo] if means[lo] > 0 else (1.0 if means[hi] == 0 else math.inf)
        spread = 2.0 * math.sqrt(sds[hi] ** 2 / counts[hi] + sds[lo] ** 2 / counts[lo])
        row["max/min"] = ratio
        if means[hi] == 0.0:
            row["verdict"] = "none at any modulus"
        elif ratio <= 1.25:
            row["verdict"] = "converged (within 25 %)"
        elif means[hi] - means[lo] <= spread:
            row["verdict"] = "converged (within the seeds' spread)"
        else:
            row["verdict"] = "not converged"
        rows.append(row)
    return pd.DataFrame(rows)


def markdown(table: pd.DataFrame, args) -> str:
    """The table of the verdicts: mean +- sd over the seeds at each modulus."""
    moduli = sorted({float(c.split()[1]) for c in table.columns if c.startswith("mean ")})
    head = ["grain", "kind", "every", "quantity"] + [f"E = {y:g} Pa" for y in moduli] + ["max/min", "verdict"]
    lines = [f"Made by `build/venv/bin/python validation/loads/convergence.py --time {args.time:g} --seeds {args.seeds} "
             f"--youngs {args.youngs}`: mean +- standard deviation over the seeds; energies in J, forces in N.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, r in table.iterrows():
        cells = [r["grain"], r["kind"], str(r["every"]), r["quantity"]]
        cells += [f"{r[f'mean {y:g}']:.3g} +- {r[f'sd {y:g}']:.2g}" for y in moduli]
        cells += [f"{r['max/min']:.2f}", r["verdict"]]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot(table: pd.DataFrame, data: pd.DataFrame, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    quantities = ["median E_n max", "p99 F_true max", "median E_sum", "loadings/kernel/s > 1e-06 J"]
    fig, axes = plt.subplots(1, len(quantities), figsize=(4.2 * len(quantities), 3.6))
    for ax, q in zip(axes, quantities):
        for (grain, every), d in data[(data["quantity"] == q) & data["kind"].isin(["all", "disk"])].groupby(["grain", "every"]):
            s = d.groupby("youngs")["value"].agg(["mean", "std"])
            ax.errorbar(s.index, s["mean"], yerr=s["std"], marker="o", capsize=3, label=f"{grain}, every {every}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("softened Young's modulus (Pa)")
        ax.set_title(q + (" (disk)" if q.startswith("loadings") else ""), fontsize=9)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--youngs", default="5e6,2e7,1e8", help="softened Young's moduli, Pa (default 5e6,2e7,1e8)")
    p.add_argument("--seeds", default="1,2,3", help="replicate seeds (default 1,2,3)")
    p.add_argument("--time", type=float, default=3.0, help="dehulling time of each run, s (default 3)")
    p.add_argument("--parallel", type=int, default=2, help="runs at once, np 1 each (default 2)")
    p.add_argument("--work", type=Path, default=ROOT / "runs" / "loads_convergence", help="the runs' folder")
    p.add_argument("--out", type=Path, default=HERE, help="where the table and the plot go")
    p.add_argument("--analyse-only", action="store_true", help="only read WORK's runs")
    p.add_argument("--check", action="store_true",
                   help="run the default deck at 5e6 Pa for --time s with and without the every-1 fix and "
                        "compare removal.txt and wear_split.txt byte by byte")
    return p


def main(argv=None) -> int:
    args = get_parser().parse_args(argv)
    try:
        youngs = [float(v) for v in args.youngs.split(",")]
        seeds = [int(v) for v in args.seeds.split(",")]
    except ValueError as e:
        raise SystemExit(f"--youngs and --seeds take comma-separated numbers: {e}") from None
    if args.time <= 0:
        raise SystemExit(f"--time must be > 0 s, got {args.time}")
    args.work.mkdir(parents=True, exist_ok=True)
    copy = deck_copy(args.work)
    if args.check:
        a, b = args.work / "check_with", args.work / "check_without"
        run_all([(a, command(a, 5e6, 1, args.time, copy)), (b, command(b, 5e6, 1, args.time, None))], args.parallel)
        same = all((a / f).read_bytes() == (b / f).read_bytes() for f in ("removal.txt", "wear_split.txt"))
        print(f"removal.txt and wear_split.txt with and without the every-1 fix: {'identical' if same else 'DIFFER'}")
        return 0 if same else 1
    jobs = [(args.work / f"E{y:g}_seed{s}", command(args.work / f"E{y:g}_seed{s}", y, s, args.time, copy))
            for s, y in itertools.product(seeds, youngs)]
    if not args.analyse_only:
        run_all(jobs, args.parallel)
    data = pd.concat([measure(out, y, s) for (out, _), (s, y) in zip(jobs, itertools.product(seeds, youngs))],
                     ignore_index=True)
    args.out.mkdir(parents=True, exist_ok=True)
    data.to_csv(args.out / "convergence_runs.csv", index=False)
    table = verdicts(data)
    table.to_csv(args.out / "convergence.csv", index=False, float_format="%.4g")
    plot(table, data, args.out / "convergence.png")
    (args.out / "convergence.md").write_text(markdown(table, args))
    with pd.option_context("display.max_rows", None, "display.width", 250, "display.max_columns", None):
        print(table[["grain", "kind", "every", "quantity", "max/min", "verdict"]].to_string(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
