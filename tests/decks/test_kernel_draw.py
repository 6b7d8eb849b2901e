"""Per-kernel modulus of rigidity and hull fraction drawn by the deck (decks/in.tadd)
from each cup's preset (grain_G_cv, grain_hull_cv): the values of the stream keyed by the seed
and the atom ID (tests/decks/kernel_stream.py, written anew), their mean and spread against the
keys within sampling error, the same at np 1 and np 2, used by the fix in a TADD run, and bad
spreads refused with the key and value named."""
import math
import shutil
import subprocess

import numpy as np
import pytest
from tadd_runner import LAUNCHER, QUICK, ROOT

import kernel_stream as ks
from tadd_post import launch
from tadd_post.model import flat
from tadd_post.seeds import insertion_seeds

SEED = 15485863                        # seed_cup1 of replicate 1 (decks/lib/seeds.in)
CUPS = {1: dict(G=1.0e9, G_cv=0.3, hull=0.083, hull_cv=0.2),
        2: dict(G=0.9e9, G_cv=0.0, hull=0.080, hull_cv=0.5)}


def draw_deck():
    """Two cups of 2000 kernels each on a lattice (no dynamics), with the per-cup
    values as each cup's block of decks/in.tadd sets them, drawn by the deck's own lines (the
    model's generator, tadd_post.model.flat)."""
    lines = ["atom_style granular", "atom_modify map array", "boundary f f f", "newton off",
             "communicate single vel yes", "units si", "processors * 1 1",
             "region box block 0 0.2 0 0.1 0 0.025 units box", "create_box 2 box",
             f"variable deck_dir string {ROOT / 'decks'}", "variable kernel_spread equal 1",
             f"variable seed_cup1 equal {SEED}", "variable each_cup_last equal 2"]
    lines += [f"variable cup{k} string {'sorghum' if k == 1 else 'millet' if k == 2 else 'empty'}"
              for k in range(1, 13)]
    for k, c in CUPS.items():
        lines += [f"variable G_cup{k} equal {c['G']}", f"variable G_cv_cup{k} equal {c['G_cv']}",
                  f"variable hull_cup{k} equal {c['hull']}", f"variable hull_cv_cup{k} equal {c['hull_cv']}"]
    # 40 x 20 x 5 kernels 5 mm apart, the half x < 0.1 m cup 1
    lines += flat.kernel_values() + ["lattice sc 0.005", "create_atoms 1 box",
              "region half1 block 0 0.0975 0 0.1 0 0.025 units box",
              "group cup1 region half1", "group cup2 subtract all cup1",
              "set group cup2 type 2", "set group all diameter 0.002 density 1000",
              "fix m1 all property/global youngsModulus peratomtype 5e7 5e7",
              "fix m2 all property/global poissonsRatio peratomtype 0.3 0.3",
              "fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5",
              "fix m4 all property/global coefficientFriction peratomtypepair 2 0.4 0.65 0.65 0.65",
              "pair_style gran model hertz tangential history", "pair_coeff * *", "timestep 1e-5",
              "run 0", *flat.kernel_draw(2),
              'write_dump all custom kernels.txt id type f_kernel_G f_kernel_hull modify format "%d %d %.17g %.17g"']
    return "\n".join(lines) + "\n"


def run_draw(workdir, np):
    workdir.mkdir()
    (workdir / "in.draw").write_text(draw_deck())
    cmd = [str(LAUNCHER), "-in", "in.draw", "-log", "log.liggghts", "-echo", "none"]
    if np > 1:
        cmd = launch.mpirun_prefix(np, oversubscribe=True) + cmd
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, errors="replace", timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    rows = (workdir / "kernels.txt").read_text().splitlines()[9:]
    return {int(r.split()[0]): tuple(float(v) for v in r.split()[1:]) for r in rows}


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    base = tmp_path_factory.mktemp("kernels")
    return run_draw(base / "np1", 1), run_draw(base / "np2", 2)


def test_seed_of_the_stream_is_replicate_one_of_cup_one():
    assert insertion_seeds()[1][0] == SEED


@pytest.mark.liggghts
@pytest.mark.parametrize("np_index", [0, 1])
def test_each_kernel_has_the_streams_values(drawn, np_index):
    kernels = drawn[np_index]
    assert len(kernels) == 4000
    for kernel, (t, g, h) in kernels.items():
        c = CUPS[int(t)]
        want_g = ks.kernel_G(SEED, kernel, c["G"], c["G_cv"]) if c["G_cv"] > 0 else 0.0
        assert g == pytest.approx(want_g, rel=1e-12, abs=0), kernel
        assert h == pytest.approx(ks.kernel_hull(SEED, kernel, c["hull"], c["hull_cv"]), rel=1e-12, abs=0), kernel


def lognormal_sd_of_sd(cv, n):
    """Standard error of a sample's standard deviation / its mean, lognormal of that cv: from
    the excess kurtosis e^4s2 + 2 e^3s2 + 3 e^2s2 - 6 (s2 = ln(1 + cv^2)), Var(s^2) = sigma^4
    (kurtosis + 2) / n, so sd(s)/sigma = sqrt((kurtosis + 2) / n) / 2."""
    s2 = math.log(1 + cv * cv)
    kurt = math.exp(4 * s2) + 2 * math.exp(3 * s2) + 3 * math.exp(2 * s2) - 6
    return cv * math.sqrt((kurt + 2) / n) / 2


@pytest.mark.liggghts
@pytest.mark.parametrize("cup,column,mean_key,cv_key", [
    (1, 1, "G", "G_cv"), (1, 2, "hull", "hull_cv"), (2, 2, "hull", "hull_cv")])
def test_mean_and_spread_of_the_draws_are_the_keys(drawn, cup, column, mean_key, cv_key):
    one, _ = drawn
    values = np.array([v[column] for v in one.values() if int(v[0]) == cup])
    n, mean, cv = len(values), CUPS[cup][mean_key], CUPS[cup][cv_key]
    assert n == 2000
    # within 4 standard errors: of the mean cv/sqrt(n), of the spread as worked out above
    assert abs(values.mean() / mean - 1) < 4 * cv / math.sqrt(n)
    got_cv = values.std(ddof=1) / values.mean()
    assert abs(got_cv - cv) < 4 * lognormal_sd_of_sd(cv, n)
    assert values.min() > 0 and values.max() <= (1.0 if mean_key == "hull" else np.inf)


@pytest.mark.liggghts
def test_a_cup_without_spread_keeps_its_types_value(drawn):
    one, _ = drawn
    assert all(v[1] == 0.0 for v in one.values() if int(v[0]) == 2)


@pytest.mark.liggghts
def test_the_same_values_at_np1_and_np2(drawn):
    """create_atoms numbers the kernels per process, so an ID may lie in the other cup at np 2;
    a kernel of the same ID and cup has the same values to the last digit."""
    one, two = drawn
    same_cup = [k for k in one if one[k][0] == two[k][0]]
    assert len(same_cup) > 1000
    for k in same_cup:
        assert one[k] == two[k]


def spread_decks(tmp_path, **keys):
    decks = tmp_path / "decks"
    shutil.copytree(ROOT / "decks", decks)
    f = decks / "grains" / "sorghum.in"
    text = f.read_text()
    for key, value in keys.items():
        old = next(line for line in text.splitlines() if line.startswith(f"variable {key} "))
        text = text.replace(old, f"variable {key} equal {value}")
    f.write_text(text)
    return decks


@pytest.mark.liggghts
def test_a_tadd_run_wears_each_kernel_with_its_drawn_hull(tadd, tmp_path):
    """sorghum of the preset with a spread: each grain starts with the hull the stream drew for
    its ID (hull left + removed = h m0, the hull not yet through); millet keeps its type's."""
    decks = spread_decks(tmp_path, grain_G_cv=0.3, grain_hull_cv=0.2)
    run = tadd("spread", deck_dir=decks, hull_preset=1, cup2="empty", cup3="empty", cup5="empty",
               cup6="empty", **QUICK)
    grains = run.grains("grains_final.txt")
    assert {int(g["v_cup"]) for g in grains} == {1, 4}
    hulls = {}
    for g in grains:
        m0 = g["mass"] + g["f_wear[1]"]
        hulls[int(g["id"])] = (int(g["v_cup"]), (g["f_wear[3]"] + g["f_wear[1]"]) / m0)
    for kernel, (cup, h) in hulls.items():
        want = ks.kernel_hull(SEED, kernel, 0.083, 0.2) if cup == 1 else 0.080
        assert h == pytest.approx(want, rel=1e-8, abs=0), kernel
    assert len({round(h, 6) for cup, h in hulls.values() if cup == 1}) == 15   # all differ


@pytest.mark.liggghts
@pytest.mark.parametrize("key,value", [("grain_G_cv", "1.5"), ("grain_hull_cv", "-0.1")])
def test_a_bad_spread_is_refused_with_key_and_value(tadd, tmp_path, key, value):
    decks = spread_decks(tmp_path, **{key: value})
    run = tadd(f"bad_{key}", expect_ok=False, deck_dir=decks, **QUICK)
    assert run.returncode != 0
    assert f"gives {key} {value}; it must be in [0, 1)" in run.output
