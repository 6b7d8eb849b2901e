"""The grain presets: the defaults of their optional keys, the deck's checks of their
ranges, and the key table of decks/grains/README.md."""

from __future__ import annotations

from .. import Model
from .text import TABLE_BEGIN, TABLE_END, ModelError, _comment, _head


# --------------------------------------------------------------------------------------------
# grain presets
# --------------------------------------------------------------------------------------------

def grain_defaults_in(model: Model) -> str:
    lines = _head("Defaults of the optional keys of a grain preset (decks/in.tadd includes "
                  "this before each cup's preset, so that no other cup's value lingers).")
    for k in model.grain_keys.values():
        if not k.required:
            lines += [*_comment(f"{k.name}: {k.meaning}"),
                      f"variable {k.name} {k.style} {k.default}"]
    return "\n".join(lines) + "\n"


def preset_checks_in(model: Model) -> str:
    """The deck's checks of a preset's keys whose range it needs (decks/dehuller/in.slice
    includes it after the preset; decks/in.tadd has its lines in each cup's block)."""
    lines = _head("The checks of a grain preset's keys that the deck needs in range, after the "
                  "preset is read (the same ranges tadd_post.deck.preset holds a preset to).")
    for k in model.grain_keys.values():
        if k.deck_check is None:
            continue
        lo, hi = k.range
        expr = f"${{{k.name}}} >= {lo} && ${{{k.name}}} {'<' if k.upper_open else '<='} {hi}"
        note = f" ({k.range_note})" if k.range_note else ""
        said = (f"{k.deck_check['says']}: the preset ${{deck_dir}}/grains/${{grain}}.in gives "
                f"{k.name} ${{{k.name}}}; it must be in {'[' + lo + ', ' + hi + ')' if k.upper_open else '[' + lo + ', ' + hi + ']'}{note}")
        lines.append(f'require "{k.deck_check["unless"]} || ({expr})" "{said}"')
    return "\n".join(lines) + "\n"


def grain_table(model: Model) -> str:
    rows = [TABLE_BEGIN, "",
            "| variable | meaning | unit | required, or its default | physical range |",
            "|---|---|---|---|---|"]
    for k in model.grain_keys.values():
        rng = k.range_text()
        rows.append(f"| `{k.name}` | {k.meaning} | {k.unit} | "
                    f"{'required' if k.required else k.default} | {rng} |")
    rows += ["", TABLE_END]
    return "\n".join(rows)


def grains_readme(model: Model, current: str, path: str) -> str:
    """decks/grains/README.md with its key table replaced (the rest is left as it is)."""
    begin, end = current.find(TABLE_BEGIN), current.find(TABLE_END)
    if begin < 0 or end < begin:
        raise ModelError(f"{path}: no generated key table ({TABLE_BEGIN} ... {TABLE_END})")
    return current[:begin] + grain_table(model) + current[end + len(TABLE_END):]
