#!/usr/bin/env python3
"""The deck a run ran, into its run folder: OUT/deck/in.tadd is the deck with the run's option
values as its defaults, and beside it the files it includes (lib/checks.in,
lib/grain_defaults.in, lib/sample.py, lib/run_deck.py, lib/provenance.sh, calibration.in, the
grain presets of its cups and the mill's manifest.txt from beside the deck), so that

    build/liggghts-abrasion -in OUT/deck/in.tadd -var out NEW

reruns the run to the same tables at the same np (a -var still overrides each option). The deck
runs this once the options are checked (LIGGGHTS's shell, on process 0):

    run_deck.py DECK OUT DECK_DIR NAME=VALUE ...

NAME=VALUE are the run's options. The copy keeps -var overwrite 0 and check_only 0 as its
defaults, so that it never replaces a run unasked; its out is the run's own folder, which holds
a run: a rerun needs -var out NEW.
"""

import re
import shutil
import sys
from pathlib import Path

#: the files of the deck folder a run includes (the grain presets come from its cups)
INCLUDED = ["lib/checks.in", "lib/grain_defaults.in", "lib/sample.py", "lib/run_deck.py",
            "lib/resume_tables.py",
            "lib/provenance.sh", "calibration.in"]
INDEX = re.compile(r'^(\s*"?\s*variable\s+)([A-Za-z_][A-Za-z_0-9]*)(\s+index\s+)(\S+?)("?\s*&?)$')


def frozen(text: str, options: dict, out: str) -> str:
    """The deck's text with each option's index default the run's value."""
    present = {m.group(2) for m in map(INDEX.match, text.splitlines()) if m}
    lines = []
    for line in text.splitlines():
        m = INDEX.match(line)
        if m and (m.group(2) in options or m.group(2) in ("deck_dir", "deck_file")):
            name = m.group(2)
            value = {"deck_dir": f"{out}/deck", "deck_file": f"{out}/deck/in.tadd"}.get(name)
            value = value if value is not None else options[name]
            line = m.group(1) + name + m.group(3) + value + m.group(5)
        elif line.startswith("include ${deck_dir}/calibration.in"):
            # what the calibration set, as the run had it (a -var over it included)
            lines += [f"variable {name} index {value}" for name, value in options.items()
                      if name not in present]
        lines.append(line)
    head = [f"# The deck of the run in {out} (decks/lib/run_deck.py): the deck it ran, with that "
            "run's options",
            "# as its defaults; rerun it with -var out NEW (a -var still overrides each)."]
    return "\n".join(head + lines) + "\n"


def main(argv):
    if len(argv) < 3:
        print("ERROR: decks/lib/run_deck.py: usage: run_deck.py DECK OUT DECK_DIR NAME=VALUE ...",
              file=sys.stderr)
        return 2
    deck, out, deck_dir = Path(argv[0]), argv[1], Path(argv[2])
    options = {}
    for pair in argv[3:]:
        name, sep, value = pair.partition("=")
        if not sep or not value:
            print(f"ERROR: decks/lib/run_deck.py: option {pair!r} is not NAME=VALUE",
                  file=sys.stderr)
            return 2
        options[name] = value
    target = Path(out) / "deck"
    target.mkdir(parents=True, exist_ok=True)
    text = frozen(deck.read_text(), options, out)
    grains = sorted({v for k, v in options.items() if re.match(r"cup\d+$", k)})
    included = INCLUDED + [f"grains/{g}.in" for g in grains]
    copies = [(deck_dir / rel, target / rel) for rel in included]
    # the mill's manifest.txt lies beside the deck (decks/ or the deck's meshes' folder)
    copies.append((deck.parent / "manifest.txt", target / "manifest.txt"))
    for src, dst in copies:
        if src.resolve() == dst.resolve():
            continue
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, dst)
    tmp = target / "in.tadd.tmp"
    tmp.write_text(text)
    tmp.replace(target / "in.tadd")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
