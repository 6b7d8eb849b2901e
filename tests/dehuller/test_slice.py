"""decks/dehuller/in.slice, the abrasive disc dehuller's batch slice: its meshes, bad options
refused with the option named, a tiny charge milled on np 1 and np 2 with the same removal rate
within the charges' own spread, and the discs' torque and power against a hand case."""
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tadd_post import launch, model, readers
from tadd_post.errors import FileFormatError

ROOT = Path(__file__).resolve().parents[2]
DECK = "decks/dehuller/in.slice"
MESHES = ROOT / "build" / "meshes" / "dehuller"
# a tiny charge, a few hundredths of a second: the kernels fall from the lower half of the barrel
# onto its bottom, the discs and each other (removal on every sliding contact)
TINY = {"kernels": 600, "settle": 0.03, "spinup": 0.01, "milling": 0.02, "out_every": 0.005}


def geometry():
    values = {}
    for line in (MESHES / "geometry.in").read_text().splitlines():
        words = line.split()
        if len(words) >= 4 and words[0] == "variable" and words[2] == "equal":
            values[words[1].replace("mesh_dh_", "")] = float(words[3])
    return values


def vertices(name):
    pts = [list(map(float, l.split()[1:4])) for l in (MESHES / name).read_text().splitlines()
           if l.strip().startswith("vertex")]
    return np.array(pts)


def run(out, np_=1, **variables):
    cmd = launch.command(DECK, out, variables, np=np_, oversubscribe=True)
    # the ranks yield while they wait for each other (validation/dehuller/study.py says why)
    env = dict(os.environ)
    env.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, errors="replace",
                          timeout=600, env=env)
    return proc.returncode, proc.stdout + proc.stderr


def test_slice_meshes_are_where_the_geometry_says():
    g = geometry()
    s, t, rd, rb, rs = (g["disc_spacing"], g["disc_thickness"], g["disc_radius"],
                        g["barrel_radius"], g["shaft_radius"])
    for name, centre in (("disc_1.stl", -s / 2), ("disc_2.stl", s / 2)):
        v = vertices(name)
        r = np.hypot(v[:, 1], v[:, 2])
        assert v[:, 0].min() == pytest.approx(centre - t / 2, abs=1e-12)
        assert v[:, 0].max() == pytest.approx(centre + t / 2, abs=1e-12)
        assert r.max() == pytest.approx(rd, rel=1e-9) and r.min() == pytest.approx(rs, rel=1e-9)
    barrel = vertices("barrel_slice.stl")
    assert np.hypot(barrel[:, 1], barrel[:, 2]) == pytest.approx(rb, rel=1e-9)
    assert barrel[:, 0].min() == pytest.approx(-s) and barrel[:, 0].max() == pytest.approx(s)
    for name, x in (("end_lo.stl", -s), ("end_hi.stl", s)):
        v = vertices(name)
        assert v[:, 0] == pytest.approx(x, abs=1e-12)
        assert np.hypot(v[:, 1], v[:, 2]).max() == pytest.approx(rb, rel=1e-6)
    # the whole mill: n discs along the barrel, an opening in each end plate
    discs = vertices("discs.stl")
    assert discs[:, 0].max() == pytest.approx(g["n_discs"] * s - s / 2 + t / 2, abs=1e-12)
    assert vertices("barrel.stl")[:, 0].max() == pytest.approx(g["n_discs"] * s)
    outlet = vertices("outlet.stl")
    # the opening leaves no vertex inside it: none within the opening radius of its centre
    centre_z = -(rs + rb) / 2
    d = np.hypot(outlet[:, 1], outlet[:, 2] - centre_z)
    assert d.min() == pytest.approx(g["outlet_radius"], rel=1e-6)


@pytest.mark.liggghts
@pytest.mark.parametrize("name,value,words", [
    ("kernels", "0", "-var kernels must be a whole number"),
    ("kernels", "2.5", "-var kernels must be a whole number"),
    ("kernels", "900000", "-var kernels: 900000 kernels do not fit"),
    ("rpm", "-5", "-var rpm must be in (0, 3000]"),
    ("grain", "teff", "-var grain: unknown grain teff"),
    ("youngs", "1e3", "-var youngs must be in [5e6, 1e10]"),
    ("dt", "1e-3", "-var dt must be in (0, 2e-5]"),
    ("milling", "0", "-var milling must be > 0"),
    ("wear_every", "0", "-var wear_every must be a whole number"),
    ("kernels_every", "0.001", "-var kernels_every must be 0 (none) or >= out_every"),
    ("mesh_dir", "nowhere", "-var mesh_dir: no nowhere/geometry.in"),
])
def test_bad_slice_options_are_refused_with_the_option_named(tmp_path, name, value, words):
    code, output = run(tmp_path / "bad", **{name: value})
    assert code != 0
    assert words in output, output[-2000:]
    assert not (tmp_path / "bad" / "log.liggghts").exists()


@pytest.mark.liggghts
def test_a_previous_run_is_not_overwritten(tmp_path):
    out = tmp_path / "kept"
    out.mkdir()
    (out / "log.liggghts").write_text("a previous run\n")
    code, output = run(out, kernels=10)
    assert code != 0 and "holds a run" in output
    assert (out / "log.liggghts").read_text() == "a previous run\n"


@pytest.fixture(scope="module")
def tiny_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("slice")
    runs = {}
    for np_ in (1, 2):
        code, output = run(base / f"np{np_}", np_=np_, **TINY)
        assert code == 0, output[-3000:]
        runs[np_] = base / f"np{np_}"
    return runs


def col(file, quantity):
    """The name the slice gives ``file``'s column ``quantity`` (the model's, [deck.dehuller])."""
    return model.default().deck("dehuller").column(file, quantity)


def kernels(folder):
    df = readers.read_dump(folder / "kernels_final.txt")
    return df[df["step"] == df["step"].max()]


@pytest.mark.liggghts
def test_slice_runs_on_np1_and_np2_with_the_same_removal_rate(tiny_runs):
    """The two charges are not the same kernels (fix insert/pack draws them per process), so the
    two rates are two samples of the charge's rate: each mean rate has the standard error sd/sqrt(N)
    of its kernels' rates; the two must agree within 3.5 standard errors of their difference
    (measured: 0.5 apart; a factor 2 off in either run would be 4.4 apart, 2.6 if off by 1.6)."""
    means, errors = [], []
    for np_, folder in tiny_runs.items():
        k = kernels(folder)
        assert len(k) == TINY["kernels"]
        rate = k[col("kernels_final.txt", "pct_removed")] / TINY["milling"]
        assert rate.mean() > 0
        means.append(rate.mean())
        errors.append(rate.std(ddof=1) / math.sqrt(len(rate)))
        # the removal on the meshes and between kernels adds up to the total
        rem = readers.read_ave_time(folder / "removal.txt").iloc[-1]
        removed = rem[col("removal.txt", "removed_kg")]
        assert rem[col("removal.txt", "t_s")] == pytest.approx(TINY["milling"], rel=1e-9)
        meshes = [c.name for c in model.default().deck("dehuller").output("removal.txt").columns
                  if c.label]
        assert len(meshes) == 6
        per_mesh = sum(rem[m] for m in meshes)
        assert per_mesh == pytest.approx(rem[col("removal.txt", "walls_kg")], rel=1e-4)
        assert per_mesh + rem[col("removal.txt", "kernel_kernel_kg")] == pytest.approx(removed, rel=1e-4)
        assert k[col("kernels_final.txt", "removed_kg")].sum() == pytest.approx(removed, rel=1e-4)
    assert abs(means[0] - means[1]) < 3.5 * math.hypot(*errors), (means, errors)


@pytest.mark.liggghts
def test_slice_outputs_the_loads_and_the_torque(tiny_runs):
    for folder in tiny_runs.values():
        info = readers.read_key_values(folder / "run_info.txt", "run_info")
        assert float(info["omega_rad_s"]) == pytest.approx(1500 * 2 * math.pi / 60)
        tq = readers.read_ave_time(folder / "torque.txt")
        # the deck writes the columns the model declares, in its order (columns.in)
        declared = [c.name for c in model.default().deck("dehuller").output("torque.txt").columns]
        assert list(tq.columns) == declared
        # kernels never drive the discs: the torque on them is against their spin, or none
        # (a tiny charge, still falling, may not reach them)
        driven = sum(tq[col("torque.txt", q)] for q in ("disc_1_n_m", "disc_2_n_m", "shaft_n_m"))
        assert (driven <= 0).all()
        assert list(readers.read_key_values(folder / "run_info.txt", "run_info")) == [
            d["key"] for d in model.default().deck("dehuller").output("run_info.txt").keys]
        # the loads: the TADD's layout with the slice's kinds, its six meshes then grain-grain
        # (the removal table's mesh labels); every contact sample lands in one bin of each of
        # its simulated force, true-stiffness force and normal energy (the end bins take the
        # rest), so the three histograms of a kind hold the same count: a column read under
        # the wrong kind or quantity would not
        lines = [l for l in (folder / "forces.txt").read_text().splitlines() if not l.startswith("#")]
        meshes = tuple(c.label for c in model.default().deck("dehuller").output("removal.txt").columns
                       if c.label)
        kinds = meshes + ("grain-grain",)
        assert len(meshes) == 6
        assert lines[0].split()[1] == "48" and len(lines[1].split()) == 1 + 3 + 7 * len(kinds)
        loads = readers.read_loads(folder / "forces.txt", kinds=kinds)
        last = loads[loads["step"] == loads["step"].max()]
        counts = last.groupby(["kind", "quantity"])["value"].sum().unstack()
        assert set(counts.index) == set(kinds)
        assert counts["force_n"].sum() > 0
        for q in ("force_true_n", "energy_j"):
            assert (counts[q] == counts["force_n"]).all(), counts
        # a contact is loaded at most once per sample: loadings never outnumber samples
        assert (counts["loading_force_true_n"] <= counts["force_n"]).all(), counts
        with pytest.raises(FileFormatError, match="52 columns"):
            readers.read_loads(folder / "forces.txt")


HELD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.05 0.05 -0.14 0.14 -0.14 0.14 units box
create_box 2 box
neighbor 0.001 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {E} {E_wall}
fix m2 all property/global poissonsRatio peratomtype 0.3 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5
fix m4 all property/global coefficientFriction peratomtypepair 2 0.4 {mu} {mu} 0.5
fix m5 all property/global shearModulusWear peratomtype 1e9 0
pair_style gran model hertz tangential history
pair_coeff * *
timestep 5e-6
fix disc_1 all mesh/surface/stress file {mesh} type 2 surface_ang_vel origin 0 0 0 axis 1 0 0 omega {omega}
fix walls all wall/gran model hertz tangential history mesh n_meshes 1 meshes disc_1 store_force_contact_stress yes
create_atoms 1 single {x} {y} 0 units box
set atom 1 diameter {d} density 1265
fix wear all abrasive/wear wall walls
run 200
variable fx equal f_disc_1[1]
variable tx equal f_disc_1[4]
variable ty equal f_disc_1[5]
variable tz equal f_disc_1[6]
variable kx equal fx[1]
variable kz equal fz[1]
print "fx ${{fx}}" file held.txt
print "tx ${{tx}}" append held.txt
print "ty ${{ty}}" append held.txt
print "tz ${{tz}}" append held.txt
print "kx ${{kx}}" append held.txt
print "kz ${{kz}}" append held.txt
"""


@pytest.mark.liggghts
def test_torque_and_power_of_a_held_kernel_against_the_hand_case(tmp_path):
    """One kernel held (no integrator) pressed 10 um into the face of disc_1, r0 = 80 mm from
    the shaft: the face slides under it at omega r0, so the contact slides with the Coulomb
    force mu F_n along the face's motion, F_n = 4/3 E* sqrt(R) delta^(3/2) (Hertz, as
    LIGGGHTS has it; no normal motion, no normal damping). The disc takes -mu F_n along its motion at r0: the
    torque about the shaft is -mu F_n r0, and the motor gives P = omega mu F_n r0."""
    g = geometry()
    R, delta, r0, mu, omega = 0.00179, 1e-5, 0.08, 0.65, 157.07963267948966
    E, E_wall = 1e8, 1e9
    face = -g["disc_spacing"] / 2 + g["disc_thickness"] / 2   # the face towards +x
    deck = HELD.format(E=E, E_wall=E_wall, mu=mu, mesh=MESHES / "disc_1.stl", omega=omega,
                       x=face + R - delta, y=r0, d=2 * R)
    (tmp_path / "in.held").write_text(deck)
    cmd = launch.mpirun_prefix(1, oversubscribe=True) + [str(launch.LAUNCHER), "-in", "in.held",
                                                          "-log", "log.held", "-echo", "none"]
    proc = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    last = {k: float(v) for k, v in readers.read_key_values(tmp_path / "held.txt", "held").items()}
    # the force on the kernel (LIGGGHTS's own sum on the atom, apart from the mesh's): Hertz
    # by hand within 0.5 % (LIGGGHTS's overlap with the mesh face comes out 2e-8 m short of
    # the 10 um placed: 0.34 % of the force), and it slides: friction mu F_n along the face's
    # motion (+z at (x, r0, 0) for a spin about +x)
    e_star = 1 / ((1 - 0.3 ** 2) / E + (1 - 0.3 ** 2) / E_wall)
    f_n = last["kx"]
    assert f_n == pytest.approx(4 / 3 * e_star * math.sqrt(R) * delta ** 1.5, rel=5e-3)
    assert last["kz"] == pytest.approx(mu * f_n, rel=1e-9)
    # the disc takes the opposite force at the contact point (face, r0, 0)
    assert last["fx"] == pytest.approx(-f_n, rel=1e-12)
    torque = -mu * f_n * r0
    assert last["tx"] == pytest.approx(torque, rel=1e-9)
    # P = -omega x (torque on the discs), as validation/dehuller/study.py takes it
    assert -omega * last["tx"] == pytest.approx(omega * mu * f_n * r0, rel=1e-9)
    # the other moments: the normal force about z, the friction about y
    assert last["tz"] == pytest.approx(r0 * f_n, rel=1e-9)
    assert last["ty"] == pytest.approx(mu * f_n * face, rel=1e-6)


def test_no_deck_line_has_an_odd_apostrophe():
    # LIGGGHTS substitutes no ${...} after an odd apostrophe on a line (tests/test_docs.py checks
    # the *.in files; the slice deck is in.slice)
    lines = (ROOT / DECK).read_text().splitlines()
    assert [n for n, line in enumerate(lines, 1) if line.count("'") % 2] == []
