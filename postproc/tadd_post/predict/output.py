"""What predict says and writes: the answer's lines, the simulated TADD's settings, the tidy
table of the answers and the plot of the curve."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

from .. import deck
from ..runs import Run
from .question import Question
from .time_to_target import Answer
from .wall import not_reached_line


def sample_settings(runs: Sequence[Run], grain: str,
                    deck_path: Path = deck.DECK) -> Dict[str, float]:
    """The simulated TADD a time comes from, as a lab would state its AHI's: the sample per cup
    (g, the grains' initial mass) and its kernels, the disk speed, the abrasive (the
    calibrated wear_scale, the friction on it)."""
    r = runs[0]
    final = r.grain_removal(snapshots=False)
    per_cup = final[final["grain"] == grain].groupby("cup")
    out = {"kernels_per_cup": float(per_cup.size().mean()), "rpm": float(r.info.rpm),
           "wear_scale": float(r.info.scale),
           "sample_g": 1000.0 * float(per_cup["initial_mass_kg"].sum().mean())}
    friction = float(r.info.extra.get("disk_friction", "0") or 0)
    out["disk_friction"] = friction if friction > 0 else \
        float(deck.preset(grain, deck_path)["grain_mu_disk"])
    return out


def _pm(a: Answer) -> str:
    h = a.interval.half_width if a.interval is not None else math.nan
    return f"+- {h:.3g} s" if np.isfinite(h) else "(uncertainty: -)"


def answer_lines(q: Question, a: Answer, hull_pct: Optional[float] = None,
                 endosperm: float = 1.0, cost: Optional[Mapping[str, float]] = None) -> List[str]:
    """The answer to 'how long to remove Z %': the time and its 95 % interval, each named
    term with its size, one sample's interval apart, the flags; or 'not reached' with the run
    that would reach it."""
    if not a.reached:
        return [not_reached_line(a, q, hull_pct, endosperm, cost)] + \
            [f"  FLAG: {f.sentence()}" for f in a.flags]
    iv = a.interval
    lo, hi = iv.interval(sample=True)
    # a time is >= 0: the symmetric interval is cut there, and says so
    one = (f"; one sample {max(lo, 0.0):.4g} to {hi:.4g} s" + (" (cut at 0)" if lo < 0 else "")
           if np.isfinite(iv.sample_half_width) else "")
    lines = [f"time to {a.target_pct:g} % removed: {a.t_s:.4g} s {_pm(a)} (95 % interval of "
             f"the mean{one})"]
    lines += iv.lines()
    lines += [f"  FLAG: {f.sentence()}" for f in a.flags]
    lines += [f"  note: {n}" for n in a.notes]
    return lines


def settings_line(settings: Mapping[str, float], lab: Mapping[str, object]) -> List[str]:
    """The simulated TADD beside the AHI, and what the preset says of a lab's AHI."""
    out = [f"  simulated at: sample {settings['sample_g']:.3g} g per cup "
           f"({settings['kernels_per_cup']:.0f} kernels), {settings['rpm']:g} rpm, abrasive: "
           f"the paper's TADD disk as calibrated (wear_scale {settings['wear_scale']:.6g}, "
           f"friction on it {settings['disk_friction']:g})"]
    if lab:
        out.append("  the preset's measured AHI: " + ", ".join(f"{k} {v}" for k, v in lab.items()))
    return out


def answer_table(q: Question, found: Sequence[Tuple[str, Answer]]) -> pd.DataFrame:
    """Every answer as one tidy table, each term of its interval a column (s)."""
    rows = []
    for name, a in found:
        row = {"grain": q.grain, "rpm": q.rpm, "answer": name, "target_pct": a.target_pct,
               "t_s": a.t_s, "reached": a.reached, "u_total_s": a.u["total"],
               "u_calibration_s": a.u["calibration"], "u_seeds_s": a.u["seeds"],
               "u_acceleration_s": a.u["acceleration"], "u_discrepancy_s": a.u["discrepancy"],
               "u_kernel_state_s": a.u.get("kernel_state", math.nan),
               "sd_sample_s": a.sd_samples, "n_samples": a.n_samples,
               "slope_pct_per_s": a.slope, "t_end_s": a.t_end, "pct_at_end": a.pct_end,
               "half_width_95_s": a.interval.half_width if a.interval else math.nan,
               "half_width_95_sample_s": a.interval.sample_half_width if a.interval
               else math.nan,
               "flags": "; ".join(f.sentence() for f in a.flags), "note": "; ".join(a.notes)}
        rows.append(row)
    return pd.DataFrame(rows)


def plot_curve(removal: pd.DataFrame, q: Question, found: Sequence[Tuple[str, Answer]],
               path: Path) -> Path:
    """% removed against time: the mean of the samples and their range, the target, and each
    answered time with its standard uncertainty."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from .. import analysis
    st = analysis.replicate_stats(removal)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(st["t_s"], st["mean"], "-", color="#2a6fb5", label=f"{q.grain}, mean of "
            f"{int(st['n_cups'].max())} samples")
    ax.fill_between(st["t_s"], st["min"], st["max"], color="#2a6fb5", alpha=0.2,
                    label="range of the samples")
    for name, a in found:
        ax.axhline(a.target_pct, color="0.5", lw=0.8, ls=":")
        if a.reached:
            h = a.interval.half_width if a.interval is not None else math.nan
            ax.errorbar([a.t_s], [a.target_pct], xerr=[h] if np.isfinite(h) else None, fmt="o", color="k", capsize=3,
                label=f"{name}: {a.t_s:.4g} s {_pm(a)}")
    ax.set_xlabel("retention time (s)")
    ax.set_ylabel("material removed (%)")
    ax.set_title(f"{q.grain} at {q.rpm:g} rpm (tadd-post predict)")
    ax.legend(fontsize=7)
    path = Path(path)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path
