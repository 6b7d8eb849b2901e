"""tadd_post.model: the model of the experiment, the deck files generated from it, and the run
folders read by it (tests/decks/test_model_deck.py runs a deck generated from a changed model)."""
import math
import re
import shutil

import pandas as pd
import pytest

from tadd_post import deck, model, runs
from tadd_post.errors import FileFormatError
from tadd_post.model import flat, generate
from tadd_post.model.__main__ import main

from pp_paths import REPO as ROOT

FIXTURE = ROOT / "tests" / "postproc" / "fixtures" / "run_small"


def test_the_committed_generated_files_are_the_models():
    assert generate.stale(model.default(), ROOT) == []
    assert main(["--check", "--root", str(ROOT)]) == 0


def test_a_generated_file_edited_by_hand_is_found(tmp_path, capsys):
    generated = generate.files(model.default(), ROOT)
    for rel in generated:
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / rel, tmp_path / rel)
    assert generate.stale(model.default(), tmp_path) == []
    checks = tmp_path / "decks" / "lib" / "checks.in"
    checks.write_text(checks.read_text().replace('"${rpm} > 0"', '"${rpm} >= 0"'))
    assert generate.stale(model.default(), tmp_path) == ["decks/lib/checks.in"]
    assert main(["--check", "--root", str(tmp_path)]) == 1
    assert "decks/lib/checks.in: differs from the model" in capsys.readouterr().out
    # and a model changed without regenerating: its files differ from the committed ones
    text = model.MODEL.read_text().replace('name = "rpm"\ndefault = "1500"', 'name = "rpm"\ndefault = "1000"')
    changed = tmp_path / "experiment.toml"
    changed.write_text(text)
    assert "decks/in.tadd" in generate.stale(model.load(changed), ROOT)


def test_the_checks_say_what_the_deck_says():
    text = (ROOT / "decks" / "lib" / "checks.in").read_text()
    # one check of each kind, with its message as the deck has always given it
    assert 'require "${dt} > 0 && ${dt} <= 5e-5" "-var dt must be in (0, 5e-5] s, got ${dt}"' in text
    assert ('require "${cut_x} > -0.1 && ${cut_x} < 0.1" "-var cut_x must be between -0.1 and 0.1 m '
            "(half the width of the mill), got ${cut_x}\"") in text
    assert ('require one_of ${wear_per} distance step time "-var wear_per must be distance, step or '
            'time, got ${wear_per}"') in text
    assert 'require "${wear_every} == ${wear_every_whole}"' in text
    assert '"${min_consolidation} >= 0.05 && ${max_consolidation} >= ${min_consolidation}"' in text


@pytest.mark.parametrize("edit,message", [
    (('check = { gt = "0" }\nrun_info = true\n\n[[option]]\nname = "retention"',
      'check = { gt = "0", ge = "1" }\nrun_info = true\n\n[[option]]\nname = "retention"'),
     "option rpm: check gives both gt and ge"),
    (('name = "rpm"\ndefault = "1500"', 'name = "rpm"\ndefault = "1500"\nrange = 3'),
     "option rpm: unknown key"),
    (('check = { ge = "0", note = "0 = no rolling resistance" }',
      'check = { ge = "zero", note = "0 = no rolling resistance" }'),
     "option rolling_mu: check ge should be a number, found 'zero'"),
    (('name = "grain_tau"\nunit = "s"', 'name = "grain_tau"\nrequired = true\nunit = "s"'),
     "grain key grain_tau: either required = true or a default"),
])
def test_a_bad_model_is_refused_naming_what(tmp_path, edit, message):
    text = model.MODEL.read_text()
    assert edit[0] in text
    path = tmp_path / "experiment.toml"
    path.write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(FileFormatError, match=re.escape(message)):
        model.load(path)


def test_run_info_keys_are_the_decks_in_its_order():
    text = (ROOT / "decks" / "in.tadd").read_text()
    keys = [k for k in re.findall(r'^print "(\w+) \S+" append \$\{out\}/run_info.txt$', text, re.M)
            if not re.fullmatch(r"(cup|grains_cup|hull_cup|shear_modulus_cup)\d+", k)]
    assert keys == [o.info_key for o in model.default().options.values() if o.run_info] + [
        "cup_phase_deg", "dehull_start_step"]
    assert deck.RUN_INFO_KEYS[-1] == "dehull_start_step" and "scale" in deck.RUN_INFO_KEYS


def test_adding_a_grain_key_is_one_place(tmp_path, monkeypatch):
    shutil.copytree(ROOT / "decks", tmp_path / "decks")
    text = model.MODEL.read_text().replace("\n[[grain_key]]", '''
[[grain_key]]
name = "grain_oil"
unit = ""
meaning = "oil mass fraction"
required = true
range = ["0", "1"]
''' + "\n[[grain_key]]", 1)
    path = tmp_path / "experiment.toml"
    path.write_text(text)
    generate.write(model.load(path), tmp_path)
    assert "`grain_oil` | oil mass fraction" in (tmp_path / "decks" / "grains" / "README.md").read_text()
    monkeypatch.setenv(model.ENV, str(path))
    d = tmp_path / "decks" / "in.tadd"
    with pytest.raises(FileFormatError, match="missing grain_oil"):
        deck.preset("sorghum", d)
    g = tmp_path / "decks" / "grains" / "sorghum.in"
    g.write_text(g.read_text() + "variable grain_oil equal 0.03\n")
    assert deck.preset("sorghum", d)["grain_oil"] == 0.03


def test_the_grain_readme_table_is_the_models():
    text = (ROOT / "decks" / "grains" / "README.md").read_text()
    for key in model.default().grain_keys:
        assert f"| `{key}` |" in text
        assert re.search(rf"^variable\s+{key}\s", (ROOT / "decks" / "grains" / "sorghum.in").read_text(), re.M)


def test_a_run_folder_without_a_manifest_reads_by_the_model():
    assert not (FIXTURE / "manifest.txt").exists()
    run = runs.Run(FIXTURE)
    assert run.manifest is None and run.provenance() is None
    layout = model.default().outputs["wear_split.txt"].columns
    assert [c for c, _, _ in run.columns("wear_split.txt")] == [c.name for c in layout][1:]
    assert [c for c, _, _ in run.columns("disk_cup{k}.txt", 2)] == [c.format(k=2) for c in runs.DISK_COLUMNS]
    assert set(run.wear_split()["source"]) == {"disk", "cup walls", "cover plate", "grain-grain"}
    assert len(run.sliding()) and len(run.final_grains()) and len(run.removal())


def test_a_manifest_says_which_columns_the_readers_take(tmp_path):
    run_dir = tmp_path / "run"
    shutil.copytree(FIXTURE, run_dir)
    (run_dir / "manifest.txt").write_text(
        "# a manifest of wear_split.txt without the walls' columns\n"
        "file wear_split.txt ave/time\n"
        "column wear_split.txt TimeStep step step\n"
        "column wear_split.txt v_t_dehull s t_s\n"
        "column wear_split.txt v_removed_disk kg disk\n"
        "column wear_split.txt v_removed_grains kg grains\n"
        "column wear_split.txt v_mass0_all kg mass0\n")
    run = runs.Run(run_dir)
    assert run.manifest.files["wear_split.txt"] == "ave/time"
    split = run.wear_split()
    assert set(split["source"]) == {"disk", "grain-grain"}
    # the shares are of what the manifest's sources removed
    last = split[split["step"] == split["step"].max()]
    assert last["share_pct"].sum() == pytest.approx(100.0)
    (run_dir / "manifest.txt").write_text("column wear_split.txt v_removed_belt kg belt\n")
    with pytest.raises(FileFormatError, match="missing column\\(s\\) v_removed_belt"):
        runs.Run(run_dir).wear_split()
    (run_dir / "manifest.txt").write_text("columns wear_split.txt\n")
    with pytest.raises(FileFormatError, match="manifest.txt, line 1: expected 'file NAME KIND'"):
        runs.Run(run_dir).wear_split()


def test_the_report_says_what_the_run_ran(tmp_path):
    from tadd_post import report
    run_dir = tmp_path / "run"
    shutil.copytree(FIXTURE, run_dir)
    assert "has no `provenance.txt`" in report.provenance_lines(runs.Run(run_dir))[0]
    digest = "ab" * 32
    (run_dir / "provenance.txt").write_text(f"commit 0123abc\ndirty yes\nsha256 {digest} deck/in.tadd\n"
                                            f"sha256 {'cd' * 32} meshes/disk.stl\n")
    line = report.provenance_lines(runs.Run(run_dir))[0]
    assert "commit `0123abc`, with changes not committed" in line
    assert f"sha256 `{digest[:16]}`" in line and "2 files hashed" in line
    (run_dir / "provenance.txt").write_text("dirty no\n")
    with pytest.raises(FileFormatError, match="no 'commit' line"):
        runs.Run(run_dir).provenance()


def test_importing_the_package_reads_no_model(tmp_path):
    """Every module of tadd_post imports with TADD_MODEL naming a file that is not there: none
    reads the model when imported, so a TADD_MODEL set later counts."""
    import subprocess
    import sys
    code = ("import importlib, pkgutil, tadd_post\n"
            "names = [m.name for m in pkgutil.walk_packages(tadd_post.__path__, 'tadd_post.')]\n"
            "for n in names:\n"
            "    importlib.import_module(n)\n"
            "print(len(names))\n")
    env = dict(__import__("os").environ, **{model.ENV: str(tmp_path / "no_model.toml")})
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert int(r.stdout) > 40     # every subpackage's modules, not an empty walk


def test_a_model_named_after_the_import_counts(tmp_path, monkeypatch):
    """TADD_MODEL set after tadd_post.deck, runs and report were imported: the values they
    take from the model are the new model's."""
    from tadd_post import report
    before = (deck.N_CUPS, deck.RUN_INFO_KEYS, runs.DISK_COLUMNS, runs.WEAR_SOURCES,
              report.RUN_INFO_OPTION)
    text = model.MODEL.read_text()
    for old, new in (("default_n_cups = 6", "default_n_cups = 4"),
                     ('label = "cup walls"', 'label = "walls of the cups"'),
                     ('run_info_key = "scale"', 'run_info_key = "abrasive_scale"')):
        assert old in text
        text = text.replace(old, new, 1)
    path = tmp_path / "experiment.toml"
    path.write_text(text)
    monkeypatch.setenv(model.ENV, str(path))
    assert deck.N_CUPS == 4 != before[0]
    assert "abrasive_scale" in deck.RUN_INFO_KEYS and "scale" not in deck.RUN_INFO_KEYS
    assert "walls of the cups" in runs.WEAR_SOURCES.values()
    assert "cup walls" in before[3].values()
    assert report.RUN_INFO_OPTION["abrasive_scale"] == before[4]["scale"]
    assert runs.DISK_COLUMNS == before[2]
    assert set(runs.Run(FIXTURE).wear_split()["source"]) == {"disk", "walls of the cups",
                                                            "cover plate", "grain-grain"}
    monkeypatch.delenv(model.ENV)
    assert deck.N_CUPS == before[0] and "cup walls" in runs.WEAR_SOURCES.values()


def test_the_readers_take_every_column_by_its_name_in_the_model(tmp_path, monkeypatch):
    """A model that names the fix's per-grain columns and the tables' columns otherwise, with a
    run folder written by it: the readers and the analysis give the same numbers."""
    from tadd_post import analysis
    renames = {"f_wear[1]": "f_wear[11]", "f_wear[3]": "f_wear[13]", "f_wear[2]": "f_wear[12]",
               "v_t_dehull": "v_t_retention", "v_pct_cup{k}": "v_removed_pct_cup{k}",
               "v_removed_disk": "v_bran_disk", "v_mass0_all": "v_mass_start",
               "v_shear_stress": "v_tau_mean"}
    text = model.MODEL.read_text()
    for old, new in renames.items():
        assert f'name = "{old}"' in text
        text = text.replace(f'name = "{old}"', f'name = "{new}"')
    path = tmp_path / "experiment.toml"
    path.write_text(text)
    run_dir = tmp_path / "run"
    shutil.copytree(FIXTURE, run_dir)
    for f in list(run_dir.glob("*.txt")) + list((run_dir / "dump").glob("*.txt")):
        body = f.read_text()
        for old, new in renames.items():
            if "{k}" in old:
                body = re.sub(re.escape(old.replace("{k}", "")) + r"(\d+)",
                              new.replace("{k}", "") + r"\1", body)
            else:
                body = re.sub(re.escape(old) + r"(?![\w\[])", new, body)
        f.write_text(body)
    before = runs.Run(FIXTURE)
    want = (before.removal(), before.wear_split(), before.sliding(),
            analysis.final_removal(before.final_grains()), before.grain_removal())
    with pytest.raises(FileFormatError):      # the renamed folder is not the package model's
        runs.Run(run_dir).removal()
    monkeypatch.setenv(model.ENV, str(path))
    after = runs.Run(run_dir)
    got = (after.removal(), after.wear_split(), after.sliding(),
           analysis.final_removal(after.final_grains()), after.grain_removal())
    for w, g in zip(want, got):
        pd.testing.assert_frame_equal(w.reset_index(drop=True), g.reset_index(drop=True))
    assert (got[3]["hull_left_pct"] > 0).all()


def test_the_most_cups_of_a_mill_is_the_models_alone(tmp_path):
    """The cup-count limit is the model's cup{k} max: the deck's check (decks/in.tadd), make
    meshes' (meshes/limits.mk) and the seeds table are generated from it; no hand-written file
    of the deck or the meshes says a number of its own."""
    m = model.default()
    assert m.max_cups == 12
    assert f"cup7 .. cup{m.max_cups} must stay empty" in (ROOT / "decks" / "in.tadd").read_text()
    assert f"MAX_CUPS := {m.max_cups}" in (ROOT / "meshes" / "limits.mk").read_text()
    assert "n > $(MAX_CUPS)" in (ROOT / "meshes" / "meshes.mk").read_text()
    path = tmp_path / "experiment.toml"
    path.write_text(model.MODEL.read_text().replace("max = 12 }", "max = 8 }", 1))
    eight = generate.files(model.load(path), ROOT)
    assert "cup7 .. cup8 must stay empty" in eight["decks/in.tadd"]
    assert "MAX_CUPS := 8" in eight["meshes/limits.mk"]
    assert "seed_cup8 " in eight["decks/lib/seeds.in"] and "seed_cup9 " not in eight["decks/lib/seeds.in"]


def test_the_dehuller_slice_takes_its_options_and_columns_from_the_model():
    """decks/dehuller/in.slice defines no option of its own: every -var default is in the
    generated options.in, every check the model declares in checks.in, the columns of its
    tables in columns.in; the slice includes each."""
    d = model.default().deck("dehuller")
    source = (ROOT / d.file).read_text()
    by_hand = re.findall(r"^variable\s+(\w+)\s+index\b", source, re.M)
    assert by_hand == ["deck_dir"]        # needed to find the generated files
    options = (ROOT / d.lib / "options.in").read_text()
    for o in d.options.values():
        if not o.default_from:
            assert re.search(rf"^variable {o.name}\s+index {re.escape(o.default)}$", options, re.M)
    for name in ("options", "checks", "columns", "run_info", "out_clean"):
        assert f"include ${{deck_dir}}/dehuller/{name}.in" in source
    checks = (ROOT / d.lib / "checks.in").read_text()
    assert ('require "${rpm} > 0 && ${rpm} <= 3000" "-var rpm must be in (0, 3000] rev/min '
            '(the disc tips at 39 m/s), got ${rpm}"') in checks
    assert 'require "${kernels} == ${kernels_whole}"' in checks
    # the tables' fix lines take the model's columns, none written by hand
    assert "${columns_removal} file ${out}/removal.txt" in source
    assert "${columns_torque} file ${out}/torque.txt" in source
    fixes = [line for line in source.splitlines() if re.match(r"fix (removal|torque) ", line)]
    assert len(fixes) == 2 and not any("f_disc_1[4]" in f or "f_wear[1]" in f for f in fixes)
    columns = (ROOT / d.lib / "columns.in").read_text()
    removal = [c.name for c in d.output("removal.txt").columns][1:]
    assert f'variable columns_removal string "{" ".join(removal)}"' in columns
    assert d.column("removal.txt", "disc_1_kg") == "f_wear[8]"
    # docs/options.md lists the slice's options and outputs
    docs = (ROOT / "docs" / "options.md").read_text()
    assert "## The deck decks/dehuller/in.slice" in docs
    assert "| `youngs_settle` | 5e6 | Pa |" in docs and "#### `torque.txt`" in docs


def test_the_slice_is_refused_by_the_model_when_its_entries_are_bad(tmp_path):
    text = model.MODEL.read_text()
    path = tmp_path / "experiment.toml"
    old = 'name = "kernels"\ndefault = "4000"'
    assert old in text
    path.write_text(text.replace(old, 'name = "kernels"', 1))
    with pytest.raises(FileFormatError, match=re.escape("option kernels: no default")):
        model.load(path)
    path.write_text(text.replace('lib = "decks/dehuller"\n', "", 1))
    with pytest.raises(FileFormatError, match=re.escape("deck dehuller: no lib")):
        model.load(path)
    with pytest.raises(Exception, match="no deck 'mill2'; it has dehuller"):
        model.default().deck("mill2")
    with pytest.raises(Exception, match="no column 'torque' of torque.txt"):
        model.default().deck("dehuller").column("torque.txt", "torque")


def test_the_cup_angle_rule_is_the_models_alone(tmp_path, monkeypatch):
    """Where the cups stand is the model's [mill] cup_angle: make meshes' phase of each count
    (meshes/cup_angle.mk, in full precision), gmsh's angle (meshes/cup_angle.geo), the deck's
    (decks/in.tadd) and Python's are generated or computed from it; no hand-written
    file of the deck or the meshes holds a rule of its own."""
    m = model.default()
    mk = (ROOT / "meshes" / "cup_angle.mk").read_text()
    # 7 cups: 90 - (1 + 1/2) 360/7 degrees, all its digits (not 12.8571)
    assert f"CUP_PHASE_DEG_7 := {90 - 1.5 * 360 / 7!r}" in mk
    assert "CUP_PHASE_DEG_6 := 0\n" in mk and "CUP_PHASE_DEG_4 := -45\n" in mk
    assert deck.cup_phase_deg(7) == 90 - 1.5 * 360 / 7 and deck.cup_phase_deg(8) == -22.5
    geo = runs.CupGeometry.of_meshes(n_cups=7, phase_deg=deck.cup_phase_deg(7))
    assert geo.angle(3) == pytest.approx(math.radians(90 - 1.5 * 360 / 7) + 2 * 2 * math.pi / 7,
                                         rel=1e-15)
    tadd = (ROOT / "decks" / "in.tadd").read_text()
    assert "variable cx_cup3   equal ${cup_circle_radius}*cos(v_cup_phase+(3-1)*2*PI/${n_cups})" in tadd
    assert "cos(v_cup_phase+(v_cup-1)*2*PI/${n_cups})" in tadd
    assert "phi = cup_phase+(k-1)*2*Pi/n_cups;" in (ROOT / "meshes" / "cup_angle.geo").read_text()
    for rel in ("meshes/cups.geo",
                "meshes/meshes.mk", "postproc/tadd_post/deck.py", "postproc/tadd_post/runs/meta.py"):
        text = (ROOT / rel).read_text()
        assert not re.search(r"(PI|Pi|math\.pi)[^\n]*/ ?(\$\{n_cups\}|n_cups|self\.n_cups)", text), rel
        assert "360" not in text.replace("360/n_cups", ""), rel
    # another rule in the model: other generated files, and Python follows it
    path = tmp_path / "experiment.toml"
    path.write_text(model.MODEL.read_text().replace(
        'phase_deg = "90 - (floor(n_cups/4) + 0.5)*360/n_cups"', 'phase_deg = "180/n_cups"', 1))
    changed = generate.files(model.load(path), ROOT)
    assert "CUP_PHASE_DEG_7 := 25.714285714285715\n" in changed["meshes/cup_angle.mk"]
    monkeypatch.setenv(model.ENV, str(path))
    assert deck.cup_phase_deg(6) == 30
    # a rule that is not an expression of its names is refused, naming it
    bad = tmp_path / "bad.toml"
    bad.write_text(model.MODEL.read_text().replace(
        'angle = "phase + (k-1)*2*PI/n_cups"', 'angle = "phase + __import__(1)"', 1))
    with pytest.raises(FileFormatError, match=re.escape("[mill] cup_angle angle")):
        model.load(bad)


def test_the_deck_is_the_default_mills_flat_deck():
    """decks/in.tadd is what the model writes for the default mill (make model), and flat: it
    includes only the option checks, the calibration, the meshes' geometry, the grain presets
    (after their defaults) and the samples' placements; no command is written by print for it to
    read; no variable is defined twice (but an option's index default, which the speed preset
    gives first); every jump has its label."""
    m = model.default()
    text = (ROOT / "decks" / "in.tadd").read_text()
    assert text == generate.files(m, ROOT)["decks/in.tadd"]
    assert f"mill of {m.n_cups} cups" in text
    commands = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    includes = {re.sub(r"cup\d+", "cupK", ln.split(None, 1)[1]) for ln in commands
                if ln.startswith("include")}
    assert includes == {"${deck_dir}/lib/checks.in", "${deck_dir}/calibration.in",
                        "${mesh_dir}/geometry.in", "${deck_dir}/lib/grain_defaults.in",
                        "${deck_dir}/grains/${cupK}.in", "${out}/deck/sample_cupK.in"}
    assert not [ln for ln in commands if ln.startswith("print") and "/deck/" in ln]
    names = re.findall(r"^\s*variable (\S+) ", text, re.M)
    assert sorted({n for n in names if names.count(n) > 1}) == []
    in_if = set(re.findall(r'"variable (\S+) ', text)) & set(names)
    assert in_if == set(deck.speed_preset("reference"))
    assert all(re.search(rf"^\s*variable {n}\s+index ", text, re.M) for n in in_if)
    labels = set(re.findall(r"^\s*label (\S+)", text, re.M))
    assert set(re.findall(r'jump SELF (\w+)', text)) == labels
    # each cup's block written out: its group, region, placement and table
    for k in range(1, m.n_cups + 1):
        for what in (f"group cup{k} region nowhere", f"region cup_all{k} cylinder",
                     f"--cup {k} --wave 1", f"file ${{out}}/disk_cup{k}.txt"):
            assert what in text, (k, what)
    assert f"group cup{m.n_cups + 1} " not in text


def test_command_lines_are_counted_as_liggghts_reads_them():
    """Blank lines and comments are no commands; a command continued with & is one."""
    text = ("# a comment\n\nvariable a equal 1\n   # an indented comment\n"
            'if "${a} == 1" then &\n  "print one" &\n  "print two"\n\nrun 1   # a note\n')
    # variable, the if over its three lines, run
    assert flat.command_lines(text) == 3
    # a blank line ends a continuation, as in LIGGGHTS (which reads the next line as a command)
    assert flat.command_lines(text.replace('one" &\n', 'one" &\n\n')) == 4
    assert flat.command_lines(text.replace(" &\n", "\n")) == 5


#: the most command lines (flat.command_lines) the default deck and the files it includes may
#: have; the count of 2026-12-22 (python -m pytest tests/postproc/test_pp_model.py -k short -s)
DECK_COMMAND_LINES = 1147


def test_the_default_deck_stays_short():
    """decks/in.tadd and what it includes before a run (the option checks, the calibration, the
    meshes' geometry, the presets' defaults and the default cups' presets; the samples' placements
    are written during the run) keep to their count of command lines."""
    m = model.default()
    text = (ROOT / "decks" / "in.tadd").read_text()
    found = re.findall(r"^\s*include\s+\$\{(deck_dir|mesh_dir)\}/(\S+)", text, re.M)
    files = {"decks/in.tadd"}
    files |= {("decks/" if where == "deck_dir" else "meshes/") + rel for where, rel in found
              if "${" not in rel}
    files |= {f"decks/grains/{grain}.in" for grain in m.cup_grains}
    assert len(files) == 7, sorted(files)
    counts = {rel: flat.command_lines((ROOT / rel).read_text()) for rel in sorted(files)}
    print("command lines:", counts, "total", sum(counts.values()))
    assert sum(counts.values()) <= DECK_COMMAND_LINES, counts


def test_the_manifest_lies_beside_each_deck(tmp_path):
    """decks/manifest.txt is the default mill's (the deck appends its rows to each run folder's
    manifest.txt); --mill-deck writes a mill's beside its deck, a row set per cup."""
    m = model.default()
    text = (ROOT / "decks" / "manifest.txt").read_text()
    assert text == generate.manifest_txt(m, m.n_cups)
    head = [ln for ln in text.splitlines() if ln.startswith("#")]
    rows = text.splitlines()[len(head):]
    assert head[0] == f"# {generate.HEADER}." and rows and not any(r.startswith("#") for r in rows)
    deck_text = (ROOT / "decks" / "in.tadd").read_text()
    assert (f"shell tail -n +{len(head) + 1} ${{deck_dir}}/manifest.txt >> ${{out}}/manifest.txt"
            in deck_text)
    assert main(["--mill-deck", "8", "--output", str(tmp_path / "in.tadd")]) == 0
    eight = (tmp_path / "manifest.txt").read_text().splitlines()
    assert "${mesh_dir}/manifest.txt >> ${out}/manifest.txt" in (tmp_path / "in.tadd").read_text()
    per_cup = [r for r in rows if "cup1" in r]
    assert per_cup and len(eight) == len(text.splitlines()) + 2 * len(per_cup)
    assert "file disk_cup8.txt ave/time" in eight and not [r for r in eight if "disk_cup9" in r]
    # the grains' pooled columns are the run's (its cups' grains), not the mill's
    assert "pct_sorghum" not in text and "{grain}" not in text
