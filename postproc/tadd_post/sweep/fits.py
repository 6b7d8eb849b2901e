"""The paper's forms (eqs 21-26) fitted to a sweep's rates, beside the paper's own fits.

The paper's coefficients are data, in ``data/experiments/sweep_fits.csv`` (with their sources
and the unit note: eqs 21-24 are printed as "% per second" but their numbers are % per
minute; eqs 25-26 fit Table 3 in no unit, so only their direction is compared). Our rates are
in % per second (the slope of eq 20 over the dehulling).
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Dict, Optional, Sequence

import numpy as np
import pandas as pd

from .. import analysis, experiments
from ..errors import AnalysisError, ExperimentDataError
from ..experiments import Column
from .results import case_means
from .parameters import PARAMETERS, RAD_PER_RPM, Parameter

SWEEP_FITS_FILE = "sweep_fits.csv"
COEFFICIENTS = ("b0", "b1", "c3", "c2", "c1", "c0")
#: the unit of a rate as the paper's eqs give it -> factor to % per second
TO_PCT_PER_S = {"% per s": 1.0, "% per min": 1.0 / 60.0}

SWEEP_FITS_SCHEMA = (
    Column("grain", "text"),
    Column("parameter", "choice", choices=("shear_modulus", "rpm", "disk_friction")),
    Column("eq", "number", minimum=1.0),
    Column("form", "choice", choices=("ln_linear", "cubic")),
    Column("x_unit", "text", meaning="unit of x: MPa (G), rad/s (disk speed r), - (mu)"),
    *(Column(c, "number", may_be_blank=True) for c in COEFFICIENTS),
    Column("r2", "number", minimum=0.0, maximum=1.0),
    Column("printed_unit", "text", meaning="the rate's unit as the paper prints it"),
    Column("rate_unit", "choice", choices=("% per s", "% per min", "-"),
           meaning="the unit the rate's numbers are in (eq 21 at 1000 MPa = Table 3's a); "
                   "- where no unit fits"),
    Column("use", "choice", choices=("value", "direction"),
           meaning="value: compare rates; direction: compare only whether the rate rises"),
    Column("trend_in_text", "text", meaning="the trend the paper's text states"),
    Column("source", "text"),
    Column("note", "text", may_be_blank=True),
)


@functools.lru_cache(maxsize=None)
def _paper_fits(path: str) -> pd.DataFrame:
    df = experiments.read_table(path, SWEEP_FITS_SCHEMA, "paper's sweep fits CSV")
    for _, r in df.iterrows():
        need = ("b0", "b1") if r["form"] == "ln_linear" else ("c3", "c2", "c1", "c0")
        if any(np.isnan(r[c]) for c in need):
            raise ExperimentDataError(path, f"a {r['form']} fit needs {', '.join(need)}",
                                      line=int(r["_line"]))
        if (r["use"] == "value") != (r["rate_unit"] != "-"):
            raise ExperimentDataError(path, "use 'value' needs a rate_unit, 'direction' has "
                                            "rate_unit -", line=int(r["_line"]))
    if df.duplicated(["grain", "parameter"]).any():
        raise ExperimentDataError(path, "a (grain, parameter) fit is given twice")
    return df


def paper_fits(path=None) -> pd.DataFrame:
    """The paper's fits of eqs 21-26 (default: data/experiments/sweep_fits.csv), validated."""
    return _paper_fits(str(Path(path) if path else experiments.default_dir() / SWEEP_FITS_FILE))


def paper_fit(param: Parameter, grain: str) -> Optional[dict]:
    """The paper's fit of the rate against ``param`` for ``grain`` (None if it has none):
    ``eq coef r2 rate_unit use trend_in_text``."""
    df = paper_fits()
    d = df[(df["grain"] == grain) & (df["parameter"] == param.var)]
    if d.empty:
        return None
    r = d.iloc[0]
    return {"eq": int(r["eq"]), "coef": {c: float(r[c]) for c in COEFFICIENTS if np.isfinite(r[c])},
            "r2": float(r["r2"]), "rate_unit": r["rate_unit"], "use": r["use"],
            "printed_unit": r["printed_unit"],
            "trend_in_text": r["trend_in_text"]}


def _r2(y: np.ndarray, yhat: np.ndarray) -> float:
    """R^2 of a least-squares fit with a constant term: that of y against its fitted values
    (analysis.fit_line's R^2, the one definition of the package)."""
    if np.ptp(yhat) == 0:
        return 1.0 if np.allclose(y, yhat, rtol=0, atol=0) else float("nan")
    return analysis.fit_line(yhat, y)["r2"]


def fit_series(x: Sequence[float], rate: Sequence[float], form: str) -> dict:
    """Least-squares fit of the rate against x in one of the paper's forms:

    - ``ln_linear``: ln S = b0 + b1 x (eqs 21, 22, 25, 26), R^2 of ln S; needs S > 0 (other
      points are left out, with a note);
    - ``cubic``: S = c3 x^3 + c2 x^2 + c1 x + c0 (eqs 23, 24), R^2 of S; with fewer than 4
      points the degree drops to n - 1 (noted); with exactly 4 the fit passes through them
      (R^2 = 1, as the paper's);
    - ``linear``: S = b0 + b1 x.

    Returns ``coef`` (name -> value), ``r2``, ``n``, ``degree``, ``note``.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(rate, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    note = []
    if form == "ln_linear":
        pos = y > 0
        if not pos.all():
            note.append(f"{int((~pos).sum())} point(s) with rate <= 0 left out of ln S")
        x, y = x[pos], np.log(y[pos])
    if form not in ("ln_linear", "linear", "cubic"):
        raise ValueError(f"unknown fit form {form!r}")
    n_x = len(np.unique(x))
    if n_x < 2:
        raise AnalysisError(f"a {form} fit needs two or more distinct values, got {n_x}")
    if form in ("ln_linear", "linear"):
        line = analysis.fit_line(x, y)
        return {"coef": {"b1": line["a"], "b0": line["b"]}, "r2": line["r2"], "n": int(len(x)),
                "degree": 1, "note": "; ".join(note)}
    degree = min(3, n_x - 1)
    if degree < 3:
        note.append(f"only {n_x} values: degree {degree} instead of a cubic")
    elif n_x == 4:
        note.append("4 values, 4 coefficients: the cubic passes through every point")
    coefs = np.polyfit(x, y, degree)           # highest power first
    r2 = _r2(y, np.polyval(coefs, x))
    names = [f"c{k}" for k in range(degree, -1, -1)]
    return {"coef": {n: float(c) for n, c in zip(names, coefs)}, "r2": float(r2),
            "n": int(len(x)), "degree": degree, "note": "; ".join(note)}


def fit_predict(fit: dict, form: str, x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    c = fit["coef"]
    if form == "cubic":
        y = sum(c.get(f"c{k}", 0.0) * x ** k for k in range(4))
    else:
        y = c["b0"] + c["b1"] * x
    return np.exp(y) if form == "ln_linear" else y


def paper_predict(param: Parameter, grain: str, x) -> Optional[np.ndarray]:
    """The paper's equation at x (in its fit unit), in its own rate unit (None if none)."""
    p = paper_fit(param, grain)
    if not p:
        return None
    return fit_predict({"coef": p["coef"]}, param.form, x)


def trend(values_file_unit: Sequence[float], rate: Sequence[float], parameter: str) -> str:
    """Direction of the rate with the parameter, in words: 'rises', 'falls' or 'flat' (from the
    sign of the least-squares slope of the case means; 'flat' if the change it predicts over the
    range is under 2 % of the mean rate). For the disk speed, with values at and on both sides of
    1500 rpm: ', levels off above 1500 rpm' when the slope above 1500 rpm is under half that
    below."""
    x = np.asarray(values_file_unit, dtype=float)
    y = np.asarray(rate, dtype=float)
    if len(np.unique(x)) < 2:
        return "-"
    slope = np.polyfit(x, y, 1)[0]
    scale = abs(float(np.mean(y))) or 1.0
    if abs(slope * np.ptp(x)) < 0.02 * scale:
        word = "flat"
    else:
        word = "rises" if slope > 0 else "falls"
    if parameter == "rpm" and word == "rises":
        lo, hi = x <= 1500 + 1e-9, x >= 1500 - 1e-9
        if len(np.unique(x[lo])) >= 2 and len(np.unique(x[hi])) >= 2:
            s_lo = np.polyfit(x[lo], y[lo], 1)[0]
            s_hi = np.polyfit(x[hi], y[hi], 1)[0]
            word += ", levels off above 1500 rpm" if s_hi < 0.5 * s_lo else ", no levelling off"
    return word


def _agrees(ours: str, paper: str) -> str:
    if not paper or ours == "-":
        return "-"
    main_ours, main_paper = ours.split(",")[0], paper.split(",")[0]
    if main_ours != main_paper:
        return "no"
    if "levels off" in paper:
        return "yes" if "levels off" in ours else "partly (no levelling off)"
    return "yes"


def fit_table(table: pd.DataFrame) -> pd.DataFrame:
    """The paper's forms fitted to the case means of each grain and parameter, beside the
    paper's coefficients. Columns: ``grain parameter form x_unit n our_coefficients our_r2
    paper_eq paper_coefficients paper_r2 our_trend paper_trend agrees paper_eq_trend note`` plus
    the raw coefficients as ``our_<name>`` / ``paper_<name>`` columns. ``paper_trend`` is the
    trend the paper states in words (``agrees`` compares ours with it); ``paper_eq_trend`` is
    the trend of the paper's own equation over the values of the sweep (eq 24 for millet falls
    over 500-2000 rpm, against the paper's text); ``paper_rate_unit`` and ``paper_use`` say
    what its numbers are (data/experiments/sweep_fits.csv)."""
    means = case_means(table)
    rows = []
    for (grain, param_key), d in means.groupby(["grain", "parameter"], sort=False):
        p = PARAMETERS[param_key]
        x = d["value"].to_numpy(float) * p.to_fit
        row = {"grain": grain, "parameter": param_key, "form": FORM_TEXT[p.form].format(x=_x(p)),
               "x_unit": p.fit_unit, "n": len(d)}
        try:
            f = fit_series(x, d["rate_mean"].to_numpy(float), p.form)
            row.update({f"our_{k}": v for k, v in f["coef"].items()})
            row["our_coefficients"] = _coef_text(f["coef"])
            row["our_r2"], row["note"] = f["r2"], f["note"]
        except AnalysisError as exc:
            row.update(our_coefficients="-", our_r2=np.nan, note=str(exc))
        paper = paper_fit(p, grain)
        if paper:
            row.update({f"paper_{k}": v for k, v in paper["coef"].items()})
            row.update(paper_eq=paper["eq"], paper_coefficients=_coef_text(paper["coef"]),
                       paper_r2=paper["r2"], paper_rate_unit=paper["rate_unit"],
                       paper_use=paper["use"])
        else:
            row.update(paper_eq="-", paper_coefficients="-", paper_r2=np.nan,
                       paper_rate_unit="-", paper_use="-")
        row["our_trend"] = trend(d["value"], d["rate_mean"], param_key)
        row["paper_trend"] = paper["trend_in_text"] if paper else "-"
        pp = paper_predict(p, grain, x)
        row["paper_eq_trend"] = trend(d["value"], pp, param_key) if pp is not None else "-"
        row["agrees"] = _agrees(row["our_trend"], paper["trend_in_text"] if paper else "")
        rows.append(row)
    lead = ["grain", "parameter", "form", "x_unit", "n", "our_coefficients", "our_r2", "paper_eq",
            "paper_coefficients", "paper_r2", "our_trend", "paper_trend", "agrees", "paper_eq_trend",
            "note"]
    out = pd.DataFrame(rows)
    if out.empty:
        return pd.DataFrame(columns=lead)
    return out[lead + [c for c in out.columns if c not in lead]]


FORM_TEXT = {"ln_linear": "ln S = b0 + b1 {x}", "cubic": "S = c3 {x}^3 + c2 {x}^2 + c1 {x} + c0",
             "linear": "S = b0 + b1 {x}"}


def _x(p: Parameter) -> str:
    return {"shear_modulus": "G", "shear_modulus_mpa": "G", "rpm": "r", "disk_friction": "mu",
            "retention": "t"}[p.key]


def _coef_text(coef: Dict[str, float]) -> str:
    return ", ".join(f"{k} = {v:.4g}" for k, v in coef.items())


# --------------------------------------------------------------------------------------------
# the paper's numbers in consistent units, and the rate ratios it implies
# --------------------------------------------------------------------------------------------

def paper_units_table(table: pd.DataFrame) -> pd.DataFrame:
    """At every value of the sweep that has a paper fit: our rate and the paper's equation,
    each in % per second and % per minute. Columns ``grain parameter value unit eq
    our_pct_per_s our_pct_per_min paper_pct_per_min paper_pct_per_s paper_over_ours note``;
    the paper's rate is NaN where its eq is compared by direction only (eqs 25-26)."""
    rows = []
    means = case_means(table)
    for (grain, key), d in means.groupby(["grain", "parameter"], sort=False):
        p = PARAMETERS[key]
        paper = paper_fit(p, grain)
        if not paper:
            continue
        x = d["value"].to_numpy(float) * p.to_fit
        pred = paper_predict(p, grain, x)
        for value, ours, pp in zip(d["value"], d["rate_mean"], pred):
            row = {"grain": grain, "parameter": key, "value": value, "unit": p.unit,
                   "eq": paper["eq"], "our_pct_per_s": ours, "our_pct_per_min": 60.0 * ours}
            if paper["use"] == "value":
                per_s = pp * TO_PCT_PER_S[paper["rate_unit"]]
                row.update(paper_pct_per_s=per_s, paper_pct_per_min=60.0 * per_s,
                           paper_over_ours=per_s / ours if ours else np.nan,
                           note=f"printed as {paper['printed_unit']}, its numbers are "
                                f"{paper['rate_unit']}")
            else:
                row.update(paper_pct_per_s=np.nan, paper_pct_per_min=np.nan,
                           paper_over_ours=np.nan,
                           note=f"eq {paper['eq']} gives {pp:.3g}, no unit fits Table 3: "
                                "direction only")
            rows.append(row)
    cols = ["grain", "parameter", "value", "unit", "eq", "our_pct_per_s", "our_pct_per_min",
            "paper_pct_per_min", "paper_pct_per_s", "paper_over_ours", "note"]
    return pd.DataFrame(rows, columns=cols)


#: the ratios the paper's trends ask for: does the rate level off above 1500 rpm, how much does G matter?
RATIOS = (("rpm", 2000.0, 1500.0, "rate(2000 rpm) / rate(1500 rpm)"),
          ("shear_modulus", 500.0, 2000.0, "rate(500 MPa) / rate(2000 MPa)"))


def ratio_table(table: pd.DataFrame) -> pd.DataFrame:
    """rate(2000)/rate(1500) rpm and rate(500)/rate(2000) MPa per grain: ours from the case
    means at those values (or from our fit in the paper's form when the sweep lacks a value
    but spans it), the paper's from its equation (a ratio: its unit drops out). Columns
    ``grain ratio ours ours_from paper paper_eq``."""
    rows = []
    means = case_means(table)
    fits = fit_table(table) if len(table) else pd.DataFrame()
    for var, num, den, label in RATIOS:
        for (grain, key), d in means.groupby(["grain", "parameter"], sort=False):
            p = PARAMETERS[key]
            if p.var != var:
                continue
            x = d["value"].to_numpy(float) * p.to_fit       # MPa or rad/s
            at = {v: r for v, r in zip(x, d["rate_mean"])}
            xn, xd = _in_fit_unit(p, num), _in_fit_unit(p, den)
            hit = [next((r for v, r in at.items() if np.isclose(v, w, rtol=1e-9)), None)
                   for w in (xn, xd)]
            if None not in hit:
                ours, source = hit[0] / hit[1], "case means"
            elif x.min() <= min(xn, xd) and x.max() >= max(xn, xd) and len(fits):
                f = fits[(fits["grain"] == grain) & (fits["parameter"] == key)]
                coef = {c: f.iloc[0][f"our_{c}"] for c in COEFFICIENTS
                        if f"our_{c}" in f.columns and pd.notna(f.iloc[0][f"our_{c}"])}
                if coef:
                    y = fit_predict({"coef": coef}, p.form, np.array([xn, xd]))
                    ours, source = y[0] / y[1], "our fit"
                else:
                    ours, source = np.nan, "-"
            else:
                ours, source = np.nan, "values not in the sweep"
            paper = paper_fit(p, grain)
            pp = paper_predict(p, grain, np.array([xn, xd])) if paper else None
            rows.append({"grain": grain, "ratio": label, "ours": ours, "ours_from": source,
                         "paper": pp[0] / pp[1] if pp is not None else np.nan,
                         "paper_eq": paper["eq"] if paper else "-"})
    return pd.DataFrame(rows, columns=["grain", "ratio", "ours", "ours_from", "paper", "paper_eq"])


def _in_fit_unit(p: Parameter, value: float) -> float:
    """A value of RATIOS (rpm, MPa) in the fit unit of p (rad/s, MPa)."""
    return value * RAD_PER_RPM if p.var == "rpm" else value
