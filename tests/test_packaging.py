"""`pip install ./postproc`, not editable, as a new user would: into a fresh venv, offline, from a
copy of the source whose ignored postproc/build/ holds a stale module; then tadd-post from a
folder outside the repository: `sweep --help`, `run --dry-run` (the launcher and meshes found by
$TADD_BUILD_DIR) and `report` on a stored run folder (the experiment data and the geometry
shipped with the package)."""
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
VENV = ROOT / "build" / "venv"
RUN_SMALL = ROOT / "tests" / "postproc" / "fixtures" / "run_small"
#: what the package is built from (setup.py takes the deck and data from the folder above postproc/)
SOURCES = ("postproc", "decks", "meshes", "data")
STALE = "removed_module"
PROBE, PROBE_FILES = "new_model", ("options.toml", "tables/cups.toml", "README.md")


# --- tadd_post.paths in this checkout (no install) ------------------------------------------------

def test_the_build_folder_is_the_setting_or_the_checkouts_build():
    from tadd_post import paths
    assert paths.IN_CHECKOUT and paths.SOURCE_ROOT == ROOT and paths.DECK == ROOT / "decks" / "in.tadd"
    assert paths.build_dir({}) == ROOT / "build"
    assert paths.build_dir({"TADD_BUILD_DIR": "/opt/tadd/build"}) == Path("/opt/tadd/build")


def test_a_missing_launcher_or_mesh_folder_names_the_setting(tmp_path, monkeypatch):
    from tadd_post import launch
    monkeypatch.setenv("TADD_BUILD_DIR", str(tmp_path))
    with pytest.raises(launch.LaunchError, match=f"launcher .* not found: .*TADD_BUILD_DIR is '{tmp_path}'"):
        launch.check_launcher(tmp_path / "liggghts-abrasion", tmp_path / "meshes")
    (tmp_path / "liggghts-abrasion").write_text("")
    with pytest.raises(launch.LaunchError, match="no meshes in .*set TADD_BUILD_DIR to a build/"):
        launch.check_launcher(tmp_path / "liggghts-abrasion", tmp_path / "meshes")


def test_a_run_is_told_only_the_folders_its_defaults_would_miss(tmp_path):
    from tadd_post import paths
    defaults = {"deck_dir": "decks", "mesh_dir": "build/meshes"}
    assert paths.run_dirs(paths.DECK, ROOT, defaults) == {}     # the checkout, as make run does
    own = tmp_path / "my_deck" / "in.tadd"
    assert paths.run_dirs(own, ROOT, defaults) == {"deck_dir": str(own.parent)}
    elsewhere = paths.run_dirs(paths.DECK, tmp_path, defaults)
    assert elsewhere == {"deck_dir": str(ROOT / "decks"), "mesh_dir": str(paths.MESH_DIR)}
    assert paths.run_dirs(own, ROOT, {}) == {}                  # given on the command line


# --- a non-editable install ------------------------------------------------------------------------

def _copy_source(dest: Path) -> Path:
    ignore = shutil.ignore_patterns("build", "*.egg-info", "__pycache__", "_data")
    for name in SOURCES:
        shutil.copytree(ROOT / name, dest / name, ignore=ignore)
    # a subpackage the source may grow, with data files (a model's tables and notes): found and
    # shipped without an edit to pyproject.toml
    probe = dest / "postproc" / "tadd_post" / PROBE
    (probe / "tables").mkdir(parents=True)
    (probe / "__init__.py").write_text("")
    for rel in PROBE_FILES:
        (probe / rel).write_text("# shipped\n")
    # a build folder left by an earlier build, with a module the source no longer has
    stale = dest / "postproc" / "build" / "lib" / "tadd_post"
    stale.mkdir(parents=True)
    (stale / f"{STALE}.py").write_text("raise RuntimeError('a stale module was installed')\n")
    return dest / "postproc"


def _purelib(python: Path) -> Path:
    code = "import sysconfig; print(sysconfig.get_paths()['purelib'])"
    return Path(subprocess.run([str(python), "-c", code], check=True, capture_output=True,
                               text=True).stdout.strip())


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """A venv with tadd-post installed from a copy of the source; build/venv's third-party
    packages seen through a .pth file (no index, nothing fetched), its editable tadd_post not."""
    backend = subprocess.run([str(VENV / "bin" / "python"), "-c",
                              "import setuptools.command.bdist_wheel"], capture_output=True)
    if backend.returncode != 0:
        pytest.fail("build/venv's setuptools cannot build a wheel (setuptools >= 70.1): make venv")
    tmp = tmp_path_factory.mktemp("packaging")
    source = _copy_source(tmp / "repo")
    venv = tmp / "venv"
    subprocess.run([str(VENV / "bin" / "python"), "-m", "venv", "--without-pip", str(venv)],
                   check=True)
    python = venv / "bin" / "python"
    # a path line in a .pth file adds the folder, but does not run the .pth files inside it,
    # so build/venv's editable finder for tadd_post stays out
    (_purelib(python) / "third_party.pth").write_text(str(_purelib(VENV / "bin" / "python")) + "\n")
    pip = subprocess.run([str(VENV / "bin" / "pip"), "--python", str(python), "install", "-q",
                          "--no-deps", "--no-build-isolation", "--no-index", str(source)],
                         capture_output=True, text=True, cwd=tmp)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    return {"tmp": tmp, "venv": venv, "python": python, "site": _purelib(python),
            "tadd_post": venv / "bin" / "tadd-post"}


def _user(installed, *args, build_dir=None):
    """tadd-post run by a user in a folder of their own, outside the repository."""
    work = installed["tmp"] / "user"
    work.mkdir(exist_ok=True)
    env = {k: v for k, v in os.environ.items()
           if k not in ("TADD_BUILD_DIR", "TADD_EXPERIMENTS_DIR", "PYTHONPATH")}
    if build_dir is not None:
        env["TADD_BUILD_DIR"] = str(build_dir)
    return subprocess.run([str(installed["tadd_post"]), *args], cwd=work, env=env,
                          capture_output=True, text=True)


def test_the_installed_package_is_the_built_copy_with_its_data(installed):
    code = ("import tadd_post, tadd_post.paths as p, tadd_post.sweep.spec;"
            "print(tadd_post.__file__); print(p.IN_CHECKOUT); print(p.DECK)")
    proc = subprocess.run([str(installed["python"]), "-c", code], cwd=installed["tmp"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    where, in_checkout, deck = proc.stdout.split()
    package = installed["site"] / "tadd_post"
    assert Path(where) == package / "__init__.py" and in_checkout == "False"
    assert Path(deck) == package / "_data" / "decks" / "in.tadd"
    shipped = package / "_data"
    for rel in ("decks/in.tadd", "decks/manifest.txt", "decks/calibration.in",
                "decks/lib/run_deck.py", "decks/grains/sorghum.in", "decks/grains/millet.in",
                "meshes/geometry.in",
                "data/experiments/tadd_removal.csv", "data/grains/hull_fractions.csv"):
        assert (shipped / rel).read_bytes() == (ROOT / rel).read_bytes(), rel
    # every subpackage of the source is there; the stale build's module is not
    for init in (ROOT / "postproc" / "tadd_post").rglob("__init__.py"):
        assert (package / init.relative_to(ROOT / "postproc" / "tadd_post")).is_file(), init
    assert not list(package.rglob(f"{STALE}*"))
    for rel in ("__init__.py",) + PROBE_FILES:
        assert (package / PROBE / rel).is_file(), rel


def test_sweep_help(installed):
    proc = _user(installed, "sweep", "--help")
    assert proc.returncode == 0, proc.stderr
    assert "usage: tadd-post sweep" in proc.stdout


@pytest.mark.skipif(not (ROOT / "build" / "liggghts-abrasion").is_file(),
                    reason="make build first (the deck checks its options with the launcher)")
def test_run_dry_run_finds_the_launcher_and_meshes_by_the_setting(installed):
    out = installed["tmp"] / "user" / "runs" / "x"
    proc = _user(installed, "run", "--dry-run", "--out", str(out), "retention=30",
                 build_dir=ROOT / "build")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    words = proc.stdout.split()
    shipped = installed["site"] / "tadd_post" / "_data" / "decks"
    assert str(ROOT / "build" / "liggghts-abrasion") in words
    assert words[words.index("-in") + 1] == str(shipped / "in.tadd")
    assert words[words.index("mesh_dir") + 1] == str(ROOT / "build" / "meshes")
    assert words[words.index("retention") + 1] == "30"
    assert not out.exists()
    # without the setting: a clear error naming it, before anything runs
    bare = _user(installed, "run", "--dry-run", "--out", str(out))
    assert bare.returncode == 1
    assert "TADD_BUILD_DIR" in bare.stderr and "Traceback" not in bare.stderr


def test_report_on_a_stored_run(installed):
    run = installed["tmp"] / "user" / "run_small"
    shutil.copytree(RUN_SMALL, run)
    proc = _user(installed, "report", str(run))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    report = (run / "report.md").read_text()
    assert "## Comparison with the experiments" in report
    assert "Traceback" not in proc.stderr


@pytest.mark.skipif(not (ROOT / "build" / "liggghts-abrasion").is_file(),
                    reason="make build first (the deck checks its options with the launcher)")
def test_a_grain_of_ones_own_in_a_copy_of_the_shipped_deck(installed):
    """paths.py's advice for an installed package: copy the deck folder, add grains/NAME.in and
    give the copy's in.tadd to --deck; its include files and presets are the copy's."""
    decks = installed["tmp"] / "user" / "my_deck"
    shutil.copytree(installed["site"] / "tadd_post" / "_data" / "decks", decks)
    preset = (decks / "grains" / "sorghum.in").read_text().replace("string sorghum", "string teff")
    (decks / "grains" / "teff.in").write_text(preset)
    out = installed["tmp"] / "user" / "runs" / "teff"
    proc = _user(installed, "run", "--dry-run", "--deck", str(decks / "in.tadd"), "--out", str(out),
                 "cup1=teff", build_dir=ROOT / "build")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    words = proc.stdout.split()
    assert words[words.index("deck_dir") + 1] == str(decks)
    assert words[words.index("cup1") + 1] == "teff"
    (decks / "grains" / "teff.in").unlink()   # the deck's own check now refuses the grain
    gone = _user(installed, "run", "--dry-run", "--deck", str(decks / "in.tadd"), "--out", str(out),
                 "cup1=teff", build_dir=ROOT / "build")
    assert gone.returncode == 1 and "teff" in gone.stderr, gone.stdout + gone.stderr
