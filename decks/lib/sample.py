#!/usr/bin/env python3
"""The grains of one cup, generated once for any number of processes.

LIGGGHTS's fix insert/pack places grains per subdomain, so one seed gave a different sample at
np 1 and np 2. This script places them instead (random sequential addition, like insert/pack:
uniform trial centres, kept when the grain lies inside the insertion cylinder and touches no
grain placed before), from a stream of Python's Mersenne Twister keyed by the cup's seed, and
writes LIGGGHTS commands that create them as single atoms: the same grains, positions and
radii whatever the decomposition. decks/in.tadd runs it for a cup's first wave and
decks/in.tadd for the later waves of a large sample (then with the grains already in
the cup, read from a write_dump file). Standard library only: the deck runs it with the
system's python3.

  sample.py OUT --cup K --n N --type T --density RHO --radius R [--spread CV] --seed S
            --centre CX CY --radial RINS --z ZLO ZHI [--wave W] [--first-id ID] [--existing DUMP]
"""
import argparse
import math
import os
import random
import sys

#: -var size_spread 1: three sizes of the same mean mass and spread, by number 1/6, 2/3, 1/6 at
#: mass factors 1 -+ sqrt(3) cv (the three-point Gauss-Hermite rule of a normal spread), as
#: decks/in.tadd describes
SPREAD_FRACTIONS = (1 / 6, 2 / 3, 1 / 6)
#: trial centres for one grain before the wave stops (like insert/pack, which places what it can
#: and leaves the rest to the deck's next wave, decks/in.tadd)
TRIES_PER_GRAIN = 2000


class SampleError(Exception):
    """A cup's grains cannot be generated as asked."""


def size_classes(radius, spread):
    """[(radius, number fraction)] of a cup's grains: one size, or three of the same mean mass."""
    if spread <= 0:
        return [(radius, 1.0)]
    factors = (1 - math.sqrt(3) * spread, 1.0, 1 + math.sqrt(3) * spread)
    return [(radius * f ** (1 / 3), w) for f, w in zip(factors, SPREAD_FRACTIONS)]


def read_existing(path, cx, cy, reach):
    """The grains of a write_dump file (id x y z radius) within `reach` of the cup's axis, and
    the largest atom ID of the file (new grains are numbered after it)."""
    grains, largest = [], 0
    with open(path) as f:
        lines = f.read().splitlines()
    try:
        start = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
    except StopIteration:
        raise SampleError(f"{path}: no ITEM: ATOMS section (write_dump ... id x y z radius)")
    for line in lines[start:]:
        tag, x, y, z, r = line.split()[:5]
        largest = max(largest, int(tag))
        x, y, z, r = float(x), float(y), float(z), float(r)
        if math.hypot(x - cx, y - cy) <= reach:
            grains.append((x, y, z, r))
    return grains, largest


def place(n, classes, seed, centre, radial, zrange, existing=()):
    """Up to n grains [(x, y, z, r)] placed in the cylinder (axis at `centre`, radius `radial`, from
    zrange[0] to zrange[1]), each wholly inside it and touching neither the `existing` grains
    nor each other. Sizes are drawn by number fraction, then positions, from one stream."""
    rng = random.Random(seed)
    cx, cy = centre
    zlo, zhi = zrange
    rmax = max(r for r, _ in classes)
    for r, _ in classes:
        if radial - r <= 0 or zhi - zlo <= 2 * r:
            raise SampleError(f"a grain of radius {r:.6g} m does not fit the insertion cylinder "
                              f"(radius {radial:.6g} m, height {zhi - zlo:.6g} m)")
    cell = 2 * rmax
    grid = {}

    def key(x, y, z):
        return (math.floor(x / cell), math.floor(y / cell), math.floor(z / cell))

    def add(g):
        grid.setdefault(key(*g[:3]), []).append(g)

    def free(x, y, z, r):
        i, j, k = key(x, y, z)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                for dk in (-1, 0, 1):
                    for (ox, oy, oz, orad) in grid.get((i + di, j + dj, k + dk), ()):
                        if (x - ox) ** 2 + (y - oy) ** 2 + (z - oz) ** 2 < (r + orad) ** 2:
                            return False
        return True

    for g in existing:
        if g[3] > rmax:  # a larger grain reaches beyond one cell: widen the cells
            cell = 2 * g[3]
    for g in existing:
        add(g)
    radii = [r for r, _ in classes]
    weights = [w for _, w in classes]
    placed = []
    for _ in range(n):
        r = rng.choices(radii, weights)[0] if len(radii) > 1 else radii[0]
        for _try in range(TRIES_PER_GRAIN):
            # uniform in the disc of the allowed centres, then in height
            rho = (radial - r) * math.sqrt(rng.random())
            phi = 2 * math.pi * rng.random()
            x, y = cx + rho * math.cos(phi), cy + rho * math.sin(phi)
            z = zlo + r + (zhi - zlo - 2 * r) * rng.random()
            if free(x, y, z, r):
                g = (x, y, z, r)
                add(g)
                placed.append(g)
                break
        else:
            break  # the cylinder is full: the deck's next wave places the rest after a fall
    return placed


def commands(placed, cup, grain_type, density, first_id, seed):
    """LIGGGHTS commands that create the grains (exact: each number as Python's repr, which
    reads back to the same double; numbered from first_id by size, so that each
    size is one block of IDs for set), put them in the group cupK and give them their size and
    density."""
    placed = sorted(placed, key=lambda g: g[3])  # stable: equal sizes keep their draw order
    lines = [f"# cup {cup}: {len(placed)} grains of type {grain_type} placed by decks/lib/sample.py "
             f"(seed {seed}); IDs {first_id} to {first_id + len(placed) - 1}"]
    lines += [f"create_atoms {grain_type} single {x!r} {y!r} {z!r} units box"
              for x, y, z, _ in placed]
    if placed:
        lines.append(f"group cup{cup} id {first_id}:{first_id + len(placed) - 1}")
    i = 0
    while i < len(placed):
        j = i
        while j < len(placed) and placed[j][3] == placed[i][3]:
            j += 1
        lines.append(f"set atom {first_id + i}*{first_id + j - 1} diameter {2 * placed[i][3]!r} "
                     f"density {density!r}")
        i = j
    return "\n".join(lines) + "\n"


def get_parser():
    p = argparse.ArgumentParser(prog="sample.py", description=__doc__.split("\n\n")[0])
    p.add_argument("out", help="the LIGGGHTS commands to write (replaced atomically)")
    p.add_argument("--cup", type=int, required=True)
    p.add_argument("--n", type=int, required=True, help="grains to place")
    p.add_argument("--type", type=int, required=True, help="the grain's atom type")
    p.add_argument("--density", type=float, required=True, help="kg/m3")
    p.add_argument("--radius", type=float, required=True, help="the preset's radius, m")
    p.add_argument("--spread", type=float, default=0.0, help="kernel mass cv (0: one size)")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--centre", type=float, nargs=2, required=True, metavar=("CX", "CY"))
    p.add_argument("--radial", type=float, required=True, help="insertion cylinder radius, m")
    p.add_argument("--z", type=float, nargs=2, required=True, metavar=("ZLO", "ZHI"))
    p.add_argument("--wave", type=int, default=1, help="the generation wave (1 = the first)")
    p.add_argument("--first-id", type=int, default=0,
                   help="the ID of the first new grain (0: after --existing's largest)")
    p.add_argument("--existing", default="none",
                   help="write_dump file (id x y z radius) of the grains already in the mill")
    return p


def main(argv=None):
    args = get_parser().parse_args(argv)
    try:
        if args.n < 0:
            raise SampleError(f"--n {args.n}: a count of grains must be >= 0")
        classes = size_classes(args.radius, args.spread)
        existing, largest = [], 0
        if args.existing != "none":
            reach = args.radial + 2 * max(r for r, _ in classes)
            existing, largest = read_existing(args.existing, *args.centre, reach)
        first_id = args.first_id if args.first_id > 0 else largest + 1
        # the first wave's stream is the cup's seed; each later wave has its own
        stream = args.seed if args.wave == 1 else f"{args.seed}/{args.wave}"
        placed = place(args.n, classes, stream, tuple(args.centre), args.radial,
                       tuple(args.z), existing)
        text = commands(placed, args.cup, args.type, args.density, first_id, args.seed)
        if len(placed) < args.n:
            print(f"decks/lib/sample.py, cup {args.cup}, wave {args.wave}: {len(placed)} of "
                  f"{args.n} grains found room; the next wave places the rest")
    except (SampleError, OSError, ValueError) as e:
        print(f"ERROR: decks/lib/sample.py, cup {args.cup}: {e}", file=sys.stderr)
        return 2
    tmp = args.out + ".part"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
