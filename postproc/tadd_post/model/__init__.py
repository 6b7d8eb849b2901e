"""The model of the TADD experiment (``experiment.toml``): the deck's options, the grain
presets' keys, the mill and the files of a run folder, declared once.

:func:`load` reads and checks it into :class:`Model`; :mod:`tadd_post.model.generate` writes the
deck's include files and the docs from it (``python -m tadd_post.model``).

One module per concern: :mod:`.parts` (the model's parts and their accessors), :mod:`.read`
(the reading of experiment.toml and its checks); this one keeps the model tadd-post works with
(:func:`default`, ``TADD_MODEL``) and the module attributes computed from it
(:func:`module_values`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable, Dict

from .parts import Check, Column, Deck, GrainKey, LoadsLayout, Model, Option, Output
from .read import DEFAULT_FROM, MODEL, NAME, OUTPUT_KINDS, PathLike, Rule, load

__all__ = ["Check", "Column", "Deck", "GrainKey", "LoadsLayout", "Model", "Option", "Output",
           "DEFAULT_FROM", "MODEL", "NAME", "OUTPUT_KINDS", "PathLike", "Rule", "load", "ENV",
           "default", "module_values"]


#: the environment variable naming another model (a deck generated from it, e.g. in a test)
ENV = "TADD_MODEL"
_cache: Dict[Path, Model] = {}


def default() -> Model:
    """The model tadd-post works with, read once: the package's, or the file $TADD_MODEL
    names (for a deck generated from a model of one's own)."""
    path = Path(os.environ[ENV]) if os.environ.get(ENV) else MODEL
    if path not in _cache:
        _cache[path] = load(path)
    return _cache[path]


def module_values(module: str, values: Dict[str, Callable[[Model], object]]):
    """A module's ``__getattr__`` (PEP 562) for names whose values are the model's: each is
    computed from :func:`default` when it is used, never when the module is imported, so a
    ``TADD_MODEL`` set after the import counts."""
    def __getattr__(name: str):
        if name in values:
            return values[name](default())
        raise AttributeError(f"module {module!r} has no attribute {name!r}")
    return __getattr__
