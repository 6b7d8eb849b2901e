"""The answer from the runs: the time their mean curve reaches a target and its named
uncertainty (:class:`Answer`, :func:`answer`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np
import pandas as pd

from .. import answers, deck
from ..errors import TaddPostError
from ..runs import Run
from ..uncertainty import discrepancy, parameters
from ..uncertainty import flags as uflags
from ..uncertainty.flags import Flag
from ..uncertainty.interval import PredictionInterval, Term
from .curve import demand_curve, grain_removal_of, run_parameters
from .terms import ACCELERATION_SOURCE, acceleration_error, parameter_shifts, slope_at


@dataclass
class Answer:
    """The time to a target and its named uncertainty (:func:`answer`)."""

    target_pct: float
    t_s: float
    reached: bool
    u: Dict[str, float]          # parameters, seeds (se of the mean), acceleration,
    #                              discrepancy, total (the mean's standard uncertainty), s
    shifts: pd.DataFrame         # parameter_shifts of the calibration, with the gradient
    slope: float                 # %/s at the crossing
    sd_samples: float            # spread of one sample (one cup) of the crossing time
    n_samples: int
    t_end: float
    pct_end: float
    slope_end: float             # %/s over the last SLOPE_WINDOW_S of the run
    notes: List[str] = field(default_factory=list)
    interval: Optional[PredictionInterval] = None
    flags: List[Flag] = field(default_factory=list)


def _joint(calibration) -> Optional[parameters.JointCalibration]:
    """The calibration as a :class:`JointCalibration`: given so, or the old mapping of
    parameter -> value and u (then independent, its u all of the experiment's)."""
    if calibration is None or isinstance(calibration, parameters.JointCalibration):
        return calibration
    if not calibration:
        return None
    names = parameters.NAMES
    values = {n: float(calibration[n]["value"]) if n in calibration else math.nan
              for n in names}
    cov = np.diag([float(calibration[n]["u"]) ** 2 if n in calibration else 0.0
                   for n in names])
    return parameters.JointCalibration(values, cov, np.zeros((2, 2)), False,
                                       ["the parameters' uncertainties counted independent"])


def _gradient(shifts: pd.DataFrame, t0: float) -> Dict[str, float]:
    """d t / d parameter from the shifts: the two sides' difference over 2 u, or one side's."""
    g = {}
    for r in shifts.itertuples():
        if np.isfinite(r.t_minus) and np.isfinite(r.t_plus):
            g[r.parameter] = (r.t_plus - r.t_minus) / (2.0 * r.u)
        elif np.isfinite(r.t_plus) and np.isfinite(t0):
            g[r.parameter] = (r.t_plus - t0) / r.u
        elif np.isfinite(r.t_minus) and np.isfinite(t0):
            g[r.parameter] = (t0 - r.t_minus) / r.u
    return g


@dataclass
class ModelTerms:
    """What the kernel-state model puts in a time's interval (:mod:`.kernel_model`): its own
    error of % removed (pp, from its validation) and the window's sampling, a function of the
    time (the bootstrap standard error of % removed over the window's cups and their kernels,
    pp), each with what it is."""

    error_pp: float
    error_what: str
    se_pp: Callable[[float], float]
    se_what: str


def answer(runs: Sequence[Run], grain: str, target: float, speedup: float,
           calibration=None, curve=None, disc: Optional[discrepancy.Discrepancy] = None,
           flags: Sequence[Flag] = (), hull_pct: Optional[float] = None,
           lab_ahi_rel_u: Optional[float] = None,
           deck_path: Path = deck.DECK) -> Answer:
    """The time the runs' mean curve of ``grain`` reaches ``target`` % and its named
    uncertainty (module docstring). ``calibration``: a :class:`JointCalibration` (or the old
    mapping, counted independent); ``curve``: the re-weighted curve (default
    :func:`demand_curve` of the runs, its preset in the grains/ of ``deck_path``); ``disc``: the model's discrepancy, widened by the
    ``flags``; ``hull_pct``: the grain's coat, for the coat flag; ``lab_ahi_rel_u``: the lab
    AHI's relative uncertainty where the grain's modulus was fitted to it."""
    per_cup = [runs[0].info.grains_per_cup.get(c) for c in runs[0].info.cups_of(grain)]
    per_cup = [k for k in per_cup if k]
    kernels = f"; cups of {np.mean(per_cup):.0f} kernels" if per_cup else ""
    return answer_of(grain_removal_of(runs, grain), run_parameters(runs), target, speedup,
                     calibration, (lambda: curve) if curve else
                     (lambda: demand_curve(runs, grain, deck_path)),
                     disc, flags, hull_pct, lab_ahi_rel_u, kernels)


def answer_of(removal: pd.DataFrame, params: Dict[str, float], target: float, speedup: float,
              calibration, curve_of: Callable[[], Callable], disc=None,
              flags: Sequence[Flag] = (), hull_pct: Optional[float] = None,
              lab_ahi_rel_u: Optional[float] = None, kernels: str = "",
              model: Optional[ModelTerms] = None) -> Answer:
    """:func:`answer` from a removal table of replicate cups (``t_s cup grain pct_removed``)
    made with ``params``; ``curve_of()`` gives its curve re-weighted to other parameters;
    ``model``: the kernel-state model's terms, where it carried the curve past its window."""
    t_row = answers.time_to_removal(removal, [target]).iloc[0]
    mean = answers.mean_curve(removal)
    t, y = mean["t_s"].to_numpy(float), mean["pct_removed"].to_numpy(float)
    notes = []
    cal = _joint(calibration)
    u_par = {}
    if cal is not None:
        for n in parameters.NAMES:
            c = cal.values.get(n, math.nan)
            if not np.isfinite(c) or n not in params:
                continue
            if not math.isclose(params[n], c, rel_tol=1e-5):
                notes.append(f"the runs' {n} {params[n]:g} is not the calibration's {c:.6g}: "
                             "its uncertainty is not carried")
                continue
            if cal.u(n) > 0:   # a parameter known exactly moves nothing
                u_par[n] = cal.u(n)
    reached = bool(t_row["reached"])
    t0 = float(t_row["t_s"])
    shifts = pd.DataFrame(columns=["parameter", "value", "u", "t_minus", "t_plus", "u_t", "note"])
    slope = math.nan
    if reached:
        slope = slope_at(t, y, t0)
        if u_par:
            try:
                shifts = parameter_shifts(curve_of(), params, u_par, target)
            except TaddPostError as exc:
                notes.append(f"the calibration's uncertainty is not carried: {exc}")
    g = _gradient(shifts, t0) if len(shifts) else {}
    u_exp = parameters.propagate(g, cal.cov_experiment) if g else math.nan
    u_cups = parameters.propagate(g, cal.cov_cups) if g else math.nan
    u_cal = parameters.propagate(g, cal.cov) if g else math.nan
    # the acceleration's error of % removed at the target, over the curve's slope
    ok = reached and slope > 0
    u_acc = acceleration_error(speedup) * target / slope if ok else math.nan
    factor = uflags.discrepancy_factor(flags)
    u_disc = disc.sigma_pp * factor / slope if ok and disc is not None else math.nan
    flags = list(flags)
    u_coat = math.nan
    if ok and hull_pct is not None and cal is not None and "endosperm" in u_par:
        checked = answers.crossing_time(t, y, hull_pct + uflags.COAT_CHECKED_PP)
        f, u_coat = uflags.coat_flag(target, hull_pct, t0, checked,
                                     cal.u("endosperm") / cal.values["endosperm"])
        if f is not None:
            flags.append(f)
        else:
            u_coat = math.nan
    u_lab = t0 * lab_ahi_rel_u if ok and lab_ahi_rel_u else math.nan
    se = float(t_row["se_replicates"])
    n = int(t_row["n_replicates"])
    se_what = f"over {n} samples (every cup of every seed); more seeds shrink it"
    u_model = math.nan
    if model is not None:
        # the window's sampling (its cups and kernels resampled) in place of the cups' own
        # spread, which it holds; the model's own error over the slope, widened by the flags
        u_model = model.error_pp * factor / slope if ok else math.nan
        se_pp = model.se_pp(t0) if reached else math.nan
        if np.isfinite(se_pp) and ok:
            se, se_what = se_pp / slope, f"{model.se_what}: {se_pp:.2g} pp over the slope"
    terms = [
        Term("parameters, from the experiment's rounding", u_exp,
             "wear_scale and endosperm fitted jointly to sorghum's 60 s line and its weighed "
             "8.5 %, their covariance propagated"
             + (f" (correlation {cal.correlation:+.2f})" if cal is not None and cal.joint
                else " (counted independent)")),
        Term("parameters, from the calibration's cups", u_cups,
             "the jackknife over the calibration's replicate cups"),
        Term("model's discrepancy", u_disc,
             (f"{disc.sigma_pp:.2g} pp, the misses on {disc.dof} series the calibration did "
              f"not see beyond their rounding" + (f", times {factor:.3g} for the flags"
                                                  if factor > 1 else "")
              + f", over the slope {slope:.3g} %/s") if disc is not None else "-",
             disc.dof if disc is not None and disc.dof > 0 else math.inf),
        Term("acceleration", u_acc,
             f"wear_speedup {speedup:g}: {100 * acceleration_error(speedup):.2g} % of the "
             f"removal ({ACCELERATION_SOURCE})"),
        Term("standard error of the mean", se, se_what)]
    if model is not None:
        terms.append(Term("kernel-state model's error", u_model,
                          f"{model.error_pp:.2g} pp: {model.error_what}"
                          + (f", times {factor:.3g} for the flags" if factor > 1 else "")
                          + f", over the slope {slope:.3g} %/s"))
    if np.isfinite(u_coat):
        terms.append(Term("past the checked coat", u_coat, "the coat flag's rule"))
    if np.isfinite(u_lab):
        terms.append(Term("lab's AHI", u_lab, f"the modulus fitted to the lab's AHI, "
                          f"{100 * lab_ahi_rel_u:.2g} % of it: times scale with it"))
    interval = PredictionInterval(
        t0, "s", [x for x in terms if x.known or x.name.startswith("model")],
        sample_sd=float(t_row["sd_replicates"]), sample_dof=max(n - 1, 1),
        sample_what=("the model's spread cup to cup of its simulated kernels: not a lab's "
                     "replicate scatter (weighing, moisture, the sample drawn), which the "
                     "paper does not give" + kernels)) if reached else None
    u = {"calibration": u_cal, "seeds": se, "acceleration": u_acc, "discrepancy": u_disc,
         "parameters_experiment": u_exp, "parameters_cups": u_cups, "kernel_state": u_model}
    u["total"] = interval.u if interval is not None else math.nan
    if len(shifts):
        shifts = shifts.assign(gradient=[g.get(p_, math.nan) for p_ in shifts["parameter"]])
    if t_row["note"]:
        notes.append(str(t_row["note"]))
    if cal is not None:
        notes += cal.notes
    return Answer(target_pct=float(target), t_s=t0, reached=reached, u=u,
                  shifts=shifts, slope=slope, sd_samples=float(t_row["sd_replicates"]),
                  n_samples=n, t_end=float(t_row["t_end"]),
                  pct_end=float(t_row["pct_at_end"]), slope_end=slope_at(t, y, float(t[-1])),
                  notes=notes, interval=interval, flags=flags)
