"""docs/options.md: the options, grain presets, mill and outputs of the model, as tables."""

from __future__ import annotations

import re
from typing import List

from .. import Deck, Model, Option
from .checks import _bounds
from .grains import grain_table
from .text import HEADER, _or


# --------------------------------------------------------------------------------------------
# docs
# --------------------------------------------------------------------------------------------

def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _check_text(o: Option) -> str:
    c = o.check
    if c is None:
        return f"in {o.checked_in}"
    if c.expr:
        return f"`{c.expr}`"
    if c.choices:
        return _or(c.choices)
    return ("whole number " if c.whole else "") + _bounds(c)


def options_md(model: Model) -> str:
    md = [f"<!-- {HEADER} -->", "# The deck's options, grain presets and outputs", "",
          "Every `-var NAME VALUE` of `decks/in.tadd`, as `tadd-post run --list` gives them. "
          "Defaults from `decks/calibration.in` are the abrasive's calibration (`tadd-post "
          "calibrate` writes it); those from the meshes are their `geometry.in` (`make "
          "meshes`), against which a `-var` is only checked. Only the options marked "
          "run_info are written to a run's `run_info.txt`.", "",
          "## Options", "",
          "| option | default | unit | check | run_info | meaning |", "|---|---|---|---|---|---|"]
    md.append(f"| `cup1` .. `cup{model.n_cups}` | {', '.join(model.cup_defaults)} | | "
              f"{_check_text(model.options['cup1'])} | cup1 .. cup{model.n_cups} | "
              f"{_cell(model.options['cup1'].meaning)} |")
    md += [_option_row(o) for o in model.options.values() if not re.fullmatch(r"cup\d+", o.name)]
    md += ["", "## Grain presets", "",
           "The keys of a preset `decks/grains/NAME.in` (decks/grains/README.md):", ""]
    md += grain_table(model).splitlines()[2:-2]
    mill = model.mill
    md += ["", "## The mill", "", mill.get("meaning", ""), "",
           "| geometry | unit | meaning |", "|---|---|---|"]
    md += [f"| `{g['name']}` | {g['unit']} | {g['meaning']} (`{g['mesh']}`) |"
           for g in mill.get("geometry", [])]
    md += ["", "| atom types | stand for | meaning |", "|---|---|---|"]
    md += [f"| {a['types']} | {a['stands_for']} | {a['meaning']} |"
           for a in mill.get("atom_types", [])]
    rule = mill["cup_angle"]
    md += ["", f"Cup k's axis stands at `{rule['angle'].source}` radians from +x, with cup 1's "
           f"angle `phase_deg = {rule['phase_deg'].source}` degrees (the model's cup-angle "
           "rule: `make meshes` turns the cups by it, so that the two-process cut at x = 0 "
           "falls between two cups)."]
    if "cup_of_grain" in mill:
        md += ["", mill["cup_of_grain"]["meaning"] + "."]
    md += ["", "## Outputs", "",
           "The files of a run folder (`{k}`: cup k = 1 .. n_cups). The deck writes "
           "`manifest.txt`, which lists its files and the columns of its tables; `tadd-post` "
           "reads a run folder by it (run folders without one by the layout they were "
           "written with).", ""]
    md += _outputs_md(model.outputs.values(), "###")
    for d in model.decks.values():
        md += _deck_md(d)
    return "\n".join(md).rstrip() + "\n"


def _option_row(o: Option) -> str:
    return (f"| `{o.name}` | {_cell(o.default_text())} | {o.unit} | {_cell(_check_text(o))} | "
            f"{o.info_key if o.run_info else ''} | {_cell(o.meaning)} |")


def _outputs_md(outputs, level: str) -> List[str]:
    md = []
    for o in outputs:
        md += [f"{level} `{o.file}`", "", f"{o.meaning} ({o.kind}, written by {o.by}).", ""]
        if o.columns:
            md += ["| column | unit | quantity | meaning |", "|---|---|---|---|"]
            md += [f"| `{c.name}` | {c.unit} | {c.quantity} | {_cell(c.meaning)}"
                   f"{' (optional)' if c.optional else ''} |" for c in o.columns]
            md.append("")
        keys = list(o.per_cup_keys) + list(o.later_keys)
        if keys:
            md += ["Besides the options marked run_info: " + "; ".join(
                f"`{d['key']}`, {d['meaning']}" for d in keys) + ".", ""]
        if o.keys:
            md += ["| key | value | meaning |", "|---|---|---|"]
            md += [f"| `{d['key']}` | `{d['value']}` | {_cell(d['meaning'])} |" for d in o.keys]
            md.append("")
    return md


def _deck_md(d: Deck) -> List[str]:
    md = ["", f"## The deck {d.file}", "", d.meaning[:1].upper() + d.meaning[1:] + ". Its "
          f"defaults and checks are generated into `{d.lib}/options.in` and `checks.in`, the "
          f"columns of its tables into `columns.in`, the lines of its run_info.txt into "
          f"`run_info.in`, what -var overwrite 1 deletes into `out_clean.in`; options with the default decks/calibration.in take the TADD's "
          "calibration.", "",
          "### Options", "",
          "| option | default | unit | check | run_info | meaning |", "|---|---|---|---|---|---|"]
    md += [_option_row(o) for o in d.options.values()]
    md += ["", "### Outputs", ""]
    return md + _outputs_md(d.outputs.values(), "####")
