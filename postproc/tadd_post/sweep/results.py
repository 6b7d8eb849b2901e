"""The results of a sweep's runs as tidy tables: one row per case and replicate (rate of
material removal, disk contacts, shear stress), their means per case, and the state of every
planned run."""

from __future__ import annotations

import re
from pathlib import Path
from typing import List, Tuple

import numpy as np
import pandas as pd

from .. import analysis, readers
from ..errors import FileFormatError, TaddPostError
from ..runs import Run
from .errors import SweepError
from .folders import FAILED, RUNNING, read_marker, read_plan, rep_dir
from .parameters import PARAMETERS


def check_complete(rep: Path, retention: float, output_every: float) -> Tuple[bool, str, dict]:
    """Is the run in ``rep`` complete? removal.txt must reach the retention time (within one
    output interval), stages.txt must have its 'end' and the log must be closed."""
    try:
        run = Run(rep)
        t_end = run.t_end
        n = int(run.removal_table().shape[0])
        run.stages()
        readers.read_log(run.path("log.liggghts"))
    except TaddPostError as exc:
        return False, str(exc), {}
    if t_end + output_every + 1e-9 < retention:
        return False, (f"removal.txt ends at t = {t_end:g} s, before the retention time "
                       f"{retention:g} s"), {}
    return True, "", {"removal_rows": n, "t_end_s": t_end}


def status(out_dir) -> pd.DataFrame:
    """One row per planned replicate: ``case replicate state wall_s`` (state: done, failed,
    running/killed (no marker, a running.json), incomplete, not started)."""
    plan = read_plan(out_dir)
    rows = []
    for c in plan["cases"]:
        if c.get("same_as"):
            rows.append({"case": c["name"], "replicate": "-",
                         "state": f"same run as case_{c['same_as']}", "wall_s": None})
            continue
        for s in plan["seeds"]:
            rep = rep_dir(out_dir, c["name"], s)
            m = read_marker(rep)
            if m is not None:
                state, wall = "done", m.get("wall_s")
            elif (rep / FAILED).exists():
                state, wall = "failed", None
            elif (rep / RUNNING).exists():
                state, wall = "running or killed", None
            elif rep.exists():
                state, wall = "incomplete", None
            else:
                state, wall = "not started", None
            rows.append({"case": c["name"], "replicate": s, "state": state, "wall_s": wall})
    return pd.DataFrame(rows)


def log_shear_stress(run: Run) -> float:
    """Mean of the deck's ``f_wear[6]`` thermo column (mean tau on sliding contacts, Pa) over the
    dehulling run of log.liggghts (the thermo block that has both t_dehull and wear[6])."""
    log = run.log()
    tcol = next((c for c in log.columns if re.fullmatch(r"(v_)?t_dehull", c)), None)
    wcol = next((c for c in log.columns if re.fullmatch(r"(f_)?wear\[6\]", c)), None)
    if tcol is None or wcol is None:
        raise FileFormatError(run.path("log.liggghts"), "no thermo block with t_dehull and "
                                                        "wear[6] (the dehulling run)")
    d = log[log[tcol].notna() & log[wcol].notna() & (log[tcol] >= 0)]
    if d.empty:
        raise FileFormatError(run.path("log.liggghts"), "the dehulling run printed no thermo row")
    return float(d[wcol].mean())


def replicate_row(run: Run, grain: str) -> dict:
    """Rate of material removal and the other sweep quantities of one run, for ``grain``:

    - ``rate_pct_per_s``: slope a of eq 20 (Y = a t + b) fitted to the % removed of all the cups
      of the grain together (``v_pct_<grain>``) over the whole dehulling, and its R^2;
    - ``rate_cup_sd``: spread (sd) of the same slope fitted cup by cup;
    - ``pct_removed_end``: % removed at the last sample;
    - ``mean_disk_contacts``: grains on the disk per cup, mean over cups and samples;
    - ``mean_shear_stress_pa``: mean of f_wear[6] over the dehulling thermo rows.
    """
    pooled = run.removal_pooled()
    pooled = pooled[pooled["grain"] == grain].sort_values("t_s")
    if pooled.empty:
        raise SweepError(f"{run.run_dir}: holds no {grain}")
    fit = analysis.fit_line(pooled["t_s"], pooled["pct_removed"])
    per_cup = run.removal()
    per_cup = per_cup[per_cup["grain"] == grain]
    cup_rates = [analysis.fit_line(d["t_s"], d["pct_removed"])["a"]
                 for _, d in per_cup.groupby("cup")]
    contacts = run.contacts()
    dc = contacts[(contacts["quantity"] == "disk_contacts") & (contacts["grain"] == grain)]
    return {
        "rate_pct_per_s": fit["a"], "rate_r2": fit["r2"], "rate_n": fit["n"],
        "rate_cup_sd": float(np.std(cup_rates, ddof=1)) if len(cup_rates) > 1 else np.nan,
        "n_cups": len(cup_rates),
        "t_end_s": float(pooled["t_s"].iloc[-1]),
        "pct_removed_end": float(pooled["pct_removed"].iloc[-1]),
        "mean_disk_contacts": float(dc.groupby("cup")["value"].mean().mean()) if len(dc) else np.nan,
        "mean_shear_stress_pa": log_shear_stress(run),
    }


TABLE_COLUMNS = ["grain", "parameter", "value", "unit", "case", "run", "replicate", "rate_pct_per_s",
                 "rate_r2", "rate_n", "rate_cup_sd", "n_cups", "t_end_s", "pct_removed_end",
                 "mean_disk_contacts", "mean_shear_stress_pa", "wall_s"]


def collect(out_dir) -> Tuple[pd.DataFrame, List[str]]:
    """The tidy table (one row per case and replicate that is done) and the list of runs that
    are not (yet) done."""
    plan = read_plan(out_dir)
    rows, missing = [], []
    for c in plan["cases"]:
        p = PARAMETERS[c["parameter"]]
        run_case = c.get("same_as") or c["name"]
        folder = rep_dir(out_dir, run_case, 0).parent.name
        for s in plan["seeds"]:
            rep = rep_dir(out_dir, run_case, s)
            m = read_marker(rep)
            if m is None:
                missing.append(f"{folder}/rep_{s}")
                continue
            row = {"grain": c["grain"], "parameter": c["parameter"], "value": c["value"],
                   "unit": p.unit, "case": c["name"], "run": folder, "replicate": s}
            row.update(replicate_row(Run(rep), c["grain"]))
            row["wall_s"] = m.get("wall_s", np.nan)
            rows.append(row)
    return pd.DataFrame(rows, columns=TABLE_COLUMNS), missing


def case_means(table: pd.DataFrame) -> pd.DataFrame:
    """Mean and sd over replicates per case: ``grain parameter value n rate_mean rate_sd
    pct_end_mean contacts_mean shear_mean``."""
    g = table.groupby(["grain", "parameter", "value"], sort=False)
    out = g.agg(n=("rate_pct_per_s", "count"), rate_mean=("rate_pct_per_s", "mean"),
                rate_sd=("rate_pct_per_s", lambda s: s.std(ddof=1) if len(s) > 1 else np.nan),
                pct_end_mean=("pct_removed_end", "mean"),
                contacts_mean=("mean_disk_contacts", "mean"),
                shear_mean=("mean_shear_stress_pa", "mean")).reset_index()
    # grains and parameters in the order of the sweep file, values increasing
    order = {k: i for i, k in enumerate(dict.fromkeys(zip(table["grain"], table["parameter"])))}
    out["_order"] = [order[(g, p)] for g, p in zip(out["grain"], out["parameter"])]
    out = out.sort_values(["_order", "value"], kind="stable").drop(columns="_order")
    return out.reset_index(drop=True)

