"""Coverage of the prediction interval, measured on what the calibration did not see.

The validation data are four experiment series (sorghum and millet, a 60 s and a 240 s series
each: four printed lines) and one weighing (sorghum, 8.5 % at 240 s). Each series can be held
out and predicted from another:

- before the coats wear through (15-60 s: no grain of either is through its coat by 60 s, the
  committed report) the model's removal is proportional to wear_scale, so wear_scale fitted to
  series F scales the model's curve by f = sum(Y y) / sum(Y^2) (:func:`.parameters.scale_fit`)
  and predicts every other series H at its 15-60 s points: every ordered pair F -> H;
- past the coat only the weighing fixes the endosperm factor, so only the committed
  calibration (sorghum 60 s with the weighing) predicts a 240 s value: millet's. Sorghum's own
  240 s line at 240 s (7.68 %) is not held out (the weighing is of that series at that time)
  and the data disagree there (:func:`.experiment.inconsistency_note`).

For each case the model's discrepancy is estimated without the held-out series (no case that
fits to it or predicts it, :func:`.discrepancy.estimate`), the 95 % interval of each point is
the prediction +- k u (u: the experiment's rounding, the fitted parameter carried to the point,
the cups' standard error, the discrepancy; k by Welch-Satterthwaite with the discrepancy's
degrees of freedom) and the point is covered when the experiment lies inside it.

``python -m tadd_post.uncertainty.coverage --out validation/coverage.md`` writes the section.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from typing import List, Optional

import numpy as np
import pandas as pd

from .. import deck, experiments
from ..paths import CALIBRATION, EXPERIMENTS_DIR
from . import discrepancy, experiment, parameters, results

#: the last experiment time at which no grain of either grain is through its coat
PRE_COAT_S = 60.0
#: how this module's section is remade
COMMAND = "build/venv/bin/python -m tadd_post.uncertainty.coverage --out validation/coverage.md"


def label(grain: str, series_s: float) -> str:
    return f"{grain} {series_s:g} s"


def _series(exp: pd.DataFrame):
    fits = exp[exp["kind"] == "fit"]
    return sorted(set(zip(fits["grain"], fits["series_s"])))


def held_out_points(rows: pd.DataFrame, exp: pd.DataFrame,
                    cal: parameters.JointCalibration) -> pd.DataFrame:
    """Every held-out point of every case (module head): ``case fitted_to held_out grain
    series_s t_s kind exp_pct pred_pct u_exp_pp u_pred_pp se_pp diff_pp``."""
    out = []
    series = _series(exp)

    def pre(grain, ser):
        d = exp[(exp["grain"] == grain) & (exp["series_s"] == ser) & (exp["kind"] == "fit")
                & (exp["retention_s"] <= PRE_COAT_S)].sort_values("retention_s")
        return d["retention_s"].to_numpy(float), d["pct_removed"].to_numpy(float)

    for fg, fs in series:
        tf, yf = pre(fg, fs)
        Yf = results.model_curve(rows, fg, tf)["sim_pct"].to_numpy(float)
        fit = parameters.scale_fit(Yf, yf, experiment.line_covariance(tf))
        for hg, hs in series:
            if (hg, hs) == (fg, fs):
                continue
            th, yh = pre(hg, hs)
            m = results.model_curve(rows, hg, th)
            for t, y, r in zip(th, yh, m.itertuples()):
                out.append({"case": f"{label(fg, fs)} -> {label(hg, hs)}",
                            "fitted_to": label(fg, fs), "held_out": label(hg, hs),
                            "grain": hg, "series_s": hs, "t_s": t, "kind": "fit",
                            "exp_pct": y, "pred_pct": fit["f"] * r.sim_pct,
                            "u_exp_pp": experiment.line_value_u(t),
                            "u_pred_pp": r.sim_pct * fit["u_f"],
                            "se_pp": fit["f"] * r.sd_cups / math.sqrt(r.n_cups)})
    # past the coat: the calibration (a 60 s series with a weighing) predicts the other grain's
    fitted = sorted({label(g, s) for g, s, _k in parameters.fitted_series(CALIBRATION)})
    fitted_grains = {g for g, _s, _k in parameters.fitted_series(CALIBRATION)}
    for hg, hs in series:
        if hg in fitted_grains:
            continue
        d = exp[(exp["grain"] == hg) & (exp["series_s"] == hs) & (exp["retention_s"] > PRE_COAT_S)]
        for e in d.itertuples():
            m = results.model_curve(rows, hg, [e.retention_s]).iloc[0]
            h = 100.0 * float(deck.preset(hg)["grain_hull"])
            g = parameters.coat_gradient(m["sim_pct"], cal.values["wear_scale"],
                                         cal.values["endosperm"], h)
            out.append({"case": f"calibration -> {label(hg, hs)} at {e.retention_s:g} s",
                        "fitted_to": ", ".join(fitted), "held_out": label(hg, hs),
                        "grain": hg, "series_s": hs, "t_s": float(e.retention_s),
                        "kind": e.kind, "exp_pct": float(e.pct_removed),
                        "pred_pct": float(m["sim_pct"]),
                        "u_exp_pp": experiment.point_u(e.kind, e.retention_s),
                        "u_pred_pp": parameters.propagate(dict(zip(parameters.NAMES, g)),
                                                          cal.cov),
                        "se_pp": float(m["sd_cups"]) / math.sqrt(float(m["n_cups"]))})
    df = pd.DataFrame(out)
    df["diff_pp"] = df["pred_pct"] - df["exp_pct"]
    return df


def coverage(points: pd.DataFrame, level: float = discrepancy.LEVEL,
             model_error=None) -> pd.DataFrame:
    """Each held-out point with its interval: the columns of :func:`held_out_points` and
    ``sigma_pp dof u_pp k half_width_pp lo_pct hi_pct covered``, the discrepancy estimated
    without the point's held-out series. ``model_error(grain, t_s)`` (pp), when given, is one
    more known term: the kernel-state model's error of a prediction past a short window
    (:func:`kernel_state_error`)."""
    rows = []
    for held, d in points.groupby("held_out", sort=True):
        disc = discrepancy.estimate(points, without=held)
        for r in d.itertuples(index=False):
            e = float(model_error(r.grain, r.t_s)) if model_error is not None else 0.0
            rest = math.sqrt(r.u_exp_pp ** 2 + r.u_pred_pp ** 2 + r.se_pp ** 2 + e ** 2)
            terms = {"known": rest, "discrepancy": disc.sigma_pp}
            k, _nu = discrepancy.coverage_factor(terms, {"discrepancy": disc.dof}, level)
            u = math.sqrt(rest ** 2 + (disc.sigma_pp if np.isfinite(disc.sigma_pp) else 0) ** 2)
            half = k * u
            extra = {"u_model_pp": e} if model_error is not None else {}
            rows.append({**r._asdict(), **extra, "sigma_pp": disc.sigma_pp, "dof": disc.dof,
                         "u_pp": u,
                         "k": k, "half_width_pp": half, "lo_pct": r.pred_pct - half,
                         "hi_pct": r.pred_pct + half, "covered": bool(abs(r.diff_pp) <= half)})
    return pd.DataFrame(rows)


def kernel_state_error(window_s: Optional[float] = None):
    """``(grain, t_s) -> pp``: the kernel-state model's error term of a prediction past a
    window of ``window_s`` s (predict's default), as predict takes it from the committed
    validation (:func:`tadd_post.predict.model_error_pp`)."""
    from .. import predict
    w = predict.DEFAULT_WINDOW_S if window_s is None else window_s
    return lambda grain, t_s: predict.model_error_pp(grain, t_s, w)[0]


def summary(cov: pd.DataFrame) -> pd.DataFrame:
    """Per case: ``case held_out points covered all_covered sigma_pp dof median_width_pp``."""
    g = cov.groupby(["case", "held_out"], sort=False)
    out = g.agg(points=("covered", "size"), covered=("covered", "sum"),
                sigma_pp=("sigma_pp", "first"), dof=("dof", "first"),
                median_width_pp=("half_width_pp", lambda h: 2 * float(np.median(h))))
    out = out.reset_index()
    out["all_covered"] = out["covered"] == out["points"]
    return out


def _f(x, digits=3):
    return "-" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{digits}g}"


def markdown(cov: pd.DataFrame, exp: pd.DataFrame, data=None, command: str = f"`{COMMAND}`",
             source: str = "the committed `validation/REPORT.md`") -> List[str]:
    """The section, as lines; ``data``: the ExperimentData, for its line-against-weighing
    notes; ``command``: what remakes the section; ``source``: the table it reads."""
    s = summary(cov)
    n_series = len(_series(exp))
    lines = ["## Coverage of the 95 % interval, measured on held-out series", "",
             f"Written by {command} from {source} (the model's "
             "mean over every cup of every seed), `data/experiments/` and "
             "`decks/calibration.in`; the method: `postproc/tadd_post/uncertainty/coverage.py`.",
             "",
             "Each case fits wear_scale to one series and predicts another (15-60 s, before "
             "any coat is worn through, where removal is proportional to wear_scale), or, past "
             "the coat, predicts with the committed calibration, whose endosperm factor only "
             "the weighed 8.5 % fixes. The interval is the prediction +- k u, u the experiment's "
             "rounding (a and b +- 0.005, uniform), the fitted wear_scale carried to the point, "
             "the cups' standard error and the model's discrepancy estimated without the "
             "held-out series (every case that fits to it or predicts it left out); k by "
             "Welch-Satterthwaite with the discrepancy's degrees of freedom (its held-out "
             "series). No pass threshold: there are only "
             f"{n_series} independent series (four printed lines), and the cases share them.",
             "", "| case | points | covered | discrepancy (pp) | dof | median width (pp) |",
             "|---|---|---|---|---|---|"]
    for r in s.itertuples():
        lines.append(f"| {r.case} | {r.points} | {r.covered} | {_f(r.sigma_pp)} | {r.dof} | "
                     f"{_f(r.median_width_pp)} |")
    n_cov, n = int(cov["covered"].sum()), len(cov)
    lines += ["", f"Reached: {n_cov} of {n} held-out points covered ({100 * n_cov / n:.0f} %), "
              f"{int(s['all_covered'].sum())} of {len(s)} cases wholly; {n_series} independent "
              f"series; median width of the intervals {_f(2 * float(cov['half_width_pp'].median()))} pp."]
    # a prediction past a short window: the same points with the kernel-state model's error
    points = cov[[c for c in cov.columns if c not in COVERAGE_COLUMNS]]
    ks_cov = coverage(points, model_error=kernel_state_error())
    from .. import predict     # here: predict imports this package
    w = predict.DEFAULT_WINDOW_S
    n_ks = int(ks_cov["covered"].sum())
    grow = float((ks_cov["half_width_pp"] / cov["half_width_pp"].to_numpy()).max()) - 1.0
    lines += ["", f"Past a short window (predict's default: the kernel-state model fed by {w:g} s "
              "of dehulling), each interval takes one more known term, the model's error, "
              "from its committed validation (`validation/kernel_state/size_form.csv`, as "
              f"`tadd-post predict` takes it: at most {_f(float(ks_cov['u_model_pp'].max()), 2)} "
              f"pp, added in quadrature): {n_ks} of {n} points covered, no interval more than "
              f"{100 * grow:.2g} % wider; the model's error is far below the discrepancy."]
    lines += ["", "| case | t (s) | experiment | predicted | u exp | u param | se cups | "
              "discrepancy | k | 95 % interval | covered |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in cov.itertuples():
        lines.append(f"| {r.case} | {r.t_s:g} | {r.exp_pct:g} | {r.pred_pct:.4g} | "
                     f"{_f(r.u_exp_pp)} | {_f(r.u_pred_pp)} | {_f(r.se_pp)} | {_f(r.sigma_pp)} | "
                     f"{r.k:.3g} | {r.lo_pct:.3g} to {r.hi_pct:.3g} | "
                     f"{'yes' if r.covered else 'no'} |")
    for g, ser, t, text in experiment.inconsistencies(data) if data is not None else []:
        lines += ["", f"Not a case: {g}'s {ser:g} s line at {t:g} s. The calibration is fitted "
                  "to the weighing of that series at that time, so nothing holds it out; and "
                  + text + "."]
    return lines


def build(report: os.PathLike = results.REPORT, experiments_dir: os.PathLike = EXPERIMENTS_DIR,
          calibration: os.PathLike = CALIBRATION, data=None) -> pd.DataFrame:
    """:func:`coverage` of the committed results (``data``: the ExperimentData, else read from
    ``experiments_dir``)."""
    rows = results.read_removal_rows(report)
    exp = (data if data is not None else experiments.load_any(experiments_dir)).removal
    cal = parameters.joint_calibration(calibration, report)
    return coverage(held_out_points(rows, exp, cal))


#: the columns :func:`coverage` adds to the points
COVERAGE_COLUMNS = ("u_model_pp", "sigma_pp", "dof", "u_pp", "k", "half_width_pp", "lo_pct",
                    "hi_pct", "covered")


#: what remakes the section of validation/REPORT.md (the report's own writer)
REPORT_COMMAND = "make validate"


def report_section(report: os.PathLike = results.REPORT, data=None,
                   calibration: os.PathLike = CALIBRATION) -> List[str]:
    """The coverage section of ``validation/REPORT.md``, from the table of ``report`` (the
    validation report being written, or the committed one): what
    :func:`tadd_post.validation.writer.write_report` appends and what the committed report
    holds."""
    data = data if data is not None else experiments.load_any(EXPERIMENTS_DIR)
    cov = build(report, calibration=calibration, data=data)
    return markdown(cov, data.removal, data,
                    command=f"`{REPORT_COMMAND}` (its `tadd-post validate-report`, with the rest "
                            "of this report; 33 min of runs)", source="the table above")


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m tadd_post.uncertainty.coverage",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--report", type=Path, default=results.REPORT, metavar="PATH",
                   help="the validation report to read (default validation/REPORT.md)")
    p.add_argument("--experiments", type=Path, default=EXPERIMENTS_DIR, metavar="DIR",
                   help="the experiment data (default data/experiments)")
    p.add_argument("--out", type=Path, metavar="PATH",
                   help="write the markdown section here (default: print it)")
    p.add_argument("--csv", type=Path, metavar="PATH", help="write every point as CSV too")
    return p


def main(argv: Optional[List[str]] = None) -> int:
    args = get_parser().parse_args(argv)
    try:
        cov = build(args.report, args.experiments)
    except results.ResultsError as exc:
        print(f"coverage: {exc}", file=sys.stderr)
        return 2
    data = experiments.load_any(args.experiments)
    text = "\n".join(markdown(cov, data.removal, data)) + "\n"
    if args.csv:
        cov.to_csv(args.csv, index=False)
    if args.out:
        args.out.write_text(text)
        print(f"wrote {args.out}")
    else:
        print(text, end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


def committed_discrepancy(report: os.PathLike = results.REPORT,
                          experiments_dir: os.PathLike = EXPERIMENTS_DIR,
                          calibration: os.PathLike = CALIBRATION):
    """(joint calibration, discrepancy from every held-out series) of the committed results;
    the discrepancy None where the results cannot be read (an installed package ships no
    validation report)."""
    cal = parameters.joint_calibration(calibration, report)
    try:
        rows = results.read_removal_rows(report)
        pts = held_out_points(rows, experiments.load_any(experiments_dir).removal, cal)
    except results.ResultsError:
        return cal, None
    return cal, discrepancy.estimate(pts)
