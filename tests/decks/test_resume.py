"""A run stopped mid-dehulling and resumed from its newest checkpoint (-var checkpoint_every S,
tadd-post run --resume RUN) ends with the same tables, byte for byte, as the same run not
stopped; bad checkpoint options and a folder without a checkpoint are refused by name."""
import filecmp
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from tadd_runner import QUICK, ROOT, run_tadd

from tadd_post import frontend

TADD_POST = Path(sys.executable).with_name("tadd-post")

# six cups of 15 grains, 1 s of dehulling, a checkpoint every 0.2 s (steps 14400, 20800,
# 27200 and 33600 after the clock's start at 8000: dt 3.125e-5 s); the stop after the first
# leaves the run 0.8 s to go, seconds of wall time
RESUMABLE = dict(QUICK, retention=1.0, output_every=0.05, dump_every=0.1, checkpoint_every=0.2)
CHECKPOINTS = [f"checkpoint_{s}.restart" for s in (14400, 20800, 27200, 33600)]
#: what a stopped and resumed run must end with as the run not stopped did
TABLES = ["removal.txt", "wear_split.txt", "contacts.txt", "sliding.txt", "forces.txt",
          "stages.txt", "grains_final.txt", "forces_final.txt"] + \
         [f"disk_cup{k}.txt" for k in range(1, 7)]


def _stopped_run(out):
    """tadd-post run with checkpoints, stopped by SIGTERM once its first checkpoint is
    written (mid-dehulling: 0.2 of 1 s)."""
    words = [f"{k}={v}" for k, v in RESUMABLE.items()]
    proc = subprocess.Popen([str(TADD_POST), "run", "--out", str(out), "--no-report", *words],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, errors="replace")
    latest = out / "restart" / "latest.txt"
    deadline = time.monotonic() + 600
    while not latest.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGTERM)
    said, _ = proc.communicate(timeout=120)
    return proc.returncode, said


@pytest.mark.liggghts
def test_a_stopped_run_resumes_to_the_tables_of_the_run_not_stopped(tmp_path):
    whole = run_tadd(tmp_path / "whole", **RESUMABLE)
    assert sorted(p.name for p in (whole.out / "restart").glob("*.restart")) == \
        CHECKPOINTS[2:]                                               # the newest two kept
    stopped = tmp_path / "stopped"
    rc, said = _stopped_run(stopped)
    assert rc == 128 + signal.SIGTERM, said                           # stopped, not finished
    assert "end" not in (stopped / "stages.txt").read_text()
    assert not (stopped / "grains_final.txt").exists()
    latest = (stopped / "restart" / "latest.txt").read_text()
    assert latest.splitlines()[1] in CHECKPOINTS

    proc = subprocess.run([str(TADD_POST), "run", "--resume", str(stopped), "--no-report"],
                          cwd=ROOT, capture_output=True, text=True, errors="replace",
                          timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "resume: " in proc.stdout and "stage 4/4 dehulling" in proc.stdout
    for name in TABLES:
        assert filecmp.cmp(whole.out / name, stopped / name, shallow=False), name
    last = sorted((whole.out / "dump").glob("grains_*.txt"), key=lambda p: int(p.stem[7:]))[-1]
    assert filecmp.cmp(last, stopped / "dump" / last.name, shallow=False), last.name
    # the tables do reach the end of the retention, past the checkpoint resumed from
    rows = [ln for ln in (stopped / "removal.txt").read_text().splitlines()
            if not ln.startswith("#")]
    assert [float(r.split()[1]) for r in rows] == pytest.approx(
        [0.05 * k for k in range(21)], abs=1e-9)
    assert not (stopped / "restart" / "part").exists()               # joined and removed
    assert (stopped / "restart" / "resumes.txt").read_text().startswith("resume ")


@pytest.mark.liggghts
@pytest.mark.parametrize("variables,message", [
    ({"checkpoint_every": -1}, "-var checkpoint_every must be >= 0 s, got -1"),
    ({"checkpoint_every": 0.07, "output_every": 0.05},
     "-var checkpoint_every must be 0 or a whole number of output intervals (-var output_every "
     "0.05 s), got 0.07"),
    ({"resume": 2}, "-var resume must be 0 or 1, got 2"),
    ({"resume": 1}, "-var resume 1 goes on with the dehulling of the run in"),
    ({"resume": 1, "checkpoint_every": 0.5},
     "holds no checkpoint (restart/latest.txt); a run writes them with -var checkpoint_every S"),
])
def test_bad_checkpoint_options_are_refused_by_name(tmp_path, variables, message):
    run = run_tadd(tmp_path / "bad", expect_ok=False, check_only=1, **variables)
    assert run.returncode != 0
    assert message in run.output


def test_resume_of_a_folder_without_a_checkpoint_is_refused(tmp_path):
    (tmp_path / "deck").mkdir()
    (tmp_path / "deck" / "in.tadd").write_text("# a run's deck\n")
    with pytest.raises(frontend.ResumeError, match=r"the run holds no checkpoint "
                                                   r"\(restart/latest.txt\)"):
        frontend.resume(tmp_path)
    with pytest.raises(frontend.ResumeError, match="not a run folder"):
        frontend.resume(tmp_path / "nothing")


def test_the_progress_of_a_resumed_run_counts_from_its_clock():
    # a resumed run's stage 4 starts at step 20800, 0.4 s into a 0.6 s retention at dt 3.125e-5
    # s: what is left is 0.2 s (6400 steps), not the whole retention from its first row
    plan = {"dt": 3.125e-5, "spinup": 0.1, "retention": 0.6, "min_consolidation": 0.05,
            "wear_speedup": 1.0}
    p = frontend.Progress(plan)
    p.feed("=== Resuming the run in runs/x at step 20800, 0.4 s into the dehulling ===")
    p.feed("=== Stage 4/4: dehulling at 1500 rpm for 0.6 s ===")
    p.feed("    Step       t_dehull    Atoms       pct_sorg       pct_mill ")
    p.feed("   20800            0.4       90          0.02           0.01 ")
    assert p.steps_left() == pytest.approx(0.2 / 3.125e-5)
    p.feed("   22400           0.45       90          0.03           0.02 ")
    assert p.steps_left() == pytest.approx(0.15 / 3.125e-5)
    assert "4/4 dehulling 0.45/0.6 s" in p.stage_text()


def _resume_tables():
    import importlib.util
    spec = importlib.util.spec_from_file_location("resume_tables",
                                                  ROOT / "decks" / "lib" / "resume_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


SCALAR = "# Time-averaged data for fix removal\n# TimeStep v_t_dehull v_pct_cup1\n"
VECTOR = ("# Time-averaged data for fix loads\n# TimeStep Number-of-rows\n"
          "# Row f_wear[1] f_wear[2]\n")


def _vector(step, value):
    return f"{step} 2\n1 1 {value}\n2 1 {value + 1}\n"


def test_the_tables_are_joined_at_the_checkpoint_and_through_a_second_resume(tmp_path):
    """The stopped run's rows up to the checkpoint's step, the resumed run's after it, for a
    row table and a vector one; a row the stop cut short is dropped; a resume that was itself
    stopped is joined first by the next; the clock ends on the checkpoint's time exactly."""
    rt = _resume_tables()
    (tmp_path / "restart").mkdir()
    # stopped after step 300 (checkpoint at 200), the row of 400 cut short by the stop
    (tmp_path / "removal.txt").write_text(
        SCALAR + "100 0 0.1\n200 0.5 0.2\n300 1 0.3\n400 1.5 0.")
    (tmp_path / "forces.txt").write_text(VECTOR + _vector(100, 1) + _vector(200, 2)
                                         + _vector(300, 3) + "400 2\n1 1 4\n")
    (tmp_path / "screen.txt").write_text("not a table\n")
    rt.start(tmp_path, 200, 0.6499999999999999, 3.125e-5)
    part = tmp_path / "restart" / "part"
    assert sorted(p.name for p in part.iterdir()) == ["clock.txt", "forces.txt", "from_step",
                                                      "removal.txt"]
    before, last = (part / "clock.txt").read_text().splitlines()[1:]
    assert int(before) == 199 and 199 * 3.125e-5 + float(last) == 0.6499999999999999
    # the resumed run writes its tables anew from its checkpoint; it is stopped after 400
    (tmp_path / "removal.txt").write_text(SCALAR + "200 0.5 0.2\n300 1 0.31\n400 1.5 0.41\n")
    (tmp_path / "forces.txt").write_text(VECTOR + _vector(200, 2) + _vector(300, 30)
                                         + _vector(400, 40))
    rt.start(tmp_path, 300, 0.9, 3.125e-5)           # the second resume, from step 300
    (tmp_path / "removal.txt").write_text(SCALAR + "300 1 0.31\n400 1.5 0.42\n500 2 0.52\n")
    (tmp_path / "forces.txt").write_text(VECTOR + _vector(300, 30) + _vector(400, 41)
                                         + _vector(500, 51))
    rt.join(tmp_path)
    assert not part.exists()
    assert (tmp_path / "removal.txt").read_text() == (
        SCALAR + "100 0 0.1\n200 0.5 0.2\n300 1 0.31\n400 1.5 0.42\n500 2 0.52\n")
    assert (tmp_path / "forces.txt").read_text() == (
        VECTOR + _vector(100, 1) + _vector(200, 2) + _vector(300, 30) + _vector(400, 41)
        + _vector(500, 51))
    assert (tmp_path / "screen.txt").read_text() == "not a table\n"
