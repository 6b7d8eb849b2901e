"""Monte Carlo of many kernels from a window's end to any time, through the fix's own hull rule
(:func:`tadd_post.calibrate.removed_fraction`).

Each real kernel of a window cup is cloned ``clones`` times. A clone starts at the kernel's
own demand at the window's end and then gains, per step dt,

    dD = mu (1 - f)^(beta/3) (1 - fbar)^(1 - beta/3) / g_window  [ (p + y) dt + sqrt(2 K dt) N ]

mu the cup's mean rate; p the kernel's persistent relative rate (its size, R0^(beta-3) as the
window's kernels show it, times the rest the window saw of it, shrunk to the share that
persists); y an Ornstein-Uhlenbeck part (form ``ou`` only); K the fast part's diffusion (a
random walk of the demand, N a standard normal); f the kernel's removed fraction (its
shrinking: per sliding distance the law removes ~ F s, and a kernel's load goes as R^beta);
fbar the cup's (the bed's total load goes with its mass, 1 - fbar); g_window the same factor
at the window's end. docs/kernel_state.md says why."""

from __future__ import annotations

from typing import Dict, Optional, Sequence

import numpy as np
import pandas as pd

from ..calibrate import removed_fraction
from .estimate import GrainState
from .window import KernelStateError

#: a kernel is dehulled when its hull left is below this share of its coat (the fix's hull
#: left is h m0 less what the wear took, computed in double precision)
DEHULLED_TOL = 1e-9


def _params(params: Dict[str, float], hull: float):
    try:
        s, e = float(params["wear_scale"]), float(params["endosperm"])
    except KeyError as err:
        raise KernelStateError(f"kernel state: parameter {err.args[0]} missing (give "
                               "wear_scale and endosperm)") from None
    if not (s > 0 and 0 <= e and 0 < hull < 1):
        raise KernelStateError(f"kernel state: wear_scale {s:g} must be > 0, endosperm {e:g} "
                               f">= 0 and hull {hull:g} in (0, 1)")
    return s, e


def simulate_cup(state: GrainState, kernels: pd.DataFrame, mu: float, times: Sequence[float],
                 params: Dict[str, float], hull: float, clones: int = 16,
                 dt: Optional[float] = None, rng=None, size_exponent: Optional[float] = None,
                 bed: bool = True, persistent: bool = True, shrink: bool = True,
                 diffusion: Optional[float] = None) -> Dict[str, np.ndarray]:
    """One cup's kernels (rows of ``state.kernels``: ``m0 lr0 D_end xbar``) from the window's
    end to each of ``times`` (s, >= the window's end): the clones' demand, removed fraction
    and hull left (fractions of m0), arrays n_times x (n_kernels clones).

    For the studies of each term: ``size_exponent`` overrides the window's beta (the
    shrinking), ``bed`` False holds the bed's load, ``shrink`` False holds every rate (no
    shrinking at all), ``persistent`` False drops the kernels' persistent rates,
    ``diffusion`` overrides K."""
    rng = np.random.default_rng(rng)
    s, e = _params(params, hull)
    if int(clones) != clones or clones < 1:
        raise KernelStateError(f"kernel state: clones {clones!r} must be a whole number >= 1")
    t0 = state.window_s
    times = np.asarray(sorted(times), float)
    if len(times) == 0 or times[0] < t0 - 1e-9:
        raise KernelStateError(f"kernel state: times must be >= the window's end {t0:g} s")
    beta = state.size_exponent if size_exponent is None else float(size_exponent)
    if not np.isfinite(beta):
        raise KernelStateError(f"kernel state: size exponent {beta!r} is not a number")
    if not mu > 0:
        raise KernelStateError(f"kernel state: the cup's mean rate {mu!r} must be > 0")
    ou = state.form == "ou"
    K = state.diffusion if diffusion is None else float(diffusion)
    sy = np.sqrt(state.a * state.v) if ou else 0.0
    if ou:   # the OU part carries its own share of the spread's growth
        K = max(0.0, K - state.a * state.v * state.tau)
    dt = float(dt) if dt is not None else (min(1.0, state.tau / 4.0) if ou else 1.0)
    n = len(kernels) * clones
    m0 = np.repeat(kernels["m0"].to_numpy(float), clones)
    D = np.repeat(kernels["D_end"].to_numpy(float), clones)
    # the persistent rate: the kernel's size (the window's size term), times what
    # the window saw of the rest, shrunk to the share that persists and drawn about it
    lr0 = kernels["lr0"].to_numpy(float)
    size = state.size_factor(lr0)
    size /= size.mean()
    xres = (1.0 + kernels["xbar"].to_numpy(float)) / size - 1.0
    R = max(0.0, state.persistent_var - state.size_var)
    vres = float(np.var(xres))
    w = min(1.0, R / vres) if vres > 0 else 0.0
    P = np.repeat(size * (1.0 + w * (xres - xres.mean())), clones) \
        * (1.0 + rng.normal(0.0, np.sqrt((1.0 - w) * R), n))
    if not persistent:
        P = np.ones(n)
    y = rng.normal(0.0, sy, n)

    def load(D):
        if not shrink:
            return np.ones_like(D)
        f = removed_fraction(D, s, e, hull)
        g = (1.0 - f) ** (beta / 3.0)
        if bed:
            fbar = np.sum(m0 * f) / np.sum(m0)
            g = g * (1.0 - fbar) ** (1.0 - beta / 3.0)
        return g

    g_window = float(np.mean(load(D)))
    out_D = np.empty((len(times), n))
    t, k = t0, 0
    while k < len(times) and times[k] <= t + 1e-9:
        out_D[k] = D
        k += 1
    while k < len(times):
        h = min(dt, times[k] - t)
        q = P + y
        D = D + mu * load(D) / g_window * (q * h + np.sqrt(2.0 * K * h) * rng.standard_normal(n))
        if ou:
            dec = np.exp(-h / state.tau)
            y = y * dec + sy * np.sqrt(1.0 - dec ** 2) * rng.standard_normal(n)
        t += h
        while k < len(times) and times[k] <= t + 1e-9:
            out_D[k] = D
            k += 1
    f = removed_fraction(out_D, s, e, hull)
    hull_left = np.maximum(hull - np.minimum(out_D * s, hull), 0.0)
    return {"times": times, "demand": out_D, "removed": f, "hull_left": hull_left,
            "m0": m0, "kernel": np.repeat(np.arange(len(kernels)), clones)}


def cup_summary(sim: Dict[str, np.ndarray], hull: float) -> pd.DataFrame:
    """``t_s pct_removed pct_dehulled`` of one simulated cup (mass-weighted % removed; share
    of kernels with no hull left)."""
    m0 = sim["m0"]
    pct = 100.0 * (sim["removed"] * m0[None, :]).sum(axis=1) / m0.sum()
    deh = 100.0 * np.mean(sim["hull_left"] <= DEHULLED_TOL * hull, axis=1)
    return pd.DataFrame({"t_s": sim["times"], "pct_removed": pct, "pct_dehulled": deh})


def simulate(state: GrainState, times: Sequence[float], params: Dict[str, float],
             hull: float, clones: int = 16, seed: int = 1, bootstrap: int = 0,
             **kw) -> Dict[str, pd.DataFrame]:
    """Every cup of ``state`` to ``times``: ``curves`` (run cup t_s pct_removed
    pct_dehulled), ``mean`` (t_s pct_removed pct_dehulled and, with ``bootstrap`` B > 0,
    their standard errors ``se_removed se_dehulled`` from B replicates that resample the cups
    and, within each, the kernels, and refit the cups' mean rates), and ``hull_left`` (run cup
    id clone hull_left_pct at the last time)."""
    rng = np.random.default_rng(seed)
    curves, hulls = [], []
    for (run, cup), kern in state.kernels.groupby(["run", "cup"], sort=True):
        mu = float(state.cups.set_index(["run", "cup"]).loc[(run, cup), "mean_rate"])
        sim = simulate_cup(state, kern, mu, times, params, hull, clones, rng=rng, **kw)
        curves.append(cup_summary(sim, hull).assign(run=run, cup=cup))
        hulls.append(pd.DataFrame({"run": run, "cup": cup,
                                   "id": np.repeat(kern["id"].to_numpy(), clones),
                                   "hull_left_pct": 100.0 * sim["hull_left"][-1]}))
    curves = pd.concat(curves, ignore_index=True)[["run", "cup", "t_s", "pct_removed",
                                                   "pct_dehulled"]]
    mean = curves.groupby("t_s")[["pct_removed", "pct_dehulled"]].mean().reset_index()
    if bootstrap:
        reps = _bootstrap(state, times, params, hull, max(1, clones // 4), bootstrap, rng, **kw)
        mean["se_removed"] = reps.groupby("t_s")["pct_removed"].std(ddof=1).to_numpy()
        mean["se_dehulled"] = reps.groupby("t_s")["pct_dehulled"].std(ddof=1).to_numpy()
    return {"curves": curves, "mean": mean, "hull_left": pd.concat(hulls, ignore_index=True)}


def _bootstrap(state, times, params, hull, clones, B, rng, **kw) -> pd.DataFrame:
    keys = list(state.kernels.groupby(["run", "cup"], sort=True).groups)
    groups = {k: g for k, g in state.kernels.groupby(["run", "cup"], sort=True)}
    rows = []
    for b in range(B):
        picks = [keys[i] for i in rng.integers(0, len(keys), len(keys))]
        cur = []
        for key in picks:
            kern = groups[key]
            kern = kern.iloc[rng.integers(0, len(kern), len(kern))]
            # the cup's mean rate refitted on the kernels drawn (xbar is relative to it)
            mu0 = float(state.cups.set_index(["run", "cup"]).loc[key, "mean_rate"])
            scale = 1.0 + float(kern["xbar"].mean())
            kern = kern.assign(xbar=(1.0 + kern["xbar"]) / scale - 1.0)
            sim = simulate_cup(state, kern, mu0 * scale, times, params, hull, clones,
                               rng=rng, **kw)
            cur.append(cup_summary(sim, hull))
        m = pd.concat(cur).groupby("t_s")[["pct_removed", "pct_dehulled"]].mean()
        rows.append(m.reset_index().assign(replicate=b))
    return pd.concat(rows, ignore_index=True)
