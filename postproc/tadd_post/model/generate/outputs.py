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


def _manifest_rows(o: Output, cup: bool) -> List[str]:
    """A file's rows of manifest.txt, its cup's (``{k}`` left for the cup) or the mill's."""
    rows = [f"file {o.file} {o.kind}"] if o.per_cup == cup else []
    for c in o.columns:
        if not c.per_grain and (o.per_cup or c.per_cup) == cup:
            rows.append(f"column {o.file} {c.name} {c.unit or '-'} {c.quantity}")
    return rows


def _cup_row(row: str, k: int) -> str:
    """A cup's row: ``{k}`` in its file and column names (not in the quantity) made cup k."""
    words = row.split(" ")
    return " ".join(w.replace("{k}", str(k)) if i in (1, 2) else w for i, w in enumerate(words))


#: the first line of a run folder's manifest.txt, which the deck writes
MANIFEST_TITLE = ("# the files of this run folder: file NAME KIND; column FILE COLUMN UNIT QUANTITY "
                  "(docs/options.md, Outputs)")


def manifest_txt(model: Model, n_cups: int) -> str:
    """The rows of manifest.txt of a mill of ``n_cups`` cups but its per-grain ones, under a
    head of comments: the files the deck writes into the run folder and the columns of its
    tables with their units (tadd_post.runs reads the run folder by it). Known before the run:
    the deck writes :data:`MANIFEST_TITLE`, appends these rows and then those of the grains in
    its cups (:func:`manifest_grain_rows`)."""
    rows = _head(f"The rows of manifest.txt of a run folder of a mill of {n_cups} cups, which "
                 "the deck appends after its first line (the lines from the first that is no "
                 "comment); the columns of the grains in the cups follow them.")
    for o in model.outputs.values():
        # a table's columns; of the other files (grain dumps, the log) only the name
        if o.by == "deck" and o.kind == "ave/time":
            rows += _manifest_rows(o, cup=False)
        elif o.by == "deck" and not o.per_cup:
            rows.append(f"file {o.file} {o.kind}")
    cup_rows = [r for o in model.outputs.values() if o.by == "deck" and o.kind == "ave/time"
                for r in _manifest_rows(o, cup=True)]
    for k in range(1, n_cups + 1):
        rows += [_cup_row(r, k) for r in cup_rows]
    return "\n".join(rows) + "\n"


def manifest_grain_rows(model: Model) -> List[str]:
    """The rows of manifest.txt of a grain's pooled columns (``{grain}`` left for the grain),
    which the deck writes for the grains of its cups, after :func:`manifest_txt`."""
    return [f"column {o.file} {c.name} {c.unit or '-'} {c.quantity}"
            for o, cols in _grain_tables(model) for c in cols]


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
