"""The model of the experiment (postproc/tadd_post/model/experiment.toml) is the one place an
option, a grain key or an output column is added: a copy of the model with one of each added,
generated into a copy of the deck, and the deck, tadd-post run --list and the readers take
them."""
import os
import shutil
import subprocess
import sys

import pytest

from tadd_post import launch, model
from tadd_post.model import generate
from tadd_post.runs import Run
from tadd_runner import QUICK, ROOT

#: every test here runs LIGGGHTS (make test-fast leaves them out)
pytestmark = pytest.mark.liggghts

NEW_OPTION = '''
[[option]]
name = "bed_tilt"
default = "0.25"
unit = "rad"
meaning = "an option added to the model in a test"
check = { ge = "0", lt = "1.5" }
run_info = true
'''
NEW_GRAIN_KEY = '''
[[grain_key]]
name = "grain_hardness"
unit = "Pa"
meaning = "a grain key added to the model in a test"
default = "3e8"
range = ["0", "1e10"]
'''
# a column added to every cup's disk_cup{k}.txt: the count of grains on the disk once more,
# as the variable each cup's block of the deck defines beside it
NEW_COLUMN = ('  { name = "c_top_cup{k}", unit = "m", quantity = "top_m", meaning = "the highest '
              'grain centre" },\n')
ADDED_COLUMN = ('  { name = "v_disk_contacts_cup{k}", unit = "grains", quantity = "overlap_again", '
                'meaning = "added in a test" },\n')


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """A copy of the deck, generated from a copy of the model with one option, one grain key
    and one output column added (each by one edit of the model)."""
    root = tmp_path_factory.mktemp("model")
    shutil.copytree(ROOT / "decks", root / "decks")
    text = model.MODEL.read_text()
    assert NEW_COLUMN in text
    text = text.replace(NEW_COLUMN, NEW_COLUMN + ADDED_COLUMN, 1)
    text = text.replace("\n[[grain_key]]", NEW_OPTION + NEW_GRAIN_KEY + "\n[[grain_key]]", 1)
    path = root / "experiment.toml"
    path.write_text(text)
    changed = generate.write(model.load(path), root)
    assert "decks/in.tadd" in changed
    return root, path


def _run(root, out, expect_ok=True, **variables):
    variables = dict(variables, deck_dir=root / "decks", mesh_dir=ROOT / "build" / "meshes")
    cmd = launch.command(root / "decks" / "in.tadd", out, variables)
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, errors="replace",
                          timeout=900)
    output = proc.stdout + proc.stderr
    if expect_ok:
        assert proc.returncode == 0, output[-3000:]
    return proc.returncode, output


def test_a_new_option_is_checked_by_the_deck(generated, tmp_path):
    root, _ = generated
    rc, _ = _run(root, tmp_path / "a", check_only=1, bed_tilt=0.5)
    assert rc == 0
    rc, output = _run(root, tmp_path / "b", expect_ok=False, check_only=1, bed_tilt=2)
    assert rc != 0 and "-var bed_tilt must be in [0, 1.5) rad, got 2" in output
    # the grain key's default is in the deck's defaults of a preset (and LIGGGHTS takes it)
    assert "variable grain_hardness equal 3e8" in (root / "decks" / "lib" / "grain_defaults.in").read_text()


def test_a_new_option_is_listed_by_tadd_post_run(generated):
    root, path = generated
    tadd_post = ROOT / "build" / "venv" / "bin" / "tadd-post"
    proc = subprocess.run([str(tadd_post), "run", "--list", "--deck", str(root / "decks" / "in.tadd")],
                          capture_output=True, text=True, env=dict(os.environ, TADD_MODEL=str(path)))
    assert proc.returncode == 0, proc.stderr
    line = next(l for l in proc.stdout.splitlines() if "bed_tilt" in l)
    assert "0.25" in line and "added to the model in a test" in line


def test_a_new_option_and_column_reach_the_run_folder_and_its_readers(generated, tmp_path,
                                                                    monkeypatch):
    root, path = generated
    out = tmp_path / "run"
    _run(root, out, **dict(QUICK, retention=0.02, output_every=0.01, cup2="empty", bed_tilt=0.75))
    run = Run(out)
    assert run.info.extra["bed_tilt"] == "0.75"
    assert run.manifest is not None
    counts = run.disk_counts()
    assert "overlap_again" in set(counts["quantity"])
    # the added column is the count of grains overlapping the disk, sampled as overlap is
    both = counts.pivot_table(index=["cup", "step"], columns="quantity", values="value")
    assert (both["overlap_again"] == both["overlap"]).all() and len(both)
    # the preset reader takes the new grain key, with its default for a preset without it
    monkeypatch.setenv(model.ENV, str(path))
    from tadd_post import deck
    assert deck.preset("sorghum", root / "decks" / "in.tadd")["grain_hardness"] == 3e8
