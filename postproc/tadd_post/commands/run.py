"""tadd-post run [-var NAME VALUE ...] [NAME=VALUE ...]: one run of decks/in.tadd, from the
check of its options to its report.

The options are checked first, names against the deck's options (docs/options.md; a misspelled
name is an error, not a silently used default) and values by the deck's own checks. The run goes to a
fresh folder runs/NAME-DATE-TIME (or --out DIR; a folder holding a run is refused unless
--overwrite), through the same mpirun command as sweeps and bench. A progress bar follows the
four stages (generation, consolidation, spin-up, dehulling) with the simulated time done, the %
removed so far, the wall time and an estimate of the time left. Then RUN_DIR/report.md is
written. Run it from anywhere: the deck runs in the source tree, the output goes where asked.

--resume RUN goes on with a stopped run from its newest checkpoint (a run writes them with
checkpoint_every=S, seconds of retention), with the options it was run with (RUN/deck/in.tadd
has them as its defaults), and ends with the tables the run would have had unstopped."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import deck, frontend
from . import report as report_command
from ._common import add_experiments_option, command_main


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tadd-post run", description=__doc__)
    p.add_argument("assignments", nargs="*", metavar="NAME=VALUE",
                   help="an option of decks/in.tadd, e.g. retention=30 cup4=empty")
    p.add_argument("-var", "--var", nargs=2, action="append", default=[],
                   metavar=("NAME", "VALUE"), dest="pairs",
                   help="an option of decks/in.tadd, as LIGGGHTS takes it (repeatable)")
    p.add_argument("--np", type=int, default=1, metavar="N",
                   help="MPI processes (default 1; 2 is 1.9x as fast on two cores)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--out", metavar="DIR", type=Path,
                       help="output folder (default: a fresh runs/NAME-DATE-TIME)")
    where.add_argument("--name", default="tadd",
                       help="name of the fresh output folder runs/NAME-DATE-TIME (default tadd)")
    where.add_argument("--resume", metavar="RUN", type=Path,
                       help="resume the stopped run in RUN from its newest checkpoint, with its "
                            "own options (it was run with checkpoint_every=S)")
    p.add_argument("--runs-dir", metavar="DIR", type=Path, default=Path("runs"),
                   help="folder of the fresh output folders (default runs)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the run in --out DIR (its outputs are deleted first)")
    p.add_argument("--mpirun", metavar="CMD",
                   help="launcher prefix instead of mpirun, e.g. 'srun -n {np}'")
    p.add_argument("--deck", metavar="PATH", type=Path, default=deck.DECK,
                   help="the deck (default decks/in.tadd of the source tree)")
    p.add_argument("--no-report", action="store_true", help="do not write the report")
    add_experiments_option(p)
    p.add_argument("--dry-run", action="store_true",
                   help="check the options, print the command, run nothing")
    p.add_argument("--list", action="store_true",
                   help="list the deck's options with their defaults and meanings, run nothing")
    return p


def _body(args: argparse.Namespace) -> int:
    if args.list:
        for opt in deck.options(args.deck).values():
            print(f"{opt.name:18s} {opt.default:14s} {opt.doc}")
        return 0
    variables = frontend.parse_assignments(args.pairs, args.assignments)
    if args.resume is not None:
        if variables or args.overwrite or args.dry_run:
            given = " ".join([f"{k}={v}" for k, v in variables.items()]
                             + ["--overwrite"] * args.overwrite + ["--dry-run"] * args.dry_run)
            raise frontend.ResumeError(f"--resume {args.resume} goes on with the run's own "
                                       f"options (its deck/in.tadd); it takes no {given}")
        rc, out = frontend.resume(args.resume, np=args.np, mpirun=args.mpirun)
    else:
        rc, out = frontend.run(variables, out=args.out, name=args.name, runs_dir=args.runs_dir,
                               np=args.np, mpirun=args.mpirun, overwrite=args.overwrite,
                               deck_path=args.deck, dry_run=args.dry_run)
    if rc != 0 or args.dry_run or args.no_report:
        return rc
    return report_command.main([str(out)] + (["--experiments", args.experiments]
                                             if args.experiments else []))


main = command_main(get_parser, _body)


if __name__ == "__main__":
    raise SystemExit(main())
