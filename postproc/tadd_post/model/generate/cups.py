"""The most cups a mill has and the cup-angle rule for make meshes (meshes/limits.mk,
cup_angle.mk, cup_angle.geo); the deck writes each cup's angle out (tadd_post.model.flat)."""

from __future__ import annotations

from .. import Model
from .text import HEADER, _head


def limits_mk(model: Model) -> str:
    """meshes/limits.mk: the most cups a mill has, for make meshes (meshes/meshes.mk)."""
    lines = _head("The most cups a mill has (the model's cup{k} option, its max): make meshes "
                  "refuses more, and so does the deck (decks/in.tadd).")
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


