"""bench/: each study's section rendered from runs (synthetic: the runner is replaced, LIGGGHTS
never starts), and results.py writing RESULTS.md: what made each section, the sections of
studies not run again kept as they stand, the run list."""
import datetime as dt
import importlib.util
import os
import re

import pytest
from tadd_post import deck

import results
import runner
import studies
from studies import beds, profile, series, speed

ROOT = runner.ROOT
spec = importlib.util.spec_from_file_location("tadd_bench_cli", ROOT / "bench" / "bench.py")
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)

# section titles that the deck, the Makefile and the READMEs cite by name
TITLES = {"speed": "## Speed settings", "overhead": "## Overhead of fix abrasive/wear",
          "profile": "## Profile of the fix (perf)", "parallel": "## One machine: np 1 against np 2 (short runs)",
          "whole": "## The paper's whole experiment: 6 cups, 240 s retention", "acceleration": "## Wear acceleration",
          "growth": "## Growth: grains", "triangles": "## Growth: mesh triangles", "stiffness": "## True stiffness",
          "dehuller": "## Dehuller slice",
          "loads": "## Cost of the loads",
          "predict": "## Predict: the whole DEM against a window and the kernel-state model"}
# words of a file telling the history of its own making
HISTORY = re.compile(r"session|issue|first version|the deck before|\bearlier\b|\bwas\b|\bnow\b", re.I)


class FakeRuns:
    """Stands in for LIGGGHTS: every run 'finishes' at once with numbers made from its name, so
    that each study's arithmetic and text can be read; shift moves every removal figure."""

    def __init__(self):
        self.shift = 0.0
        self.finished = []

    def finish(self, run):
        k = sum(map(ord, run.name))
        loop, steps, atoms = 10.0 + k % 13, 1000, 549
        r = {"name": run.name, "np": run.np, "loop": loop, "steps": steps, "atoms": atoms, "wall": loop + 5,
             "cmd": " ".join(run.cmd[run.cmd.index("-in"):]), "out": run.out, "reused": False,
             "step_us": 1e6 * loop / steps, "nlocal_ave": 274.5, "nlocal_max": 303.0,
             "throughput": atoms * steps / loop / run.np,
             "s_per_sim_s": loop / float(run.variables.get("retention", 60)),
             "pct_sorghum": 8.5 + k % 7 / 100 + self.shift, "pct_millet": 8.1 + k % 5 / 100 + self.shift}
        self.finished.append(run.name)
        return r

    def predict(self, name, work, argv, reuse):
        """A predict command 'timed': the whole DEM's the longer, the window's answer near it."""
        k = sum(map(ord, name))
        full = "--full-dem" in argv
        self.finished.append(name)
        wall = 900.0 + k % 7 if full else 60.0 + k % 5
        return {"name": name, "cmd": "tadd-post predict " + " ".join(argv), "wall": wall,
                "setup": 10.0, "dehull": wall - 30.0, "loop": wall - 20.0, "reached": True,
                "t_s": 238.0 + (0.0 if full else k % 3), "half_width": 30.0,
                "np": 2 if "2" in argv[-1:] else 1, "load": [4.0, 5.0], "reused": False}

    def numbers(self, out):
        k = sum(map(ord, str(out.name)))
        return {g: {"rate": 0.043 + k % 3 * 1e-5, "on_disk": 18.0 + k % 4 / 10, "bed_speed": 0.14 + k % 2 / 1000,
                    "at60": 2.6 + self.shift, "at240": 8.5 + self.shift, "end": 8.5, "t_end": 240.0}
                for g in ("millet", "sorghum")}


@pytest.fixture
def fake(monkeypatch, tmp_path):
    f = FakeRuns()
    monkeypatch.setattr(runner.Run, "start", lambda self: self)
    monkeypatch.setattr(runner.Run, "finish", lambda self: f.finish(self))
    for module in (series, speed):
        monkeypatch.setattr(module, "validation_numbers", f.numbers)
        monkeypatch.setattr(module, "fed_numbers", lambda out: {"sliding": 200.0, "shear_mpa": 2.5,
                                                                "grain_share": 9.7, "wall_share": 1.1})
    monkeypatch.setattr(profile.shutil, "which", lambda name: "/usr/bin/perf")
    monkeypatch.setattr(profile, "perf_profile", lambda name, work, seconds, **v: (
        [(20.0, "LAMMPS_NS::TriMesh::resolveTriSphereContactBary"), (1.0, "LAMMPS_NS::FixAbrasiveWear::abrade")], 1.0))
    monkeypatch.setattr(beds, "bed_meshes", lambda work, grains, refine=1, layers=10: (
        work, beds.bed_radius(grains, layers), 264 * refine ** 2))
    monkeypatch.setattr(studies.growth, "tadd_triangles", lambda: 180)
    monkeypatch.setattr(studies.predict, "variety_deck", lambda work: work / "decks" / "in.tadd")
    monkeypatch.setattr(studies.predict, "timed_predict", f.predict)
    launcher = tmp_path / "liggghts-abrasion"
    launcher.write_text("")
    monkeypatch.setattr(bench, "LAUNCHER", launcher)
    return f


SMALL = ["--repeat", "1", "--parallel-repeat", "1", "--speed-seeds", "1,2", "--speed-whole-repeat", "1",
         "--grains-per-cup", "63,250", "--bed-grains", "10000,100000"]


@pytest.mark.parametrize("study", list(studies.STUDIES))
def test_every_study_renders_its_section_from_its_runs(fake, tmp_path, study):
    args = bench.get_parser().parse_args(SMALL + ["--work", str(tmp_path)])
    lines, runs = studies.STUDIES[study].run(args, tmp_path)
    assert lines[0] == TITLES[study]
    text = "\n".join(lines)
    assert not HISTORY.search(text), HISTORY.search(text).group(0)
    assert "nan" not in text
    # every run the study made is listed for the Runs section (the profile's perf runs are not timed)
    assert sorted(r["name"] for r in runs) == sorted(set(fake.finished)) or study == "profile"


def test_the_speed_section_has_the_subsections_the_deck_cites(fake, tmp_path):
    args = bench.get_parser().parse_args(SMALL + ["--work", str(tmp_path)])
    lines, _ = speed.run(args, tmp_path)
    heads = [line for line in lines if line.startswith("### ")]
    assert [h.split(" (")[0].split(" at ")[0] for h in heads] == [
        "### Stiffness and time step", "### Coarser meshes", "### Time step", "### Each lever alone",
        "### The paper's whole experiment: 6 cups, 240 s, np 2"]


def test_main_writes_a_section_per_study_and_keeps_those_not_run_again(fake, tmp_path):
    out = tmp_path / "RESULTS.md"
    common = SMALL + ["--work", str(tmp_path / "runs"), "--output", str(out)]
    assert bench.main(["--only", "whole,stiffness"] + common) == 0
    first, runs_first = results.read_sections(out)
    assert list(first) == ["whole", "stiffness"]          # the order of RESULTS.md, not of --only
    for study in first:
        assert first[study][0] == TITLES[study]
        made = first[study][2]
        assert made.startswith("- made: ") and "by `bench/bench.py --only whole,stiffness" in made
    fake.shift = 1.0
    assert bench.main(["--only", "stiffness"] + common) == 0
    second, runs_second = results.read_sections(out)
    assert second["whole"] == first["whole"]                # not run again: kept as it stood
    assert second["stiffness"] != first["stiffness"]
    assert "by `bench/bench.py --only stiffness" in second["stiffness"][2]
    # the whole study's runs stay listed, the stiffness runs once each
    assert [r.split(":")[0] for r in runs_second if "whole" in r] == [r.split(":")[0] for r in runs_first if "whole" in r]
    assert sum(r.startswith("- stiffness_soft:") for r in runs_second) == 1


def test_the_figure_stays_until_a_growth_study_draws_it_again(tmp_path):
    path = tmp_path / "RESULTS.md"
    w = results.Results(path, ["- made: then"])
    w.add("growth", ["## Growth: grains", "", "table"], [])
    w.add_figure("growth.png", "cost")
    w.write()
    kept = results.Results(path, ["- made: later"])
    kept.add("stiffness", ["## True stiffness", "", "table"], [])
    sections, _ = results.read_sections(path)
    assert "![cost](growth.png)" in kept.text() and kept.text().count("- made: then") == 1
    redrawn = results.Results(path, ["- made: later"])
    redrawn.add("triangles", ["## Growth: mesh triangles", "", "table"], [])
    assert "![cost](growth.png)" not in redrawn.text()          # triangles ran: its figure is new
    assert redrawn.text().index("Growth: grains") < redrawn.text().index("Growth: mesh triangles")


def test_the_committed_results_are_in_the_writers_form():
    # with no study run again, the writer gives back bench/RESULTS.md as it is committed
    path = ROOT / "bench" / "RESULTS.md"
    text = path.read_text()
    assert results.Results(path, ["- made: unused"]).text() == text
    sections, runs = results.read_sections(path)
    for study, lines in sections.items():
        if study != "figure":
            assert lines[0] == TITLES[study] and lines[2].startswith("- made: ") and " at commit " in lines[2], study
            assert lines[4].startswith("- deck defaults: "), study
    assert not HISTORY.search(text), HISTORY.search(text).group(0)


def test_made_lines_name_the_commit_and_the_deck_defaults(tmp_path):
    lines = results.made_lines("bench/bench.py --only whole", dt.datetime(2026, 1, 2, 3, 4, tzinfo=dt.timezone.utc))
    assert lines[0].startswith("- made: 2026-01-02 03:04 UTC at commit ")
    assert lines[0].endswith(" by `bench/bench.py --only whole`")
    d = deck.defaults(ROOT / "decks" / "in.tadd")
    for key in ("youngs", "dt", "cup_mesh", "disk_mesh", "plate", "wear_scale"):
        assert f"{key} {d[key]}" in lines[2]
    assert "decks/calibration.in: " in lines[2]


def test_a_reused_run_says_when_it_was_made_or_what_its_note_says(tmp_path):
    (tmp_path / "wall_seconds.txt").write_text("1.0\n")
    when = dt.datetime(2026, 3, 4, 5, 6, tzinfo=dt.timezone.utc).timestamp()
    os.utime(tmp_path / "wall_seconds.txt", (when, when))
    assert runner.stored_note(tmp_path) == "made 2026-03-04 05:06 UTC"
    (tmp_path / "bench_note.txt").write_text("made by hand with these options\n")
    assert runner.stored_note(tmp_path) == "made by hand with these options"
    r = {"name": "x", "cmd": "liggghts -in decks/in.tadd", "loop": 1.234, "wall": 5.67, "reused": "made by hand"}
    assert results.run_line(r) == "- x: `liggghts -in decks/in.tadd` (loop 1.23 s, wall 5.7 s, reused: made by hand)"


def test_the_calibration_quoted_in_the_prose_is_that_of_calibration_in():
    """The prose quoted decks/calibration.in's wear_scale as 5.70 after the refit to 5.67479.
    The "- deck defaults:" lines record the calibration each section's runs were made with (as
    bench.py wrote them then); any other line naming calibration.in and a wear_scale must give
    the file's value, to the digits it prints."""
    cal = deck.defaults(ROOT / "decks" / "in.tadd")["wear_scale"]
    text = (ROOT / "bench" / "RESULTS.md").read_text()
    quoted = re.compile(r"calibration\.in\S*[^.]*?\bwear_scale\s+([0-9]+(?:\.[0-9]+)?)")
    for line in text.splitlines():
        if line.startswith("- deck defaults:"):
            continue
        for m in quoted.finditer(line):
            digits = len(m.group(1).partition(".")[2])
            assert float(m.group(1)) == pytest.approx(float(cal), abs=0.5 * 10 ** -digits), line
