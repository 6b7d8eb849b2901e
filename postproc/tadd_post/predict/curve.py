"""The runs' curve of a grain: its % removed cup by cup as replicate samples, and its
removal demand re-weighted to other values of the calibrated parameters."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Sequence

import pandas as pd

from .. import deck
from ..runs import Run
from .question import PredictError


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
    from ..calibrate import grain_demand, model_curves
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
