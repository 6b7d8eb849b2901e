"""Removal vs time against the experiments (one panel per grain), the per-cup curves, the
spread of the grains' removal and the split of the wear between the surfaces."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .. import analysis  # noqa: E402
from ..errors import AnalysisError  # noqa: E402
from .style import SERIES_MARKERS, VARIETIES, _colour, _save  # noqa: E402


# --------------------------------------------------------------------------------------------
# removal vs time
# --------------------------------------------------------------------------------------------

#: line style and colour of the experiment's eq 20 line of each series (60 s, 240 s, other)
SERIES_LINES = {60.0: ("--", "0.25"), 240.0: ("-.", "0.55")}


#: a coat line further above the data than this factor is named, not drawn: the axis stays
#: on the curve (a short run's few hundredths of a % would sit flat under an 8 % line)
COAT_HEADROOM = 1.5


def removal_figure(removal: pd.DataFrame, experiments, title: str = "", seed_coat: bool = True,
                   coats: Optional[Dict[str, float]] = None):
    """The figure of :func:`plot_removal_vs_time` (returned, for tests and callers).
    ``coats``: each grain's seed coat, % of its mass (the hull fraction its run used, from its
    preset), drawn as its own line."""
    grains = list(dict.fromkeys(removal["grain"]))
    fig, axes = plt.subplots(1, len(grains), figsize=(6.0 * len(grains), 4.6), squeeze=False)
    stats = analysis.replicate_stats(removal)
    exp = experiments.removal
    for k, (ax, grain) in enumerate(zip(axes[0], grains)):
        c = _colour(grain, k)
        s = stats[stats["grain"] == grain]
        ncups = int(s["n_cups"].max())
        if ncups > 1:
            ax.fill_between(s["t_s"], s["min"], s["max"], color=c, alpha=0.25, lw=0,
                            label=f"simulation, range over {ncups} cups")
            ax.plot(s["t_s"], s["mean"], color=c, lw=2, label="simulation, mean of cups")
        else:
            ax.plot(s["t_s"], s["mean"], color=c, lw=2, label="simulation, one cup")
        # the axis fits the run: experiment points beyond its end are left out, and said so
        t_end = float(s["t_s"].max())
        t_right = t_end * 1.03 if t_end > 0 else 1.0
        e = exp[exp["grain"] == grain]
        beyond = sorted(set(e.loc[e["retention_s"] > t_right, "retention_s"]))
        e = e[e["retention_s"] <= t_right]
        for j, (series_s, pts) in enumerate(exp[exp["grain"] == grain].groupby("series_s")):
            style, grey = SERIES_LINES.get(float(series_s), (":", f"{0.3 + 0.15 * j:.2f}"))
            pts_in = e[e["series_s"] == series_s]
            fit_pts = pts_in[pts_in["kind"] == "fit"]
            meas = pts_in[pts_in["kind"] == "measured"]
            mk = SERIES_MARKERS.get(float(series_s), "D")
            if len(fit_pts):
                ax.plot(fit_pts["retention_s"], fit_pts["pct_removed"], mk, mfc="white", mec=grey,
                        ms=7, label=f"experiment, {series_s:g} s series (Table 3 fit)")
            if len(meas):
                ax.plot(meas["retention_s"], meas["pct_removed"], "*", color=grey, ms=12,
                        label=f"experiment, weighed ({series_s:g} s)")
            f = experiments.fit(grain, series_s, "experiment")
            if f:
                tt = np.array([0.0, min(series_s, t_right)])
                ax.plot(tt, f["a"] * tt + f["b"], style, color=grey, lw=1.3,
                        label=f"experiment eq 20, {series_s:g} s: {f['a']:g} t + {f['b']:g}")
            lo, hi = analysis.series_window(sorted(set(pts["retention_s"])), series_s)
            if t_end + 1e-9 >= hi:
                try:
                    fit = analysis.fit_removal(removal[removal["grain"] == grain], lo, hi).iloc[0]
                except AnalysisError:
                    continue
                tt = np.array([lo, hi])
                ax.plot(tt, fit["a"] * tt + fit["b"], ":", color=c, lw=2,
                        label=f"eq 20 fit, {lo:g}-{hi:g} s: {fit['a']:.4f} t + {fit['b']:.3f}")
        # the y axis fits what is drawn of the run and the experiment; a coat far above it is
        # named in a note instead of squashing the curve to the floor
        shown = [float(s["max"].max() if ncups > 1 else s["mean"].max())]
        shown += list(e["pct_removed"].astype(float))
        top = max([v for v in shown if np.isfinite(v)] + [0.0])
        top = top if top > 0 else 1.0
        lines = []
        if coats and grain in coats and 0 < coats[grain] < 100:
            lines.append((coats[grain], 0.0, f"seed coat {coats[grain]:g} % (its preset)", "-"))
        if seed_coat and experiments.seed_coat is not None:
            sc = experiments.seed_coat[experiments.seed_coat["grain"] == grain]
            for _, r in sc.iterrows():
                u = r["uncertainty_pct"] if np.isfinite(r["uncertainty_pct"]) else 0.0
                lines.append((float(r["seed_coat_pct"]), float(u),
                              f"seed coat content {r['seed_coat_pct']:g} % ({r['method']})", "--"))
        above = []
        eq20 = [experiments.fit(grain, ser, "experiment") for ser in set(exp.loc[
            exp["grain"] == grain, "series_s"])]
        if any(f and f["b"] > COAT_HEADROOM * top for f in eq20):
            above.append("the experiment's eq 20 lines")
        for pct, u, label, style in lines:
            if pct > COAT_HEADROOM * top:
                above.append(label)
                continue
            if u > 0:
                ax.axhspan(pct - u, pct + u, color="0.85", zorder=0)
            ax.axhline(pct, color="0.5", lw=1, ls=style, zorder=0, label=label)
            top = max(top, pct + u)
        notes = [f"above this axis: {label}" for label in above]
        if beyond:
            notes.append("experiment at " + ", ".join(f"{t:g}" for t in beyond)
                         + " s: beyond this run")
        if notes:
            ax.text(0.99, 0.02, "\n".join(notes), transform=ax.transAxes, ha="right",
                    va="bottom", fontsize=7, color="0.35")
        ax.set_xlim(0, t_right)
        ax.set_ylim(0, top * 1.08)
        ax.set_xlabel("retention time t (s)")
        ax.set_ylabel("material removed (%)  [eq 19]")
        ax.set_title(f"{grain} ({VARIETIES[grain]})" if grain in VARIETIES else grain)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7.5, loc="upper left")
    if title:
        fig.suptitle(title)
    return fig


def plot_removal_vs_time(removal: pd.DataFrame, experiments, path, title: str = "",
                         seed_coat: bool = True, coats: Optional[Dict[str, float]] = None) -> Path:
    """One panel per grain: replicate mean (line) and range over cups (band; one cup: its
    line), the eq 20 fits of the simulation over each series window (dotted), the experiment
    points within the run's time (markers by series, stars for weighings), and the experiment's
    own eq 20 lines (one line style per series). The time axis ends with the run."""
    return _save(removal_figure(removal, experiments, title, seed_coat, coats), path)


def plot_cup_curves(removal: pd.DataFrame, path, contacts: Optional[pd.DataFrame] = None) -> Path:
    """% removed against time, one line per cup (colour by grain); with ``contacts``, a second
    panel of each contacts quantity per cup."""
    npanel = 2 if contacts is not None and len(contacts) else 1
    fig, axes = plt.subplots(1, npanel, figsize=(6.2 * npanel, 4.4), squeeze=False)
    ax = axes[0][0]
    styles = ["-", "--", "-.", ":"]
    grains = list(dict.fromkeys(removal["grain"]))
    for (cup, grain), d in removal.groupby(["cup", "grain"], sort=True):
        j = sorted(removal.loc[removal["grain"] == grain, "cup"].unique()).index(cup)
        ax.plot(d["t_s"], d["pct_removed"], styles[j % 4], color=_colour(grain, grains.index(grain)),
                lw=1.6, label=f"cup {cup} ({grain})")
    ax.set_xlabel("retention time t (s)")
    ax.set_ylabel("material removed (%)")
    ax.set_title("material removed per cup")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if npanel == 2:
        ax = axes[0][1]
        for q, dq in contacts.groupby("quantity"):
            for (cup, grain), d in dq.groupby(["cup", "grain"], sort=True):
                j = sorted(dq.loc[dq["grain"] == grain, "cup"].unique()).index(cup)
                ax.plot(d["t_s"], d["value"], styles[j % 4],
                        color=_colour(grain, grains.index(grain) if grain in grains else 0),
                        lw=1.2, label=f"cup {cup} ({grain})")
            ax.set_ylabel(q.replace("_", " "))
        ax.set_xlabel("retention time t (s)")
        ax.set_title("contacts.txt per cup")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return _save(fig, path)


def plot_grain_spread(per_grain: pd.DataFrame, path, bins: int = 20) -> Path:
    """Per-grain % removed (:func:`tadd_post.analysis.grain_removal`): histogram at the last
    snapshot, stacked by cup (upper row), and the 10th-90th percentile band and median over the
    snapshots (lower row); one column per grain type."""
    grains = list(dict.fromkeys(per_grain["grain"]))
    fig, axes = plt.subplots(2, len(grains), figsize=(5.6 * len(grains), 7.4), squeeze=False)
    spread = analysis.grain_spread(per_grain, by="grain")
    spread = spread[spread["quantity"] == "pct_removed"]
    time = "t_s" if "t_s" in per_grain.columns else "step"
    for k, grain in enumerate(grains):
        d = per_grain[per_grain["grain"] == grain]
        last = d[d["step"] == d["step"].max()]
        cups = sorted(last["cup"].unique())
        ax = axes[0][k]
        ax.hist([last.loc[last["cup"] == c, "pct_removed"] for c in cups], bins=bins,
                stacked=True, color=[f"C{j % 10}" for j in range(len(cups))],
                label=[f"cup {c}" for c in cups])
        p10, p50, p90 = np.percentile(last["pct_removed"], [10, 50, 90])
        for v, ls in ((p10, ":"), (p50, "--"), (p90, ":")):
            ax.axvline(v, color="k", ls=ls, lw=1)
        when = f"t = {last[time].iloc[0]:.3g} s" if time == "t_s" else f"step {last['step'].iloc[0]}"
        ax.set_title(f"{grain}: {len(last)} grains at {when}\n10th / 50th / 90th percentile "
                     f"{p10:.3g} / {p50:.3g} / {p90:.3g} %", fontsize=9)
        ax.set_xlabel("grain mass removed (% of its initial mass)")
        ax.set_ylabel("grains")
        ax.legend(fontsize=7.5)
        ax = axes[1][k]
        sp = spread[spread["grain"] == grain]
        c = _colour(grain, k)
        ax.fill_between(sp[time], sp["p10"], sp["p90"], color=c, alpha=0.3, lw=0,
                        label="10th-90th percentile of grains")
        ax.plot(sp[time], sp["p50"], color=c, lw=2, label="median grain")
        ax.plot(sp[time], sp["mean"], "--", color="k", lw=1, label="mean of grains")
        ax.set_xlim(0 if time == "t_s" else None, float(sp[time].max()) * 1.03 or None)
        ax.set_xlabel("retention time t (s)" if time == "t_s" else "step")
        ax.set_ylabel("grain mass removed (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7.5, loc="upper left")
    return _save(fig, path)


def plot_wear_split(split: pd.DataFrame, path, sliding: Optional[pd.DataFrame] = None) -> Path:
    """Where the bran goes (:meth:`Run.wear_split`): % of the sample removed by each source,
    stacked, against time; with ``sliding``, a second panel of the sliding contacts and their
    mean shear stress."""
    npanel = 2 if sliding is not None and len(sliding) else 1
    fig, axes = plt.subplots(1, npanel, figsize=(6.2 * npanel, 4.4), squeeze=False)
    ax = axes[0][0]
    wide = split.pivot_table(index="t_s", columns="source", values="pct_of_sample",
                             aggfunc="first")
    sources = [s for s in dict.fromkeys(split["source"]) if s in wide.columns]
    ax.stackplot(wide.index, [wide[s] for s in sources], labels=sources,
                 colors=[f"C{k}" for k in range(len(sources))], alpha=0.85)
    ax.set_xlim(0, float(wide.index.max()) or None)
    ax.set_xlabel("retention time t (s)")
    ax.set_ylabel("material removed (% of the sample)")
    ax.set_title("where the bran goes: removed by each source")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    if npanel == 2:
        ax = axes[0][1]
        ax.plot(sliding["t_s"], sliding["sliding_contacts"], color="C0", lw=1.5)
        ax.set_xlabel("retention time t (s)")
        ax.set_ylabel("sliding contacts (mean over the interval)", color="C0")
        ax.set_xlim(0, float(sliding["t_s"].max()) or None)
        ax2 = ax.twinx()
        ax2.plot(sliding["t_s"], sliding["shear_stress_pa"] / 1e6, color="C3", lw=1.5, ls="--")
        ax2.set_ylabel("mean shear stress of sliding contacts (MPa)", color="C3")
        ax.set_title("sliding contacts and their shear stress")
        ax.grid(alpha=0.3)
    return _save(fig, path)
