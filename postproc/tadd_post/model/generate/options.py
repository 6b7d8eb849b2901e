"""The deck's options: how an option reads in the deck (its comment, its index default) and
the speed presets (decks/in.tadd writes them out: tadd_post.model.flat)."""

from __future__ import annotations

from typing import List

from .. import Model, Option


def _doc(o: Option) -> str:
    unit = f" ({o.unit})" if o.unit else ""
    return f"{o.name}{unit}: {o.meaning}"


def _variable(name: str, value: str) -> str:
    return f"variable {name:<18} index {value}"


def speed_presets(model: Model) -> List[str]:
    speed = model.options.get("speed")
    if speed is None or speed.check is None:
        return []
    return list(speed.check.choices)


