"""Grain snapshots of a cup at the paper's stages (its Figure 1 a-f) and the grains'
histograms at chosen times."""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Dict, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from .. import analysis  # noqa: E402
from ..errors import AnalysisError  # noqa: E402
from ..runs import CupGeometry  # noqa: E402
from .style import _colour, _save  # noqa: E402


#: the paper's stages of a cup (Figure 1 a-f) and how a snapshot is chosen for each
PAPER_STAGES = (
    ("generation", "Grain generation"),
    ("consolidation", "Consolidation under gravity"),
    ("first_contact", "First contact with the disk"),
    ("climbing", "Grains climbing the wall"),
    ("circulation", "Steady circulation"),
)


# --------------------------------------------------------------------------------------------
# snapshots at the paper's stages
# --------------------------------------------------------------------------------------------

def _wall_climb(snap: pd.DataFrame, geom: CupGeometry, cup: int) -> float:
    """Height (m) of the highest grain touching the downstream half of the cup wall."""
    d = snap[snap["cup"] == cup]
    if d.empty or "radius" not in d.columns:
        return -np.inf
    radial, down = geom.cup_frame(cup, d["x"].to_numpy(), d["y"].to_numpy())
    dist = np.hypot(radial, down)
    r = d["radius"].to_numpy()
    near = (dist > geom.radius - 2.0 * r) & (down > 0)
    return float(np.max(d["z"].to_numpy()[near])) if near.any() else -np.inf


def stage_snapshots(snapshots: pd.DataFrame, stages: Dict[str, int], geom: CupGeometry,
                    cup: int) -> pd.DataFrame:
    """Choose the snapshot step shown for each of the paper's stages of ``cup``.

    * generation: the last snapshot up to the step consolidation begins (``grains_generated.txt``
      is written then, after the last wave), else the first one of the consolidation if that is
      not the one shown for consolidation, else none;
    * consolidation: the last snapshot up to the start of the spin-up (the settled bed:
      ``grains_consolidated.txt`` is written then, see :meth:`Run.stage_grains`);
    * first contact with the disk: the first snapshot after the disk started turning;
    * grains climbing the wall: from spin-up to the end, the snapshot in which a grain at the
      downstream wall stands highest;
    * steady circulation: the last snapshot of the dehulling stage.

    No stage shows the same snapshot as an earlier one unless nothing else is there. Columns:
    ``stage label step rule``; ``step`` is -1 when no snapshot falls in the stage.
    """
    steps = np.array(sorted(snapshots["step"].unique()))

    def within(lo, hi, include_lo=True, include_hi=False):
        lo_ok = steps >= lo if include_lo else steps > lo
        hi_ok = steps <= hi if include_hi else steps < hi
        return steps[lo_ok & hi_ok]

    rows = []

    def add(stage, step, rule):
        label = dict(PAPER_STAGES)[stage]
        rows.append({"stage": stage, "label": label, "step": int(step), "rule": rule})

    s = stages
    settled = within(s["consolidation"], s["spinup"], include_hi=True)
    settled_step = settled[-1] if len(settled) else -1
    # at the consolidation's first step too: grains_generated.txt is written then, after the
    # last wave (a dump before it may miss the wave)
    cand = [st for st in within(s["generation"], s["consolidation"], include_hi=True)
            if st != settled_step]
    if len(cand):
        add("generation", cand[-1], "last snapshot up to the consolidation (every grain generated)")
    else:  # generation took less than a dump interval: the grains falling, if shown apart
        early = [st for st in settled if st != settled_step]
        add("generation", early[0] if early else -1,
            "first snapshot of consolidation (none during generation)" if early else
            "no snapshot during generation")
    add("consolidation", settled_step, "last snapshot up to the spin-up (the bed at rest)")
    cand = within(s["spinup"], s["end"], include_lo=False, include_hi=True)
    first = cand[0] if len(cand) else -1
    add("first_contact", first, "first snapshot once the disk turns")
    last_dehull = within(s["dehulling"], s["end"], include_hi=True)
    last_dehull = last_dehull[-1] if len(last_dehull) else -1
    pool = [st for st in cand if st not in (first, last_dehull)]
    if pool:
        scores = [(_wall_climb(snapshots[snapshots["step"] == st], geom, cup), st) for st in pool]
        best = max(scores, key=lambda p: (p[0], -p[1]))
        add("climbing", best[1] if np.isfinite(best[0]) else pool[len(pool) // 2],
            "highest grain at the downstream wall, spin-up to end")
    else:
        add("climbing", -1, "no snapshot between first contact and the end")
    add("circulation", last_dehull, "last snapshot of dehulling")
    return pd.DataFrame(rows)


def snapshot_label(step: int, retention_time: Optional[Callable[[int], float]] = None) -> str:
    """Panel label of a snapshot: the step and, given the run's clock, its retention time (the
    experiment's time, 0 when the disk is at speed), or how long before the clock it was."""
    if step < 0:
        return "no snapshot"
    if retention_time is None:
        return f"step {step}"
    t = float(retention_time(step))
    if t < -1e-12:
        return f"step {step}  ({-t:.3g} s before dehulling)"
    return f"step {step}  (t = {max(t, 0.0):.3g} s)"


def plot_stage_snapshots(snapshots: pd.DataFrame, stages: Dict[str, int], geom: CupGeometry,
                         cup: int, path, grain: str = "",
                         retention_time: Optional[Callable[[int], float]] = None) -> Path:
    """Top view (upper row) and side view (lower row) of the grains of ``cup`` at the five
    stages of :func:`stage_snapshots`. Grains are drawn to scale, coloured by the share of their
    own initial mass removed (the fix's removed mass) when the dumps carry it. ``retention_time`` (e.g.
    :meth:`Run.retention_time`) labels each panel in the experiment's time."""
    chosen = stage_snapshots(snapshots, stages, geom, cup)
    cols = analysis.grain_columns("dump/grains_*.txt")
    mass, removed = cols["mass"], cols["removed_kg"]
    have_wear = removed in snapshots.columns and mass in snapshots.columns
    cupsnap = snapshots[snapshots["cup"] == cup]
    if cupsnap.empty:
        raise AnalysisError(f"no grain of cup {cup} in the dumps")
    if have_wear:
        frac = 100.0 * cupsnap[removed] / (cupsnap[mass] + cupsnap[removed])
        vmax = float(frac.max()) if frac.notna().any() else 0.0
        have_wear = vmax > 1e-9  # nothing removed yet in any snapshot: plain grain colours
    cmap = plt.get_cmap("viridis")
    fig, axes = plt.subplots(2, len(chosen), figsize=(3.3 * len(chosen), 5.6),
                             gridspec_kw={"height_ratios": [1.0, 0.85]})
    fig.subplots_adjust(hspace=0.34, wspace=0.3)
    R, H, gap = geom.radius, geom.height, geom.gap
    for j, row in enumerate(chosen.itertuples(index=False)):
        top, side = axes[0][j], axes[1][j]
        when = snapshot_label(row.step, retention_time).replace("  (", "\n(")
        top.set_title(f"{row.label}\n{when}", fontsize=9)
        d = cupsnap[cupsnap["step"] == row.step]
        top.add_patch(Circle((0, 0), R, fill=False, lw=1.5, color="k"))
        side.add_patch(Rectangle((-R, gap), 2 * R, H, fill=False, lw=1.5, color="k"))
        side.axhline(0.0, color="0.3", lw=3)
        side.annotate("", xy=(0.8 * R, -0.003), xytext=(-0.8 * R, -0.003),
                      arrowprops=dict(arrowstyle="->", color="0.3"))
        side.text(0, -0.0055, "disk motion", ha="center", va="top", fontsize=7, color="0.3")
        if len(d):
            radial, down = geom.cup_frame(cup, d["x"].to_numpy(), d["y"].to_numpy())
            r = d["radius"].to_numpy() if "radius" in d.columns else np.full(len(d), 0.0015)
            if have_wear:
                f = (100.0 * d[removed] / (d[mass] + d[removed])).to_numpy() / vmax
                # snapshots dumped before the wear fix existed have no f_wear: grain colour
                colours = [cmap(v) if np.isfinite(v) else _colour(grain) for v in f]
            else:
                colours = [_colour(grain)] * len(d)
            order = np.argsort(d["z"].to_numpy())  # draw low grains first (seen from above)
            top.add_collection(PatchCollection(
                [Circle((down[i], radial[i]), r[i]) for i in order],
                facecolor=[colours[i] for i in order], edgecolor="k", lw=0.4))
            order = np.argsort(radial)  # far grains first (seen from the side, inward)
            side.add_collection(PatchCollection(
                [Circle((down[i], d["z"].to_numpy()[i]), r[i]) for i in order],
                facecolor=[colours[i] for i in order], edgecolor="k", lw=0.4))
            top.text(0.02, 0.02, f"{len(d)} grain{'s' if len(d) != 1 else ''}", transform=top.transAxes, fontsize=7)
        for ax in (top, side):
            ax.set_aspect("equal")
            ax.tick_params(labelsize=7)
        top.set_xlim(-1.1 * R, 1.1 * R)
        top.set_ylim(-1.1 * R, 1.1 * R)
        side.set_xlim(-1.1 * R, 1.1 * R)
        side.set_ylim(-0.008, gap + H + 0.002)
        top.set_xlabel("downstream (m)", fontsize=7)
        side.set_xlabel("downstream (m)", fontsize=7)
        if j == 0:
            top.set_ylabel("outward (m)", fontsize=7)
            side.set_ylabel("height over the disk z (m)", fontsize=7)
    fig.suptitle(f"cup {cup}{f' ({grain})' if grain else ''}: top view (above), side view "
                 f"(below)", fontsize=11)
    if have_wear:
        sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, vmax))
        cb = fig.colorbar(sm, ax=axes, shrink=0.6, pad=0.01)
        cb.set_label("grain mass removed (% of its initial mass)", fontsize=8)
    return _save(fig, path)


def plot_grain_histograms(per_grain: Dict[str, pd.DataFrame], times: Sequence[float], path,
                          hull_pct: Optional[Dict[str, float]] = None, bins: int = 24) -> Path:
    """Histograms of each grain's % removed (:func:`tadd_post.analysis.grain_removal` with
    ``t_s``) at the snapshot nearest each time, one panel per grain type (rows) and time
    (columns), one outline per run (``per_grain``: label -> table); a dotted line at the grain's
    hull (% of its mass), where the coat is gone."""
    grains = list(dict.fromkeys(g for d in per_grain.values() for g in d["grain"]))
    fig, axes = plt.subplots(len(grains), len(times), figsize=(4.2 * len(times), 3.8 * len(grains)),
                             squeeze=False)
    for i, grain in enumerate(grains):
        for j, t in enumerate(times):
            ax = axes[i][j]
            chunks, when = [], []
            for label, d in per_grain.items():
                d = d[d["grain"] == grain]
                if d.empty:
                    continue
                ts = np.array(sorted(d["t_s"].unique()))
                near = float(ts[np.argmin(np.abs(ts - t))])
                chunks.append((label, d.loc[np.isclose(d["t_s"], near), "pct_removed"].to_numpy()))
                when.append(near)
            if not chunks:
                continue
            lo = min(v.min() for _, v in chunks)
            hi = max(v.max() for _, v in chunks)
            edges = np.linspace(lo, hi if hi > lo else lo + 1e-6, bins + 1)
            for k, (label, v) in enumerate(chunks):
                through = ""
                if hull_pct and grain in hull_pct:
                    through = f", {100 * np.mean(v >= hull_pct[grain] - 1e-9):.0f} % through"
                ax.hist(v, bins=edges, histtype="step", lw=1.6, color=f"C{k}",
                        label=f"{label}: 10-90 % {np.percentile(v, 10):.2f}-"
                              f"{np.percentile(v, 90):.2f}{through}")
            if hull_pct and grain in hull_pct and lo <= hull_pct[grain] <= hi * 1.05:
                ax.axvline(hull_pct[grain], color="k", ls=":", lw=1, label="hull (coat gone)")
            ax.set_title(f"{grain} at t = {when[0]:.0f} s", fontsize=9)
            ax.set_xlabel("grain mass removed (% of its initial mass)")
            ax.set_ylabel("grains")
            ax.legend(fontsize=6.5)
    fig.tight_layout()
    return _save(fig, path)
