"""A target the run does not reach: the time a run that reaches it needs, by the hull rule, and
its wall time from this run's own cost."""

from __future__ import annotations

import math
from typing import Dict, Mapping, Optional

import numpy as np

from ..runs import Run
from .question import Question
from .time_to_target import Answer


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
    from .. import readers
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
