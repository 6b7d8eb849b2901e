"""What the deck writes of a run: run_info.txt (decks/lib/run_info.in, run_info_cup.in),
the columns of its tables, the manifest of the run folder, and what -var overwrite 1 refuses
and deletes (decks/lib/out_refuse.in, out_clean.in)."""

from __future__ import annotations

from typing import List

from .. import Model, Output
from .text import ModelError, _head


# --------------------------------------------------------------------------------------------
# run_info.txt
# --------------------------------------------------------------------------------------------

def run_info_in(model: Model) -> str:
    info = [o for o in model.options.values() if o.run_info]
    keys = [o.info_key for o in info]
    values = [o.info_value for o in info]
    w = [max(len(k), len(v)) + 1 for k, v in zip(keys, values)]
    lines = _head("run_info.txt: the options of this run, one 'key value' line each "
                  "(tadd_post reads it). The dehulling clock's start step is added when it "
                  "starts (decks/lib/clock.in).")
    lines += ['print "# TADD run: options of decks/in.tadd" file ${out}/run_info.txt',
              "variable cup_step string run_info_cup",
              "include ${deck_dir}/lib/each_cup.in",
              "# key and value side by side, one pair per column",
              "variable info_key   index " + " ".join(k.ljust(n) for k, n in zip(keys, w)).rstrip(),
              "variable info_value index " + " ".join(v.ljust(n) for v, n in zip(values, w)).rstrip(),
              "label run_info_line",
              '  print "${info_key} ${info_value}" append ${out}/run_info.txt',
              "  next info_key info_value",
              "jump SELF run_info_line"]
    return "\n".join(lines) + "\n"


def run_info_cup_in(model: Model) -> str:
    lines = _head("run_info.txt: what cup ${k} holds, how many grains and their hull fraction "
                  "(decks/lib/run_info.in).")
    for d in model.outputs["run_info.txt"].per_cup_keys:
        key = d["key"].replace("{k}", "${k}")
        if "equal" in d:
            lines += [f"variable info_this equal {d['equal']}",
                      f'print "{key} ${{info_this}}" append ${{out}}/run_info.txt']
        else:
            lines.append(f'print "{key} {d["value"]}" append ${{out}}/run_info.txt')
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# outputs: columns, manifest, cleanup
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


def _words(cols) -> str:
    return " ".join(c.name.replace("{k}", "${k}").replace("{grain}", "${grain}") for c in cols)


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


def _columns_line(o: Output, cols, append: bool) -> str:
    """``variable columns_FILE string "..."``: these columns, after the ones it holds if
    ``append``."""
    held = f"${{{o.variable}}} " if append else ""
    return f"variable {o.variable} string ${{q}}{held}{_words(cols)}${{q}}"


def output_columns_in(model: Model) -> str:
    lines = _head("The columns of the deck's tables (fix ave/time ... ${columns_FILE} file ...), "
                  "each cup's in turn. A quoted string is not expanded by LIGGGHTS: ${q} puts "
                  "the quotes in after expansion.")
    lines.append("variable q string '\"'")
    tables = [(o, _split(o)) for o in _tables(model) if not o.per_cup]
    lines += [_columns_line(o, before, False) for o, (before, _, _) in tables]
    lines += ["variable cup_step string output_columns_cup", "include ${deck_dir}/lib/each_cup.in"]
    lines += [_columns_line(o, after, True) for o, (_, _, after) in tables if after]
    grains = _grain_tables(model)
    if grains:
        lines += [f"variable {o.variable}_of_grains string ${{q}}${{q}}" for o, _ in grains]
        lines += _each_grain("output_columns_grain")
    return "\n".join(lines) + "\n"


def output_columns_grain_in(model: Model) -> str:
    lines = _first_of_grain("the grain's columns of the tables of all cups "
                            "(decks/lib/output_columns.in; ${variable}_of_grains holds them alone)")
    for o, cols in _grain_tables(model):
        lines.append(_columns_line(o, cols, True))
        lines.append(f"variable {o.variable}_of_grains string "
                     f"${{q}}${{{o.variable}_of_grains}} {_words(cols)}${{q}}")
    lines.append("label first_of_grain_done")
    return "\n".join(lines) + "\n"


def output_columns_cup_in(model: Model) -> str:
    lines = _head("Cup ${k}'s columns of the tables of all cups (decks/lib/output_columns.in).")
    tables = [(o, _split(o)) for o in _tables(model) if not o.per_cup]
    lines += [_columns_line(o, block, True) for o, (_, block, _) in tables if block]
    return "\n".join(lines) + "\n"


def cup_columns_in(model: Model) -> str:
    lines = _head("The columns of cup ${k}'s own tables (decks/lib/cup_outputs.in).")
    lines += [_columns_line(o, [c for c in o.columns if c.name != "TimeStep"], False)
              for o in _tables(model) if o.per_cup]
    return "\n".join(lines) + "\n"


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
