"""A run stopped before the dehulling began gets a short report of what it reached, and the
set-up before the dehulling clock is not accelerated by wear_speedup."""

import shutil

import numpy as np
import pytest

from pp_paths import PAPER_DATA, RUN_SMALL
from tadd_post import cli, experiments, report
from tadd_post.errors import TaddPostError
from tadd_post.runs import Run


def _stopped_in_consolidation(tmp_path):
    """The fixture run as a run killed in its consolidation stage: no dehull_start_step in
    run_info.txt (decks/in.tadd appends it when the dehulling begins), stages.txt up to
    consolidation, no dump from step 10000 on, no grains_final.txt."""
    run = tmp_path / "stopped"
    shutil.copytree(RUN_SMALL, run)
    info = run / "run_info.txt"
    info.write_text("".join(l for l in info.read_text().splitlines(keepends=True)
                            if not l.startswith("dehull_start_step")))
    (run / "stages.txt").write_text("generation 0\nconsolidation 4000\n")
    for f in (run / "dump").glob("grains_*.txt"):
        if int(f.stem.split("_")[-1]) >= 10000:
            f.unlink()
    (run / "grains_final.txt").unlink()
    return run


def test_a_run_stopped_before_dehulling_reports_what_it_reached(tmp_path, capsys):
    run_dir = _stopped_in_consolidation(tmp_path)
    run = Run(run_dir)
    assert run.info.dehull_start_step is None
    assert run.removal().empty and list(run.removal().columns) == \
        ["step", "t_s", "cup", "grain", "pct_removed"]
    with pytest.raises(TaddPostError, match="stopped before the dehulling began"):
        run.retention_time([0])
    assert cli.main(["report", str(run_dir)]) == 0
    text = (run_dir / "report.md").read_text()
    assert "**This run stopped before the dehulling began**, in its consolidation stage" in text
    assert "| consolidation | 4000 | 0.04 |" in text
    # grains generated: the last snapshot's grains per cup, beside what run_info asked
    assert "(the last snapshot, step 8000)" in text
    assert "| 4 | millet | 4 | 4 |" in text and "| 1 | sorghum | 3 | 3 |" in text
    assert "| 8000 | 0.08 | 21 |" in text
    assert "Nothing removed." in text
    assert len(text.splitlines()) < 60


def test_snapshot_times_accelerate_only_the_dehulling(run_copy):
    info = run_copy / "run_info.txt"
    info.write_text(info.read_text() + "wear_speedup 16\n")
    run = Run(run_copy)
    start, dt = run.info.dehull_start_step, run.info.dt
    # 5000 steps of set-up before the clock: 0.05 s simulated, not 16 x 0.05 s
    t = run.retention_time([start - 5000, start, start + 2000])
    np.testing.assert_allclose(t, [-5000 * dt, 0.0, 2000 * dt * 16])
    from tadd_post import plots
    assert plots.snapshot_label(start - 5000, run.retention_time) == \
        f"step {start - 5000}  (0.05 s before dehulling)"
