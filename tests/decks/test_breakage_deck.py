"""-var breakage in decks/in.tadd: off by default (no fix kernel/breakage, no breakage.txt, the
removal of a run whose kernels cannot break to the last digit), and on: breakage.txt per cup,
read by tadd_post (Run.breakage, Run.fines), fines never decreasing and adding up over the cups."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tadd_post import experiments, report
from tadd_post.commands import grain as grain_command
from tadd_post.runs import Run
from tadd_runner import QUICK, ROOT

#: every test here runs LIGGGHTS (make test-fast leaves them out)
pytestmark = pytest.mark.liggghts


@pytest.fixture(scope="module")
def runs(tadd):
    return {"off": tadd("off", **QUICK),
            "strong": tadd("strong", breakage=1, fracture_energy=1e12, **QUICK),
            "weak": tadd("weak", breakage=1, fracture_energy=0.02, **QUICK)}


def test_breakage_off_defines_no_fix_and_writes_no_table(runs):
    off = runs["off"]
    assert not (off.out / "breakage.txt").exists()
    assert "variable breakage           index 0" in off.file("deck/in.tadd")   # the run's deck
    assert "kernel/breakage" not in off.file("log.liggghts")


def test_kernels_that_cannot_break_leave_the_removal_to_the_last_digit(runs):
    # the loadings are handed over and damage the kernels, but nothing breaks: the dynamics and
    # the removal are those of the run without the fix
    for name in ("removal.txt", "wear_split.txt", "forces.txt"):
        assert runs["strong"].file(name) == runs["off"].file(name), name
    strong = Run(runs["strong"].out).breakage()
    assert (strong["fractures"] == 0).all() and (strong["fines_kg"] == 0).all()


def test_weak_kernels_break_and_the_tables_add_up(runs):
    run = Run(runs["weak"].out)
    table = run.breakage()
    assert sorted(table["cup"].unique()) == sorted(run.info.filled_cups)
    assert table["fractures"].max() > 0
    for _, cup in table.groupby("cup"):
        assert np.all(np.diff(cup["fines_kg"].to_numpy()) >= 0)          # fines only grow
        assert np.all(cup["broken"].to_numpy() <= cup["fractures"].to_numpy())
    # all cups' fines: the sum of the cups' (fix kernel/breakage's vector against its array)
    raw = runs["weak"].table("breakage.txt")
    cols, rows = raw
    last = dict(zip(cols, rows[-1]))
    per_cup = sum(last[f"v_fines_cup{k}"] for k in range(1, 7))
    assert last["v_fines_all"] == pytest.approx(per_cup, rel=1e-5)        # the table has 6 digits
    fines = run.fines()
    assert (fines["removed_pct"] == fines["bran_pct"] + fines["fines_pct"]).all()
    assert fines["fines_pct"].iloc[-1] == last["v_fines_pct_all"]
    # the run's own deck reruns it with breakage on and the weak kernels
    deck = runs["weak"].file("deck/in.tadd")
    assert "variable breakage           index 1" in deck
    assert "variable fracture_energy    index 0.02" in deck


def test_the_weak_runs_mass_balance_closes_and_is_the_initial_mass(runs):
    # the fix's own closure of all cups (17 digits of the fix, 6 of the table): nothing unbooked
    cols, rows = runs["weak"].table("breakage.txt")
    assert all(abs(dict(zip(cols, r))["v_closure_all"]) < 1e-12 for r in rows)
    run = Run(runs["weak"].out)
    balance = run.mass_balance()
    assert (balance["brokens_kg"].iloc[-6:] > 0).any() and (balance["fines_kg"] > 0).any()
    pct = sum(balance[f"{q}_pct"] for q in Run.BALANCE)
    assert np.allclose(pct, 100.0, rtol=0, atol=1e-3)             # the table's 6 digits
    # wear_split.txt's initial mass is the kernels' booked initial mass, all cups
    mass0 = runs["weak"].table("wear_split.txt")
    last_split = dict(zip(mass0[0], mass0[1][-1]))
    cups = balance[balance["step"] == balance["step"].max()]
    assert last_split["v_mass0_all"] == pytest.approx(cups["mass0_kg"].sum(), rel=1e-5)
    # the report's breakage section: the balance and its assumptions
    text = report.write_report(runs["weak"].out, experiments.load(ROOT / "data" / "experiments"),
                               cups=[1]).read_text()
    section = text.split("## Kernel breakage", 1)[1].split("\n## ", 1)[0]
    assert "The miller's mass balance" in section and "left the mill (%)" in section
    assert "relative to assumed kernel strengths" in section and "a short run says little" in section


TADD_POST = Path(sys.executable).with_name("tadd-post")
WEAK = "strengthless_variety"


@pytest.fixture(scope="module")
def own_decks(tmp_path_factory):
    """A copy of decks/ with a grain of tadd-post grain new, which gives no kernel strength."""
    d = tmp_path_factory.mktemp("own") / "decks"
    shutil.copytree(ROOT / "decks", d)
    assert grain_command.main(["new", WEAK, "--tkw", "30", "--density", "1250",
                               "--seed-coat", "0.08", "--deck", str(d / "in.tadd")]) == 0
    text = (d / "grains" / f"{WEAK}.in").read_text()
    assert "grain_fracture_energy 0" in text and "-var breakage 1 refuses this grain" in text
    return d


def _tadd_post_run(decks, out, *words):
    return subprocess.run([str(TADD_POST), "run", "--deck", str(decks / "in.tadd"), "--dry-run",
                           "--out", str(out), *words],
                          cwd=ROOT, capture_output=True, text=True, errors="replace", timeout=600)


def test_a_grain_without_strength_is_refused_before_the_run_by_name(own_decks, tmp_path, tadd):
    cups = [f"cup1={WEAK}", "cup2=sorghum", "cup3=empty", "cup4=empty", "cup5=empty", "cup6=empty"]
    # tadd-post run's checks (the deck's, run before anything is written)
    proc = _tadd_post_run(own_decks, tmp_path / "a", *cups, "breakage=1")
    assert proc.returncode != 0
    assert f"-var breakage 1: grain {WEAK} of cup1 has no fracture energy" in proc.stdout + proc.stderr
    proc = _tadd_post_run(own_decks, tmp_path / "b", *cups, "breakage=1", "fracture_energy=242")
    assert proc.returncode != 0
    assert f"-var breakage 1: grain {WEAK} of cup1 has no damage coefficient" in proc.stdout + proc.stderr
    # without breakage the grain runs (a dry run: the checks pass)
    assert _tadd_post_run(own_decks, tmp_path / "c", *cups).returncode == 0
    # the deck alone stops in its checks, before the mill is built or a grain placed
    run = tadd("own", expect_ok=False, deck_dir=str(own_decks), cup1=WEAK, cup2="sorghum",
               cup3="empty", cup4="empty", cup5="empty", cup6="empty", breakage=1, **QUICK)
    assert f"grain {WEAK} of cup1 has no fracture energy" in run.output
    assert "Stage 1" not in run.output and not (run.out / "log.liggghts").exists()


def test_breakage_with_accelerated_wear_is_refused(tmp_path):
    proc = _tadd_post_run(ROOT / "decks", tmp_path / "s", "breakage=1", "wear_speedup=8")
    assert proc.returncode != 0
    assert "-var breakage 1 needs -var wear_speedup 1, got 8" in proc.stdout + proc.stderr
    assert _tadd_post_run(ROOT / "decks", tmp_path / "t", "breakage=1").returncode == 0
    assert _tadd_post_run(ROOT / "decks", tmp_path / "u", "wear_speedup=8").returncode == 0
