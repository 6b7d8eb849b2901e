"""The checks of tadd-post run's options before anything starts: their names against the
deck's options, a cup's grain against the presets, their values by the deck's own checks
(``-var check_only 1``), and a fresh output folder."""

from __future__ import annotations

import datetime as _dt
import difflib
import re
import subprocess
from pathlib import Path
from typing import Dict, Mapping, Optional, Sequence, Tuple

from .. import deck, launch
from ..errors import TaddPostError


#: options the front end sets itself
RESERVED = {"out": "use --out DIR (or --name)", "overwrite": "use --overwrite",
            "check_only": "set by tadd-post run to check the options",
            "resume": "use tadd-post run --resume RUN"}


class OptionError(TaddPostError):
    """A -var option of the deck that does not exist, is given twice or is reserved."""


def parse_assignments(pairs: Sequence[Tuple[str, str]], words: Sequence[str]) -> Dict[str, str]:
    """``-var NAME VALUE`` pairs and ``NAME=VALUE`` words as one dict; a name given twice is an
    error (LIGGGHTS would keep the first and drop the second without a word)."""
    out: Dict[str, str] = {}
    items = list(pairs)
    for w in words:
        name, eq, value = w.partition("=")
        if not eq or not name:
            raise OptionError(f"{w!r}: expected NAME=VALUE (or -var NAME VALUE)")
        items.append((name, value))
    for name, value in items:
        if name in out:
            raise OptionError(f"-var {name} given twice ({out[name]} and {value})")
        out[name] = value
    return out


def check_names(variables: Mapping[str, str], options: Mapping[str, object],
                deck_path: Path) -> None:
    """Every name must be an option of the deck; the error suggests the closest ones."""
    for name in variables:
        if name in RESERVED:
            raise OptionError(f"-var {name}: {RESERVED[name]}")
        if name not in options:
            close = difflib.get_close_matches(name, list(options), n=3, cutoff=0.6)
            hint = f"; did you mean {' or '.join(close)}?" if close else \
                "; 'tadd-post run --list' shows them all"
            raise OptionError(f"-var {name}: {deck_path.name} has no such option{hint}")


_CUP_OPTION = re.compile(r"cup\d+")


def check_grains(variables: Mapping[str, str], deck_path: Path) -> None:
    """A cup's grain must be a preset of the deck (``decks/grains/NAME.in``, or of the
    ``deck_dir`` given) or empty; the error suggests the closest names (the deck's own check
    names the missing file only)."""
    folder = Path(variables["deck_dir"]) if "deck_dir" in variables else Path(deck_path).parent
    known = None
    for name, value in variables.items():
        if not _CUP_OPTION.fullmatch(name) or value == deck.EMPTY:
            continue
        known = deck.grains(folder / deck_path.name) if known is None else known
        if value not in known:
            raise OptionError(f"-var {name}: unknown grain {value}: there is no preset "
                              f"{folder.name}/grains/{value}.in{deck.grain_hint(value, known)}")


def fresh_out_dir(runs_dir: Path, name: str, now: Optional[_dt.datetime] = None) -> Path:
    """``runs_dir/<name>-<YYYYmmdd-HHMMSS>``, with -2, -3 ... if that exists already."""
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name):
        raise OptionError(f"--name {name!r}: letters, digits, '_', '.' and '-' only")
    stamp = (now or _dt.datetime.now()).strftime("%Y%m%d-%H%M%S")
    out = runs_dir / f"{name}-{stamp}"
    k = 2
    while out.exists():
        out = runs_dir / f"{name}-{stamp}-{k}"
        k += 1
    return out


def check_values(deck_path: Path, out: Path, variables: Mapping[str, str], overwrite: bool,
                 cwd: Path, launcher: Path = launch.LAUNCHER,
                 replace_hint: str = "") -> None:
    """Run the deck's own checks of every option (and of the out folder) and nothing else:
    ``-var check_only 1`` makes it stop before it writes anything. A folder holding a run is
    refused in tadd-post's words (:func:`tadd_post_words`, ``replace_hint``: what the command
    offers instead, default :data:`REPLACE_HINT`)."""
    replace_hint = replace_hint or REPLACE_HINT
    extra = dict(variables, check_only=1, overwrite=int(overwrite))
    cmd = launch.deck_command(deck_path, out, extra, launcher)
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, errors="replace",
                          stdin=subprocess.DEVNULL)
    errors = [l.strip() for l in (proc.stdout + proc.stderr).splitlines()
              if l.startswith("ERROR")]
    if proc.returncode != 0 or errors:
        msg = errors[0] if errors else (proc.stdout + proc.stderr).strip()[-500:]
        raise OptionError(tadd_post_words(re.sub(r"^ERROR: | \([^()]*\.cpp:\d+\)$", "", msg),
                                          replace_hint))


#: the deck's words for the output folder (decks/in.tadd), for a direct deck run
_DECK_OUT_REFUSED = re.compile(r"^-var out (\S+) holds a previous run \(([^)]*)\): give another "
                               r"-var out, or -var overwrite 1 to replace it$")
#: what tadd-post run offers instead of -var overwrite 1
REPLACE_HINT = "give another --out (or --name for a fresh folder), or --overwrite to replace it"


def tadd_post_words(message: str, replace_hint: str = REPLACE_HINT) -> str:
    """The deck's refusal of a folder holding a run, in the words of tadd-post's options (its
    -var out and -var overwrite are set by tadd-post from --out and --overwrite)."""
    m = _DECK_OUT_REFUSED.match(message)
    if not m:
        return message
    return f"--out {m.group(1)} holds a previous run ({m.group(2)}): {replace_hint}"
