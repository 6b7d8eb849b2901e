"""The kernel-state model (tadd_post.kernel_state) fed by the first 5, 10 and 15 s of
dehulling, against the full DEM: % removed at 60, 120 and 240 s and % dehulled per grain, and
the Kolmogorov-Smirnov distance of the hull left per kernel at 240 s; then which term moves the
answer (the shrinking, the bed's load, the kernels' persistent rates) and what the full DEM
says of each (its mean rate against time, the spread of its kernels' demand).

Targets: % removed within max(0.1 pp, 2 standard errors of the DEM mean), % dehulled within
2 pp, from a window of at most 15 s.

Run from the repository root, on run folders of decks/in.tadd (the default deck, 3 sorghum and
3 millet cups; the commands in validation/kernel_state/README.md):
    build/venv/bin/python validation/kernel_state/kernel_state_study.py \\
        --windows runs/kstate/win_s1 runs/kstate/win_s2 runs/kstate/win_s3 \\
        --full runs/kstate/full_s1 --accelerated runs/kstate/x4_s1 runs/kstate/x4_s2 \\
        runs/kstate/x4_s3
It writes results.csv, results.md, terms.csv, dem_diagnostics.csv and kernel_state.png here."""
import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "postproc"))

from tadd_post.errors import TaddPostError            # noqa: E402
from tadd_post.kernel_state import (DEHULLED_TOL, estimate, simulate,   # noqa: E402
                                    window_demand)
from tadd_post.runs import Run                        # noqa: E402

WINDOWS = (5.0, 10.0, 15.0)
TIMES = (60.0, 120.0, 240.0)
GRAINS = ("sorghum", "millet")
WINDOW_LAST = WINDOWS[-1]


def get_parser():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--windows", nargs="+", required=True, metavar="RUN_DIR",
                   help="window runs (unaccelerated, grain dumps every 0.1 s)")
    p.add_argument("--full", nargs="+", required=True, metavar="RUN_DIR",
                   help="unaccelerated full runs to 240 s")
    p.add_argument("--accelerated", nargs="*", default=[], metavar="RUN_DIR",
                   help="wear_speedup runs to 240 s (what make validate runs)")
    p.add_argument("--bootstrap", type=int, default=40, help="bootstrap replicates (40)")
    p.add_argument("--clones", type=int, default=16, help="Monte Carlo clones per kernel (16)")
    p.add_argument("--window-lengths", type=float, nargs="+", default=list(WINDOWS),
                   metavar="S", help="window lengths, s (5 10 15)")
    p.add_argument("--times", type=float, nargs="+", default=list(TIMES), metavar="S",
                   help="times compared, s (60 120 240); the last one's hull left is compared")
    p.add_argument("--out", default=str(HERE), help="folder of the tables and the plot")
    return p


def run_params(run: Run):
    info = run.info
    params = {"wear_scale": float(info.scale), "endosperm": float(info.extra["endosperm"])}
    hull = {g: float(info.extra[f"hull_cup{info.cups_of(g)[0]}"]) for g in info.grain_types}
    return params, hull


def grain_table(run):
    """The run's per-kernel removal and demand at every dump (run.grain_removal); of a run
    still going, its dumps so far (the times it has not reached are then left out)."""
    try:
        return run.grain_removal(snapshots=True)
    except TaddPostError:
        from tadd_post.analysis import grain_removal
        sn = run.snapshots()
        sn = sn[sn["step"] >= run.info.dehull_start_step].copy()
        sn["grain"] = sn["cup"].map(run.info.cups)
        sn.insert(1, "t_s", run.retention_time(sn["step"]))
        print(f"{run.run_dir}: not finished; its dumps to {sn['t_s'].max():g} s")
        return grain_removal(sn)


def demand_table(run):
    """grain_demand of the run, or of its dumps so far (:func:`grain_table`)."""
    g = grain_table(run)
    g = g[g["t_s"] >= 0]
    return pd.DataFrame({"run": str(run.run_dir), "cup": g["cup"], "grain": g["grain"],
                         "id": g["id"], "t_s": g["t_s"], "m0": g["initial_mass_kg"],
                         "demand": g["demand"] * run.info.speedup})


def dem_cups(runs, kind, times):
    """Per run, cup and time of ``times``: % removed (mass-weighted) and % dehulled of the DEM,
    each cup's values at its dumps interpolated linearly to the time (a run's dumps fall on
    its own clock, e.g. 59.5 s; the last time is the run's end, grains_final.txt); and the
    hull left per kernel at the last time."""
    rows, hulls = [], []
    for run in runs:
        _, hull = run_params(run)
        g = grain_table(run)
        for (cup, grain), c in g.groupby(["cup", "grain"]):
            h = hull[grain]
            per_t = []
            for t, ct in c.groupby("t_s"):
                m0 = ct["initial_mass_kg"].to_numpy(float)
                per_t.append((t, float(np.sum(ct["pct_removed"] * m0) / m0.sum()),
                              float(100.0 * np.mean(ct["hull_left_pct"]
                                                    <= 100.0 * DEHULLED_TOL * h + 1e-12))))
            tt, pr, pd_ = (np.array(x) for x in zip(*per_t))
            for t in times:
                if not tt[0] - 1e-6 <= t <= tt[-1] + 1e-6:
                    continue
                rows.append({"kind": kind, "run": str(run.run_dir), "cup": int(cup),
                             "grain": grain, "t_s": t, "pct_removed": float(np.interp(t, tt, pr)),
                             "pct_dehulled": float(np.interp(t, tt, pd_))})
            end = c[np.abs(c["t_s"] - times[-1]) < 1e-6]
            if len(end):
                hulls.append(end[["grain", "hull_left_pct"]].assign(kind=kind))
    return pd.DataFrame(rows), (pd.concat(hulls, ignore_index=True) if hulls else None)


def dem_mean(cups):
    out = cups.groupby(["kind", "grain", "t_s"]).agg(
        n=("pct_removed", "size"), dem_removed=("pct_removed", "mean"),
        sd_removed=("pct_removed", "std"), dem_dehulled=("pct_dehulled", "mean"),
        sd_dehulled=("pct_dehulled", "std")).reset_index()
    out["se_removed"] = out["sd_removed"] / np.sqrt(out["n"])
    out["se_dehulled"] = out["sd_dehulled"] / np.sqrt(out["n"])
    return out


def ks(a, b):
    """Two-sample Kolmogorov-Smirnov distance: the largest gap between the two empirical CDFs."""
    a, b = np.sort(np.asarray(a, float)), np.sort(np.asarray(b, float))
    x = np.concatenate([a, b])
    return float(np.max(np.abs(np.searchsorted(a, x, side="right") / len(a)
                               - np.searchsorted(b, x, side="right") / len(b))))


def dem_diagnostics(runs, states):
    """The full DEM's own terms: each grain's mean demand rate between dumps against the
    window's (the bed's evolution and the shrinking together), and the spread of its kernels'
    demand (sd of demand / cup mean) against the model's P + 2 K / t (and the same at the
    run's wear_speedup)."""
    rows = []
    for kind, run in runs:
        dem = demand_table(run)
        for grain, d in dem.groupby("grain"):
            st = states[grain]
            mu_w = float(st.cups["mean_rate"].mean())
            for cup, c in d.groupby("cup"):
                m = c.groupby("t_s")["demand"].mean()
                tt = m.index.to_numpy(float)
                for t in tt[tt > tt.min()]:
                    prev = tt[tt < t].max()
                    cc = c[np.isclose(c["t_s"], t)]
                    rel = cc["demand"] / cc["demand"].mean()
                    rows.append({"kind": kind, "run": str(run.run_dir), "grain": grain,
                                 "cup": int(cup),
                                 "t_s": t, "rate_rel_window": float(
                                     (m[t] - m[prev]) / (t - prev) / mu_w),
                                 "demand_sd_rel": float(rel.std(ddof=1)),
                                 "model_sd_rel": float(np.sqrt(st.persistent_var
                                                               + 2 * st.diffusion / t)),
                                 # an accelerated run's fast part adds up over its
                                 # simulated time, t / wear_speedup
                                 "model_sd_rel_at_speedup": float(np.sqrt(
                                     st.persistent_var
                                     + 2 * st.diffusion * run.info.speedup / t))})
    return pd.DataFrame(rows)


def acceleration(cups, runs):
    """The accelerated runs against the unaccelerated one of the same seed: per grain and time
    the difference of the cups' mean % removed and % dehulled (x4 - x1)."""
    seed = {str(r.run_dir): r.info.extra.get("seed") for r in runs}
    c = cups.assign(seed=cups["run"].map(seed))
    m = c.groupby(["kind", "seed", "grain", "t_s"])[["pct_removed", "pct_dehulled"]].mean()
    rows = []
    if "full" not in m.index.get_level_values(0) or \
            "accelerated" not in m.index.get_level_values(0):
        return pd.DataFrame(rows)
    full, acc = m.loc["full"], m.loc["accelerated"]
    for key in full.index.intersection(acc.index):
        rows.append({"seed": key[0], "grain": key[1], "t_s": key[2],
                     "x1_removed": full.loc[key, "pct_removed"],
                     "x4_removed": acc.loc[key, "pct_removed"],
                     "diff_removed": acc.loc[key, "pct_removed"] - full.loc[key, "pct_removed"],
                     "x1_dehulled": full.loc[key, "pct_dehulled"],
                     "x4_dehulled": acc.loc[key, "pct_dehulled"],
                     "diff_dehulled": acc.loc[key, "pct_dehulled"] - full.loc[key, "pct_dehulled"]})
    return pd.DataFrame(rows)


def main(argv=None):
    args = get_parser().parse_args(argv)
    out = Path(args.out)
    windows = [Run(d) for d in args.windows]
    full = [Run(d) for d in args.full]
    acc = [Run(d) for d in args.accelerated]
    params, hull = run_params(windows[0])
    TIMES = tuple(sorted(args.times))
    WINDOWS = tuple(sorted(args.window_lengths))
    if WINDOWS[-1] > TIMES[0]:
        raise SystemExit(f"--window-lengths: {WINDOWS[-1]:g} s is past the first time "
                         f"compared, {TIMES[0]:g} s")
    cups = [dem_cups(full, "full", TIMES)]
    if acc:
        cups.append(dem_cups(acc, "accelerated", TIMES))
    dem = dem_mean(pd.concat([c[0] for c in cups], ignore_index=True))
    dem_hull = pd.concat([c[1] for c in cups if c[1] is not None], ignore_index=True)
    ref_kind = "accelerated" if len(acc) >= 3 and len(full) < 3 else "full"
    win_all = window_demand(windows)
    # the model of each DEM reference is fed by the windows of that reference's seeds (the
    # same kernels), or by every window when none matches
    window_seed = {str(w.run_dir): w.info.extra.get("seed") for w in windows}
    all_windows = tuple(str(w.run_dir) for w in windows)
    feeds = {}
    for kind, rs in (("full", full), ("accelerated", acc)):
        if not rs:
            continue
        want = {r.info.extra.get("seed") for r in rs}
        same = tuple(w for w in all_windows if window_seed[w] in want)
        feeds[kind] = same or all_windows
    rows, hull_rows, states, curves = [], [], {}, []
    terms_times = TIMES
    model_hulls = {}
    global WINDOW_LAST
    WINDOW_LAST = WINDOWS[-1]
    for T in WINDOWS:
        win = win_all[win_all["t_s"] <= T + 1e-9]
        for grain in GRAINS:
            fitted = {}
            grid = tuple(np.arange(30.0, TIMES[-1] + 1e-9, 30.0))
            for wdirs in set(feeds.values()) | {all_windows}:
                st = estimate(win[win["run"].isin(wdirs)], grain)
                fitted[wdirs] = (st, simulate(st, sorted(set((T,) + TIMES + grid)), params,
                                              hull[grain], clones=args.clones, seed=int(T),
                                              bootstrap=args.bootstrap))
            st, res = fitted[all_windows]
            curves.append(res["mean"].assign(grain=grain, window_s=T))
            if T == WINDOWS[-1]:
                states[grain] = st
                model_hulls[grain] = res["hull_left"]["hull_left_pct"].to_numpy(float)
            for kind, wdirs in feeds.items():
                st, res = fitted[wdirs]
                m = res["mean"].set_index("t_s")
                model_hull = res["hull_left"]["hull_left_pct"].to_numpy(float)
                seeds = " ".join(str(window_seed[w]) for w in wdirs)
                dh = dem_hull[(dem_hull["grain"] == grain) & (dem_hull["kind"] == kind)]
                if len(dh):
                    n_model = len(st.kernels)
                    hull_rows.append({"grain": grain, "window_s": T, "against": kind,
                                      "window_seeds": seeds,
                                      "ks_hull_left_end": ks(model_hull, dh["hull_left_pct"]),
                                      # the two-sample KS's 5 % critical value, counting the
                                      # model's real kernels (its clones are not independent)
                                      "ks_5pct": 1.358 * np.sqrt((n_model + len(dh))
                                                                 / (n_model * len(dh)))})
                for t in TIMES:
                    r = dem[(dem["kind"] == kind) & (dem["grain"] == grain) & (dem["t_s"] == t)]
                    if r.empty:
                        continue
                    r = r.iloc[0]
                    tol = max(0.1, 2.0 * r["se_removed"])
                    dr = m.loc[t, "pct_removed"] - r["dem_removed"]
                    dd = m.loc[t, "pct_dehulled"] - r["dem_dehulled"]
                    rows.append({"grain": grain, "window_s": T, "t_s": t, "against": kind,
                                 "window_seeds": seeds, "n_dem_cups": int(r["n"]),
                                 "model_removed": m.loc[t, "pct_removed"],
                                 "model_se_removed": m.loc[t, "se_removed"],
                                 "dem_removed": r["dem_removed"],
                                 "dem_se_removed": r["se_removed"], "diff_removed": dr,
                                 "tol_removed": tol, "removed_ok": bool(abs(dr) <= tol),
                                 "model_dehulled": m.loc[t, "pct_dehulled"],
                                 "model_se_dehulled": m.loc[t, "se_dehulled"],
                                 "dem_dehulled": r["dem_dehulled"], "diff_dehulled": dd,
                                 "dehulled_ok": bool(abs(dd) <= 2.0)})
    res = pd.DataFrame(rows)
    ksd = pd.DataFrame(hull_rows)
    res.to_csv(out / "results.csv", index=False, float_format="%.5g")
    ksd.to_csv(out / "ks_hull_left.csv", index=False, float_format="%.4g")
    pd.concat([s.summary() for s in states.values()]).to_csv(out / "parameters.csv",
                                                             index=False, float_format="%.5g")
    pd.concat([s.acf for s in states.values()]).to_csv(out / "acf.csv", index=False,
                                                       float_format="%.5g")
    # which term: the 15 s window with each term changed
    variants = {"model": {}, "no shrinking": {"shrink": False}, "bed held": {"bed": False},
                "no persistent rates": {"persistent": False}, "beta 0": {"size_exponent": 0.0},
                "beta 3": {"size_exponent": 3.0}}
    terms = []
    for grain, st in states.items():
        for name, kw in variants.items():
            r = simulate(st, terms_times, params, hull[grain], clones=args.clones, seed=7, **kw)
            m = r["mean"].set_index("t_s")
            for t in terms_times:
                terms.append({"grain": grain, "variant": name, "t_s": t,
                              "model_removed": m.loc[t, "pct_removed"],
                              "model_dehulled": m.loc[t, "pct_dehulled"]})
    terms = pd.DataFrame(terms)
    ref = dem[dem["kind"] == ref_kind][["grain", "t_s", "dem_removed", "dem_dehulled"]]
    terms = terms.merge(ref, on=["grain", "t_s"], how="left")
    terms["diff_removed"] = terms["model_removed"] - terms["dem_removed"]
    terms["diff_dehulled"] = terms["model_dehulled"] - terms["dem_dehulled"]
    terms.to_csv(out / "terms.csv", index=False, float_format="%.5g")
    diag = dem_diagnostics([("full", r) for r in full] + [("accelerated", r) for r in acc],
                           states)
    diag.to_csv(out / "dem_diagnostics.csv", index=False, float_format="%.5g")
    dem.to_csv(out / "dem.csv", index=False, float_format="%.5g")
    acceleration(pd.concat([c[0] for c in cups], ignore_index=True), full + acc).to_csv(
        out / "acceleration.csv", index=False, float_format="%.5g")
    write_md(out / "results.md", res, ksd, dem, ref_kind, TIMES[-1])
    plot(out / "kernel_state.png", pd.concat(curves, ignore_index=True),
         pd.concat([c[0] for c in cups], ignore_index=True), model_hulls, dem_hull, TIMES[-1])
    print((out / "results.md").read_text())
    return 0


def write_md(path, res, ksd, dem, ref_kind, t_end):
    lines = ["| grain | window s | t s | against (window seeds) | model % removed | "
             "DEM % removed (cups) | diff pp | tol pp | ok | model % dehulled | DEM % dehulled | "
             "diff pp | ok |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in res.sort_values(["against", "grain", "t_s", "window_s"],
                                ascending=[True, False, True, True]).iterrows():
        lines.append(f"| {r.grain} | {r.window_s:g} | {r.t_s:g} | {r.against} "
                     f"({r.window_seeds}) | "
                     f"{r.model_removed:.3f} +- {r.model_se_removed:.3f} | "
                     f"{r.dem_removed:.3f} +- {r.dem_se_removed:.3f} ({r.n_dem_cups}) | "
                     f"{r.diff_removed:+.3f} | {r.tol_removed:.3f} | "
                     f"{'yes' if r.removed_ok else 'NO'} | {r.model_dehulled:.1f} | "
                     f"{r.dem_dehulled:.1f} | {r.diff_dehulled:+.1f} | "
                     f"{'yes' if r.dehulled_ok else 'NO'} |")
    lines += ["", f"| grain | window s | against (window seeds) | KS distance of hull left "
              f"per kernel, {t_end:g} s | its 5 % critical value |", "|---|---|---|---|---|"]
    for _, r in ksd.iterrows():
        lines.append(f"| {r.grain} | {r.window_s:g} | {r.against} ({r.window_seeds}) | "
                     f"{r.ks_hull_left_end:.3f} "
                     f"| {r.ks_5pct:.3f} |")
    lines += ["", f"Reference of the verdict: the {ref_kind} runs."]
    Path(path).write_text("\n".join(lines) + "\n")


def plot(path, curves, cups, model_hulls, dem_hull, t_end):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for ax, grain in zip(axes[1], GRAINS):
        for label, v in ((f"model, {WINDOW_LAST:g} s window", model_hulls.get(grain)),
                         ("DEM, unaccelerated", dem_hull[(dem_hull["grain"] == grain)
                                                         & (dem_hull["kind"] == "full")]
                          ["hull_left_pct"]),
                         ("DEM, x4", dem_hull[(dem_hull["grain"] == grain)
                                              & (dem_hull["kind"] == "accelerated")]
                          ["hull_left_pct"])):
            if v is None or len(v) == 0:
                continue
            x = np.sort(np.asarray(v, float))
            ax.step(x, np.arange(1, len(x) + 1) / len(x), where="post", label=label)
        ax.set_title(f"{grain}: hull left per kernel at {t_end:g} s")
        ax.set_xlabel("hull left, % of the kernel's initial mass")
        ax.set_ylabel("share of kernels at or below")
        ax.legend(fontsize=8)
    for ax, grain in zip(axes[0], GRAINS):
        for T, c in curves[curves["grain"] == grain].groupby("window_s"):
            ax.plot(c["t_s"], c["pct_removed"], "-", label=f"model, {T:g} s window")
        for kind, mk in (("full", "o"), ("accelerated", "s")):
            d = cups[(cups["grain"] == grain) & (cups["kind"] == kind)]
            if len(d):
                ax.plot(d["t_s"], d["pct_removed"], mk, mfc="none",
                        label=f"DEM cups, {'unaccelerated' if kind == 'full' else 'x4'}")
        ax.set_title(grain)
        ax.set_xlabel("retention time, s")
        ax.set_ylabel("% removed")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    sys.exit(main())
