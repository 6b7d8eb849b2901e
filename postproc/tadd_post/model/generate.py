"""The deck's include files and the docs, written from the model (:mod:`tadd_post.model`).

:func:`files` returns every generated file's path (relative to the repository) and text;
:func:`write` writes them, :func:`stale` lists those whose committed text differs.
"""

from __future__ import annotations

import re
import textwrap
from pathlib import Path
from typing import Dict, List, Optional

from . import Check, Deck, Model, Option, Output
from .. import seeds
from ..errors import TaddPostError

HEADER = ("generated from postproc/tadd_post/model/experiment.toml by python -m tadd_post.model "
          "(make model); do not edit")
#: the markers around the generated table of decks/grains/README.md
TABLE_BEGIN = "<!-- grain keys: " + HEADER + " -->"
TABLE_END = "<!-- end of grain keys -->"
WIDTH = 95


class ModelError(TaddPostError):
    """The model cannot be turned into deck files (e.g. a check the deck cannot say)."""


def _comment(text: str, indent: str = "# ") -> List[str]:
    return textwrap.wrap(text, WIDTH, initial_indent=indent, subsequent_indent=indent,
                         break_on_hyphens=False, break_long_words=False) or [indent.rstrip()]


def _head(what: str) -> List[str]:
    return [f"# {HEADER}.", *_comment(what)]


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _or(words) -> str:
    words = list(words)
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


# --------------------------------------------------------------------------------------------
# options
# --------------------------------------------------------------------------------------------

def _doc(o: Option) -> str:
    unit = f" ({o.unit})" if o.unit else ""
    return f"{o.name}{unit}: {o.meaning}"


def _variable(name: str, value: str) -> str:
    return f"variable {name:<18} index {value}"


def options_in(model: Model) -> str:
    opts = list(model.options.values())
    plain = [o for o in opts if not o.default_from and not o.speed and o.name != "speed"]
    speed = model.options.get("speed")
    lines = _head("The deck's options, -var NAME VALUE: each line is a default, a -var on the "
                  "command line wins (LIGGGHTS skips an index variable that is already "
                  "defined). `tadd-post run --list` lists them; docs/options.md has them all.")
    cups = [o for o in plain if re.fullmatch(r"cup\d+", o.name)]
    if cups:
        first, second = model.cup_grains
        lines += ["", *_comment(f"cup1 .. cup{model.max_cups}: {cups[0].meaning}; by default the "
                                f"first half of the mill's cups {first}, the rest {second} "
                                "(decks/lib/cups.in: the defaults follow the count of the mill, "
                                "its meshes', known only there)")]
    for o in plain:
        if o not in cups:
            lines += ["", *_comment(_doc(o)), _variable(o.name, o.default)]
    if speed is not None:
        lines += ["", *_comment(_doc(speed)), _variable("speed", speed.default),
                  _require(speed)[0],
                  "# the speed preset's file defines its values of what the command line did not;",
                  "# the fast values below are then defaults like any other",
                  "include ${deck_dir}/lib/speed_${speed}.in"]
        for o in opts:
            if o.speed:
                lines += ["", *_comment(_doc(o) + f" [{o.default_text()}]"),
                          _variable(o.name, o.default)]
    calibrated = [o.name for o in opts if o.default_from == "calibration"]
    if calibrated:
        lines += ["", *_comment("the abrasive's calibration (tadd-post calibrate rewrites it): "
                                + ", ".join(calibrated) + "; -var on the command line "
                                "overrides each"),
                  "include ${deck_dir}/calibration.in",
                  "include ${deck_dir}/lib/calibration_defaults.in"]
    return "\n".join(lines) + "\n"


def cups_in(model: Model) -> str:
    first, second = model.cup_grains
    lines = _head(f"The cups of the mill (its meshes have n_cups of them, up to {model.max_cups}): "
                  f"what each holds. A cup's -var cupK defaults to {first} in the first half of "
                  f"the cups and {second} in the rest; a cup the mill does not have must stay "
                  "empty (decks/lib/cup_in_mill.in).")
    lines += [f'require "${{n_cups}} >= 1 && ${{n_cups}} <= {model.max_cups}" "the meshes in '
              f'${{mesh_dir}} have ${{n_cups}} cups; a mill has 1 to {model.max_cups} (make '
              'meshes N_CUPS=...)"',
              "variable half_of_cups equal ${n_cups}/2",
              f"variable k loop {model.max_cups}",
              "label cup_default",
              "  variable cup_default string empty",
              f'  if "${{k}} <= ${{n_cups}}" then "variable cup_default string {first}"',
              f'  if "${{k}} > ${{half_of_cups}} && ${{k}} <= ${{n_cups}}" then "variable cup_default string {second}"',
              "  variable cup${k} index ${cup_default}",
              "  next k",
              "jump SELF cup_default",
              "variable cup_step string cup_in_mill",
              f"variable each_cup_last equal {model.max_cups}",
              "include ${deck_dir}/lib/each_cup.in",
              "variable each_cup_last equal ${n_cups}"]
    return "\n".join(lines) + "\n"


def limits_mk(model: Model) -> str:
    """meshes/limits.mk: the most cups a mill has, for make meshes (meshes/meshes.mk)."""
    lines = _head("The most cups a mill has (the model's cup{k} option, its max): make meshes "
                  "refuses more, and so does the deck (decks/lib/cups.in).")
    return "\n".join(lines + [f"MAX_CUPS := {model.max_cups}"]) + "\n"


def _phase_text(v: float) -> str:
    """A phase as make and gmsh read it back to the same double (0, not 0.0)."""
    return str(int(v)) if float(v).is_integer() else repr(v)


def cup_angle_mk(model: Model) -> str:
    """meshes/cup_angle.mk: cup 1's angle, degrees, for each count of cups (make meshes)."""
    rule = model.mill["cup_angle"]["phase_deg"]
    lines = _head(f"Cup 1's angle from +x, degrees, of a mill of N cups (the model's phase rule, "
                  f"{rule.source}, in full precision): make meshes turns the cups by "
                  "CUP_PHASE_DEG_$(N_CUPS).")
    lines += [f"CUP_PHASE_DEG_{n} := {_phase_text(model.cup_phase_deg(n))}"
              for n in range(1, model.max_cups + 1)]
    return "\n".join(lines) + "\n"


def cup_angle_geo(model: Model) -> str:
    """meshes/cup_angle.geo: the macro CupAngle of cups.geo (phi of cup k)."""
    rule = model.mill["cup_angle"]["angle"]
    lines = [f"// {HEADER}.",
             "// Macro CupAngle: phi, cup k's angle from +x (rad), of n_cups cups whose cup 1 "
             "stands at cup_phase.",
             "Macro CupAngle",
             f"  phi = {rule.text(phase='cup_phase', PI='Pi')};",
             "Return"]
    return "\n".join(lines) + "\n"


def cup_angle_in(model: Model) -> str:
    """decks/lib/cup_angle.in: the angle of cup ${cup_of}, as the text of an expression."""
    rule = model.mill["cup_angle"]["angle"]
    lines = _head("Cup ${cup_of}'s angle from +x, radians (${cup_of}: a cup, ${k}, or a grain's, "
                  "v_cup): the model's rule, as the text ${cup_angle} that an equal- or "
                  "atom-style variable takes (v_cup_phase: decks/lib/geometry.in).")
    lines.append("variable cup_angle string "
                 + rule.text(phase="v_cup_phase", k="${cup_of}", n_cups="${n_cups}"))
    return "\n".join(lines) + "\n"


def each_cup_in(model: Model) -> str:
    n = model.max_cups
    lines = _head("For each cup k = 1..each_cup_last (the mill's n_cups) in turn: "
                  "decks/lib/${cup_step}.in, with ${k} the cup and ${grain} what it holds (its "
                  "-var cupK). One loop for every per-cup step of decks/in.tadd: LIGGGHTS 3.8 "
                  f"cannot nest ${{cup${{k}}}}, so the values of the {n} cups a mill may have "
                  "walk beside k.")
    lines += ["variable k     index " + " ".join(str(k) for k in range(1, n + 1)),
              "variable grain index " + " ".join(f"${{cup{k}}}" for k in range(1, n + 1)),
              "label each_cup",
              "  include ${deck_dir}/lib/${cup_step}.in",
              '  if "${k} >= ${each_cup_last}" then "jump SELF each_cup_done"',
              "  next k grain",
              "jump SELF each_cup",
              "label each_cup_done",
              "variable k     delete",
              "variable grain delete"]
    return "\n".join(lines) + "\n"


def speed_in(model: Model, preset: str) -> str:
    if preset == "fast":
        lines = _head("-var speed fast (the default): decks/lib/options.in defines its values "
                      "itself, right after including this file, so that they stay the deck's "
                      "documented defaults; the measurements behind each are in "
                      "bench/RESULTS.md (\"Speed settings\").")
    else:
        lines = _head(f"-var speed {preset}: each line is a default, a -var on the command line "
                      "wins.")
        for o in model.options.values():
            if preset in o.speed:
                unit = f" {o.unit}" if o.unit else ""
                lines.append(f"{_variable(o.name, o.speed[preset])}   # fast: {o.default}{unit}")
    return "\n".join(lines) + "\n"


def speed_presets(model: Model) -> List[str]:
    speed = model.options.get("speed")
    if speed is None or speed.check is None:
        return []
    return list(speed.check.choices)


def calibration_defaults_in(model: Model) -> str:
    lines = _head("Defaults of what a calibration sets, for a decks/calibration.in that does "
                  "not (one written before a setting was added to it): LIGGGHTS skips an index "
                  "variable that is already defined, so whatever calibration.in and the command "
                  "line set wins.")
    for o in model.options.values():
        if o.default_from == "calibration" and o.fallback is not None:
            lines.append(_variable(o.name, o.fallback))
    return "\n".join(lines) + "\n"


def _bounds(c: Check) -> str:
    lo, hi = c.lower, c.upper
    if lo and hi:
        if lo[1] and hi[1]:
            return f"between {lo[0]} and {hi[0]}"
        return f"in {'(' if lo[1] else '['}{lo[0]}, {hi[0]}{')' if hi[1] else ']'}"
    if lo:
        return f"{'>' if lo[1] else '>='} {lo[0]}"
    return f"{'<' if hi[1] else '<='} {hi[0]}"


def _bound_expr(name: str, c: Check) -> str:
    parts = []
    if c.lower:
        parts.append(f"${{{name}}} {'>' if c.lower[1] else '>='} {c.lower[0]}")
    if c.upper:
        parts.append(f"${{{name}}} {'<' if c.upper[1] else '<='} {c.upper[0]}")
    return " && ".join(parts)


def _require(o: Option) -> List[str]:
    """The deck's require lines of an option's check."""
    c, name = o.check, o.name
    got = f", got ${{{name}}}"
    if c.expr:
        return [f'require "{c.expr}" "{c.message}"']
    if c.choices:
        said = f"-var {name} must be {_or(c.choices)}{got}"
        if all(_is_number(x) for x in c.choices):
            expr = " || ".join(f"${{{name}}} == {x}" for x in c.choices)
            return [f'require "{expr}" "{said}"']
        return [f'require one_of ${{{name}}} {" ".join(c.choices)} "{said}"']
    what = ("a whole number " if c.whole else "") + _bounds(c)
    unit = f" {o.unit}" if o.unit and not c.whole else ""
    note = f" ({c.note})" if c.note else ""
    said = f"-var {name} must be {what}{unit}{note}{got}"
    lines = [f'require "{_bound_expr(name, c)}" "{said}"']
    if c.whole:
        lines += [f"variable {name}_whole equal floor(${{{name}}})",
                  f'require "${{{name}}} == ${{{name}_whole}}" "{said}"']
    return lines


def checks_in(model: Model) -> str:
    lines = _head("The checks of the options (decks/in.tadd, section 1): a bad -var stops the "
                  "run before anything is written, with a message naming it. Options checked "
                  "elsewhere: " + ", ".join(f"{o.name} ({o.checked_in})" for o in
                                            model.options.values()
                                            if o.check is None and not o.name.startswith("cup")
                                            ) + ".")
    for o in model.options.values():
        if o.check is not None and o.name != "speed":
            lines += _require(o)
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# run_info.txt
# --------------------------------------------------------------------------------------------

def run_info_in(model: Model) -> str:
    info = [o for o in model.options.values() if o.run_info]
    keys = [o.info_key for o in info]
    values = [o.info_value for o in info]
    w = [max(len(k), len(v)) + 1 for k, v in zip(keys, values)]
    lines = _head("run_info.txt: the options of this run, one 'key value' line each "
                  "(tadd_post reads it). The dehulling clock's start step is added when it "
                  "starts (decks/lib/clock.in).")
    lines += ['print "# TADD run: options of decks/in.tadd" file ${out}/run_info.txt',
              "variable cup_step string run_info_cup",
              "include ${deck_dir}/lib/each_cup.in",
              "# key and value side by side, one pair per column",
              "variable info_key   index " + " ".join(k.ljust(n) for k, n in zip(keys, w)).rstrip(),
              "variable info_value index " + " ".join(v.ljust(n) for v, n in zip(values, w)).rstrip(),
              "label run_info_line",
              '  print "${info_key} ${info_value}" append ${out}/run_info.txt',
              "  next info_key info_value",
              "jump SELF run_info_line"]
    return "\n".join(lines) + "\n"


def run_info_cup_in(model: Model) -> str:
    lines = _head("run_info.txt: what cup ${k} holds, how many grains and their hull fraction "
                  "(decks/lib/run_info.in).")
    for d in model.outputs["run_info.txt"].per_cup_keys:
        key = d["key"].replace("{k}", "${k}")
        if "equal" in d:
            lines += [f"variable info_this equal {d['equal']}",
                      f'print "{key} ${{info_this}}" append ${{out}}/run_info.txt']
        else:
            lines.append(f'print "{key} {d["value"]}" append ${{out}}/run_info.txt')
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# outputs: columns, manifest, cleanup
# --------------------------------------------------------------------------------------------

def _tables(model: Model) -> List[Output]:
    return [o for o in model.outputs.values() if o.kind == "ave/time" and o.by == "deck"]


def _split(o: Output):
    """A table's columns after TimeStep (which fix ave/time writes itself): those before its
    per-cup block, the block, those after."""
    cols = [c for c in o.columns if c.name != "TimeStep" and not c.per_grain]
    flags = [c.per_cup for c in cols]
    if True not in flags:
        return cols, [], []
    a = flags.index(True)
    b = len(flags) - flags[::-1].index(True)
    if not all(flags[a:b]):
        raise ModelError(f"{o.file}: its per-cup columns must stand together")
    if a == 0:
        raise ModelError(f"{o.file}: a table starts with a column that is not per cup")
    return cols[:a], cols[a:b], cols[b:]


def _words(cols) -> str:
    return " ".join(c.name.replace("{k}", "${k}").replace("{grain}", "${grain}") for c in cols)


def _grain_tables(model: Model):
    """The tables with a column per grain, and those columns."""
    return [(o, [c for c in o.columns if c.per_grain]) for o in _tables(model)
            if any(c.per_grain for c in o.columns)]


def _first_of_grain(what: str) -> List[str]:
    """The head of a step run for each cup that does for its grain on the grain's first cup."""
    return _head(f"Cup ${{k}}: if it is the first cup of its grain, {what}.") + [
        "variable first_this equal v_first_of_grain_cup${k}",
        'if "${first_this} == 0" then "jump SELF first_of_grain_done"']


def _each_grain(step: str) -> List[str]:
    return [f"variable cup_step string {step}",
            "include ${deck_dir}/lib/each_cup.in"]


def _columns_line(o: Output, cols, append: bool) -> str:
    """``variable columns_FILE string "..."``: these columns, after the ones it holds if
    ``append``."""
    held = f"${{{o.variable}}} " if append else ""
    return f"variable {o.variable} string ${{q}}{held}{_words(cols)}${{q}}"


def output_columns_in(model: Model) -> str:
    lines = _head("The columns of the deck's tables (fix ave/time ... ${columns_FILE} file ...), "
                  "each cup's in turn. A quoted string is not expanded by LIGGGHTS: ${q} puts "
                  "the quotes in after expansion.")
    lines.append("variable q string '\"'")
    tables = [(o, _split(o)) for o in _tables(model) if not o.per_cup]
    lines += [_columns_line(o, before, False) for o, (before, _, _) in tables]
    lines += ["variable cup_step string output_columns_cup", "include ${deck_dir}/lib/each_cup.in"]
    lines += [_columns_line(o, after, True) for o, (_, _, after) in tables if after]
    grains = _grain_tables(model)
    if grains:
        lines += [f"variable {o.variable}_of_grains string ${{q}}${{q}}" for o, _ in grains]
        lines += _each_grain("output_columns_grain")
    return "\n".join(lines) + "\n"


def output_columns_grain_in(model: Model) -> str:
    lines = _first_of_grain("the grain's columns of the tables of all cups "
                            "(decks/lib/output_columns.in; ${variable}_of_grains holds them alone)")
    for o, cols in _grain_tables(model):
        lines.append(_columns_line(o, cols, True))
        lines.append(f"variable {o.variable}_of_grains string "
                     f"${{q}}${{{o.variable}_of_grains}} {_words(cols)}${{q}}")
    lines.append("label first_of_grain_done")
    return "\n".join(lines) + "\n"


def output_columns_cup_in(model: Model) -> str:
    lines = _head("Cup ${k}'s columns of the tables of all cups (decks/lib/output_columns.in).")
    tables = [(o, _split(o)) for o in _tables(model) if not o.per_cup]
    lines += [_columns_line(o, block, True) for o, (_, block, _) in tables if block]
    return "\n".join(lines) + "\n"


def cup_columns_in(model: Model) -> str:
    lines = _head("The columns of cup ${k}'s own tables (decks/lib/cup_outputs.in).")
    lines += [_columns_line(o, [c for c in o.columns if c.name != "TimeStep"], False)
              for o in _tables(model) if o.per_cup]
    return "\n".join(lines) + "\n"


def _manifest_rows(o: Output, cup: bool) -> List[str]:
    file = o.file.replace("{k}", "${k}")
    rows = []
    if o.per_cup == cup:
        rows.append(f'print "file {file} {o.kind}" append ${{out}}/manifest.txt screen no')
    for c in o.columns:
        if c.per_grain:
            continue
        if (o.per_cup or c.per_cup) == cup:
            rows.append(f'print "column {file} {c.name.replace("{k}", "${k}")} {c.unit or "-"} '
                        f'{c.quantity}" append ${{out}}/manifest.txt screen no')
    return rows


def manifest_in(model: Model) -> str:
    lines = _head("manifest.txt: the files the deck writes into the run folder and the columns "
                  "of its tables with their units (tadd_post.runs reads the run folder by it).")
    lines.append('print "# the files of this run folder: file NAME KIND; column FILE COLUMN '
                 'UNIT QUANTITY (docs/options.md, Outputs)" file ${out}/manifest.txt screen no')
    deck_files = [o for o in model.outputs.values() if o.by == "deck"]
    for o in deck_files:
        if o.kind == "ave/time" or not o.per_cup:
            lines += _manifest_rows(o, cup=False) if o.kind == "ave/time" else \
                [f'print "file {o.file} {o.kind}" append ${{out}}/manifest.txt screen no']
    lines += ["variable cup_step string manifest_cup", "include ${deck_dir}/lib/each_cup.in"]
    if _grain_tables(model):
        lines += _each_grain("manifest_grain")
    return "\n".join(lines) + "\n"


def manifest_grain_in(model: Model) -> str:
    lines = _first_of_grain("the grain's columns (decks/lib/manifest.in)")
    for o, cols in _grain_tables(model):
        for c in cols:
            name, quantity = (t.replace("{grain}", "${grain}") for t in (c.name, c.quantity))
            lines.append(f'print "column {o.file} {name} {c.unit or "-"} {quantity}" '
                         "append ${out}/manifest.txt screen no")
    lines.append("label first_of_grain_done")
    return "\n".join(lines) + "\n"


def manifest_cup_in(model: Model) -> str:
    lines = _head("manifest.txt: cup ${k}'s files and columns (decks/lib/manifest.in).")
    for o in model.outputs.values():
        if o.by == "deck" and o.kind == "ave/time":
            lines += _manifest_rows(o, cup=True)
    return "\n".join(lines) + "\n"


def _run_files(model: Model):
    folders = sorted({o.file.split("/")[0] for o in model.outputs.values()
                      if o.kind == "folder" or "/" in o.file})
    files = [o.file.replace("{k}", "*") for o in model.outputs.values()
             if o.kind != "folder" and "/" not in o.file]
    return folders, files


def out_refuse_in(model: Model) -> str:
    folders, _ = _run_files(model)
    lines = _head("The files that say a folder holds a run (decks/lib/out_folder.in refuses it "
                  "without -var overwrite 1).")
    for o in model.outputs.values():
        if o.marks_run:
            what = o.file + ("/" if o.file in folders else "")
            lines.append(f'require absent ${{out}}/{o.file} "-var out ${{out}} holds a previous '
                         f'run ({what}): give another -var out, or -var overwrite 1 to replace it"')
    return "\n".join(lines) + "\n"


def out_clean_in(model: Model) -> str:
    folders, files = _run_files(model)
    lines = _head("What -var overwrite 1 deletes (decks/lib/out_folder.in): what the deck and "
                  "tadd-post write in a run folder, and nothing else of the folder.")
    lines += ["shell /bin/rm -rf " + " ".join(f"${{out}}/{f}" for f in folders),
              "shell /bin/rm -f " + " ".join(f"${{out}}/{f}" for f in files)]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# grain presets
# --------------------------------------------------------------------------------------------

def grain_defaults_in(model: Model) -> str:
    lines = _head("Defaults of the optional keys of a grain preset (decks/lib/cup_preset.in "
                  "includes this before the preset, so that no other cup's value lingers).")
    for k in model.grain_keys.values():
        if not k.required:
            lines += [*_comment(f"{k.name}: {k.meaning}"),
                      f"variable {k.name} {k.style} {k.default}"]
    return "\n".join(lines) + "\n"


def preset_checks_in(model: Model) -> str:
    """The deck's checks of a preset's keys whose range it needs (decks/lib/cup_preset.in and
    decks/dehuller/in.slice include it after the preset)."""
    lines = _head("The checks of a grain preset's keys that the deck needs in range, after the "
                  "preset is read (the same ranges tadd_post.deck.preset holds a preset to).")
    for k in model.grain_keys.values():
        if k.deck_check is None:
            continue
        lo, hi = k.range
        expr = f"${{{k.name}}} >= {lo} && ${{{k.name}}} {'<' if k.upper_open else '<='} {hi}"
        note = f" ({k.range_note})" if k.range_note else ""
        said = (f"{k.deck_check['says']}: the preset ${{deck_dir}}/grains/${{grain}}.in gives "
                f"{k.name} ${{{k.name}}}; it must be in {'[' + lo + ', ' + hi + ')' if k.upper_open else '[' + lo + ', ' + hi + ']'}{note}")
        lines.append(f'require "{k.deck_check["unless"]} || ({expr})" "{said}"')
    return "\n".join(lines) + "\n"


def grain_table(model: Model) -> str:
    rows = [TABLE_BEGIN, "",
            "| variable | meaning | unit | required, or its default | physical range |",
            "|---|---|---|---|---|"]
    for k in model.grain_keys.values():
        rng = k.range_text()
        rows.append(f"| `{k.name}` | {k.meaning} | {k.unit} | "
                    f"{'required' if k.required else k.default} | {rng} |")
    rows += ["", TABLE_END]
    return "\n".join(rows)


def grains_readme(model: Model, current: str, path: str) -> str:
    """decks/grains/README.md with its key table replaced (the rest is left as it is)."""
    begin, end = current.find(TABLE_BEGIN), current.find(TABLE_END)
    if begin < 0 or end < begin:
        raise ModelError(f"{path}: no generated key table ({TABLE_BEGIN} ... {TABLE_END})")
    return current[:begin] + grain_table(model) + current[end + len(TABLE_END):]


# --------------------------------------------------------------------------------------------
# docs
# --------------------------------------------------------------------------------------------

def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _check_text(o: Option) -> str:
    c = o.check
    if c is None:
        return f"in {o.checked_in}"
    if c.expr:
        return f"`{c.expr}`"
    if c.choices:
        return _or(c.choices)
    return ("whole number " if c.whole else "") + _bounds(c)


def options_md(model: Model) -> str:
    md = [f"<!-- {HEADER} -->", "# The deck's options, grain presets and outputs", "",
          "Every `-var NAME VALUE` of `decks/in.tadd`, as `tadd-post run --list` gives them. "
          "Defaults from `decks/calibration.in` are the abrasive's calibration (`tadd-post "
          "calibrate` writes it); those from the meshes are their `geometry.in` (`make "
          "meshes`), against which a `-var` is only checked. Only the options marked "
          "run_info are written to a run's `run_info.txt`.", "",
          "## Options", "",
          "| option | default | unit | check | run_info | meaning |", "|---|---|---|---|---|---|"]
    md.append(f"| `cup1` .. `cup{model.n_cups}` | {', '.join(model.cup_defaults)} | | "
              f"{_check_text(model.options['cup1'])} | cup1 .. cup{model.n_cups} | "
              f"{_cell(model.options['cup1'].meaning)} |")
    md += [_option_row(o) for o in model.options.values() if not re.fullmatch(r"cup\d+", o.name)]
    md += ["", "## Grain presets", "",
           "The keys of a preset `decks/grains/NAME.in` (decks/grains/README.md):", ""]
    md += grain_table(model).splitlines()[2:-2]
    mill = model.mill
    md += ["", "## The mill", "", mill.get("meaning", ""), "",
           "| geometry | unit | meaning |", "|---|---|---|"]
    md += [f"| `{g['name']}` | {g['unit']} | {g['meaning']} (`{g['mesh']}`) |"
           for g in mill.get("geometry", [])]
    md += ["", "| atom types | stand for | meaning |", "|---|---|---|"]
    md += [f"| {a['types']} | {a['stands_for']} | {a['meaning']} |"
           for a in mill.get("atom_types", [])]
    rule = mill["cup_angle"]
    md += ["", f"Cup k's axis stands at `{rule['angle'].source}` radians from +x, with cup 1's "
           f"angle `phase_deg = {rule['phase_deg'].source}` degrees (the model's cup-angle "
           "rule: `make meshes` turns the cups by it, so that the two-process cut at x = 0 "
           "falls between two cups)."]
    if "cup_of_grain" in mill:
        md += ["", mill["cup_of_grain"]["meaning"] + "."]
    md += ["", "## Outputs", "",
           "The files of a run folder (`{k}`: cup k = 1 .. n_cups). The deck writes "
           "`manifest.txt`, which lists its files and the columns of its tables; `tadd-post` "
           "reads a run folder by it (run folders without one by the layout they were "
           "written with).", ""]
    md += _outputs_md(model.outputs.values(), "###")
    for d in model.decks.values():
        md += _deck_md(d)
    return "\n".join(md).rstrip() + "\n"


def _option_row(o: Option) -> str:
    return (f"| `{o.name}` | {_cell(o.default_text())} | {o.unit} | {_cell(_check_text(o))} | "
            f"{o.info_key if o.run_info else ''} | {_cell(o.meaning)} |")


def _outputs_md(outputs, level: str) -> List[str]:
    md = []
    for o in outputs:
        md += [f"{level} `{o.file}`", "", f"{o.meaning} ({o.kind}, written by {o.by}).", ""]
        if o.columns:
            md += ["| column | unit | quantity | meaning |", "|---|---|---|---|"]
            md += [f"| `{c.name}` | {c.unit} | {c.quantity} | {_cell(c.meaning)}"
                   f"{' (optional)' if c.optional else ''} |" for c in o.columns]
            md.append("")
        keys = list(o.per_cup_keys) + list(o.later_keys)
        if keys:
            md += ["Besides the options marked run_info: " + "; ".join(
                f"`{d['key']}`, {d['meaning']}" for d in keys) + ".", ""]
        if o.keys:
            md += ["| key | value | meaning |", "|---|---|---|"]
            md += [f"| `{d['key']}` | `{d['value']}` | {_cell(d['meaning'])} |" for d in o.keys]
            md.append("")
    return md


def _deck_md(d: Deck) -> List[str]:
    md = ["", f"## The deck {d.file}", "", d.meaning[:1].upper() + d.meaning[1:] + ". Its "
          f"defaults and checks are generated into `{d.lib}/options.in` and `checks.in`, the "
          f"columns of its tables into `columns.in`, the lines of its run_info.txt into "
          f"`run_info.in`, what -var overwrite 1 deletes into `out_clean.in`; options with the default decks/calibration.in take the TADD's "
          "calibration.", "",
          "### Options", "",
          "| option | default | unit | check | run_info | meaning |", "|---|---|---|---|---|---|"]
    md += [_option_row(o) for o in d.options.values()]
    md += ["", "### Outputs", ""]
    return md + _outputs_md(d.outputs.values(), "####")


# --------------------------------------------------------------------------------------------
# the other decks ([deck.NAME]: the dehuller's slice)
# --------------------------------------------------------------------------------------------

def deck_options_in(d: Deck) -> str:
    lines = _head(f"The options of {d.file}, -var NAME VALUE: each line is a default, a -var "
                  "on the command line wins (LIGGGHTS skips an index variable that is already "
                  "defined). docs/options.md has them all.")
    for o in d.options.values():
        if not o.default_from:
            lines += ["", *_comment(_doc(o)), _variable(o.name, o.default)]
        elif o.default_from != "calibration":
            raise ModelError(f"deck {d.name}: option {o.name}: a default from the "
                             f"{o.default_from} is the TADD's alone")
    calibrated = [o.name for o in d.options.values() if o.default_from == "calibration"]
    if calibrated:
        lines += ["", *_comment("the TADD's calibration of the abrasive (decks/calibration.in): "
                                + ", ".join(calibrated) + "; -var on the command line "
                                "overrides each"),
                  "include ${deck_dir}/calibration.in"]
    return "\n".join(lines) + "\n"


def deck_checks_in(d: Deck) -> str:
    lines = _head(f"The checks of the options of {d.file}: a bad -var stops the run before "
                  "anything is written, with a message naming it. Options checked elsewhere: "
                  + ", ".join(f"{o.name} ({o.checked_in})" for o in d.options.values()
                              if o.check is None) + ".")
    for o in d.options.values():
        if o.check is not None:
            lines += _require(o)
    return "\n".join(lines) + "\n"


def deck_columns_in(d: Deck) -> str:
    lines = _head(f"The columns of the tables of {d.file} (fix ave/time ... ${{columns_FILE}} "
                  "file ...), after the TimeStep that fix ave/time writes itself.")
    for o in d.outputs.values():
        if o.kind == "ave/time" and o.by == "deck":
            if any(c.per_cup or c.per_grain for c in o.columns):
                raise ModelError(f"deck {d.name}: {o.file}: a deck without cups has no "
                                 "per-cup or per-grain columns")
            lines.append(f'variable {o.variable} string "'
                         + " ".join(c.name for c in o.columns if c.name != "TimeStep") + '"')
    return "\n".join(lines) + "\n"


def deck_run_info_in(d: Deck) -> str:
    info = d.output("run_info.txt")
    lines = _head(f"run_info.txt of {d.file}: one 'key value' line each, in the model's order.")
    for i, k in enumerate(info.keys):
        how = "file" if i == 0 else "append"
        lines.append(f'print "{k["key"]} {k["value"]}" {how} ${{out}}/run_info.txt')
    return "\n".join(lines) + "\n"


def deck_out_clean_in(d: Deck) -> str:
    lines = _head(f"What -var overwrite 1 deletes before a run of {d.file}: the files it "
                  "writes in the out folder, and nothing else of the folder.")
    lines.append("shell /bin/rm -f " + " ".join(f"${{out}}/{o.file}" for o in d.outputs.values()
                                                if o.by == "deck"))
    return "\n".join(lines) + "\n"


def deck_files(d: Deck, deck: str = "decks") -> Dict[str, str]:
    """The generated files of deck ``d``, under its lib (its ``decks/`` read as ``deck``)."""
    lib = deck + d.lib[len("decks"):] if d.lib.startswith("decks/") else d.lib
    out = {f"{lib}/options.in": deck_options_in(d), f"{lib}/checks.in": deck_checks_in(d),
           f"{lib}/columns.in": deck_columns_in(d), f"{lib}/out_clean.in": deck_out_clean_in(d)}
    if "run_info.txt" in d.outputs:
        out[f"{lib}/run_info.in"] = deck_run_info_in(d)
    return out


def _enum(entries, start: int = 0, tail: str = "") -> List[str]:
    items = [f"{c['enum']} = {start + k}" for k, c in enumerate(entries)]
    if tail:
        items.append(f"{tail} = {start + len(entries)}")
    return items


def _cpp_enum(items: List[str], indent: str = "  ") -> List[str]:
    lines, line = [], indent + "enum { "
    for k, item in enumerate(items):
        word = item + (", " if k < len(items) - 1 else " };")
        if len(line) + len(word) > WIDTH + 5 and line.strip() != "enum {":
            lines.append(line.rstrip())
            line = indent + "       "
        line += word
    return lines + [line]


def loads_layout_h(model: Model) -> str:
    """fix_abrasion/loads_layout.h: the loads' layout for the C++ (contact_loads.h)."""
    lay = model.loads
    lines = ["/* -*- c++ -*- " + "-" * 58, "   fix_abrasion/loads_layout.h: "
             + "\n   ".join(textwrap.wrap(HEADER + ".", WIDTH - 35)),
             "   The layout of fix abrasive/wear's loads, the same for tadd_post.readers.loads.",
             "-" * 73 + " */", "", "#ifndef LMP_LOADS_LAYOUT_H", "#define LMP_LOADS_LAYOUT_H", "",
             "namespace LAMMPS_NS {", "", "struct LoadsLayout {",
             "  // a grain's loads, columns of the per-grain state from the wear fix's first loads column:"]
    lines += [f"  //   {c['enum']}: {c['meaning']}" for c in lay.grain_columns]
    lines += _cpp_enum(_enum(lay.grain_columns, tail="NOUT"))
    lines += ["  // the global array: per cup NBINS rows, log-spaced bins; the leading columns, then per",
              "  // kind of contact a block of NQ_BLOCK quantities, then after all the kinds' blocks per",
              "  // kind the quantities from NQ_BLOCK to NQ:"]
    lines += [f"  //   {c['enum']}: {c['meaning']}" for c in lay.array_fixed + lay.block + lay.after_blocks]
    items = [f"NBINS = {lay.bins}"] + _enum(lay.array_fixed, tail="A_FIXED") + \
        _enum(lay.block, tail="NQ_BLOCK") + _enum(lay.after_blocks, start=len(lay.block), tail="NQ")
    lines += _cpp_enum(items)
    lines += ["};", "", "namespace LoadBins {",
              "// the bins, fixed so that runs and processes add up bin by bin",
              f"const double BINS_PER_DECADE = {float(lay.bins_per_decade)!r};",
              f"const double FORCE_LOW = {lay.low['force']!r};    // N",
              f"const double ENERGY_LOW = {lay.low['energy']!r};  // J", "}", "", "}", "", "#endif"]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------

def files(model: Model, root: Path, deck: str = "decks", docs: str = "docs") -> Dict[str, str]:
    """Every generated file: its path relative to ``root`` and its text. The grains README
    is read from ``root`` (only its table is generated)."""
    from . import flat
    lib = f"{deck}/lib"
    out = {f"{deck}/in.tadd": flat.deck(model, model.n_cups),
           f"{lib}/seeds.in": seeds.seeds_in(model.max_cups),
           f"{lib}/checks.in": checks_in(model),
           f"{lib}/grain_defaults.in": grain_defaults_in(model),
           f"{lib}/preset_checks.in": preset_checks_in(model),
           f"{docs}/options.md": options_md(model),
           "meshes/limits.mk": limits_mk(model),
           "meshes/cup_angle.mk": cup_angle_mk(model),
           "meshes/cup_angle.geo": cup_angle_geo(model),
           "fix_abrasion/loads_layout.h": loads_layout_h(model)}
    for d in model.decks.values():
        out.update(deck_files(d, deck))
    readme = f"{deck}/grains/README.md"
    path = Path(root) / readme
    if path.is_file():
        out[readme] = grains_readme(model, path.read_text(), readme)
    return out


def write(model: Model, root: Path, **kw) -> List[str]:
    """Write the generated files under ``root``; returns those that changed."""
    changed = []
    for rel, text in files(model, root, **kw).items():
        path = Path(root) / rel
        if not path.is_file() or path.read_text() != text:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            changed.append(rel)
    return changed


def stale(model: Model, root: Path, **kw) -> List[str]:
    """The generated files whose text under ``root`` differs from the model's."""
    return [rel for rel, text in files(model, root, **kw).items()
            if not (Path(root) / rel).is_file() or (Path(root) / rel).read_text() != text]
