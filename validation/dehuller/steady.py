"""The dehuller's slice milled until torque and removal are steady: per revolution, per zone.

Reads a run of decks/dehuller/in.slice (its torque.txt, removal.txt and, with -var
kernels_every, kernels_every.txt) and gives, per revolution of the shaft: the torque on the
discs and shaft and on the barrel, the power, the removal rate (% of the charge per s) and the
removal on each mesh. Steady, and from when: the revolutions from an onset on (at least half the run) are steady
when the mean of their last half is within 2 standard errors of the mean of the quarter before
it (the standard errors from batch means over revolutions), for the torque on the discs and
shaft and for the removal rate alike; the onset is the first revolution from which that holds,
the run steady from the quarter after it (the first quarter is not tested).
Over the steady part: each kernel's removal rate by zone of the slice (disc faces, rims,
between the discs, barrel, end plates, beyond the discs) and the power per tonne held.
Writes, in --out: steady_revolutions.csv, steady_verdict.csv, steady_zones.csv,
steady_results.csv (tidy), steady.png (running means with their bands). README.md, "A steady
slice", says what they mean.

    build/liggghts-abrasion -in decks/dehuller/in.slice -var out runs/steady -var milling 2 -var kernels_every 0.01
    build/venv/bin/python validation/dehuller/steady.py --run-dir runs/steady
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import math
import sys
from pathlib import Path
from typing import Dict, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from tadd_post import readers  # noqa: E402
from tadd_post.errors import FileFormatError  # noqa: E402
from tadd_post.readers.log import read_loop_times  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
# the slice's study, for its readers of the run's tables by the model's column names
_spec = importlib.util.spec_from_file_location("dehuller_study", HERE / "study.py")
study = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(study)

# the zones of the slice, in the order a kernel is given to the first that holds it
ZONES = ("rim", "disc_face", "end_plate", "barrel", "between_discs", "beyond_discs")
# the quantities whose steadiness decides the verdict
DECIDING = ("torque_driven_n_m", "removal_pct_per_s")


# ---- the arithmetic of steadiness (tests/dehuller/test_steady.py checks it) --------------------
def batch_means_se(values: Sequence[float], batch: int = 1) -> float:
    """Standard error of the mean of a series from the means of consecutive batches of `batch`
    values (a partial last batch is left out): sd(batch means, ddof 1) / sqrt(batches). NaN
    with fewer than 2 batches."""
    x = np.asarray(values, dtype=float)
    if batch < 1:
        raise ValueError(f"batch_means_se: batch must be >= 1, got {batch}")
    k = len(x) // batch
    if k < 2:
        return float("nan")
    means = x[:k * batch].reshape(k, batch).mean(axis=1)
    return float(means.std(ddof=1) / math.sqrt(k))


def steady_test(values: Sequence[float], batch: int = 1, z_max: float = 2.0) -> dict:
    """Is a series of revolution values steady: the mean of its last half within z_max standard
    errors (batch means, combined in quadrature) of the mean of the quarter before it? The
    first quarter is the run-in, left out of the comparison. Returns the means, standard
    errors, z and steady (False, with the reason, when a part has fewer than 2 batches)."""
    x = np.asarray(values, dtype=float)
    n = len(x)
    q = n // 4
    quarter, half = x[q:2 * q], x[n - n // 2:]
    se_q, se_h = batch_means_se(quarter, batch), batch_means_se(half, batch)
    out = {"n": n, "quarter_mean": float(quarter.mean()) if len(quarter) else float("nan"),
           "half_mean": float(half.mean()) if len(half) else float("nan"),
           "quarter_se": se_q, "half_se": se_h, "z": float("nan"), "steady": False,
           "reason": ""}
    if not (np.isfinite(se_q) and np.isfinite(se_h)):
        out["reason"] = f"too short: {n} values give fewer than 2 batches of {batch} a part"
        return out
    se = math.hypot(se_q, se_h)
    diff = out["half_mean"] - out["quarter_mean"]
    out["z"] = diff / se if se > 0 else (0.0 if diff == 0 else math.copysign(math.inf, diff))
    out["steady"] = bool(abs(out["z"]) <= z_max)
    out["reason"] = "" if out["steady"] else f"last half {abs(out['z']):.2f} standard errors from the quarter before it"
    return out


def steady_onset(values, batch: int = 1, z_max: float = 2.0, min_values: int = 16) -> dict:
    """The first index (onset) from which a series passes steady_test, the tail tested at least
    half the series and min_values long; given several series (rows of a 2-D array, of one
    length), the first from which all do. The test leaves the tail's first quarter out as a
    run-in, so the series is steady from steady_from = onset + a quarter of the tail. onset and
    steady_from -1, steady False when there is none; the test's numbers are those of the first
    series (at the onset, or over the whole series)."""
    x = np.atleast_2d(np.asarray(values, dtype=float))
    n = x.shape[1]
    shortest = max(min_values, (n + 1) // 2)
    for start in range(0, max(n - shortest + 1, 0)):
        tests = [steady_test(row[start:], batch, z_max) for row in x]
        if all(t["steady"] for t in tests):
            return {"onset": start, "steady_from": start + (n - start) // 4, **tests[0]}
    whole = steady_test(x[0], batch, z_max)
    whole.update(onset=-1, steady_from=-1, steady=False)
    whole["reason"] = (f"too short: {n} values, fewer than {min_values}" if n < min_values
                       else f"no onset leaves a steady tail of half the series ({shortest} values)")
    return whole


def running_mean_band(values: Sequence[float], batch: int = 1) -> pd.DataFrame:
    """The running mean of a series and its standard error (batch means of the values so far):
    n mean se."""
    x = np.asarray(values, dtype=float)
    rows = [{"n": k, "mean": float(x[:k].mean()), "se": batch_means_se(x[:k], batch)}
            for k in range(1, len(x) + 1)]
    return pd.DataFrame(rows)


def rate_statistics(rates: Sequence[float]) -> Dict[str, float]:
    """mean sd cv p10 p50 p90 p99 n, and the fraction at zero, of a set of rates."""
    r = np.asarray(rates, dtype=float)
    if len(r) == 0:
        out = {k: float("nan") for k in ("mean", "sd", "cv", "p10", "p50", "p90", "p99", "zero_fraction")}
        out["n"] = 0
        return out
    mean, sd = float(r.mean()), float(r.std(ddof=1)) if len(r) > 1 else float("nan")
    out = {"mean": mean, "sd": sd, "cv": sd / mean if mean > 0 else float("nan")}
    for p in (10, 50, 90, 99):
        out[f"p{p}"] = float(np.percentile(r, p))
    out["zero_fraction"] = float((r == 0).mean())
    out["n"] = int(len(r))
    return out


# ---- the run's tables, per revolution ----------------------------------------------------------
def geometry(path: Path) -> Dict[str, float]:
    values = {}
    for line in path.read_text().splitlines():
        words = line.split()
        if len(words) >= 4 and words[0] == "variable" and words[2] == "equal":
            values[words[1].replace("mesh_dh_", "")] = float(words[3])
    return values


def revolutions(run: Path) -> pd.DataFrame:
    """Per whole revolution of the shaft: revolution t_start_s t_end_s and the torques, power,
    removal rates (wide; tidied by main). torque.txt's lines are means over their interval, so
    the interval must divide the revolution."""
    info = readers.read_key_values(run / "run_info.txt", "run_info file")
    dt, start = float(info["dt_s"]), int(info["milling_start_step"])
    omega = float(info["omega_rad_s"])
    period = 2 * math.pi / omega
    tq = study.read_table(run, "torque.txt")
    rem = study.read_table(run, "removal.txt")
    mass0 = float(study.read_kernels(run, "kernels_start.txt")["mass"].sum())
    t_tq = (tq["step"].to_numpy() - start) * dt
    interval = float(np.diff(np.concatenate([[0.0], t_tq])).mean()) if len(t_tq) else float("nan")
    per_rev = period / interval
    if len(t_tq) == 0 or abs(per_rev - round(per_rev)) > 1e-6:
        raise FileFormatError(run / "torque.txt", f"its interval ({interval:g} s, -var out_every) "
                                                  f"does not divide the revolution ({period:g} s at {info['rpm']} rpm)")
    per_rev = int(round(per_rev))
    n_rev = len(t_tq) // per_rev
    if n_rev < 1:
        raise FileFormatError(run / "torque.txt", f"{len(t_tq)} lines: not one whole revolution "
                                                  f"({per_rev} lines of {interval:g} s)")

    def by_rev(col: np.ndarray) -> np.ndarray:
        return col[:n_rev * per_rev].reshape(n_rev, per_rev).mean(axis=1)

    out = pd.DataFrame({"revolution": np.arange(1, n_rev + 1),
                        "t_start_s": np.arange(n_rev) * period, "t_end_s": np.arange(1, n_rev + 1) * period})
    # the motor drives the discs and the shaft: their torque is the kernels' on them, negative
    out["torque_driven_n_m"] = -by_rev((tq["disc_1_n_m"] + tq["disc_2_n_m"] + tq["shaft_n_m"]).to_numpy())
    out["torque_barrel_n_m"] = by_rev(tq["barrel_n_m"].to_numpy())
    out["torque_end_plates_n_m"] = by_rev((tq["end_lo_n_m"] + tq["end_hi_n_m"]).to_numpy())
    out["power_w"] = omega * out["torque_driven_n_m"]
    # removal: cumulative since the milling began, at each line's step; at the revolutions'
    # ends by interpolation (0 at the start)
    t_rem = np.concatenate([[0.0], (rem["step"].to_numpy() - start) * dt])
    edges = np.arange(n_rev + 1) * period
    if t_rem[-1] < edges[-1] - 1e-9:
        n_rev = int(np.searchsorted(edges, t_rem[-1] + 1e-9)) - 1
        out, edges = out.iloc[:n_rev].copy(), edges[:n_rev + 1]
    sources = {"removal": "removed_kg", "kernel_kernel": "kernel_kernel_kg"}
    sources.update({m: f"{m}_kg" for m in study.meshes()})
    for name, col in sources.items():
        cum = np.interp(edges, t_rem, np.concatenate([[0.0], rem[col].to_numpy()]))
        key = "removal_pct_per_s" if name == "removal" else f"removal_{name}_pct_per_s"
        out[key] = 100 * np.diff(cum) / mass0 / period
    out.attrs.update(period_s=period, omega=omega, charge_kg=mass0, lines_per_revolution=per_rev)
    return out


def zone_of(x: np.ndarray, rho: np.ndarray, r: np.ndarray, g: Dict[str, float]) -> np.ndarray:
    """The zone of each kernel at its position (x along the shaft, rho from its axis, r its
    radius), the first of ZONES that holds it: in a disc's plane beyond its rim (rim); within a
    kernel's diameter of a disc's face (disc_face); of an end plate (end_plate); of the barrel
    (barrel); else between the discs or beyond them, towards the end plates."""
    s, t, rd, rb = g["disc_spacing"], g["disc_thickness"], g["disc_radius"], g["barrel_radius"]
    gap = np.minimum(np.abs(x + s / 2), np.abs(x - s / 2)) - t / 2  # axial gap to the nearer disc
    zone = np.where(np.abs(x) < s / 2 - t / 2, "between_discs", "beyond_discs").astype(object)
    zone[rho > rb - 2 * r] = "barrel"
    zone[np.abs(x) > s - 2 * r] = "end_plate"
    zone[(gap >= 0) & (gap < 2 * r) & (rho < rd)] = "disc_face"
    zone[(gap < 0) & (rho >= rd)] = "rim"
    return zone


def kernel_intervals(run: Path, g: Dict[str, float]) -> pd.DataFrame:
    """From kernels_every.txt: each kernel over each interval between snapshots: id t_start_s
    t_end_s zone (where it was at the interval's start) rate_pct_per_s (% of its initial mass
    per s) removed_kg (in the interval)."""
    path = run / "kernels_every.txt"
    if not path.exists():
        raise FileNotFoundError(f"{path}: no kernel snapshots; run the deck with -var kernels_every S")
    info = readers.read_key_values(run / "run_info.txt", "run_info file")
    dt, start = float(info["dt_s"]), int(info["milling_start_step"])
    d = readers.read_dump(path).rename(columns=study.slice_deck().output("kernels_every.txt").tidy_names())
    steps = np.sort(d["step"].unique())
    frames = []
    for a, b in zip(steps[:-1], steps[1:]):
        s0 = d[d["step"] == a].set_index("id")
        s1 = d[d["step"] == b].set_index("id").reindex(s0.index)
        zone = zone_of(s0["x"].to_numpy(), np.hypot(s0["y"], s0["z"]).to_numpy(),
                       s0["radius"].to_numpy(), g)
        span = (b - a) * dt
        frames.append(pd.DataFrame({"id": s0.index.to_numpy(), "t_start_s": (a - start) * dt,
                                    "t_end_s": (b - start) * dt, "zone": zone,
                                    "rate_pct_per_s": (s1["pct_removed"] - s0["pct_removed"]).to_numpy() / span,
                                    "removed_kg": (s1["removed_kg"] - s0["removed_kg"]).to_numpy()}))
    return pd.concat(frames, ignore_index=True)


def zone_table(ki: pd.DataFrame, t0: float) -> pd.DataFrame:
    """Per zone (and all), over the intervals that start at or after t0: each kernel-interval's
    rate statistics, the zone's share of the kernel-intervals and of the mass removed: tidy
    zone statistic value."""
    steady = ki[ki["t_start_s"] >= t0 - 1e-12]
    total = steady["removed_kg"].sum()
    rows = []
    for zone in ZONES + ("all",):
        part = steady if zone == "all" else steady[steady["zone"] == zone]
        stats = rate_statistics(part["rate_pct_per_s"].to_numpy())
        stats["occupancy"] = len(part) / len(steady) if len(steady) else float("nan")
        stats["removal_share"] = part["removed_kg"].sum() / total if total > 0 else float("nan")
        rows += [{"zone": zone, "statistic": k, "value": v} for k, v in stats.items()]
    # each kernel's own rate over the whole steady part, whichever zones it passed
    per_kernel = steady.groupby("id")["rate_pct_per_s"].mean()
    rows += [{"zone": "kernel_over_steady_part", "statistic": k, "value": v}
             for k, v in rate_statistics(per_kernel.to_numpy()).items()]
    return pd.DataFrame(rows)


def torque_balance(run: Path, results: Dict[str, float], t0: float) -> Dict[str, float]:
    """The charge's torque balance about the shaft over the steady part: the discs and shaft
    drive it, the barrel and end plates hold it back, and its weight, lifted to the side the
    discs turn it to (y of its centre of mass > 0), pulls it back by M g y_cm (a steady charge
    gains no angular momentum, so the four sum to about 0). The kernels' masses at the milling's
    start (they lose under 0.1 % of it in seconds)."""
    info = readers.read_key_values(run / "run_info.txt", "run_info file")
    dt, start = float(info["dt_s"]), int(info["milling_start_step"])
    mass = study.read_kernels(run, "kernels_start.txt").set_index("id")["mass"]
    d = readers.read_dump(run / "kernels_every.txt")
    d = d[(d["step"] - start) * dt >= t0 - 1e-12]
    d = d.assign(my=d["id"].map(mass) * d["y"])
    y_cm = float((d.groupby("step")["my"].sum() / mass.sum()).mean())
    gravity = 9.81 * float(mass.sum()) * y_cm
    ends = results["torque_end_plates_n_m_mean"]
    return {"y_cm_m": y_cm, "torque_gravity_n_m": gravity,
            "torque_balance_n_m": results["torque_driven_n_m_mean"] - results["torque_barrel_n_m_mean"] - ends - gravity}


def cost(run: Path, milling_s: float) -> Dict[str, float]:
    """The milling stage's wall time per simulated s (log.liggghts' last Loop time) and, when
    the run folder holds timing.json (study.py's, or {"cpu_s": ..., "wall_s": ...} measured
    around the run), its CPU per simulated s, the CPU shared out by the stages' loop times."""
    loops = read_loop_times(run / "log.liggghts")
    mill = loops.iloc[-1]
    out = {"wall_per_sim_s": float(mill["loop_s"]) / milling_s,
           "core_s_per_particle_step_wall": float(mill["loop_s"]) / (mill["steps"] * mill["atoms"])}
    timing = run / "timing.json"
    if timing.exists():
        t = json.loads(timing.read_text())
        cpu_mill = float(t["cpu_s"]) * float(mill["loop_s"]) / float(loops["loop_s"].sum())
        out["cpu_per_sim_s"] = cpu_mill / milling_s
        out["cpu_share_of_a_core"] = float(t["cpu_s"]) / float(t["wall_s"])
        out["core_s_per_particle_step"] = cpu_mill / (mill["steps"] * mill["atoms"])
    return out


def plot(revs: pd.DataFrame, verdict: pd.DataFrame, batch: int, out: Path) -> None:
    panels = (("torque_driven_n_m", "torque on the discs and shaft, N m"),
              ("torque_barrel_n_m", "torque on the barrel, N m"),
              ("removal_pct_per_s", "removal, % of the charge per s"))
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    for a, (col, label) in zip(ax, panels):
        v = revs[col].to_numpy()
        band = running_mean_band(v, batch)
        a.plot(revs["revolution"], v, ".", color="0.6", ms=3, label="each revolution")
        a.plot(band["n"], band["mean"], color="C0", label="running mean")
        a.fill_between(band["n"], band["mean"] - 2 * band["se"], band["mean"] + 2 * band["se"],
                       color="C0", alpha=0.25, label="+/- 2 standard errors")
        row = verdict[verdict["quantity"] == col].iloc[0]
        if row["steady_from_revolution"] > 0:
            first = int(row["steady_from_revolution"])
            a.axvline(first, color="C3", ls="--", lw=0.8, label="steady from")
            tb = running_mean_band(v[first - 1:], batch)
            a.plot(tb["n"] + first - 1, tb["mean"], color="C3", lw=1, label="running mean from there")
            a.fill_between(tb["n"] + first - 1, tb["mean"] - 2 * tb["se"], tb["mean"] + 2 * tb["se"],
                           color="C3", alpha=0.15)
        a.set_xlabel("revolution of the shaft")
        a.set_ylabel(label)
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "steady.png", dpi=120)
    plt.close(fig)


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run-dir", type=Path, default=ROOT / "runs" / "steady",
                   help="a run folder of decks/dehuller/in.slice (with -var kernels_every for the zones)")
    p.add_argument("--out", type=Path, default=HERE, help="folder for the tables and the plot")
    p.add_argument("--geometry", type=Path, default=ROOT / "meshes" / "dehuller" / "geometry.in",
                   help="the slice's geometry.in (the barrel radius, not in run_info.txt)")
    p.add_argument("--batch", type=int, default=1, help="revolutions per batch of the batch means")
    p.add_argument("--z-max", type=float, default=2.0, help="standard errors the last half may be off")
    p.add_argument("--min-revolutions", type=int, default=16,
                   help="the fewest revolutions a steady tail may have")
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = get_parser().parse_args(argv)
    if args.batch < 1:
        raise SystemExit(f"steady.py: --batch must be >= 1, got {args.batch}")
    if args.min_revolutions < 8:
        raise SystemExit(f"steady.py: --min-revolutions must be >= 8 (2 batches in a tail's quarter), got {args.min_revolutions}")
    if args.z_max <= 0:
        raise SystemExit(f"steady.py: --z-max must be > 0, got {args.z_max}")
    if not (args.run_dir / "run_info.txt").exists():
        raise SystemExit(f"steady.py: --run-dir {args.run_dir}: no run_info.txt (not a run of the slice)")
    revs = revolutions(args.run_dir)
    period, charge = revs.attrs["period_s"], revs.attrs["charge_kg"]
    quantities = [c for c in revs.columns if c not in ("revolution", "t_start_s", "t_end_s")]
    tidy = revs.melt(id_vars=["revolution", "t_start_s", "t_end_s"], value_vars=quantities,
                     var_name="quantity", value_name="value")
    tidy.to_csv(args.out / "steady_revolutions.csv", index=False)
    rows = []
    for q in quantities:
        v = revs[q].to_numpy()
        o = steady_onset(v, args.batch, args.z_max, args.min_revolutions)
        tail = v[o["steady_from"]:] if o["steady"] else v
        lag1 = float(np.corrcoef(tail[:-1], tail[1:])[0, 1]) if len(tail) > 2 else float("nan")
        rows.append({"quantity": q, "steady": o["steady"], "onset_revolution": o["onset"] + 1,
                     "steady_from_revolution": o["steady_from"] + 1,
                     "steady_from_s": o["steady_from"] * period if o["steady"] else float("nan"),
                     "revolutions": len(v), "steady_revolutions": len(tail) if o["steady"] else 0,
                     "mean": float(tail.mean()), "se": batch_means_se(tail, args.batch),
                     "se_batch_4": batch_means_se(tail, 4 * args.batch), "lag1_autocorrelation": lag1,
                     "quarter_mean": o["quarter_mean"], "half_mean": o["half_mean"], "z": o["z"],
                     "reason": o["reason"]})
    verdict = pd.DataFrame(rows)
    verdict.to_csv(args.out / "steady_verdict.csv", index=False)
    joint = steady_onset(revs[list(DECIDING)].to_numpy().T, args.batch, args.z_max, args.min_revolutions)
    steady = bool(joint["steady"])
    onset = joint["steady_from"] + 1 if steady else 0
    t0 = joint["steady_from"] * period if steady else float("nan")
    info = readers.read_key_values(args.run_dir / "run_info.txt", "run_info file")
    results = {"steady": steady, "steady_from_revolution": onset, "steady_from_s": t0,
               "tested_from_revolution": joint["onset"] + 1, "z_torque_driven": joint["z"],
               "revolutions": len(revs), "period_s": period, "charge_kg": charge}
    part = revs[revs["revolution"] >= onset] if steady else revs
    for q in ("torque_driven_n_m", "torque_barrel_n_m", "torque_end_plates_n_m", "power_w", "removal_pct_per_s"):
        results[f"{q}_mean"] = float(part[q].mean())
        results[f"{q}_se"] = batch_means_se(part[q].to_numpy(), args.batch)
    results["power_kw_per_t_held"] = results["power_w_mean"] / 1000 / (charge / 1000)
    results["power_kw_per_t_held_se"] = results["power_w_se"] / 1000 / (charge / 1000)
    for m in list(study.meshes()) + ["kernel_kernel"]:
        results[f"share_{m}"] = float(part[f"removal_{m}_pct_per_s"].sum() / part["removal_pct_per_s"].sum())
    results.update(cost(args.run_dir, float(info["milling_s"])))
    zones_done = (args.run_dir / "kernels_every.txt").exists()
    if zones_done:
        results.update(torque_balance(args.run_dir, results, t0 if steady else 0.0))
        ki = kernel_intervals(args.run_dir, geometry(args.geometry))
        zt = zone_table(ki, t0 if steady else 0.0)
        zt.to_csv(args.out / "steady_zones.csv", index=False)
    pd.DataFrame([{"quantity": k, "value": v} for k, v in results.items()]).to_csv(
        args.out / "steady_results.csv", index=False)
    plot(revs, verdict, args.batch, args.out)
    print(verdict[["quantity", "steady", "steady_from_revolution", "steady_from_s", "mean", "se", "z", "lag1_autocorrelation"]].to_string(index=False))
    print(f"verdict: {'steady' if steady else 'not steady'}"
          + (f" from revolution {onset} ({t0:.3g} s of milling)" if steady else "")
          + f"; power {results['power_w_mean']:.3g} +/- {results['power_w_se']:.2g} W, "
          f"{results['power_kw_per_t_held']:.3g} kW per tonne held; removal "
          f"{results['removal_pct_per_s_mean']:.4g} +/- {results['removal_pct_per_s_se']:.2g} %/s")
    if zones_done:
        wide = zt.pivot(index="zone", columns="statistic", values="value")
        print(wide[["occupancy", "removal_share", "mean", "sd", "cv", "p50", "p90", "p99"]].to_string())
    return 0


if __name__ == "__main__":
    sys.exit(main())
