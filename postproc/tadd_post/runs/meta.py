"""What a run folder says of itself: ``run_info.txt`` (:class:`RunInfo`, with the mill's
:class:`CupGeometry`), ``stages.txt``, ``manifest.txt`` and ``provenance.txt``."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np
import pandas as pd

from .. import deck, readers
from .. import model as _model
from ..errors import FileFormatError, MissingFileError


EMPTY = deck.EMPTY


#: KNOWN_GRAINS: the grains the deck writes v_pct_<grain> for in every run folder (the model's)
__getattr__ = _model.module_values(__name__, {"KNOWN_GRAINS": lambda m: m.cup_grains})


GRAIN_NAME = deck.GRAIN_NAME        # a user's own preset decks/grains/<name>.in


STAGES = ("generation", "consolidation", "spinup", "dehulling", "end")


MANIFEST = "manifest.txt"


PROVENANCE = "provenance.txt"


@dataclass(frozen=True)
class Manifest:
    """``manifest.txt``: the files the deck wrote and the columns of its tables."""

    path: Path
    files: Dict[str, str]                               # name -> kind
    columns: Dict[str, List[Tuple[str, str, str]]]      # file -> (column, unit, quantity)


def read_manifest(path) -> Manifest:
    path = Path(path)
    try:
        text = path.read_text(errors="replace")
    except FileNotFoundError:
        raise MissingFileError(path, "manifest of the run folder") from None
    files: Dict[str, str] = {}
    columns: Dict[str, List[Tuple[str, str, str]]] = {}
    for lineno, line in enumerate(text.splitlines(), start=1):
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        if words[0] == "file" and len(words) == 3:
            files[words[1]] = words[2]
        elif words[0] == "column" and len(words) == 5:
            columns.setdefault(words[1], []).append((words[2], words[3], words[4]))
        else:
            raise FileFormatError(path, f"expected 'file NAME KIND' or 'column FILE COLUMN UNIT "
                                        f"QUANTITY', found {line!r}", line=lineno)
    return Manifest(path, files, columns)


@dataclass(frozen=True)
class Provenance:
    """``provenance.txt``: the commit of the deck's checkout and the sha256 of its files."""

    commit: str
    dirty: str
    sha256: Dict[str, str]                              # name (deck/..., meshes/...) -> hash


def read_provenance(path) -> Provenance:
    path = Path(path)
    try:
        lines = path.read_text(errors="replace").splitlines()
    except FileNotFoundError:
        raise MissingFileError(path, "provenance of the run") from None
    commit, dirty, hashes = None, "unknown", {}
    for lineno, line in enumerate(lines, start=1):
        key, _, rest = line.partition(" ")
        if key == "commit":
            commit = rest.strip()
        elif key == "dirty":
            dirty = rest.strip()
        elif key == "sha256" and len(rest.split()) == 2:
            digest, name = rest.split()
            hashes[name] = digest
        elif line.strip():
            raise FileFormatError(path, f"unexpected line {line!r}", line=lineno)
    if commit is None:
        raise FileFormatError(path, "no 'commit' line")
    return Provenance(commit, dirty, hashes)


@dataclass(frozen=True)
class CupGeometry:
    """Where the cups stand over the disk (:meth:`of_meshes`: meshes/geometry.in; run_info
    gives the run's own with the keys ``cup_circle_radius``, ``cup_radius``, ``cup_height``,
    ``cup_gap``).

    Cup k has its axis at radius ``centre_radius`` and the angle of the model's cup-angle rule
    (:meth:`angle`), cup 1 at ``phase_deg`` from +x;
    its wall runs from ``gap`` to ``gap + height`` above the disk at z = 0. The disk turns
    counter-clockwise seen from +z (positive rpm), so at a cup the disk surface moves along
    (-sin a, cos a): that is the cup's *downstream* direction.
    """

    centre_radius: float
    radius: float
    height: float
    gap: float
    n_cups: int = 6
    phase_deg: float = 0.0          # cup 1's angle from +x (meshes/meshes.mk)

    @classmethod
    def of_meshes(cls, path=deck.GEOMETRY, **override) -> "CupGeometry":
        """The geometry of meshes/geometry.in (or of a built geometry.in), with overrides."""
        g = deck.geometry(path)
        kw = dict(centre_radius=g.cup_circle_radius, radius=g.cup_radius, height=g.cup_height,
                  gap=g.cup_gap, n_cups=g.n_cups, phase_deg=g.cup_phase_deg)
        kw.update(override)
        return cls(**kw)

    def centre(self, cup: int) -> np.ndarray:
        a = self.angle(cup)
        return np.array([self.centre_radius * math.cos(a), self.centre_radius * math.sin(a)])

    def angle(self, cup: int) -> float:
        """Cup ``cup``'s angle from +x, radians: the model's cup-angle rule."""
        return _model.default().cup_angle(cup, self.n_cups, self.phase_deg)

    def cup_frame(self, cup: int, x: np.ndarray, y: np.ndarray):
        """Grain positions in the frame of cup ``cup``: (radial, downstream) offsets from its
        axis, in metres."""
        a = self.angle(cup)
        cx, cy = self.centre(cup)
        dx, dy = np.asarray(x) - cx, np.asarray(y) - cy
        radial = dx * math.cos(a) + dy * math.sin(a)
        downstream = -dx * math.sin(a) + dy * math.cos(a)
        return radial, downstream


@dataclass
class RunInfo:
    """The parsed ``run_info.txt``."""

    path: Path
    cups: Dict[int, str]
    grains_per_cup: Dict[int, int]
    rpm: float
    retention: float
    scale: float
    dt: float
    dehull_start_step: Optional[int]   # None: the run stopped before the dehulling began
    extra: Dict[str, str] = field(default_factory=dict)

    @property
    def speedup(self) -> float:
        """Wear acceleration of the run (-var wear_speedup, 1 if absent): one simulated second
        stands for this many seconds of the experiment."""
        value = self.extra.get("wear_speedup", "1")
        try:
            s = float(value)
        except ValueError:
            raise FileFormatError(self.path, f"wear_speedup is not a number: {value!r}") from None
        if not s >= 1:
            raise FileFormatError(self.path, f"wear_speedup must be >= 1, got {value}")
        return s

    @property
    def grain_types(self) -> List[str]:
        """Grains present, in the order of their first cup (:func:`tadd_post.deck.run_grains`)."""
        return deck.run_grains(self.cups)

    def coat_pct(self) -> Dict[str, float]:
        """Each grain's seed coat as the run had it, % of the kernel's mass: its cups' hull
        fraction (run_info ``hull_cupK``: its preset's with -var hull_preset 1); a grain
        without a coat (fraction 1) or a run folder without the key is left out."""
        out: Dict[str, float] = {}
        for g in self.grain_types:
            value = self.extra.get(f"hull_cup{self.cups_of(g)[0]}")
            try:
                h = float(value) if value is not None else 1.0
            except ValueError:
                raise FileFormatError(self.path, f"hull_cup{self.cups_of(g)[0]} is not a "
                                                 f"number: {value!r}") from None
            if 0 < h < 1:
                out[g] = 100.0 * h
        return out

    def cups_of(self, grain: str) -> List[int]:
        return [k for k in sorted(self.cups) if self.cups[k] == grain]

    @property
    def filled_cups(self) -> List[int]:
        return [k for k in sorted(self.cups) if self.cups[k] != EMPTY]

    def geometry(self) -> CupGeometry:
        kw = {}
        for key, attr in (("cup_circle_radius", "centre_radius"),
                          ("cup_centre_radius", "centre_radius"), ("cup_radius", "radius"),
                          ("cup_height", "height"), ("cup_gap", "gap")):
            if key in self.extra:
                kw[attr] = _positive_float(self.path, key, self.extra[key])
        if "n_cups" in self.extra:
            kw["n_cups"] = int(_positive_float(self.path, "n_cups", self.extra["n_cups"]))
        else:
            kw["n_cups"] = max(len(self.cups), 1)
        kw["phase_deg"] = (float(self.extra["cup_phase_deg"]) if "cup_phase_deg" in self.extra
                           else deck.cup_phase_deg(kw["n_cups"]))
        # keys a run folder lacks (runs older than run_info's geometry) take meshes/geometry.in's
        return CupGeometry.of_meshes(**kw)


def grain_cups(grains: pd.DataFrame) -> pd.Series:
    """Each grain's cup: the dump column ``v_cup``, or, in dumps written before it, the atom
    type (then one type per cup)."""
    cup = _model.default().column("grains_final.txt", "cup")
    if cup in grains.columns:
        return grains[cup].round().astype(int)
    return grains["type"]


def _positive_float(path: Path, key: str, value: str, allow_zero: bool = False) -> float:
    try:
        v = float(value.split()[0])
    except (ValueError, IndexError):
        raise FileFormatError(path, f"{key} should be a number, found {value!r}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise FileFormatError(path, f"{key} should be a {'non-negative' if allow_zero else 'positive'}"
                                    f" number, found {value!r}")
    return v


def _integer(path: Path, key: str, value: str, minimum: int = 0) -> int:
    try:
        v = int(value.split()[0])
    except (ValueError, IndexError):
        raise FileFormatError(path, f"{key} should be an integer, found {value!r}") from None
    if v < minimum:
        raise FileFormatError(path, f"{key} should be at least {minimum}, found {v}")
    return v


def read_run_info(path) -> RunInfo:
    """Parse and check ``run_info.txt`` (see the module docstring)."""
    path = Path(path)
    kv = readers.read_key_values(path, "run_info file")
    cup_keys = sorted((int(m.group(1)) for m in (re.fullmatch(r"cup(\d+)", k) for k in kv) if m))
    if not cup_keys:
        raise FileFormatError(path, "no cup1 .. cup6 lines: which grain is in which cup?")
    if cup_keys != list(range(1, len(cup_keys) + 1)):
        raise FileFormatError(path, f"cups should be numbered 1..N without gaps, found {cup_keys}")
    orphans = sorted(k for k in kv if re.fullmatch(r"grains_cup\d+", k)
                     and int(k[len("grains_cup"):]) not in cup_keys)
    if orphans:
        raise FileFormatError(path, f"{orphans[0]} names no cup (no line {orphans[0][7:]})")
    cups: Dict[int, str] = {}
    grains: Dict[int, int] = {}
    for k in cup_keys:
        g = kv[f"cup{k}"].strip().lower()
        if g != EMPTY and not GRAIN_NAME.match(g):
            raise FileFormatError(path, f"cup{k} holds {kv[f'cup{k}']!r}; expected a grain "
                                        f"preset name (e.g. {', '.join(deck.POOLED_GRAINS)}) or {EMPTY}")
        cups[k] = g
        key = f"grains_cup{k}"
        if key not in kv:
            raise FileFormatError(path, f"{key} missing (number of grains in cup {k})")
        grains[k] = _integer(path, key, kv[key])
        if g == EMPTY and grains[k] != 0:
            raise FileFormatError(path, f"cup{k} is empty but {key} is {grains[k]}")
        if g != EMPTY and grains[k] == 0:
            raise FileFormatError(path, f"cup{k} holds {g} but {key} is 0")
    # dehull_start_step is appended when the dehulling begins (decks/in.tadd): a run
    # stopped before that has none
    required = ("rpm", "retention", "scale", "dt")
    missing = [k for k in required if k not in kv]
    if missing:
        raise FileFormatError(path, f"missing key(s): {', '.join(missing)}")
    used = set(required) | {"dehull_start_step"} | {f"cup{k}" for k in cup_keys} | \
        {f"grains_cup{k}" for k in cup_keys}
    info = RunInfo(
        path=path,
        cups=cups,
        grains_per_cup=grains,
        rpm=_positive_float(path, "rpm", kv["rpm"], allow_zero=True),
        retention=_positive_float(path, "retention", kv["retention"]),
        scale=_positive_float(path, "scale", kv["scale"], allow_zero=True),
        dt=_positive_float(path, "dt", kv["dt"]),
        dehull_start_step=(_integer(path, "dehull_start_step", kv["dehull_start_step"])
                           if "dehull_start_step" in kv else None),
        extra={k: v for k, v in kv.items() if k not in used},
    )
    if not info.grain_types:
        raise FileFormatError(path, "every cup is empty")
    return info


def read_stages(path, allow_unfinished: bool = False) -> Dict[str, int]:
    """Parse ``stages.txt``: the step at which each stage began, in stage order. An
    interrupted run's file lacks its last stages: refused, unless ``allow_unfinished`` (then
    the stages it reached; a gap before one of them is still an error)."""
    path = Path(path)
    kv = readers.read_key_values(path, "stages file")
    missing = [s for s in STAGES if s not in kv]
    reached = [s for s in STAGES if s in kv]
    if missing and not (allow_unfinished and reached == list(STAGES[:len(reached)])):
        raise FileFormatError(path, f"missing stage(s): {', '.join(missing)} (expected "
                                    f"{', '.join(STAGES)})")
    stages = {s: _integer(path, s, kv[s]) for s in reached}
    for a, b in zip(reached, reached[1:]):
        if stages[b] < stages[a]:
            raise FileFormatError(path, f"stage {b} (step {stages[b]}) starts before {a} "
                                        f"(step {stages[a]})")
    return stages
