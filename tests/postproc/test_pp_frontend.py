"""tadd_post.frontend: the checks, the output folder and the progress of tadd-post run; the runs themselves are in tests/decks/test_user_day.py."""

import datetime as dt
import io

import pytest

from tadd_post import deck, frontend

PLAN = {"dt": 1e-5, "spinup": 0.1, "retention": 60.0, "min_consolidation": 0.2,
        "wear_speedup": 1.0}
THERMO = "    Step           Time    Atoms           vmax           lost "
DEHULL = ("    Step       t_dehull    Atoms       pct_sorg       pct_mill        wear[2]"
          "        wear[5]        wear[6]           lost ")


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_assignments_and_duplicates():
    got = frontend.parse_assignments([("retention", "30")], ["cup4=empty", "rpm=1000"])
    assert got == {"retention": "30", "cup4": "empty", "rpm": "1000"}
    with pytest.raises(frontend.OptionError, match="-var rpm given twice \\(1000 and 900\\)"):
        frontend.parse_assignments([("rpm", "1000")], ["rpm=900"])
    with pytest.raises(frontend.OptionError, match="expected NAME=VALUE"):
        frontend.parse_assignments([], ["retention"])


def test_misspelled_option_is_refused_with_a_suggestion():
    options = deck.options()
    with pytest.raises(frontend.OptionError,
                       match="-var retension: in.tadd has no such option; did you mean retention"):
        frontend.check_names({"retension": "5"}, options, deck.DECK)
    with pytest.raises(frontend.OptionError, match="no such option; 'tadd-post run --list'"):
        frontend.check_names({"zzzz": "5"}, options, deck.DECK)
    with pytest.raises(frontend.OptionError, match="-var out: use --out"):
        frontend.check_names({"out": "x"}, options, deck.DECK)
    frontend.check_names({"retention": "5", "cup1": "millet"}, options, deck.DECK)


def test_fresh_out_dir_never_reuses_a_folder(tmp_path):
    when = dt.datetime(2026, 5, 4, 13, 2, 1)
    a = frontend.fresh_out_dir(tmp_path, "tadd", when)
    assert a == tmp_path / "tadd-20260504-130201"
    a.mkdir()
    b = frontend.fresh_out_dir(tmp_path, "tadd", when)
    assert b == tmp_path / "tadd-20260504-130201-2"
    with pytest.raises(frontend.OptionError, match="--name 'a b'"):
        frontend.fresh_out_dir(tmp_path, "a b", when)


def _row(step, *values):
    return f"{step:8d} " + " ".join(f"{v:14g}" for v in values)


def test_progress_through_the_four_stages():
    clock = Clock()
    p = frontend.Progress(PLAN, clock=clock)
    assert p.stage_text() == "starting" and p.eta() is None
    p.feed("=== Stage 1/4: generation of 549 grains in the cups ===")
    p.feed(THERMO)
    p.feed(_row(0, 0, 549, 0, 0))
    p.feed("=== Stage 2/4: consolidation on the still disk ===")
    p.feed(THERMO)
    clock.now = 10.0
    p.feed(_row(1, 1e-5, 549, 0.5, 0))
    clock.now = 20.0
    p.feed(_row(5001, 0.05, 549, 0.01, 0))
    # 5000 steps in 10 s: 500 steps/s; left at least 0.15 s of consolidation, spin-up, 60 s
    assert p.steps_per_second() == pytest.approx(500.0)
    assert p.eta() == pytest.approx((15000 + 10000 + 6e6) / 500.0)
    assert "2/4 consolidation 0.05 s" in p.stage_text()
    assert "ETA >= " in p.line()
    p.feed("=== Stage 3/4: the disk spins up to 1500 rpm in 0.1 s ===")
    p.feed(THERMO)
    clock.now = 30.0
    p.feed(_row(30001, 0.3, 549, 1.0, 0))
    clock.now = 40.0
    p.feed(_row(35001, 0.35, 549, 1.0, 0))
    # no output_every in the plan: the wait on the still disk is said, not counted
    assert p.stage_text() == ("3/4 spin-up 0.05 s (up to one output interval waiting on the "
                              "still disk, then 0.1 s)")
    p.feed("=== Stage 4/4: dehulling at 1500 rpm for 60 s ===")
    p.feed(DEHULL)
    clock.now = 100.0
    p.feed(_row(40100, 0, 549, 0.004, 0.0035, 0.0038, 20, 3.4e6, 0))
    clock.now = 200.0
    p.feed(_row(1240100, 12, 549, 0.52, 0.47, 0.5, 20, 3.4e6, 0))
    assert p.stage_text() == "4/4 dehulling 12/60 s, removed sorghum 0.52 %, millet 0.47 %"
    left = 6e6 - 1.2e6
    rate = p.steps_per_second()
    assert p.eta() == pytest.approx(left / rate)
    assert p.fraction() == pytest.approx(1240100 / (1240100 + left))
    line = p.line(width=10)
    assert line.startswith("[" + "#" * round(10 * p.fraction()))
    assert "wall 3:20" in line and "ETA >=" not in line
    p.feed("=== Done: 60 s of dehulling at 1500 rpm. ===")
    assert p.fraction() == 1.0
    assert p.stage_text() == "done, removed sorghum 0.52 %, millet 0.47 %"


def test_progress_names_experiment_time_when_wear_is_accelerated():
    p = frontend.Progress(dict(PLAN, retention=15.0, wear_speedup=16.0), clock=Clock())
    p.feed("=== Stage 4/4: dehulling at 1500 rpm for 15 s ===")
    p.feed(DEHULL)
    p.feed(_row(100, 3, 549, 0.1, 0.1, 0.1, 20, 3e6, 0))
    assert "4/4 dehulling 3/15 s (experiment 48/240 s)" in p.stage_text()


def test_follow_without_a_terminal_prints_a_line_per_stage():
    lines = ["=== Stage 1/4: generation ===\n", THERMO + "\n", _row(0, 0, 9, 0, 0) + "\n",
             "ERROR: something named\n", "=== Stage 4/4: dehulling ===\n", DEHULL + "\n",
             _row(100, 0.001, 9, 0.1, 0.1, 0.1, 2, 1e6, 0) + "\n",
             _row(200, 0.002, 9, 0.2, 0.2, 0.2, 2, 1e6, 0) + "\n"]

    class Proc:
        stdout = iter(lines)

    out, screen = io.StringIO(), []
    frontend.follow(Proc(), frontend.Progress(dict(PLAN, retention=0.002), clock=Clock()),
                    screen, out, tty=False, every_s=1e9)
    text = out.getvalue().splitlines()
    assert screen == lines
    assert "ERROR: something named" in text
    assert sum("1/4 generation" in l for l in text) == 2    # what it is, then how far
    assert "stage 1/4 generation: the grains are placed in the cups" in text
    assert "stage 4/4 dehulling: the disk at speed abrades the grains; the retention clock " \
        "runs" in text
    # one line per stage, at its first thermo row, not one per row
    rows = [l for l in text if "4/4 dehulling" in l and not l.startswith("stage ")]
    assert rows == [l for l in rows
                    if "4/4 dehulling 0.001/0.002 s, removed sorghum 0.1 %, millet 0.1 %" in l]
    assert len(rows) == 1


def test_the_spin_up_counts_its_wait_on_the_still_disk():
    """decks/in.tadd waits on the still disk until the clock can start on a multiple
    of output_every, then ramps over spinup: stage 3 is both, and says so."""
    plan = dict(PLAN, output_every=0.5, rpm=1500.0)
    p = frontend.Progress(plan, clock=Clock())
    p.feed("=== Stage 3/4: the disk spins up to 1500 rpm in 0.1 s ===")
    p.feed(THERMO)
    p.feed(_row(30001, 0.3, 549, 1.0, 0))
    # the ramp's 10000 steps would end at 40001: the clock waits for step 50000, so 9999
    # steps (0.09999 s) are spent still first
    out_steps, ramp = 50000, 10000
    wait = out_steps * -(-(30001 + ramp) // out_steps) - (30001 + ramp)
    assert p.wait_steps() == wait == 9999
    p.feed(_row(35001, 0.35, 549, 1.0, 0))
    assert p.stage_text() == "3/4 spin-up: waiting 0.05/0.1 s on the still disk, then 0.1 s " \
        "to 1500 rpm"
    assert p.steps_left() == pytest.approx(wait + ramp - 5000 + 60.0 / 1e-5)
    p.feed(_row(45000, 0.45, 549, 1.0, 0))
    assert p.stage_text() == "3/4 spin-up: 0.05/0.1 s to 1500 rpm (after 0.1 s waiting on " \
        "the still disk)"


def test_the_progress_is_redrawn_while_the_run_prints_nothing():
    """A run silent for seconds (one long dehulling run command) still moves the wall clock on
    the terminal's line, every redraw_s."""
    import subprocess
    import sys
    code = ("import time; print('=== Stage 4/4: dehulling ===', flush=True); "
            "time.sleep(1.6); print('=== Done ===', flush=True)")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    out, screen = io.StringIO(), []
    frontend.follow(proc, frontend.Progress(PLAN), screen, out, tty=True, redraw_s=0.4)
    proc.wait()
    assert screen == ["=== Stage 4/4: dehulling ===\n", "=== Done ===\n"]
    redraws = [l for l in out.getvalue().split("\r") if l.startswith("[") and "4/4 dehulling" in l]
    assert len(redraws) >= 3, out.getvalue()
    assert "wall " in redraws[-1]


def test_no_eta_from_a_step_or_two():
    clock = Clock()
    p = frontend.Progress(PLAN, clock=clock)
    p.feed("=== Stage 1/4: generation ===")
    p.feed(THERMO)
    p.feed(_row(0, 0, 9, 0, 0))
    clock.now = 0.01
    p.feed(_row(1, 1e-5, 9, 0, 0))
    assert p.steps_per_second() is None and p.eta() is None and "ETA -" in p.line()


def test_the_plan_takes_the_time_step_of_the_speed_preset_asked_for():
    # the progress counts steps: with -var speed reference the run has the reference's dt
    options = deck.options()
    reference = deck.speed_preset("reference")
    assert frontend.plan_of(options, {})["dt"] == float(options["dt"].default)
    assert frontend.plan_of(options, {"speed": "reference"})["dt"] == float(reference["dt"])
    assert float(reference["dt"]) != float(options["dt"].default)
    # a -var dt beats the preset
    assert frontend.plan_of(options, {"speed": "reference", "dt": "3e-6"})["dt"] == 3e-6
    with pytest.raises(deck.DeckError, match="speed turbo"):
        frontend.plan_of(options, {"speed": "turbo"})


@pytest.mark.liggghts
def test_a_folder_holding_a_run_is_refused_in_tadd_post_runs_words(tmp_path):
    """The deck's refusal told tadd-post run users '-var overwrite 1', a direct deck run's
    option; tadd-post run sets it from --overwrite."""
    out = tmp_path / "old"
    out.mkdir()
    (out / "stages.txt").write_text("generation 0\n")
    with pytest.raises(frontend.OptionError) as exc:
        frontend.run({}, out=out, dry_run=True, stream=io.StringIO())
    said = str(exc.value)
    assert said == (f"--out {out.resolve()} holds a previous run (stages.txt): give another "
                    "--out (or --name for a fresh folder), or --overwrite to replace it")
    # predict offers its own way out; other refusals of the deck pass as they are
    assert frontend.tadd_post_words(f"-var out {out} holds a previous run (dump/): give another "
                                    "-var out, or -var overwrite 1 to replace it", "use --reuse") \
        == f"--out {out} holds a previous run (dump/): use --reuse"
    assert frontend.tadd_post_words("-var rpm must be > 0 rev/min, got -5") == \
        "-var rpm must be > 0 rev/min, got -5"
    # --overwrite: the deck's check lets it through
    code, _ = frontend.run({}, out=out, overwrite=True, dry_run=True, stream=io.StringIO())
    assert code == 0
