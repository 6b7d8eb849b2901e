"""The terms of a time's interval: the acceleration's error, the slope of the curve at the
crossing, the shifts of the crossing by each parameter's uncertainty, and the calibration's
parameters with their uncertainties."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Dict, Mapping, Sequence, Tuple

import numpy as np
import pandas as pd

from .. import answers
from ..uncertainty import parameters
from .question import PredictError


#: the wear acceleration study (bench/RESULTS.md, "Wear acceleration", made at commit c1c5544
#: by bench/bench.py): per wear_speedup s, % removed of sorghum and of millet at 240 s of the
#: experiment; tests/postproc/test_pp_predict.py holds these rows to that file.
ACCELERATION_STUDY = ((1.0, 9.829, 8.903), (4.0, 9.858, 8.928), (16.0, 9.982, 9.015))
ACCELERATION_SOURCE = 'bench/RESULTS.md, "Wear acceleration"'


#: the window (s of the experiment, either side) of the curve's slope at the crossing
SLOPE_WINDOW_S = 10.0


# --------------------------------------------------------------------------------------------
# the acceleration's error
# --------------------------------------------------------------------------------------------

def acceleration_error(speedup: float, study=ACCELERATION_STUDY) -> float:
    """The acceleration's relative error of % removed at ``speedup``: the study's largest
    difference from s = 1 over the grains, as a fraction of the s = 1 value, linear between
    the accelerations it ran; refused beyond them (no measured error there). Taken as a
    standard uncertainty that scales with the removal (the study measured it at one time)."""
    s = [row[0] for row in study]
    if not s[0] <= speedup <= s[-1]:
        raise PredictError(f"--speedup {speedup:g}: the acceleration study ({ACCELERATION_SOURCE}) "
                           f"measured wear_speedup {s[0]:g} to {s[-1]:g}; beyond it its error is "
                           "unknown")
    base = study[0][1:]
    rel = [max(abs(v - b) / b for v, b in zip(row[1:], base)) for row in study]
    return float(np.interp(speedup, s, rel))


# --------------------------------------------------------------------------------------------
# the uncertainty of a time to a target
# --------------------------------------------------------------------------------------------

def slope_at(t: Sequence[float], y: Sequence[float], t0: float,
             window: float = SLOPE_WINDOW_S) -> float:
    """dY/dt of the curve around t0: the secant over t0 +- window, clipped to the curve."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    lo, hi = max(t0 - window, t[0]), min(t0 + window, t[-1])
    if not hi > lo:
        return math.nan
    return float((np.interp(hi, t, y) - np.interp(lo, t, y)) / (hi - lo))


def parameter_shifts(curve: Callable[[Mapping[str, float]], Tuple[np.ndarray, np.ndarray]],
                     params: Mapping[str, float], u: Mapping[str, float],
                     target: float) -> pd.DataFrame:
    """The time's standard uncertainty from each parameter's: half the difference of the
    curve's crossings of ``target`` with the parameter at value +- u (the others held), one
    side's shift where the other side does not reach the target. ``curve(params)`` gives the
    mean curve (t, % removed) at those parameters.

    Columns: ``parameter value u t_minus t_plus u_t note``."""
    rows = []
    for name, un in u.items():
        ends = []
        for sign in (-1.0, 1.0):
            p = dict(params)
            p[name] = params[name] + sign * un
            t, y = curve(p)
            ends.append(answers.crossing_time(t, y, target))
        t_minus, t_plus = ends
        note = ""
        if np.isfinite(t_minus) and np.isfinite(t_plus):
            u_t = abs(t_plus - t_minus) / 2.0
        else:
            t, y = curve(dict(params))
            t0 = answers.crossing_time(t, y, target)
            side = t_plus if np.isfinite(t_plus) else t_minus
            u_t = abs(side - t0) if np.isfinite(side) and np.isfinite(t0) else math.nan
            note = "one side only: the other does not reach the target in the run"
        rows.append({"parameter": name, "value": float(params[name]), "u": float(un),
                     "t_minus": t_minus, "t_plus": t_plus, "u_t": u_t, "note": note})
    return pd.DataFrame(rows, columns=["parameter", "value", "u", "t_minus", "t_plus", "u_t",
                                       "note"])


def combine(terms: Mapping[str, float]) -> float:
    """Standard uncertainties added in quadrature (NaN terms left out: each says why)."""
    vals = [v for v in terms.values() if v is not None and np.isfinite(v)]
    return float(math.sqrt(sum(v * v for v in vals))) if vals else math.nan


# --------------------------------------------------------------------------------------------
# the calibration
# --------------------------------------------------------------------------------------------

def calibration_parameters(path: Path) -> Dict[str, Dict[str, float]]:
    """The fitted parameters of a calibration file and their standard uncertainties, the
    header's terms in quadrature, each alone (:func:`tadd_post.uncertainty.parameters.
    joint_calibration` gives them with their covariance)."""
    return {n: {"value": e["value"], "u": math.hypot(e["cups"], e["experiment"])}
            for n, e in parameters.read_header(path).items()
            if e["cups"] > 0 or e["experiment"] > 0}
