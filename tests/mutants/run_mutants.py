"""Mutation check of fix abrasive/wear (make mutants; not part of make test).

Each mutant of tests/mutants/mutants.toml is applied to a copy of fix_abrasion/ in
build/mutants/<n>/, the launcher and the wear law's unit test are built from the copy, and the
unit test and tests/integration run against it (ABRASION_LAUNCHER points the runner there),
stopping at the first failure. A mutant that passes everything survives: the tests do not
check that piece of the physics. Prints one line per mutant and a summary; writes
build/mutants/report.md; exits 1 if any mutant survived.

    python tests/mutants/run_mutants.py --cxx "mpicxx -O2 ... -I/usr/include/liggghts" [--only 3,7]
"""
import argparse
import os
import shlex
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FIX_DIR = ROOT / "fix_abrasion"
SOURCES = ("fix_abrasive_wear.cpp", "contact_loads.cpp", "fix_kernel_breakage.cpp", "require.cpp", "fix_args.cpp", "wear_materials.cpp", "contact_walk.cpp", "wear_options.cpp", "wear_outputs.cpp", "liggghts_abrasion.cpp")


class MutantError(Exception):
    """A mutant of the list that cannot be applied as written."""


def load_mutants(path):
    with open(path, "rb") as f:
        data = tomllib.load(f)
    mutants = data.get("mutant", [])
    if not mutants:
        raise MutantError(f"{path}: no [[mutant]] entries")
    for k, m in enumerate(mutants, start=1):
        for key in ("name", "file", "edits"):
            if key not in m:
                raise MutantError(f"{path}: mutant {k} has no '{key}'")
        if not (FIX_DIR / m["file"]).exists():
            raise MutantError(f"{path}: mutant {k} ({m['name']}): no file fix_abrasion/{m['file']}")
    return mutants


def apply(mutant, text):
    """The file's text with the mutant's edits; each find must occur exactly once."""
    for find, replace in mutant["edits"]:
        count = text.count(find)
        if count != 1:
            raise MutantError(f"mutant '{mutant['name']}': '{find}' occurs {count} times in "
                              f"fix_abrasion/{mutant['file']} (must be once)")
        text = text.replace(find, replace)
    return text


def build(workdir, cxx):
    """The launcher and the unit test from the mutated copy; None, or the compiler's output."""
    src = workdir / "src"
    cmd = shlex.split(cxx) + [f"-I{src}"] + [str(src / s) for s in SOURCES] + [
        "-o", str(workdir / "liggghts-abrasion"), "-lliggghts"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        return proc.stderr[-2000:]
    unit = ["g++", "-O1", "-std=c++11", f"-I{src}", str(ROOT / "tests/unit/test_abrasion_law.cpp"),
            "-o", str(workdir / "test_abrasion_law")]
    proc = subprocess.run(unit, capture_output=True, text=True)
    return None if proc.returncode == 0 else proc.stderr[-2000:]


def first_failure(pytest_output):
    for line in pytest_output.splitlines():
        if line.startswith("FAILED "):
            return line[len("FAILED "):].split(" - ")[0]
    return "?"


def run_one(k, mutant, cxx, python):
    workdir = ROOT / "build" / "mutants" / f"{k:02d}"
    shutil.rmtree(workdir, ignore_errors=True)
    (workdir / "src").mkdir(parents=True)
    for f in FIX_DIR.iterdir():
        if f.suffix in (".cpp", ".h"):
            shutil.copy(f, workdir / "src" / f.name)
    target = workdir / "src" / mutant["file"]
    target.write_text(apply(mutant, target.read_text()))
    error = build(workdir, cxx)
    if error:
        return "not built", error.strip().splitlines()[-1] if error.strip() else "compiler failed"
    unit = subprocess.run([str(workdir / "test_abrasion_law")], capture_output=True, text=True)
    if unit.returncode != 0:
        failed = [l for l in unit.stdout.splitlines() if l.startswith("FAIL")]
        return "killed", "unit: " + (failed[0][5:60].strip() if failed else "failed")
    env = dict(os.environ, ABRASION_LAUNCHER=str(workdir / "liggghts-abrasion"))
    # the physics tests first: most mutants die there in seconds
    tests = [str(ROOT / "tests/integration" / t) for t in
             ("test_wear_physics.py", "test_fix_abrasive_wear.py", "test_bad_input.py", "test_launcher.py",
              "test_loads.py", "test_loads_hand.py", "test_kernels.py", "test_breakage.py")]
    proc = subprocess.run([python, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider"] + tests,
                          capture_output=True, text=True, env=env, cwd=ROOT)
    if proc.returncode == 0:
        return "SURVIVED", "all tests pass"
    return "killed", first_failure(proc.stdout)


def get_parser():
    p = argparse.ArgumentParser(description="Mutation check of fix abrasive/wear: which mutants of "
                                "tests/mutants/mutants.toml survive the tests.")
    p.add_argument("--cxx", required=True, help="compile command of the launcher without sources and output "
                   "(the Makefile passes its own: compiler, flags, LIGGGHTS include folders)")
    p.add_argument("--mutants", default=str(ROOT / "tests/mutants/mutants.toml"), help="the list of mutants")
    p.add_argument("--only", default="", help="comma-separated numbers of mutants to run (1-based)")
    p.add_argument("--python", default=sys.executable, help="Python with pytest, for the integration tests")
    return p


def main(argv=None):
    args = get_parser().parse_args(argv)
    try:
        mutants = load_mutants(args.mutants)
        only = {int(x) for x in args.only.split(",") if x.strip()} if args.only else None
    except (MutantError, ValueError) as e:
        print(f"run_mutants: {e}", file=sys.stderr)
        return 2
    rows = []
    start = time.time()
    for k, m in enumerate(mutants, start=1):
        if only and k not in only:
            continue
        t0 = time.time()
        try:
            verdict, why = run_one(k, m, args.cxx, args.python)
        except MutantError as e:
            print(f"run_mutants: {e}", file=sys.stderr)
            return 2
        rows.append((k, m["name"], verdict, why))
        print(f"{k:3d} {verdict:9s} {m['name']}  [{why}]  ({time.time() - t0:.0f} s)", flush=True)
    killed = sum(1 for r in rows if r[2] == "killed")
    survived = [r for r in rows if r[2] == "SURVIVED"]
    summary = (f"{killed} of {len(rows)} mutants killed, {len(survived)} survived, "
               f"{len(rows) - killed - len(survived)} not built; {time.time() - start:.0f} s")
    print(summary)
    report = ROOT / "build" / "mutants" / "report.md"
    report.parent.mkdir(parents=True, exist_ok=True)
    lines = ["| # | mutant | verdict | first failing test |", "|---|---|---|---|"]
    lines += [f"| {k} | {name} | {verdict} | {why} |" for k, name, verdict, why in rows]
    report.write_text("\n".join(lines) + "\n\n" + summary + "\n")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
