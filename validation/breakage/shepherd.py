"""Broken kernels at equal removal (2 %) against disk speed, as Shepherd (1981) compared them.

Reads the run folders of shepherd_runs.py (the default deck, breakage on, unaccelerated, at
1000 / 1500 / 2000 rpm, at the presets' fracture energy and at a weak sensitivity case, seed
after seed): for each finished run and grain the time at which the grain's removal (removal.txt,
the deck's pooled % removed of the grain's cups, by mass) crosses --level %, interpolated
linearly between outputs, and the broken kernels of the grain's cups at that time
(breakage.txt, interpolated the same way); then, per strength and grain, the seeds pooled, a
two-sided Fisher exact test of broken against whole kernels for each pair of speeds, Holm-
corrected over the pairs; and the same test with the seeds' spread in it: the counts divided by
Williams' dispersion of the seeds about the binomial (the kernels of one bed are not independent
draws; phi > 1 says by how much). Rows of an earlier table can be kept for runs not read again
(--keep). Writes shepherd.csv, shepherd_fisher.csv, shepherd.md (the tables of README.md) and
shepherd.png here.
Every figure is relative to the assumed strengths (data/grains/kernel_damage.csv: no breakage
measurement of sorghum or millet kernels).

    build/venv/bin/python validation/breakage/shepherd.py
    build/venv/bin/python validation/breakage/shepherd.py --runs-dir runs/shepherd --level 2
"""
from __future__ import annotations

import argparse
import itertools
import re
import sys
from pathlib import Path
from typing import List, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from scipy.stats import fisher_exact  # noqa: E402

from tadd_post.runs import Run  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
COLOURS = {"sorghum": "#b5562a", "millet": "#d9a521"}
FOLDER = re.compile(r"^(preset|E[0-9.eE+-]+)_rpm([0-9.]+)_s([0-9]+)$")


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs-dir", type=Path, default=ROOT / "runs" / "shepherd")
    p.add_argument("--level", type=float, default=2.0, help="%% removed at which to compare (default 2)")
    p.add_argument("--out", type=Path, default=HERE)
    p.add_argument("--keep", type=Path, default=None, metavar="CSV",
                   help="an earlier shepherd.csv: its rows of runs (strength, rpm, seed) that "
                        "--runs-dir does not hold are kept in the tables (not in the plot's "
                        "bottom panel, which needs the run's series)")
    p.add_argument("--keep-commit", default=None,
                   help="the deck commit of --keep's rows where they name none")
    p.add_argument("--unfinished", action="store_true",
                   help="a progress check: read runs still going as far as they are (their "
                        "tables are not this folder's results)")
    return p


# --- the arithmetic (tests/validation/test_breakage_gate.py) ------------------------------

def crossing_time(t: Sequence[float], y: Sequence[float], level: float) -> float:
    """The first time a rising series y(t) reaches `level`, linear between samples; NaN if it
    never does (a run too short for the grain to reach the removal)."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if len(t) != len(y) or len(t) == 0:
        raise ValueError(f"crossing_time: {len(t)} times for {len(y)} values")
    above = np.nonzero(y >= level)[0]
    if len(above) == 0:
        return float("nan")
    i = int(above[0])
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1]))


def fisher_two_sided(broken_a: int, kernels_a: int, broken_b: int, kernels_b: int) -> float:
    """Two-sided Fisher exact p of broken against whole kernels in two cells."""
    for b, n in ((broken_a, kernels_a), (broken_b, kernels_b)):
        if not 0 <= b <= n:
            raise ValueError(f"fisher_two_sided: {b} broken of {n} kernels")
    table = [[broken_a, kernels_a - broken_a], [broken_b, kernels_b - broken_b]]
    return float(fisher_exact(table, alternative="two-sided")[1])


def dispersion(broken: Sequence[Sequence[int]], kernels: Sequence[Sequence[int]]) -> float:
    """Williams' dispersion of seeds about the binomial, pooled over cells: per cell (its seeds'
    broken counts and kernels) Pearson's X^2 = sum (b_i - n_i p)^2 / (n_i p (1 - p)) with p the
    cell's pooled share, on (seeds - 1) degrees of freedom; phi = sum X^2 / sum dof. phi near 1:
    the seeds differ as independent kernels would; phi > 1: the kernels of one bed move together.
    NaN when no cell has two seeds and a share strictly between 0 and 1."""
    chi2, dof = 0.0, 0
    for b, n in zip(broken, kernels):
        b, n = np.asarray(b, dtype=float), np.asarray(n, dtype=float)
        if len(b) < 2 or n.sum() <= 0:
            continue
        share = b.sum() / n.sum()
        if not 0.0 < share < 1.0:
            continue
        chi2 += float(((b - n * share) ** 2 / (n * share * (1.0 - share))).sum())
        dof += len(b) - 1
    return chi2 / dof if dof else float("nan")


def fisher_dispersed(broken_a: int, kernels_a: int, broken_b: int, kernels_b: int,
                     phi: float) -> float:
    """Fisher's two-sided p on the counts divided by the dispersion phi (the design effect: a
    bed of n kernels holds n / phi independent ones), rounded; phi at most 1 or unknown leaves
    the counts as they are."""
    if np.isfinite(phi) and phi > 1.0:
        scale = 1.0 / phi
        na, nb = max(1, round(kernels_a * scale)), max(1, round(kernels_b * scale))
        return fisher_two_sided(min(na, round(broken_a * scale)), na,
                                min(nb, round(broken_b * scale)), nb)
    return fisher_two_sided(broken_a, kernels_a, broken_b, kernels_b)


def holm(p_values: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values, in the order given: the k-th smallest of m times
    (m - k + 1), kept from falling below the one before it, at most 1."""
    p = np.asarray(p_values, dtype=float)
    order = np.argsort(p, kind="stable")
    m = len(p)
    adjusted = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        adjusted[i] = running
    return adjusted


def wilson(broken: np.ndarray, kernels: np.ndarray, z: float = 1.959964) -> tuple:
    """Wilson's score interval of a binomial share (95 % by default): sound at 0 broken too."""
    k, n = np.asarray(broken, dtype=float), np.asarray(kernels, dtype=float)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


# --- the runs -------------------------------------------------------------------------------

def finished_runs(runs_dir: Path, unfinished: bool = False) -> List[tuple]:
    """(strength label, median J/kg or 0 for the presets', rpm, seed, Run) of every finished run
    folder; unfinished ones are left out (listed on screen)."""
    if not runs_dir.is_dir():
        raise SystemExit(f"shepherd: no run folder {runs_dir}: make the runs with shepherd_runs.py")
    out = []
    for d in sorted(runs_dir.iterdir()):
        m = FOLDER.match(d.name)
        if not d.is_dir() or not m:
            continue
        run = Run(d)
        if run.unfinished_stages() and not unfinished:
            print(f"shepherd: {d.name} has not finished: left out", flush=True)
            continue
        energy = 0.0 if m.group(1) == "preset" else float(m.group(1)[1:])
        out.append((m.group(1), energy, float(m.group(2)), int(m.group(3)), run))
    if not out:
        raise SystemExit(f"shepherd: no finished run in {runs_dir}")
    return out


def at_level(run: Run, level: float) -> pd.DataFrame:
    """Per grain: the time its pooled removal crosses `level` % and, at that time, its broken
    kernels (interpolated between outputs, and rounded for the test), its kernels, its fines."""
    removal = run.removal_pooled()
    b = run.breakage()
    kernels = pd.Series(run.info.grains_per_cup)
    rows = []
    for grain, r in removal.groupby("grain"):
        t_cross = crossing_time(r["t_s"], r["pct_removed"], level)
        g = b[b["grain"] == grain].groupby("t_s", as_index=False).agg(
            broken=("broken", "sum"), fines_kg=("fines_kg", "sum"))
        n = int(kernels[[int(c) for c in b.loc[b["grain"] == grain, "cup"].unique()]].sum())
        broken = float(np.interp(t_cross, g["t_s"], g["broken"])) if np.isfinite(t_cross) else np.nan
        rows.append({"grain": grain, "t_cross_s": t_cross, "kernels": n,
                     "broken_interp": broken,
                     "broken": int(round(broken)) if np.isfinite(broken) else -1,
                     "broken_pct": 100.0 * broken / n if np.isfinite(broken) else np.nan,
                     "removal_max_pct": float(r["pct_removed"].max()), "t_end_s": float(r["t_s"].max())})
    return pd.DataFrame(rows)


def run_commit(run: Run) -> str:
    """The short commit of the deck a run ran (provenance.txt), '-dirty' if uncommitted changes."""
    prov = run.provenance()
    if prov is None or not re.fullmatch(r"[0-9a-f]{7,40}", prov.commit):
        return "unknown"
    return prov.commit[:7] + ("-dirty" if prov.dirty == "yes" else "")


def kept_rows(path: Path, cells: pd.DataFrame, commit: Optional[str]) -> pd.DataFrame:
    """The rows of an earlier shepherd.csv whose run (strength, rpm, seed) is not in `cells`."""
    earlier = pd.read_csv(path)
    missing = [c for c in cells.columns if c not in earlier.columns and c != "deck_commit"]
    if missing:
        raise SystemExit(f"shepherd: --keep {path}: no column {missing[0]!r}")
    if "deck_commit" not in earlier.columns:
        if not commit:
            raise SystemExit(f"shepherd: --keep {path} names no deck_commit: give --keep-commit")
        earlier["deck_commit"] = commit
    key = ["fracture_energy_j_kg", "rpm", "seed"]
    have = set(map(tuple, cells[key].to_numpy().tolist()))
    keep = earlier[[tuple(k) not in have for k in earlier[key].to_numpy().tolist()]]
    return keep[cells.columns]


def cell_table(runs: List[tuple], level: float) -> pd.DataFrame:
    frames = []
    for label, energy, rpm, seed, run in runs:
        t = at_level(run, level)
        t.insert(0, "deck_commit", run_commit(run))
        t.insert(0, "seed", seed)
        t.insert(0, "rpm", rpm)
        t.insert(0, "fracture_energy_j_kg", energy)
        t.insert(0, "strength", "presets' (242 J/kg)" if energy == 0 else f"{energy:g} J/kg")
        frames.append(t)
    return pd.concat(frames, ignore_index=True)


def fisher_table(cells: pd.DataFrame) -> pd.DataFrame:
    """Per strength and grain, the seeds that reached the level pooled: each pair of speeds'
    broken and kernels, the two-sided Fisher p and Holm's over the pairs of that grain and
    strength."""
    reached = cells[cells["broken"] >= 0]
    pooled = reached.groupby(["strength", "grain", "rpm"], as_index=False).agg(
        seeds=("seed", "nunique"), broken=("broken", "sum"), kernels=("kernels", "sum"))
    rows = []
    for (strength, grain), g in pooled.groupby(["strength", "grain"]):
        g = g.set_index("rpm")
        family = []
        for a, b in itertools.combinations(sorted(g.index), 2):
            family.append({"strength": strength, "grain": grain, "rpm_a": a, "rpm_b": b,
                           "seeds_a": int(g.at[a, "seeds"]), "seeds_b": int(g.at[b, "seeds"]),
                           "broken_a": int(g.at[a, "broken"]), "kernels_a": int(g.at[a, "kernels"]),
                           "broken_b": int(g.at[b, "broken"]), "kernels_b": int(g.at[b, "kernels"])})
            f = family[-1]
            f["broken_pct_a"] = 100.0 * f["broken_a"] / f["kernels_a"]
            f["broken_pct_b"] = 100.0 * f["broken_b"] / f["kernels_b"]
            f["p_fisher"] = fisher_two_sided(f["broken_a"], f["kernels_a"], f["broken_b"], f["kernels_b"])
        if family:
            for f, adj in zip(family, holm([f["p_fisher"] for f in family])):
                f["p_holm"] = float(adj)
            cell = reached[(reached["strength"] == strength) & (reached["grain"] == grain)]
            by_rpm = [c for _, c in cell.groupby("rpm")]
            phi = dispersion([c["broken"].tolist() for c in by_rpm],
                             [c["kernels"].tolist() for c in by_rpm])
            for f in family:
                f["dispersion"] = phi
                f["p_dispersed"] = fisher_dispersed(f["broken_a"], f["kernels_a"], f["broken_b"],
                                                    f["kernels_b"], phi)
            for f, adj in zip(family, holm([f["p_dispersed"] for f in family])):
                f["p_holm_dispersed"] = float(adj)
            rows.extend(family)
    return pd.DataFrame(rows)


def plot(cells: pd.DataFrame, runs: List[tuple], level: float, path: Path) -> None:
    strengths = sorted(cells["strength"].unique())
    fig, axes = plt.subplots(2, len(strengths), figsize=(5.5 * len(strengths), 8), squeeze=False)
    styles = {1000.0: ":", 1500.0: "--", 2000.0: "-"}
    for j, strength in enumerate(strengths):
        ax = axes[0, j]
        c = cells[(cells["strength"] == strength) & (cells["broken"] >= 0)]
        for grain, g in c.groupby("grain"):
            pooled = g.groupby("rpm").agg(broken=("broken", "sum"), kernels=("kernels", "sum"))
            p = pooled["broken"] / pooled["kernels"]
            low, high = wilson(pooled["broken"].to_numpy(), pooled["kernels"].to_numpy())
            err = [np.clip(100 * (p - low), 0, None), np.clip(100 * (high - p), 0, None)]
            ax.errorbar(pooled.index, 100 * p, yerr=err, fmt="o-", capsize=3, color=COLOURS.get(grain),
                        label=f"{grain} (seeds pooled, Wilson 95 %)")
            ax.plot(g["rpm"], g["broken_pct"], "x", color=COLOURS.get(grain), alpha=0.6)
        ax.set_xlabel("disk speed (rpm)")
        ax.set_ylabel(f"broken kernels at {level:g} % removed (%)")
        ax.set_title(f"median fracture energy {strength}")
        ax.legend(fontsize=7)
        ax = axes[1, j]
        for label, energy, rpm, seed, run in runs:
            name = "presets' (242 J/kg)" if energy == 0 else f"{energy:g} J/kg"
            if name != strength:
                continue
            removal = run.removal_pooled()
            b = run.breakage()
            n = pd.Series(run.info.grains_per_cup)
            for grain, r in removal.groupby("grain"):
                g = b[b["grain"] == grain].groupby("t_s")["broken"].sum()
                total = n[[int(k) for k in b.loc[b["grain"] == grain, "cup"].unique()]].sum()
                pct = np.interp(r["t_s"], g.index, g.to_numpy()) * 100.0 / total
                ax.plot(r["pct_removed"], pct, styles.get(rpm, "-."), color=COLOURS.get(grain),
                        lw=0.9, label=f"{grain} {rpm:g} rpm s{seed}")
        ax.axvline(level, color="0.5", lw=0.8)
        ax.set_xlabel("material removed (% of the grain's mass)")
        ax.set_ylabel("broken kernels (%)")
        ax.legend(fontsize=6, ncol=2)
    fig.suptitle("Broken kernels at equal removal against disk speed,\nrelative to the assumed "
                 "kernel strengths\n(no breakage measurement of sorghum or millet)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _p(value: float) -> str:
    return f"{value:.2g}" if np.isfinite(value) else "n/a"


def markdown(cells: pd.DataFrame, fisher: pd.DataFrame, level: float) -> str:
    """The two tables of README.md: per strength, grain and speed the seeds pooled; per pair of
    speeds Fisher's and Holm's p."""
    reached = cells[cells["broken"] >= 0]
    lines = [f"| median fracture energy | grain | rpm | seeds | time to {level:g} % (s) | broken / kernels | % broken (Wilson 95 %) | seeds' sd (points) |",
             "|---|---|---|---|---|---|---|---|"]
    for (strength, grain, rpm), g in reached.groupby(["strength", "grain", "rpm"]):
        b, n = int(g["broken"].sum()), int(g["kernels"].sum())
        low, high = wilson(np.array([b]), np.array([n]))
        times = "/".join(f"{t:.1f}" for t in g["t_cross_s"])
        sd = f"{g['broken_pct'].std(ddof=1):.1f}" if len(g) > 1 else "-"
        lines.append(f"| {strength} | {grain} | {rpm:g} | {len(g)} | {times} | {b} / {n} | "
                     f"{100 * b / n:.1f} ({100 * low[0]:.1f}-{100 * high[0]:.1f}) | {sd} |")
    lines += ["", "| median fracture energy | grain | speeds (rpm) | % broken | Fisher p | Holm p "
              "| seeds' dispersion | Holm p, dispersed |", "|---|---|---|---|---|---|---|---|"]
    for _, f in fisher.iterrows():
        lines.append(f"| {f['strength']} | {f['grain']} | {f['rpm_a']:g} / {f['rpm_b']:g} | "
                     f"{f['broken_pct_a']:.1f} / {f['broken_pct_b']:.1f} | {f['p_fisher']:.2g} | "
                     f"{f['p_holm']:.2g} | {_p(f['dispersion'])} | {_p(f['p_holm_dispersed'])} |")
    return "\n".join(lines) + "\n"


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = get_parser().parse_args(argv)
    if not args.level > 0:
        raise SystemExit(f"shepherd: --level must be > 0 %, got {args.level:g}")
    runs = finished_runs(args.runs_dir, args.unfinished)
    cells = cell_table(runs, args.level)
    if args.keep is not None:
        kept = kept_rows(args.keep, cells, args.keep_commit)
        print(f"shepherd: {len(kept)} rows kept from {args.keep}", flush=True)
        cells = pd.concat([cells, kept], ignore_index=True).sort_values(
            ["fracture_energy_j_kg", "rpm", "seed", "grain"], ignore_index=True)
    fisher = fisher_table(cells)
    args.out.mkdir(parents=True, exist_ok=True)
    cells.to_csv(args.out / "shepherd.csv", index=False, float_format="%.6g")
    fisher.to_csv(args.out / "shepherd_fisher.csv", index=False, float_format="%.4g")
    plot(cells, runs, args.level, args.out / "shepherd.png")
    (args.out / "shepherd.md").write_text(markdown(cells, fisher, args.level))
    short = cells[cells["broken"] < 0]
    for _, r in short.iterrows():
        print(f"shepherd: {r['strength']} {r['rpm']:g} rpm seed {r['seed']}: {r['grain']} reached "
              f"only {r['removal_max_pct']:.3g} % in {r['t_end_s']:g} s: left out of the test")
    print(cells.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    if not fisher.empty:
        print(fisher.to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
