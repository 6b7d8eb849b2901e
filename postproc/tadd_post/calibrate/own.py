"""A new variety fitted by its own parameter: its modulus of rigidity G (grain_G), with the
abrasive held (wear_scale and endosperm at decks/calibration.in's values, which every grain
shares), to the grain's own experiment series or to its measured abrasive hardness index.

The wear law asks a grain for a cap of depth alpha ~ (F C)^(2/3) per contact diameter slid
(-var wear_per distance, the default), C = (1 - nu)/G for a grain on a rigid wall and 2 (1 -
nu)/G against a grain of its own cup, of which it loses half: the demand goes as
alpha^2 / a ~ C, i.e. as 1/G, to within the cap's alpha/(3R) (under 1e-3 at the forces of the
mill); per step or per time (one cap per step, per tau) it goes as alpha^2 ~ G^(-4/3). The
dynamics do not use G (they take the softened -var youngs), so a run at G_run gives every grain's
demand at G as D (G_run/G)^n, n = 1 or 4/3, and the hull rule of :mod:`.law` does the rest,
as in :mod:`.multi`. The fitted value is written beside the lab's, never over it: the preset's
``grain_G_fitted`` (decks/grains/NAME.in), which the deck then takes (decks/in.tadd).

A measured AHI (the time to remove 1 % in the lab's TADD) is the experiment point "1 % at AHI
s": ``--ahi GRAIN=SECONDS`` makes it a target of its own."""

from __future__ import annotations

import datetime as _dt
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

from .. import __version__, deck
from .. import model as _model
from ..errors import CalibrationError
from ..experiments import ExperimentData
from ..runs import Run
from .common import FitRecord, normal_target, prediction_lines, relative, \
    sample_model, target_label
from .law import cup_model
from .multi import grain_demand, predict_with, preset_hulls, target_points

#: the parameter of a grain of its own (the preset key the fit is written beside)
OWN_PARAMETER = "grain_G"
FITTED_KEY = "grain_G_fitted"
#: the demand's power of the grain's compliance, by the deck's -var wear_per
COMPLIANCE_POWER = {"distance": 1.0, "step": 4.0 / 3.0, "time": 4.0 / 3.0}
#: what an AHI is: the time at which 1 % of the sample is removed
AHI_PCT = 1.0
_BEGIN = "# --- grain_G_fitted: written by tadd-post calibrate (a new fit replaces this block)"
_END = "# --- end of grain_G_fitted"


def is_own_grain(grain: str) -> bool:
    """A grain fitted by its own modulus by default: any but the paper's two, on which the
    abrasive itself is calibrated."""
    return grain not in deck.POOLED_GRAINS


def ahi_experiment(experiments: ExperimentData, grain: str, seconds: float) -> Tuple[
        ExperimentData, Tuple[str, float, str]]:
    """The experiment data with the AHI's point added (1 % removed at ``seconds``, a series
    of its own), and the target that selects it."""
    if not seconds > 0:
        raise CalibrationError(f"--ahi {grain}={seconds:g}: an AHI is a time > 0 s")
    row = {c: np.nan for c in experiments.removal.columns}
    row.update(grain=grain, series_s=float(seconds), retention_s=float(seconds),
               pct_removed=AHI_PCT, kind="measured", uncertainty_pct=np.nan,
               source=f"abrasive hardness index measured: {AHI_PCT:g} % removed at {seconds:g} s",
               replicate="", variety="", note="")
    removal = pd.concat([experiments.removal, pd.DataFrame([row])[experiments.removal.columns]],
                        ignore_index=True)
    return (ExperimentData(removal, experiments.fits, experiments.seed_coat,
                           source=experiments.source + f" + AHI of {grain} {seconds:g} s"),
            (grain, float(seconds), "measured"))


def run_modulus(run: Run, grain: str) -> float:
    """The modulus of rigidity the run's cups of ``grain`` had: run_info's shear_modulus_cupK,
    else -var shear_modulus, else the preset's (fitted, else the lab's)."""
    cups = run.info.cups_of(grain)
    extra = run.info.extra
    key = f"shear_modulus_cup{cups[0]}" if cups else None
    if key and key in extra:
        return float(extra[key])
    if float(extra.get("shear_modulus", 0) or 0) > 0:
        return float(extra["shear_modulus"])
    p = deck.preset(grain)
    return float(p.get(FITTED_KEY) or 0) or float(p[OWN_PARAMETER])


def _power(run: Run) -> float:
    mode = run.info.extra.get("wear_per", "distance")
    if mode not in COMPLIANCE_POWER:
        raise CalibrationError(f"{run.run_dir}: wear_per {mode}: the modulus can only be fitted "
                               f"for wear_per {', '.join(COMPLIANCE_POWER)}")
    return COMPLIANCE_POWER[mode]


@dataclass
class OwnCalibration(FitRecord):
    """Result of :func:`calibrate_modulus`."""

    grain: str
    modulus: float               # the fitted G, Pa
    lab_modulus: float           # the preset's grain_G
    held: dict                   # wear_scale, endosperm
    hull: float
    targets: List[Tuple[str, float, Optional[str]]]
    se_replicates: float
    se_experiment: float
    predictions: List[dict] = field(default_factory=list)


def calibrate_modulus(runs: Sequence[Run], experiments: ExperimentData,
                      targets: Sequence[Tuple[str, float, Optional[str]]], held: dict,
                      predict: bool = True) -> OwnCalibration:
    """Fit ``grain_G`` of the one grain of the ``targets`` by least squares over every (run,
    replicate cup, experiment time) point, ``held`` (wear_scale, endosperm) fixed; standard
    errors from the replicate cups (jackknife) and from the experiment values' uncertainty."""
    from scipy.optimize import least_squares
    runs = list(runs)
    targets = [normal_target(t) for t in targets]
    grains = sorted({t[0] for t in targets})
    if len(grains) != 1:
        raise CalibrationError(f"grain_G is fitted for one grain at a time; the targets name "
                               f"{', '.join(grains)}")
    grain = grains[0]
    sample_model(runs)
    demands = pd.concat([grain_demand(r) for r in runs], ignore_index=True)
    hull = preset_hulls([grain])[grain]
    # each run's demand brought to G = 1 Pa: D (G_run / 1)^n, then at G: / G^n
    for run in runs:
        sel = demands["run"] == str(run.run_dir)
        demands.loc[sel, "demand"] *= run_modulus(run, grain) ** _power(run)
        demands.loc[sel, "power"] = _power(run)
    if demands.loc[demands["grain"] == grain, "power"].nunique() > 1:
        raise CalibrationError("the runs differ in wear_per: the demand's dependence on G "
                               "differs; fit runs of one wear_per")
    n = float(demands["power"].iloc[0])
    tp = target_points(demands, experiments, targets)
    rows = list(tp.table.index)
    y = tp.table["exp_pct"].to_numpy(float)
    s, e = float(held["wear_scale"]), float(held["endosperm"])

    def model(log_g, which):
        return np.array([cup_model(tp.demand[i], tp.m0[i], s * np.exp(-n * log_g), e, hull)
                         for i in which])

    g_runs = [run_modulus(r, grain) for r in runs if r.info.cups_of(grain)]
    log_g_run = float(np.log(np.mean(g_runs))) if g_runs else 0.0

    def solve(which):
        yy = tp.table.loc[which, "exp_pct"].to_numpy(float)
        # start: the linear answer within the coat, k = the points at the runs' own G
        k = model(log_g_run, which)
        ratio = float(np.sum(k * yy) / np.sum(k * k)) if np.sum(k * k) > 0 else 0.0
        if not ratio > 0:
            raise CalibrationError(f"the runs' {grain} removed nothing at the target times: "
                                   "cannot fit its modulus")
        sol = least_squares(lambda x: model(x[0], which) - yy,
                            [log_g_run - np.log(ratio) / n], method="trf", x_scale=1.0)
        return float(sol.x[0]), np.asarray(sol.jac, float)

    log_g, jac = solve(rows)
    g = float(np.exp(log_g))
    lo, hi = (float(v) for v in _model.default().grain_keys[OWN_PARAMETER].range)
    if not lo <= g <= hi:
        raise CalibrationError(f"the fitted grain_G of {grain}, {g:.4g} Pa, lies outside "
                               f"{lo:g} to {hi:g} Pa, the values a modulus can have: the targets "
                               "ask for more (or less) than a change of hardness can give "
                               "(check the runs' wear_scale and the experiment data)")
    pts = tp.table.copy()
    pts["predicted"] = model(log_g, rows)
    pts["residual"] = pts["predicted"] - pts["exp_pct"]
    # the experiment's uncertainty through the normal equations, in G (dG = G dlogG)
    dj = jac[:, 0]
    se_exp = 0.0
    if np.sum(dj * dj) > 0:
        a = dj / np.sum(dj * dj)
        for _, idx in pts.groupby(["grain", "series_s", "t_s"]).groups.items():
            pos = [rows.index(i) for i in idx]
            se_exp += (a[pos].sum() * float(pts.loc[idx[0], "exp_u"])) ** 2
    se_exp = g * float(np.sqrt(se_exp))
    reps = sorted(set(zip(pts["run"], pts["cup"])))
    se_rep = np.nan
    if len(reps) >= 3:
        n_points = len(pts[["series_s", "t_s"]].drop_duplicates())
        est = []
        for rep in reps:
            keep = [i for i in rows if (pts.at[i, "run"], pts.at[i, "cup"]) != rep]
            if len(pts.loc[keep, ["series_s", "t_s"]].drop_duplicates()) < n_points:
                est = []
                break
            est.append(np.exp(solve(keep)[0]))
        if est:
            v = np.array(est)
            se_rep = float(np.sqrt((len(v) - 1) / len(v) * np.sum((v - v.mean()) ** 2)))
    res = OwnCalibration(grain=grain, modulus=g, lab_modulus=float(deck.preset(grain)[OWN_PARAMETER]),
                         held={"wear_scale": s, "endosperm": e}, hull=hull, targets=targets,
                         points=pts, se_replicates=se_rep, se_experiment=se_exp,
                         n_replicates=len(reps),
                         rms=float(np.sqrt(np.mean(pts["residual"] ** 2))),
                         max_abs=float(np.max(np.abs(pts["residual"]))), runs=runs,
                         experiment_source=experiments.source)
    if predict:
        at_g = demands.assign(demand=demands["demand"] / g ** n)
        for (gr, ser) in experiments.removal[["grain", "series_s"]].drop_duplicates() \
                .itertuples(index=False):
            if gr != grain or any(t[:2] == (gr, float(ser)) for t in targets):
                continue
            res.predictions.append(predict_with(at_g, experiments, gr, float(ser),
                                                {"wear_scale": s, "endosperm": e},
                                                {grain: hull}))
    return res


def own_summary_lines(res: OwnCalibration) -> List[str]:
    """Plain-text summary: the fitted modulus beside the lab's, what was held, the residual,
    the runs, then the grain's other series predicted (or why there are none)."""
    tg = ", ".join(target_label(t) for t in res.targets)
    rep = (f"+- {res.se_replicates:.2g} (replicate cups, jackknife)"
           if np.isfinite(res.se_replicates) else
           f"(no replicate spread: {res.n_replicates} replicate cup(s), the jackknife needs 3 "
           "or more)")
    lines = [f"target series: {tg} (from {relative(res.experiment_source)}); least squares "
             f"over {len(res.points)} run-cup-time points of {res.n_replicates} replicate cups",
             f"fitted grain_G of {res.grain}: {res.modulus:.6g} Pa ({res.modulus / 1e6:.4g} MPa) "
             f"{rep} +- {res.se_experiment:.2g} (uncertainty of the experiment values); fixed by {tg}",
             f"grain_G as the lab gave it: {res.lab_modulus:.6g} Pa (decks/grains/{res.grain}.in), kept "
             "as it is; the fit is written beside it as grain_G_fitted",
             "held (the abrasive, shared by every grain): " +
             ", ".join(f"{k} {v:.6g}" for k, v in res.held.items()) +
             f"; hull fraction {res.hull:g} (its preset)",
             f"residual: rms {res.rms:.3g} percentage points, largest {res.max_abs:.3g}",
             "runs used:"]
    for run in res.runs:
        lines.append(f"  {relative(run.run_dir)} ({res.grain} in cups "
                     f"{' '.join(map(str, run.info.cups_of(res.grain)))} at "
                     f"{run_modulus(run, res.grain) / 1e6:.4g} MPa, wear_scale "
                     f"{run.info.scale:g}, ends at {run.t_end:g} s of the experiment)")
    lines.append(f"predictions of the other series of {res.grain} with this modulus, without "
                 "further fitting:")
    if res.predictions:
        lines += prediction_lines(res.predictions)
    else:
        lines.append(f"  none: the experiment data hold no other series of {res.grain}")
    return lines


def write_fitted(res: OwnCalibration, path: Optional[os.PathLike] = None,
                 when: Optional[_dt.datetime] = None) -> Path:
    """Write ``grain_G_fitted`` into the grain's preset (default decks/grains/NAME.in), in a
    block of its own after the lab's values, with the datum that fixes it; a previous block is
    replaced, the lab's ``grain_G`` line never touched."""
    path = Path(path) if path is not None else deck.grains_dir() / f"{res.grain}.in"
    if not path.is_file():
        raise CalibrationError(f"{path}: no such grain preset to write grain_G_fitted into")
    when = when or _dt.datetime.now(_dt.timezone.utc)
    text = path.read_text()
    text = re.sub(re.escape(_BEGIN) + r".*?" + re.escape(_END) + r"\n?", "", text, flags=re.S)
    tg = " ".join(target_label(t) for t in res.targets)
    block = [_BEGIN, f"# date: {when.strftime('%Y-%m-%dT%H:%M:%SZ')}, tadd-post {__version__}"]
    block += [f"# {line}" for line in own_summary_lines(res)]
    block += [f"variable {FITTED_KEY:<19s} equal {res.modulus:.6g}   # Pa, fitted to {tg} "
              f"(tadd-post calibrate, the abrasive held: wear_scale {res.held['wear_scale']:.6g}); "
              "grain_G above stays as the lab gave it", _END, ""]
    path.write_text(text.rstrip("\n") + "\n" + "\n".join(block))
    return path
