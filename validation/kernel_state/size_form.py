"""The shape of the kernels' size term: a power law (a straight line of log rate on log initial
radius) against a parabola in log-log, each fitted on a window of the first 5, 10 or 15 s of
dehulling and carried to 240 s by the kernel-state model, against the full DEM.

Two references:
- the committed means of the unaccelerated 240 s runs of seeds 1-3 (dem.csv, made by
  kernel_state_study.py), fed by the windows of the same seeds (the window runs' first 15 s are
  the full runs' own);
- one long run whose own first seconds are its window (here the default deck with millet in all
  six cups, seed 4, to 240 s with grain dumps every 0.1 s), which also gives the hull left per
  kernel at 240 s (its Kolmogorov-Smirnov distance from the model's) and the size term of the
  DEM over later intervals of the run (does the shape the window sees persist?).

Run from the repository root (the commands in validation/kernel_state/README.md):
    build/venv/bin/python validation/kernel_state/size_form.py \\
        --windows runs/kstate/win_s1 runs/kstate/win_s2 runs/kstate/win_s3 \\
        --long runs/kstate/millet6_s4
It writes size_form.csv, size_form.md, size_intervals.csv and size_form.png here."""
import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "postproc"))
sys.path.insert(0, str(HERE))

from tadd_post.kernel_state import SIZE_FORMS, estimate, simulate, window_demand  # noqa: E402
from tadd_post.kernel_state.estimate import parabola_fit                         # noqa: E402
from tadd_post.runs import Run                                                   # noqa: E402

import kernel_state_study as study                                               # noqa: E402

WINDOWS = (5.0, 10.0, 15.0)
TIMES = (60.0, 120.0, 240.0)
#: the long run's intervals whose size term is fitted (s of dehulling)
INTERVALS = ((0.0, 15.0), (15.0, 60.0), (60.0, 120.0), (120.0, 180.0), (180.0, 240.0))


def get_parser():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--windows", nargs="+", required=True, metavar="RUN_DIR",
                   help="window runs of the seeds of dem.csv (unaccelerated, dumps every 0.1 s)")
    p.add_argument("--dem", default=str(HERE / "dem.csv"),
                   help="the full runs' means (kernel_state_study.py's dem.csv)")
    p.add_argument("--long", metavar="RUN_DIR", default=None,
                   help="a run to 240 s with dumps every 0.1 s: its own window and reference")
    p.add_argument("--bootstrap", type=int, default=40, help="bootstrap replicates (40)")
    p.add_argument("--clones", type=int, default=16, help="Monte Carlo clones per kernel (16)")
    p.add_argument("--out", default=str(HERE), help="folder of the tables and the plot")
    return p


def size_fit(lr, lm):
    """Least squares of log relative rate ``lm`` on log relative radius ``lr``: the power law's
    slope, and the parabola's slope and curvature with its standard error (the model's own
    fit, :func:`tadd_post.kernel_state.estimate.parabola_fit`)."""
    line, *_ = np.linalg.lstsq(np.column_stack([np.ones_like(lr), lr]), lm, rcond=None)
    return (float(line[1]),) + parabola_fit(lr, lm)


def intervals(long_window: pd.DataFrame, grain: str) -> pd.DataFrame:
    """The DEM's size term over each of :data:`INTERVALS`: each kernel's demand gained over it
    relative to its cup's mean gain, fitted on its log initial radius about the cup's mean."""
    rows = []
    d = long_window[long_window["grain"] == grain]
    piv = d.pivot_table(index=["cup", "id"], columns="t_s", values="demand")
    first = d.drop_duplicates(["cup", "id"]).set_index(["cup", "id"]).loc[piv.index]
    ts = piv.columns.to_numpy(float)
    prev = None
    for a, b in INTERVALS:
        if b > ts.max() + 1e-6:
            continue
        ta, tb = ts[np.argmin(np.abs(ts - a))], ts[np.argmin(np.abs(ts - b))]
        gain = (piv[tb] - piv[ta])
        lr, lm = [], []
        for cup, g in gain.groupby(level="cup"):
            r0 = first.loc[g.index, "r0"].to_numpy(float)
            lr.append(np.log(r0) - np.log(r0).mean())
            lm.append(np.log(g.to_numpy(float) / g.mean()))
        lr, lm = np.concatenate(lr), np.concatenate(lm)
        slope, b2, c2, c2_se = size_fit(lr, lm)
        # the smallest and the largest tenth of the kernels: their mean rate over the straight
        # line's; and each kernel's residual beyond the parabola against the last interval's
        x = np.exp(lm)
        line = np.exp(slope * lr)
        line *= x.mean() / line.mean()
        lo, hi = lr <= np.quantile(lr, 0.1), lr >= np.quantile(lr, 0.9)
        resid = lm - (np.polyval([c2, b2, 0.0], lr))
        resid -= resid.mean()
        rows.append({"grain": grain, "from_s": ta, "to_s": tb, "kernels": len(lr),
                     "beta_power": slope + 3.0, "curved_slope": b2, "curvature": c2,
                     "curvature_se": c2_se,
                     "smallest_tenth_over_line": float(x[lo].mean() / line[lo].mean()),
                     "largest_tenth_over_line": float(x[hi].mean() / line[hi].mean()),
                     "largest_tenth_sd": float(x[hi].std(ddof=1)),
                     "residual_corr_previous": float(np.corrcoef(resid, prev)[0, 1])
                     if prev is not None else np.nan})
        prev = resid
    return pd.DataFrame(rows)


def compare(state, params, hull, times, dem_rows, clones, bootstrap, seed):
    res = simulate(state, sorted(set((state.window_s,) + tuple(times))), params, hull,
                   clones=clones, seed=seed, bootstrap=bootstrap)
    m = res["mean"].set_index("t_s")
    out = []
    for t in times:
        r = dem_rows[dem_rows["t_s"] == t]
        if r.empty:
            continue
        r = r.iloc[0]
        tol = max(0.1, 2.0 * float(r["se_removed"]))
        dr = m.loc[t, "pct_removed"] - r["dem_removed"]
        dd = m.loc[t, "pct_dehulled"] - r["dem_dehulled"]
        out.append({"t_s": t, "n_dem_cups": int(r["n"]),
                    "model_removed": m.loc[t, "pct_removed"],
                    "model_se_removed": m.loc[t].get("se_removed", np.nan),
                    "dem_removed": r["dem_removed"], "dem_se_removed": r["se_removed"],
                    "diff_removed": dr, "tol_removed": tol,
                    "removed_ok": bool(abs(dr) <= tol),
                    "model_dehulled": m.loc[t, "pct_dehulled"],
                    "model_se_dehulled": m.loc[t].get("se_dehulled", np.nan),
                    "dem_dehulled": r["dem_dehulled"], "diff_dehulled": dd,
                    "dehulled_ok": bool(abs(dd) <= 2.0)})
    return out, res["hull_left"]["hull_left_pct"].to_numpy(float)


def main(argv=None):
    args = get_parser().parse_args(argv)
    out = Path(args.out)
    windows = [Run(d) for d in args.windows]
    params, hull = study.run_params(windows[0])
    dem = pd.read_csv(args.dem)
    dem = dem[dem["kind"] == "full"]
    seeds = " ".join(str(w.info.extra.get("seed")) for w in windows)
    win_all = window_demand(windows)
    rows = []
    for T in WINDOWS:
        win = win_all[win_all["t_s"] <= T + 1e-9]
        for grain in study.GRAINS:
            for form in SIZE_FORMS:
                st = estimate(win, grain, size_form=form)
                got, _ = compare(st, params, hull[grain], TIMES, dem[dem["grain"] == grain],
                                 args.clones, args.bootstrap, seed=int(T))
                for g in got:
                    rows.append({"grain": grain, "window_s": T, "size_form": form,
                                 "against": "full", "window_seeds": seeds,
                                 "curvature": st.size_c, "curvature_se": st.size_c_se, **g})
    inter = []
    if args.long:
        run = Run(args.long)
        lparams, lhull = study.run_params(run)
        cups, dem_hull = study.dem_cups([run], "long", TIMES)
        ldem = study.dem_mean(cups)
        lwin = window_demand([run])
        for grain in sorted(lwin["grain"].unique()):
            inter.append(intervals(lwin, grain))
            for T in WINDOWS:
                for form in SIZE_FORMS:
                    st = estimate(lwin[lwin["t_s"] <= T + 1e-9], grain, size_form=form)
                    got, model_hull = compare(st, lparams, lhull[grain], TIMES,
                                              ldem[ldem["grain"] == grain], args.clones,
                                              args.bootstrap, seed=int(T))
                    dh = dem_hull[dem_hull["grain"] == grain]["hull_left_pct"] \
                        if dem_hull is not None else pd.Series(dtype=float)
                    n_model = len(st.kernels)
                    for g in got:
                        end = g["t_s"] == TIMES[-1] and len(dh)
                        rows.append({"grain": grain, "window_s": T, "size_form": form,
                                     "against": "long",
                                     "window_seeds": str(run.info.extra.get("seed")),
                                     "curvature": st.size_c, "curvature_se": st.size_c_se,
                                     **g,
                                     "ks_hull_left": study.ks(model_hull, dh) if end else np.nan,
                                     "ks_5pct": 1.358 * np.sqrt((n_model + len(dh))
                                                                / (n_model * len(dh)))
                                     if end else np.nan})
    table = pd.DataFrame(rows)
    table.to_csv(out / "size_form.csv", index=False, float_format="%.5g")
    if inter:
        pd.concat(inter, ignore_index=True).to_csv(out / "size_intervals.csv", index=False,
                                                   float_format="%.4g")
    write_md(out / "size_form.md", table)
    plot(out / "size_form.png", table)
    print((out / "size_form.md").read_text())
    return 0


def write_md(path, t):
    lines = ["| grain | against | window s | size form | curvature | t s | model % removed | "
             "DEM | diff pp | model % dehulled | DEM | diff pp | ok | KS (5 %) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in t.sort_values(["against", "grain", "t_s", "window_s", "size_form"],
                              ascending=[True, False, True, True, True]).iterrows():
        if r.t_s != TIMES[-1]:
            continue
        ks = (f"{r.ks_hull_left:.3f} ({r.ks_5pct:.3f})"
              if "ks_hull_left" in r and np.isfinite(r.get("ks_hull_left", np.nan)) else "")
        ref = (f"full runs, seeds {r.window_seeds} (dem.csv)" if r.against == "full"
               else f"its own run, seed {r.window_seeds}")
        lines.append(f"| {r.grain} | {ref} | {r.window_s:g} | {r.size_form} | "
                     f"{r.curvature:.2f} +- {r.curvature_se:.2f} | {r.t_s:g} | "
                     f"{r.model_removed:.3f} +- {r.model_se_removed:.3f} | {r.dem_removed:.3f} | "
                     f"{r.diff_removed:+.3f} | {r.model_dehulled:.1f} +- "
                     f"{r.model_se_dehulled:.1f} | {r.dem_dehulled:.1f} | "
                     f"{r.diff_dehulled:+.1f} | {'yes' if r.dehulled_ok else 'NO'} | {ks} |")
    Path(path).write_text("\n".join(lines) + "\n")


def plot(path, t):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    m = t[(t["grain"] == "millet") & (t["t_s"] == TIMES[-1])]
    fig, ax = plt.subplots(figsize=(6.5, 4))
    refs = list(dict.fromkeys(m["against"]))
    for i, ref in enumerate(refs):
        for j, form in enumerate(SIZE_FORMS):
            r = m[(m["against"] == ref) & (m["size_form"] == form)].sort_values("window_s")
            x = r["window_s"] + (i * 2 + j - 1.5) * 0.3
            name = "the full runs (seeds 1-3)" if ref == "full" else "its own long run"
            ax.errorbar(x, r["diff_dehulled"], yerr=r["model_se_dehulled"], fmt="os"[j],
                        label=f"{form}, against {name}", capsize=3)
    ax.axhspan(-2, 2, color="0.9", label="target: within 2 pp")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xlabel("window, s of dehulling")
    ax.set_ylabel(f"millet % dehulled at {TIMES[-1]:g} s: model - DEM, pp")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
