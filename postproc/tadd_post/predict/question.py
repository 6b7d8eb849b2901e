"""The question, grain X at disk speed Y, how long to remove Z %?, and its runs: the options
predict sets, the -var options of each seed's run, the grain's modulus and kernels per cup,
the flags of the question and what of it lies outside what validation covers."""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Tuple

import numpy as np

from .. import deck
from ..errors import TaddPostError
from ..uncertainty import flags as uflags
from ..uncertainty.flags import Flag


#: replicate seeds by default: each fills every cup, so 2 seeds of 6 cups are 12 samples
DEFAULT_SEEDS = 2
#: the acceleration of make validate's 240 s runs and of the calibration's long run
DEFAULT_SPEEDUP = 4.0
#: the experiment time simulated by default: make validate's longest series, 240 s, and a
#: quarter more, so that the curve moved by the calibration's uncertainty (about 4 % in
#: wear_scale) still crosses a target reached near 240 s
DEFAULT_TIME_S = 300.0


#: the removal table and the grain dumps every this many s of the experiment (at the default
#: acceleration 4: the deck's own output_every 0.5 s and dump_every 1 s simulated), or 1/40
#: and 1/20 of a shorter run
OUTPUT_EVERY_S, DUMP_EVERY_S = 2.0, 4.0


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
