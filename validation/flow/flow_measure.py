"""The flow study's reading of a run: the disk counts of disk_cup<k>.txt, the removal rate,
one run's rows, the summary over the seeds, how far the bottom layer hovers over the disk."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List

import numpy as np
import pandas as pd

from flow_cases import CUPS, GRAINS, MEASURES, STEADY_FROM, Case, StudyError, run_dir
from tadd_post.readers import read_ave_time, read_dump, read_key_values
from tadd_post.runs import grain_cups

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

