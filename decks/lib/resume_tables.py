#!/usr/bin/env python3
"""The tables of a resumed run joined to the stopped run's (decks/in.tadd, -var resume 1).

LIGGGHTS 3.8.0's fix ave/time has no append: a resumed run's tables (removal.txt,
contacts.txt, wear_split.txt, sliding.txt, forces.txt, breakage.txt, disk_cupK.txt: every
fix ave/time file of the run folder) would start anew over the stopped run's. So as a resume
starts, the stopped run's move into OUT/restart/part/; as it ends, each is joined: the stopped
run's rows up to the checkpoint's step, then the resumed run's after it (rows the stopped run
wrote after its checkpoint are dropped: the resumed run wrote them again). The deck runs it
twice, through LIGGGHTS's shell on process 0:

    resume_tables.py OUT --from STEP --clock TIME DT
        as a resume from the checkpoint of step STEP starts: first joins the part/ of an
        earlier resume that was itself stopped, then moves the tables into a new part/ and
        writes part/clock.txt (below)
    resume_tables.py OUT
        as a resumed run ends: joins part/ and the run's tables, removes part/

read_restart keeps the step, not the simulated time, which LIGGGHTS sums run by run (a run's
steps times dt) and fix abrasive/wear times the loads' impacts by: the resumed run's time must
be the stopped run's TIME at its checkpoint, to the last bit. A reset_timestep adds (its step -
the last one) * dt to the time, so part/clock.txt gives two: to STEP - 1 at the run's DT, then
to STEP at the time step that ends exactly on TIME (the difference of two close doubles is
exact).

A table is its header lines (#), then a row per output step (the step first), or with
``mode vector`` (forces.txt) a line "STEP ROWS" followed by ROWS rows.
"""

import shutil
import sys
from pathlib import Path

#: the file in part/ that holds the step the resume started from
FROM = "from_step"
#: the first line of a fix ave/time file
AVE_TIME = "# Time-averaged data for fix "


def blocks(lines):
    """A table's header lines and its blocks [(step, lines)]: a row each, or for a vector
    table (its second header line "# TimeStep Number-of-rows") a step line and its rows; a
    block the stop cut short is dropped."""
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
        if len(chunk) == n and chunk[-1].endswith("\n"):
            out.append((int(words[0]), chunk))
        i += n
    return head, out


def tables(folder: Path):
    """The fix ave/time files of a folder."""
    found = []
    for path in sorted(folder.glob("*.txt")):
        with open(path) as f:
            if f.readline().startswith(AVE_TIME):
                found.append(path)
    return found


def join(out: Path) -> None:
    """The stopped run's tables in OUT/restart/part/ joined with the resumed run's in OUT;
    part/ removed. Nothing to do without a part/."""
    part = out / "restart" / "part"
    if not (part / FROM).is_file():
        return
    step = int((part / FROM).read_text().split()[0])
    for stopped in tables(part):
        resumed = out / stopped.name
        head, before = blocks(stopped.read_text().splitlines(True))
        new_head, after = blocks(resumed.read_text().splitlines(True)) if resumed.is_file() \
            else ([], [])
        text = "".join(head or new_head)
        text += "".join("".join(b) for s, b in before if s <= step)
        text += "".join("".join(b) for s, b in after if s > step)
        tmp = resumed.with_name(resumed.name + ".tmp")
        tmp.write_text(text)
        tmp.replace(resumed)
    shutil.rmtree(part)


def clock(step: int, time: float, dt: float) -> str:
    """part/clock.txt: the step before STEP and the time step that takes the simulated time
    from (STEP - 1) * DT to TIME exactly, as LIGGGHTS sums it (a file-style variable's lines)."""
    before = (step - 1) * dt
    last = time - before
    if step < 2 or not last > 0.0 or before + last != time:
        raise ValueError(f"no clock to step {step} at {time!r} s with dt {dt!r} s")
    return ("# the step before the checkpoint's, the time step from there to its time (s)\n"
            f"{step - 1}\n{last!r}\n")


def start(out: Path, step: int, time: float, dt: float) -> None:
    """A resume from the checkpoint of ``step`` starts: the tables so far into part/."""
    join(out)
    lines = clock(step, time, dt)
    part = out / "restart" / "part"
    part.mkdir(parents=True)
    for table in tables(out):
        table.replace(part / table.name)
    (part / "clock.txt").write_text(lines)
    (part / FROM).write_text(f"{step}\n")


def main(argv):
    if len(argv) not in (1, 6) or (len(argv) == 6 and (argv[1], argv[3]) != ("--from", "--clock")):
        print("ERROR: decks/lib/resume_tables.py: usage: resume_tables.py OUT [--from STEP "
              "--clock TIME DT]", file=sys.stderr)
        return 2
    out = Path(argv[0])
    try:
        if len(argv) == 6:
            start(out, int(float(argv[2])), float(argv[4]), float(argv[5]))
        else:
            join(out)
    except (OSError, ValueError) as exc:
        print(f"ERROR: decks/lib/resume_tables.py: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
