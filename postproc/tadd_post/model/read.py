"""The reading of ``experiment.toml``: :func:`load` and the checks of every table it
declares (options, grain keys, outputs and their columns, other decks, the loads' layout, the
mill's cup-angle rule as a :class:`Rule`); a model that breaks one is a clear FileFormatError."""

from __future__ import annotations

import ast
import dataclasses
import math
import re
from pathlib import Path
from typing import Dict, Tuple, Union

from ..errors import FileFormatError, MissingFileError
from .parts import Check, Column, Deck, GrainKey, LoadsLayout, Model, Option, Output

try:  # Python 3.11 and later
    import tomllib as _toml
except ImportError:  # pragma: no cover - Python 3.9, 3.10
    import tomli as _toml

PathLike = Union[str, Path]
MODEL = Path(__file__).resolve().parent / "experiment.toml"
NAME = re.compile(r"^[a-z][a-z0-9_]*$")
DEFAULT_FROM = ("calibration", "meshes")
OUTPUT_KINDS = ("ave/time", "dump", "vtk", "key_value", "log", "text", "csv", "folder")


def _fail(path: Path, what: str):
    raise FileFormatError(path, what)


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
