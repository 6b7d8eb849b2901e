"""The flow study's plots (the counts' settling, the factors, the speed series, the beds seen
from the side) and the tables of validation/flow/README.md (the summary, against the paper)."""

from __future__ import annotations

from pathlib import Path
from typing import List

import numpy as np
import pandas as pd

from flow_cases import CUPS, GRAINS, PAPER, STEADY_FROM, Case, StudyError, cases, run_dir
from flow_measure import flow_table
from tadd_post.readers import read_dump, read_key_values
from tadd_post.runs import grain_cups

def plot_steady(runs: Path, path: Path) -> None:
    import matplotlib.pyplot as plt
    case = next(c for c in cases() if c.factor == "steady")
    out = run_dir(case, 1, runs)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5), sharey=True)
    for ax, (cup, grain) in zip(axes, CUPS.items()):
        t = flow_table(out, cup)
        for m in ("overlap", "within_0.1mm", "within_0.2mm", "touched_10ms"):
            ax.plot(t["t"], t[m], label=m)
        ax.axhline(PAPER[grain][1500], color="k", ls="--", lw=1, label="paper, 1500 rpm")
        ax.axvline(STEADY_FROM, color="grey", ls=":", lw=1)
        ax.set(title=f"{grain} ({GRAINS[grain]} grains), baseline settings",
               xlabel="dehulling time (s; spin-up ends at 0)")
    axes[0].set_ylabel("grains on the disk (0.1 s means)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_factors(summary: pd.DataFrame, path: Path, measures: List[str], title: str) -> None:
    import matplotlib.pyplot as plt
    one = summary[~summary["factor"].isin(["steady", "chosen", "deck_rpm"])]
    factors = list(dict.fromkeys(one["factor"]))
    base = one[one["factor"] == "baseline"]
    fig, axes = plt.subplots(len(measures), 1, figsize=(12, 2.6 * len(measures)), squeeze=False)
    labels = [f"{r.factor} {r.level}" for r in one[one["grain"] == "sorghum"].itertuples()]
    x = np.arange(len(labels))
    for ax, m in zip(axes[:, 0], measures):
        for dx, grain, color in ((-0.15, "sorghum", "tab:orange"), (0.15, "millet", "tab:blue")):
            d = one[one["grain"] == grain]
            ax.errorbar(x + dx, d[m], yerr=d[m + "_sd"], fmt="o", color=color, label=grain, ms=4)
            ax.axhline(float(base[base["grain"] == grain][m].iloc[0]), color=color, lw=0.8, ls=":")
            if m in ("overlap", "within_0.1mm", "within_0.2mm", "touched_10ms"):
                ax.axhline(PAPER[grain][1500], color=color, lw=1.2, ls="--")
        ax.set_ylabel(m)
        ax.set_xticks(x)
        ax.set_xticklabels(labels if m == measures[-1] else [], fontsize=7, rotation=40, ha="right")
        ax.grid(axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[0, 0].set_title(title + " (dots: mean of 3 seeds, bars: sd; dotted: baseline; "
                         "dashed: paper, 1500 rpm)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_rpm(summary: pd.DataFrame, path: Path) -> None:
    import matplotlib.pyplot as plt
    panels = [("overlap", "overlapping the disk"), ("within_0.1mm", "within 0.1 mm of the disk"),
              ("touched_10ms", "touched the disk in 10 ms"), ("rate", "removal rate (%/s)")]
    fig, axes = plt.subplots(1, len(panels), figsize=(15, 3.6))
    for grain, color in (("sorghum", "tab:orange"), ("millet", "tab:blue")):
        for factor, ls in (("chosen", "-"), ("deck_rpm", ":")):
            d = summary[(summary["factor"] == factor) & (summary["grain"] == grain)].sort_values("rpm")
            lab = f"{grain}, {'chosen' if factor == 'chosen' else 'baseline'}"
            for ax, (m, _) in zip(axes, panels):
                ax.errorbar(d["rpm"], d[m], d[m + "_sd"], ls=ls, color=color, marker="o", label=lab)
        rpms = sorted(PAPER[grain])
        for ax in axes[:-1]:
            ax.plot(rpms, [PAPER[grain][r] for r in rpms], "k--" if grain == "sorghum" else "k-.", lw=1,
                    label=f"paper, {grain}")
    for ax, (_, title) in zip(axes, panels):
        ax.set(xlabel="rpm", title=title)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_side_view(case: Case, runs: Path, path: Path) -> None:
    """The sorghum and millet beds of a case seen from the side, at rest and in motion."""
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    out = run_dir(case, 1, runs)
    rest = read_dump(out / "grains_consolidated.txt")
    dumps = sorted((out / "dump").glob("grains_*.txt"), key=lambda p: int(p.stem.split("_")[1]))
    moving = read_dump(dumps[-1])
    info = read_key_values(out / "run_info.txt", "run_info.txt")
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.2), sharex=True, sharey=True)
    for col, (cup, grain) in enumerate(CUPS.items()):
        phi = (cup - 1) * np.pi / 3
        cx, cy = 0.08 * np.cos(phi), 0.08 * np.sin(phi)
        for row, (d, what) in enumerate(((rest, "at rest (consolidated)"),
                                         (moving, f"in motion, t = {(moving['step'].iloc[0] - int(info['dehull_start_step'])) * float(info['dt']):.2f} s"))):
            g = d[grain_cups(d) == cup]
            # along the disk's direction of motion at the cup centre (counter-clockwise)
            s = -(g["x"] - cx) * np.sin(phi) + (g["y"] - cy) * np.cos(phi)
            ax = axes[row, col]
            ax.add_collection(PatchCollection(
                [Circle((si * 1e3, zi * 1e3), ri * 1e3) for si, zi, ri in zip(s, g["z"], g["radius"])],
                facecolor="tab:orange" if grain == "sorghum" else "tab:blue", edgecolor="k", lw=0.3, alpha=0.7))
            ax.axhline(0, color="k", lw=1.5)
            ax.axvline(-25, color="grey", lw=1)
            ax.axvline(25, color="grey", lw=1)
            ax.set_title(f"{grain} cup, {what}", fontsize=9)
            ax.set_aspect("equal")
    axes[0, 0].set(xlim=(-27, 27), ylim=(-1, 22))
    for ax in axes[1]:
        ax.set_xlabel("position along the disk's motion through the cup centre (mm)")
    for ax in axes[:, 0]:
        ax.set_ylabel("height above the disk (mm)")
    fig.suptitle(f"Side view (all grains of the cup projected), {case.name}, {info['rpm']} rpm, seed 1",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---- the report's tables ---------------------------------------------------------------------

def tables_markdown(summary: pd.DataFrame) -> str:
    def fmt(mean, sd, digits=1):
        return f"{mean:.{digits}f} ± {sd:.{digits}f}" if np.isfinite(sd) else f"{mean:.{digits}f}"
    lines = []
    for factor in dict.fromkeys(summary["factor"]):
        d = summary[summary["factor"] == factor]
        lines += [f"#### {factor}", "",
                  "| level | grain | rpm | overlap | within 0.1 mm | within 0.2 mm | touched in 10 ms "
                  "| speed (m/s) | spin (rad/s) | mean height (mm) | top (mm) | rate (%/s) | seeds |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for _, r in d.iterrows():
            lines.append(
                f"| {r['level']} | {r['grain']} | {r['rpm']} | {fmt(r['overlap'], r['overlap_sd'])} "
                f"| {fmt(r['within_0.1mm'], r['within_0.1mm_sd'])} | {fmt(r['within_0.2mm'], r['within_0.2mm_sd'])} "
                f"| {fmt(r['touched_10ms'], r['touched_10ms_sd'])} | {fmt(r['speed'], r['speed_sd'], 3)} "
                f"| {fmt(r['spin'], r['spin_sd'], 0)} | {fmt(r['height'] * 1e3, r['height_sd'] * 1e3)} "
                f"| {fmt(r['top'] * 1e3, r['top_sd'] * 1e3)} | {fmt(r['rate'], r['rate_sd'], 4)} | {r['seeds']} |")
        lines.append("")
    return "\n".join(lines)


COUNTS = ["overlap", "within_0.1mm", "within_0.2mm", "touched_10ms"]


def paper_table(summary: pd.DataFrame) -> pd.DataFrame:
    """Per case, each count against the paper's at the case's rpm (% difference) and the
    ratio millet / sorghum (paper: 27/22 = 1.23 at 1500 rpm)."""
    rows = []
    for (factor, level), d in summary.groupby(["factor", "level"], sort=False):
        s, m = (d[d["grain"] == g].iloc[0] for g in ("sorghum", "millet"))
        row = {"factor": factor, "level": level, "rpm": int(s["rpm"])}
        for c in COUNTS:
            row[f"{c} sorghum"] = 100 * (s[c] / PAPER["sorghum"][int(s["rpm"])] - 1)
            row[f"{c} millet"] = 100 * (m[c] / PAPER["millet"][int(m["rpm"])] - 1)
            row[f"{c} ratio"] = m[c] / s[c] if s[c] > 0 else float("nan")
        rows.append(row)
    return pd.DataFrame(rows)


def paper_markdown(table: pd.DataFrame) -> str:
    head = ("| factor | level | rpm | " + " | ".join(f"{c}: sorghum, millet (% off the paper), millet/sorghum"
                                                   for c in COUNTS) + " |")
    lines = ["#### against the paper's counts (sorghum 20/22/21, millet 25/27/26 at 1000/1500/2000 rpm; "
             "ratio 1.23 at 1500)", "", head, "|---|---|---|" + "---|" * len(COUNTS)]
    for _, r in table.iterrows():
        cells = [f"{r[c + ' sorghum']:+.0f}, {r[c + ' millet']:+.0f}, {r[c + ' ratio']:.2f}" for c in COUNTS]
        lines.append(f"| {r['factor']} | {r['level']} | {r['rpm']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


BEGIN, END = "<!-- tables: written by flow_study.py -->", "<!-- end of tables -->"


def write_tables(readme: Path, text: str) -> None:
    """Replace the block between the markers of README.md (the rest is the written report)."""
    old = readme.read_text() if readme.exists() else f"# Flow study\n\n{BEGIN}\n{END}\n"
    if BEGIN not in old or END not in old:
        raise StudyError(f"{readme}: the markers {BEGIN!r} and {END!r} are missing")
    head, rest = old.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    readme.write_text(f"{head}{BEGIN}\n\n{text}\n{END}{tail}")

