"""The flat deck of a mill: ``decks/in.tadd`` (the default mill's) and ``MESH_DIR/in.tadd``
(``make meshes N_CUPS=N`` writes the deck of its meshes beside them).

The deck is plain LIGGGHTS, top to bottom one commented block per stage, each cup's block
written out for the mill's cups; what varies between runs stays a ``-var`` (an ``index``
default). At run time it includes only the grain presets (``grains/${cupK}.in``, after the
presets' defaults), the sample's placements (``OUT/deck/sample_cupK.in``, written by
``lib/sample.py``), the calibration, the meshes' ``geometry.in`` and the option checks
(``lib/checks.in``). Its loops are where run-time data decide: the generation waves, the
consolidation until the bed rests, the flow tables' sampling window (a divisor of the output
interval's steps) and the 24 bits of a kernel's ID when a preset spreads the kernels.

One atom type per cup (the disk 1, cup k k+1, the walls and plate n_cups+2): the
material lists are written out for the mill, each cup's values from its grain's preset. A
type's values are its grain's, so the numbers equal those of a deck with one type per grain.

:func:`deck` returns the text; :mod:`tadd_post.model.generate` writes it with the other files.
"""

from __future__ import annotations

from . import Model
# _cup_grain, kernel_values and kernel_draw are imported from here by the deck tests
from .deck_blocks.setup import (_checks, _cup_grain, _grains, _options,  # noqa: F401
                                _out_folder, manifest_file)
from .deck_blocks.mill import (_consolidation, _generation, _mill,  # noqa: F401
                               kernel_draw, kernel_values)
from .deck_blocks.stages import _dehulling, _end
from .generate.text import HEADER, WIDTH


def deck(model: Model, n_cups: int, deck_file: str = "${deck_dir}/in.tadd") -> str:
    """The flat deck of a mill of ``n_cups`` cups; ``deck_file`` is where it lies (the deck
    copies itself from there into each run folder)."""
    here = ("decks/in.tadd" if deck_file.startswith("${deck_dir}") else
            deck_file.replace("${mesh_dir}", "MESH_DIR") + " -var mesh_dir MESH_DIR")
    lines = [
        "# " + "=" * (WIDTH - 2),
        f"# TADD: abrasive dehulling of sorghum and millet in a Tangential Abrasive Dehulling "
        f"Device of {n_cups} cups",
        "# (the experiment of \"Discrete element modelling of the abrasive dehulling process of "
        "sorghum and",
        "# millet\", Tables 1-3). Plain LIGGGHTS, top to bottom one block per stage, each cup's "
        "block",
        "# written out.",
        f"# {HEADER}",
        f"# (postproc/tadd_post/model/flat.py, for the mill of {n_cups} cups).",
        "#",
        "# Run from the repository root (after `make`):",
        f"#   build/liggghts-abrasion -in {here}",
        f"#   mpirun -np 2 build/liggghts-abrasion -in {here} -var retention 30 -var out "
        "runs/r30",
        "# Every option is a -var NAME VALUE (section 0; docs/options.md). Each run folder keeps "
        "the deck",
        "# it ran, OUT/deck/in.tadd: this file with the run's options as its defaults, beside "
        "the files",
        "# it included (lib/run_deck.py), so that",
        "#   build/liggghts-abrasion -in OUT/deck/in.tadd -var out NEW",
        "# reruns it to the same tables at the same np; provenance.txt has the sha256 of each "
        "file.",
        "# A long run: -var checkpoint_every S writes a checkpoint every S s of retention into "
        "OUT/restart/;",
        "#   build/liggghts-abrasion -in OUT/deck/in.tadd -var resume 1",
        "# (tadd-post run --resume OUT) goes on from the newest to the tables of the run not "
        "stopped.",
        "# " + "=" * (WIDTH - 2),
        "",
        "variable deck_dir  index decks",
        f"variable deck_file index {deck_file}"]
    manifest = manifest_file(deck_file)
    lines += _options(model, n_cups)
    lines += _checks(model, n_cups, manifest)
    lines += _grains(model, n_cups)
    lines += _out_folder(model)
    lines += _mill(model, n_cups, manifest)
    lines += _generation(model, n_cups)
    lines += _consolidation()
    lines += _dehulling(model, n_cups)
    lines += _end(model, n_cups)
    return "\n".join(lines) + "\n"


def command_lines(text: str) -> int:
    """The command lines of a deck as LIGGGHTS reads them: non-blank lines that are not
    comments, a command continued with ``&`` counted once."""
    count, continued = 0, False
    for line in text.splitlines():
        stripped = line.strip()
        if not continued and (not stripped or stripped.startswith("#")):
            continue
        count += not continued
        # LIGGGHTS joins a line whose last printable character is & with the next one
        continued = stripped.endswith("&")
    return count
