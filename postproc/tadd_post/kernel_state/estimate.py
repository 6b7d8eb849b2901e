"""What a window says about the kernels' demand rates: each cup's mean rate, how the kernels'
rates spread about it and how fast they forget it (their autocorrelation over lags), and how
the rate depends on a kernel's size.

A kernel's rate relative to its cup's mean at the same time, x = r / mean(r) - 1, is read as
three parts (docs/kernel_state.md):

    x_i(t) = b_i + y_i(t) + e_i(t)

b_i a persistent part (the kernel's size, its place in the bed: variance ``c v``), y_i an
Ornstein-Uhlenbeck part that relaxes to 0 with time ``tau`` as the bed mixes (variance
``a v``), and e_i a part faster than the rate bin (variance ``(1 - c - a) v``). The
autocorrelation of x over lags L >= one bin is then ``c + a exp(-L / tau)``, which is fitted."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .window import KernelStateError, binned_rates, demand_matrix

#: rate bin of the autocorrelation (s): long enough that most bins see sliding contacts,
#: short enough for several lags in a 5 s window
DEFAULT_BIN_S = 0.1
#: the model forms :func:`estimate` can choose between: the relative rate's time-varying part
#: white (forgotten within two rate bins) or an Ornstein-Uhlenbeck part relaxing with tau
FORMS = ("white", "ou")
#: how a kernel's persistent rate goes with its initial radius (:func:`estimate`)
SIZE_FORMS = ("curved", "power")


@dataclass
class GrainState:
    """The fitted rate model of one grain (all its cups of the window runs)."""

    grain: str
    window_s: float
    bin_s: float
    n_kernels: int
    n_cups: int
    v: float              # variance of the relative bin rates x
    c: float              # persistent share of v
    a: float              # share of v that relaxes (OU) with time tau
    tau: float            # s
    persistent_var: float  # P: variance of the kernels' persistent relative rate
    diffusion: float       # K (s): the fast part's integrated demand spreads as 2 K t
    size_var: float        # the share of P a kernel's size explains (its variance)
    size_exponent: float  # beta: a kernel's volume rate ~ R^beta (demand rate ~ R0^(beta-3))
    size_exponent_se: float
    skewness: float       # of the kernels' bin rates relative to their cup's mean
    form: str             # white or ou
    acf: pd.DataFrame     # lag_s acf n_pairs fitted
    cups: pd.DataFrame    # run cup n_kernels mean_rate (1/s, at the window's end state) ...
    kernels: pd.DataFrame = field(repr=False, default=None)  # run cup id m0 r0 D_end xbar
    # the size term's shape: a kernel's persistent rate ~ exp(size_b lr + size_c lr^2), lr its
    # log initial radius about its cup's mean; size_c = 0 is the power law R0^(beta - 3)
    size_b: float = None
    size_c: float = 0.0
    size_c_se: float = 0.0
    size_form: str = "power"

    def __post_init__(self):
        if self.size_b is None:
            self.size_b = self.size_exponent - 3.0

    def size_factor(self, lr0) -> np.ndarray:
        """The size term of kernels of log initial radius ``lr0`` (about their cup's mean), not
        yet normalised to their cup's mean."""
        lr0 = np.asarray(lr0, float)
        return np.exp(self.size_b * lr0 + self.size_c * lr0 ** 2)

    @property
    def white(self) -> float:
        """Share of v faster than one rate bin."""
        return max(0.0, 1.0 - self.c - self.a)

    def summary(self) -> pd.DataFrame:
        """One row of the fitted parameters."""
        return pd.DataFrame([{
            "grain": self.grain, "window_s": self.window_s, "bin_s": self.bin_s,
            "n_cups": self.n_cups, "n_kernels": self.n_kernels,
            "mean_rate_per_s": float(self.cups["mean_rate"].mean()),
            "mean_rate_sd_cups": float(self.cups["mean_rate"].std(ddof=1))
            if len(self.cups) > 1 else np.nan,
            "rate_cv": float(np.sqrt(self.v)), "persistent_share": self.c,
            "relaxing_share": self.a, "tau_s": self.tau, "fast_share": self.white,
            "persistent_var": self.persistent_var, "diffusion_s": self.diffusion,
            "size_var": self.size_var,
            "size_exponent": self.size_exponent, "size_exponent_se": self.size_exponent_se,
            "skewness": self.skewness, "form": self.form, "size_form": self.size_form,
            "size_b": self.size_b, "size_c": self.size_c, "size_c_se": self.size_c_se}])


def _fit_acf(lags: np.ndarray, acf: np.ndarray, weights: np.ndarray, bin_s: float):
    """Least squares of acf(L) = c + a exp(-L/tau), 0 <= c, a and c + a <= 1, over a grid of
    tau from half a bin to 100 windows: (c, a, tau)."""
    best = None
    w = np.sqrt(np.maximum(weights, 1e-12))
    for tau in np.geomspace(0.5 * bin_s, 100.0 * max(lags.max(), bin_s), 400):
        X = np.column_stack([np.ones_like(lags), np.exp(-lags / tau)])
        coef, *_ = np.linalg.lstsq(X * w[:, None], acf * w, rcond=None)
        c, a = np.clip(coef, 0.0, 1.0)
        if c + a > 1.0:
            c, a = c / (c + a), a / (c + a)
        sse = float(np.sum(weights * (acf - c - a * np.exp(-lags / tau)) ** 2))
        if best is None or sse < best[0]:
            best = (sse, float(c), float(a), float(tau))
    return best[1:]


def parabola_fit(lr: np.ndarray, lm: np.ndarray):
    """Least squares of ``lm = a + b lr + c lr^2`` (a kernel's log relative rate on its log
    relative radius): ``(b, c, standard error of c)``."""
    A = np.column_stack([np.ones_like(lr), lr, lr ** 2])
    coef, *_ = np.linalg.lstsq(A, lm, rcond=None)
    res = lm - A @ coef
    cov = np.sum(res ** 2) / (len(lm) - 3) * np.linalg.pinv(A.T @ A)
    return float(coef[1]), float(coef[2]), float(np.sqrt(max(cov[2, 2], 0.0)))


def estimate(window: pd.DataFrame, grain: str, bin_s: float = DEFAULT_BIN_S,
             form: str = "auto", max_lag_frac: float = 0.5,
             size_form: str = "curved") -> GrainState:
    """Fit the rate model of ``grain`` from a window table (:func:`window_demand`).

    ``form``: ``white`` (the time-varying part of a kernel's rate is forgotten within the
    rate bins: a random walk of its demand), ``ou`` (it relaxes with the fitted tau), or
    ``auto``: ou when the fitted tau is longer than two rate bins and its share above 0.05,
    white otherwise. Lags up to ``max_lag_frac`` of the window enter the ACF's fit.

    ``size_form``: how a kernel's persistent rate goes with its initial radius, ``power``
    (R0^(beta - 3): a straight line in log-log) or ``curved`` (a parabola in log-log, its
    curvature fitted with its standard error; docs/kernel_state.md says why)."""
    if form not in FORMS + ("auto",):
        raise KernelStateError(f"kernel state: form {form!r}: choose white, ou or auto")
    if size_form not in SIZE_FORMS:
        raise KernelStateError(f"kernel state: size form {size_form!r}: choose "
                               + " or ".join(SIZE_FORMS))
    if not bin_s > 0:
        raise KernelStateError(f"kernel state: rate bin {bin_s!r} s must be > 0")
    d = window[window["grain"] == grain]
    if d.empty:
        have = ", ".join(sorted(window["grain"].unique())) or "none"
        raise KernelStateError(f"kernel state: no kernel of grain {grain!r} in the window "
                               f"(grains there: {have})")
    cups_rows, kern_rows, X_all, logr, logm_rates = [], [], [], [], []
    num = den = None
    growth = {}
    window_s = float(d["t_s"].max())
    for (run, cup), _ in d.groupby(["run", "cup"], sort=True):
        t, D, m0, r0, ids = demand_matrix(d, run, cup)
        tb, rates = binned_rates(t, D, bin_s)
        mean_k = rates.mean(axis=0)
        if np.any(mean_k <= 0):
            raise KernelStateError(f"kernel state: run {run} cup {cup}: a rate bin with no "
                                   "demand in the whole cup (is the disk turning?)")
        x = rates / mean_k[None, :] - 1.0
        X_all.append(x)
        nb = x.shape[1]
        L = max(1, int(np.floor(max_lag_frac * nb)))
        n_here = np.array([x[:, :nb - k].size for k in range(1, L + 1)], float)
        s_here = np.array([np.sum(x[:, :nb - k] * x[:, k:]) for k in range(1, L + 1)])
        if num is None:
            num, den = s_here, n_here
        else:
            m = min(len(num), len(s_here))
            num, den = num[:m] + s_here[:m], den[:m] + n_here[:m]
        # the spread of each kernel's demand gained since the window began, relative to the
        # cup's mean gain: P + 2 K / t for a persistent part P and a fast part K
        gain = D[:, 1:] - D[:, :1]
        rel = gain / gain.mean(axis=0)[None, :] - 1.0
        for tk, vk in zip(np.round(t[1:] - t[0], 9), rel.var(axis=0, ddof=1)):
            s0, n0 = growth.get(tk, (0.0, 0))
            growth[tk] = (s0 + vk, n0 + 1)
        rate_i = (D[:, -1] - D[:, 0]) / (t[-1] - t[0])
        mu = float(rate_i.mean())
        xbar = rate_i / mu - 1.0
        cups_rows.append({"run": run, "cup": int(cup), "grain": grain, "n_kernels": len(ids),
                          "window_s": float(t[-1]), "mean_rate": mu,
                          "mean_demand_end": float(D[:, -1].mean())})
        kern_rows.append(pd.DataFrame({"run": run, "cup": int(cup), "id": ids, "m0": m0,
                                       "r0": r0, "lr0": np.log(r0) - np.log(r0).mean(),
                                       "D_end": D[:, -1], "xbar": xbar}))
        logr.append(np.log(r0) - np.log(r0).mean())
        # a kernel the window saw gain nothing has no log rate: left out of the size fit
        with np.errstate(divide="ignore"):
            logm_rates.append(np.log(rate_i) - np.log(mu))
    X = np.concatenate(X_all, axis=0)
    v = float(np.mean(X ** 2))
    lags = bin_s * np.arange(1, len(num) + 1)
    acf = num / den / v
    c, a, tau = _fit_acf(lags, acf, den, bin_s)
    kernels = pd.concat(kern_rows, ignore_index=True)
    n = len(kernels)
    sk = float(np.mean(X ** 3) / v ** 1.5) if v > 0 else 0.0
    if form == "auto":
        form = "ou" if (tau > 2.0 * bin_s and a > 0.05) else "white"
    # size: log window-mean rate against log initial radius, each cup about its own mean
    lr, lm = np.concatenate(logr), np.concatenate(logm_rates)
    ok = np.isfinite(lm)
    if ok.sum() > 3 and np.var(lr[ok]) > 0:
        slope = float(np.sum(lr[ok] * lm[ok]) / np.sum(lr[ok] ** 2))
        resid = lm[ok] - slope * lr[ok]
        se = float(np.sqrt(np.sum(resid ** 2) / (ok.sum() - 2) / np.sum(lr[ok] ** 2)))
    else:      # one size: the window cannot tell; the law's own form at a fixed load
        slope, se = -3.0, np.nan
    b2, c2, c2_se = slope, 0.0, 0.0
    if size_form == "curved" and ok.sum() > 4 and np.var(lr[ok]) > 0:
        b2, c2, c2_se = parabola_fit(lr[ok], lm[ok])
    # P and K from var(t) t^2 = P t^2 + 2 K t, past two rate bins (where the fast part has
    # forgotten its start; the ACF says within ~0.2 s in the TADD)
    tg = np.array(sorted(growth))
    vg = np.array([growth[k][0] / growth[k][1] for k in tg])
    keep = tg >= 2.0 * bin_s - 1e-9
    if keep.sum() < 2:
        raise KernelStateError(f"kernel state: window {window_s:g} s too short for rate bin "
                               f"{bin_s:g} s (the spread's growth needs two points past two bins)")
    Ag = np.column_stack([tg[keep] ** 2, 2.0 * tg[keep]])
    (P, K), *_ = np.linalg.lstsq(Ag, vg[keep] * tg[keep] ** 2, rcond=None)
    P, K = max(float(P), 0.0), max(float(K), 0.0)
    size_factor = np.exp(b2 * lr + c2 * lr ** 2)
    size_var = float(np.var(size_factor / size_factor.mean()))
    cups = pd.DataFrame(cups_rows)
    acf_table = pd.DataFrame({"grain": grain, "lag_s": lags, "acf": acf, "n_pairs": den,
                              "fitted": c + a * np.exp(-lags / tau)})
    return GrainState(grain=grain, window_s=window_s, bin_s=bin_s, n_kernels=n,
                      n_cups=len(cups), v=v, c=c, a=a, tau=tau, persistent_var=P,
                      diffusion=K, size_var=size_var, size_exponent=slope + 3.0,
                      size_exponent_se=se, skewness=sk, form=form, acf=acf_table, cups=cups,
                      kernels=kernels, size_b=b2, size_c=c2, size_c_se=c2_se,
                      size_form=size_form)
