"""The cups of the mill: what each holds and the loop over them (decks/lib/cups.in,
each_cup.in), the most cups a mill has and the cup-angle rule for make meshes (meshes/limits.mk,
cup_angle.mk, cup_angle.geo) and for the deck (decks/lib/cup_angle.in)."""

from __future__ import annotations

from .. import Model
from .text import HEADER, _head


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
