"""Calibration of the one abrasive ``scale`` of ``fix abrasive/wear`` against one experiment
series, and the prediction of the other series with it, without further fitting.

``scale`` multiplies all removal linearly in the wear law and, at small removal, the grain flow
does not depend on it, so % removed at time t is proportional to scale: a run made at scale s0
predicts ``pct * s / s0`` at scale s. The scale is fitted by least squares over every
(run, replicate cup, experiment time) point of the target series:

    minimise sum_i (k_i s - y_i)^2,  k_i = pct_i / s0_i   =>   s = sum k_i y_i / sum k_i^2
"""

from __future__ import annotations

import datetime as _dt
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

from . import __version__
from . import analysis
from .errors import AnalysisError, CalibrationError
from .experiments import ExperimentData
from .runs import Run

#: series predicted after calibrating on the default target
DEFAULT_TARGET = ("sorghum", 60.0)


@dataclass
class CalibrationResult:
    grain: str
    series_s: float
    scale: float
    points: pd.DataFrame  # run cup t_s sim_pct run_scale k exp_pct predicted residual
    runs: List[Run]
    experiment_source: str
    rms: float
    max_abs: float
    predictions: List[dict] = field(default_factory=list)

    @property
    def n_points(self) -> int:
        return len(self.points)


def _target_points(experiments: ExperimentData, grain: str, series_s: float) -> pd.DataFrame:
    pts = experiments.points(grain, series_s)
    return pts[["retention_s", "pct_removed", "kind", "source"]]


def calibration_points(runs: Sequence[Run], experiments: ExperimentData, grain: str,
                       series_s: float) -> pd.DataFrame:
    """One row per (run, cup of ``grain``, experiment time of the series): the simulated %
    removed, the run's scale and the experiment value."""
    pts = _target_points(experiments, grain, series_s)
    rows = []
    for run in runs:
        if run.info.scale <= 0:
            raise CalibrationError(f"{run.run_dir}: scale {run.info.scale:g} in run_info.txt; a "
                                   "calibration run needs a positive scale")
        cups = run.info.cups_of(grain)
        if not cups:
            raise CalibrationError(f"{run.run_dir}: no cup holds {grain} "
                                   f"(cups: {run.info.cups})")
        removal = run.removal()
        at = analysis.removal_at(removal[removal["grain"] == grain], sorted(set(pts["retention_s"])))
        if not at["reached"].all():
            raise CalibrationError(f"{run.run_dir}: the run ends at {run.t_end:g} s, before the "
                                   f"last time of the {grain} {series_s:g} s series "
                                   f"({pts['retention_s'].max():g} s)")
        for _, p in pts.iterrows():
            sel = at[np.isclose(at["t_s"], p["retention_s"])]
            for _, c in sel.iterrows():
                rows.append({"run": str(run.run_dir), "cup": int(c["cup"]), "t_s": float(c["t_s"]),
                             "sim_pct": float(c["pct_removed"]), "run_scale": run.info.scale,
                             "exp_pct": float(p["pct_removed"]), "kind": p["kind"]})
    df = pd.DataFrame(rows)
    df["k"] = df["sim_pct"] / df["run_scale"]
    return df


def fit_scale(k: Sequence[float], y: Sequence[float]) -> float:
    """Least-squares s minimising sum (k s - y)^2."""
    k = np.asarray(k, dtype=float)
    y = np.asarray(y, dtype=float)
    denom = float(np.sum(k * k))
    if denom <= 0:
        raise CalibrationError("the runs removed nothing at the target times: cannot fit a scale")
    return float(np.sum(k * y) / denom)


def calibrate(runs: Sequence[Run], experiments: ExperimentData,
              target: Tuple[str, float] = DEFAULT_TARGET) -> CalibrationResult:
    """Fit the scale to the ``target`` (grain, series_s) series and predict every other series
    of the experiment data with it."""
    grain, series_s = target
    runs = list(runs)
    if not runs:
        raise CalibrationError("no run given")
    pts = calibration_points(runs, experiments, grain, series_s)
    s = fit_scale(pts["k"], pts["exp_pct"])
    pts["predicted"] = pts["k"] * s
    pts["residual"] = pts["predicted"] - pts["exp_pct"]
    res = CalibrationResult(grain=grain, series_s=series_s, scale=s, points=pts, runs=runs,
                            experiment_source=experiments.source,
                            rms=float(np.sqrt(np.mean(pts["residual"] ** 2))),
                            max_abs=float(np.max(np.abs(pts["residual"]))))
    for (g, ser) in experiments.removal[["grain", "series_s"]].drop_duplicates() \
            .itertuples(index=False):
        if g == grain and np.isclose(ser, series_s):
            continue
        res.predictions.append(predict_series(runs, experiments, g, float(ser), s))
    return res


def predict_series(runs: Sequence[Run], experiments: ExperimentData, grain: str, series_s: float,
                   scale: float) -> dict:
    """How well a series is predicted at ``scale`` by runs made at their own scales: the
    comparison at each experiment time (runs pooled, each run rescaled by scale / its scale),
    the rms and largest difference, and the eq 20 fit of the rescaled replicate-mean curve.

    Returns a dict with ``grain series_s status comparison rms max_abs fit exp_fit``;
    ``status`` is ``"ok"`` or says plainly why the series is not predicted."""
    out = {"grain": grain, "series_s": series_s, "status": "ok", "comparison": None,
           "rms": np.nan, "max_abs": np.nan, "fit": None,
           "exp_fit": experiments.fit(grain, series_s, "experiment")}
    frames = []
    for run in runs:
        if not run.info.cups_of(grain):
            continue
        r = run.removal()
        r = r[r["grain"] == grain].copy()
        r["pct_removed"] *= scale / run.info.scale
        r["cup"] = r["cup"].astype(str) + "@" + run.label
        frames.append(r)
    if not frames:
        out["status"] = f"not predicted: no run holds {grain}"
        return out
    removal = pd.concat(frames, ignore_index=True)
    pts = experiments.points(grain, series_s)
    t_last = float(pts["retention_s"].max())
    t_end = float(removal.groupby("cup")["t_s"].max().min())
    cmp = _compare_pooled(removal, pts)
    out["comparison"] = cmp
    reached = cmp[cmp["sim_n"] > 0]
    if reached.empty:
        out["status"] = (f"not predicted: the runs end at {t_end:g} s, before the first time "
                         f"of the series ({pts['retention_s'].min():g} s); a run to {t_last:g} s "
                         "is needed")
        return out
    out["rms"] = float(np.sqrt(np.mean(reached["diff_pp"] ** 2)))
    out["max_abs"] = float(np.max(np.abs(reached["diff_pp"])))
    if len(reached) < len(cmp):
        out["status"] = (f"partly predicted: the runs end at {t_end:g} s, before {t_last:g} s; "
                         f"{len(reached)} of {len(cmp)} experiment points compared")
    lo, hi = analysis.series_window(sorted(set(pts["retention_s"])), series_s)
    if t_end + 1e-9 >= hi:
        try:
            mean_curve = removal.groupby("t_s")["pct_removed"].mean().reset_index()
            mean_curve = mean_curve[(mean_curve["t_s"] >= lo) & (mean_curve["t_s"] <= hi)]
            out["fit"] = analysis.fit_line(mean_curve["t_s"], mean_curve["pct_removed"])
        except AnalysisError:
            out["fit"] = None
    return out


def _compare_pooled(removal: pd.DataFrame, pts: pd.DataFrame) -> pd.DataFrame:
    """analysis.compare, with the cups of every run as replicates (cup labels are strings)."""
    rows = []
    for _, p in pts.iterrows():
        vals = []
        for _, d in removal.groupby("cup"):
            d = d.sort_values("t_s")
            t, y = d["t_s"].to_numpy(float), d["pct_removed"].to_numpy(float)
            if t[0] - 1e-9 <= p["retention_s"] <= t[-1] + 1e-9:
                vals.append(float(np.interp(p["retention_s"], t, y)))
        vals = np.array(vals)
        row = {"t_s": float(p["retention_s"]), "kind": p["kind"], "exp_pct": float(p["pct_removed"]),
               "sim_n": len(vals), "sim_mean": float(vals.mean()) if len(vals) else np.nan,
               "sim_std": float(vals.std(ddof=1)) if len(vals) > 1 else np.nan}
        row["diff_pp"] = row["sim_mean"] - row["exp_pct"]
        if len(vals):
            row.update(analysis.ttest(vals, [p["pct_removed"]]))
        else:
            row.update(test="none", t=np.nan, p=np.nan, note="not reached by the runs")
        rows.append(row)
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------------------------
# the deck include file
# --------------------------------------------------------------------------------------------

def default_output() -> Path:
    """``decks/calibration.in`` of the source tree this package was installed from."""
    return Path(__file__).resolve().parents[2] / "decks" / "calibration.in"


def summary_lines(res: CalibrationResult) -> List[str]:
    """Plain-text summary: the fit, then how each other series is predicted."""
    times = sorted(set(res.points["t_s"]))
    lines = [
        f"target series: {res.grain}, {res.series_s:g} s series "
        f"(t = {', '.join(f'{t:g}' for t in times)} s) from {res.experiment_source}",
        f"fitted scale: {res.scale:.6g} (least squares over {res.n_points} run-cup-time points)",
        f"residual: rms {res.rms:.3g} percentage points, largest {res.max_abs:.3g}",
        "runs used:",
    ]
    for run in res.runs:
        lines.append(f"  {run.run_dir.resolve()} (scale {run.info.scale:g}, {res.grain} in cups "
                     f"{' '.join(map(str, run.info.cups_of(res.grain))) or '-'}, "
                     f"ends at {run.t_end:g} s, {run.info.rpm:g} rpm)")
    lines.append("predictions with this scale, without further fitting:")
    for p in res.predictions:
        head = f"  {p['grain']} {p['series_s']:g} s: "
        if p["status"].startswith("not predicted"):
            lines.append(head + p["status"])
            continue
        txt = head + f"rms difference {p['rms']:.3g} pp, largest {p['max_abs']:.3g} pp"
        if p["fit"] is not None:
            txt += f"; eq 20 a={p['fit']['a']:.4f} b={p['fit']['b']:.3f} R2={p['fit']['r2']:.3f}"
            if p["exp_fit"]:
                txt += (f" (experiment a={p['exp_fit']['a']:g} b={p['exp_fit']['b']:g} "
                        f"R2={p['exp_fit']['r2']:g})")
        if p["status"] != "ok":
            txt += f"; {p['status']}"
        lines.append(txt)
    return lines


def write_include(res: CalibrationResult, path: Optional[os.PathLike] = None,
                  when: Optional[_dt.datetime] = None) -> Path:
    """Write the LIGGGHTS include file read by decks/in.tadd: provenance as comments, then
    ``variable wear_scale index <scale>``. ``index`` (not ``equal``) because the deck lets
    ``-var wear_scale X`` on the command line win: LIGGGHTS ignores a later ``index``
    definition of a variable that exists, and refuses to redefine it as ``equal``."""
    path = Path(path) if path is not None else default_output()
    if not path.parent.is_dir():
        raise CalibrationError(f"{path}: folder {path.parent} does not exist")
    when = when or _dt.datetime.now(_dt.timezone.utc)
    body = [
        f"# {path.name}: abrasive scale of fix abrasive/wear, calibrated by tadd-post "
        f"{__version__} calibrate",
        f"# date: {when.strftime('%Y-%m-%dT%H:%M:%SZ')}",
        "# one scale fitted to one experiment series; every other series is predicted with it",
        "# 'index' so that -var wear_scale on the command line wins",
    ]
    body += [f"# {line}" for line in summary_lines(res)]
    body += [f"variable wear_scale index {res.scale:.6g}", ""]
    path.write_text("\n".join(body))
    return path


def read_include_scale(path) -> float:
    """The value of ``variable wear_scale index|equal X`` in an include file."""
    from .errors import FileFormatError
    text = Path(path).read_text()
    for lineno, line in enumerate(text.splitlines(), start=1):
        words = line.split()
        if words[:2] == ["variable", "wear_scale"] and words[2:3] in (["index"], ["equal"]):
            try:
                return float(words[3])
            except (IndexError, ValueError):
                raise FileFormatError(path, "wear_scale has no numeric value", line=lineno) from None
    raise FileFormatError(path, "no 'variable wear_scale index ...' line")
