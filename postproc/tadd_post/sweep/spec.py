"""The sweep file (TOML, or YAML with PyYAML): what is run, and with which options.

Pandas-free, like :mod:`.runner`: reading a sweep file and planning its runs needs neither
pandas nor matplotlib. The format is described in :mod:`tadd_post.sweep` and sweeps/README.md.

One module per concern: :mod:`.parameters` (the parameters a sweep may vary, their value lists
and units), :mod:`.folders` (the folders of a sweep, :func:`.folders.rep_dir`), :mod:`.errors`
(the errors all of them raise); the sweep file, its cases and their options are here. Every
name is importable from ``tadd_post.sweep.spec``.
"""

from __future__ import annotations

import importlib
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from .. import deck as deck_contract
from .. import paths
from ..errors import TaddPostError
from .errors import SweepError, SweepFileError
from .folders import (FAILED, LOCK_FILE, MARKER, PLAN_FILE, RUNNING, SCREEN, read_marker,
                      read_plan, rep_dir, value_tag)
from .parameters import (PARAMETERS, RAD_PER_RPM, RESERVED_VARS, Parameter, _integer, _number,
                         _values, deck_value, reserved)

__all__ = ["MAX_SEED", "TOP_KEYS", "Case", "Sweep", "load_sweep", "make_cases", "case_vars",
           "deck_defaults", "deck_options", "effective_options", "SweepError", "SweepFileError",
           "FAILED", "LOCK_FILE", "MARKER", "PLAN_FILE", "RUNNING", "SCREEN", "read_marker",
           "read_plan", "rep_dir", "value_tag", "PARAMETERS", "RAD_PER_RPM", "RESERVED_VARS",
           "Parameter", "deck_value", "reserved"]

MAX_SEED = 20
TOP_KEYS = {"name", "deck", "launcher", "mesh_dir", "mpirun", "np", "jobs", "grain", "grains",
            "cups", "replicates", "seeds", "retention", "vary", "fixed"}


@dataclass
class Case:
    name: str                 # folder case_<name>
    grain: str
    parameter: str            # key of PARAMETERS
    value: float              # in the parameter's file unit
    vars: Dict[str, str]      # every -var of the deck except out and seed
    same_as: Optional[str] = None   # another case of the sweep that is the very same run


@dataclass
class Sweep:
    path: Path
    name: str
    deck: Path
    launcher: Path
    mesh_dir: Path
    mpirun: Optional[str]     # None: the default (mpirun, with the flags this machine needs)
    np: int
    jobs: Optional[int]
    grains: List[str]
    cups: List[int]
    n_cups: int               # the cups of the mill (its meshes' geometry.in)
    seeds: List[int]
    retention: Optional[float]
    vary: Dict[str, List[float]]
    fixed: Dict[str, str]
    cases: List[Case]
    source: str = ""
    #: the sweep's own copy of the deck folder (DIR/deck), set by :func:`run_sweep`
    run_deck_dir: Optional[Path] = None
    deck_sha256: Optional[str] = None

    @property
    def deck_dir(self) -> Path:
        return self.deck.parent

    @property
    def run_deck(self) -> Path:
        return (self.run_deck_dir or self.deck_dir) / self.deck.name

    def tasks(self) -> List[Tuple[Case, int]]:
        """The runs: every replicate of every case that is not the same run as another."""
        return [(c, s) for c in self.cases if c.same_as is None for s in self.seeds]


def _optional_module(path: Path, names: Tuple[str, ...], hint: str):
    """The first of ``names`` that imports, else a SweepFileError with ``hint``."""
    for name in names:
        try:
            return importlib.import_module(name)
        except ImportError:
            continue
    raise SweepFileError(path, hint)


def _load_mapping(path: Path) -> Tuple[dict, str]:
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise SweepFileError(path, "sweep file not found") from None
    except OSError as exc:
        raise SweepFileError(path, f"cannot read the sweep file: {exc.strerror}") from None
    if path.suffix.lower() in (".yaml", ".yml"):
        # optional: TOML needs nothing beyond Python 3.11
        yaml = _optional_module(path, ("yaml",), "a YAML sweep file needs PyYAML (pip install "
                                                 "pyyaml); or write it in TOML (.toml)")
        parse, parse_error, kind = yaml.safe_load, yaml.YAMLError, "YAML"
    else:
        toml = _optional_module(path, ("tomllib", "tomli"), "reading TOML needs Python 3.11 "
                                                           "(tomllib) or the tomli package")
        parse, parse_error, kind = toml.loads, toml.TOMLDecodeError, "TOML"
    try:
        data = parse(text)
    except parse_error as exc:
        raise SweepFileError(path, f"not valid {kind}: {exc}") from None
    if not isinstance(data, dict):
        raise SweepFileError(path, "the sweep file should be a table of keys (deck, grain, "
                                   "vary, ...)")
    return data, text


def deck_defaults(deck: Path) -> Dict[str, str]:
    """The options of a deck and their defaults (:func:`tadd_post.deck.defaults`)."""
    return deck_contract.defaults(deck)


def deck_options(deck: Path) -> List[str]:
    return list(deck_defaults(deck))


def _norm(v: str) -> str:
    try:
        return repr(float(v))
    except ValueError:
        return v


def effective_options(deck: Path, grain: str, vars_: Dict[str, str]) -> Dict[str, str]:
    """Every option a run of the deck gets: the deck's defaults overlaid by ``vars_``, with
    disk_friction and shear_modulus 0 ('the grain's Table 1 value') replaced by the preset's
    value, numbers normalised. Two cases with equal effective options are the same run."""
    eff = deck_defaults(deck)
    eff.update(vars_)
    try:
        preset = deck_contract.preset(grain, deck)
    except TaddPostError:
        preset = {}
    for var, key in (("disk_friction", "grain_mu_disk"), ("shear_modulus", "grain_G")):
        try:
            if float(eff.get(var, "0")) == 0 and key in preset:
                eff[var] = str(preset[key])
        except ValueError:
            pass
    return {k: _norm(v) for k, v in eff.items()}


def load_sweep(path, deck_check: bool = True) -> Sweep:
    """Read and check a sweep file; every error names the file and the key.

    The keys are checked in the order of the file format (sweeps/README.md): the deck and the
    launcher, the grains, cups and replicates, the varied parameters, the fixed options, the
    name; then the cases are expanded. ``deck_check`` false skips what needs the deck's files
    (the deck exists, its grains and options)."""
    path = Path(path).resolve()
    data, text = _load_mapping(path)
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        raise SweepFileError(path, f"unknown key(s) {', '.join(unknown)}; known: "
                                   f"{', '.join(sorted(TOP_KEYS))}")
    deck, launcher, mesh_dir = _files(path, data, deck_check)
    mpirun, np_, jobs = _processes(path, data)
    grains = _grains(path, data, deck, deck_check)
    cups = _cups(path, data, deck_contract.mill_cups(mesh_dir))
    seeds = _seeds(path, data)
    vary_values = _vary(path, data)
    retention = _retention(path, data, vary_values)
    fixed = _fixed(path, data, deck, deck_check, vary_values)
    name = data.get("name", path.stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise SweepFileError(path, f"name: letters, digits, _ . - only, found {name!r}")

    sweep = Sweep(path=path, name=name, deck=deck, launcher=launcher, mesh_dir=mesh_dir,
                  mpirun=mpirun, np=np_, jobs=jobs, grains=list(grains), cups=cups,
                  n_cups=deck_contract.mill_cups(mesh_dir), seeds=seeds,
                  retention=retention, vary=vary_values, fixed=fixed, cases=[], source=text)
    sweep.cases = make_cases(sweep)
    names = [c.name for c in sweep.cases]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise SweepFileError(path, f"values too close to tell apart in folder names "
                                   f"(case_{dup[0]}): give values that differ in 6 digits")
    return sweep


def _path_key(path: Path, v, key: str) -> Path:
    """A path of the sweep file, relative to the sweep file's folder."""
    if not isinstance(v, str) or not v:
        raise SweepFileError(path, f"{key}: expected a path, found {v!r}")
    p = Path(v)
    return (p if p.is_absolute() else path.parent / p).resolve()


def _files(path: Path, data: dict, deck_check: bool) -> Tuple[Path, Path, Path]:
    """``deck``, ``launcher`` and ``mesh_dir`` (by default the build/ of the deck's repository)."""
    if "deck" not in data:
        raise SweepFileError(path, "no 'deck' key: which deck? e.g. deck = \"../decks/in.tadd\"")
    deck = _path_key(path, data["deck"], "deck")
    if deck_check and not deck.is_file():
        raise SweepFileError(path, f"deck: {deck} not found")
    # defaults: the launcher and meshes of $TADD_BUILD_DIR or the checkout's build/ (paths.py)
    launcher = _path_key(path, data["launcher"], "launcher") if "launcher" in data else paths.LAUNCHER
    mesh_dir = _path_key(path, data["mesh_dir"], "mesh_dir") if "mesh_dir" in data else paths.MESH_DIR
    return deck, launcher, mesh_dir


def _processes(path: Path, data: dict) -> Tuple[Optional[str], int, Optional[int]]:
    """``mpirun`` (None: the default), ``np`` per run and ``jobs`` at once (None: the default)."""
    mpirun = data.get("mpirun")
    if mpirun is not None and (not isinstance(mpirun, str) or not mpirun.strip()):
        raise SweepFileError(path, f"mpirun: expected a command, e.g. \"mpirun\" or "
                                   f"\"srun -n {{np}}\", found {mpirun!r}")
    np_ = _integer(path, "np", data.get("np", 1), 1)
    jobs = _integer(path, "jobs", data["jobs"], 1) if "jobs" in data else None
    return mpirun, np_, jobs


def _grains(path: Path, data: dict, deck: Path, deck_check: bool) -> List[str]:
    """``grain`` or ``grains``: presets of the deck, each once."""
    if "grain" in data and "grains" in data:
        raise SweepFileError(path, "give 'grain' or 'grains', not both")
    grains = data.get("grains", data.get("grain"))
    if grains is None:
        raise SweepFileError(path, "no 'grain' key: grain = \"sorghum\" or grains = "
                                   "[\"sorghum\", \"millet\"]")
    if isinstance(grains, str):
        grains = [grains]
    known = deck_contract.grains(deck) if deck_check else None
    if not isinstance(grains, list) or not grains:
        raise SweepFileError(path, f"grains: expected one or more of "
                                   f"{', '.join(known or ['the presets'])}, found {grains!r}")
    for g in grains:
        if known is not None and g not in known:
            raise SweepFileError(path, f"unknown grain {g!r}; known: {', '.join(known)} (the "
                                       f"presets in {deck_contract.grains_dir(deck)})"
                                       + deck_contract.grain_hint(g, known, otherwise=False))
    if len(set(grains)) != len(grains):
        raise SweepFileError(path, f"grains: a grain is given twice: {grains}")
    return grains


def _cups(path: Path, data: dict, n_cups: int) -> List[int]:
    """``cups``: which of the mill's ``n_cups`` cups hold the grain (the others are empty);
    by default every cup."""
    cups = data.get("cups", n_cups)
    if isinstance(cups, int) and not isinstance(cups, bool):
        return list(range(1, _integer(path, "cups", cups, 1, n_cups) + 1))
    if isinstance(cups, list) and cups:
        cups = [_integer(path, f"cups[{k}]", c, 1, n_cups) for k, c in enumerate(cups)]
        if len(set(cups)) != len(cups):
            raise SweepFileError(path, f"cups: a cup is given twice: {cups}")
        return sorted(cups)
    raise SweepFileError(path, f"cups: a number of cups 1..{n_cups} (the mill's) or a list of "
                               f"cups, found {cups!r}")


def _seeds(path: Path, data: dict) -> List[int]:
    """``replicates`` (seeds 1..N) or ``seeds``: the deck's seeds of each case."""
    if "replicates" in data and "seeds" in data:
        raise SweepFileError(path, "give 'replicates' (seeds 1..N) or 'seeds', not both")
    if "seeds" not in data:
        return list(range(1, _integer(path, "replicates", data.get("replicates", 1), 1,
                                      MAX_SEED) + 1))
    seeds = data["seeds"]
    if not isinstance(seeds, list) or not seeds:
        raise SweepFileError(path, f"seeds: expected a list of replicate numbers 1..20, "
                                   f"found {seeds!r}")
    seeds = [_integer(path, f"seeds[{k}]", s, 1, MAX_SEED) for k, s in enumerate(seeds)]
    if len(set(seeds)) != len(seeds):
        raise SweepFileError(path, f"seeds: a seed is given twice: {seeds}")
    return seeds


def _vary(path: Path, data: dict) -> Dict[str, List[float]]:
    """The ``[vary]`` table: the values of each parameter of :data:`PARAMETERS`."""
    vary = data.get("vary")
    if not isinstance(vary, dict) or not vary:
        raise SweepFileError(path, "no [vary] table, or an empty one: which parameter? one or "
                                   f"more of {', '.join(PARAMETERS)}")
    vary_values: Dict[str, List[float]] = {}
    for key, spec in vary.items():
        if key not in PARAMETERS:
            raise SweepFileError(path, f"vary: unknown parameter {key!r}; known: "
                                       f"{', '.join(PARAMETERS)} (shear_modulus in Pa, "
                                       "shear_modulus_mpa in MPa, rpm in rev/min, retention in s)")
        vary_values[key] = _values(path, key, spec)
    deck_vars = _varied_vars(vary_values)
    if len(set(deck_vars)) != len(deck_vars):
        raise SweepFileError(path, "vary: shear_modulus and shear_modulus_mpa are the same "
                                   "parameter: give one")
    return vary_values


def _varied_vars(vary_values: Dict[str, List[float]]) -> List[str]:
    """The deck's -var of each varied parameter."""
    return [PARAMETERS[k].var for k in vary_values]


def _retention(path: Path, data: dict, vary_values: Dict[str, List[float]]) -> Optional[float]:
    """``retention`` of every run (s), needed unless retention is varied."""
    if "retention" in data:
        return _number(path, "retention", data["retention"])
    if "retention" not in vary_values:
        raise SweepFileError(path, "no 'retention' key: the dehulling time of each run, s "
                                   "(the deck's 60 s default is long for a sweep)")
    return None


#: why an option the sweep sets itself cannot be under [fixed]
_SET_BY_THE_SWEEP = {"out": "the sweep puts each run in its own folder",
                     "seed": "use 'replicates' or 'seeds'",
                     "deck_dir": "set by the 'deck' key", "mesh_dir": "use the 'mesh_dir' key",
                     "overwrite": "every run of a sweep has its own folder",
                     "check_only": "a sweep runs its cases"}


def _fixed(path: Path, data: dict, deck: Path, deck_check: bool,
           vary_values: Dict[str, List[float]]) -> Dict[str, str]:
    """The ``[fixed]`` table: other options of the deck, as -var values."""
    fixed_in = data.get("fixed", {})
    if not isinstance(fixed_in, dict):
        raise SweepFileError(path, f"fixed: expected a table of deck options, found {fixed_in!r}")
    options = deck_options(deck) if deck_check else None
    deck_vars = _varied_vars(vary_values)
    fixed: Dict[str, str] = {}
    for key, v in fixed_in.items():
        var, scale = key, 1.0
        if key == "shear_modulus_mpa":
            var, scale = "shear_modulus", 1e6
        if reserved(var):
            why = _SET_BY_THE_SWEEP.get(var, "cups are set by grain and cups")
            raise SweepFileError(path, f"fixed.{key}: set by the sweep, not here ({why})")
        if var == "retention":
            raise SweepFileError(path, "fixed.retention: use the top-level 'retention' key")
        if var in deck_vars:
            raise SweepFileError(path, f"fixed.{key}: {var} is varied in [vary]; it cannot also "
                                       "be fixed")
        if options is not None and var not in options:
            raise SweepFileError(path, f"fixed.{key}: {deck.name} has no option {var!r}; its "
                                       f"options: {', '.join(o for o in options if not reserved(o))}")
        fixed[var] = _fixed_value(path, key, v, scale)
    return fixed


def _fixed_value(path: Path, key: str, v, scale: float) -> str:
    """One value of [fixed] as the deck's -var: a word without blanks, or a finite number."""
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise SweepFileError(path, f"fixed.{key}: expected a number or a word, found {v!r}")
    if isinstance(v, str):
        if not v or any(c.isspace() for c in v):
            raise SweepFileError(path, f"fixed.{key}: a value without blanks, found {v!r}")
        return v
    if not math.isfinite(float(v)):
        raise SweepFileError(path, f"fixed.{key}: not a finite number: {v!r}")
    return deck_value(float(v) * scale)


def make_cases(sweep: Sweep) -> List[Case]:
    """One case per grain and per value of each parameter (one parameter varied at a time)."""
    cases = []
    for grain in sweep.grains:
        cup_vars = {f"cup{k}": (grain if k in sweep.cups else "empty")
                    for k in range(1, sweep.n_cups + 1)}
        for key, values in sweep.vary.items():
            p = PARAMETERS[key]
            for v in values:
                vars_ = dict(cup_vars)
                vars_.update(sweep.fixed)
                if sweep.retention is not None:
                    vars_["retention"] = deck_value(sweep.retention)
                vars_[p.var] = deck_value(v * p.to_deck)
                cases.append(Case(name=f"{grain}_{key}_{value_tag(v)}", grain=grain, parameter=key,
                                  value=float(v), vars=vars_))
    # a case that is the very same run as an earlier one (e.g. 1500 rpm in the speed series and
    # mu = 0.65 in the friction series, both at the deck's defaults otherwise) is run once
    if sweep.deck.is_file():
        first: Dict[tuple, str] = {}
        for c in cases:
            key = tuple(sorted(effective_options(sweep.deck, c.grain, c.vars).items()))
            if key in first:
                c.same_as = first[key]
            else:
                first[key] = c.name
    return cases


def case_vars(sweep: Sweep, case: Case, seed: int) -> Dict[str, str]:
    v = {"deck_dir": str(sweep.run_deck_dir or sweep.deck_dir), "mesh_dir": str(sweep.mesh_dir)}
    v.update(case.vars)
    v["seed"] = str(seed)
    return v

