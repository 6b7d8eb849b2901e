"""The contract between ``decks/in.tadd`` and Python: the model of the experiment
(:mod:`tadd_post.model`, ``model/experiment.toml``) and the deck's own data files.

- :func:`options`: every ``-var`` of the deck, its default and its meaning, as the model
  declares them (the deck ``decks/in.tadd`` is generated from the same model); the
  defaults that come from the calibration are read from ``decks/calibration.in``, those of the
  geometry from the meshes' ``geometry.in``.
- :func:`grains` and :func:`preset`: the grain presets ``decks/grains/NAME.in`` (a user's own
  preset is a grain like the paper's two), their keys those of the model.
- :func:`geometry`: the mill's geometry, ``meshes/geometry.in`` (or the ``geometry.in`` that
  ``make meshes`` writes beside the meshes).
- :data:`RUN_INFO_KEYS`: the keys the deck writes to ``run_info.txt``.

Nothing here runs LIGGGHTS; :mod:`tadd_post.launch` builds the command line.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Tuple, Union

from . import model as _model
from .errors import FileFormatError, MissingFileError, TaddPostError

PathLike = Union[str, Path]

#: the folder of decks/ and meshes/geometry.in, the deck and the default geometry (paths.py:
#: the repository's in a checkout, the copies shipped in the package when installed)
from .paths import DECK, GEOMETRY, SOURCE_ROOT

EMPTY = "empty"                              # the preset of an empty cup: not a grain
GRAIN_NAME = re.compile(r"^[a-z][a-z0-9_]*$")  # decks/grains/README.md: a preset's file name
#: the model's values, read when used (:func:`tadd_post.model.module_values`):
#: N_CUPS, the cups of the default mill (the model's cupK options); POOLED_GRAINS, the paper's
#: grains (their presets' values are Tables 1-2; run folders written before every grain had its
#: pooled column v_pct_<grain> in removal.txt have it for these two only); RUN_INFO_KEYS, the
#: keys decks/in.tadd writes to run_info.txt (its section 4), in its order;
#: PRESET_KEYS, the keys every grain preset must give (the model's required grain keys)
__getattr__ = _model.module_values(__name__, {
    "N_CUPS": lambda m: m.n_cups,
    "POOLED_GRAINS": lambda m: m.cup_grains,
    "RUN_INFO_KEYS": lambda m: m.run_info_keys(),
    "PRESET_KEYS": lambda m: tuple(k for k, g in m.grain_keys.items() if g.required),
})

# an option: an index variable of one value (-var sets it); index variables of several values
# are the deck's cups (each cup's block of decks/in.tadd)
_INDEX = re.compile(r"^[ \t]*variable[ \t]+(\w+)[ \t]+index[ \t]+(\S+)[ \t]*(?:#.*)?$")
_EQUAL = re.compile(r"^\s*variable\s+(\w+)\s+(equal|string)\s+(\S+)")


class DeckError(TaddPostError):
    """The deck, a preset or the geometry file does not hold what the contract needs."""


@dataclass(frozen=True)
class Option:
    name: str
    default: str          # the deck's default, as -var would give it (geometry resolved)
    doc: str              # the meaning and unit, with its [default] note
    source: str           # the file (relative to the deck folder) that defines the default

    @property
    def documented_default(self) -> Optional[str]:
        """The text in the last [...] of the meaning (None if there is none)."""
        m = re.findall(r"\[([^\]]*)\]", self.doc)
        return m[-1] if m else None


def _read(path: Path, what: str) -> str:
    try:
        return path.read_text(errors="replace")
    except FileNotFoundError:
        raise MissingFileError(path, what) from None


def _strip_comment(value: str) -> str:
    return value.split("#", 1)[0].strip()


def _doc(o: "_model.Option") -> str:
    """The meaning with the unit after its first clause (unless it names it) and the default:
    ``grains' modulus of rigidity in the wear law, Pa; 0 = Table 1 [0]``."""
    text = o.meaning
    if o.unit and not re.search(rf"(^|\s){re.escape(o.unit)}\b", text):
        head, sep, rest = text.partition("; ")
        text = f"{head}, {o.unit}{sep}{rest}"
    return f"{text} [{o.default_text()}]"


def option_docs(deck: PathLike = DECK) -> Dict[str, str]:
    """Every option's meaning, unit and [default] note, as the model declares them."""
    return {n: _doc(o) for n, o in _model.default().options.items()}


def _index_lines(path: Path) -> Dict[str, str]:
    """The ``variable NAME index VALUE`` lines of one deck file (the first one wins)."""
    out: Dict[str, str] = {}
    for line in _read(path, "deck file").splitlines():
        m = _INDEX.match(line)
        if m:
            out.setdefault(m.group(1), m.group(2))
    return out


def _resolve(deck: Path, geometry_file: PathLike) -> Dict[str, Tuple[str, str]]:
    """Every option: (default, the deck file that defines it)."""
    folder = deck.parent
    calibration, geo = None, None
    out: Dict[str, Tuple[str, str]] = {}
    for name, o in _model.default().options.items():
        if o.default_from == "calibration":
            if calibration is None:
                calibration = _index_lines(folder / "calibration.in")
            if name in calibration:
                out[name] = (calibration[name], "calibration.in")
            elif o.fallback is not None:   # the deck's default after calibration.in
                out[name] = (o.fallback, deck.name)
            else:
                raise DeckError(f"{folder / 'calibration.in'} does not set {name}, and it has no "
                                "fallback: run tadd-post calibrate, or set -var " + name)
        elif o.default_from == "meshes":
            geo = geo if geo is not None else _geometry_values(Path(geometry_file))
            if o.mesh not in geo:
                raise DeckError(f"{deck}: the default of {name} is the meshes' {o.mesh}, which "
                                f"{geometry_file} does not define")
            out[name] = (geo[o.mesh], "geometry.in")
        else:
            out[name] = (o.default, deck.name)
    return out


def defaults(deck: PathLike = DECK, geometry_file: PathLike = GEOMETRY) -> Dict[str, str]:
    """Every -var of the deck and its default (the model's; the calibration's from the deck's
    ``calibration.in``, the geometry's from ``geometry_file``)."""
    return {n: v for n, (v, _) in _resolve(Path(deck), geometry_file).items()}


def speed_preset(name: str, deck: PathLike = DECK) -> Dict[str, str]:
    """The defaults ``-var speed NAME`` sets (empty for ``fast``, whose values are the
    options' own defaults)."""
    opts = _model.default().options
    known = list(opts["speed"].check.choices) if "speed" in opts else []
    if name not in known:
        raise DeckError(f"-var speed {name}: no preset of that name in the model (nor in {deck}); "
                        f"known: {', '.join(known) or 'none'}")
    return {n: o.speed[name] for n, o in opts.items() if name in o.speed}


def effective_defaults(variables: Mapping[str, str], deck: PathLike = DECK) -> Dict[str, str]:
    """The defaults a run with these ``-var`` values gets: the deck's, with those of its speed
    preset (``-var speed``) in place where the preset sets them."""
    out = defaults(deck)
    out.update(speed_preset(variables.get("speed", out.get("speed", "fast")), deck))
    return out


def options(deck: PathLike = DECK, geometry_file: PathLike = GEOMETRY) -> Dict[str, Option]:
    """Every -var of the deck with its default and meaning, in the model's order."""
    deck = Path(deck)
    resolved = _resolve(deck, geometry_file)
    docs = option_docs(deck)
    return {n: Option(n, v, docs[n], src) for n, (v, src) in resolved.items()}


# --------------------------------------------------------------------------------------------
# grain presets
# --------------------------------------------------------------------------------------------

def run_grains(cups: Mapping[int, str]) -> List[str]:
    """The grains of a run, ``cups`` being cup number -> what it holds: each once, in the order
    of its first cup. That is the order of the grains' atom types and of their pooled columns
    v_pct_<grain> (% removed by mass over all cups of the grain: each cup's block of decks/in.tadd, the
    one definition) in removal.txt and on the screen."""
    out: List[str] = []
    for k in sorted(cups):
        if cups[k] != EMPTY and cups[k] not in out:
            out.append(cups[k])
    return out


def grains_dir(deck: PathLike = DECK) -> Path:
    return Path(deck).parent / "grains"


def grains(deck: PathLike = DECK) -> List[str]:
    """The grains a cup can hold: every preset ``decks/grains/NAME.in`` but ``empty``, sorted
    (the paper's sorghum and millet and any preset of the user's)."""
    folder = grains_dir(deck)
    if not folder.is_dir():
        raise MissingFileError(folder, "folder of grain presets")
    names = sorted(f.stem for f in folder.glob("*.in") if f.stem != EMPTY)
    bad = [n for n in names if not GRAIN_NAME.match(n)]
    if bad:
        raise DeckError(f"{folder}: preset name(s) {', '.join(bad)}: a grain's name is lower-case "
                        "letters, digits and _ (decks/grains/README.md)")
    return names


def grain_hint(name: str, known: List[str], otherwise: bool = True) -> str:
    """What to say of a grain that is no preset: the closest names (``; did you mean
    hard_sorghum?``), else (``otherwise``) the grains there are. The one hint of tadd-post run
    and of sweep files (the deck's own check names the missing file only)."""
    close = difflib.get_close_matches(name, known + [EMPTY], n=3, cutoff=0.6)
    if close:
        return f"; did you mean {' or '.join(close)}?"
    return f"; the grains are {', '.join(known)} (or {EMPTY})" if otherwise else ""


def preset(grain: str, deck: PathLike = DECK) -> Dict[str, object]:
    """The values of a grain preset: ``grain_name`` as text, the others as numbers. Every key of
    :data:`PRESET_KEYS` must be there, each within its range (decks/grains/README.md lists
    them); an optional key the preset lacks gets the model's default, as in the deck."""
    path = grains_dir(deck) / f"{grain}.in"
    if not path.is_file():
        known = ", ".join(grains(deck)) if grains_dir(deck).is_dir() else "none"
        raise DeckError(f"no preset {path} for grain {grain!r}; known grains: {known}")
    out: Dict[str, object] = {}
    for lineno, line in enumerate(_read(path, "grain preset").splitlines(), start=1):
        m = _EQUAL.match(line)
        if not m or not m.group(1).startswith("grain_"):
            continue
        key, style, value = m.group(1), m.group(2), _strip_comment(line.split(None, 3)[3])
        if style == "string":
            out[key] = value
            continue
        try:
            out[key] = float(value)
        except ValueError:
            raise FileFormatError(path, f"{key} should be a number, found {value!r}",
                                  line=lineno) from None
    required = [k for k, g in _model.default().grain_keys.items() if g.required]
    missing = [k for k in required if k not in out]
    if missing:
        raise FileFormatError(path, f"missing {', '.join(missing)} (decks/grains/README.md)")
    for key, spec in _model.default().grain_keys.items():
        if key not in out:   # an optional key: the deck's default (decks/lib/grain_defaults.in)
            out[key] = spec.default if spec.style == "string" else float(spec.default)
        elif spec.range and spec.style != "string" and not spec.in_range(out[key]):
            raise FileFormatError(path, f"{key} {out[key]:g}{' ' + spec.unit if spec.unit else ''}"
                                        f" is outside {spec.range_text()}, the "
                                        "values it can have (decks/grains/README.md)")
    if out["grain_name"] != grain:
        raise FileFormatError(path, f"grain_name is {out['grain_name']!r}, the file is named "
                                    f"{grain!r}: they must agree")
    return out


_OVERRIDES = re.compile(r"\s*\([^()]*-var [^()]*\)|;\s*used with -var.*$")


def preset_sources(grain: str, deck: PathLike = DECK) -> Dict[str, str]:
    """Where each value of a grain preset comes from, as its own comment says (``Table 1``,
    ``lab: ...``, ``default of the model``), the notes on which -var overrides it left out;
    a key without a comment is absent."""
    path = grains_dir(deck) / f"{grain}.in"
    out: Dict[str, str] = {}
    for line in _read(path, "grain preset").splitlines():
        m = _EQUAL.match(line)
        if m and m.group(1).startswith("grain_") and "#" in line:
            text = _OVERRIDES.sub("", line.split("#", 1)[1]).strip(" .;,")
            if text:
                out[m.group(1)] = text
    return out


# --------------------------------------------------------------------------------------------
# geometry
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Geometry:
    """The mill (m): the disk, and cups of ``cup_radius`` x ``cup_height`` whose axes stand on a
    circle of ``cup_circle_radius``, their rims ``cup_gap`` above the disk."""

    disk_radius: float
    cup_radius: float
    cup_height: float
    n_cups: int
    cup_circle_radius: float
    cup_gap: float
    cup_phase_deg: float = 0.0


def cup_phase_deg(n_cups: int) -> float:
    """Cup 1's angle from +x, degrees, as make meshes turns the cups: the model's phase rule
    (the two-process cut at x = 0 then falls midway between two cups; 6 cups: 0)."""
    return _model.default().cup_phase_deg(n_cups)


def mill_cups(mesh_dir: Optional[PathLike] = None) -> int:
    """The cups of the mill whose meshes are in ``mesh_dir`` (default: those make builds): its
    ``geometry.in``, else the source's meshes/geometry.in (meshes not built yet)."""
    from . import paths
    built = Path(paths.MESH_DIR if mesh_dir is None else mesh_dir) / "geometry.in"
    return geometry(built if built.is_file() else GEOMETRY).n_cups


def _geometry_values(path: Path) -> Dict[str, str]:
    out: Dict[str, str] = {}
    for line in _read(path, "geometry file (meshes/geometry.in)").splitlines():
        m = _EQUAL.match(line)
        if m and m.group(1).startswith("mesh_"):
            out[m.group(1)] = _strip_comment(m.group(3))
    return out


def geometry(path: PathLike = GEOMETRY) -> Geometry:
    """The geometry of ``meshes/geometry.in`` (the defaults) or of the ``geometry.in`` that
    ``make meshes`` writes beside the meshes it built (give that path, or its folder)."""
    path = Path(path)
    if path.is_dir():
        path = path / "geometry.in"
    values = _geometry_values(path)
    kw = {}
    for name in Geometry.__dataclass_fields__:
        if name == "cup_phase_deg":
            continue
        key = f"mesh_{name}"
        if key not in values:
            raise FileFormatError(path, f"no 'variable {key} equal VALUE' line")
        try:
            v = float(values[key])
        except ValueError:
            raise FileFormatError(path, f"{key} should be a number, found {values[key]!r}") from None
        if not v > 0:
            raise FileFormatError(path, f"{key} should be > 0, found {values[key]}")
        kw[name] = int(v) if name == "n_cups" else v
    # the source defaults (meshes/geometry.in) give no phase: make meshes works it out
    phase = values.get("mesh_cup_phase_deg")
    kw["cup_phase_deg"] = float(phase) if phase is not None else cup_phase_deg(kw["n_cups"])
    return Geometry(**kw)
