"""What the deck writes of a run: the columns of its tables, the manifest of the run folder, and
what -var overwrite 1 refuses and deletes, as lines the flat deck takes (decks/in.tadd:
tadd_post.model.flat)."""

from __future__ import annotations

from typing import List

from .. import Model, Output
from .text import ModelError, _head


# --------------------------------------------------------------------------------------------
# run_info.txt
# --------------------------------------------------------------------------------------------

def _tables(model: Model) -> List[Output]:
    return [o for o in model.outputs.values() if o.kind == "ave/time" and o.by == "deck"]


def _split(o: Output):
    """A table's columns after TimeStep (which fix ave/time writes itself): those before its
    per-cup block, the block, those after."""
    cols = [c for c in o.columns if c.name != "TimeStep" and not c.per_grain]
    flags = [c.per_cup for c in cols]
    if True not in flags:
        return cols, [], []
    a = flags.index(True)
    b = len(flags) - flags[::-1].index(True)
    if not all(flags[a:b]):
        raise ModelError(f"{o.file}: its per-cup columns must stand together")
    if a == 0:
        raise ModelError(f"{o.file}: a table starts with a column that is not per cup")
    return cols[:a], cols[a:b], cols[b:]


def _grain_tables(model: Model):
    """The tables with a column per grain, and those columns."""
    return [(o, [c for c in o.columns if c.per_grain]) for o in _tables(model)
            if any(c.per_grain for c in o.columns)]


def _first_of_grain(what: str) -> List[str]:
    """The head of a step run for each cup that does for its grain on the grain's first cup."""
    return _head(f"Cup ${{k}}: if it is the first cup of its grain, {what}.") + [
        "variable first_this equal v_first_of_grain_cup${k}",
        'if "${first_this} == 0" then "jump SELF first_of_grain_done"']


def _each_grain(step: str) -> List[str]:
    return [f"variable cup_step string {step}",
            "include ${deck_dir}/lib/each_cup.in"]


def _manifest_rows(o: Output, cup: bool) -> List[str]:
    file = o.file.replace("{k}", "${k}")
    rows = []
    if o.per_cup == cup:
        rows.append(f'print "file {file} {o.kind}" append ${{out}}/manifest.txt screen no')
    for c in o.columns:
        if c.per_grain:
            continue
        if (o.per_cup or c.per_cup) == cup:
            rows.append(f'print "column {file} {c.name.replace("{k}", "${k}")} {c.unit or "-"} '
                        f'{c.quantity}" append ${{out}}/manifest.txt screen no')
    return rows


def manifest_in(model: Model) -> str:
    lines = _head("manifest.txt: the files the deck writes into the run folder and the columns "
                  "of its tables with their units (tadd_post.runs reads the run folder by it).")
    lines.append('print "# the files of this run folder: file NAME KIND; column FILE COLUMN '
                 'UNIT QUANTITY (docs/options.md, Outputs)" file ${out}/manifest.txt screen no')
    deck_files = [o for o in model.outputs.values() if o.by == "deck"]
    for o in deck_files:
        if o.kind == "ave/time" or not o.per_cup:
            lines += _manifest_rows(o, cup=False) if o.kind == "ave/time" else \
                [f'print "file {o.file} {o.kind}" append ${{out}}/manifest.txt screen no']
    lines += ["variable cup_step string manifest_cup", "include ${deck_dir}/lib/each_cup.in"]
    if _grain_tables(model):
        lines += _each_grain("manifest_grain")
    return "\n".join(lines) + "\n"


def manifest_grain_in(model: Model) -> str:
    lines = _first_of_grain("the grain's columns (decks/lib/manifest.in)")
    for o, cols in _grain_tables(model):
        for c in cols:
            name, quantity = (t.replace("{grain}", "${grain}") for t in (c.name, c.quantity))
            lines.append(f'print "column {o.file} {name} {c.unit or "-"} {quantity}" '
                         "append ${out}/manifest.txt screen no")
    lines.append("label first_of_grain_done")
    return "\n".join(lines) + "\n"


def manifest_cup_in(model: Model) -> str:
    lines = _head("manifest.txt: cup ${k}'s files and columns (decks/lib/manifest.in).")
    for o in model.outputs.values():
        if o.by == "deck" and o.kind == "ave/time":
            lines += _manifest_rows(o, cup=True)
    return "\n".join(lines) + "\n"


def _run_files(model: Model):
    folders = sorted({o.file.split("/")[0] for o in model.outputs.values()
                      if o.kind == "folder" or "/" in o.file})
    files = [o.file.replace("{k}", "*") for o in model.outputs.values()
             if o.kind != "folder" and "/" not in o.file]
    return folders, files


def out_refuse_in(model: Model) -> str:
    folders, _ = _run_files(model)
    lines = _head("The files that say a folder holds a run (decks/lib/out_folder.in refuses it "
                  "without -var overwrite 1).")
    for o in model.outputs.values():
        if o.marks_run:
            what = o.file + ("/" if o.file in folders else "")
            lines.append(f'require absent ${{out}}/{o.file} "-var out ${{out}} holds a previous '
                         f'run ({what}): give another -var out, or -var overwrite 1 to replace it"')
    return "\n".join(lines) + "\n"


def out_clean_in(model: Model) -> str:
    folders, files = _run_files(model)
    lines = _head("What -var overwrite 1 deletes (decks/lib/out_folder.in): what the deck and "
                  "tadd-post write in a run folder, and nothing else of the folder.")
    lines += ["shell /bin/rm -rf " + " ".join(f"${{out}}/{f}" for f in folders),
              "shell /bin/rm -f " + " ".join(f"${{out}}/{f}" for f in files)]
    return "\n".join(lines) + "\n"
