"""The loads inside the mill: the spectra of the contacts' loads and the loadings per cup."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .style import _save  # noqa: E402


# --------------------------------------------------------------------------------------------
# the loads inside the mill
# --------------------------------------------------------------------------------------------

#: the spectra of :meth:`Run.loads` drawn by :func:`plot_load_spectra`, with their axis labels
LOAD_PANELS = (("force_n", "normal force as simulated (N)"),
               ("force_true_n", "true-stiffness impact force (N)"),
               ("energy_j", "normal energy of a contact (J)"))


def log_axes(ax, xlabel: str, ylabel: str) -> None:
    """Both axes logarithmic, labelled, with a light grid (the spectra of the loads)."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def _pooled_bins(rows: pd.DataFrame):
    """The bins' edges and the values of rows summed over cups (one entry per bin)."""
    per_bin = rows.groupby("bin").agg(low=("low", "first"), high=("high", "first"), value=("value", "sum"))
    return np.append(per_bin["low"].to_numpy(), per_bin["high"].to_numpy()[-1]), per_bin["value"].to_numpy()


def plot_load_spectra(loads: pd.DataFrame, path) -> Path:
    """The last block of :meth:`Run.loads` (counts since the spin-up), cups pooled: per kind of
    contact, the fraction of contact samples per log bin of each load, one panel per load."""
    last = loads[loads["step"] == loads["step"].max()]
    fig, axes = plt.subplots(1, len(LOAD_PANELS), figsize=(5.2 * len(LOAD_PANELS), 4.2))
    for ax, (quantity, label) in zip(axes, LOAD_PANELS):
        q = last[last["quantity"] == quantity]
        for k, (kind, rows) in enumerate(q.groupby("kind", sort=False)):
            edges, values = _pooled_bins(rows)
            if values.sum() <= 0:
                continue
            ax.stairs(values / values.sum(), edges, label=kind, color=f"C{k}", lw=1.6)
        log_axes(ax, label, "fraction of contact samples")
    axes[0].legend(fontsize=8)
    fig.suptitle("loads of the contacts, since the spin-up (fix abrasive/wear's histograms)")
    return _save(fig, path)


def plot_loadings_per_cup(loads: pd.DataFrame, path) -> Path:
    """The last block of :meth:`Run.loads`: one panel per filled cup, the loadings (each contact
    once, at its peak) per log bin of their normal energy, one line per kind of contact."""
    last = loads[(loads["step"] == loads["step"].max()) & (loads["quantity"] == "loading_energy_j")]
    cups = list(dict.fromkeys(last["cup"]))
    ncols = min(3, len(cups))
    nrows = -(-len(cups) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols, 3.8 * nrows), sharex=True, sharey=True,
                             squeeze=False)
    kinds = list(dict.fromkeys(last["kind"]))
    for ax, cup in zip(axes.flat, cups):
        rows = last[last["cup"] == cup]
        for k, kind in enumerate(kinds):
            edges, values = _pooled_bins(rows[rows["kind"] == kind])
            if values.sum() > 0:
                ax.stairs(values, edges, label=kind, color=f"C{k}", lw=1.6)
        log_axes(ax, "normal energy of a loading, at its peak (J)", "loadings")
        ax.set_title(f"cup {cup} ({rows['grain'].iloc[0]})", fontsize=10)
    for ax in list(axes.flat)[len(cups):]:
        ax.set_visible(False)
    handles = {h.get_label(): h for ax in axes.flat for h in ax.get_legend_handles_labels()[0]}
    if handles:
        axes.flat[0].legend(list(handles.values()), list(handles), fontsize=8)
    fig.suptitle("loadings per cup since the spin-up: each contact once, at its peak energy")
    return _save(fig, path)
