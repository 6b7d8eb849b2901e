"""Run decks/in.tadd through build/liggghts-abrasion with -var options."""
import os
import subprocess
from pathlib import Path

import pytest

from tadd_post import launch, readers

ROOT = Path(__file__).resolve().parents[2]
LAUNCHER = launch.LAUNCHER

# short runs: few grains, a short consolidation, a few ms of dehulling
QUICK = {"grains": 15, "min_consolidation": 0.05, "max_consolidation": 0.1,
         "retention": 0.005, "output_every": 0.001, "dump_every": 0.0025}


class DeckRun:
    def __init__(self, proc, out):
        self.returncode = proc.returncode
        self.output = proc.stdout + proc.stderr
        self.out = out

    def file(self, name):
        return (self.out / name).read_text(errors="replace")

    def table(self, name):
        """A fix ave/time table as (columns, rows of floats), read by tadd_post.readers."""
        df = readers.read_ave_time(self.out / name)
        return list(df.columns), df.astype(float).values.tolist()

    def grains(self, name):
        """The last snapshot of a dump custom file, one dict per grain (tadd_post.readers)."""
        df = readers.read_dump(self.out / name)
        last = df[df["step"] == df["step"].max()].drop(columns="step")
        return last.to_dict("records")


def run_tadd(out, np=1, expect_ok=True, timeout=900, deck="decks/in.tadd", **variables):
    # the command of make run, sweeps and bench (tadd_post.launch); oversubscribe: np 2 on a
    # one-core CI machine; deck: another mill's (make meshes N_CUPS=N writes it beside them)
    cmd = launch.command(deck, out, variables, np=np, oversubscribe=True)
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, errors="replace",
                          timeout=timeout, env=dict(os.environ))
    run = DeckRun(proc, Path(out))
    if expect_ok:
        assert run.returncode == 0, f"{deck} failed:\n{run.output[-3000:]}"
    return run


@pytest.fixture(scope="module")
def tadd(tmp_path_factory):
    """run(name, np=1, **vars) -> DeckRun, each in its own output folder."""
    assert LAUNCHER.exists(), f"{LAUNCHER} missing: run 'make build' first"
    base = tmp_path_factory.mktemp("tadd")

    def run(name, np=1, expect_ok=True, deck="decks/in.tadd", **variables):
        return run_tadd(base / name, np=np, expect_ok=expect_ok, deck=deck, **variables)

    return run
