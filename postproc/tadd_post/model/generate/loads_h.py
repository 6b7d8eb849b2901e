"""fix_abrasion/loads_layout.h: the layout of the wear fix's loads, from the model's [loads],
for the C++ (contact_loads.h includes it)."""

from __future__ import annotations

import textwrap
from typing import List

from .. import Model
from .text import HEADER, WIDTH


def _enum(entries, start: int = 0, tail: str = "") -> List[str]:
    items = [f"{c['enum']} = {start + k}" for k, c in enumerate(entries)]
    if tail:
        items.append(f"{tail} = {start + len(entries)}")
    return items


def _cpp_enum(items: List[str], indent: str = "  ") -> List[str]:
    lines, line = [], indent + "enum { "
    for k, item in enumerate(items):
        word = item + (", " if k < len(items) - 1 else " };")
        if len(line) + len(word) > WIDTH + 5 and line.strip() != "enum {":
            lines.append(line.rstrip())
            line = indent + "       "
        line += word
    return lines + [line]


def loads_layout_h(model: Model) -> str:
    """fix_abrasion/loads_layout.h: the loads' layout for the C++ (contact_loads.h)."""
    lay = model.loads
    lines = ["/* -*- c++ -*- " + "-" * 58, "   fix_abrasion/loads_layout.h: "
             + "\n   ".join(textwrap.wrap(HEADER + ".", WIDTH - 35)),
             "   The layout of fix abrasive/wear's loads, the same for tadd_post.readers.loads.",
             "-" * 73 + " */", "", "#ifndef LMP_LOADS_LAYOUT_H", "#define LMP_LOADS_LAYOUT_H", "",
             "namespace LAMMPS_NS {", "", "struct LoadsLayout {",
             "  // a grain's loads, columns of the per-grain state from the wear fix's first loads column:"]
    lines += [f"  //   {c['enum']}: {c['meaning']}" for c in lay.grain_columns]
    lines += _cpp_enum(_enum(lay.grain_columns, tail="NOUT"))
    lines += ["  // the global array: per cup NBINS rows, log-spaced bins; the leading columns, then per",
              "  // kind of contact a block of NQ_BLOCK quantities, then after all the kinds' blocks per",
              "  // kind the quantities from NQ_BLOCK to NQ:"]
    lines += [f"  //   {c['enum']}: {c['meaning']}" for c in lay.array_fixed + lay.block + lay.after_blocks]
    items = [f"NBINS = {lay.bins}"] + _enum(lay.array_fixed, tail="A_FIXED") + \
        _enum(lay.block, tail="NQ_BLOCK") + _enum(lay.after_blocks, start=len(lay.block), tail="NQ")
    lines += _cpp_enum(items)
    lines += ["};", "", "namespace LoadBins {",
              "// the bins, fixed so that runs and processes add up bin by bin",
              f"const double BINS_PER_DECADE = {float(lay.bins_per_decade)!r};",
              f"const double FORCE_LOW = {lay.low['force']!r};    // N",
              f"const double ENERGY_LOW = {lay.low['energy']!r};  // J", "}", "", "}", "", "#endif"]
    return "\n".join(lines) + "\n"
