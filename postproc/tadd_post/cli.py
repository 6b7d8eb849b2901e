"""``tadd-post``: the command-line tool. Each subcommand lives in ``tadd_post.commands.<name>``
with its own ``get_parser()`` and ``main(argv)``; this module only dispatches."""

from __future__ import annotations

import argparse
import importlib
from typing import Optional, Sequence

from . import __version__
from .commands import SUBCOMMANDS


def _module(name: str):
    return importlib.import_module(f"tadd_post.commands.{name}")


def get_parser() -> argparse.ArgumentParser:
    lines = [f"  {name:12s} {summary}" for name, summary in SUBCOMMANDS.items()]
    p = argparse.ArgumentParser(
        prog="tadd-post",
        description="Post-processing of LIGGGHTS TADD dehulling runs (sorghum, millet).",
        epilog="subcommands:\n" + "\n".join(lines) + "\n\n'tadd-post SUBCOMMAND --help' for its "
               "options.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"tadd-post {__version__}")
    p.add_argument("command", choices=list(SUBCOMMANDS), metavar="SUBCOMMAND")
    p.add_argument("args", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = get_parser().parse_args(argv)
    return _module(args.command).main(args.args)


if __name__ == "__main__":
    raise SystemExit(main())
