"""The flow study's cases (the baseline, one factor at a time, the chosen settings and their
speed series) and their running: the meshes of a case, the snapshot of decks/, the mpirun
command line of one np 1 run, the runs two at a time (validation/flow/flow_study.py runs them).
"""

from __future__ import annotations

import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT / "postproc"))
from tadd_post.errors import TaddPostError  # noqa: E402

LAUNCHER = ROOT / "build" / "liggghts-abrasion"
#: the reduced mill: sorghum in cup 1, millet in cup 4, the other cups empty
REDUCED = {"cup1": "sorghum", "cup2": "empty", "cup3": "empty",
           "cup4": "millet", "cup5": "empty", "cup6": "empty"}
CUPS = {1: "sorghum", 4: "millet"}
#: the paper's mean grain-disk contacts (text under its fig. 5), per rpm
PAPER = {"sorghum": {1000: 20, 1500: 22, 2000: 21}, "millet": {1000: 25, 1500: 27, 2000: 26}}
GRAINS = {"sorghum": 63, "millet": 120}
RETENTION = 3.0      # s of dehulling per run: counts are steady 0.2 s after spin-up (steady.png)
STEADY_FROM = 0.5    # s: averages are taken over [STEADY_FROM, RETENTION]
SEEDS = (1, 2, 3)
MEASURES = ["overlap", "within_0.1mm", "within_0.2mm", "touched_10ms", "speed", "spin",
            "height", "top", "rate"]


class StudyError(TaddPostError):
    """A run of the study failed or left incomplete output."""


@dataclass
class Case:
    """One setting of the study: a factor at one level (``vars`` are the deck's -var)."""
    factor: str
    level: str
    vars: Dict[str, str] = field(default_factory=dict)
    mesh: Dict[str, str] = field(default_factory=dict)   # gmsh -setnumber overrides
    seeds: tuple = SEEDS
    retention: float = RETENTION
    output_every: float = 0.5
    dump_every: float = 0.25

    @property
    def name(self) -> str:
        return f"{self.factor}-{self.level}"


#: the baseline settings (no rolling resistance), pinned so that the baseline does not follow the deck
BEFORE = {"rolling_mu": "0", "damping_reading": "critical", "youngs": "2e7", "wall_friction": "0",
          "spinup": "0.1"}
#: the deck settings chosen by the study (README.md, "Chosen settings")
CHOSEN = {"rolling_mu": "0.1", "rolling_friction": "epsd2"}


def one(factor: str, level: str, mesh: Optional[Dict[str, str]] = None, **kw) -> Case:
    """A case of the one-factor-at-a-time part: the baseline settings but for ``kw``."""
    return Case(factor, level, dict(BEFORE, **kw), mesh=mesh or {})


def cases() -> List[Case]:
    """The baseline (no rolling resistance: ``BEFORE``), one factor at a time, the chosen
    settings and their speed series."""
    c = [one("baseline", "deck")]
    for mu in ("0.02", "0.05", "0.1", "0.15", "0.2", "0.3"):
        c.append(one("rolling_mu", mu, rolling_mu=mu))
    c.append(one("rolling_model", "epsd2-0.1", rolling_mu="0.1", rolling_friction="epsd2"))
    for reading in ("energy", "complement"):
        c.append(one("damping_reading", reading, damping_reading=reading))
    c.append(one("youngs", "5e6", youngs="5e6"))
    c.append(one("youngs", "5e7", youngs="5e7"))
    c.append(one("youngs", "1e8", youngs="1e8", dt="5e-6"))
    for gap in ("0.0002", "0.001"):
        c.append(one("cup_gap", gap, mesh={"gap": gap}, cup_gap=gap))
    for mu in ("0.15", "0.6"):
        c.append(one("wall_friction", mu, wall_friction=mu))
    for t in ("0.02", "1"):
        c.append(one("spinup", t, spinup=t))
    for h in ("0.02", "0.025"):
        c.append(one("cup_height", h, mesh={"cup_height": h}, cup_height=h))
    c.append(one("disk_mesh", "fine", mesh={"disk_segments": "48", "disk_rings": "8"}))
    # how soon the counts are steady after the spin-up: one long run, fine output
    c.append(Case("steady", "deck", dict(BEFORE), seeds=(1,), retention=8.0,
                  output_every=0.1, dump_every=0.05))
    for rpm in ("1000", "1500", "2000"):
        c.append(Case("chosen", rpm, dict(BEFORE, **CHOSEN, rpm=rpm),
                      dump_every=0.05 if rpm == "1500" else 0.25))
        c.append(Case("deck_rpm", rpm, dict(BEFORE, rpm=rpm)))
    return c


# ---- running ---------------------------------------------------------------------------------

#: a case's mesh parameters and the make variables of meshes/meshes.mk that set them
MESH_VARS = {"gap": "CUP_GAP", "cup_height": "CUP_HEIGHT", "disk_segments": "DISK_SEGMENTS",
             "disk_rings": "DISK_RINGS"}


def mesh_dir(case: Case, runs: Path) -> Path:
    """The meshes of a case: build/meshes, or meshes/meshes.mk's with the case's parameters
    (the STLs and the geometry.in that the deck checks its -var cup_... against)."""
    if not case.mesh:
        return ROOT / "build" / "meshes"
    unknown = sorted(set(case.mesh) - set(MESH_VARS))
    if unknown:
        raise StudyError(f"case {case.name}: unknown mesh parameter(s) {unknown}")
    build = runs / "meshes" / "_".join(f"{k}{v}" for k, v in sorted(case.mesh.items()))
    build.mkdir(parents=True, exist_ok=True)
    (build / ".debs").touch()       # meshes.mk's order-only prerequisite, met by `make` already
    cmd = ["make", "-s", "-f", "meshes/meshes.mk", "meshes", f"BUILD={build}"]
    cmd += [f"{MESH_VARS[k]}={v}" for k, v in case.mesh.items()]
    subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
    return build / "meshes"


def run_dir(case: Case, seed: int, runs: Path) -> Path:
    return runs / case.name / f"seed{seed}"


def finished(out: Path) -> bool:
    stages = out / "stages.txt"
    return stages.exists() and "end" in stages.read_text().split()


def snapshot_decks(runs: Path) -> Path:
    """A copy of decks/ for this invocation: LIGGGHTS reads its input as it goes, so an edit
    of decks/ during a long study would otherwise reach the runs in flight."""
    import hashlib
    import shutil
    files = sorted(p for p in (ROOT / "decks").rglob("*") if p.is_file())
    digest = hashlib.sha1(b"".join(p.read_bytes() for p in files)).hexdigest()[:10]
    snap = runs / f"decks-{digest}"
    if not snap.exists():
        shutil.copytree(ROOT / "decks", snap.with_suffix(".tmp"), dirs_exist_ok=True)
        snap.with_suffix(".tmp").rename(snap)
    return snap


def command(case: Case, seed: int, runs: Path, decks: Path) -> List[str]:
    """The mpirun command line of one run (np 1; --bind-to none: two runs share the cores)."""
    variables = dict(REDUCED, deck_dir=str(decks))
    variables.update({"retention": str(case.retention), "output_every": str(case.output_every),
                      "dump_every": str(case.dump_every), "seed": str(seed),
                      "mesh_dir": str(mesh_dir(case, runs)), "out": str(run_dir(case, seed, runs))})
    variables.update(case.vars)
    cmd = ["mpirun", "--allow-run-as-root", "--bind-to", "none", "-np", "1", str(LAUNCHER),
           "-in", str(decks / "in.tadd"), "-log", "none", "-echo", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, v]
    return cmd


def run_one(case: Case, seed: int, runs: Path, decks: Path) -> str:
    out = run_dir(case, seed, runs)
    if finished(out):
        return f"{out}: done before"
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "screen.txt", "w") as screen:
        proc = subprocess.run(command(case, seed, runs, decks), cwd=ROOT, stdout=screen,
                              stderr=subprocess.STDOUT)
    if proc.returncode != 0 or not finished(out):
        raise StudyError(f"{out}: decks/in.tadd failed (exit {proc.returncode}); "
                         f"see {out / 'screen.txt'}")
    return f"{out}: ran"


def run_all(selected: List[Case], runs: Path, jobs: int) -> None:
    todo = [(c, s) for c in selected for s in c.seeds]
    for c in selected:        # build meshes first, not from two threads at once
        mesh_dir(c, runs)
    decks = snapshot_decks(runs)
    print(f"decks: {decks}", flush=True)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for i, msg in enumerate(pool.map(lambda cs: run_one(cs[0], cs[1], runs, decks), todo), 1):
            print(f"[{i}/{len(todo)}] {msg}", flush=True)

