"""The parts of the model, as :func:`tadd_post.model.load` gives them: an option and its
check, a grain preset's key, an output file and its columns, another deck, the loads' layout,
and :class:`Model` itself with its accessors (the cups, their angles, the run_info keys)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Optional, Tuple

from ..errors import TaddPostError


@dataclass(frozen=True)
class Check:
    """How the deck checks an option: bounds (text, as the message says them), choices, a whole
    number, or a raw ``require`` expression with its own message."""

    gt: Optional[str] = None
    ge: Optional[str] = None
    lt: Optional[str] = None
    le: Optional[str] = None
    choices: Tuple[str, ...] = ()
    whole: bool = False
    note: str = ""
    expr: str = ""
    message: str = ""

    @property
    def lower(self) -> Optional[Tuple[str, bool]]:
        """(bound, open) of the lower end, or None."""
        return (self.gt, True) if self.gt is not None else \
            (self.ge, False) if self.ge is not None else None

    @property
    def upper(self) -> Optional[Tuple[str, bool]]:
        return (self.lt, True) if self.lt is not None else \
            (self.le, False) if self.le is not None else None


@dataclass(frozen=True)
class Option:
    """A ``-var`` of decks/in.tadd."""

    name: str
    default: Optional[str]     # None: default_from says where it comes from
    unit: str
    meaning: str
    default_from: str = ""     # "", "calibration" or "meshes"
    mesh: str = ""             # the geometry.in variable of a "meshes" default
    fallback: Optional[str] = None   # a calibration default for a calibration.in without it
    speed: Dict[str, str] = field(default_factory=dict)
    check: Optional[Check] = None
    checked_in: str = ""
    run_info: bool = False
    run_info_key: str = ""
    run_info_value: str = ""
    zero_means: str = ""       # 0 stands for each grain's own value, this preset key

    @property
    def info_key(self) -> str:
        return self.run_info_key or self.name

    @property
    def info_value(self) -> str:
        return self.run_info_value or "${%s}" % self.name

    def default_text(self) -> str:
        """The default as the docs and ``tadd-post run --list`` say it."""
        if self.default_from == "calibration":
            return "decks/calibration.in"
        if self.default_from == "meshes":
            return "from the meshes"
        if self.speed:
            return ", ".join([f"fast {self.default}"] + [f"{k} {v}" for k, v in self.speed.items()])
        return str(self.default)


@dataclass(frozen=True)
class GrainKey:
    name: str
    unit: str
    meaning: str
    required: bool
    default: Optional[str]
    style: str = "equal"       # "equal" (a number) or "string"
    range: Optional[Tuple[str, str]] = None
    upper_open: bool = False   # the range excludes its upper end
    range_note: str = ""       # why the range is what it is
    deck_check: Optional[Dict[str, str]] = None   # {unless, says}: the deck checks the range too

    def in_range(self, value: float) -> bool:
        """Whether ``value`` is inside the key's physical range (the one test of it)."""
        if self.range is None:
            return True
        lo, hi = float(self.range[0]), float(self.range[1])
        return lo <= value < hi if self.upper_open else lo <= value <= hi

    def range_text(self) -> str:
        """The range as the docs and messages say it: ``0 to 1``, or ``[0, 0.5)``."""
        if self.range is None:
            return ""
        lo, hi = self.range
        return f"[{lo}, {hi})" if self.upper_open else f"{lo} to {hi}"


@dataclass(frozen=True)
class Column:
    name: str                  # as LIGGGHTS writes it, {k} for the cup, {grain} for the grain
    unit: str
    quantity: str              # the readers' tidy name
    meaning: str
    per_cup: bool = False
    per_grain: bool = False    # one column per grain of the run, in the order of its type
    optional: bool = False     # run folders without it stay readable
    label: str = ""

    def of_cup(self, k: int) -> str:
        return self.name.replace("{k}", str(k))

    def of_grain(self, grain: str) -> str:
        return self.name.replace("{grain}", grain)


@dataclass(frozen=True)
class Output:
    file: str
    kind: str
    by: str                    # "deck" or "tadd-post"
    meaning: str
    per_cup: bool = False
    variable: str = ""         # the deck's string variable holding its columns
    columns: Tuple[Column, ...] = ()
    marks_run: bool = False    # a folder holding it holds a run
    per_cup_keys: Tuple[dict, ...] = ()
    later_keys: Tuple[dict, ...] = ()
    keys: Tuple[dict, ...] = ()        # a key_value file's keys {key, value, meaning}, in order

    def of_cup(self, k: int) -> str:
        return self.file.replace("{k}", str(k))

    def tidy_names(self) -> Dict[str, str]:
        """The name LIGGGHTS gives each column (not per cup or grain) -> its tidy name."""
        return {c.name: c.quantity for c in self.columns if not (c.per_cup or c.per_grain)}

    def column(self, quantity: str) -> Column:
        """The column the readers call ``quantity`` (its tidy name): the one place a reader
        learns the name LIGGGHTS gives it (``f_wear[1]``, ``v_pct_cup{k}``)."""
        for c in self.columns:
            if c.quantity == quantity:
                return c
        raise TaddPostError(f"the model declares no column {quantity!r} of {self.file}; it has "
                            f"{', '.join(c.quantity for c in self.columns) or 'none'}")


@dataclass(frozen=True)
class Deck:
    """Another deck of the project (``[deck.NAME]``): its options and the files it writes,
    declared as those of decks/in.tadd; ``lib`` holds its generated include files."""

    name: str
    file: str
    lib: str
    meaning: str
    options: Dict[str, Option]
    outputs: Dict[str, Output]

    def output(self, name: str) -> Output:
        if name not in self.outputs:
            raise TaddPostError(f"the model declares no output {name!r} of {self.file}; it has "
                                f"{', '.join(self.outputs)}")
        return self.outputs[name]

    def column(self, file: str, quantity: str) -> str:
        """The name of ``file``'s column the readers call ``quantity`` (:meth:`Output.column`)."""
        return self.output(file).column(quantity).name


@dataclass(frozen=True)
class LoadsLayout:
    """fix abrasive/wear's loads (the model's [loads]): the bins, the per-grain columns, the
    global array's columns; each entry a dict of enum (the C++ name), and for the array's
    quantities quantity (the readers' name) and binned_by (force or energy)."""
    bins: int
    bins_per_decade: int
    low: Dict[str, float]             # the first bin's lower edge: force (N), energy (J)
    grain_columns: Tuple[dict, ...]
    array_fixed: Tuple[dict, ...]
    block: Tuple[dict, ...]           # per kind of contact, in its block
    after_blocks: Tuple[dict, ...]    # per kind, after all the kinds' blocks

    @property
    def quantities(self) -> Tuple[str, ...]:
        return tuple(q["quantity"] for q in self.block)

    @property
    def energy_quantities(self) -> Tuple[str, ...]:
        return tuple(q["quantity"] for q in self.block + self.after_blocks if q["binned_by"] == "energy")


@dataclass(frozen=True)
class Model:
    path: Path
    options: Dict[str, Option]        # in the model's order; cup{k} expanded to cup1..cupN
    cup_defaults: Tuple[str, ...]     # what each cup of the default mill holds by default
    cup_grains: Tuple[str, str]       # the default mill's two grains: first half, rest
    max_cups: int                     # the most cups a mill has
    grain_keys: Dict[str, GrainKey]
    mill: dict
    outputs: Dict[str, Output]
    loads: LoadsLayout
    decks: Dict[str, Deck] = field(default_factory=dict)   # the other decks, by name

    def deck(self, name: str) -> Deck:
        """The other deck ``name`` (``[deck.NAME]``), e.g. ``dehuller``."""
        if name not in self.decks:
            raise TaddPostError(f"the model declares no deck {name!r}; it has "
                                f"{', '.join(self.decks) or 'none'}")
        return self.decks[name]

    @property
    def n_cups(self) -> int:
        """The cups of the default mill (the paper's six)."""
        return len(self.cup_defaults)

    def cup_phase_deg(self, n_cups: int) -> float:
        """Cup 1's angle from +x, degrees, on a mill of n_cups (the model's phase rule, as make
        meshes turns the cups)."""
        return self.mill["cup_angle"]["phase_deg"].of(n_cups=n_cups)

    def cup_angle(self, k: int, n_cups: int, phase_deg: float) -> float:
        """Cup k's angle from +x, radians, on a mill of n_cups whose cup 1 stands at phase_deg
        (the model's rule; the deck's phase is phase_deg*PI/180, decks/in.tadd)."""
        return self.mill["cup_angle"]["angle"].of(k=k, n_cups=n_cups,
                                                  phase=phase_deg * math.pi / 180)

    def cup_defaults_for(self, n_cups: int) -> Tuple[str, ...]:
        """What cups 1..max_cups hold by default on a mill of n_cups: the first half the first
        grain, the rest of the mill the second, cups the mill lacks empty."""
        first, second = self.cup_grains
        return tuple(first if k <= n_cups / 2 else second if k <= n_cups else "empty"
                     for k in range(1, self.max_cups + 1))

    def output(self, name: str) -> Output:
        return self.outputs[name]

    def column(self, file: str, quantity: str) -> str:
        """The name of ``file``'s column the readers call ``quantity`` (:meth:`Output.column`)."""
        return self.outputs[file].column(quantity).name

    def run_info_keys(self, n_cups: Optional[int] = None) -> Tuple[str, ...]:
        """The keys of run_info.txt, in the order the deck writes them."""
        n = n_cups or self.n_cups
        info = self.outputs["run_info.txt"]
        keys = [d["key"].replace("{k}", str(k)) for k in range(1, n + 1) for d in info.per_cup_keys]
        keys += [o.info_key for o in self.options.values() if o.run_info]
        keys += [d["key"] for d in info.later_keys]
        return tuple(keys)
