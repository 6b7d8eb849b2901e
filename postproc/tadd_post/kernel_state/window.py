"""A short DEM window read as each kernel's demand over time, per cup.

The fix records per kernel the wear law's demand (f_wear[5]: what the law asked of the kernel
so far, before the hull rule, at wear_scale 1, in fractions of its initial mass). A window is
the grain dumps of a run's first seconds of dehulling; its table is tidy, one row per kernel
and dump: ``run cup grain id t_s m0 r0 demand``."""

from __future__ import annotations

from typing import Iterable, Optional, Union

import numpy as np
import pandas as pd

from ..calibrate import grain_demand
from ..errors import CalibrationError, TaddPostError
from ..runs import Run


class KernelStateError(TaddPostError):
    """The kernel-state model cannot be built or run from the data or options given."""


def _as_runs(runs: Union[Run, str, Iterable]) -> list:
    if isinstance(runs, (Run, str)) or hasattr(runs, "__fspath__"):
        runs = [runs]
    out = [r if isinstance(r, Run) else Run(r) for r in runs]
    if not out:
        raise KernelStateError("kernel state: no window run given")
    return out


def window_demand(runs, t_max: Optional[float] = None) -> pd.DataFrame:
    """Each kernel's demand at every grain dump of the dehulling of ``runs`` (run folders or
    :class:`Run`), up to ``t_max`` s of the experiment (all of it when None): ``run cup grain
    id t_s m0 r0 demand``. ``r0`` is the kernel's initial radius, from its initial mass and
    the cup's density as the dump gives it (radius^3 / mass of the kernels at t = 0)."""
    frames = []
    for run in _as_runs(runs):
        try:
            d = grain_demand(run)
        except CalibrationError as err:
            raise KernelStateError(f"kernel state: {err}".replace(
                "this calibration fits from", "the kernel-state model is fitted on")) from None
        if t_max is not None:
            if not t_max > 0:
                raise KernelStateError(f"kernel state: window length {t_max!r} s must be > 0")
            d = d[d["t_s"] <= t_max + 1e-9]
        d = d[d["t_s"] >= 0]
        snaps = run.snapshots()
        # radius at the first dehulling dump: the wear has hardly begun; r0 from m0 by the
        # kernel's own density is exact at any time
        first = snaps[snaps["step"] >= run.info.dehull_start_step]
        if first.empty:
            raise KernelStateError(f"{run.run_dir}: no grain dump in the dehulling")
        first = first[first["step"] == first["step"].min()].set_index("id")
        mass_col = "mass"
        if "radius" not in first.columns or mass_col not in first.columns:
            raise KernelStateError(f"{run.run_dir}: grain dumps lack radius or mass")
        dens = first["mass"] / (4.0 / 3.0 * np.pi * first["radius"] ** 3)
        rho = d["id"].map(dens).to_numpy(float)
        d = d.copy()
        d["r0"] = np.cbrt(d["m0"].to_numpy(float) / (4.0 / 3.0 * np.pi * rho))
        frames.append(d)
    out = pd.concat(frames, ignore_index=True)
    if out.empty:
        raise KernelStateError("kernel state: the window runs hold no grain dump of the dehulling"
                               + (f" up to {t_max:g} s" if t_max is not None else ""))
    out["t_s"] = out["t_s"].round(9)
    return out[["run", "cup", "grain", "id", "t_s", "m0", "r0", "demand"]] \
        .sort_values(["run", "cup", "id", "t_s"]).reset_index(drop=True)


def demand_matrix(window: pd.DataFrame, run: str, cup: int):
    """One cup's kernels as arrays: times (n_t), demand (n_kernels x n_t), m0 and r0
    (n_kernels), ids. Refuses a cup whose kernels' dumps do not share the same times."""
    d = window[(window["run"] == run) & (window["cup"] == cup)]
    if d.empty:
        raise KernelStateError(f"kernel state: no kernel of cup {cup} in run {run}")
    piv = d.pivot_table(index="id", columns="t_s", values="demand")
    if piv.isna().any().any():
        raise KernelStateError(f"kernel state: run {run} cup {cup}: kernels missing from some "
                               "dumps (a kernel lost or a dump cut short)")
    first = d.drop_duplicates("id").set_index("id").loc[piv.index]
    return (piv.columns.to_numpy(float), piv.to_numpy(float), first["m0"].to_numpy(float),
            first["r0"].to_numpy(float), piv.index.to_numpy())


def binned_rates(t: np.ndarray, D: np.ndarray, bin_s: float) -> tuple:
    """Each kernel's mean demand rate over consecutive bins of ``bin_s`` s (the dumps' spacing
    must divide it): ``(bin_start_times, rates)``, rates n_kernels x n_bins in 1/s."""
    t = np.asarray(t, float)
    if len(t) < 3:
        raise KernelStateError(f"kernel state: {len(t)} dumps in the window; at least 3 needed")
    dt = np.diff(t)
    step = float(np.median(dt))
    if np.max(np.abs(dt - step)) > 1e-6 * max(step, 1e-12) + 1e-9:
        raise KernelStateError("kernel state: the window's dumps are not evenly spaced "
                               f"(spacings {dt.min():g} to {dt.max():g} s)")
    k = int(round(bin_s / step))
    if k < 1 or abs(k * step - bin_s) > 1e-6:
        raise KernelStateError(f"kernel state: rate bin {bin_s!r} s is not a whole number of "
                               f"the dumps' spacing {step:g} s")
    idx = np.arange(0, len(t), k)
    if len(idx) < 3:
        raise KernelStateError(f"kernel state: rate bin {bin_s:g} s leaves {len(idx) - 1} bins "
                               "in the window; at least 2 needed")
    tb = t[idx]
    rates = np.diff(D[:, idx], axis=1) / np.diff(tb)[None, :]
    return tb[:-1], rates
