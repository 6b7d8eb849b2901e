"""Makefile: what `make validate` runs, read from `make -n` (nothing is run), and its machinery
run through, with a stand-in for mpirun and LIGGGHTS (tests/fake_mpirun.py), to the report;
where `make dropin` takes the upstream LIGGGHTS source from, and its errors when it has none."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def dry_run(*assignments):
    return subprocess.run(["make", "-n", "validate", *assignments], cwd=ROOT,
                          capture_output=True, text=True, errors="replace")


def run_lines(out, kind):
    return [l for l in out.splitlines() if f"-var out runs/validate/{kind}_s" in l]


def test_validate_runs_three_seeds_and_the_long_run_at_speedup_4_by_default():
    proc = dry_run()
    assert proc.returncode == 0, proc.stderr
    for kind in ("short", "long"):
        lines = run_lines(proc.stdout, kind)
        assert [l.split("-var seed ")[1].split()[0] for l in lines] == ["1", "2", "3"], lines
    for line in run_lines(proc.stdout, "long"):
        assert "-var retention 60 -var wear_speedup 4 " in line + " "
    for line in run_lines(proc.stdout, "short"):
        assert "-var retention 60 " in line + " " and "wear_speedup" not in line
    report = [l for l in proc.stdout.splitlines() if "tadd-post validate-report" in l]
    assert len(report) == 1 and "--output validation/REPORT.md" in report[0]
    assert all(f"runs/validate/{k}_s{s}" in report[0] for k in ("short", "long") for s in "123")


@pytest.mark.parametrize("speedup, retention", [("1", "240"), ("16", "15"), ("3", "80")])
def test_validate_speedup_shortens_the_long_run_by_its_factor(speedup, retention):
    proc = dry_run(f"VALIDATE_SPEEDUP={speedup}", "VALIDATE_SEEDS=5")
    assert proc.returncode == 0, proc.stderr
    (line,) = run_lines(proc.stdout, "long")
    assert f"-var seed 5 -var retention {retention} -var wear_speedup {speedup} " in line + " "
    (short,) = run_lines(proc.stdout, "short")
    assert "wear_speedup" not in short


@pytest.mark.parametrize("bad", ["0.5", "0", "abc", "-4", "4x"])
def test_validate_refuses_a_bad_speedup_by_name(bad):
    proc = dry_run(f"VALIDATE_SPEEDUP={bad}")
    assert proc.returncode != 0
    assert f"VALIDATE_SPEEDUP must be a number >= 1, got '{bad}'" in proc.stderr


def test_validate_refuses_no_seeds():
    proc = dry_run("VALIDATE_SEEDS=")
    assert proc.returncode != 0 and "VALIDATE_SEEDS is empty" in proc.stderr


def test_tiny_validate_runs_through_to_the_report(tmp_path):
    """make validate with short runs of 30 s, two seeds, and a stand-in for mpirun: every run
    folder is made, and the report says how long it took, leaves what the runs do not reach
    empty, and marks the sorghum 60 s series fitted (decks/calibration.in)."""
    report = tmp_path / "REPORT.md"
    proc = subprocess.run(
        ["make", "validate", f"VALIDATE_DIR={tmp_path / 'v'}", f"VALIDATE_REPORT={report}",
         "VALIDATE_SHORT=30", "VALIDATE_SEEDS=1 2", f"MPIRUN={sys.executable} "
         f"{ROOT / 'tests' / 'fake_mpirun.py'}", "RUN_NP=1"],
        cwd=ROOT, capture_output=True, text=True, errors="replace")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    for name in ("short_s1", "short_s2", "long_s1", "long_s2"):
        assert (tmp_path / "v" / name / "run_info.txt").is_file()
    text = report.read_text()
    assert "`make validate` took " in text and " min." in text
    rows = {tuple(c.strip() for c in l.split("|")[1:4]): l for l in text.splitlines()
            if l.startswith("| % removed at")}
    assert "not reached by the runs" in rows[("% removed at 45 s", "sorghum", "60 s")]
    assert "| fitted |" in rows[("% removed at 30 s", "sorghum", "60 s")]
    assert "| predicted |" in rows[("% removed at 30 s", "millet", "60 s")]
    # sorghum at 240 s is fitted when the committed calibration was fitted to it
    fitted_240 = "sorghum:240" in (ROOT / "decks" / "calibration.in").read_text().split("fitted_series:")[1].split("\n")[0]
    assert ("| fitted |" if fitted_240 else "| predicted |") in rows[("% removed at 240 s", "sorghum", "240 s")]
    assert "## What the studies found (`" in text
    assert (tmp_path / "removal_sorghum.png").is_file()


# --- make dropin: where the upstream LIGGGHTS source comes from ---------------------------------
DROPIN = ROOT / "fix_abrasion" / "dropin.sh"
WHERE_TO_GET = ("LIGGGHTS-PUBLIC 3.8.0 release of CFDEMproject", "Debian's source package liggghts",
                "make dropin LIGGGHTS_SRC=DIR")


def test_dropin_passes_the_source_it_is_given():
    proc = subprocess.run(["make", "-n", "dropin", "LIGGGHTS_SRC=/opt/LIGGGHTS-PUBLIC-3.8.0"],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "fix_abrasion/dropin.sh build/dropin '/opt/LIGGGHTS-PUBLIC-3.8.0'" in proc.stdout


def _dropin(tmp_path, *args, path_first=None):
    env = dict(os.environ)
    env.pop("LIGGGHTS_SRC", None)
    if path_first is not None:
        env["PATH"] = f"{path_first}:{env['PATH']}"
    return subprocess.run(["bash", str(DROPIN), str(tmp_path / "dropin"), *args], env=env,
                          capture_output=True, text=True)


@pytest.mark.parametrize("kind", ["missing", "not a source tree", "tarball of no source tree"])
def test_dropin_refuses_a_bad_source_saying_where_to_get_one(tmp_path, kind):
    src = tmp_path / "LIGGGHTS"
    if kind != "missing":
        (src / "LIGGGHTS-PUBLIC-3.8.0" / "src").mkdir(parents=True)
    if kind.startswith("tarball"):
        subprocess.run(["tar", "czf", str(tmp_path / "liggghts.tar.gz"), "-C", str(src), "."],
                       check=True)
        src = tmp_path / "liggghts.tar.gz"
    proc = _dropin(tmp_path, str(src))
    assert proc.returncode == 1
    assert str(src) in proc.stderr
    assert ("no such file or folder" if kind == "missing" else "no src/MAKE/Makefile.mpi") in proc.stderr
    assert all(w in proc.stderr for w in WHERE_TO_GET), proc.stderr


def test_dropin_without_a_source_and_no_deb_src_says_where_to_get_one(tmp_path):
    """No LIGGGHTS_SRC, and apt-get source fails as it does without deb-src lines."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "apt-get"
    fake.write_text("#!/bin/sh\necho \"E: You must put some 'deb-src' URIs in your sources.list\"\n"
                    "exit 100\n")
    fake.chmod(0o755)
    proc = _dropin(tmp_path, path_first=bin_dir)
    assert proc.returncode == 1
    assert "E: You must put some 'deb-src' URIs" in proc.stderr
    assert "deb-src line" in proc.stderr and all(w in proc.stderr for w in WHERE_TO_GET)


# --- make dropin: the C++ standard per tree, the fix's units, LIGGGHTS's own files -----------
# int_to_string of utils.h as the LIGGGHTS-PUBLIC 3.8.0 release writes it, and as master
# (3d5c00f) has it: the old line kept as a comment, the stream made an lvalue
RELEASE_UTILS = """namespace Utils {
  inline std::string int_to_string(int a)
  {
    return static_cast< std::ostringstream & >(( std::ostringstream() << std::dec << a ) ).str();
  }
}
"""
MASTER_UTILS = """namespace Utils {
  inline std::string int_to_string(int a)
  {
    // return static_cast< std::ostringstream & >(( std::ostringstream() << std::dec << a ) ).str();
    std::ostringstream ss;
    ss << std::dec << a;
    return ss.str();
  }
}
"""
# finish.cpp's neighbour count: 3.8.0 orders the pointer against 0, master tests inum
RELEASE_FINISH = "      if (neighbor->lists[m]->numneigh > 0) {\n"
MASTER_FINISH = "      if (neighbor->lists[m]->inum > 0) { //if (neighbor->lists[m]->numneigh > 0) {\n"
# master's fix_mesh.cpp names an enumerator through its (unscoped) enum, which C++98 refuses
MASTER_ENUM = """struct InputMeshTri { enum GeneratedType { CUBE, UNKNOWN }; };
int f(InputMeshTri::GeneratedType t) { return t == InputMeshTri::GeneratedType::CUBE; }
"""


def _compiles(code, std, tmp_path):
    src = tmp_path / "probe.cpp"
    src.write_text("#include <sstream>\n#include <string>\n" + code)
    return subprocess.run(["g++", f"-std={std}", "-fsyntax-only", str(src)],
                          capture_output=True, text=True).returncode == 0


def test_each_trees_code_builds_in_the_standard_dropin_gives_it_and_not_in_the_other(tmp_path):
    """Why the choice is per tree, on this machine's g++: the release's utils.h only as C++98,
    master's enumerators only as C++11, and master's utils.h in both."""
    assert _compiles(RELEASE_UTILS, "gnu++98", tmp_path)
    assert not _compiles(RELEASE_UTILS, "gnu++11", tmp_path)
    assert _compiles(MASTER_ENUM, "gnu++11", tmp_path)
    assert not _compiles(MASTER_ENUM, "gnu++98", tmp_path)
    assert _compiles(MASTER_UTILS, "gnu++11", tmp_path) and _compiles(MASTER_UTILS, "gnu++98", tmp_path)


def _fake_tree(root, utils, finish, extra=()):
    """A LIGGGHTS tree as far as dropin.sh reads it before building."""
    src = root / "src"
    (src / "MAKE").mkdir(parents=True)
    (src / "MAKE" / "Makefile.mpi").write_text("# stand-in\n")
    (src / "version_liggghts.txt").write_text("3.8.0\n")
    # the rest of the header after int_to_string, longer than a pipe's buffer: a reader that
    # stops at the first match (grep -q) leaves the writer a broken pipe, under pipefail
    (src / "utils.h").write_text(utils + "// inline helpers of Utils\n" * 10000)
    (src / "finish.cpp").write_text("void f() {\n" + finish + "      }\n}\n")
    for name in extra:
        (src / name).write_text("// LIGGGHTS's own\n")
    return root


def _fake_make(tmp_path):
    """make that records the arguments of the LIGGGHTS build (run in .../source/LIGGGHTS/src)
    and fails it there; elsewhere (dropin.sh reading the Makefile) the real make."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "make"
    fake.write_text(f"""#!/bin/sh
case "$PWD" in
  */source/LIGGGHTS/src) printf '%s\\n' "$@" > "{tmp_path}/make_args"; echo "stand-in build"; exit 2 ;;
esac
exec {shutil.which("make")} "$@"
""")
    fake.chmod(0o755)
    return bin_dir


def _makefile_units():
    """FIX_SOURCES and FIX_HEADERS as the Makefile spells them, without the launcher's main."""
    text = (ROOT / "Makefile").read_text()
    names = []
    for var in ("FIX_SOURCES", "FIX_HEADERS"):
        line = re.search(rf"^{var}\s*:?=(.*)$", text, re.M).group(1)
        names += [Path(f).name for f in line.split()]
    assert "liggghts_abrasion.cpp" in names  # the launcher's main is among the sources
    return sorted(n for n in names if n != "liggghts_abrasion.cpp")


@pytest.mark.parametrize("tree, utils, finish, std", [
    ("release 3.8.0", RELEASE_UTILS, RELEASE_FINISH, "gnu++98"),
    ("master 3d5c00f", MASTER_UTILS, MASTER_FINISH, "gnu++11"),
], ids=["release-3.8.0", "master-3d5c00f"])
def test_dropin_builds_each_tree_in_its_standard_with_every_unit_of_the_makefile(
        tmp_path, tree, utils, finish, std):
    src = _fake_tree(tmp_path / "LIGGGHTS", utils, finish)
    proc = _dropin(tmp_path, str(src), path_first=_fake_make(tmp_path))
    assert proc.returncode == 1 and "LIGGGHTS build failed" in proc.stderr, proc.stderr
    args = (tmp_path / "make_args").read_text().splitlines()
    assert "mpi" in args
    ccflags = [a for a in args if a.startswith("CCFLAGS=")]
    assert len(ccflags) == 1 and ccflags[0].split()[-1] == f"-std={std}", args
    assert f"C++ standard -std={std}" in proc.stdout
    lsrc = tmp_path / "dropin" / "source" / "LIGGGHTS" / "src"
    dropped = sorted(p.name for p in lsrc.iterdir()
                     if p.is_file() and p.name not in ("utils.h", "finish.cpp", "version_liggghts.txt"))
    assert dropped == _makefile_units()
    for name in dropped:
        assert (lsrc / name).read_bytes() == (ROOT / "fix_abrasion" / name).read_bytes()
    patched = (lsrc / "finish.cpp").read_text()
    if std == "gnu++98":  # the pointer compared with NULL, as it means
        assert "if (neighbor->lists[m]->numneigh != NULL) {" in patched
    else:  # master's own test and its comment left as they are
        assert MASTER_FINISH in patched


def test_dropin_removes_a_unit_no_longer_named_and_objects_of_another_standard(tmp_path):
    src = _fake_tree(tmp_path / "LIGGGHTS", RELEASE_UTILS, RELEASE_FINISH)
    bin_dir = _fake_make(tmp_path)
    assert _dropin(tmp_path, str(src), path_first=bin_dir).returncode == 1
    sources = tmp_path / "dropin" / "source"
    lsrc = sources / "LIGGGHTS" / "src"
    # a unit the source tree no longer has, and an object built at gnu++98
    (lsrc / "old_unit.cpp").write_text("int old_unit;\n")
    with open(sources / "DROPPED", "a") as f:
        f.write("old_unit.cpp\n")
    (lsrc / "Obj_mpi").mkdir()
    (lsrc / "Obj_mpi" / "fix_mesh.o").write_text("")
    env_std = dict(os.environ, DROPIN_STD="gnu++11")
    env_std.pop("LIGGGHTS_SRC", None)
    env_std["PATH"] = f"{bin_dir}:{env_std['PATH']}"
    proc = subprocess.run(["bash", str(DROPIN), str(tmp_path / "dropin"), str(src)], env=env_std,
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "reusing the copy" in proc.stdout, proc.stdout + proc.stderr
    assert "removing old_unit.cpp" in proc.stdout and not (lsrc / "old_unit.cpp").exists()
    assert not (lsrc / "Obj_mpi" / "fix_mesh.o").exists()
    assert "-std=gnu++11 (DROPIN_STD)" in proc.stdout
    assert (lsrc / "fix_abrasive_wear.cpp").is_file()


def test_dropin_refuses_a_unit_named_as_a_liggghts_file(tmp_path):
    src = _fake_tree(tmp_path / "LIGGGHTS", RELEASE_UTILS, RELEASE_FINISH, extra=["require.h"])
    proc = _dropin(tmp_path, str(src), path_first=_fake_make(tmp_path))
    assert proc.returncode == 1
    assert "fix_abrasion/require.h has the name of LIGGGHTS's own src/require.h" in proc.stderr
    assert (tmp_path / "dropin" / "source" / "LIGGGHTS" / "src" / "require.h").read_text() \
        == "// LIGGGHTS's own\n"
    assert not (tmp_path / "make_args").exists()


def test_dropin_refuses_an_unknown_standard(tmp_path):
    env = dict(os.environ, DROPIN_STD="c++2x")
    proc = subprocess.run(["bash", str(DROPIN), str(tmp_path / "dropin")], env=env,
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "DROPIN_STD=c++2x" in proc.stderr, proc.stderr
