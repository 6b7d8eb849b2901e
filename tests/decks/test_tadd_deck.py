"""decks/in.tadd: short runs of the 6-cup TADD deck."""
import hashlib
import math
import shutil
import subprocess

import pytest

from tadd_post import deck, model, readers
from tadd_post.runs import Run
from tadd_runner import QUICK, ROOT, run_tadd

#: every test here runs LIGGGHTS (make test-fast leaves them out)
pytestmark = pytest.mark.liggghts

# the geometry and the grains the deck runs with, from their one home (tadd_post.deck)
GEOMETRY = deck.geometry(ROOT / "build" / "meshes")
CUP_CIRCLE, CUP_RADIUS = GEOMETRY.cup_circle_radius, GEOMETRY.cup_radius
GAP, HEIGHT = GEOMETRY.cup_gap, GEOMETRY.cup_height
RADIUS = {g: deck.preset(g)["grain_radius"] for g in ("sorghum", "millet")}
DENSITY = {g: deck.preset(g)["grain_density"] for g in ("sorghum", "millet")}

EVERY_OPTION = dict(QUICK, cup1="sorghum", cup2="empty", cup3="millet", cup4="sorghum",
                    cup5="millet", cup6="empty", rpm=1000, disk_friction=0.7,
                    shear_modulus=1.2e9, wear_scale=2.0, hull=0.1, endosperm=0.5, wear_per="step",
                    seed=3, dt=8e-6, youngs=3e7, spinup=0.004, rest_speed=0.005,
                    settle_drag=2e-4, blank=0)


def _number_or_word(text):
    try:
        return float(text)
    except ValueError:
        return text.strip()


def cup_centre(k):
    a = (k - 1) * math.pi / 3
    return CUP_CIRCLE * math.cos(a), CUP_CIRCLE * math.sin(a)


@pytest.mark.parametrize("np", [1, 2])
def test_every_option_runs(tadd, np):
    run = tadd(f"every_np{np}", np=np, **EVERY_OPTION)
    header, rows = run.table("removal.txt")
    assert header == ["TimeStep", "v_t_dehull"] + [f"v_pct_cup{k}" for k in range(1, 7)] + ["v_pct_sorghum", "v_pct_millet"]
    assert rows[0][1] == 0.0
    assert rows[-1][1] == pytest.approx(0.005, abs=1e-9)
    last = dict(zip(header, rows[-1]))
    assert last["v_pct_cup2"] == 0.0 and last["v_pct_cup6"] == 0.0     # the empty cups
    assert last["v_pct_cup1"] > 0 and last["v_pct_cup3"] > 0
    info = dict(line.split(None, 1) for line in run.file("run_info.txt").splitlines() if line and not line.startswith("#"))
    assert info["cup2"] == "empty" and info["grains_cup2"] == "0" and info["grains_cup1"] == "15"
    assert float(info["rpm"]) == 1000 and float(info["scale"]) == 2.0
    # run_info.txt holds the keys tadd_post.deck promises, each with the -var the run was given
    assert sorted(info) == sorted(deck.RUN_INFO_KEYS)
    given = dict(EVERY_OPTION, scale=EVERY_OPTION["wear_scale"])
    for key, value in info.items():
        if key in given:
            assert _number_or_word(value) == _number_or_word(str(given[key])), key
    assert float(info["cup_gap"]) == GAP and info["abrasion"] == "1"
    grains = run.grains("grains_final.txt")
    assert len(grains) == 4 * 15
    assert {int(g["v_cup"]) for g in grains} == {1, 3, 4, 5}
    assert (run.out / "contacts.txt").exists()
    assert list((run.out / "dump").glob("grains_*.vtk")) and list((run.out / "dump").glob("mesh_*.vtk"))
    assert "Grains lost from cups: 0" in run.file("log.liggghts")
    # manifest.txt names every file the deck writes and the columns each table really has
    # (the per-cup ones after the others)
    manifest = Run(run.out).manifest
    written = {o.file for o in model.default().outputs.values() if o.by == "deck" and not o.per_cup}
    assert written <= set(manifest.files)
    for name, columns in manifest.columns.items():
        if (run.out / name).exists():
            header = list(readers.read_ave_time(run.out / name).columns)
            assert sorted(c for c, _, _ in columns) == sorted(header), name
        else:
            # the empty cups write none; breakage.txt is written with -var breakage 1 only
            assert name in ("disk_cup2.txt", "disk_cup6.txt", "breakage.txt")
    _check_provenance(run.out, {"sorghum", "millet", "empty"})


def _sha256(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _check_provenance(out, grains):
    """provenance.txt: the commit of the checkout and the sha256 of every file the run read."""
    prov = Run(out).provenance()
    git = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True)
    assert prov.commit == (git.stdout.strip() if git.returncode == 0 else "not a git checkout")
    assert prov.dirty in (("yes", "no") if git.returncode == 0 else ("unknown",))
    decks, meshes = ROOT / "decks", ROOT / "build" / "meshes"
    expected = {"deck/in.tadd": decks / "in.tadd", "deck/calibration.in": decks / "calibration.in",
                "meshes/geometry.in": meshes / "geometry.in"}
    expected.update({f"deck/lib/{f}": decks / "lib" / f
                     for f in ("checks.in", "grain_defaults.in", "sample.py", "run_deck.py")})
    expected.update({f"deck/grains/{g}.in": decks / "grains" / f"{g}.in" for g in grains})
    expected.update({f"meshes/{m}": meshes / m for m in ("disk.stl", "cups.stl", "plate.stl")})
    # the run's own deck and the sample it read
    expected["run/deck/in.tadd"] = out / "deck" / "in.tadd"
    expected["run/deck/manifest.txt"] = decks / "manifest.txt"
    expected.update({f"run/deck/{f.name}": f for f in (out / "deck").glob("sample_cup*.in")})
    assert prov.sha256 == {name: _sha256(path) for name, path in expected.items()}


def test_a_run_folder_reruns_from_its_own_deck(tadd):
    """RUN/deck/in.tadd is the deck the run ran with its options as defaults: rerun with only
    -var out, it writes the same tables, byte for byte, at the same np."""
    first = tadd("first", **dict(QUICK, cup2="millet", cup5="empty", rpm=1200, seed=2,
                                 wall_friction=0.35))
    copy = first.out / "deck" / "in.tadd"
    text = copy.read_text()
    assert "variable rpm                index 1200" in text and "variable cup5 " in text
    assert (first.out / "deck" / "grains" / "millet.in").is_file()
    again = tadd("again", deck=copy)
    for name in ("removal.txt", "wear_split.txt", "contacts.txt", "sliding.txt", "forces.txt",
                 "disk_cup1.txt", "run_info.txt", "stages.txt", "manifest.txt"):
        assert (again.out / name).read_bytes() == (first.out / name).read_bytes(), name
    info = dict(line.split(None, 1) for line in again.file("run_info.txt").splitlines()
                if line and not line.startswith("#"))
    assert info["rpm"] == "1200" and info["cup5"] == "empty" and info["seed"] == "2"
    # its folder holds a run: the copy's default out is refused, nothing is overwritten
    refused = run_tadd(first.out, deck=copy, expect_ok=False)
    assert refused.returncode != 0 and "holds a previous run" in refused.output


def test_a_deck_without_its_manifest_is_refused(tadd, tmp_path):
    """The deck appends its mill's rows of manifest.txt (beside it) to the run folder's: a deck
    folder without them stops the run before anything is written, naming the file."""
    decks = tmp_path / "decks"
    shutil.copytree(ROOT / "decks", decks)
    (decks / "manifest.txt").unlink()
    run = tadd("no_manifest", expect_ok=False, deck=decks / "in.tadd", deck_dir=decks, **QUICK)
    errors = [line for line in run.output.splitlines() if line.startswith("ERROR")]
    assert run.returncode != 0 and errors, run.output[-2000:]
    assert f"no {decks}/manifest.txt" in errors[0] and "make model" in errors[0], errors[0]
    assert "Step" not in run.output and not (run.out / "manifest.txt").exists()


def test_without_abrasion_and_without_grain_pairs(tadd):
    bare = tadd("bare", abrasion=0, **QUICK)
    assert "without abrasion" in bare.file("log.liggghts")
    assert not (bare.out / "removal.txt").exists()
    walls_only = tadd("walls_only", wear_pair="no", **QUICK)
    header, rows = walls_only.table("removal.txt")
    assert rows[-1][header.index("v_pct_sorghum")] > 0
    log = walls_only.file("log.liggghts")
    assert "wear[5]" in log


def test_wear_per_time_uses_each_grains_own_time_step(tadd):
    """-var wear_per time: one cap per the paper's time step of sliding (presets' grain_tau:
    sorghum 1e-5 s, millet 4.5e-6 s, handed to the fix as capTimeWear). At the deck's dt of
    1e-5 s that is per step for sorghum, and per step with 1e-5/4.5e-6 = 2.22 times the
    scale for millet. (The bed is chaotic: the round-off of a different product of the same
    removal shrinks a grain by another ulp and changes which contacts slide; at wear_scale 1e-6
    the shrinking stays below the radius's ulp, so runs that remove the same from a cup follow
    the same trajectory; the cups do not interact.)"""
    cups = dict(QUICK, cup2="empty", cup3="empty", cup5="empty", cup6="empty", wear_scale=1e-6,
                dt=1e-5)
    per_time = tadd("per_time", wear_per="time", **cups)
    per_step = tadd("per_step", wear_per="step", **cups)
    per_step_millet = tadd("per_step_millet", wear_per="step", **dict(cups, wear_scale=1e-6 * 1e-5 / 4.5e-6))
    last = {name: dict(zip(*[(h, r[-1]) for h, r in [run.table("removal.txt")]][0]))
            for name, run in (("time", per_time), ("step", per_step), ("step_millet", per_step_millet))}
    assert last["step"]["v_pct_sorghum"] > 0 and last["step"]["v_pct_millet"] > 0
    # (removal.txt prints 6 digits)
    assert last["time"]["v_pct_sorghum"] == pytest.approx(last["step"]["v_pct_sorghum"], rel=1e-5)
    assert last["time"]["v_pct_millet"] == pytest.approx(last["step_millet"]["v_pct_millet"], rel=1e-5)
    assert last["time"]["v_pct_millet"] > 1.5 * last["step"]["v_pct_millet"]


def test_no_grinding_before_the_clock_while_waiting_for_a_round_time(tadd):
    """The clock starts on a multiple of output_every; the wait for it is spent on the still
    disk, before the spin-up. Spent at speed it ground the grains before the clock: with an
    output interval of 0.025 s, up to 0.025 s at full speed (and wear_speedup times that),
    against the 4 ms spin-up of these runs: at 0.04 %/s x 8 that is 0.008 % more, 20 times the
    spin-up's 0.0004 %. The removal at the clock's start must not depend on the output interval
    beyond what the short consolidation of these runs leaves moving (measured: 2.7 times)."""
    cups = dict(QUICK, cup2="empty", cup3="empty", cup5="empty", cup6="empty", spinup=0.004, wear_speedup=8,
                dt=1e-5)
    short = tadd("pad_short", **dict(cups, output_every=0.001, retention=0.002))
    long_ = tadd("pad_long", **dict(cups, output_every=0.025, retention=0.025))
    start = {}
    for name, run in (("short", short), ("long", long_)):
        header, rows = run.table("removal.txt")
        first = dict(zip(header, rows[0]))
        assert first["v_t_dehull"] == 0.0
        start[name] = first["v_pct_sorghum"]
        stages = dict(line.split() for line in run.file("stages.txt").splitlines() if line.strip())
        every = round(float(dict(zip(header, rows[1]))["v_t_dehull"]) / 1e-5)
        assert int(stages["dehulling"]) % every == 0                 # the clock on a round step
    assert start["short"] > 0
    assert 0.2 < start["long"] / start["short"] < 5.0


def test_a_grain_of_ones_own(tadd, tmp_path):
    import shutil
    decks = tmp_path / "decks"
    shutil.copytree(ROOT / "decks", decks)
    preset = (decks / "grains" / "sorghum.in").read_text()
    preset = preset.replace("string sorghum", "string teff").replace("equal 0.00179", "equal 0.0008")
    (decks / "grains" / "teff.in").write_text(preset)
    run = tadd("teff", deck_dir=decks, cup1="teff", cup2="empty", cup3="empty", size_spread=0, **QUICK)
    grains = run.grains("grains_final.txt")
    teff = [g for g in grains if int(g["v_cup"]) == 1]
    assert len(teff) == 15 and all(abs(g["radius"] - 0.0008) < 1e-6 for g in teff)
    header, rows = run.table("removal.txt")
    assert rows[-1][header.index("v_pct_cup1")] > 0


def test_sample_mass_sets_grains_per_cup(tadd):
    run = tadd("mass", sample_mass=0.5, **{k: v for k, v in QUICK.items() if k != "grains"})
    info = dict(line.split(None, 1) for line in run.file("run_info.txt").splitlines() if line and not line.startswith("#"))
    grain_mass = DENSITY["sorghum"] * 4 / 3 * math.pi * RADIUS["sorghum"] ** 3
    assert int(float(info["grains_cup1"])) == round(0.5e-3 / grain_mass)
    grain_mass = DENSITY["millet"] * 4 / 3 * math.pi * RADIUS["millet"] ** 3
    assert int(float(info["grains_cup4"])) == round(0.5e-3 / grain_mass)


def test_a_sample_larger_than_one_wave_is_generated_in_waves(tadd):
    # one wave places grains without contacts in at most 30 % of the insertion volume of a cup
    r = RADIUS["sorghum"]
    rins, height = CUP_RADIUS - r - 0.0005, HEIGHT - 2 * (r + 0.0005)
    one_wave = math.floor(0.3 * math.pi * rins ** 2 * height / (4 / 3 * math.pi * r ** 3))
    n = one_wave + 40
    run = tadd("waves", **dict(QUICK, grains=n, cup2="empty", cup3="empty", cup4="empty",
                                 cup5="empty", cup6="empty"))
    log = run.file("log.liggghts")
    waves = [l for l in log.splitlines() if l.startswith("Generation wave")]
    assert waves and waves[0].startswith("Generation wave 1: ") and f"of {n} grains" in waves[0]
    grains = run.grains("grains_consolidated.txt")
    assert len(grains) == n
    # every grain as generated, after the last wave, at the consolidation's first step: the
    # generation's snapshot (the grain dumps may fall before the last wave)
    generated = Run(run.out)
    assert len(generated.generated_grains()) == n
    assert int(generated.generated_grains()["step"].iloc[0]) == generated.stages()["consolidation"]
    x0, y0 = cup_centre(1)
    assert all(math.hypot(g["x"] - x0, g["y"] - y0) <= CUP_RADIUS for g in grains)
    assert "Grains lost from cups: 0" in log


@pytest.fixture(scope="module")
def spinning(tadd):
    return tadd("spinning", **dict(QUICK, max_consolidation=3, retention=0.05, output_every=0.01))


@pytest.fixture(scope="module")
def blank(tadd):
    return tadd("blank", **dict(QUICK, max_consolidation=3, retention=0.05, output_every=0.01, blank=1))


def test_consolidated_grains_rest_inside_their_cups(spinning):
    log = spinning.file("log.liggghts")
    assert "did not come to rest" not in log
    grains = spinning.grains("grains_consolidated.txt")
    assert len(grains) == 6 * 15
    for g in grains:
        k = int(g["v_cup"])
        cx, cy = cup_centre(k)
        r = g["radius"]
        # inside the cup: the wall's flat facets are at R cos(7.5 deg) from the axis
        assert math.hypot(g["x"] - cx, g["y"] - cy) <= CUP_RADIUS * math.cos(math.pi / 24) - r + 1e-4
        assert r - 1e-4 <= g["z"] <= GAP + HEIGHT - r
        on_disk = g["z"] - r < 1e-5
        on_grain = any(
            h is not g and math.dist((g["x"], g["y"], g["z"]), (h["x"], h["y"], h["z"])) < r + h["radius"] + 1e-5
            and h["z"] < g["z"]
            for h in grains)
        assert on_disk or on_grain, f"grain {g['id']} floats"


def test_disk_at_speed_abrades_grains_on_it(spinning):
    grains = spinning.grains("grains_final.txt")
    touching = [g for g in grains if g["z"] - g["radius"] < 1e-5]
    assert len(touching) >= 12
    worn = [g for g in touching if g["f_wear[1]"] > 0]
    assert len(worn) >= 0.9 * len(touching)
    header, rows = spinning.table("removal.txt")
    pct = [row[header.index("v_pct_sorghum")] for row in rows]
    assert all(b > a for a, b in zip(pct, pct[1:]))                 # removal grows with time


def test_still_disk_removes_nothing(blank):
    header, rows = blank.table("removal.txt")
    assert all(v == 0.0 for row in rows for v in row[2:])
    assert all(g["f_wear[1]"] == 0.0 for g in blank.grains("grains_final.txt"))


@pytest.mark.parametrize("variables,named", [
    ({"cup1": "rice"}, "cup1"),
    ({"cup5": "Sorghum"}, "cup5"),
    ({"rpm": 0}, "rpm"),
    ({"rpm": -1500}, "rpm"),
    ({"rpm": "fast"}, "rpm"),
    ({"retention": "1min"}, "retention"),
    ({"retention": 0}, "retention"),
    ({"retention": -60}, "retention"),
    ({"grains": 5000}, "grains"),
    ({"sample_mass": 200}, "sample_mass"),
    ({"grains": -3}, "grains"),
    ({"seed": 0}, "seed"),
    ({"wear_per": "hour"}, "wear_per"),
    ({"wear_per": "times"}, "wear_per"),
    ({"dt": 1e-3}, "dt"),
    ({"blank": 2}, "blank"),
    ({"wear_scale": -1}, "wear_scale"),
    ({"mesh_dir": "/nonexistent"}, "mesh_dir"),
    ({"wear_pair": "maybe"}, "wear_pair"),
    ({"abrasion": 2}, "abrasion"),
    ({"wear_every": 0}, "wear_every"),
    ({"wear_every": 2.5}, "wear_every"),
    ({"wear_every": "often"}, "wear_every"),
    ({"wear_speedup": 0.5}, "wear_speedup"),
    ({"cup_gap": 0.001}, "cup_gap"),                  # not the meshes' gap
    ({"cup_circle_radius": 0.09}, "cup_circle_radius"),
    ({"speed": "turbo"}, "speed"),
    ({"plate": "glass"}, "plate"),
    ({"cut_x": 0.5}, "cut_x"),
    ({"cup_mesh": "cups_none.stl"}, "cup_mesh"),
    ({"disk_mesh": "disk_none.stl"}, "disk_mesh"),
])
def test_bad_var_is_refused(tadd, variables, named):
    name = "bad_" + "_".join(f"{k}{v}" for k, v in variables.items())
    run = tadd(name, expect_ok=False, **variables)
    assert run.returncode != 0
    errors = [l for l in run.output.splitlines() if l.startswith("ERROR")]
    assert errors, run.output[-2000:]
    assert f"-var {named}" in errors[0] or (named in ("grains", "sample_mass") and "do not fit" in errors[0]), errors[0]
    assert "Step" not in run.output                                  # refused before any run
