"""PNG plots: removal vs time against the experiments (one panel per grain), per-cup curves,
and grain snapshots of a cup at the paper's stages (its Figure 1 a-f).

One module per concern: :mod:`.removal` (removal vs time, the cups' curves, the grains'
spread, the wear split), :mod:`.snapshots` (the paper's stages, the grains' histograms),
:mod:`.loads` (the loads' spectra and loadings per cup); :mod:`.style` holds the colours and
the saving of a figure. Every name is importable from ``tadd_post.plots``.
"""

from __future__ import annotations

from .style import GRAIN_COLOURS, SERIES_MARKERS, VARIETIES, _colour, _save, plt
from .removal import (COAT_HEADROOM, SERIES_LINES, plot_cup_curves, plot_grain_spread,
                      plot_removal_vs_time, plot_wear_split, removal_figure)
from .snapshots import (PAPER_STAGES, plot_grain_histograms, plot_stage_snapshots,
                        snapshot_label, stage_snapshots)
from .loads import LOAD_PANELS, log_axes, plot_load_spectra, plot_loadings_per_cup

__all__ = ["GRAIN_COLOURS", "SERIES_MARKERS", "VARIETIES", "plt", "COAT_HEADROOM",
           "SERIES_LINES", "plot_cup_curves", "plot_grain_spread", "plot_removal_vs_time",
           "plot_wear_split", "removal_figure", "PAPER_STAGES", "plot_grain_histograms",
           "plot_stage_snapshots", "snapshot_label", "stage_snapshots", "LOAD_PANELS",
           "log_axes", "plot_load_spectra", "plot_loadings_per_cup"]
