"""``tadd-post predict``: grain X at disk speed Y, how long to remove Z %?

The deck runs with every cup of the mill filled with the grain, at the committed calibration
(``decks/calibration.in``), with the wear accelerated (``wear_speedup``) within the range the
acceleration study measured, for a few replicate seeds; the answer is the time at which the
mean curve of every cup of every seed reaches Z % removed (:func:`tadd_post.answers.
time_to_removal`), with a 95 % interval whose terms are named (:mod:`tadd_post.uncertainty`):

- the fitted parameters, from the experiment's rounding and from the calibration's cups:
  wear_scale and endosperm are fitted jointly to the same sorghum data, so their covariance
  (:func:`tadd_post.uncertainty.parameters.joint_calibration`) is carried through the time's
  derivatives by them. The derivatives come from the runs themselves: each grain's removal
  demand (f_wear[5]) is re-weighted to the parameter moved by +- u
  (:func:`tadd_post.calibrate.model_curves`, the calibration's own model);
- the model's discrepancy: its misses on the series the calibration did not see, beyond their
  rounding (:mod:`tadd_post.uncertainty.discrepancy`, from the committed validation results),
  over the curve's slope; widened by the flags' rule where the question leaves what was
  checked (:mod:`tadd_post.uncertainty.flags`);
- the acceleration's: the study's relative difference of the accelerated % removed from the
  unaccelerated one (:data:`ACCELERATION_STUDY`), times the target, over the curve's slope;
- the standard error of the mean over the samples (every cup of every seed), which more seeds
  shrink; the spread between samples (the model's, cup to cup) gives one sample's interval
  apart;
- the lab's AHI, where the grain's modulus was fitted to it and its uncertainty is given.

A target the run does not reach is "not reached", with the time a run needs by the hull rule
and that run's wall time from this one's.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

from . import answers, deck
from .errors import TaddPostError
from .runs import Run
from .uncertainty import discrepancy, parameters
from .uncertainty import flags as uflags
from .uncertainty.flags import Flag
from .uncertainty.interval import PredictionInterval, Term

#: replicate seeds by default: each fills every cup, so 2 seeds of 6 cups are 12 samples
DEFAULT_SEEDS = 2
#: the acceleration of make validate's 240 s runs and of the calibration's long run
DEFAULT_SPEEDUP = 4.0
#: the experiment time simulated by default: make validate's longest series, 240 s, and a
#: quarter more, so that the curve moved by the calibration's uncertainty (about 4 % in
#: wear_scale) still crosses a target reached near 240 s
DEFAULT_TIME_S = 300.0
#: the wear acceleration study (bench/RESULTS.md, "Wear acceleration", made at commit c1c5544
#: by bench/bench.py): per wear_speedup s, % removed of sorghum and of millet at 240 s of the
#: experiment; tests/postproc/test_pp_predict.py holds these rows to that file.
ACCELERATION_STUDY = ((1.0, 9.829, 8.903), (4.0, 9.858, 8.928), (16.0, 9.982, 9.015))
ACCELERATION_SOURCE = 'bench/RESULTS.md, "Wear acceleration"'
#: the removal table and the grain dumps every this many s of the experiment (at the default
#: acceleration 4: the deck's own output_every 0.5 s and dump_every 1 s simulated), or 1/40
#: and 1/20 of a shorter run
OUTPUT_EVERY_S, DUMP_EVERY_S = 2.0, 4.0
#: the window (s of the experiment, either side) of the curve's slope at the crossing
SLOPE_WINDOW_S = 10.0

#: deck options predict sets itself, and the option of predict that sets each
RESERVED = {"rpm": "--rpm", "seed": "--seeds", "retention": "--time",
            "wear_speedup": "--speedup", "output_every": "--time",
            "dump_every": "--time (the calibration's sensitivity needs the grain dumps)",
            "wear_scale": "the committed calibration", "endosperm": "the committed calibration",
            "hull_preset": "the committed calibration", "size_spread": "the committed calibration",
            "out": "--out"}
_CUP = re.compile(r"cup\d+")


class PredictError(TaddPostError):
    """A prediction that cannot be made as asked."""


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


# --------------------------------------------------------------------------------------------
# the question and its runs
# --------------------------------------------------------------------------------------------

@dataclass
class Question:
    """Grain X at disk speed Y: how long to remove Z %? With the runs that answer it."""

    grain: str
    rpm: float
    target_pct: float
    time_s: float = DEFAULT_TIME_S
    seeds: int = DEFAULT_SEEDS
    speedup: float = DEFAULT_SPEEDUP
    extra: Dict[str, str] = field(default_factory=dict)   # other -var options, as given

    @property
    def retention(self) -> float:
        """Simulated retention: the experiment time over the acceleration."""
        return self.time_s / self.speedup


def check_grain(grain: str, deck_path: Path = deck.DECK) -> None:
    """The grain must be a preset of the deck; the error suggests the closest names."""
    known = deck.grains(deck_path)
    if grain not in known:
        close = difflib.get_close_matches(grain, known, n=3, cutoff=0.6)
        hint = f"; did you mean {' or '.join(close)}?" if close else \
            f"; the grains are {', '.join(known)}"
        raise PredictError(f"grain {grain!r}: there is no preset "
                           f"{deck.grains_dir(deck_path).name}/{grain}.in{hint}")


def check_extra(extra: Mapping[str, str]) -> None:
    """Options predict sets itself cannot be given with -var."""
    for name, value in extra.items():
        if _CUP.fullmatch(name):
            raise PredictError(f"-var {name} {value}: predict fills every cup with the grain")
        if name in RESERVED:
            raise PredictError(f"-var {name} {value}: predict sets {name} from "
                               f"{RESERVED[name]}")


def n_cups() -> int:
    """The cups of the meshes the runs use (those make built, else meshes/geometry.in)."""
    return deck.mill_cups()


def run_variables(q: Question, seed: int, cups: int) -> Dict[str, str]:
    """The -var options of one seed's run."""
    out = {f"cup{k}": q.grain for k in range(1, cups + 1)}
    output = min(OUTPUT_EVERY_S, q.time_s / 40.0)
    dump = min(DUMP_EVERY_S, q.time_s / 20.0)
    # the contact tables average 1 ms windows (decks/in.tadd): whole milliseconds
    output_sim = max(round(output / q.speedup / 1e-3), 1) * 1e-3
    out.update(rpm=f"{q.rpm:.6g}", seed=str(seed), retention=f"{q.retention:.6g}",
               wear_speedup=f"{q.speedup:.6g}", output_every=f"{output_sim:.6g}",
               dump_every=f"{dump / q.speedup:.6g}")
    out.update(q.extra)
    return out


def hardness_pa(q: Question, deck_path: Path = deck.DECK) -> float:
    """The modulus of rigidity the wear law gets: -var shear_modulus if > 0, else the
    preset's fitted one (grain_G_fitted, written by tadd-post calibrate) if > 0, else its
    grain_G (Table 1 for the paper's grains)."""
    g = q.extra.get("shear_modulus")
    if g is not None:
        try:
            if float(g) > 0:
                return float(g)
        except ValueError:
            raise PredictError(f"-var shear_modulus {g}: not a number") from None
    p = deck.preset(q.grain, deck_path)
    fitted = float(p.get("grain_G_fitted", 0) or 0)
    return fitted if fitted > 0 else float(p["grain_G"])


def validated_kernels(cov, deck_path: Path = deck.DECK) -> Tuple[float, float]:
    """The kernels per cup make validate ran: its grains' presets' grain_count (Table 2)."""
    n = [float(deck.preset(g, deck_path)["grain_count"]) for g in cov.grains]
    return min(n), max(n)


def kernels_per_cup(q: Question, deck_path: Path = deck.DECK) -> int:
    """The kernels a cup of the question holds: -var sample_mass (g) over the preset's kernel
    mass, else -var grains, else the preset's grain_count (decks/in.tadd)."""
    try:
        sample_g = float(q.extra.get("sample_mass", 0) or 0)
        grains = int(float(q.extra.get("grains", 0) or 0))
    except ValueError:
        raise PredictError("-var sample_mass / grains: not a number") from None
    if grains > 0 and sample_g <= 0:
        return grains
    p = deck.preset(q.grain, deck_path)
    if sample_g > 0:
        kernel_kg = 4.0 / 3.0 * math.pi * float(p["grain_radius"]) ** 3 * float(p["grain_density"])
        return max(1, round(sample_g * 1e-3 / kernel_kg))
    return int(float(p["grain_count"]))


def breakage_on(q: Question) -> bool:
    b = q.extra.get("breakage", "0")
    try:
        return float(b) != 0
    except ValueError:
        raise PredictError(f"-var breakage {b}: 0 or 1") from None


def question_flags(q: Question, cov, modulus_pa: float, kernels: Optional[float],
                   t_answer: Optional[float] = None) -> List[Flag]:
    """The flags of the question (:mod:`tadd_post.uncertainty.flags`); PredictError where
    predict refuses."""
    try:
        return uflags.question_flags(
            rpm=q.rpm, rpm_range=cov.rpm, modulus_pa=modulus_pa,
            modulus_range=cov.shear_modulus_pa, kernels=kernels,
            kernels_range=validated_kernels(cov), grain=q.grain, grains=cov.grains,
            breakage=breakage_on(q), t_s=t_answer, t_range=cov.t_s)
    except uflags.FlagRefused as exc:
        raise PredictError(str(exc)) from None


_AHI_NOTE = re.compile(r"abrasive hardness index measured \([^)]*\):\s*([0-9.eE+-]+) s")


def preset_lab_ahi(grain: str, deck_path: Path = deck.DECK) -> Optional[float]:
    """The lab's AHI that ``grain new --ahi`` noted in the preset (s), or None."""
    path = deck.grains_dir(deck_path) / f"{grain}.in"
    m = _AHI_NOTE.search(path.read_text()) if path.is_file() else None
    return float(m.group(1)) if m else None


def parse_lab_ahi(text: str) -> Tuple[float, Optional[float]]:
    """``SECONDS`` or ``SECONDS+-SD`` (the lab's AHI and its standard uncertainty, s)."""
    head, sep, tail = text.replace(" ", "").partition("+-")
    try:
        ahi = float(head)
        sd = float(tail) if sep else None
    except ValueError:
        raise PredictError(f"--lab-ahi {text}: give SECONDS or SECONDS+-SD, e.g. 30+-2") from None
    if not (ahi > 0 and math.isfinite(ahi)) or (sd is not None and not (sd >= 0 and
                                                                        math.isfinite(sd))):
        raise PredictError(f"--lab-ahi {text}: an AHI > 0 s and an uncertainty >= 0 s")
    return ahi, sd


def lab_ahi_rel_u(grain: str, ahi: Optional[float], sd: Optional[float],
                  deck_path: Path = deck.DECK) -> Tuple[Optional[float], str]:
    """(relative u, why): the lab AHI's relative uncertainty where the grain's modulus was
    fitted to its AHI (grain_G_fitted in the preset): a fitted modulus scales with the AHI it is
    fitted to, and every time with the modulus (the wear law's 1/G, in the coat), so the times
    carry sd / AHI. None where it does not enter, and why."""
    if ahi is None:
        return None, "no lab AHI given (--lab-ahi) or noted in the preset"
    fitted = float(deck.preset(grain, deck_path).get("grain_G_fitted", 0) or 0) > 0
    if sd is None:
        return None, (f"the lab's AHI {ahi:g} s, no uncertainty given (--lab-ahi "
                      f"{ahi:g}+-SD)")
    if not fitted:
        return None, (f"the lab's AHI {ahi:g} +- {sd:g} s is a comparison, not a datum of the "
                      f"runs: {grain}'s modulus was not fitted to it")
    return sd / ahi, f"the lab's AHI {ahi:g} +- {sd:g} s, to which the modulus was fitted"


def lab_ahi_line(ahi: Answer, lab: float, sd: Optional[float], fitted: bool) -> str:
    """The lab's AHI beside the model's: the model's minus the lab's against the 95 % interval
    of that difference (the model's terms and the lab's own uncertainty); for a modulus fitted
    to that AHI, the calibration's target given back, and said so."""
    head = f"  the lab's AHI: {lab:g} s" + (f" +- {sd:g} s" if sd is not None else "")
    if fitted:
        return head + (" (the modulus was fitted to it: the model's AHI is that target given "
                       "back, not a prediction; its uncertainty is in every time above)")
    if not ahi.reached or ahi.interval is None:
        return head + " (the model's does not reach 1 % in the run: no comparison)"
    terms = list(ahi.interval.terms)
    if sd is not None:
        terms.append(Term("lab's AHI", sd, "the lab's own"))
    diff = PredictionInterval(ahi.t_s - lab, "s", terms)
    inside = abs(diff.value) <= diff.half_width
    return head + (f"; the model's minus the lab's {diff.value:+.3g} s, "
                   f"{'inside' if inside else 'outside'} the 95 % interval of the difference "
                   f"+- {diff.half_width:.3g} s" + ("" if sd is not None else
                                                    " (the lab's uncertainty not given)"))


def extrapolations(q: Question, cov, shear_modulus_pa: float,
                   t_answer: Optional[float] = None) -> List[str]:
    """What of the question lies outside what validation covers (``cov``:
    :func:`tadd_post.validation.covered`), one sentence each; empty inside it. ``t_answer``:
    the time found, once the runs have answered (a time beyond the validated ones)."""
    out = []

    def outside(value, rng):
        return not (rng[0] - 1e-9 * abs(rng[0]) <= value <= rng[1] + 1e-9 * abs(rng[1]))

    def span(rng, unit, scale=1.0):
        a, b = rng[0] / scale, rng[1] / scale
        return f"{a:g} {unit}" if a == b else f"{a:g}-{b:g} {unit}"

    if outside(q.rpm, cov.rpm):
        out.append(f"disk speed {q.rpm:g} rpm: validation covers {span(cov.rpm, 'rpm')} (make "
                   "sweep studies the trend with speed, no experiment compares it)")
    if outside(shear_modulus_pa, cov.shear_modulus_pa):
        out.append(f"modulus of rigidity {shear_modulus_pa / 1e6:g} MPa: validation covers "
                   f"{span(cov.shear_modulus_pa, 'MPa', 1e6)}")
    if outside(q.target_pct, cov.pct_removed):
        out.append(f"removal {q.target_pct:g} %: validation covers "
                   f"{span(cov.pct_removed, '%')} removed")
    if t_answer is not None and np.isfinite(t_answer) and outside(t_answer, (0.0, cov.t_s[1])):
        out.append(f"{t_answer:.4g} s of dehulling: validation covers up to {cov.t_s[1]:g} s")
    if q.grain not in cov.grains:
        out.append(f"grain {q.grain}: not one of the grains validation compares with the "
                   f"experiment ({', '.join(cov.grains)}); its preset's values are its own")
    return out


# --------------------------------------------------------------------------------------------
# the answer from the runs
# --------------------------------------------------------------------------------------------

def grain_removal_of(runs: Sequence[Run], grain: str) -> pd.DataFrame:
    """% removed of every cup of ``grain`` of every run, each cup a replicate sample
    (``cup`` labelled CUP@RUN, no run column: :func:`tadd_post.answers.replicate_kind`)."""
    frames = []
    for r in runs:
        d = r.removal()
        d = d[d["grain"] == grain].copy()
        d["cup"] = d["cup"].astype(str) + "@" + r.label
        frames.append(d)
    out = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    if out.empty:
        raise PredictError(f"no cup of {grain} in the runs")
    return out


def demand_curve(runs: Sequence[Run], grain: str, deck_path: Path = deck.DECK):
    """``curve(params) -> (t, % removed)``: the mean over the replicate cups of the grains'
    demand re-weighted to ``params`` (wear_scale, endosperm), at the grain dumps' times, with
    each cup's hull as the runs had it (run_info hull_cupK; else the preset's, in the grains/
    folder of ``deck_path``, the deck the runs were made with)."""
    from .calibrate import grain_demand, model_curves
    demands = pd.concat([grain_demand(r) for r in runs], ignore_index=True)
    info = runs[0].info
    cup = info.cups_of(grain)[0]
    hull_text = info.extra.get(f"hull_cup{cup}")
    hull = {grain: float(hull_text if hull_text is not None
                         else deck.preset(grain, deck_path)["grain_hull"])}

    def curve(params):
        c = model_curves(demands, grain, params, hull)
        m = c.groupby("t_s")["pct_removed"].mean()
        return m.index.to_numpy(float), m.to_numpy(float)
    return curve


def run_parameters(runs: Sequence[Run]) -> Dict[str, float]:
    """The calibrated parameters the runs were made with (run_info: scale, endosperm)."""
    info = runs[0].info
    return {"wear_scale": float(info.scale),
            "endosperm": float(info.extra.get("endosperm", "1"))}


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
    removal = grain_removal_of(runs, grain)
    t_row = answers.time_to_removal(removal, [target]).iloc[0]
    mean = answers.mean_curve(removal)
    t, y = mean["t_s"].to_numpy(float), mean["pct_removed"].to_numpy(float)
    notes = []
    params = run_parameters(runs)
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
                curve = curve or demand_curve(runs, grain, deck_path)
                shifts = parameter_shifts(curve, params, u_par, target)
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
        Term("standard error of the mean", se,
             f"over {n} samples (every cup of every seed); more seeds shrink it")]
    if np.isfinite(u_coat):
        terms.append(Term("past the checked coat", u_coat, "the coat flag's rule"))
    if np.isfinite(u_lab):
        terms.append(Term("lab's AHI", u_lab, f"the modulus fitted to the lab's AHI, "
                          f"{100 * lab_ahi_rel_u:.2g} % of it: times scale with it"))
    per_cup = [runs[0].info.grains_per_cup.get(c) for c in runs[0].info.cups_of(grain)]
    per_cup = [k for k in per_cup if k]
    kernels = f"; cups of {np.mean(per_cup):.0f} kernels" if per_cup else ""
    interval = PredictionInterval(
        t0, "s", [x for x in terms if x.known or x.name.startswith("model")],
        sample_sd=float(t_row["sd_replicates"]), sample_dof=max(n - 1, 1),
        sample_what=("the model's spread cup to cup of its simulated kernels: not a lab's "
                     "replicate scatter (weighing, moisture, the sample drawn), which the "
                     "paper does not give" + kernels)) if reached else None
    u = {"calibration": u_cal, "seeds": se, "acceleration": u_acc, "discrepancy": u_disc,
         "parameters_experiment": u_exp, "parameters_cups": u_cups}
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


# --------------------------------------------------------------------------------------------
# a target the run does not reach: the time and the wall time of a run that does
# --------------------------------------------------------------------------------------------

def time_needed(a: Answer, hull_pct: Optional[float], endosperm: float) -> float:
    """The experiment time a run needs to reach the target, by the hull rule, not by a
    straight line: the end's rate up to the coat, ``endosperm`` times it past the coat (a
    grain through its coat removes that share of what the abrasive asks). An estimate for
    sizing a run, never an answer."""
    if not a.slope_end > 0:
        return math.nan
    if hull_pct is None or a.target_pct <= hull_pct:
        return a.t_end + (a.target_pct - a.pct_end) / a.slope_end
    if a.pct_end >= hull_pct:   # already past: the end's rate is the endosperm's
        return a.t_end + (a.target_pct - a.pct_end) / a.slope_end
    t_coat = a.t_end + (hull_pct - a.pct_end) / a.slope_end
    return t_coat + (a.target_pct - hull_pct) / (endosperm * a.slope_end)


def run_cost(run: Run) -> Dict[str, float]:
    """The run's own cost, measured: its wall time before the dehulling (s), its wall time per
    simulated second of dehulling, its kernels; from the Loop time lines of log.liggghts
    against stages.txt (every LIGGGHTS run command's steps)."""
    from . import readers
    loops = readers.read_loop_times(run.path("log.liggghts"))
    stages = run.stages()
    start = np.concatenate([[0], np.cumsum(loops["steps"].to_numpy())[:-1]])
    dehull = start >= stages["dehulling"]
    wall_d = float(loops.loc[dehull, "loop_s"].sum())
    steps_d = float(loops.loc[dehull, "steps"].sum())
    if steps_d <= 0:   # one run command for everything: its mean cost per step
        wall_d, steps_d = float(loops["loop_s"].sum()), float(loops["steps"].sum())
    per_step = wall_d / steps_d
    return {"wall_setup_s": float(loops.loc[~dehull, "loop_s"].sum()),
            "wall_per_sim_s": per_step / run.info.dt,
            "kernels": float(sum(run.info.grains_per_cup.values()))}


def not_reached_line(a: Answer, q: Question, hull_pct: Optional[float], endosperm: float,
                     cost: Optional[Mapping[str, float]]) -> str:
    """'not reached', the time a run needs (:func:`time_needed`) and its estimated wall time."""
    line = (f"time to {a.target_pct:g} % removed: not reached in the simulated time: "
            f"{a.pct_end:.3g} % at {a.t_end:g} s of the experiment")
    need = time_needed(a, hull_pct, endosperm)
    if not np.isfinite(need):
        return line + "; the curve does not rise at the end: no estimate of the time needed"
    past = hull_pct is not None and a.target_pct > hull_pct > a.pct_end
    line += (f"; a run that reaches it needs about --time {math.ceil(need * 1.2):g} s (the "
             f"end's rate {a.slope_end:.3g} %/s" + (f" to the coat at {hull_pct:.3g} %, "
                                                     f"{endosperm:.3g} times it past the coat"
                                                     if past else "")
             + f", {need:.4g} s, and a fifth more: an estimate for sizing the run, not an "
             "answer)")
    if cost:
        sim = math.ceil(need * 1.2) / q.speedup
        wall = cost["wall_setup_s"] + cost["wall_per_sim_s"] * sim
        line += (f"; its wall time, from this run's {cost['wall_per_sim_s']:.3g} s per simulated "
                 f"s with {cost['kernels']:.0f} kernels and {cost['wall_setup_s']:.3g} s before "
                 f"the dehulling: about {wall / 60:.3g} min a seed at the same np")
    return line


def sample_settings(runs: Sequence[Run], grain: str,
                    deck_path: Path = deck.DECK) -> Dict[str, float]:
    """The simulated TADD a time comes from, as a lab would state its AHI's: the sample per cup
    (g, the grains' initial mass) and its kernels, the disk speed, the abrasive (the
    calibrated wear_scale, the friction on it)."""
    r = runs[0]
    final = r.grain_removal(snapshots=False)
    per_cup = final[final["grain"] == grain].groupby("cup")
    out = {"kernels_per_cup": float(per_cup.size().mean()), "rpm": float(r.info.rpm),
           "wear_scale": float(r.info.scale),
           "sample_g": 1000.0 * float(per_cup["initial_mass_kg"].sum().mean())}
    friction = float(r.info.extra.get("disk_friction", "0") or 0)
    out["disk_friction"] = friction if friction > 0 else \
        float(deck.preset(grain, deck_path)["grain_mu_disk"])
    return out


def lab_ahi(grain: str, deck_path: Path = deck.DECK) -> Dict[str, object]:
    """What the grain's preset (in the grains/ of ``deck_path``) says of a measured AHI and its
    lab settings: every key whose name holds ``ahi`` (empty for the paper's grains)."""
    return {k: v for k, v in deck.preset(grain, deck_path).items() if "ahi" in k.lower()}


# --------------------------------------------------------------------------------------------
# what predict says and writes
# --------------------------------------------------------------------------------------------

def _pm(a: Answer) -> str:
    h = a.interval.half_width if a.interval is not None else math.nan
    return f"+- {h:.3g} s" if np.isfinite(h) else "(uncertainty: -)"


def answer_lines(q: Question, a: Answer, hull_pct: Optional[float] = None,
                 endosperm: float = 1.0, cost: Optional[Mapping[str, float]] = None) -> List[str]:
    """The answer to 'how long to remove Z %': the time and its 95 % interval, each named
    term with its size, one sample's interval apart, the flags; or 'not reached' with the run
    that would reach it."""
    if not a.reached:
        return [not_reached_line(a, q, hull_pct, endosperm, cost)] + \
            [f"  FLAG: {f.sentence()}" for f in a.flags]
    iv = a.interval
    lo, hi = iv.interval(sample=True)
    # a time is >= 0: the symmetric interval is cut there, and says so
    one = (f"; one sample {max(lo, 0.0):.4g} to {hi:.4g} s" + (" (cut at 0)" if lo < 0 else "")
           if np.isfinite(iv.sample_half_width) else "")
    lines = [f"time to {a.target_pct:g} % removed: {a.t_s:.4g} s {_pm(a)} (95 % interval of "
             f"the mean{one})"]
    lines += iv.lines()
    lines += [f"  FLAG: {f.sentence()}" for f in a.flags]
    lines += [f"  note: {n}" for n in a.notes]
    return lines


def settings_line(settings: Mapping[str, float], lab: Mapping[str, object]) -> List[str]:
    """The simulated TADD beside the AHI, and what the preset says of a lab's AHI."""
    out = [f"  simulated at: sample {settings['sample_g']:.3g} g per cup "
           f"({settings['kernels_per_cup']:.0f} kernels), {settings['rpm']:g} rpm, abrasive: "
           f"the paper's TADD disk as calibrated (wear_scale {settings['wear_scale']:.6g}, "
           f"friction on it {settings['disk_friction']:g})"]
    if lab:
        out.append("  the preset's measured AHI: " + ", ".join(f"{k} {v}" for k, v in lab.items()))
    return out


def answer_table(q: Question, found: Sequence[Tuple[str, Answer]]) -> pd.DataFrame:
    """Every answer as one tidy table, each term of its interval a column (s)."""
    rows = []
    for name, a in found:
        row = {"grain": q.grain, "rpm": q.rpm, "answer": name, "target_pct": a.target_pct,
               "t_s": a.t_s, "reached": a.reached, "u_total_s": a.u["total"],
               "u_calibration_s": a.u["calibration"], "u_seeds_s": a.u["seeds"],
               "u_acceleration_s": a.u["acceleration"], "u_discrepancy_s": a.u["discrepancy"],
               "sd_sample_s": a.sd_samples, "n_samples": a.n_samples,
               "slope_pct_per_s": a.slope, "t_end_s": a.t_end, "pct_at_end": a.pct_end,
               "half_width_95_s": a.interval.half_width if a.interval else math.nan,
               "half_width_95_sample_s": a.interval.sample_half_width if a.interval
               else math.nan,
               "flags": "; ".join(f.sentence() for f in a.flags), "note": "; ".join(a.notes)}
        rows.append(row)
    return pd.DataFrame(rows)


def plot_curve(removal: pd.DataFrame, q: Question, found: Sequence[Tuple[str, Answer]],
               path: Path) -> Path:
    """% removed against time: the mean of the samples and their range, the target, and each
    answered time with its standard uncertainty."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from . import analysis
    st = analysis.replicate_stats(removal)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(st["t_s"], st["mean"], "-", color="#2a6fb5", label=f"{q.grain}, mean of "
            f"{int(st['n_cups'].max())} samples")
    ax.fill_between(st["t_s"], st["min"], st["max"], color="#2a6fb5", alpha=0.2,
                    label="range of the samples")
    for name, a in found:
        ax.axhline(a.target_pct, color="0.5", lw=0.8, ls=":")
        if a.reached:
            h = a.interval.half_width if a.interval is not None else math.nan
            ax.errorbar([a.t_s], [a.target_pct], xerr=[h] if np.isfinite(h) else None, fmt="o", color="k", capsize=3,
                label=f"{name}: {a.t_s:.4g} s {_pm(a)}")
    ax.set_xlabel("retention time (s)")
    ax.set_ylabel("material removed (%)")
    ax.set_title(f"{q.grain} at {q.rpm:g} rpm (tadd-post predict)")
    ax.legend(fontsize=7)
    path = Path(path)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path
