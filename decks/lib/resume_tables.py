#!/usr/bin/env python3
"""The tables of a resumed run joined to the stopped run's (decks/in.tadd, -var resume 1).

LIGGGHTS 3.8.0's fix ave/time has no append: a resumed run writes its tables (removal.txt,
contacts.txt, wear_split.txt, sliding.txt, forces.txt, breakage.txt, disk_cupK.txt) into
OUT/restart/part/, and this joins each to the run folder's own: the stopped run's rows up to
the checkpoint's step, then the resumed run's after it (rows the stopped run wrote after its
checkpoint are dropped: the resumed run wrote them again). The deck runs it twice, through
LIGGGHTS's shell on process 0:

    resume_tables.py OUT --from STEP    as a resume starts: joins the part/ of an earlier
                                        resume that was itself stopped, then opens an empty
                                        part/ for the resume from STEP
    resume_tables.py OUT                as a resumed run ends: joins its part/

A table is its header lines (#), then a row per output step (the step first), or with
``mode vector`` (forces.txt) a line "STEP ROWS" followed by ROWS rows.
"""

import shutil
import sys
from pathlib import Path

#: the file in part/ that holds the step the resume started from
FROM = "from_step"


def blocks(lines):
    """A table's header lines and its blocks [(step, lines)]: a row each, or for a vector
    table (its second header line "# TimeStep Number-of-rows") a step line and its rows."""
    head = [ln for ln in lines if ln.startswith("#")]
    body = [ln for ln in lines if not ln.startswith("#")]
    vector = len(head) > 1 and head[1].split()[1:] == ["TimeStep", "Number-of-rows"]
    out, i = [], 0
    while i < len(body):
        words = body[i].split()
        if not words:
            i += 1
            continue
        n = int(words[1]) + 1 if vector and len(words) == 2 else 1
        chunk = body[i:i + n]
        if len(chunk) == n and chunk[-1].endswith("\n"):   # a block cut by the stop is dropped
            out.append((int(words[0]), chunk))
        i += n
    return head, out


def join(out: Path) -> None:
    """The tables of OUT/restart/part/ joined to OUT's; part/ removed."""
    part = out / "restart" / "part"
    if not (part / FROM).is_file():
        return
    step = int((part / FROM).read_text().split()[0])
    for table in sorted(part.glob("*.txt")):
        own = out / table.name
        head, kept = blocks(own.read_text().splitlines(True)) if own.is_file() else ([], [])
        new_head, new = blocks(table.read_text().splitlines(True))
        text = "".join(head or new_head)
        text += "".join("".join(b) for s, b in kept if s <= step)
        text += "".join("".join(b) for s, b in new if s > step)
        tmp = own.with_suffix(".txt.tmp")
        tmp.write_text(text)
        tmp.replace(own)
    shutil.rmtree(part)


def main(argv):
    if len(argv) not in (1, 3) or (len(argv) == 3 and argv[1] != "--from"):
        print("ERROR: decks/lib/resume_tables.py: usage: resume_tables.py OUT [--from STEP]",
              file=sys.stderr)
        return 2
    out = Path(argv[0])
    join(out)
    if len(argv) == 3:
        part = out / "restart" / "part"
        part.mkdir(parents=True)
        (part / FROM).write_text(f"{int(float(argv[2]))}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
