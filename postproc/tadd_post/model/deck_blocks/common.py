"""The flat deck's small writers shared by its stages: a stage's heading, quoting, the
per-type and per-pair material lists, the walls' motion.
Written out by :mod:`tadd_post.model.flat`."""

from __future__ import annotations

from typing import List

from .. import Model
from ..generate.text import WIDTH, _comment


#: MINSTD's modulus, 2^31 - 1: the kernels' random stream (kernel_draw)
M = 2147483647


def _block(title: str, why: str = "") -> List[str]:
    head = f"# ---- {title} "
    lines = ["", head + "-" * max(4, WIDTH - len(head))]
    return lines + (_comment(why) if why else [])


def _cups_default(model: Model, n: int) -> List[str]:
    first, second = model.cup_grains
    return [first if k <= n / 2 else second for k in range(1, n + 1)]


def _q(text: str) -> str:
    """A command put inside an ``if``: its double quotes become single ones."""
    return text.replace('"', "'")


def _pair_matrix(n: int, fix: str, prop: str, gg: str, gd: str, gw: str, other: str,
                 walls: str) -> List[str]:
    """The matrix of a pair property: the disk's row, each cup's, then the walls'."""
    cups = range(1, n + 1)
    rows = [" ".join([walls] + [gd.format(j) for j in cups] + [walls])]
    for i in cups:
        rows.append(" ".join([gd.format(i)] + [gg.format(i) if i == j else other for j in cups]
                             + [gw.format(i)]))
    rows.append(" ".join([walls] + [gw.format(j) for j in cups] + [walls]))
    return ([f"fix {fix} all property/global {prop} peratomtypepair {n + 2} &"]
            + [f"  {r} &" for r in rows[:-1]] + [f"  {rows[-1]}"])


def _per_type(n: int, fix: str, prop: str, grain: str, walls: str) -> str:
    values = [walls] + [grain.format(k) for k in range(1, n + 1)] + [walls]
    return f"fix {fix} all property/global {prop} peratomtype {' '.join(values)}"


def _walls(omega: str) -> List[str]:
    return [f"fix disk  all mesh/surface file ${{mesh_dir}}/${{disk_mesh}} type ${{type_disk}} "
            f"surface_ang_vel origin 0 0 0 axis 0 0 1 omega {omega}",
            "fix walls all wall/gran model hertz tangential history rolling_friction "
            "${rolling_model} mesh n_meshes ${n_wall_meshes} meshes ${wall_meshes} "
            "store_force_contact_stress ${store_contacts}"]
