"""A time beyond the simulated window from the kernel-state model (docs/kernel_state.md).

Predict runs a short unaccelerated window of dehulling (:data:`DEFAULT_WINDOW_S`, grain dumps
every :data:`WINDOW_DUMP_S` s: the setting the validation checked), fits it
(:func:`tadd_post.kernel_state.estimate`) and carries each kernel's demand by Monte Carlo
(:func:`tadd_post.kernel_state.simulate`) to the target. Inside the window the curve is the
DEM's own (each cup's demand through the hull rule); past it, the model's. The interval's
terms are predict's own, with two changes (:class:`.time_to_target.ModelTerms`):

- the kernel-state model's error: the largest |model - DEM| of % removed at or below the
  answer's time, from the committed validation against unaccelerated full runs
  (:data:`RESULTS_SOURCE`), over the curve's slope, widened by the flags as the discrepancy is;
- the standard error of the mean: the model's bootstrap over the window's cups and their
  kernels (each cup's mean rate refitted), which holds the cup-to-cup sampling.

Where the model is used (:func:`model_refusal` says where not: then the full DEM runs): the
validation ran the default deck at its 1500 rpm, breakage off, the paper's two grains. A grain
of one's own, its kernels per cup, a time past 240 s are flagged as predict flags them and
widen the model's error term by the same rule; a disk speed, breakage or another deck option
changes the bed's flow, which the model's rates are fitted to, and is left to the full DEM.
% dehulled past the window is given only for a grain whose validation met the target
(:func:`dehulled_holds`): sorghum, not millet."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

from .. import paths
from ..runs import Run
from .curve import run_parameters
from .question import PredictError, Question, run_variables
from .time_to_target import Answer, ModelTerms, answer_of

#: the window lengths the validation checked (s of dehulling): 5, 10 and 15
WINDOW_RANGE_S = (5.0, 15.0)
#: predict's window by default: the middle one the validation checked
DEFAULT_WINDOW_S = 10.0
#: the window's grain dumps and removal table (s): the validation's (the dumps the model's rate
#: bin, the table the deck's default, a whole number of dumps)
WINDOW_DUMP_S, WINDOW_OUTPUT_S = 0.1, 0.5
#: the Monte Carlo's clones of each kernel and its bootstrap replicates: the validation's
CLONES, BOOTSTRAP = 16, 40
#: the model's time step (s) and the longest experiment time it is carried to
STEP_S, MAX_TIME_S = 1.0, 3600.0
#: -var options the model carries (the sample, the modulus: both in the window's demand)
MODEL_VARS = ("sample_mass", "grains", "shear_modulus")
#: the committed validation of the model against unaccelerated full DEM runs, per form of
#: the size term (validation/kernel_state/size_form.py), and the form predict's model takes:
#: the curved one, which met the targets (its README, "The size term's shape")
RESULTS = paths.SOURCE_ROOT / "validation" / "kernel_state" / "size_form.csv"
RESULTS_SOURCE = "validation/kernel_state/size_form.csv"
MODEL_SIZE_FORM = "curved"
README_SOURCE = "validation/kernel_state/README.md"
#: the references of the validation's verdict (its README: the unaccelerated runs): the full
#: runs of the windows' seeds, and a long run that is its own window
REFERENCES = ("full", "long")


def check_window(window_s: float) -> float:
    """The window length, refused outside what the validation checked."""
    lo, hi = WINDOW_RANGE_S
    if not (math.isfinite(window_s) and lo - 1e-9 <= window_s <= hi + 1e-9):
        raise PredictError(f"--window {window_s:g}: the kernel-state model was validated from "
                           f"windows of {lo:g} to {hi:g} s of dehulling ({README_SOURCE}); "
                           "give one in that range, or --full-dem")
    return float(window_s)


def validation_rows(path: Path = RESULTS) -> pd.DataFrame:
    """The validation's rows of the model's size term against the unaccelerated DEM
    (:data:`REFERENCES`)."""
    try:
        d = pd.read_csv(path)
    except OSError:
        raise PredictError(f"{path}: the kernel-state model's validation results are missing "
                           "(they ship with the source tree); give --full-dem") from None
    need = {"grain", "window_s", "t_s", "against", "size_form", "diff_removed",
            "diff_dehulled", "dehulled_ok"}
    if not need <= set(d.columns):
        raise PredictError(f"{path}: lacks the columns {', '.join(sorted(need - set(d.columns)))}")
    d = d[d["against"].isin(REFERENCES) & (d["size_form"] == MODEL_SIZE_FORM)]
    if d.empty:
        raise PredictError(f"{path}: no row of the {MODEL_SIZE_FORM} size term against the "
                           f"unaccelerated DEM ({', '.join(REFERENCES)})")
    return d


def _rows_of(d: pd.DataFrame, grain: str, window_s: float) -> Tuple[pd.DataFrame, str]:
    """The rows of ``grain`` (every grain's when it was not validated) and of the window
    length (every window's when that one was not run), and which they are."""
    g = d[d["grain"] == grain]
    which = grain
    if g.empty:
        g, which = d, f"any of {', '.join(sorted(d['grain'].unique()))} ({grain} not validated)"
    w = g[np.isclose(g["window_s"], window_s)]
    if w.empty:
        return g, f"{which}, windows of {', '.join(f'{x:g}' for x in sorted(g['window_s'].unique()))} s"
    return w, f"{which}, a {window_s:g} s window"


def model_error_pp(grain: str, horizon_s: float, window_s: float,
                   path: Path = RESULTS) -> Tuple[float, str]:
    """(pp, what): the largest |model - DEM| of % removed over the validation's times at or
    below ``horizon_s`` (its first time where the horizon is before it; all of them past its
    last), for ``grain`` and the window length."""
    d, which = _rows_of(validation_rows(path), grain, window_s)
    cut = max(float(horizon_s), float(d["t_s"].min()))
    sel = d[d["t_s"] <= cut + 1e-9]
    r = sel.loc[sel["diff_removed"].abs().idxmax()]
    times = ", ".join(f"{t:g}" for t in sorted(sel["t_s"].unique()))
    return (float(abs(r["diff_removed"])),
            f"the largest |model - DEM| of % removed at {times} s ({which}; against the "
            f"unaccelerated full DEM, {RESULTS_SOURCE})")


def dehulled_holds(grain: str, window_s: float, path: Path = RESULTS) -> Tuple[bool, str]:
    """(holds, why not): the model's % dehulled is answered past the window only for a grain
    whose validation met its target at every time (:data:`REFERENCES` runs)."""
    d = validation_rows(path)
    if (d["grain"] == grain).sum() == 0:
        met = sorted(g for g in d["grain"].unique()
                     if _rows_of(d, g, window_s)[0]["dehulled_ok"].astype(str).str.lower()
                     .eq("true").all())
        return False, (f"not answered beyond the window: the kernel-state model's % dehulled "
                       f"was checked against the DEM for "
                       f"{' and '.join(sorted(d['grain'].unique()))} only (met for "
                       f"{' and '.join(met) or 'neither'}), not {grain} ({README_SOURCE})")
    g, _ = _rows_of(d, grain, window_s)
    if g["dehulled_ok"].astype(str).str.lower().eq("true").all():
        return True, ""
    worst = float(g["diff_dehulled"].abs().max())
    return False, (f"not answered beyond the window: the kernel-state model misses {grain}'s "
                   f"% dehulled by ~{worst:.0f} pp ({README_SOURCE})")


def model_refusal(q: Question, cov, breakage: bool) -> Optional[str]:
    """Why the model does not answer this question (then the full DEM does), or None: a disk
    speed other than the validated, breakage on, a deck option other than
    :data:`MODEL_VARS` (each changes the bed's flow, to which the model's rates are fitted)."""
    if not (cov.rpm[0] - 1e-9 <= q.rpm <= cov.rpm[1] + 1e-9):
        return (f"disk speed {q.rpm:g} rpm: the kernel-state model was validated at "
                f"{cov.rpm[0]:g} rpm only (the bed's mixing sets the form of its rates)")
    if breakage:
        return "breakage on: the kernel-state model has no breakage (validated with it off)"
    other = sorted(k for k in q.extra if k not in MODEL_VARS)
    if other:
        return (f"-var {', '.join(other)}: the kernel-state model was validated on the default "
                f"deck; it carries -var {', '.join(MODEL_VARS)} only")
    return None


def window_variables(q: Question, seed: int, cups: int, window_s: float) -> Dict[str, str]:
    """The -var options of one seed's window: unaccelerated, ``window_s`` of dehulling,
    grain dumps every :data:`WINDOW_DUMP_S` s."""
    w = Question(grain=q.grain, rpm=q.rpm, target_pct=q.target_pct, time_s=window_s,
                 seeds=q.seeds, speedup=1.0, extra=dict(q.extra))
    out = run_variables(w, seed, cups)
    # the dehulling's clock starts on a whole output interval: one that is a whole number of
    # dumps keeps every dump on the window's 0.1 s grid from its first
    out.update(dump_every=f"{WINDOW_DUMP_S:g}", output_every=f"{WINDOW_OUTPUT_S:g}")
    return out


def _cup_pct(D: np.ndarray, m0: np.ndarray, params: Dict[str, float], hull: float):
    from ..calibrate import removed_fraction
    f = removed_fraction(D, params["wear_scale"], params["endosperm"], hull)
    return 100.0 * (f * m0[None, :]).sum(axis=1) / m0.sum()


@dataclass
class WindowModel:
    """A grain's window runs, their fitted model and its Monte Carlo, kept per parameters."""

    runs: Sequence[Run]
    grain: str
    window_s: float
    seed: int = 1
    clones: int = CLONES
    bootstrap: int = BOOTSTRAP
    results: Path = RESULTS
    horizon: float = 0.0
    _sims: Dict[tuple, dict] = field(default_factory=dict, repr=False)
    _curves: Dict[tuple, pd.DataFrame] = field(default_factory=dict, repr=False)

    def __post_init__(self):
        from .. import kernel_state as ks
        for r in self.runs:
            if r.info.speedup != 1:
                raise PredictError(f"{r.run_dir}: wear_speedup {r.info.speedup:g}: the "
                                   "kernel-state model is fitted on an unaccelerated window "
                                   "(a run of --full-dem answers with --full-dem)")
        self.window = ks.window_demand(self.runs, t_max=self.window_s)
        self.state = ks.estimate(self.window, self.grain, size_form=MODEL_SIZE_FORM)
        if self.state.window_s < self.window_s - WINDOW_DUMP_S / 2:
            raise PredictError(f"--window {self.window_s:g}: the runs hold "
                               f"{self.state.window_s:g} s of dehulling")
        self.params = run_parameters(self.runs)
        info = self.runs[0].info
        key = f"hull_cup{info.cups_of(self.grain)[0]}"
        try:
            self.hull = float(info.extra[key])
        except (KeyError, ValueError):
            raise PredictError(f"{self.runs[0].run_dir}: run_info.txt gives no hull fraction "
                               f"of {self.grain}'s cups ({key})") from None
        if not 0 < self.hull < 1:
            raise PredictError(f"{self.runs[0].run_dir}: {key} {self.hull:g}: the model needs "
                               "a coat between 0 and 1 of the kernel")
        from ..kernel_state import demand_matrix
        self._cups = [(f"{cup}@{run}",) + demand_matrix(self.window, run, cup)[:3]
                      for (run, cup), _ in self.window.groupby(["run", "cup"], sort=True)]

    @property
    def t_window(self) -> float:
        return float(self.state.window_s)

    def _inside(self, params) -> pd.DataFrame:
        """Each cup's % removed at the window's dumps: the DEM's demand through the hull
        rule."""
        return pd.concat([pd.DataFrame({"t_s": t, "cup": label, "grain": self.grain,
                                        "pct_removed": _cup_pct(D.T, m0, params, self.hull)})
                          for label, t, D, m0 in self._cups], ignore_index=True)

    def simulation(self, params: Dict[str, float], bootstrap: int = 0) -> dict:
        """The Monte Carlo at ``params`` to :attr:`horizon` (same seed at every parameter:
        their differences are the parameters', not the sampling's)."""
        from .. import kernel_state as ks
        key = (params["wear_scale"], params["endosperm"], self.horizon, bootstrap)
        if key not in self._sims:
            t0 = self.t_window
            times = np.concatenate([[t0], np.arange(math.floor(t0) + STEP_S, self.horizon,
                                                    STEP_S), [self.horizon]])
            times = np.unique(times[times >= t0 - 1e-9])
            self._sims[key] = ks.simulate(self.state, times, params, self.hull,
                                          clones=self.clones, seed=self.seed,
                                          bootstrap=bootstrap)
        return self._sims[key]

    def removal(self, params: Optional[Dict[str, float]] = None) -> pd.DataFrame:
        """% removed of each cup (a replicate, CUP@RUN): the DEM's inside the window, the
        model's past it, to :attr:`horizon`."""
        params = dict(self.params if params is None else params)
        key = (params["wear_scale"], params["endosperm"], self.horizon)
        if key in self._curves:
            return self._curves[key]
        sim = self.simulation(params)["curves"]
        past = sim[sim["t_s"] > self.t_window + 1e-9]
        past = pd.DataFrame({"t_s": past["t_s"], "cup": past["cup"].astype(str) + "@"
                             + past["run"].astype(str), "grain": self.grain,
                             "pct_removed": past["pct_removed"]})
        self._curves[key] = pd.concat([self._inside(params), past], ignore_index=True)
        return self._curves[key]

    def reach(self, target: float) -> None:
        """Carry the model until its mean curve reaches ``target`` % (a horizon from the
        window's rate through the coat, doubled until reached, at most
        :data:`MAX_TIME_S`)."""
        inside = self._inside(self.params).groupby("t_s")["pct_removed"].mean()
        rate = (inside.iloc[-1] - inside.iloc[0]) / (inside.index[-1] - inside.index[0])
        if not rate > 0:
            raise PredictError(f"{self.grain}: no removal in the window: nothing to carry")
        coat = 100.0 * self.hull
        need = min(target, coat) / rate
        if target > coat:
            need += (target - coat) / (rate * max(self.params["endosperm"], 1e-3))
        self.horizon = max(self.horizon, min(MAX_TIME_S, math.ceil(1.3 * need + 10.0)),
                           self.t_window + STEP_S)
        while True:
            mean = self.simulation(self.params)["mean"]
            if mean["pct_removed"].max() >= target or self.horizon >= MAX_TIME_S:
                return
            self.horizon = min(MAX_TIME_S, 2.0 * self.horizon)

    def sampling(self) -> pd.DataFrame:
        """The model's mean curve with its bootstrap standard errors (pp) to the horizon."""
        return self.simulation(self.params, self.bootstrap)["mean"]

    def terms(self, horizon_s: float) -> ModelTerms:
        err, what = model_error_pp(self.grain, horizon_s, self.window_s, self.results)
        mean = self.sampling()
        n_cups = self.window.groupby(["run", "cup"]).ngroups

        def se(t):
            if t <= self.t_window + 1e-9 or "se_removed" not in mean:
                return math.nan     # the DEM's own inside the window; no bootstrap asked
            return float(np.interp(t, mean["t_s"], mean["se_removed"]))
        return ModelTerms(err, what, se,
                          f"the window's sampling: a bootstrap over its {n_cups} cups and their "
                          f"kernels ({self.bootstrap} replicates, each cup's mean rate "
                          "refitted)")

    def dehulled_at(self, t_s: float) -> Tuple[float, float]:
        """The model's % dehulled at ``t_s`` and its bootstrap standard error."""
        mean = self.sampling()
        se = float(np.interp(t_s, mean["t_s"], mean["se_dehulled"])) \
            if "se_dehulled" in mean else math.nan
        return float(np.interp(t_s, mean["t_s"], mean["pct_dehulled"])), se

    def answer(self, target: float, calibration=None, disc=None, flags=(),
               lab_ahi_rel_u: Optional[float] = None) -> Answer:
        """The time to ``target`` % and its named uncertainty (module head)."""
        self.reach(target)
        removal = self.removal()
        per = removal.groupby("cup").size()
        kernels = f"; cups of {self.state.n_kernels / max(len(per), 1):.0f} kernels"
        t_first = _crossing(removal, target)
        model = self.terms(t_first if math.isfinite(t_first) else self.horizon) \
            if not (math.isfinite(t_first) and t_first <= self.t_window) else None
        a = answer_of(removal, self.params, target, 1.0, calibration,
                      lambda: (lambda p: _mean_curve(self.removal(p))), disc, flags,
                      100.0 * self.hull, lab_ahi_rel_u, kernels, model)
        a.notes.append(self.source_line(a))
        return a

    def source_line(self, a: Answer) -> str:
        n_runs = len(self.runs)
        where = ("inside the window: the DEM's own" if a.reached and a.t_s <= self.t_window
                 else f"the kernel-state model carried the window to {self.horizon:g} s")
        return (f"from a {self.t_window:g} s unaccelerated window of dehulling ({n_runs} "
                f"seed(s), {self.state.n_cups} cups, {self.state.n_kernels} kernels, grain "
                f"dumps every {WINDOW_DUMP_S:g} s): {where} (docs/kernel_state.md, "
                f"{README_SOURCE})")

    def _dehulled_inside(self, t_s: float) -> float:
        from ..kernel_state import DEHULLED_TOL
        d = self.window[self.window["t_s"] <= t_s + 1e-9]
        d = d[d["t_s"] == d["t_s"].max()]
        left = self.hull - np.minimum(d["demand"].to_numpy(float) * self.params["wear_scale"],
                                      self.hull)
        return float(100.0 * np.mean(left <= DEHULLED_TOL * self.hull))

    def dehulled_line(self, a: Answer) -> str:
        """% dehulled at the answer's time: the model's where its validation holds, the
        DEM's inside the window, else why not."""
        if not a.reached:
            return "kernels dehulled: - (the target is not reached)"
        if a.t_s <= self.t_window + 1e-9:
            return (f"kernels dehulled at {a.t_s:.4g} s: inside the window, the DEM's own: "
                    f"{self._dehulled_inside(a.t_s):.3g} %")
        holds, why = dehulled_holds(self.grain, self.window_s, self.results)
        if not holds:
            return f"kernels dehulled at {a.t_s:.4g} s: {why}"
        v, se = self.dehulled_at(a.t_s)
        return (f"kernels dehulled at {a.t_s:.4g} s: {v:.3g} % +- {1.96 * se:.2g} (the "
                f"kernel-state model, 95 % of its bootstrap; validated within 2 pp for "
                f"{self.grain}, {README_SOURCE})")


def _mean_curve(removal: pd.DataFrame):
    m = removal.groupby("t_s")["pct_removed"].mean()
    return m.index.to_numpy(float), m.to_numpy(float)


def _crossing(removal: pd.DataFrame, target: float) -> float:
    from ..answers import crossing_time
    t, y = _mean_curve(removal)
    return crossing_time(t, y, target)

