"""The deck's options: their defaults (decks/lib/options.in), the speed presets
(decks/lib/speed_NAME.in) and the calibration's defaults (decks/lib/calibration_defaults.in)."""

from __future__ import annotations

import re
from typing import List

from .. import Model, Option
from .checks import _require
from .text import _comment, _head


def _doc(o: Option) -> str:
    unit = f" ({o.unit})" if o.unit else ""
    return f"{o.name}{unit}: {o.meaning}"


def _variable(name: str, value: str) -> str:
    return f"variable {name:<18} index {value}"


def options_in(model: Model) -> str:
    opts = list(model.options.values())
    plain = [o for o in opts if not o.default_from and not o.speed and o.name != "speed"]
    speed = model.options.get("speed")
    lines = _head("The deck's options, -var NAME VALUE: each line is a default, a -var on the "
                  "command line wins (LIGGGHTS skips an index variable that is already "
                  "defined). `tadd-post run --list` lists them; docs/options.md has them all.")
    cups = [o for o in plain if re.fullmatch(r"cup\d+", o.name)]
    if cups:
        first, second = model.cup_grains
        lines += ["", *_comment(f"cup1 .. cup{model.max_cups}: {cups[0].meaning}; by default the "
                                f"first half of the mill's cups {first}, the rest {second} "
                                "(decks/lib/cups.in: the defaults follow the count of the mill, "
                                "its meshes', known only there)")]
    for o in plain:
        if o not in cups:
            lines += ["", *_comment(_doc(o)), _variable(o.name, o.default)]
    if speed is not None:
        lines += ["", *_comment(_doc(speed)), _variable("speed", speed.default),
                  _require(speed)[0],
                  "# the speed preset's file defines its values of what the command line did not;",
                  "# the fast values below are then defaults like any other",
                  "include ${deck_dir}/lib/speed_${speed}.in"]
        for o in opts:
            if o.speed:
                lines += ["", *_comment(_doc(o) + f" [{o.default_text()}]"),
                          _variable(o.name, o.default)]
    calibrated = [o.name for o in opts if o.default_from == "calibration"]
    if calibrated:
        lines += ["", *_comment("the abrasive's calibration (tadd-post calibrate rewrites it): "
                                + ", ".join(calibrated) + "; -var on the command line "
                                "overrides each"),
                  "include ${deck_dir}/calibration.in",
                  "include ${deck_dir}/lib/calibration_defaults.in"]
    return "\n".join(lines) + "\n"


def speed_in(model: Model, preset: str) -> str:
    if preset == "fast":
        lines = _head("-var speed fast (the default): decks/lib/options.in defines its values "
                      "itself, right after including this file, so that they stay the deck's "
                      "documented defaults; the measurements behind each are in "
                      "bench/RESULTS.md (\"Speed settings\").")
    else:
        lines = _head(f"-var speed {preset}: each line is a default, a -var on the command line "
                      "wins.")
        for o in model.options.values():
            if preset in o.speed:
                unit = f" {o.unit}" if o.unit else ""
                lines.append(f"{_variable(o.name, o.speed[preset])}   # fast: {o.default}{unit}")
    return "\n".join(lines) + "\n"


def speed_presets(model: Model) -> List[str]:
    speed = model.options.get("speed")
    if speed is None or speed.check is None:
        return []
    return list(speed.check.choices)


def calibration_defaults_in(model: Model) -> str:
    lines = _head("Defaults of what a calibration sets, for a decks/calibration.in that does "
                  "not (one written before a setting was added to it): LIGGGHTS skips an index "
                  "variable that is already defined, so whatever calibration.in and the command "
                  "line set wins.")
    for o in model.options.values():
        if o.default_from == "calibration" and o.fallback is not None:
            lines.append(_variable(o.name, o.fallback))
    return "\n".join(lines) + "\n"
