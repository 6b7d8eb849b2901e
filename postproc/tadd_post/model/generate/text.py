"""The pieces every generated file shares: the header that says it is generated, the wrapped
comments, the error of a model the deck cannot say."""

from __future__ import annotations

import textwrap
from typing import List

from ...errors import TaddPostError


HEADER = ("generated from postproc/tadd_post/model/experiment.toml by python -m tadd_post.model "
          "(make model); do not edit")
#: the markers around the generated table of decks/grains/README.md
TABLE_BEGIN = "<!-- grain keys: " + HEADER + " -->"
TABLE_END = "<!-- end of grain keys -->"
WIDTH = 95


class ModelError(TaddPostError):
    """The model cannot be turned into deck files (e.g. a check the deck cannot say)."""


def _comment(text: str, indent: str = "# ") -> List[str]:
    return textwrap.wrap(text, WIDTH, initial_indent=indent, subsequent_indent=indent,
                         break_on_hyphens=False, break_long_words=False) or [indent.rstrip()]


def _head(what: str) -> List[str]:
    return [f"# {HEADER}.", *_comment(what)]


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _or(words) -> str:
    words = list(words)
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]
