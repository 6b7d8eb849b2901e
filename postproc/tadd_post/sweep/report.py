"""The sweep report: ``DIR/sweep_report.md`` with its tables (``sweep_table.csv``,
``sweep_fits.csv``) and plots (``plots/sweep_<parameter>.png``)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import List, Optional

import numpy as np
import pandas as pd

from .fits import fit_predict, fit_table, paper_fit, paper_predict, paper_units_table, ratio_table
from .results import case_means, collect
from .runner import _now
from .errors import SweepError
from .folders import read_plan
from .parameters import PARAMETERS


def plot_parameter(table: pd.DataFrame, fits: pd.DataFrame, parameter: str, path) -> Path:
    """Three panels against one parameter, one colour per grain: rate of material removal
    (replicates as small dots, case means joined, our fit in the paper's form as a line, the
    paper's equation as a dashed line scaled to our mean so that only its shape is compared;
    log axis for the ln-linear forms), mean grain-disk contacts, mean shear stress."""
    from .. import plots
    plt = plots.plt
    p = PARAMETERS[parameter]
    d = table[table["parameter"] == parameter]
    means = case_means(d)
    fig, axes = plt.subplots(1, 3, figsize=(16.5, 4.6))
    ax = axes[0]
    for k, (grain, dg) in enumerate(d.groupby("grain", sort=False)):
        c = plots._colour(grain, k)
        mg = means[means["grain"] == grain]
        ax.plot(dg["value"], dg["rate_pct_per_s"], ".", color=c, alpha=0.5, ms=6)
        ax.plot(mg["value"], mg["rate_mean"], "o", color=c, ms=7, label=f"{grain}: mean of replicates")
        xs = np.linspace(mg["value"].min(), mg["value"].max(), 200)
        fr = fits[(fits["grain"] == grain) & (fits["parameter"] == parameter)]
        if len(fr) and fr.iloc[0]["our_coefficients"] != "-":
            r = fr.iloc[0]
            coef = {k2[4:]: r[k2] for k2 in fr.columns
                    if k2.startswith("our_") and k2[4:] in ("b0", "b1", "c0", "c1", "c2", "c3")
                    and pd.notna(r[k2])}
            ax.plot(xs, fit_predict({"coef": coef}, p.form, xs * p.to_fit), "-", color=c, lw=1.5,
                    label=f"{grain}: fit {r['form']} (R² {r['our_r2']:.3f})")
        pp = paper_predict(p, grain, xs * p.to_fit)
        if pp is not None and np.all(np.isfinite(pp)) and np.mean(pp) != 0:
            k_scale = float(mg["rate_mean"].mean() / np.mean(paper_predict(p, grain, mg["value"] * p.to_fit)))
            ax.plot(xs, pp * k_scale, "--", color=c, lw=1, alpha=0.8,
                    label=f"{grain}: paper eq {paper_fit(p, grain)['eq']}, shape (x {k_scale:.3g})")
    if p.form == "ln_linear" and (d["rate_pct_per_s"] > 0).all():
        ax.set_yscale("log")
    ax.set_xlabel(p.label if parameter != "shear_modulus" else "modulus of rigidity G (Pa)")
    ax.set_ylabel("rate of material removal S (% per s)")
    ax.set_title(f"rate of removal vs {parameter}")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    for ax, col, ylabel in ((axes[1], "mean_disk_contacts", "mean grain-disk contacts per cup"),
                            (axes[2], "mean_shear_stress_pa", "mean shear stress on sliding contacts (Pa)")):
        for k, (grain, dg) in enumerate(d.groupby("grain", sort=False)):
            c = plots._colour(grain, k)
            m = dg.groupby("value")[col].mean()
            ax.plot(dg["value"], dg[col], ".", color=c, alpha=0.5)
            ax.plot(m.index, m.to_numpy(), "o-", color=c, label=grain)
        ax.set_xlabel(p.label if parameter != "shear_modulus" else "modulus of rigidity G (Pa)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return plots._save(fig, path)


def write_report(out_dir, output: Optional[os.PathLike] = None) -> Path:
    """``DIR/sweep_report.md`` with ``sweep_table.csv``, ``sweep_fits.csv`` and
    ``plots/sweep_<parameter>.png``; returns the report's path. Runs that are not done are
    listed, not used."""
    from ..report import fmt, md_table
    out_dir = Path(out_dir)
    plan = read_plan(out_dir)
    table, missing = collect(out_dir)
    missing = list(dict.fromkeys(missing))
    if table.empty:
        raise SweepError(f"{out_dir}: no finished run yet ({len(missing)} planned): run "
                         "'tadd-post sweep run' first")
    fits = fit_table(table)
    report = Path(output) if output is not None else out_dir / "sweep_report.md"
    table.to_csv(out_dir / "sweep_table.csv", index=False)
    fits.to_csv(out_dir / "sweep_fits.csv", index=False)
    plot_paths = [plot_parameter(table, fits, prm, report.parent / "plots" / f"sweep_{prm}.png")
                  for prm in dict.fromkeys(table["parameter"])]
    runs = table.drop_duplicates(["run", "replicate"])
    walls = runs["wall_s"].to_numpy(float)
    same = [c for c in plan["cases"] if c.get("same_as")]
    L: List[str] = [f"# Sweep {plan['name']}", ""]
    L += ["## Sweep", "",
          f"- file: `{plan['sweep_file']}`; deck `{plan['deck']}` (the runs used the sweep's "
          f"copy `{plan.get('deck_copy') or '-'}`, sha256 {str(plan.get('deck_sha256'))[:12]}), "
          f"np {plan['np']} per run",
          f"- grains: {', '.join(plan['grains'])}, in cups {' '.join(map(str, plan['cups']))} "
          "(each run's filled cups all hold the same grain; the others are empty)",
          f"- replicates: seeds {' '.join(map(str, plan['seeds']))}; retention "
          f"{fmt(plan['retention']) if plan['retention'] is not None else 'varied'} s",
          "- varied (one at a time, the others at the deck's defaults): " +
          "; ".join(f"{k} = {', '.join(fmt(v) for v in vals)}"
                    + (f" {PARAMETERS[k].unit}" if PARAMETERS[k].unit != "-" else "")
                    for k, vals in plan["vary"].items()),
          "- fixed: " + (", ".join(f"{k} = {v}" for k, v in plan["fixed"].items()) or "none"),
          "- the same run serves several cases (equal options): " +
          (", ".join(f"{c['name']} = {c['same_as']}" for c in same) or "none"),
          f"- runs done: {len(runs)} of {len(runs) + len(missing)}; wall time of the runs: "
          f"{fmt(np.nansum(walls) / 60)} min in total, {fmt(np.nanmean(walls))} s each on average",
          ""]
    if missing:
        L += [f"Not done (left out): {', '.join(missing)}", ""]
    L += ["## Runs", "",
          "One row per case and replicate. rate S: slope a of Y = a t + b (eq 20) fitted to the % "
          "removed of all the grain's cups over the dehulling; cup sd: spread of that slope over "
          "the cups; contacts: grains on the disk per cup (contacts.txt), mean over cups and "
          "samples; shear: mean of f_wear[6] (mean tau on sliding contacts) over the dehulling "
          "thermo rows of log.liggghts.", ""]
    show = table[["grain", "parameter", "value", "unit", "replicate", "rate_pct_per_s", "rate_r2",
                  "rate_cup_sd", "pct_removed_end", "mean_disk_contacts", "mean_shear_stress_pa"]]
    L += [md_table(show, ["grain", "parameter", "value", "unit", "rep", "rate S (%/s)", "R² (eq 20)",
                          "cup sd (%/s)", "% removed at end", "disk contacts", "shear stress (Pa)"]),
          ""]
    L += ["## Fits in the paper's forms", "",
          "Fitted to the case means (mean over replicates), our rate S in % per second. x: G in "
          "MPa, disk speed r in rad/s (rpm x 2 pi / 60), mu. R² of ln S for the ln-linear forms. "
          "The paper's coefficients (data/experiments/sweep_fits.csv) give S in % per minute for "
          "eqs 21-24 (printed as % per second); eqs 25-26 fit Table 3 in no unit: compare their "
          "direction only. The next section puts both in the same units.", ""]
    L += [md_table(fits[["grain", "parameter", "form", "n", "our_coefficients", "our_r2",
                         "paper_eq", "paper_coefficients", "paper_r2", "our_trend", "paper_trend",
                         "agrees", "paper_eq_trend"]],
                   ["grain", "parameter", "form", "n", "ours", "R²", "paper eq", "paper",
                    "paper R²", "our trend", "paper's text", "agrees",
                    "paper's eq over these values"], digits=4), ""]
    notes = fits[fits["note"].astype(str) != ""]
    for r in notes.itertuples(index=False):
        L.append(f"- {r.grain}, {r.parameter}: {r.note}")
    if len(notes):
        L.append("")
    L += units_section(table)
    L += ["## Plots", ""]
    for pth in plot_paths:
        L.append(f"![{pth.stem}]({os.path.relpath(pth, report.parent)})")
    L += ["", f"Tables: `sweep_table.csv`, `sweep_fits.csv`. Written by tadd-post sweep report, "
              f"{_now()}.", ""]
    report.write_text("\n".join(L))
    return report


def units_section(table: pd.DataFrame) -> List[str]:
    """The paper's fits beside ours in % per second and % per minute, and the rate ratios."""
    from ..report import md_table
    units = paper_units_table(table)
    ratios = ratio_table(table)
    L = ["## The paper's fits in consistent units", "",
         "Our rate (case mean) and the paper's equation at the same value, both in % per second "
         "and in % per minute. Eqs 21-24 are printed as \"% per second\" but their numbers are % "
         "per minute (eq 21 at G = 1000 MPa gives e^0.9 = 2.46 %/min = 0.041 %/s, Table 3's "
         "a = 0.04 %/s); eqs 25-26 give 38.7 and 47.7 at mu = 0.65, which fit Table 3 in no "
         "unit: only their direction is compared (data/experiments/README.md).", ""]
    if units.empty:
        L += ["No case of this sweep has a paper fit (G, disk speed, disk friction).", ""]
    else:
        L += [md_table(units, ["grain", "parameter", "value", "unit", "paper eq", "ours (%/s)",
                               "ours (%/min)", "paper (%/min)", "paper (%/s)", "paper / ours",
                               "note"], digits=4), ""]
    L += ["### Rate ratios", "",
          "Whether the rate levels off above 1500 rpm (the paper: \"no significant increase\"; "
          "eq 23 gives +0.7 % from 1500 to 2000 rpm) and how strongly the modulus of rigidity "
          "acts (eqs 21-22: e^3 = 20 for sorghum, e^1.5 = 4.5 for millet). A ratio has no unit, "
          "so the paper's is its equation's whatever unit its numbers are in. Ours from the case "
          "means at those values, or from our fit when the sweep spans them without having them.",
          ""]
    if ratios.empty:
        L += ["The sweep varies neither the disk speed nor G.", ""]
    else:
        L += [md_table(ratios, ["grain", "ratio", "ours", "ours from", "paper", "paper eq"],
                       digits=4), ""]
    return L
