"""python -m tadd_post.model: write the deck's include files and the docs from the model
(``make model``); ``--check`` only says which would change (and fails if any would);
``--mill-deck N --output PATH`` writes the flat deck of a mill of N cups and, beside it, the
mill's manifest.txt (``make meshes N_CUPS=N`` writes them beside its meshes)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List, Optional

from . import MODEL, load
from .generate import stale, write
from .. import paths
from ..errors import TaddPostError


def get_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m tadd_post.model", description=__doc__)
    p.add_argument("--model", type=Path, default=MODEL, help="the model (default: the package's "
                                                             "experiment.toml)")
    p.add_argument("--root", type=Path, default=None,
                   help="the repository to write into (default: the one this package is in, "
                        "else the current folder)")
    p.add_argument("--check", action="store_true",
                   help="write nothing; list the files that differ from the model and fail if any")
    p.add_argument("--mill-deck", type=int, metavar="N",
                   help="write only the flat deck of a mill of N cups, to --output, and its "
                        "manifest.txt beside it")
    p.add_argument("--output", type=Path, help="where --mill-deck writes the deck")
    p.add_argument("--deck-file", default="${mesh_dir}/in.tadd",
                   help="where the deck of --mill-deck lies, as the deck names it (default: "
                        "${mesh_dir}/in.tadd, beside its meshes)")
    return p


def _mill_deck(model, args) -> int:
    from . import flat
    from .generate import manifest_txt
    if args.output is None:
        print("python -m tadd_post.model: --mill-deck needs --output PATH", file=sys.stderr)
        return 2
    if not 1 <= args.mill_deck <= model.max_cups:
        print(f"python -m tadd_post.model: --mill-deck {args.mill_deck}: a mill has 1 to "
              f"{model.max_cups} cups", file=sys.stderr)
        return 2
    # the deck finds its manifest beside itself (deck_blocks.setup.manifest_file)
    for path, text in ((args.output, flat.deck(model, args.mill_deck, deck_file=args.deck_file)),
                       (args.output.with_name("manifest.txt"),
                        manifest_txt(model, args.mill_deck))):
        if not path.is_file() or path.read_text() != text:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    args = get_parser().parse_args(argv)
    root = args.root or (paths.SOURCE_ROOT if paths.IN_CHECKOUT else Path.cwd())
    try:
        model = load(args.model)
        if args.mill_deck is not None:
            return _mill_deck(model, args)
        if args.check:
            differ = stale(model, root)
            for rel in differ:
                print(f"{rel}: differs from the model; run make model")
            return 1 if differ else 0
        for rel in write(model, root):
            print(f"wrote {rel}")
    except TaddPostError as exc:
        print(f"python -m tadd_post.model: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
