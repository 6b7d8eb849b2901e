"""Checks of the TADD wall meshes build/meshes/{disk,cups,plate}.stl (``make meshes``).

Expected values are computed from the parameters the meshes were built with:
the DefineConstant defaults of meshes/*.geo, overridden by the -setnumber flags
that meshes/meshes.mk records in build/meshes/<name>.flags.
"""
import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
GEO_DIR = ROOT / "meshes"
MESH_DIR = ROOT / "build" / "meshes"

# Triangle budgets (coarse on purpose: mesh walls dominate LIGGGHTS step time).
CUPS_MAX_TRIANGLES = 6 * 96
DISK_MAX_TRIANGLES = 200
PLATE_MAX_TRIANGLES = 200
# No skinny slivers: smallest triangle angle, all meshes (LIGGGHTS hard limit is ~0.06 deg,
# soft limit 0.5 deg; we want far better than that).
MIN_ANGLE_DEG = 10.0
# Vertices of the polygonal cylinders / rings lie on their circles (relative).
RADIUS_RTOL = 1e-6
# Absolute tolerance for coordinates that are exact in the .geo (metres).
ATOL = 1e-9


# --------------------------------------------------------------------------- helpers
def read_ascii_stl(path):
    """Return (normals (n,3), vertices (n,3,3)) of an ASCII STL file."""
    normals, verts, loop = [], [], []
    with open(path) as fh:
        first = fh.readline()
        assert first.startswith("solid"), f"{path}: not an ASCII STL (first line {first!r})"
        for line in fh:
            tok = line.split()
            if not tok:
                continue
            if tok[0] == "facet":
                assert tok[1] == "normal", line
                normals.append([float(t) for t in tok[2:5]])
                loop = []
            elif tok[0] == "vertex":
                loop.append([float(t) for t in tok[1:4]])
            elif tok[0] == "endfacet":
                assert len(loop) == 3, f"{path}: facet with {len(loop)} vertices"
                verts.append(loop)
    assert len(normals) == len(verts)
    return np.array(normals, float).reshape(-1, 3), np.array(verts, float).reshape(-1, 3, 3)


def geo_defaults(name):
    """The DefineConstant[...] defaults of meshes/<name>.geo as a dict of floats."""
    text = (GEO_DIR / f"{name}.geo").read_text()
    text = re.sub(r"//[^\n]*", "", text)
    block = re.search(r"DefineConstant\s*\[(.*?)\]\s*;", text, re.S)
    assert block, f"{name}.geo has no DefineConstant block"
    num = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
    return {k: float(v) for k, v in re.findall(rf"(\w+)\s*=\s*({num})", block.group(1))}


def mesh_params(name):
    """Parameters an STL was built with: .geo defaults + recorded -setnumber flags (the
    reference meshes, NAME_reference.stl, come from NAME.geo)."""
    p = geo_defaults(name.removesuffix("_reference"))
    flags = MESH_DIR / f"{name}.flags"
    if flags.exists():
        tok = flags.read_text().split()
        for i, t in enumerate(tok):
            if t == "-setnumber":
                p[tok[i + 1]] = float(tok[i + 2])
    return p


def load(name):
    path = MESH_DIR / f"{name}.stl"
    if not path.exists():
        pytest.fail(f"{path} missing: run `make meshes` from the repository root")
    return read_ascii_stl(path)


def computed_normals(v):
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    return n / np.linalg.norm(n, axis=1)[:, None]


def min_angles_deg(v):
    out = []
    for i in range(3):
        a = v[:, (i + 1) % 3] - v[:, i]
        b = v[:, (i + 2) % 3] - v[:, i]
        c = np.sum(a * b, 1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
        out.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    return np.min(out, axis=0)


def topology(v):
    """Vertex ids (n,3), unique vertex coords, and {edge: number of triangles using it}."""
    keys = np.round(v.reshape(-1, 3) / 1e-10).astype(np.int64)
    uniq, ids = np.unique(keys, axis=0, return_inverse=True)
    ids = ids.reshape(-1, 3)
    coords = np.zeros((len(uniq), 3))
    coords[ids.ravel()] = v.reshape(-1, 3)
    edges = {}
    for tri in ids:
        assert len(set(tri)) == 3, "degenerate triangle"
        for i in range(3):
            e = tuple(sorted((tri[i], tri[(i + 1) % 3])))
            edges[e] = edges.get(e, 0) + 1
    return ids, coords, edges


def boundary_loops(edges):
    """Split the edges used by exactly one triangle into closed loops (lists of vertex ids)."""
    nb = {}
    for (a, b), c in edges.items():
        if c == 1:
            nb.setdefault(a, []).append(b)
            nb.setdefault(b, []).append(a)
    assert all(len(x) == 2 for x in nb.values()), "boundary is not a set of simple closed loops"
    loops, seen = [], set()
    for start in nb:
        if start in seen:
            continue
        loop, prev, cur = [start], None, start
        seen.add(start)
        while True:
            nxt = [x for x in nb[cur] if x != prev][0] if prev is not None else nb[cur][0]
            if nxt == start:
                break
            loop.append(nxt)
            seen.add(nxt)
            prev, cur = cur, nxt
        loops.append(loop)
    return loops


def cup_centres(p):
    n = int(p["n_cups"])
    phi = p.get("cup_phase", 0.0) + np.arange(n) * 2 * math.pi / n
    return np.c_[np.cos(phi), np.sin(phi)] * p["cup_circle_radius"]


def cup_index(v, p):
    """Cup (0-based) of each triangle: the cup axis nearest to its centroid."""
    cen = v.mean(axis=1)[:, :2]
    return np.argmin(np.linalg.norm(cen[:, None, :] - cup_centres(p)[None], axis=2), axis=1)


def split_cups(v, p):
    """Expected cup centres and the triangles of each cup."""
    k = cup_index(v, p)
    return cup_centres(p), [v[k == i] for i in range(int(p["n_cups"]))]


def check_polar_flat(v, z, r_in, r_out, segments, rings):
    """Flat structured polar mesh (disk if r_in == 0, else annulus) at height z."""
    assert np.all(np.abs(v[:, :, 2] - z) < ATOL), f"not all vertices at z = {z}"
    r = np.hypot(v[:, :, 0], v[:, :, 1])
    assert np.isclose(r.max(), r_out, rtol=RADIUS_RTOL), (r.max(), r_out)
    assert np.isclose(r.min(), r_in, rtol=RADIUS_RTOL, atol=ATOL), (r.min(), r_in)
    # every vertex on one of the ring circles
    ring_r = r_in + (r_out - r_in) * np.arange(rings + 1) / rings
    d = np.min(np.abs(r.reshape(-1, 1) - ring_r[None]), axis=1)
    assert np.all(d <= RADIUS_RTOL * r_out), "vertex off the ring circles"
    # no holes, no overlaps: total area is the polygonal ring's area
    area = 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1).sum()
    poly = 0.5 * segments * math.sin(2 * math.pi / segments) * (r_out ** 2 - r_in ** 2)
    assert np.isclose(area, poly, rtol=1e-9), (area, poly)
    # manifold, boundary = rim loop(s) of `segments` edges on the bounding circles
    ids, coords, edges = topology(v)
    assert set(edges.values()) <= {1, 2}, "edge shared by more than two triangles"
    loops = boundary_loops(edges)
    assert len(loops) == (1 if r_in == 0 else 2)
    for loop in loops:
        assert len(loop) == segments
        lr = np.hypot(coords[loop, 0], coords[loop, 1])
        assert np.allclose(lr, lr[0], rtol=RADIUS_RTOL)
        ang = np.sort(np.arctan2(coords[loop, 1], coords[loop, 0]))
        steps = np.diff(np.r_[ang, ang[0] + 2 * math.pi])
        assert np.allclose(steps, 2 * math.pi / segments), "rim does not go round 360 deg evenly"
    euler = len(coords) - len(edges) + len(ids)
    assert euler == (1 if r_in == 0 else 0), f"Euler characteristic {euler}"


# --------------------------------------------------------------------------- disk
@pytest.mark.parametrize("name", ["disk", "disk_reference"])
def test_disk(name):
    p = mesh_params(name)
    normals, v = load(name)
    nseg, nring = int(p["disk_segments"]), int(p["disk_rings"])
    assert len(v) == nseg * (2 * nring - 1)
    assert len(v) <= DISK_MAX_TRIANGLES
    check_polar_flat(v, 0.0, 0.0, p["disk_radius"], nseg, nring)
    # normal UP, from the vertex order and as stated in the file
    assert np.all(computed_normals(v)[:, 2] > 1 - 1e-12), "disk facet (vertex order) not facing +z"
    assert np.all(normals[:, 2] > 1 - 1e-6), "disk stated facet normal not +z"
    assert min_angles_deg(v).min() >= MIN_ANGLE_DEG


# --------------------------------------------------------------------------- cups
def check_cups(v, normals, p):
    nseg, nrow, ncup = int(p["cup_segments"]), int(p["cup_rows"]), int(p["n_cups"])
    rc, h, gap = p["cup_radius"], p["cup_height"], p["gap"]
    assert len(v) == 2 * nseg * nrow * ncup
    centres, cups = split_cups(v, p)
    owner = cup_index(v, p)
    for k, (c, cv) in enumerate(zip(centres, cups), start=1):
        assert len(cv) == 2 * nseg * nrow, f"cup {k}: {len(cv)} triangles"
        d = np.linalg.norm(cv[:, :, :2] - c, axis=2)
        assert np.allclose(d, rc, rtol=RADIUS_RTOL, atol=0), f"cup {k}: vertex off radius {rc}"
        z = cv[:, :, 2]
        assert np.isclose(z.min(), gap, atol=ATOL) and np.isclose(z.max(), gap + h, atol=ATOL), (
            f"cup {k}: z range [{z.min()}, {z.max()}] != [{gap}, {gap + h}]")
        # rows: vertices only on the nrow+1 levels
        levels = gap + h * np.arange(nrow + 1) / nrow
        assert np.all(np.min(np.abs(z.reshape(-1, 1) - levels), axis=1) < ATOL)
        # closed around: each edge shared by two triangles except the two rims
        ids, coords, edges = topology(cv)
        for e, cnt in edges.items():
            ez = coords[list(e), 2]
            on_rim = np.allclose(ez, gap, atol=ATOL) or np.allclose(ez, gap + h, atol=ATOL)
            assert cnt == (1 if on_rim else 2), f"cup {k}: edge {coords[list(e)]} used {cnt}x"
        loops = boundary_loops(edges)
        assert len(loops) == 2, f"cup {k}: {len(loops)} boundary loops, want bottom + top rim"
        for loop in loops:
            assert len(loop) == nseg
            ang = np.sort(np.arctan2(coords[loop, 1] - c[1], coords[loop, 0] - c[0]))
            steps = np.diff(np.r_[ang, ang[0] + 2 * math.pi])
            assert np.allclose(steps, 2 * math.pi / nseg), f"cup {k}: rim does not cover 360 deg"
        assert len(coords) - len(edges) + len(ids) == 0, f"cup {k}: not a cylinder (Euler != 0)"
        # normals horizontal and pointing INTO the cup (towards its axis), consistently
        cn = computed_normals(cv)
        to_axis = c - cv.mean(axis=1)[:, :2]
        assert np.all(np.abs(cn[:, 2]) < 1e-9)
        assert np.all(np.sum(cn[:, :2] * to_axis, 1) > 0), f"cup {k}: normal not facing inward"
        sn = normals[owner == k - 1]
        assert np.all(np.sum(sn * cn, 1) > 0.999), f"cup {k}: stated normals disagree with vertex order"
    assert min_angles_deg(v).min() >= MIN_ANGLE_DEG


def test_cups():
    p = mesh_params("cups")
    normals, v = load("cups")
    assert len(v) <= CUPS_MAX_TRIANGLES
    check_cups(v, normals, p)
    # the cups fit on the disk and do not touch each other
    pd = mesh_params("disk")
    assert np.hypot(v[:, :, 0], v[:, :, 1]).max() <= pd["disk_radius"] * (1 + RADIUS_RTOL)
    n = int(p["n_cups"])
    assert 2 * p["cup_circle_radius"] * math.sin(math.pi / n) > 2 * p["cup_radius"]


def test_cup_gap_holds_grains():
    """The disk-cup clearance must be smaller than the smallest grain radius (millet 1.25 mm)."""
    p = mesh_params("cups")
    assert 0 < p["gap"] < 1.25e-3


# --------------------------------------------------------------------------- plate
def plate_radii(p):
    r_in = max(0.0, p["cup_circle_radius"] - p["cup_radius"] - p["plate_margin"])
    r_out = p["cup_circle_radius"] + p["cup_radius"] + p["plate_margin"]
    return r_in, r_out


def test_plate():
    p = mesh_params("plate")
    normals, v = load("plate")
    nseg, nring = int(p["plate_segments"]), int(p["plate_rings"])
    r_in, r_out = plate_radii(p)
    assert len(v) == 2 * nseg * nring - (nseg if r_in == 0 else 0)
    assert len(v) <= PLATE_MAX_TRIANGLES
    z = p["gap"] + p["cup_height"]
    check_polar_flat(v, z, r_in, r_out, nseg, nring)
    assert np.all(computed_normals(v)[:, 2] < -1 + 1e-12), "plate facet (vertex order) not facing -z"
    assert np.all(normals[:, 2] < -1 + 1e-6), "plate stated facet normal not -z"
    assert min_angles_deg(v).min() >= MIN_ANGLE_DEG
    # the plate sits exactly on the cup rims and covers every cup's top opening
    pc = mesh_params("cups")
    for key in ("cup_radius", "cup_height", "cup_circle_radius", "gap"):
        assert pc[key] == p[key], f"cups and plate built with different {key}"
    _, cv = load("cups")
    assert np.isclose(cv[:, :, 2].max(), z, atol=ATOL)
    a, b, c = v[:, 0, :2], v[:, 1, :2], v[:, 2, :2]
    t = np.linspace(0, 2 * math.pi, 720, endpoint=False)
    for k, cen in enumerate(cup_centres(pc), start=1):
        for rr in (pc["cup_radius"], 0.5 * pc["cup_radius"], 0.0):
            pts = cen + rr * np.c_[np.cos(t), np.sin(t)]
            assert np.all(points_in_triangles(pts, a, b, c)), f"plate does not cover cup {k}"


def points_in_triangles(pts, a, b, c, eps=1e-12):
    """For each 2-D point, whether it lies in at least one triangle (a, b, c)."""
    def cross(o, p, q):
        return (p[None, :, 0] - o[None, :, 0]) * (q[:, None, 1] - o[None, :, 1]) - \
               (p[None, :, 1] - o[None, :, 1]) * (q[:, None, 0] - o[None, :, 0])
    d1, d2, d3 = cross(a, b, pts), cross(b, c, pts), cross(c, a, pts)
    neg = (d1 < -eps) | (d2 < -eps) | (d3 < -eps)
    pos = (d1 > eps) | (d2 > eps) | (d3 > eps)
    return np.any(~(neg & pos), axis=1)


# --------------------------------------------------------------------------- parameters
@pytest.mark.skipif(shutil.which("gmsh") is None, reason="gmsh not installed")
def test_cup_circle_radius_parameter(tmp_path):
    """gmsh -setnumber overrides work: moving the cup circle moves every cup."""
    p = mesh_params("cups")
    new_r = p["cup_circle_radius"] + 0.01
    out = tmp_path / "cups.stl"
    cmd = ["gmsh", "-2", "-format", "stl", "-v", "2"]
    for k in ("cup_radius", "cup_height", "gap", "n_cups", "cup_segments", "cup_rows"):
        cmd += ["-setnumber", k, repr(p[k])]
    cmd += ["-setnumber", "cup_circle_radius", repr(new_r), str(GEO_DIR / "cups.geo"), "-o", str(out)]
    subprocess.run(cmd, check=True, capture_output=True, timeout=120)
    normals, v = read_ascii_stl(out)
    q = dict(p, cup_circle_radius=new_r)
    check_cups(v, normals, q)
    # centre of each cup (mean of its distinct vertices) sits on the new circle
    _, cups = split_cups(v, q)
    for cv in cups:
        _, coords, _ = topology(cv)
        assert np.isclose(np.hypot(*coords[:, :2].mean(0)), new_r, rtol=1e-9)
    # and the original mesh does not satisfy the new radius (the check can fail)
    _, v0 = load("cups")
    with pytest.raises(AssertionError):
        check_cups(v0, normals, q)
