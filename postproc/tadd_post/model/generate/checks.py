"""The deck's checks of its options: ``require`` lines from the model's checks
(decks/lib/checks.in; the other decks' checks take theirs from here too)."""

from __future__ import annotations

from typing import List

from .. import Check, Model, Option
from .text import _head, _is_number, _or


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
