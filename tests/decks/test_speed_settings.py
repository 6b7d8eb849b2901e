"""decks/in.tadd's speed settings (-var speed fast, the default, and -var speed reference):
each setting is in effect, a run with them holds on np 1 and np 2, and the reference still runs
(bench/RESULTS.md, "Speed settings", measures what they change)."""
import re

import pytest

from tadd_post import deck
from tadd_runner import QUICK, ROOT

DECK = ROOT / "decks" / "in.tadd"
REFERENCE = deck.speed_preset("reference", DECK)
FAST = {k: deck.defaults(DECK)[k] for k in REFERENCE}
SHORT = dict(QUICK, retention=0.01, dump_every=0)


def info_of(run):
    return dict(line.split(None, 1) for line in run.file("run_info.txt").splitlines()
                if line and not line.startswith("#"))


def settings(run):
    """The deck's line on its speed settings (screen and log): speed, E, dt, plate, cut."""
    m = re.findall(r"^Speed settings \(-var speed (\w+)\): E (\S+) Pa, dt (\S+) s, cover plate as a "
                   r"(\w+), two-process cut at x = (\S+) m, cups (\S+)$", run.file("log.liggghts"), re.M)
    assert len(m) == 1, run.file("log.liggghts")[-2000:]
    speed, e, dt, plate, cut, cups = m[0]
    return {"speed": speed, "youngs": float(e), "dt": float(dt), "plate": plate, "cut_x": float(cut),
            "cup_mesh": cups}


def step_of(run):
    """The time step the run really took, from its removal table (time against step)."""
    header, rows = run.table("removal.txt")
    (s0, t0), (s1, t1) = [(r[0], r[1]) for r in (rows[0], rows[-1])]
    return (t1 - t0) / (s1 - s0)


def nlocal(run):
    """(ave, max, min) grains per process of the last run, from LIGGGHTS's own statistics."""
    rows = re.findall(r"^Nlocal:\s+(\S+) ave (\S+) max (\S+) min", run.file("log.liggghts"), re.M)
    return tuple(float(x) for x in rows[-1])


@pytest.fixture(scope="module")
def fast_runs(tadd):
    return {np: tadd(f"fast_np{np}", np=np, **SHORT) for np in (1, 2)}


def test_the_presets_differ_in_what_they_say():
    assert FAST != REFERENCE and set(REFERENCE) == {"dt", "youngs", "plate", "cut_x", "cup_mesh"}
    assert FAST["plate"] == "plane" and REFERENCE["plate"] == "mesh"
    # the coarser cups of the fast deck: 24 triangles a cup against the reference's 96
    meshes = ROOT / "build" / "meshes"
    assert (meshes / FAST["cup_mesh"]).read_text().count("facet normal") == 6 * 24
    assert (meshes / REFERENCE["cup_mesh"]).read_text().count("facet normal") == 6 * 96
    # the softer grain gets the longer step: the same fraction of the Rayleigh time (1/sqrt(E))
    ratio = float(FAST["dt"]) / float(REFERENCE["dt"])
    assert ratio == pytest.approx((float(REFERENCE["youngs"]) / float(FAST["youngs"])) ** 0.5, rel=0.15)


@pytest.mark.parametrize("np", [1, 2])
def test_fast_settings_are_in_effect(fast_runs, np):
    run = fast_runs[np]
    info = info_of(run)
    assert info["speed"] == "fast" and info["plate"] == "plane"
    assert float(info["dt"]) == float(FAST["dt"]) and float(info["youngs"]) == float(FAST["youngs"])
    said = settings(run)
    assert said == {"speed": "fast", "youngs": float(FAST["youngs"]), "dt": float(FAST["dt"]),
                    "plate": "plane", "cut_x": float(FAST["cut_x"]), "cup_mesh": FAST["cup_mesh"]}
    assert step_of(run) == pytest.approx(float(FAST["dt"]), rel=1e-9)
    # without a plate mesh in the walls the plate abrades nothing, and says 0
    header, rows = run.table("wear_split.txt")
    assert all(r[header.index("v_removed_plate")] == 0.0 for r in rows)
    assert rows[-1][header.index("v_removed_disk")] > 0
    assert "Grains lost from cups: 0" in run.file("log.liggghts")


def test_both_processes_hold_grains_where_the_cut_puts_them(fast_runs):
    ave, most, least = nlocal(fast_runs[2])
    grains = fast_runs[2].grains("grains_final.txt")
    assert ave == pytest.approx(len(grains) / 2)
    right = sum(1 for g in grains if g["x"] > float(FAST["cut_x"]))
    assert (most, least) == (max(right, len(grains) - right), min(right, len(grains) - right))
    assert least > 0


def test_a_cut_through_cups_splits_where_asked_and_keeps_every_grain(tadd):
    # the middle of cups 3 and 5 (x = -0.04 m): a cup's grains may be on both processes and
    # cross between them as the bed circulates. (LIGGGHTS inserts grains per process, fix insert/pack,
    # so the packings differ with the cut and cannot be compared digit by digit; the physics
    # across a process boundary is compared in tests/integration/test_wear_physics.py.)
    run = tadd("cut_through_cups", np=2, cut_x=-0.04, **SHORT)
    grains = run.grains("grains_final.txt")
    right = sum(1 for g in grains if g["x"] > -0.04)
    ave, most, least = nlocal(run)
    assert (most, least) == (max(right, len(grains) - right), min(right, len(grains) - right))
    assert 0 < right < len(grains)
    assert len(grains) == 6 * SHORT["grains"]
    assert "Grains lost from cups: 0" in run.file("log.liggghts")


def test_reference_preset_still_runs_with_the_settings_of_before(tadd):
    run = tadd("reference", speed="reference", **SHORT)
    info = info_of(run)
    assert info["speed"] == "reference" and info["plate"] == "mesh"
    assert float(info["dt"]) == float(REFERENCE["dt"]) and float(info["youngs"]) == float(REFERENCE["youngs"])
    assert float(info["cut_x"]) == float(REFERENCE["cut_x"])
    assert settings(run) == {"speed": "reference", "youngs": float(REFERENCE["youngs"]),
                             "dt": float(REFERENCE["dt"]), "plate": "mesh", "cut_x": float(REFERENCE["cut_x"]),
                             "cup_mesh": REFERENCE["cup_mesh"]}
    assert step_of(run) == pytest.approx(float(REFERENCE["dt"]), rel=1e-9)
    header, rows = run.table("removal.txt")
    assert rows[-1][1] == pytest.approx(SHORT["retention"], abs=1e-9)
    assert rows[-1][header.index("v_pct_sorghum")] > 0


def test_a_var_beats_the_preset(tadd):
    run = tadd("reference_own_dt", speed="reference", dt=1.6e-5, plate="plane", **SHORT)
    info = info_of(run)
    assert float(info["dt"]) == 1.6e-5 and info["plate"] == "plane"
    assert float(info["youngs"]) == float(REFERENCE["youngs"])
    assert settings(run)["plate"] == "plane" and step_of(run) == pytest.approx(1.6e-5, rel=1e-9)
