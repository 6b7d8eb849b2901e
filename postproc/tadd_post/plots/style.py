"""What every plot shares: the grains' colours and the experiment's markers, and the saving of
a figure (Agg: no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


GRAIN_COLOURS = {"sorghum": "#b5562a", "millet": "#d9a521"}
VARIETIES = {"sorghum": "Dionje", "millet": "IM"}
SERIES_MARKERS = {60.0: "o", 240.0: "s"}


def _colour(grain: str, k: int = 0) -> str:
    if grain in GRAIN_COLOURS:
        return GRAIN_COLOURS[grain]
    return f"C{k % 10}"


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
