"""The deck's include files and the docs, written from the model (:mod:`tadd_post.model`).

:func:`files` returns every generated file's path (relative to the repository) and text;
:func:`write` writes them, :func:`stale` lists those whose committed text differs.

The deck itself, ``decks/in.tadd``, is :mod:`tadd_post.model.flat`'s. One module per concern:
:mod:`.options` (the speed presets and the options' text), :mod:`.checks` (the options'
checks), :mod:`.cups` (the cup count and the cup-angle rule for make meshes), :mod:`.outputs`
(the tables' columns, the mill's manifest.txt, the run folder's cleanup), :mod:`.grains` (the grain
presets), :mod:`.docs` (docs/options.md), :mod:`.decks` (the other decks) and :mod:`.loads_h`
(the C++ header of the loads' layout); :mod:`.text` holds what they share.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List

from .. import Model
from ... import seeds
from .checks import checks_in
from .cups import cup_angle_geo, cup_angle_mk, limits_mk
from .decks import (deck_checks_in, deck_columns_in, deck_files, deck_options_in,
                    deck_out_clean_in, deck_run_info_in)
from .docs import options_md
from .grains import grain_defaults_in, grain_table, grains_readme, preset_checks_in
from .loads_h import loads_layout_h
from .options import speed_presets
from .outputs import manifest_grain_rows, manifest_txt, out_clean_in, out_refuse_in
from .text import HEADER, TABLE_BEGIN, TABLE_END, WIDTH, ModelError

#: what ``tadd_post.model.generate`` offers: the writers of each file, and files/write/stale
__all__ = ["HEADER", "TABLE_BEGIN", "TABLE_END", "WIDTH", "ModelError",
           "checks_in", "cup_angle_geo", "cup_angle_mk", "deck_checks_in", "deck_columns_in",
           "deck_files", "deck_options_in", "deck_out_clean_in", "deck_run_info_in",
           "grain_defaults_in", "grain_table", "grains_readme", "limits_mk",
           "loads_layout_h", "manifest_grain_rows", "manifest_txt",
           "options_md", "out_clean_in", "out_refuse_in", "preset_checks_in", "speed_presets",
           "files", "write", "stale"]


def files(model: Model, root: Path, deck: str = "decks", docs: str = "docs") -> Dict[str, str]:
    """Every generated file: its path relative to ``root`` and its text. The grains README
    is read from ``root`` (only its table is generated)."""
    from .. import flat
    lib = f"{deck}/lib"
    out = {f"{deck}/in.tadd": flat.deck(model, model.n_cups),
           f"{deck}/manifest.txt": manifest_txt(model, model.n_cups),
           f"{lib}/seeds.in": seeds.seeds_in(model.max_cups),
           f"{lib}/checks.in": checks_in(model),
           f"{lib}/grain_defaults.in": grain_defaults_in(model),
           f"{lib}/preset_checks.in": preset_checks_in(model),
           f"{docs}/options.md": options_md(model),
           "meshes/limits.mk": limits_mk(model),
           "meshes/cup_angle.mk": cup_angle_mk(model),
           "meshes/cup_angle.geo": cup_angle_geo(model),
           "fix_abrasion/loads_layout.h": loads_layout_h(model)}
    for d in model.decks.values():
        out.update(deck_files(d, deck))
    readme = f"{deck}/grains/README.md"
    path = Path(root) / readme
    if path.is_file():
        out[readme] = grains_readme(model, path.read_text(), readme)
    return out


def write(model: Model, root: Path, **kw) -> List[str]:
    """Write the generated files under ``root``; returns those that changed."""
    changed = []
    for rel, text in files(model, root, **kw).items():
        path = Path(root) / rel
        if not path.is_file() or path.read_text() != text:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            changed.append(rel)
    return changed


def stale(model: Model, root: Path, **kw) -> List[str]:
    """The generated files whose text under ``root`` differs from the model's."""
    return [rel for rel, text in files(model, root, **kw).items()
            if not (Path(root) / rel).is_file() or (Path(root) / rel).read_text() != text]
