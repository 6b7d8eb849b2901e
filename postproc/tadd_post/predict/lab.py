"""The lab's AHI: the one noted in a preset or given with --lab-ahi, its uncertainty where
the grain's modulus was fitted to it, and the model's AHI beside it."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Dict, Optional, Tuple

from .. import deck
from ..uncertainty.interval import PredictionInterval, Term
from .question import PredictError
from .time_to_target import Answer


_AHI_NOTE = re.compile(r"abrasive hardness index measured \([^)]*\):\s*([0-9.eE+-]+) s")


def preset_lab_ahi(grain: str, deck_path: Path = deck.DECK) -> Optional[float]:
    """The lab's AHI that ``grain new --ahi`` noted in the preset (s), or None."""
    path = deck.grains_dir(deck_path) / f"{grain}.in"
    m = _AHI_NOTE.search(path.read_text()) if path.is_file() else None
    return float(m.group(1)) if m else None


def parse_lab_ahi(text: str) -> Tuple[float, Optional[float]]:
    """``SECONDS`` or ``SECONDS+-SD`` (the lab's AHI and its standard uncertainty, s)."""
    head, sep, tail = text.replace(" ", "").partition("+-")
    try:
        ahi = float(head)
        sd = float(tail) if sep else None
    except ValueError:
        raise PredictError(f"--lab-ahi {text}: give SECONDS or SECONDS+-SD, e.g. 30+-2") from None
    if not (ahi > 0 and math.isfinite(ahi)) or (sd is not None and not (sd >= 0 and
                                                                        math.isfinite(sd))):
        raise PredictError(f"--lab-ahi {text}: an AHI > 0 s and an uncertainty >= 0 s")
    return ahi, sd


def lab_ahi_rel_u(grain: str, ahi: Optional[float], sd: Optional[float],
                  deck_path: Path = deck.DECK) -> Tuple[Optional[float], str]:
    """(relative u, why): the lab AHI's relative uncertainty where the grain's modulus was
    fitted to its AHI (grain_G_fitted in the preset): a fitted modulus scales with the AHI it is
    fitted to, and every time with the modulus (the wear law's 1/G, in the coat), so the times
    carry sd / AHI. None where it does not enter, and why."""
    if ahi is None:
        return None, "no lab AHI given (--lab-ahi) or noted in the preset"
    fitted = float(deck.preset(grain, deck_path).get("grain_G_fitted", 0) or 0) > 0
    if sd is None:
        return None, (f"the lab's AHI {ahi:g} s, no uncertainty given (--lab-ahi "
                      f"{ahi:g}+-SD)")
    if not fitted:
        return None, (f"the lab's AHI {ahi:g} +- {sd:g} s is a comparison, not a datum of the "
                      f"runs: {grain}'s modulus was not fitted to it")
    return sd / ahi, f"the lab's AHI {ahi:g} +- {sd:g} s, to which the modulus was fitted"


def lab_ahi_line(ahi: Answer, lab: float, sd: Optional[float], fitted: bool) -> str:
    """The lab's AHI beside the model's: the model's minus the lab's against the 95 % interval
    of that difference (the model's terms and the lab's own uncertainty); for a modulus fitted
    to that AHI, the calibration's target given back, and said so."""
    head = f"  the lab's AHI: {lab:g} s" + (f" +- {sd:g} s" if sd is not None else "")
    if fitted:
        return head + (" (the modulus was fitted to it: the model's AHI is that target given "
                       "back, not a prediction; its uncertainty is in every time above)")
    if not ahi.reached or ahi.interval is None:
        return head + " (the model's does not reach 1 % in the run: no comparison)"
    terms = list(ahi.interval.terms)
    if sd is not None:
        terms.append(Term("lab's AHI", sd, "the lab's own"))
    diff = PredictionInterval(ahi.t_s - lab, "s", terms)
    inside = abs(diff.value) <= diff.half_width
    return head + (f"; the model's minus the lab's {diff.value:+.3g} s, "
                   f"{'inside' if inside else 'outside'} the 95 % interval of the difference "
                   f"+- {diff.half_width:.3g} s" + ("" if sd is not None else
                                                    " (the lab's uncertainty not given)"))


def lab_ahi(grain: str, deck_path: Path = deck.DECK) -> Dict[str, object]:
    """What the grain's preset (in the grains/ of ``deck_path``) says of a measured AHI and its
    lab settings: every key whose name holds ``ahi`` (empty for the paper's grains)."""
    return {k: v for k, v in deck.preset(grain, deck_path).items() if "ahi" in k.lower()}
