"""The other decks of the model ([deck.NAME], the dehuller's slice): their options,
checks, table columns, run_info.txt and cleanup, under each deck's lib folder."""

from __future__ import annotations

from typing import Dict

from .. import Deck
from .checks import _require
from .options import _doc, _variable
from .text import ModelError, _comment, _head


# --------------------------------------------------------------------------------------------
# the other decks ([deck.NAME]: the dehuller's slice)
# --------------------------------------------------------------------------------------------

def deck_options_in(d: Deck) -> str:
    lines = _head(f"The options of {d.file}, -var NAME VALUE: each line is a default, a -var "
                  "on the command line wins (LIGGGHTS skips an index variable that is already "
                  "defined). docs/options.md has them all.")
    for o in d.options.values():
        if not o.default_from:
            lines += ["", *_comment(_doc(o)), _variable(o.name, o.default)]
        elif o.default_from != "calibration":
            raise ModelError(f"deck {d.name}: option {o.name}: a default from the "
                             f"{o.default_from} is the TADD's alone")
    calibrated = [o.name for o in d.options.values() if o.default_from == "calibration"]
    if calibrated:
        lines += ["", *_comment("the TADD's calibration of the abrasive (decks/calibration.in): "
                                + ", ".join(calibrated) + "; -var on the command line "
                                "overrides each"),
                  "include ${deck_dir}/calibration.in"]
    return "\n".join(lines) + "\n"


def deck_checks_in(d: Deck) -> str:
    lines = _head(f"The checks of the options of {d.file}: a bad -var stops the run before "
                  "anything is written, with a message naming it. Options checked elsewhere: "
                  + ", ".join(f"{o.name} ({o.checked_in})" for o in d.options.values()
                              if o.check is None) + ".")
    for o in d.options.values():
        if o.check is not None:
            lines += _require(o)
    return "\n".join(lines) + "\n"


def deck_columns_in(d: Deck) -> str:
    lines = _head(f"The columns of the tables of {d.file} (fix ave/time ... ${{columns_FILE}} "
                  "file ...), after the TimeStep that fix ave/time writes itself.")
    for o in d.outputs.values():
        if o.kind == "ave/time" and o.by == "deck":
            if any(c.per_cup or c.per_grain for c in o.columns):
                raise ModelError(f"deck {d.name}: {o.file}: a deck without cups has no "
                                 "per-cup or per-grain columns")
            lines.append(f'variable {o.variable} string "'
                         + " ".join(c.name for c in o.columns if c.name != "TimeStep") + '"')
    return "\n".join(lines) + "\n"


def deck_run_info_in(d: Deck) -> str:
    info = d.output("run_info.txt")
    lines = _head(f"run_info.txt of {d.file}: one 'key value' line each, in the model's order.")
    for i, k in enumerate(info.keys):
        how = "file" if i == 0 else "append"
        lines.append(f'print "{k["key"]} {k["value"]}" {how} ${{out}}/run_info.txt')
    return "\n".join(lines) + "\n"


def deck_out_clean_in(d: Deck) -> str:
    lines = _head(f"What -var overwrite 1 deletes before a run of {d.file}: the files it "
                  "writes in the out folder, and nothing else of the folder.")
    lines.append("shell /bin/rm -f " + " ".join(f"${{out}}/{o.file}" for o in d.outputs.values()
                                                if o.by == "deck"))
    return "\n".join(lines) + "\n"


def deck_files(d: Deck, deck: str = "decks") -> Dict[str, str]:
    """The generated files of deck ``d``, under its lib (its ``decks/`` read as ``deck``)."""
    lib = deck + d.lib[len("decks"):] if d.lib.startswith("decks/") else d.lib
    out = {f"{lib}/options.in": deck_options_in(d), f"{lib}/checks.in": deck_checks_in(d),
           f"{lib}/columns.in": deck_columns_in(d), f"{lib}/out_clean.in": deck_out_clean_in(d)}
    if "run_info.txt" in d.outputs:
        out[f"{lib}/run_info.in"] = deck_run_info_in(d)
    return out
