"""``forces.txt``: fix abrasive/wear's histograms of the loads (its doc page, "the loads"),
written by ``fix ave/time mode vector``: one block a output interval, of 48 rows per cup (the
groups of the fix's keyword ``cup_groups``; in the TADD deck cup1 ... cupN, so the block's cup number
is the mill's), one row per log-spaced bin."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .. import model as _model
from ..errors import FileFormatError, MissingFileError

#: the layout of the fix's loads, read when used from the model's [loads] (the fix's C++ takes
#: the same declaration, fix_abrasion/loads_layout.h): LOAD_BINS bins per cup, LOAD_BINS_PER_DECADE
#: bins a decade, LOAD_LOW the first bins' lower edges (N, J), LOAD_FIXED the leading columns of a
#: row after the row number (the cup, the bin's lower edges), LOAD_QUANTITIES the quantities of
#: each kind of contact in the order of the fix's columns (contact samples by simulated force,
#: true-stiffness force and normal energy, the frictional work by simulated force, and the
#: loadings, once each at their peak, by true-stiffness force and normal energy),
#: LOAD_TANGENTIAL the column per kind after every kind's block when the file has them (the
#: loadings by the tangential energy of their impact), LOAD_ENERGY_QUANTITIES those binned by
#: energy (the others by force)
VALUES = {
    "LOAD_BINS": lambda m: m.loads.bins,
    "LOAD_BINS_PER_DECADE": lambda m: m.loads.bins_per_decade,
    "LOAD_LOW": lambda m: dict(m.loads.low),
    "LOAD_FIXED": lambda m: len(m.loads.array_fixed),
    "LOAD_QUANTITIES": lambda m: m.loads.quantities,
    "LOAD_TANGENTIAL": lambda m: m.loads.after_blocks[0]["quantity"],
    "LOAD_ENERGY_QUANTITIES": lambda m: m.loads.energy_quantities,
}
__getattr__ = _model.module_values(__name__, VALUES)

#: the kinds: the walls' meshes in the deck's order (decks/in.tadd), then grain-grain
LOAD_KINDS = {2: ("disk", "cup walls", "grain-grain"),
              3: ("disk", "cup walls", "cover plate", "grain-grain")}


def _blocks(path: Path, lines):
    """(step, rows) of each block: the header 'TimeStep rows', then that many rows of numbers."""
    LOAD_BINS = _model.default().loads.bins
    blocks, k = [], 0
    while k < len(lines):
        line = lines[k].strip()
        k += 1
        if not line or line.startswith("#"):
            continue
        head = line.split()
        if len(head) != 2:
            raise FileFormatError(path, f"expected a block header 'TimeStep rows', got {line!r}", line=k)
        step, nrows = int(head[0]), int(head[1])
        if nrows <= 0 or nrows % LOAD_BINS or k + nrows > len(lines):
            raise FileFormatError(path, f"block of step {step}: {nrows} rows announced, a multiple of "
                                        f"{LOAD_BINS} bins expected and {len(lines) - k} lines left", line=k)
        try:
            rows = np.array([list(map(float, lines[k + r].split()[1:])) for r in range(nrows)])
        except ValueError:
            raise FileFormatError(path, f"block of step {step}: a row is not numbers", line=k) from None
        k += nrows
        blocks.append((step, rows))
    if not blocks:
        raise FileFormatError(path, "no block of loads")
    return blocks


def read_loads(path, kinds=None) -> pd.DataFrame:
    """``forces.txt``, tidy: ``step cup kind quantity bin low high value``, one row per block,
    cup, kind, quantity and bin. ``quantity`` is one of :data:`LOAD_QUANTITIES`: ``force_n``,
    ``force_true_n`` and ``energy_j`` count contact samples (a contact counts once per update
    of the fix it lasts) whose simulated normal force, true-stiffness impact force or normal
    energy is in the bin; ``friction_work_j`` is the frictional work (J) of sliding contacts by
    their simulated normal force; ``loading_force_true_n`` and ``loading_energy_j`` count
    loadings (a contact pressing over consecutive updates, once, at its peak) by their peak;
    ``loading_tangential_energy_j`` counts loadings by 1/2 m* v_t^2 at their impact's first sample.
    ``low``/``high`` are the bin's edges in N (J for the energies). Counts and work are since
    the fix was defined (the spin-up, in the TADD deck).

    ``kinds`` names the kinds of contact in the fix's order (its wall meshes, then grain-grain)
    for a deck other than the TADD's (the dehuller's slice: its six meshes, then grain-grain);
    by default the TADD's, told apart by the number of columns (:data:`LOAD_KINDS`)."""
    path = Path(path)
    if not path.exists():
        raise MissingFileError(path)
    m = _model.default()
    LOAD_BINS, LOAD_BINS_PER_DECADE, LOAD_LOW, LOAD_FIXED, LOAD_QUANTITIES, LOAD_TANGENTIAL, \
        LOAD_ENERGY_QUANTITIES = (VALUES[k](m) for k in (
            "LOAD_BINS", "LOAD_BINS_PER_DECADE", "LOAD_LOW", "LOAD_FIXED", "LOAD_QUANTITIES",
            "LOAD_TANGENTIAL", "LOAD_ENERGY_QUANTITIES"))
    blocks = _blocks(path, path.read_text().splitlines())
    nrows, ncols = blocks[0][1].shape
    # per kind a block of the quantities, and optionally one column more a kind after the blocks
    choices = dict(LOAD_KINDS) if kinds is None else {len(kinds) - 1: tuple(kinds)}
    layouts = {LOAD_FIXED + w * (m + 1): (m, w > len(LOAD_QUANTITIES))
               for m in choices for w in (len(LOAD_QUANTITIES), len(LOAD_QUANTITIES) + 1)}
    if ncols not in layouts:
        meshes = " or ".join(str(m) for m in choices)
        raise FileFormatError(path, f"{ncols} columns: expected the cup, the 2 bin edges and "
                                    f"{len(LOAD_QUANTITIES)} per kind of contact (and optionally one "
                                    f"more a kind) for {meshes} meshes")
    n_meshes, tangential = layouts[ncols]
    kinds = choices[n_meshes]
    n_cups = nrows // LOAD_BINS
    bins = np.arange(LOAD_BINS)
    edges = {q: LOAD_LOW[q] * 10.0 ** (bins / LOAD_BINS_PER_DECADE) for q in LOAD_LOW}
    # the edges exactly (the file prints 6 digits), checked against the file's; the cups 1..C
    first = blocks[0][1]
    for column, q in ((1, "force"), (2, "energy")):
        if not np.allclose(first[:, column], np.tile(edges[q], n_cups), rtol=1e-5, atol=0):
            raise FileFormatError(path, f"column {column + 2} is not the bins' lower edges of {q} "
                                        f"from {LOAD_LOW[q]:g}, {LOAD_BINS_PER_DECADE} a decade")
    if not np.array_equal(first[:, 0], np.repeat(np.arange(1, n_cups + 1), LOAD_BINS)):
        raise FileFormatError(path, "column 2 is not the cups 1, 2, ... of 48 rows each")
    width = 10.0 ** (1.0 / LOAD_BINS_PER_DECADE)
    frames = []
    for step, rows in blocks:
        if rows.shape != first.shape:
            raise FileFormatError(path, f"block of step {step}: {rows.shape} rows x columns, the "
                                        f"first block has {first.shape}")
        for c in range(n_cups):
            cup_rows = rows[c * LOAD_BINS:(c + 1) * LOAD_BINS]
            for ki, kind in enumerate(kinds):
                columns = [(q, LOAD_FIXED + ki * len(LOAD_QUANTITIES) + qi) for qi, q in enumerate(LOAD_QUANTITIES)]
                if tangential:
                    columns.append((LOAD_TANGENTIAL, LOAD_FIXED + len(kinds) * len(LOAD_QUANTITIES) + ki))
                for quantity, column in columns:
                    low = edges["energy" if quantity in LOAD_ENERGY_QUANTITIES else "force"]
                    frames.append(pd.DataFrame({
                        "step": step, "cup": c + 1, "kind": kind, "quantity": quantity,
                        "bin": bins, "low": low, "high": low * width, "value": cup_rows[:, column]}))
    return pd.concat(frames, ignore_index=True)
