"""Pieces shared by the subcommands."""

from __future__ import annotations

import argparse
import sys
from typing import Callable, Optional, Sequence

import pandas as pd

from ..errors import TaddPostError


def add_experiments_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--experiments", metavar="PATH", default=None,
                   help="experiment data: a folder holding tadd_removal.csv (and optionally "
                        "table3_fits.csv, seed_coat.csv) or one removal CSV; default: the "
                        "paper's data in data/experiments (or $TADD_EXPERIMENTS_DIR)")


def run_main(body: Callable[[argparse.Namespace], int], parser: argparse.ArgumentParser,
             argv: Optional[Sequence[str]]) -> int:
    """Parse, run, and turn a tadd_post error into one line on stderr and exit status 1."""
    args = parser.parse_args(argv)
    try:
        return body(args)
    except TaddPostError as exc:
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return 1


def print_table(df: pd.DataFrame, csv_path: Optional[str] = None) -> None:
    if csv_path:
        df.to_csv(csv_path, index=False)
        print(f"wrote {csv_path}")
    else:
        with pd.option_context("display.max_rows", 500, "display.max_columns", 50,
                               "display.width", 200):
            print(df.to_string(index=False))
