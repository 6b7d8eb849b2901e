"""The model of the TADD experiment (``experiment.toml``): the deck's options, the grain
presets' keys, the mill and the files of a run folder, declared once.

:func:`load` reads and checks it into :class:`Model`; :mod:`tadd_post.model.generate` writes the
deck's include files and the docs from it (``python -m tadd_post.model``).
"""

from __future__ import annotations

import ast
import dataclasses
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional, Tuple, Union

from ..errors import FileFormatError, MissingFileError, TaddPostError

try:  # Python 3.11 and later
    import tomllib as _toml
except ImportError:  # pragma: no cover - Python 3.9, 3.10
    import tomli as _toml

PathLike = Union[str, Path]
MODEL = Path(__file__).resolve().parent / "experiment.toml"
NAME = re.compile(r"^[a-z][a-z0-9_]*$")
DEFAULT_FROM = ("calibration", "meshes")
OUTPUT_KINDS = ("ave/time", "dump", "vtk", "key_value", "log", "text", "csv", "folder")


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


class Rule:
    """An expression of the model (the cup-angle rule): numbers, the names it is given,
    ``PI``, ``+ - * /``, parentheses and ``floor()``; :meth:`of` computes it, :meth:`text`
    writes it for the deck or gmsh with other names."""

    _NODES = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Add, ast.Sub, ast.Mult, ast.Div,
              ast.USub, ast.UAdd, ast.Constant, ast.Name, ast.Load, ast.Call)
    _OPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b,
            ast.Mult: lambda a, b: a * b, ast.Div: lambda a, b: a / b}

    def __init__(self, path: Path, where: str, text: str, names: Tuple[str, ...]):
        self.source, self.names = text, names
        try:
            self.tree = ast.parse(text, mode="eval")
        except SyntaxError:
            _fail(path, f"{where}: {text!r} is not an expression")
        for node in ast.walk(self.tree):
            if not isinstance(node, self._NODES):
                _fail(path, f"{where}: {text!r}: {type(node).__name__} is not allowed "
                            "(numbers, names, + - * /, parentheses, floor())")
            if isinstance(node, ast.Name) and node.id not in names + ("PI", "floor"):
                _fail(path, f"{where}: {text!r} names {node.id}; it may name "
                            f"{', '.join(names + ('PI',))}")
            if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name)
                                                   and node.func.id == "floor"
                                                   and len(node.args) == 1 and not node.keywords):
                _fail(path, f"{where}: {text!r}: the one function is floor(x)")
            if isinstance(node, ast.Constant) and not isinstance(node.value, (int, float)):
                _fail(path, f"{where}: {text!r}: {node.value!r} is not a number")

    def of(self, **values: float) -> float:
        """The value for these names (as Python's floats: 0.1 + 0.2 as gmsh and LIGGGHTS add)."""
        def ev(n):
            if isinstance(n, ast.Expression):
                return ev(n.body)
            if isinstance(n, ast.Constant):
                return n.value
            if isinstance(n, ast.Name):
                return math.pi if n.id == "PI" else values[n.id]
            if isinstance(n, ast.UnaryOp):
                return -ev(n.operand) if isinstance(n.op, ast.USub) else ev(n.operand)
            if isinstance(n, ast.Call):
                return math.floor(ev(n.args[0]))
            return self._OPS[type(n.op)](ev(n.left), ev(n.right))
        return float(ev(self.tree))

    def text(self, **names: str) -> str:
        """The expression without blanks, each name (and PI) written as ``names`` says."""
        import re as _re
        return _re.sub(r"[A-Za-z_][A-Za-z_0-9]*",
                       lambda m: names.get(m.group(0), m.group(0)), self.source.replace(" ", ""))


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


def _fail(path: Path, what: str):
    raise FileFormatError(path, what)


def _text(path: Path, where: str, value, key: str) -> str:
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        _fail(path, f"{where}: {key} should be text, found {value!r}")
    return str(value)


def _check(path: Path, name: str, spec) -> Check:
    if not isinstance(spec, dict):
        _fail(path, f"option {name}: check should be a table, found {spec!r}")
    known = set(Check.__dataclass_fields__)
    unknown = sorted(set(spec) - known)
    if unknown:
        _fail(path, f"option {name}: check has unknown key(s) {', '.join(unknown)}; known: "
                    f"{', '.join(sorted(known))}")
    kw = {k: _text(path, f"option {name}", v, k) for k, v in spec.items()
          if k in ("gt", "ge", "lt", "le", "note", "expr", "message")}
    for lo, hi in (("gt", "ge"), ("lt", "le")):
        if lo in kw and hi in kw:
            _fail(path, f"option {name}: check gives both {lo} and {hi}")
    for k in ("gt", "ge", "lt", "le"):
        if k in kw:
            try:
                float(kw[k])
            except ValueError:
                _fail(path, f"option {name}: check {k} should be a number, found {kw[k]!r}")
    if "choices" in spec:
        kw["choices"] = tuple(_text(path, f"option {name}", c, "choices") for c in spec["choices"])
    if spec.get("whole"):
        kw["whole"] = True
    c = Check(**kw)
    if bool(c.expr) != bool(c.message):
        _fail(path, f"option {name}: a raw check gives both expr and message")
    if not (c.lower or c.upper or c.choices or c.expr):
        _fail(path, f"option {name}: check says nothing (gt, ge, lt, le, choices or expr)")
    return c


def _options(path: Path, entries, cups: bool = True) -> Tuple[Dict[str, Option], Tuple[str, ...]]:
    out: Dict[str, Option] = {}
    need_cups, cups = cups, ()
    known = set(Option.__dataclass_fields__) | ({"cups"} if need_cups else set())
    for i, e in enumerate(entries, start=1):
        if not isinstance(e, dict) or "name" not in e:
            _fail(path, f"option #{i} has no name")
        name = e["name"]
        unknown = sorted(set(e) - known)
        if unknown:
            _fail(path, f"option {name}: unknown key(s) {', '.join(unknown)}")
        for key in ("unit", "meaning"):
            if key not in e:
                _fail(path, f"option {name}: no {key}")
        kw = dict(name=name, unit=e["unit"], meaning=e["meaning"],
                  default=None if "default" not in e else _text(path, f"option {name}", e["default"], "default"),
                  default_from=e.get("default_from", ""), mesh=e.get("mesh", ""),
                  fallback=e.get("fallback"), speed=dict(e.get("speed", {})),
                  check=_check(path, name, e["check"]) if "check" in e else None,
                  checked_in=e.get("checked_in", ""), run_info=bool(e.get("run_info", False)),
                  run_info_key=e.get("run_info_key", ""), run_info_value=e.get("run_info_value", ""),
                  zero_means=e.get("zero_means", ""))
        if kw["default_from"] and kw["default_from"] not in DEFAULT_FROM:
            _fail(path, f"option {name}: default_from {kw['default_from']!r}; known: "
                        f"{', '.join(DEFAULT_FROM)}")
        if kw["default_from"] == "meshes" and not kw["mesh"]:
            _fail(path, f"option {name}: a default from the meshes names its geometry.in variable (mesh)")
        if name == "cup{k}" and need_cups:
            rule = e.get("cups", {})
            if not isinstance(rule, dict) or set(rule) != {"first_half", "second_half", "max"}:
                _fail(path, "option cup{k}: cups = { first_half = GRAIN, second_half = GRAIN, "
                            "max = N } says what the cups hold by default")
            cups = (str(rule["first_half"]), str(rule["second_half"]), int(rule["max"]))
            for k in range(1, cups[2] + 1):
                out[f"cup{k}"] = Option(**dict(kw, name=f"cup{k}", default="(the mill's)"))
            continue
        if not NAME.match(name):
            _fail(path, f"option {name!r}: a name is lower-case letters, digits and _")
        if kw["default"] is None and not kw["default_from"]:
            _fail(path, f"option {name}: no default (or default_from)")
        if kw["check"] is None and not kw["checked_in"]:
            _fail(path, f"option {name}: no check (or checked_in, the file that checks it)")
        if name in out:
            _fail(path, f"option {name} is declared twice")
        out[name] = Option(**kw)
    if need_cups and not cups:
        _fail(path, "no option cup{k}: what the cups hold")
    return out, cups


def _columns(path: Path, where: str, entries) -> Tuple[Column, ...]:
    out = []
    for c in entries:
        for key in ("name", "unit", "quantity", "meaning"):
            if key not in c:
                _fail(path, f"{where}: a column without {key}: {c!r}")
        for key in ("unit", "quantity"):
            if " " in c[key]:
                _fail(path, f"{where}: column {c['name']}: {key} {c[key]!r} has a blank "
                            "(manifest.txt is one word a field)")
        out.append(Column(name=c["name"], unit=c["unit"], quantity=c["quantity"],
                          meaning=c["meaning"], per_cup=bool(c.get("per_cup", "{k}" in c["name"])),
                          per_grain="{grain}" in c["name"],
                          optional=bool(c.get("optional", False)), label=c.get("label", "")))
    return tuple(out)


def _outputs(path: Path, entries, run_info: bool = True) -> Dict[str, Output]:
    out: Dict[str, Output] = {}
    for e in entries:
        name = e.get("file", "?")
        if e.get("kind") not in OUTPUT_KINDS:
            _fail(path, f"output {name}: kind {e.get('kind')!r}; known: {', '.join(OUTPUT_KINDS)}")
        o = Output(file=name, kind=e["kind"], by=e.get("by", "deck"), meaning=e.get("meaning", ""),
                   per_cup=bool(e.get("per_cup", False)), variable=e.get("variable", ""),
                   columns=_columns(path, f"output {name}", e.get("columns", ())),
                   marks_run=bool(e.get("marks_run", False)),
                   per_cup_keys=tuple(e.get("per_cup_keys", ())),
                   later_keys=tuple(e.get("later_keys", ())),
                   keys=tuple(e.get("keys", ())))
        for d in o.keys:
            if not isinstance(d, dict) or set(d) != {"key", "value", "meaning"}:
                _fail(path, f"output {name}: a key is {{ key = NAME, value = TEXT, meaning = "
                            f"TEXT }}, found {d!r}")
        if o.kind == "ave/time" and o.by == "deck":
            if not o.variable:
                _fail(path, f"output {name}: a table of the deck names its columns' variable")
            cols = [c.name for c in o.columns]
            if cols[:1] != ["TimeStep"]:
                _fail(path, f"output {name}: fix ave/time writes TimeStep first")
        if name in out:
            _fail(path, f"output {name} is declared twice")
        out[name] = o
    if run_info and "run_info.txt" not in out:
        _fail(path, "no output run_info.txt")
    return out


def _grain_keys(path: Path, entries) -> Dict[str, GrainKey]:
    out: Dict[str, GrainKey] = {}
    for e in entries:
        name = e.get("name", "?")
        if not name.startswith("grain_"):
            _fail(path, f"grain key {name}: a preset's keys start with grain_")
        required = bool(e.get("required", False))
        if required == ("default" in e):
            _fail(path, f"grain key {name}: either required = true or a default")
        rng = e.get("range")
        check = e.get("deck_check")
        if check is not None and (not isinstance(check, dict) or set(check) != {"unless", "says"}
                                  or not rng):
            _fail(path, f"grain key {name}: deck_check = {{ unless = CONDITION, says = TEXT }} "
                        "checks a range: the key needs one")
        out[name] = GrainKey(name=name, unit=e.get("unit", ""), meaning=e.get("meaning", ""),
                             required=required,
                             default=None if required else str(e["default"]),
                             style=e.get("style", "equal"),
                             range=tuple(str(v) for v in rng) if rng else None,
                             upper_open=bool(e.get("upper_open", False)),
                             range_note=e.get("range_note", ""),
                             deck_check=dict(check) if check else None)
    return out


def _decks(path: Path, tables) -> Dict[str, Deck]:
    out: Dict[str, Deck] = {}
    if not isinstance(tables, dict):
        _fail(path, f"deck should be a table of decks ([deck.NAME]), found {tables!r}")
    for name, t in tables.items():
        missing = [k for k in ("file", "lib", "option", "output") if k not in t]
        if missing:
            _fail(path, f"deck {name}: no {', '.join(missing)}")
        unknown = sorted(set(t) - {"file", "lib", "meaning", "option", "output"})
        if unknown:
            _fail(path, f"deck {name}: unknown key(s) {', '.join(unknown)}")
        options, _ = _options(path, t["option"], cups=False)
        out[name] = Deck(name=name, file=t["file"], lib=t["lib"], meaning=t.get("meaning", ""),
                         options=options, outputs=_outputs(path, t["output"], run_info=False))
    return out


def _loads(path: Path, e: dict) -> LoadsLayout:
    for key in ("bins", "bins_per_decade", "low", "grain_columns", "array_fixed", "block", "after_blocks"):
        if key not in e:
            _fail(path, f"[loads] has no {key}")
    if set(e["low"]) != {"force", "energy"}:
        _fail(path, f"[loads] low: force and energy, got {', '.join(e['low'])}")
    enums = []
    for where in ("grain_columns", "array_fixed", "block", "after_blocks"):
        for c in e[where]:
            if not re.fullmatch(r"[A-Z][A-Z0-9_]*", c.get("enum", "")):
                _fail(path, f"[loads] {where}: enum {c.get('enum')!r} is not a C++ constant's name")
            enums.append(c["enum"])
            if where in ("block", "after_blocks") and (
                    "quantity" not in c or c.get("binned_by") not in ("force", "energy")):
                _fail(path, f"[loads] {where} {c['enum']}: a quantity and binned_by force or energy")
    if len(set(enums)) != len(enums):
        _fail(path, "[loads]: an enum is declared twice")
    return LoadsLayout(bins=int(e["bins"]), bins_per_decade=int(e["bins_per_decade"]),
                       low={k: float(v) for k, v in e["low"].items()},
                       grain_columns=tuple(e["grain_columns"]), array_fixed=tuple(e["array_fixed"]),
                       block=tuple(e["block"]), after_blocks=tuple(e["after_blocks"]))


def load(path: PathLike = MODEL) -> Model:
    """Read and check the model."""
    path = Path(path)
    try:
        data = _toml.loads(path.read_text())
    except FileNotFoundError:
        raise MissingFileError(path, "model of the experiment") from None
    except _toml.TOMLDecodeError as exc:
        raise FileFormatError(path, f"not valid TOML: {exc}") from None
    options, (first, second, max_cups) = _options(path, data.get("option", []))
    mill = dict(data.get("mill", {}))
    rule = mill.get("cup_angle")
    if not isinstance(rule, dict) or set(rule) != {"angle", "phase_deg"}:
        _fail(path, "[mill] cup_angle = { angle = EXPRESSION, phase_deg = EXPRESSION }: where "
                    "the cups stand")
    mill["cup_angle"] = {"angle": Rule(path, "[mill] cup_angle angle", rule["angle"],
                                       ("k", "n_cups", "phase")),
                         "phase_deg": Rule(path, "[mill] cup_angle phase_deg", rule["phase_deg"],
                                           ("n_cups",))}
    n = int(mill.get("default_n_cups", 0))
    if not 1 <= n <= max_cups:
        _fail(path, f"[mill] default_n_cups {n}: a mill has 1 to {max_cups} cups")
    defaults = tuple(first if k <= n / 2 else second for k in range(1, n + 1))
    for k in range(1, max_cups + 1):
        options[f"cup{k}"] = dataclasses.replace(options[f"cup{k}"],
                                                 default=defaults[k - 1] if k <= n else "empty")
    return Model(path=path, options=options, cup_defaults=defaults, cup_grains=(first, second),
                 max_cups=max_cups,
                 grain_keys=_grain_keys(path, data.get("grain_key", [])),
                 mill=mill, outputs=_outputs(path, data.get("output", [])),
                 decks=_decks(path, data.get("deck", {})),
                 loads=_loads(path, data.get("loads", {})))


#: the environment variable naming another model (a deck generated from it, e.g. in a test)
ENV = "TADD_MODEL"
_cache: Dict[Path, Model] = {}


def default() -> Model:
    """The model tadd-post works with, read once: the package's, or the file $TADD_MODEL
    names (for a deck generated from a model of one's own)."""
    path = Path(os.environ[ENV]) if os.environ.get(ENV) else MODEL
    if path not in _cache:
        _cache[path] = load(path)
    return _cache[path]


def module_values(module: str, values: Dict[str, Callable[[Model], object]]):
    """A module's ``__getattr__`` (PEP 562) for names whose values are the model's: each is
    computed from :func:`default` when it is used, never when the module is imported, so a
    ``TADD_MODEL`` set after the import counts."""
    def __getattr__(name: str):
        if name in values:
            return values[name](default())
        raise AttributeError(f"module {module!r} has no attribute {name!r}")
    return __getattr__
