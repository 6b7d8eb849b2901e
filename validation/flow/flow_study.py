"""Flow study of the TADD deck: what sets the number of grains on the disk and the bed's motion.

Runs decks/in.tadd on a reduced mill (one sorghum cup, cup 1, and one millet cup, cup 4),
one factor at a time against the baseline, three replicate seeds per level, then the chosen
settings at 1000, 1500 and 2000 rpm; reads each run's disk_cup<k>.txt and removal.txt, and
writes results.csv (one row per run and cup), summary.csv (mean and spread over the seeds),
the PNG plots and the tables block of README.md.

    build/venv/bin/python validation/flow/flow_study.py            # run what is missing, report
    build/venv/bin/python validation/flow/flow_study.py --report   # report from finished runs
    build/venv/bin/python validation/flow/flow_study.py --only rolling_mu,baseline

Runs go to runs/flow/<case>/seed<N> (never committed), two np 1 processes at a time; a
finished run (its stages.txt ends with "end") is not run again. About 25 s of wall time per
run on this project's 2-core machine; the whole study (about 90 runs) about 20 minutes.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT / "postproc"))
from tadd_post.errors import TaddPostError  # noqa: E402
from tadd_post.readers import read_ave_time, read_dump, read_key_values  # noqa: E402
from tadd_post.runs import grain_cups  # noqa: E402

LAUNCHER = ROOT / "build" / "liggghts-abrasion"
#: the reduced mill: sorghum in cup 1, millet in cup 4, the other cups empty
REDUCED = {"cup1": "sorghum", "cup2": "empty", "cup3": "empty",
           "cup4": "millet", "cup5": "empty", "cup6": "empty"}
CUPS = {1: "sorghum", 4: "millet"}
#: the paper's mean grain-disk contacts (text under its fig. 5), per rpm
PAPER = {"sorghum": {1000: 20, 1500: 22, 2000: 21}, "millet": {1000: 25, 1500: 27, 2000: 26}}
GRAINS = {"sorghum": 63, "millet": 120}
RETENTION = 3.0      # s of dehulling per run: counts are steady 0.2 s after spin-up (steady.png)
STEADY_FROM = 0.5    # s: averages are taken over [STEADY_FROM, RETENTION]
SEEDS = (1, 2, 3)
MEASURES = ["overlap", "within_0.1mm", "within_0.2mm", "touched_10ms", "speed", "spin",
            "height", "top", "rate"]


class StudyError(TaddPostError):
    """A run of the study failed or left incomplete output."""


@dataclass
class Case:
    """One setting of the study: a factor at one level (``vars`` are the deck's -var)."""
    factor: str
    level: str
    vars: Dict[str, str] = field(default_factory=dict)
    mesh: Dict[str, str] = field(default_factory=dict)   # gmsh -setnumber overrides
    seeds: tuple = SEEDS
    retention: float = RETENTION
    output_every: float = 0.5
    dump_every: float = 0.25

    @property
    def name(self) -> str:
        return f"{self.factor}-{self.level}"


#: the baseline settings (no rolling resistance), pinned so that the baseline does not follow the deck
BEFORE = {"rolling_mu": "0", "damping_reading": "critical", "youngs": "2e7", "wall_friction": "0",
          "spinup": "0.1"}
#: the deck settings chosen by the study (README.md, "Chosen settings")
CHOSEN = {"rolling_mu": "0.1", "rolling_friction": "epsd2"}


def one(factor: str, level: str, mesh: Optional[Dict[str, str]] = None, **kw) -> Case:
    """A case of the one-factor-at-a-time part: the baseline settings but for ``kw``."""
    return Case(factor, level, dict(BEFORE, **kw), mesh=mesh or {})


def cases() -> List[Case]:
    """The baseline (no rolling resistance: ``BEFORE``), one factor at a time, the chosen
    settings and their speed series."""
    c = [one("baseline", "deck")]
    for mu in ("0.02", "0.05", "0.1", "0.15", "0.2", "0.3"):
        c.append(one("rolling_mu", mu, rolling_mu=mu))
    c.append(one("rolling_model", "epsd2-0.1", rolling_mu="0.1", rolling_friction="epsd2"))
    for reading in ("energy", "complement"):
        c.append(one("damping_reading", reading, damping_reading=reading))
    c.append(one("youngs", "5e6", youngs="5e6"))
    c.append(one("youngs", "5e7", youngs="5e7"))
    c.append(one("youngs", "1e8", youngs="1e8", dt="5e-6"))
    for gap in ("0.0002", "0.001"):
        c.append(one("cup_gap", gap, mesh={"gap": gap}, cup_gap=gap))
    for mu in ("0.15", "0.6"):
        c.append(one("wall_friction", mu, wall_friction=mu))
    for t in ("0.02", "1"):
        c.append(one("spinup", t, spinup=t))
    for h in ("0.02", "0.025"):
        c.append(one("cup_height", h, mesh={"cup_height": h}, cup_height=h))
    c.append(one("disk_mesh", "fine", mesh={"disk_segments": "48", "disk_rings": "8"}))
    # how soon the counts are steady after the spin-up: one long run, fine output
    c.append(Case("steady", "deck", dict(BEFORE), seeds=(1,), retention=8.0,
                  output_every=0.1, dump_every=0.05))
    for rpm in ("1000", "1500", "2000"):
        c.append(Case("chosen", rpm, dict(BEFORE, **CHOSEN, rpm=rpm),
                      dump_every=0.05 if rpm == "1500" else 0.25))
        c.append(Case("deck_rpm", rpm, dict(BEFORE, rpm=rpm)))
    return c


# ---- running ---------------------------------------------------------------------------------

#: a case's mesh parameters and the make variables of meshes/meshes.mk that set them
MESH_VARS = {"gap": "CUP_GAP", "cup_height": "CUP_HEIGHT", "disk_segments": "DISK_SEGMENTS",
             "disk_rings": "DISK_RINGS"}


def mesh_dir(case: Case, runs: Path) -> Path:
    """The meshes of a case: build/meshes, or meshes/meshes.mk's with the case's parameters
    (the STLs and the geometry.in that the deck checks its -var cup_... against)."""
    if not case.mesh:
        return ROOT / "build" / "meshes"
    unknown = sorted(set(case.mesh) - set(MESH_VARS))
    if unknown:
        raise StudyError(f"case {case.name}: unknown mesh parameter(s) {unknown}")
    build = runs / "meshes" / "_".join(f"{k}{v}" for k, v in sorted(case.mesh.items()))
    build.mkdir(parents=True, exist_ok=True)
    (build / ".debs").touch()       # meshes.mk's order-only prerequisite, met by `make` already
    cmd = ["make", "-s", "-f", "meshes/meshes.mk", "meshes", f"BUILD={build}"]
    cmd += [f"{MESH_VARS[k]}={v}" for k, v in case.mesh.items()]
    subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
    return build / "meshes"


def run_dir(case: Case, seed: int, runs: Path) -> Path:
    return runs / case.name / f"seed{seed}"


def finished(out: Path) -> bool:
    stages = out / "stages.txt"
    return stages.exists() and "end" in stages.read_text().split()


def snapshot_decks(runs: Path) -> Path:
    """A copy of decks/ for this invocation: LIGGGHTS reads its input as it goes, so an edit
    of decks/ during a long study would otherwise reach the runs in flight."""
    import hashlib
    import shutil
    files = sorted(p for p in (ROOT / "decks").rglob("*") if p.is_file())
    digest = hashlib.sha1(b"".join(p.read_bytes() for p in files)).hexdigest()[:10]
    snap = runs / f"decks-{digest}"
    if not snap.exists():
        shutil.copytree(ROOT / "decks", snap.with_suffix(".tmp"), dirs_exist_ok=True)
        snap.with_suffix(".tmp").rename(snap)
    return snap


def command(case: Case, seed: int, runs: Path, decks: Path) -> List[str]:
    """The mpirun command line of one run (np 1; --bind-to none: two runs share the cores)."""
    variables = dict(REDUCED, deck_dir=str(decks))
    variables.update({"retention": str(case.retention), "output_every": str(case.output_every),
                      "dump_every": str(case.dump_every), "seed": str(seed),
                      "mesh_dir": str(mesh_dir(case, runs)), "out": str(run_dir(case, seed, runs))})
    variables.update(case.vars)
    cmd = ["mpirun", "--allow-run-as-root", "--bind-to", "none", "-np", "1", str(LAUNCHER),
           "-in", str(decks / "in.tadd"), "-log", "none", "-echo", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, v]
    return cmd


def run_one(case: Case, seed: int, runs: Path, decks: Path) -> str:
    out = run_dir(case, seed, runs)
    if finished(out):
        return f"{out}: done before"
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "screen.txt", "w") as screen:
        proc = subprocess.run(command(case, seed, runs, decks), cwd=ROOT, stdout=screen,
                              stderr=subprocess.STDOUT)
    if proc.returncode != 0 or not finished(out):
        raise StudyError(f"{out}: decks/in.tadd failed (exit {proc.returncode}); "
                         f"see {out / 'screen.txt'}")
    return f"{out}: ran"


def run_all(selected: List[Case], runs: Path, jobs: int) -> None:
    todo = [(c, s) for c in selected for s in c.seeds]
    for c in selected:        # build meshes first, not from two threads at once
        mesh_dir(c, runs)
    decks = snapshot_decks(runs)
    print(f"decks: {decks}", flush=True)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for i, msg in enumerate(pool.map(lambda cs: run_one(cs[0], cs[1], runs, decks), todo), 1):
            print(f"[{i}/{len(todo)}] {msg}", flush=True)


# ---- reading ---------------------------------------------------------------------------------

def dehulling_time(table: pd.DataFrame, info: Dict[str, str]) -> pd.Series:
    return (table["TimeStep"] - int(info["dehull_start_step"])) * float(info["dt"])


def flow_table(out: Path, cup: int) -> pd.DataFrame:
    """disk_cup<k>.txt with the dehulling time t and the study's column names."""
    info = read_key_values(out / "run_info.txt", "run_info.txt")
    t = read_ave_time(out / f"disk_cup{cup}.txt")
    names = ["overlap", "within_0.1mm", "within_0.2mm", "touched_10ms", "speed", "spin",
             "height", "top"]
    t.columns = ["TimeStep"] + names
    t.insert(1, "t", dehulling_time(t, info))
    return t


def removal_rate(out: Path, cup: int, t0: float) -> float:
    """% material removed per second over the steady window: slope of a line fit."""
    info = read_key_values(out / "run_info.txt", "run_info.txt")
    r = read_ave_time(out / "removal.txt")
    r = r[r["v_t_dehull"] >= t0 - 1e-9]
    return float(np.polyfit(r["v_t_dehull"], r[f"v_pct_cup{cup}"], 1)[0])


def measure_run(case: Case, seed: int, runs: Path) -> List[dict]:
    out = run_dir(case, seed, runs)
    info = read_key_values(out / "run_info.txt", "run_info.txt")
    rows = []
    for cup, grain in CUPS.items():
        t = flow_table(out, cup)
        steady = t[t["t"] >= STEADY_FROM - 1e-9]
        if steady.empty:
            raise StudyError(f"{out}: no output after t = {STEADY_FROM} s in disk_cup{cup}.txt")
        row = {"factor": case.factor, "level": case.level, "seed": seed, "grain": grain,
               "grains": GRAINS[grain], "rpm": int(float(info["rpm"]))}
        row.update({m: steady[m].mean() for m in MEASURES if m != "rate"})
        gap = float(info["cup_gap"])
        row["height"] -= gap        # heights above the disk, not above z = 0
        row["top"] -= gap
        row["rate"] = removal_rate(out, cup, STEADY_FROM)
        rows.append(row)
    return rows


def summarise(results: pd.DataFrame) -> pd.DataFrame:
    """Mean and standard deviation over the seeds of every measure, per case and grain."""
    g = results.groupby(["factor", "level", "grain", "rpm"], sort=False)[MEASURES]
    mean, std = g.mean(), g.std(ddof=1)
    out = mean.join(std.add_suffix("_sd")).reset_index()
    out["seeds"] = g.size().values
    return out


def static_overlap(grain: str, youngs: float) -> float:
    """Hertz overlap (m) of a grain resting on the disk under its own weight only:
    delta = (3 m g / (4 E* sqrt(R)))^(2/3), E* of the grain (youngs, nu) and the disk
    (10 youngs, nu 0.3), as decks/in.tadd sets them."""
    radius, density = {"sorghum": (0.00179, 1265.0), "millet": (0.00125, 1035.0)}[grain]
    nu = 0.3
    e_star = 1.0 / ((1 - nu ** 2) / youngs + (1 - 0.3 ** 2) / (10 * youngs))
    weight = density * 4.0 / 3.0 * np.pi * radius ** 3 * 9.81
    return (3 * weight / (4 * e_star * np.sqrt(radius))) ** (2.0 / 3.0)


def hovering(case: Case, runs: Path) -> pd.DataFrame:
    """How far the bottom layer is from the disk, from the text dumps of one run (after
    STEADY_FROM): per grain, of the grains within 0.2 mm of the disk, the percentiles of the
    gap and of |vz|; of the grains overlapping it, the overlap, against the overlap that the
    grain's weight alone gives; and the hop speed sqrt(2 g gap) a gap needs."""
    out = run_dir(case, case.seeds[0], runs)
    info = read_key_values(out / "run_info.txt", "run_info.txt")
    d = read_dump(sorted((out / "dump").glob("grains_*.txt")))
    d = d[(d["step"] - int(info["dehull_start_step"])) * float(info["dt"]) >= STEADY_FROM]
    d = d.assign(gap=d["z"] - d["radius"])
    rows = []
    for cup, grain in CUPS.items():
        g = d[grain_cups(d) == cup]
        near, on = g[g["gap"] < 2e-4], g[g["gap"] < 0]
        med_gap = float(np.median(near["gap"]))
        rows.append({
            "case": case.name, "grain": grain, "snapshots": g["step"].nunique(),
            "near_0.2mm_per_snapshot": len(near) / g["step"].nunique(),
            "gap_p25_um": np.percentile(near["gap"], 25) * 1e6,
            "gap_median_um": med_gap * 1e6,
            "gap_p75_um": np.percentile(near["gap"], 75) * 1e6,
            "overlap_median_um": float(np.median(-on["gap"])) * 1e6,
            "static_overlap_um": static_overlap(grain, float(info["youngs"])) * 1e6,
            "vz_median_mm_s": float(np.median(np.abs(near["vz"]))) * 1e3,
            "hop_speed_for_median_gap_mm_s": np.sqrt(2 * 9.81 * max(med_gap, 0.0)) * 1e3,
        })
    return pd.DataFrame(rows)


# ---- plots -----------------------------------------------------------------------------------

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


def report(selected: List[Case], runs: Path) -> pd.DataFrame:
    rows, missing = [], []
    for c in selected:
        for s in c.seeds:
            if finished(run_dir(c, s, runs)):
                rows += measure_run(c, s, runs)
            else:
                missing.append(f"{c.name}/seed{s}")
    if missing:
        print(f"not run yet ({len(missing)}): {' '.join(missing)}", file=sys.stderr)
    if not rows:
        raise StudyError(f"no finished runs under {runs}")
    results = pd.DataFrame(rows)
    results.to_csv(HERE / "results.csv", index=False, float_format="%.6g")
    summary = summarise(results)
    summary.to_csv(HERE / "summary.csv", index=False, float_format="%.6g")
    paper = paper_table(summary)
    paper.to_csv(HERE / "against_paper.csv", index=False, float_format="%.4g")
    write_tables(HERE / "README.md", paper_markdown(paper) + "\n" + tables_markdown(summary))
    plot_factors(summary, HERE / "counts.png",
                 ["overlap", "within_0.1mm", "touched_10ms"], "Grains on the disk per cup, 1500 rpm")
    plot_factors(summary, HERE / "motion.png", ["speed", "spin", "top", "rate"],
                 "Bed motion and removal, 1500 rpm")
    done = set(summary["factor"])
    chosen_1500 = next(c for c in selected if c.factor == "chosen" and c.level == "1500")
    steady = next(c for c in selected if c.factor == "steady")
    if "steady" in done:
        plot_steady(runs, HERE / "steady.png")
    hover_cases = [c for c in selected if c.factor == "steady" or (c.factor == "chosen" and c.level == "1500")]
    hover = [hovering(c, runs) for c in hover_cases if finished(run_dir(c, c.seeds[0], runs))]
    if hover:
        pd.concat(hover).to_csv(HERE / "hovering.csv", index=False, float_format="%.4g")
    if {"chosen", "deck_rpm"} <= done:
        plot_rpm(summary, HERE / "rpm.png")
    for c, png in ((chosen_1500, "side_view.png"), (steady, "side_view_before.png")):
        if finished(run_dir(c, 1, runs)):
            plot_side_view(c, runs, HERE / png)
    return summary


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=Path, default=ROOT / "runs" / "flow",
                   help="folder of the study's runs [runs/flow]")
    p.add_argument("--only", default="", help="comma-separated factors to run (default: all)")
    p.add_argument("--jobs", type=int, default=2, help="LIGGGHTS processes at once (np 1 each) [2]")
    p.add_argument("--report", action="store_true", help="only report on finished runs")
    return p


def main(argv: Optional[List[str]] = None) -> int:
    args = get_parser().parse_args(argv)
    every = cases()
    known = list(dict.fromkeys(c.factor for c in every))
    only = [f for f in args.only.split(",") if f]
    unknown = [f for f in only if f not in known]
    if unknown:
        raise SystemExit(f"flow_study.py: --only: unknown factor(s) {unknown}; known: {known}")
    if args.jobs < 1:
        raise SystemExit(f"flow_study.py: --jobs must be >= 1, got {args.jobs}")
    if not LAUNCHER.exists():
        raise SystemExit(f"flow_study.py: {LAUNCHER} missing: run make first")
    selected = [c for c in every if not only or c.factor in only]
    if not args.report:
        run_all(selected, args.runs, args.jobs)
    report(every, args.runs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
