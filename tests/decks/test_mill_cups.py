"""A TADD of 4, 6 or 8 cups (``make meshes N_CUPS=...`` writes the meshes and, beside them, the
flat deck of that mill), each cup an atom type of its own (cup k k + 1, after the disk): a grain's
type says its cup, as does the dump column ``v_cup`` (the group its cup's placement put it in)."""
import math
import subprocess

import numpy as np
import pytest

from tadd_post import deck, runs
from tadd_runner import QUICK, ROOT

MESH_DIR = ROOT / "build" / "meshes"


def make_meshes(out, *args, check=True):
    return subprocess.run(["make", "-s", "meshes", f"MESH_OUT={out}", *args], cwd=ROOT,
                          capture_output=True, text=True, check=check, timeout=300)


def stl_vertices(path):
    return np.array([[float(t) for t in line.split()[1:4]] for line in path.read_text().splitlines()
                     if line.strip().startswith("vertex")])


@pytest.fixture(scope="module")
def meshes(tmp_path_factory):
    """n -> the folder of a mill's meshes with n cups (built once per count)."""
    built = {}

    def get(n):
        if n not in built:
            out = tmp_path_factory.mktemp(f"meshes{n}")
            make_meshes(out, f"N_CUPS={n}")
            built[n] = out
        return built[n]
    return get


@pytest.mark.parametrize("n", [4, 6, 8])
def test_cups_stand_apart_and_off_the_two_process_cut(meshes, n):
    folder = meshes(n)
    g = deck.geometry(folder / "geometry.in")
    assert g.n_cups == n
    # make's phase and Python's are one rule: cut x = 0 midway between two cups
    assert g.cup_phase_deg == pytest.approx(deck.cup_phase_deg(n), abs=1e-12)
    step = 360.0 / n
    cut_angles = (np.array([90.0, 270.0]) - g.cup_phase_deg) % step
    assert cut_angles == pytest.approx([step / 2, step / 2])
    v = stl_vertices(folder / "cups.stl")
    geo = runs.CupGeometry.of_meshes(folder / "geometry.in")
    centres = np.array([geo.centre(k) for k in range(1, n + 1)])
    nearest = np.argmin(np.linalg.norm(v[:, None, :2] - centres[None], axis=2), axis=1)
    for k in range(n):
        xs = v[nearest == k, 0]
        # every vertex of the cup on the circle of its axis: the mesh is where Python says
        r = np.hypot(v[nearest == k, 0] - centres[k, 0], v[nearest == k, 1] - centres[k, 1])
        assert r == pytest.approx(g.cup_radius, rel=1e-6)
        # and the whole cup on one side of the cut
        assert (xs.min() > 0) or (xs.max() < 0), f"cup {k + 1} of {n} straddles x = 0"
    d = np.linalg.norm(centres[:, None] - centres[None], axis=2) + np.eye(n)
    assert d.min() > 2 * g.cup_radius


def test_cups_that_do_not_fit_are_refused(tmp_path):
    r = make_meshes(tmp_path, "N_CUPS=12", check=False)
    assert r.returncode != 0
    # twelve 50 mm cups: axes 2 R sin(pi/12) = 41.4 mm apart on the 80 mm circle
    assert "12 cups of radius 0.025 m do not fit" in r.stderr
    assert "CUP_CIRCLE_RADIUS=0.097" in r.stderr
    r = make_meshes(tmp_path, "N_CUPS=13", check=False)
    assert r.returncode != 0 and "N_CUPS must be a whole number of cups, 1 to 12" in r.stderr
    assert not list(tmp_path.glob("*.stl"))


@pytest.mark.liggghts
def test_a_cup_the_mill_does_not_have_is_refused(tadd):
    run = tadd("cup7", expect_ok=False, cup7="sorghum", check_only=1)
    assert run.returncode != 0
    assert "-var cup7 .. cup12 must stay empty: this deck is that of a mill of 6 cups" in run.output
    run = tadd("n8", expect_ok=False, n_cups=8, check_only=1)
    assert run.returncode != 0 and "-var n_cups 8: the meshes in" in run.output
    assert "have 6 cups" in run.output


@pytest.mark.liggghts
def test_each_cup_is_its_atom_type_and_grains_pool_by_name(tadd):
    """cup1 empty, cup2 and cup4 millet, cup3 sorghum: each cup's grains are its atom type, and
    the per-grain columns follow the order the cups first name them (millet, then sorghum),
    each pooled by mass over its cups."""
    run = tadd("types", cup1="empty", cup2="millet", cup3="sorghum", cup4="millet",
               cup5="empty", cup6="empty", **QUICK)
    grains = run.grains("grains_final.txt")
    by_cup = {}
    for g in grains:
        by_cup.setdefault(int(g["v_cup"]), set()).add(int(g["type"]))
    assert by_cup == {2: {3}, 3: {4}, 4: {5}}       # the disk is type 1
    header, rows = run.table("removal.txt")
    assert header[-2:] == ["v_pct_millet", "v_pct_sorghum"]
    # millet pooled over its two cups, by mass, from the grains themselves
    mil = [g for g in grains if int(g["v_cup"]) in (2, 4)]
    removed = sum(g["f_wear[1]"] for g in mil)
    pooled = 100 * removed / (sum(g["mass"] for g in mil) + removed)
    assert rows[-1][header.index("v_pct_millet")] == pytest.approx(pooled, rel=1e-5)


@pytest.mark.liggghts
def test_an_eight_cup_tadd_runs(tadd, meshes):
    folder = meshes(8)
    # the deck of the 8-cup mill, beside its meshes (make meshes N_CUPS=8)
    assert "mill of 8 cups" in (folder / "in.tadd").read_text()
    run = tadd("eight", np=2, deck=folder / "in.tadd", mesh_dir=folder, **QUICK)
    info = dict(line.split(None, 1) for line in run.file("run_info.txt").splitlines()
                if line and not line.startswith("#"))
    assert info["n_cups"].strip() == "8"
    assert [info[f"cup{k}"].strip() for k in range(1, 9)] == ["sorghum"] * 4 + ["millet"] * 4
    header, rows = run.table("removal.txt")
    assert header == (["TimeStep", "v_t_dehull"] + [f"v_pct_cup{k}" for k in range(1, 9)]
                      + ["v_pct_sorghum", "v_pct_millet"])
    assert all(rows[-1][header.index(f"v_pct_cup{k}")] > 0 for k in range(1, 9))
    # the run folder's manifest: the 8-cup mill's rows (from beside its deck, after its head of
    # comments), then its grains' columns
    manifest = run.file("manifest.txt")
    rows = [ln for ln in (folder / "manifest.txt").read_text().splitlines() if ln[:1] != "#"]
    assert manifest.splitlines()[1:1 + len(rows)] == rows
    assert "file disk_cup8.txt ave/time" in manifest and "disk_cup9" not in manifest
    assert manifest.endswith("v_pct_sorghum % pct_sorghum\ncolumn removal.txt v_pct_millet % "
                             "pct_millet\n")
    geo = runs.CupGeometry.of_meshes(folder / "geometry.in")
    grains = run.grains("grains_consolidated.txt")
    assert sorted({int(g["v_cup"]) for g in grains}) == list(range(1, 9))
    for g in grains:
        k = int(g["v_cup"])
        cx, cy = geo.centre(k)
        assert math.hypot(g["x"] - cx, g["y"] - cy) < geo.radius
        assert int(g["type"]) == k + 1
    assert "Grains lost from cups: 0" in run.file("log.liggghts")
